//! The baseline design of `--improve-on DESIGN`: read from the command line, checked
//! against the run's design variables and bounds, and recorded in the run directory
//! (`baseline.json`) so that `--resume` continues against the same values without
//! evaluating it again.
//!
//! DESIGN is either a `name=value,...` list giving every design variable of the problem,
//! or a label of a designs table: a CSV with a `point` column of labels and one column
//! per design variable (other columns, such as printed objectives, are ignored). The
//! table is the caller's: the literature table for the vehicle, or a `--designs` file.
//! The search and its results are [`crate::optim::improve`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::output::write_json_atomically;
use super::run_dir::{as_map, from_map};
use super::table::{Num, write_table};
use crate::optim::improve::{Baseline, Improvement, Improvements, improvements};
use crate::optim::population::Individual;
use crate::optim::problem::{Problem, in_user_sense};

/// Why a baseline design cannot be used; each message names the fix.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BaselineError {
    /// An entry of a `name=value` list that is not one.
    #[error(
        "`{entry}` in --improve-on is not `name=value`; give every design variable as name=value, separated by commas (e.g. {example}), or a label"
    )]
    Malformed {
        /// The entry.
        entry: String,
        /// `name=value,...` for the problem's variables.
        example: String,
    },
    /// A name that is not a design variable.
    #[error(
        "--improve-on names `{name}`, which is not a design variable{hint}; the design variables are: {known}"
    )]
    UnknownVariable {
        /// The name given.
        name: String,
        /// ` (did you mean `x`?)` or nothing.
        hint: String,
        /// The problem's variables.
        known: String,
    },
    /// A variable given twice.
    #[error("--improve-on gives `{0}` twice; give each design variable once")]
    Repeated(String),
    /// Variables without a value.
    #[error("{design} has no value for {missing}; give every design variable a value")]
    Missing {
        /// `--improve-on` or `design `F'` of <table>`.
        design: String,
        /// The missing variables, comma-separated.
        missing: String,
    },
    /// A value outside the variable's bounds.
    #[error(
        "{design} sets {name} = {value}, outside its bounds [{lower}, {upper}]; the search keeps designs within the bounds, so give a value within them"
    )]
    OutOfBounds {
        /// Where the design came from.
        design: String,
        /// The variable.
        name: String,
        /// The value.
        value: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A label that the table does not have.
    #[error("{origin} has no design labelled `{label}`; the labels are: {known}")]
    UnknownLabel {
        /// The table.
        origin: String,
        /// The label given.
        label: String,
        /// Every label of the table.
        known: String,
    },
    /// A designs table that cannot be read.
    #[error("{origin}: {message}")]
    Table {
        /// The table.
        origin: String,
        /// What is wrong.
        message: String,
    },
}

/// A baseline design as given: its label and its variables in the problem's order.
#[derive(Clone, Debug, PartialEq)]
pub struct BaselineDesign {
    /// The table's label, or `given` for a `name=value` list.
    pub label: String,
    /// The design variables, in the problem's order.
    pub x: Vec<f64>,
}

/// The label of a design given as a `name=value` list.
pub const GIVEN_LABEL: &str = "given";

/// Reads DESIGN (`name=value,...` or a label of `table`, a CSV text named `origin`) as
/// a design of the variables `names` within `bounds`.
pub fn resolve_design(
    design: &str,
    names: &[String],
    bounds: &[(f64, f64)],
    table: (&str, &str),
) -> Result<BaselineDesign, BaselineError> {
    let design = design.trim();
    let (label, values, what) = if design.contains('=') {
        (
            GIVEN_LABEL.to_owned(),
            parse_assignments(design, names)?,
            "--improve-on".to_owned(),
        )
    } else {
        let (text, origin) = table;
        let values = table_design(text, origin, design, names)?;
        (
            design.to_owned(),
            values,
            format!("design `{design}` of {origin}"),
        )
    };
    let x = in_order(&values, names, &what)?;
    for ((name, &value), &(lower, upper)) in names.iter().zip(&x).zip(bounds) {
        if !(lower..=upper).contains(&value) {
            return Err(BaselineError::OutOfBounds {
                design: what,
                name: name.clone(),
                value,
                lower,
                upper,
            });
        }
    }
    Ok(BaselineDesign { label, x })
}

fn parse_assignments(text: &str, names: &[String]) -> Result<Vec<(String, f64)>, BaselineError> {
    let malformed = |entry: &str| BaselineError::Malformed {
        entry: entry.to_owned(),
        example: names
            .iter()
            .take(3)
            .map(|n| format!("{n}=..."))
            .collect::<Vec<_>>()
            .join(","),
    };
    let mut values: Vec<(String, f64)> = Vec::new();
    for entry in text.split(',').map(str::trim) {
        let (name, value) = entry.split_once('=').ok_or_else(|| malformed(entry))?;
        let (name, value) = (name.trim(), value.trim());
        let value: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| malformed(entry))?;
        if !names.iter().any(|n| n == name) {
            return Err(BaselineError::UnknownVariable {
                name: name.to_owned(),
                hint: closest_name(name, names)
                    .map_or_else(String::new, |n| format!(" (did you mean `{n}`?)")),
                known: names.join(", "),
            });
        }
        if values.iter().any(|(n, _)| n == name) {
            return Err(BaselineError::Repeated(name.to_owned()));
        }
        values.push((name.to_owned(), value));
    }
    Ok(values)
}

/// The values of `names` in order, or every name without one.
fn in_order(
    values: &[(String, f64)],
    names: &[String],
    what: &str,
) -> Result<Vec<f64>, BaselineError> {
    let found: Vec<Option<f64>> = names
        .iter()
        .map(|name| values.iter().find(|(n, _)| n == name).map(|(_, v)| *v))
        .collect();
    let missing: Vec<&str> = names
        .iter()
        .zip(&found)
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| n.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(BaselineError::Missing {
            design: what.to_owned(),
            missing: missing.join(", "),
        });
    }
    Ok(found.into_iter().flatten().collect())
}

/// The row labelled `label` of a designs table, as the values of the columns that name
/// one of `names` (the others are ignored).
fn table_design(
    text: &str,
    origin: &str,
    label: &str,
    names: &[String],
) -> Result<Vec<(String, f64)>, BaselineError> {
    let table_error = |message: String| BaselineError::Table {
        origin: origin.to_owned(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| table_error(e.to_string()))?
        .clone();
    let label_column = header.iter().position(|h| h == "point").ok_or_else(|| {
        table_error("no `point` column; name the column of the designs' labels `point`".to_owned())
    })?;
    let mut labels = Vec::new();
    for row in reader.records() {
        let row = row.map_err(|e| table_error(e.to_string()))?;
        let row_label = row.get(label_column).unwrap_or_default();
        if row_label != label {
            labels.push(row_label.to_owned());
            continue;
        }
        let mut values = Vec::new();
        for (name, cell) in header.iter().zip(row.iter()) {
            if !names.iter().any(|n| n == name) {
                continue;
            }
            let value = cell.parse().map_err(|_| {
                table_error(format!("`{label}` has `{cell}` for {name}, not a number"))
            })?;
            values.push((name.to_owned(), value));
        }
        return Ok(values);
    }
    Err(BaselineError::UnknownLabel {
        origin: origin.to_owned(),
        label: label.to_owned(),
        known: labels.join(", "),
    })
}

/// The name of `names` closest to `name` in edit distance, if it is close (at most a
/// third of its length, at least 1).
fn closest_name<'n>(name: &str, names: &'n [String]) -> Option<&'n str> {
    let limit = (name.chars().count() / 3).max(1);
    names
        .iter()
        .map(|n| (edit_distance(name, n), n))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n.as_str())
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diagonal + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// `baseline.json`: the baseline as evaluated, in the user's terms and as the run uses
/// it (`evaluation`, read back by `--resume`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BaselineRecord {
    /// The baseline's label (`given` for a `name=value` list).
    pub label: String,
    /// Design variable names and values.
    #[serde(serialize_with = "as_map", deserialize_with = "from_map")]
    pub design: Vec<(String, f64)>,
    /// Objective names and values, in the user's sense.
    #[serde(serialize_with = "as_map", deserialize_with = "from_map")]
    pub objectives: Vec<(String, f64)>,
    /// The evaluation as the optimizer sees it (objectives all minimised).
    pub evaluation: Baseline,
}

impl BaselineRecord {
    /// The record of `baseline`, evaluated on `problem`.
    pub fn of(baseline: &Baseline, problem: &dyn Problem) -> BaselineRecord {
        let named = |names: Vec<String>, values: Vec<f64>| names.into_iter().zip(values).collect();
        BaselineRecord {
            label: baseline.label.clone(),
            design: named(problem.variable_names(), baseline.x.clone()),
            objectives: named(
                problem.objective_names(),
                in_user_sense(problem, &baseline.objectives),
            ),
            evaluation: baseline.clone(),
        }
    }

    /// Writes it to `path` atomically.
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        write_json_atomically(path, self)
    }

    /// Reads `path`, or `None` when the run has no baseline.
    pub fn read(path: &Path) -> anyhow::Result<Option<BaselineRecord>> {
        use anyhow::Context;
        match std::fs::read_to_string(path) {
            Ok(text) => serde_json::from_str(&text).map(Some).with_context(|| {
                format!(
                    "{} is not a baseline record of this version of mfde",
                    path.display()
                )
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("cannot read {}", path.display())),
        }
    }
}

/// What `run.json` says of a run that improves on a baseline (`improve_on`).
#[derive(Clone, Debug, Serialize)]
pub struct ImprovementSummary {
    /// The baseline as evaluated.
    pub baseline: BaselineRecord,
    /// How many non-dominated designs of the final population dominate the baseline
    /// (the rows of `improvements.csv`).
    pub dominating: usize,
    /// The largest gain in % of each objective over those designs (none when there are
    /// none); each may come from another design.
    #[serde(serialize_with = "as_map")]
    pub best_gain_percent: Vec<(String, f64)>,
    /// When no design dominates the baseline: the closest one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closest: Option<ClosestDesign>,
}

/// The design closest to dominating the baseline.
#[derive(Clone, Debug, Serialize)]
pub struct ClosestDesign {
    /// Design variable names and values.
    #[serde(serialize_with = "as_map")]
    pub design: Vec<(String, f64)>,
    /// Objective names and values, in the user's sense.
    #[serde(serialize_with = "as_map")]
    pub objectives: Vec<(String, f64)>,
    /// Its gain over the baseline in % per objective (negative: worse).
    #[serde(serialize_with = "as_map")]
    pub gain_percent: Vec<(String, f64)>,
    /// The multiplicative epsilon (`crate::optim::improve::epsilon`): `1.03` falls 3 %
    /// short of the baseline in its worst objective.
    pub epsilon: f64,
    /// Whether it meets the problem's own constraints.
    pub feasible: bool,
}

/// A row of `improvements.csv`.
#[derive(Serialize)]
struct ImprovementRow {
    x: Vec<Num>,
    objectives: Vec<Num>,
    gains: Vec<Num>,
    epsilon: Num,
}

/// The header of `improvements.csv`: variables, objectives, `gain_<objective>_pct` and
/// `epsilon`.
fn improvements_header(problem: &dyn Problem) -> Vec<String> {
    let objectives = problem.objective_names();
    let mut header = problem.variable_names();
    header.extend(objectives.iter().cloned());
    header.extend(objectives.iter().map(|o| format!("gain_{o}_pct")));
    header.push("epsilon".to_owned());
    header
}

/// Writes `improvements.csv` (the non-dominated designs of `population` that dominate
/// `baseline` and meet `problem`'s own constraints, one row each; only the header when
/// there are none) and returns what `run.json` says of them ([`summarize`]).
pub fn write_improvements(
    path: &Path,
    problem: &dyn Problem,
    baseline: &BaselineRecord,
    population: &[Individual],
) -> anyhow::Result<ImprovementSummary> {
    let (summary, found) = summarize(problem, baseline, population);
    let rows = found.iter().map(|i| ImprovementRow {
        x: i.x.iter().map(|&v| Num(v)).collect(),
        objectives: in_user_sense(problem, &i.objectives)
            .into_iter()
            .map(Num)
            .collect(),
        gains: i.gains_percent.iter().map(|&v| Num(v)).collect(),
        epsilon: Num(i.epsilon),
    });
    write_table(path, &improvements_header(problem), rows)?;
    Ok(summary)
}

/// What `population` holds against `baseline`: the summary, and the non-dominated
/// designs that dominate the baseline and meet `problem`'s own constraints. `problem` is
/// the problem without the baseline's bounds.
pub fn summarize(
    problem: &dyn Problem,
    baseline: &BaselineRecord,
    population: &[Individual],
) -> (ImprovementSummary, Vec<Improvement>) {
    let base = &baseline.evaluation.objectives;
    let names = problem.objective_names();
    let (found, closest) = match improvements(population, base, problem.n_constraints()) {
        Improvements::Found(found) => (found, None),
        Improvements::NoneFound { closest, feasible } => (
            Vec::new(),
            closest.map(|closest| ClosestDesign {
                design: problem
                    .variable_names()
                    .into_iter()
                    .zip(closest.x)
                    .collect(),
                objectives: names
                    .iter()
                    .cloned()
                    .zip(in_user_sense(problem, &closest.objectives))
                    .collect(),
                gain_percent: names.iter().cloned().zip(closest.gains_percent).collect(),
                epsilon: closest.epsilon,
                feasible,
            }),
        ),
    };
    let best_gain_percent = if found.is_empty() {
        Vec::new()
    } else {
        names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let best = found
                    .iter()
                    .map(|i| i.gains_percent[k])
                    .fold(f64::NEG_INFINITY, f64::max);
                (name.clone(), best)
            })
            .collect()
    };
    let summary = ImprovementSummary {
        baseline: baseline.clone(),
        dominating: found.len(),
        best_gain_percent,
        closest,
    };
    (summary, found)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["k_ss", "c_ss", "r"].map(String::from).to_vec()
    }

    const BOUNDS: [(f64, f64); 3] = [(1.0, 10.0), (1.0, 10.0), (0.0, 0.5)];
    const TABLE: &str =
        "point,source,k_ss,peak_acc_seat,c_ss,r\nA,seed,2,1.5,3,0.25\nB,seed,4,1.5,5,0.1\n";

    fn resolve(design: &str) -> Result<BaselineDesign, BaselineError> {
        resolve_design(design, &names(), &BOUNDS, (TABLE, "the table"))
    }

    #[test]
    fn a_list_is_read_in_the_problems_order() {
        let design = resolve("r=0.5, k_ss=2,c_ss=3.5").unwrap();
        assert_eq!(design.label, GIVEN_LABEL);
        assert_eq!(design.x, [2.0, 3.5, 0.5]);
    }

    #[test]
    fn a_label_takes_the_variables_columns_and_ignores_the_others() {
        let design = resolve("B").unwrap();
        assert_eq!(design.label, "B");
        assert_eq!(design.x, [4.0, 5.0, 0.1]);
    }

    #[test]
    fn bad_designs_say_what_is_wrong() {
        let message = |design: &str| resolve(design).unwrap_err().to_string();
        let unknown = message("C");
        assert!(
            unknown.contains("`C`") && unknown.contains("A, B"),
            "{unknown}"
        );
        let malformed = message("k_ss=2,c_ss");
        assert!(
            malformed.contains("`c_ss`") && malformed.contains("name=value"),
            "{malformed}"
        );
        assert!(message("k_ss=two").contains("`k_ss=two`"));
        let typo = message("k_sss=2,c_ss=3,r=0.1");
        assert!(
            typo.contains("did you mean `k_ss`?") && typo.contains("k_ss, c_ss, r"),
            "{typo}"
        );
        let missing = message("k_ss=2");
        assert!(missing.contains("no value for c_ss, r"), "{missing}");
        let outside = message("k_ss=2,c_ss=3,r=0.7");
        assert!(
            outside.contains("r = 0.7") && outside.contains("[0, 0.5]"),
            "{outside}"
        );
        assert_eq!(
            resolve("k_ss=2,k_ss=3").unwrap_err(),
            BaselineError::Repeated("k_ss".to_owned())
        );
        let no_label = resolve_design("A", &names(), &BOUNDS, ("name,k_ss\nA,1\n", "f.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            no_label.contains("f.csv") && no_label.contains("`point`"),
            "{no_label}"
        );
    }

    #[test]
    fn a_design_of_another_model_lacks_the_variables() {
        let x = ["x1".to_owned()];
        let error = resolve_design("A", &x, &[(0.0, 1.0)], (TABLE, "the table")).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("design `A` of the table has no value for x1"),
            "{error}"
        );
    }
}
