//! The literature's design points (the paper's Table 1: its own points A..F and those of
//! its references \[10\] (MUGA) and \[12\] (PSO-GA)) as typed records, from the repository's
//! `data/literature_points.csv`, compiled in so that every command sees the same table.
//! Their printed objectives come from an unknown road realisation (MODEL.md §3): the
//! experiments re-evaluate the designs on our road and compare those values; the printed
//! ones are kept only to show orders of magnitude.

use std::sync::LazyLock;

/// The seven design variables of Vehicle5Dof, in the order of [`LiteraturePoint::design`].
pub const DESIGN_VARIABLES: [&str; 7] = ["k_ss", "c_ss", "k_s1", "c_s1", "k_s2", "c_s2", "r"];

/// The paper's five objectives, in the order of [`LiteraturePoint::printed`].
pub const PAPER_OBJECTIVES: [&str; 5] = [
    "peak_acc_seat",
    "peak_v_1",
    "peak_v_2",
    "peak_d_1",
    "peak_d_2",
];

/// The CSV as committed in `data/`.
pub const LITERATURE_CSV: &str = include_str!("../../data/literature_points.csv");

/// One published design.
#[derive(Clone, Debug, PartialEq)]
pub struct LiteraturePoint {
    /// The paper's label (`A`, `B1`, `C'1`, `C''4`, `F`, `F'`, ...).
    pub label: String,
    /// Who proposed it: `seed` (the paper), `ref10 MUGA`, `ref12 PSO-GA`.
    pub source: String,
    /// How it was chosen (e.g. "trade-off (peak_acc_seat; peak_v_1)").
    pub found_by: String,
    /// Design variables in [`DESIGN_VARIABLES`] order (N/m, N s/m, m).
    pub design: [f64; 7],
    /// Objectives as printed in the paper, in [`PAPER_OBJECTIVES`] order, on the paper's
    /// (unknown) road.
    pub printed: [f64; 5],
}

/// A named design: values of FMU parameters (the design variables, or any subset of the
/// model's Real parameters), the unit every experiment evaluates.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    /// Name in tables and plots (`C1`, `F'`, `C1 (ours)`, ...).
    pub label: String,
    /// `(parameter, value)` pairs, in a fixed order.
    pub assignments: Vec<(String, f64)>,
}

impl Design {
    /// The values of `names`, in that order, or the first name the design does not set.
    pub fn values_of(&self, names: &[String]) -> Result<Vec<f64>, LiteratureError> {
        names
            .iter()
            .map(|name| {
                self.assignments
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, v)| *v)
                    .ok_or_else(|| LiteratureError::MissingValue {
                        design: self.label.clone(),
                        name: name.clone(),
                    })
            })
            .collect()
    }

    /// The parameter names, in order.
    pub fn names(&self) -> Vec<String> {
        self.assignments.iter().map(|(n, _)| n.clone()).collect()
    }
}

impl LiteraturePoint {
    /// The point as a [`Design`] of the seven design variables.
    pub fn to_design(&self) -> Design {
        Design {
            label: self.label.clone(),
            assignments: DESIGN_VARIABLES
                .iter()
                .map(|n| (*n).to_owned())
                .zip(self.design)
                .collect(),
        }
    }

    /// The printed value of one of the paper's objectives.
    pub fn printed_objective(&self, name: &str) -> Option<f64> {
        PAPER_OBJECTIVES
            .iter()
            .position(|&o| o == name)
            .map(|k| self.printed[k])
    }
}

/// What went wrong with the literature table.
#[derive(Debug, thiserror::Error)]
pub enum LiteratureError {
    /// A label that is not in the table.
    #[error("no literature point is labelled `{label}`; the labels are: {known}")]
    UnknownPoint {
        /// The label asked for.
        label: String,
        /// Every label, comma-separated.
        known: String,
    },
    /// A design lacks a value an evaluation needs.
    #[error("design `{design}` has no value for `{name}`; give every design variable a value")]
    MissingValue {
        /// The design's label.
        design: String,
        /// The missing parameter.
        name: String,
    },
    /// The table does not have the expected shape.
    #[error("the literature table is malformed: {0}")]
    Malformed(String),
}

#[derive(serde::Deserialize)]
struct Row {
    point: String,
    source: String,
    found_by: String,
    k_ss: f64,
    c_ss: f64,
    k_s1: f64,
    c_s1: f64,
    k_s2: f64,
    c_s2: f64,
    r: f64,
    peak_acc_seat: f64,
    peak_d_1: f64,
    peak_d_2: f64,
    peak_v_1: f64,
    peak_v_2: f64,
}

impl From<Row> for LiteraturePoint {
    fn from(row: Row) -> Self {
        LiteraturePoint {
            label: row.point,
            source: row.source,
            found_by: row.found_by,
            design: [
                row.k_ss, row.c_ss, row.k_s1, row.c_s1, row.k_s2, row.c_s2, row.r,
            ],
            printed: [
                row.peak_acc_seat,
                row.peak_v_1,
                row.peak_v_2,
                row.peak_d_1,
                row.peak_d_2,
            ],
        }
    }
}

/// Parses a table in the layout of `data/literature_points.csv`.
pub fn parse_literature(csv_text: &str) -> Result<Vec<LiteraturePoint>, LiteratureError> {
    csv::Reader::from_reader(csv_text.as_bytes())
        .deserialize::<Row>()
        .map(|row| {
            row.map(LiteraturePoint::from)
                .map_err(|e| LiteratureError::Malformed(e.to_string()))
        })
        .collect()
}

static POINTS: LazyLock<Vec<LiteraturePoint>> = LazyLock::new(|| {
    // The table is compiled in and checked by the unit tests: a failure here is a bug in
    // the repository's data file, not a user error.
    parse_literature(LITERATURE_CSV).expect("data/literature_points.csv parses")
});

/// Every literature point, in the table's order.
pub fn literature_points() -> &'static [LiteraturePoint] {
    &POINTS
}

/// The literature point with this label.
pub fn literature_point(label: &str) -> Result<&'static LiteraturePoint, LiteratureError> {
    literature_points()
        .iter()
        .find(|p| p.label == label)
        .ok_or_else(|| LiteratureError::UnknownPoint {
            label: label.to_owned(),
            known: literature_points()
                .iter()
                .map(|p| p.label.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_holds_the_papers_eighteen_points() {
        let points = literature_points();
        assert_eq!(points.len(), 18);
        let f_prime = literature_point("F'").unwrap();
        assert_eq!(f_prime.source, "ref10 MUGA");
        assert_eq!(f_prime.design[0], 144902.0);
        assert_eq!(f_prime.printed_objective("peak_acc_seat"), Some(2.832621));
        assert_eq!(f_prime.printed_objective("peak_d_2"), Some(0.027044));
        assert_eq!(f_prime.printed_objective("peak_v_1"), Some(0.866753));
    }

    #[test]
    fn every_design_lies_within_the_model_bounds() {
        let bounds = [
            (50000.0, 150000.0),
            (1000.0, 4000.0),
            (10000.0, 20000.0),
            (500.0, 2000.0),
            (10000.0, 20000.0),
            (500.0, 2000.0),
            (0.0, 0.5),
        ];
        for point in literature_points() {
            for (value, (lo, hi)) in point.design.iter().zip(bounds) {
                assert!((lo..=hi).contains(value), "{}: {value}", point.label);
            }
        }
    }

    #[test]
    fn a_design_gives_its_values_in_any_order_and_names_a_missing_one() {
        let design = literature_point("C'1").unwrap().to_design();
        let names = ["r".to_owned(), "k_ss".to_owned()];
        assert_eq!(design.values_of(&names).unwrap(), vec![0.49804, 111177.0]);
        let error = design.values_of(&["m_c".to_owned()]).unwrap_err();
        assert!(error.to_string().contains("`m_c`"), "{error}");
    }

    #[test]
    fn an_unknown_label_lists_the_known_ones() {
        let message = literature_point("C5").unwrap_err().to_string();
        assert!(
            message.contains("`C5`") && message.contains("C''4"),
            "{message}"
        );
    }

    #[test]
    fn a_malformed_table_is_refused() {
        let error = parse_literature("point,source\nA,seed\n").unwrap_err();
        assert!(matches!(error, LiteratureError::Malformed(_)));
    }
}
