//! The designs scored by the measures vehicle engineers use (docs/MEASURES.md) instead of
//! the paper's peaks, from a Monte Carlo's per-road values ([`super::montecarlo`]): per
//! design and measure the statistics over the roads and the design's rank among the
//! designs by the mean, and, per criterion (ride comfort, front and rear road holding),
//! whether the design that wins by the paper's peak also wins by the field's measures.
//!
//! Every number is a reduction of the Monte Carlo's values: a rank is 1 plus the number
//! of designs with a lower mean (ties share a rank), a winner is a design of rank 1, the
//! rank correlation is Spearman's (Pearson's correlation of the tie-averaged ranks).

use std::path::Path;

use serde::Serialize;

use super::literature::PAPER_OBJECTIVES;

use super::montecarlo::{
    FIELD_OUTPUTS, MonteCarlo, QUANTITIES, SUMMARY_HEADER, SummaryCells, SummaryRow, summarise,
};
use crate::experiment::table::{Cell, write_table};

/// The rattle space (suspension working space): the peak travels, the same measure in
/// the paper and in the field.
pub const RATTLE_SPACE: [&str; 2] = ["peak_d_1", "peak_d_2"];

/// The field's measures, in the order of the tables: ride comfort (ISO 2631-1), road
/// holding (dynamic tyre load, lift-off), rattle space.
pub fn field_measure_names() -> impl Iterator<Item = &'static str> {
    FIELD_OUTPUTS.iter().chain(&RATTLE_SPACE).copied()
}

/// The paper's measures of the same criteria (its seat acceleration and wheel
/// velocities), for the comparison.
pub const PAPER_MEASURES: [&str; 3] = [
    PAPER_OBJECTIVES[0],
    PAPER_OBJECTIVES[1],
    PAPER_OBJECTIVES[2],
];

/// What the paper scores by a peak and the field by other measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    /// What is judged.
    pub name: &'static str,
    /// The paper's measure.
    pub paper: &'static str,
    /// The field's measures of the same.
    pub field: &'static [&'static str],
}

/// Ride comfort and road holding; the rattle space (`peak_d_i`) is the same measure in
/// both, and the crest factor says which comfort measure applies, so neither is one.
pub const CRITERIA: [Criterion; 3] = [
    Criterion {
        name: "ride comfort",
        paper: "peak_acc_seat",
        field: &["awk_seat", "vdv_seat"],
    },
    Criterion {
        name: "front road holding",
        paper: "peak_v_1",
        field: &["dtl_rms_1", "dtl_peak_1", "lift_off_1"],
    },
    Criterion {
        name: "rear road holding",
        paper: "peak_v_2",
        field: &["dtl_rms_2", "dtl_peak_2", "lift_off_2"],
    },
];

/// The crest factor below which ISO 2631-1 (§6.2.1) takes the weighted RMS as the basic
/// measure; above it, the vibration dose value.
pub const CREST_LIMIT: f64 = 9.0;

/// One design's statistics of one measure and its rank among the designs.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasureRow {
    /// The statistics over the roads.
    pub summary: SummaryRow,
    /// 1 + the number of designs with a lower mean (lower is better for every measure).
    pub rank: usize,
}

/// Whether the paper's winner of a criterion is still the winner by one field measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Winner {
    /// The criterion.
    pub criterion: &'static str,
    /// The paper's measure and the designs of rank 1 by its mean.
    pub paper_measure: &'static str,
    pub paper_winners: Vec<String>,
    /// The field's measure and the designs of rank 1 by its mean.
    pub field_measure: &'static str,
    pub field_winners: Vec<String>,
    /// The best rank, by the field's measure, of a paper winner.
    pub paper_winner_rank: usize,
    /// Spearman's rank correlation of the designs' means by the two measures.
    pub rank_correlation: f64,
}

impl Winner {
    /// Whether a paper winner is also a field winner.
    pub fn stays(&self) -> bool {
        self.paper_winner_rank == 1
    }
}

/// The designs by the field's measures.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldMeasures {
    /// Roads of the Monte Carlo.
    pub roads: u32,
    /// Design labels, in the Monte Carlo's order.
    pub designs: Vec<String>,
    /// Measure-major, [`PAPER_MEASURES`] then [`field_measure_names`]; designs in order.
    pub rows: Vec<MeasureRow>,
    /// One per criterion and field measure.
    pub winners: Vec<Winner>,
}

impl FieldMeasures {
    /// The row of `measure` for design `d`.
    pub fn row(&self, measure: &str, d: usize) -> Option<&MeasureRow> {
        self.rows
            .iter()
            .filter(|r| r.summary.quantity == measure)
            .nth(d)
    }

    /// The largest 95 % quantile of the crest factor over the designs.
    pub fn largest_crest_q95(&self) -> f64 {
        self.rows
            .iter()
            .filter(|r| r.summary.quantity == "crest_seat")
            .map(|r| r.summary.quantiles[4])
            .fold(f64::NAN, f64::max)
    }
}

/// Scores every design of `result` by the paper's and the field's measures.
pub fn field_measures(result: &MonteCarlo) -> FieldMeasures {
    let mut rows = Vec::new();
    for measure in PAPER_MEASURES.into_iter().chain(field_measure_names()) {
        rows.extend(ranked(result, measure));
    }
    let mut scored = FieldMeasures {
        roads: result.roads,
        designs: result.designs.clone(),
        rows,
        winners: Vec::new(),
    };
    scored.winners = CRITERIA
        .iter()
        .flat_map(|c| c.field.iter().map(move |f| (c, *f)))
        .map(|(criterion, field)| winner(&scored, criterion, field))
        .collect();
    scored
}

/// Every design's statistics of `measure`, ranked by the mean.
fn ranked(result: &MonteCarlo, measure: &'static str) -> Vec<MeasureRow> {
    let column = QUANTITIES
        .iter()
        .position(|q| *q == measure)
        .expect("every measure is a Monte Carlo quantity");
    let summaries: Vec<SummaryRow> = result
        .designs
        .iter()
        .enumerate()
        .map(|(d, label)| {
            let values = result.successes(d).map(|(_, v)| v[column]).collect();
            summarise(label, measure, values, result.roads as usize)
        })
        .collect();
    let means: Vec<f64> = summaries.iter().map(|s| s.mean).collect();
    summaries
        .into_iter()
        .map(|summary| MeasureRow {
            rank: rank_of(summary.mean, &means),
            summary,
        })
        .collect()
}

/// 1 + how many of `all` are below `value`; a NaN mean (no successful road) ranks last.
fn rank_of(value: f64, all: &[f64]) -> usize {
    if value.is_nan() {
        return all.len();
    }
    1 + all.iter().filter(|&&other| other < value).count()
}

fn winner(scored: &FieldMeasures, criterion: &Criterion, field: &'static str) -> Winner {
    let by = |measure: &str| -> Vec<&MeasureRow> {
        (0..scored.designs.len())
            .filter_map(|d| scored.row(measure, d))
            .collect()
    };
    let (paper, field_rows) = (by(criterion.paper), by(field));
    let winners = |rows: &[&MeasureRow]| -> Vec<String> {
        rows.iter()
            .filter(|r| r.rank == 1)
            .map(|r| r.summary.design.clone())
            .collect()
    };
    let paper_winner_rank = paper
        .iter()
        .zip(&field_rows)
        .filter(|(p, _)| p.rank == 1)
        .map(|(_, f)| f.rank)
        .min()
        .unwrap_or(0);
    let means =
        |rows: &[&MeasureRow]| -> Vec<f64> { rows.iter().map(|r| r.summary.mean).collect() };
    Winner {
        criterion: criterion.name,
        paper_measure: criterion.paper,
        paper_winners: winners(&paper),
        field_measure: field,
        field_winners: winners(&field_rows),
        paper_winner_rank,
        rank_correlation: spearman(&means(&paper), &means(&field_rows)),
    }
}

/// Spearman's rank correlation over the pairs where both values are numbers; NaN when
/// fewer than two pairs or one side is constant.
pub fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (a, b): (Vec<f64>, Vec<f64>) = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .unzip();
    let (ra, rb) = (average_ranks(&a), average_ranks(&b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let covariance: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let spread = |r: &[f64], m: f64| r.iter().map(|x| (x - m).powi(2)).sum::<f64>().sqrt();
    covariance / (spread(&ra, ma) * spread(&rb, mb))
}

/// Ranks 1..=n, ties given the mean of the ranks they span.
fn average_ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let tied = order[start..]
            .iter()
            .take_while(|&&k| values[k] == values[order[start]])
            .count();
        let rank = start as f64 + (tied as f64 + 1.0) / 2.0;
        for &k in &order[start..start + tied] {
            ranks[k] = rank;
        }
        start += tied;
    }
    ranks
}

/// Column names of `measures.csv`: `summary.csv`'s, then the rank.
pub fn measures_header() -> Vec<String> {
    let mut header: Vec<String> = SUMMARY_HEADER.iter().map(|h| (*h).to_owned()).collect();
    header.push("rank".to_owned());
    header
}

/// Writes `measures.csv`: per measure and design, the statistics and the rank (a row is
/// `summary.csv`'s cells followed by the rank).
pub fn write_measures(scored: &FieldMeasures, path: &Path) -> anyhow::Result<()> {
    let rows = scored
        .rows
        .iter()
        .map(|r| (SummaryCells::of(&r.summary), r.rank));
    write_table(path, &measures_header(), rows)
}

/// Column names of `winners.csv`.
pub const WINNERS_HEADER: [&str; 8] = [
    "criterion",
    "paper_measure",
    "paper_winners",
    "field_measure",
    "field_winners",
    "paper_winner_rank",
    "paper_winner_stays",
    "rank_correlation",
];

/// A row of `winners.csv`.
#[derive(Serialize)]
struct WinnerCells<'a> {
    criterion: &'a str,
    paper_measure: &'a str,
    paper_winners: String,
    field_measure: &'a str,
    field_winners: String,
    paper_winner_rank: usize,
    stays: bool,
    rank_correlation: Cell,
}

/// Writes `winners.csv`: per criterion and field measure, the winners by both measures.
pub fn write_winners(scored: &FieldMeasures, path: &Path) -> anyhow::Result<()> {
    let header: Vec<String> = WINNERS_HEADER.iter().map(|h| (*h).to_owned()).collect();
    let rows = scored.winners.iter().map(|w| WinnerCells {
        criterion: w.criterion,
        paper_measure: w.paper_measure,
        paper_winners: w.paper_winners.join("; "),
        field_measure: w.field_measure,
        field_winners: w.field_winners.join("; "),
        paper_winner_rank: w.paper_winner_rank,
        stays: w.stays(),
        rank_correlation: Cell(Some(w.rank_correlation)),
    });
    write_table(path, &header, rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problem::EvalError;

    /// Three designs on two roads; values by [`QUANTITIES`] name.
    fn synthetic() -> MonteCarlo {
        let outcome = |peak_acc: f64, awk: f64, lift_off: f64| {
            let mut values = vec![0.5; QUANTITIES.len()];
            let set = |values: &mut Vec<f64>, name: &str, value: f64| {
                let k = QUANTITIES.iter().position(|q| *q == name).unwrap();
                values[k] = value;
            };
            set(&mut values, "peak_acc_seat", peak_acc);
            set(&mut values, "awk_seat", awk);
            set(&mut values, "lift_off_1", lift_off);
            Ok(values)
        };
        MonteCarlo {
            designs: vec!["A".into(), "B".into(), "C".into()],
            first_road: 1,
            roads: 2,
            outcomes: vec![
                // road 1: A, B, C
                outcome(1.0, 0.30, 0.0),
                outcome(2.0, 0.20, 0.0),
                outcome(3.0, 0.40, 0.1),
                // road 2: A, B, C (C failed)
                outcome(1.2, 0.32, 0.0),
                outcome(2.2, 0.22, 0.0),
                Err(EvalError {
                    message: "diverged".into(),
                }),
            ],
        }
    }

    #[test]
    fn ranks_follow_the_means_and_ties_share_a_rank() {
        let scored = field_measures(&synthetic());
        let awk: Vec<(f64, usize)> = (0..3)
            .map(|d| {
                let row = scored.row("awk_seat", d).unwrap();
                (row.summary.mean, row.rank)
            })
            .collect();
        assert!((awk[0].0 - 0.31).abs() < 1e-15 && (awk[1].0 - 0.21).abs() < 1e-15);
        assert_eq!(awk.iter().map(|a| a.1).collect::<Vec<_>>(), [2, 1, 3]);
        let c = scored.row("awk_seat", 2).unwrap();
        assert_eq!((c.summary.roads, c.summary.failed), (1, 1));
        let lift: Vec<usize> = (0..3)
            .map(|d| scored.row("lift_off_1", d).unwrap().rank)
            .collect();
        assert_eq!(lift, [1, 1, 3], "A and B tie at 0");
    }

    #[test]
    fn the_peak_winner_loses_when_a_field_measure_prefers_another_design() {
        let scored = field_measures(&synthetic());
        let comfort = scored
            .winners
            .iter()
            .find(|w| w.field_measure == "awk_seat")
            .unwrap();
        assert_eq!(comfort.paper_winners, ["A"]);
        assert_eq!(comfort.field_winners, ["B"]);
        assert_eq!(comfort.paper_winner_rank, 2);
        assert!(!comfort.stays());
        // peak means 1.1, 2.1, 3.0 against awk means 0.31, 0.21, 0.40: ranks 1 2 3 vs 2 1 3.
        assert!((comfort.rank_correlation - 0.5).abs() < 1e-12);
        let lift = scored
            .winners
            .iter()
            .find(|w| w.field_measure == "lift_off_1")
            .unwrap();
        assert_eq!(
            lift.paper_winners,
            ["A", "B", "C"],
            "peak_v_1 is 0.5 for all"
        );
        assert!(lift.stays());
        assert_eq!(
            scored.winners.len(),
            CRITERIA.iter().map(|c| c.field.len()).sum::<usize>()
        );
    }

    #[test]
    fn spearman_is_one_for_the_same_order_and_minus_one_for_the_reverse() {
        let near = |rho: f64, expected: f64| (rho - expected).abs() < 1e-12;
        assert!(near(spearman(&[1.0, 2.0, 3.0], &[10.0, 20.0, 30.0]), 1.0));
        assert!(near(spearman(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]), -1.0));
        // Only the pairs where both are numbers count: (1, 30), (3, 10).
        assert!(near(
            spearman(&[1.0, 2.0, 3.0], &[30.0, f64::NAN, 10.0]),
            -1.0
        ));
        assert_eq!(average_ranks(&[5.0, 1.0, 5.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
        assert!(spearman(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
    }
}
