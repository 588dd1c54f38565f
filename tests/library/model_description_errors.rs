//! What a refused model description must say: every error of
//! `ModelDescription::from_xml` names its problem. Shared by the model-description
//! proptests (`fmi_model_description_proptest.rs`) and the fuzzer
//! (`fuzz_model_description.rs`) of this test binary.
//!
//! The rule per error kind:
//! - `Malformed`: a line and column inside the document (1-based, the column at most one
//!   past the end of its line) and a non-empty reason, all in the message;
//! - `UnsupportedVersion`: a version other than 2.0, named in the message;
//! - `ModelExchangeOnly`: the message names the missing `<CoSimulation>` element and the
//!   model's name, which the document holds;
//! - `Schema`: the detail is one of the known forms, each naming what is wrong: the
//!   variable (by a name the document holds), the ModelStructure index out of range, the
//!   root element, the missing `fmiVersion` attribute, an unknown value (which the
//!   document holds), an attribute or element in backticks (missing or duplicated),
//!   or the kind of problem where that is all quick-xml says: a value that does not
//!   parse (`invalid digit`, `invalid float literal`, ...), a duplicated attribute, a
//!   broken entity;
//! - `Io` and `UnknownVariable` cannot come from `from_xml`.
#![allow(dead_code)] // each test file uses a subset

use mfde::fmi::model_description::ModelDescriptionError;

/// Why `error` does not name its problem in `xml`, or `None` if it does.
pub fn unnamed_problem(xml: &str, error: &ModelDescriptionError) -> Option<String> {
    let message = error.to_string();
    let fail = |why: &str| Some(format!("{why}: {message}"));
    match error {
        ModelDescriptionError::Malformed {
            line,
            column,
            message: reason,
        } => {
            let lines: Vec<&str> = xml.split('\n').collect();
            let inside = (1..=lines.len()).contains(line)
                && (1..=lines[line - 1].chars().count() + 1).contains(column);
            if !inside {
                fail(&format!(
                    "line {line}, column {column} is outside the document"
                ))
            } else if reason.trim().is_empty() {
                fail("no reason given")
            } else if !message.contains(&format!("at line {line}, column {column}: {reason}")) {
                fail("the position and reason are not in the message")
            } else {
                None
            }
        }
        ModelDescriptionError::UnsupportedVersion(version) => {
            if version == "2.0" {
                fail("2.0 refused as unsupported")
            } else if !message.contains(&format!("FMI version {version}")) {
                fail("the version is not named")
            } else {
                None
            }
        }
        ModelDescriptionError::ModelExchangeOnly(name) => {
            if !message.contains("<CoSimulation>") || !message.contains(&format!("'{name}'")) {
                fail("the missing element or the model is not named")
            } else if !holds(xml, name) {
                fail("the model's name is not the document's")
            } else {
                None
            }
        }
        ModelDescriptionError::Schema(detail) => {
            schema_problem(xml, detail).map(|why| format!("{why}: {message}"))
        }
        ModelDescriptionError::Io { .. } | ModelDescriptionError::UnknownVariable { .. } => {
            fail("not an error of parsing a document")
        }
    }
}

/// Messages that name the kind of problem only: quick-xml's deserializer and the
/// standard library's number parsers on a value that is not of its attribute's type,
/// and quick-xml's attribute and entity errors, which the well-formedness pass does not
/// see (their positions count from the element or the value, not the document).
const PROBLEM_KINDS: [&str; 11] = [
    "duplicated attribute",
    "Error while escaping character",
    "invalid digit found in string",
    "cannot parse integer from empty string",
    "number too large to fit in target type",
    "number too small to fit in target type",
    "invalid float literal",
    "is not a valid boolean",
    "invalid type:",
    "invalid value:",
    "invalid length",
];

fn schema_problem(xml: &str, detail: &str) -> Option<String> {
    if let Some(rest) = detail.strip_prefix("variable '") {
        let name = rest
            .split_once("' must have exactly one of")
            .map(|(n, _)| n);
        return match name {
            Some(name) if holds(xml, name) => None,
            Some(_) => Some("the variable named is not the document's".to_owned()),
            None => Some("an unknown form of variable error".to_owned()),
        };
    }
    if let Some(rest) = detail.strip_prefix("ModelStructure refers to variable index ") {
        // "<index> but there are <count> variables (indices are 1-based)"
        let numbers: Vec<u64> = rest
            .split(|c: char| !c.is_ascii_digit())
            .filter_map(|n| n.parse().ok())
            .collect();
        return match numbers[..] {
            [index, count, ..] if index == 0 || index > count => None,
            _ => Some("the index named is not out of range".to_owned()),
        };
    }
    if let Some(rest) = detail.strip_prefix("the root element is <") {
        let root = rest.split_once('>').map_or("", |(r, _)| r);
        return (!holds(xml, root)).then(|| "the root named is not the document's".to_owned());
    }
    if detail.starts_with("the root element has no fmiVersion attribute") {
        return None;
    }
    if PROBLEM_KINDS.iter().any(|kind| detail.contains(kind)) {
        return None;
    }
    if let Some(rest) = detail.strip_prefix("unknown variant `") {
        // The value may hold backticks itself: it ends before "`, expected one of".
        return match rest.split_once("`, expected") {
            Some((value, _)) if holds(xml, value) => None,
            _ => Some("the unknown value named is not the document's".to_owned()),
        };
    }
    if let Some(quoted) = backticked(detail) {
        let name = quoted.trim_start_matches(['@', '$']);
        let names_a_field = ["missing field", "duplicate field", "unknown field"]
            .iter()
            .any(|kind| detail.contains(kind));
        return if name.is_empty() && names_a_field {
            Some("an empty field name in backticks".to_owned())
        } else if names_a_field || holds(xml, name) {
            None
        } else {
            Some(format!("`{quoted}` is not in the document"))
        };
    }
    Some("a schema error of no known form, naming nothing checkable".to_owned())
}

/// The first text between backticks.
fn backticked(text: &str) -> Option<&str> {
    let (_, rest) = text.split_once('`')?;
    rest.split_once('`').map(|(quoted, _)| quoted)
}

/// Whether the document holds `text`, as written or with XML's predefined entities and
/// character references resolved.
fn holds(xml: &str, text: &str) -> bool {
    xml.contains(text) || unescaped(xml).contains(text)
}

fn unescaped(xml: &str) -> String {
    quick_xml::escape::unescape(xml).map_or_else(
        |_| {
            xml.replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&apos;", "'")
                .replace("&amp;", "&")
        },
        |text| text.into_owned(),
    )
}
