//! The model-description parser on mutated and random XML: it may refuse, never panic,
//! and every refusal names its problem (the rules per error kind are in
//! `support/model_description_errors.rs`).

use crate::model_description_errors::unnamed_problem;
use mfde::fmi::ModelDescription;
use proptest::prelude::*;

const XML: &str = include_str!("../fixtures/testfmu/modelDescription.xml");

/// One edit of the reference document: delete, duplicate or overwrite a byte range.
fn mutated() -> impl Strategy<Value = String> {
    let n = XML.len();
    (0..n, 0..64usize, 0..3u8, "[<>/=\" a-zA-Z0-9.&;-]{0,16}").prop_map(
        move |(at, len, kind, text)| {
            let bytes = XML.as_bytes();
            let end = (at + len).min(n);
            let mut out = bytes[..at].to_vec();
            match kind {
                0 => {}
                1 => {
                    out.extend_from_slice(&bytes[at..end]);
                    out.extend_from_slice(&bytes[at..end]);
                }
                _ => out.extend_from_slice(text.as_bytes()),
            }
            out.extend_from_slice(&bytes[end..]);
            String::from_utf8_lossy(&out).into_owned()
        },
    )
}

/// Parses `xml`; a refusal must name its problem.
fn parse(xml: &str) -> Result<Option<ModelDescription>, TestCaseError> {
    match ModelDescription::from_xml(xml) {
        Ok(model) => Ok(Some(model)),
        Err(error) => match unnamed_problem(xml, &error) {
            None => Ok(None),
            Some(why) => Err(TestCaseError::fail(why)),
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn mutated_documents_never_panic(xml in mutated()) {
        parse(&xml)?;
    }

    #[test]
    fn random_text_never_panics(xml in "(<[a-zA-Z]{1,8}( [a-zA-Z]{1,6}=\"[^\"]{0,6}\")*/?>|</[a-zA-Z]{1,8}>|[^<]{0,8}){0,24}") {
        parse(&xml)?;
    }

    #[test]
    fn attribute_values_never_panic(value in "\\PC{0,12}") {
        let escaped = value.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;");
        for attribute in ["valueReference=\"0\"", "start=\"1\"", "causality=\"output\"", "index=\"1\""] {
            let xml = XML.replacen(attribute, &format!("{}=\"{escaped}\"", attribute.split('=').next().unwrap()), 1);
            parse(&xml)?;
        }
    }
}

#[test]
fn the_reference_document_parses() {
    let model = ModelDescription::from_xml(XML).unwrap();
    assert_eq!(model.variables().len(), 11);
    assert_eq!(model.unit_definitions.units[1].display_units[0].factor, 3.6);
    assert_eq!(
        model.model_structure.outputs.unknowns[3].dependencies,
        Some(vec![1])
    );
    assert_eq!(model.model_structure.outputs.unknowns[0].dependencies, None);
}
