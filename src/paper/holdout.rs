//! The hold-out validation of designs (issue 13, item 7): designs chosen on some roads
//! (a robust run's trade-off point, tuned on the mean over roads 1-16; a single-road
//! run's; the paper's F and F') driven over roads none of them was tuned on (by default
//! `road_seed = 1001..=2000`) through the Monte Carlo's road-by-road evaluation
//! ([`super::montecarlo`]), and judged in the paper's five peaks: per design and
//! objective the mean, sd and 95 % quantile, for every ordered pair the fraction of
//! roads on which one dominates the other, and how the standard error of an `n`-road
//! mean falls with `n`, which says whether 16 optimisation roads are enough.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::literature::{Design, LiteratureError, PAPER_OBJECTIVES, literature_point};
use super::montecarlo::{
    self, DominanceRow, HORIZON, MonteCarlo, QUANTITIES, SummaryRow, summarise,
};
use crate::experiment::plots::{self, LinePanel, LineSeriesData, PALETTE, PlotError};
use crate::experiment::run_dir::{read_chosen_design, require_finished};
use crate::experiment::table::{Cell, write_table};
use crate::optim::statistics::{StandardError, standard_error};

/// The first hold-out road: past the robust preset's roads 1-16 and the Monte Carlo's
/// usual 1..=1000.
pub const DEFAULT_FIRST_ROAD: u32 = 1001;

/// Hold-out roads by default (seeds 1001..=2000).
pub const DEFAULT_ROADS: u32 = 1000;

/// Roads per mean for which the standard error is reported; 16 is the robust preset's.
pub const ROADS_PER_MEAN: [usize; 7] = [1, 2, 4, 8, 16, 32, 64];

/// The robust preset's number of roads, the row the summary comments on.
pub const ROBUST_ROADS: usize = 16;

/// The paper's points the hold-out compares by default.
pub const DEFAULT_LITERATURE: &str = "F,F'";

/// The objective values a run saw for its trade-off design (on its own roads), to set
/// beside the hold-out means.
#[derive(Clone, Debug, PartialEq)]
pub struct TunedObjectives {
    /// The design's label.
    pub design: String,
    /// Objective names as the run wrote them, and values.
    pub values: Vec<(String, f64)>,
}

/// The trade-off design of the run directory `dir` (its `tradeoff.json`), labelled, and
/// the objective values the run saw for it. The run must have finished
/// ([`require_finished`]): an unfinished run's trade-off design is refused.
pub fn run_design(label: &str, dir: &Path) -> anyhow::Result<(Design, TunedObjectives)> {
    let chosen = read_chosen_design(dir)?;
    require_finished(dir)?;
    Ok((
        Design {
            label: label.to_owned(),
            assignments: chosen.design,
        },
        TunedObjectives {
            design: label.to_owned(),
            values: chosen.objectives,
        },
    ))
}

/// The literature points of a comma-separated list of labels (`F,F'`), in its order;
/// an empty list names none.
pub fn literature_designs(labels: &str) -> Result<Vec<Design>, LiteratureError> {
    labels
        .split(',')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| literature_point(l).map(|p| p.to_design()))
        .collect()
}

/// The first label that two designs share, if any.
pub fn repeated_label(designs: &[Design]) -> Option<&str> {
    designs.iter().enumerate().find_map(|(k, d)| {
        designs[..k]
            .iter()
            .any(|e| e.label == d.label)
            .then_some(d.label.as_str())
    })
}

/// Index of each of [`PAPER_OBJECTIVES`] in the Monte Carlo's [`QUANTITIES`].
fn quantity_index(objective: &str) -> usize {
    QUANTITIES
        .iter()
        .position(|q| *q == objective)
        .expect("every paper objective is a Monte Carlo quantity")
}

/// One design's successful values of one objective, in road order.
pub fn objective_values(result: &MonteCarlo, design: usize, objective: &str) -> Vec<f64> {
    let k = quantity_index(objective);
    result.successes(design).map(|(_, v)| v[k]).collect()
}

/// Per design (outer) and objective (inner, [`PAPER_OBJECTIVES`] order): the statistics
/// over the hold-out roads.
pub fn holdout_summary(result: &MonteCarlo) -> Vec<SummaryRow> {
    let mut rows = Vec::with_capacity(result.designs.len() * PAPER_OBJECTIVES.len());
    for (d, label) in result.designs.iter().enumerate() {
        for objective in PAPER_OBJECTIVES {
            let values = objective_values(result, d, objective);
            rows.push(summarise(label, objective, values, result.roads as usize));
        }
    }
    rows
}

/// The standard error of one design's `n`-road mean of one objective.
#[derive(Clone, Debug, PartialEq)]
pub struct StandardErrorRow {
    /// Design label.
    pub design: String,
    /// One of [`PAPER_OBJECTIVES`].
    pub objective: &'static str,
    /// The objective's mean over all hold-out roads.
    pub mean: f64,
    /// Both estimates for `n` roads per mean.
    pub error: StandardError,
}

impl StandardErrorRow {
    /// The formula's estimate in % of the mean.
    pub fn formula_percent(&self) -> f64 {
        100.0 * self.error.formula / self.mean
    }

    /// The blocks' estimate in % of the mean.
    pub fn empirical_percent(&self) -> f64 {
        100.0 * self.error.empirical / self.mean
    }
}

/// For every design, objective and n in [`ROADS_PER_MEAN`]: the standard error of the
/// n-road mean, by formula and from disjoint blocks of consecutive hold-out roads,
/// relative to the mean of `summary` ([`holdout_summary`] of `result`).
pub fn standard_errors(result: &MonteCarlo, summary: &[SummaryRow]) -> Vec<StandardErrorRow> {
    let mut rows = Vec::new();
    for (d, label) in result.designs.iter().enumerate() {
        for objective in PAPER_OBJECTIVES {
            let values = objective_values(result, d, objective);
            let mean = summary
                .iter()
                .find(|s| &s.design == label && s.quantity == objective)
                .map_or(f64::NAN, |s| s.mean);
            rows.extend(ROADS_PER_MEAN.map(|n| StandardErrorRow {
                design: label.clone(),
                objective,
                mean,
                error: standard_error(&values, n),
            }));
        }
    }
    rows
}

/// For the first design against every other, objective and n in [`ROADS_PER_MEAN`]:
/// the standard error of the n-road mean of the per-road difference `first - other`
/// (on the roads both ran, in road order), relative to the first design's mean. The
/// optimisation compares designs on the same roads (common random numbers), so this,
/// not the standard error of one design's mean, is the noise in its decisions. The
/// rows' `design` is `first - other`.
pub fn paired_standard_errors(
    result: &MonteCarlo,
    summary: &[SummaryRow],
) -> Vec<StandardErrorRow> {
    let Some(first) = result.designs.first() else {
        return Vec::new();
    };
    let mut rows = Vec::new();
    for (other, label) in result.designs.iter().enumerate().skip(1) {
        for objective in PAPER_OBJECTIVES {
            let k = quantity_index(objective);
            let differences: Vec<f64> = result
                .road_seeds()
                .filter_map(
                    |road| match (result.outcome(road, 0), result.outcome(road, other)) {
                        (Ok(a), Ok(b)) => Some(a[k] - b[k]),
                        _ => None,
                    },
                )
                .collect();
            let mean = summary
                .iter()
                .find(|s| &s.design == first && s.quantity == objective)
                .map_or(f64::NAN, |s| s.mean);
            rows.extend(ROADS_PER_MEAN.map(|n| StandardErrorRow {
                design: format!("{first} - {label}"),
                objective,
                mean,
                error: standard_error(&differences, n),
            }));
        }
    }
    rows
}

/// Per objective, the design with the smallest mean and the one with the smallest
/// 95 % quantile (ties: the first design).
#[derive(Clone, Debug, PartialEq)]
pub struct Best {
    /// One of [`PAPER_OBJECTIVES`].
    pub objective: &'static str,
    /// Label of the design with the lowest mean.
    pub mean: String,
    /// Label of the design with the lowest 95 % quantile.
    pub q95: String,
}

/// The best design per objective by mean and by 95 % quantile. Only designs that ran on
/// every road compete: statistics without a design's failed roads would flatter it
/// (issue 13, item 6), so a design that failed anywhere is reported, never ranked.
pub fn best_per_objective(summary: &[SummaryRow]) -> Vec<Best> {
    let lowest = |objective: &str, key: fn(&SummaryRow) -> f64| {
        summary
            .iter()
            .filter(|s| s.quantity == objective && s.failed == 0 && key(s).is_finite())
            .min_by(|a, b| key(a).total_cmp(&key(b)))
            .map_or_else(|| "-".to_owned(), |s| s.design.clone())
    };
    PAPER_OBJECTIVES
        .iter()
        .map(|&objective| Best {
            objective,
            mean: lowest(objective, |s| s.mean),
            q95: lowest(objective, |s| s.quantiles[4]),
        })
        .collect()
}

/// How many objectives each design is best in, `(design, by mean, by q95)`, in design
/// order.
pub fn best_counts(designs: &[String], best: &[Best]) -> Vec<(String, usize, usize)> {
    designs
        .iter()
        .map(|d| {
            let by_mean = best.iter().filter(|b| &b.mean == d).count();
            let by_q95 = best.iter().filter(|b| &b.q95 == d).count();
            (d.clone(), by_mean, by_q95)
        })
        .collect()
}

/// Everything the hold-out writes, computed once.
pub struct HoldoutReport<'a> {
    /// The road runs.
    pub result: &'a MonteCarlo,
    /// [`holdout_summary`].
    pub summary: Vec<SummaryRow>,
    /// Every ordered pair; the `peaks` fraction is the one that counts here.
    pub dominance: Vec<DominanceRow>,
    /// [`standard_errors`].
    pub standard_errors: Vec<StandardErrorRow>,
    /// [`paired_standard_errors`].
    pub paired_errors: Vec<StandardErrorRow>,
    /// [`best_per_objective`].
    pub best: Vec<Best>,
    /// The runs' own objective values of their designs ([`HoldoutReport::with_tuned`]).
    pub tuned: Vec<TunedObjectives>,
}

impl<'a> HoldoutReport<'a> {
    /// Computes every table of `result`.
    pub fn new(result: &'a MonteCarlo) -> HoldoutReport<'a> {
        let summary = holdout_summary(result);
        HoldoutReport {
            result,
            dominance: result.dominance(),
            standard_errors: standard_errors(result, &summary),
            paired_errors: paired_standard_errors(result, &summary),
            best: best_per_objective(&summary),
            summary,
            tuned: Vec::new(),
        }
    }

    /// Adds the runs' own objective values, for the section that compares them with
    /// the hold-out means.
    pub fn with_tuned(mut self, tuned: Vec<TunedObjectives>) -> HoldoutReport<'a> {
        self.tuned = tuned;
        self
    }
}

/// Writes `holdout.csv`, `summary.csv`, `summary.md`, `dominance.csv`,
/// `standard_error.csv`, `paired_standard_error.csv` and `holdout.svg` into `directory`.
pub fn write_holdout(report: &HoldoutReport<'_>, directory: &Path) -> anyhow::Result<()> {
    montecarlo::write_values(report.result, &directory.join(files::VALUES))?;
    montecarlo::write_summary_csv(&report.summary, &directory.join(files::SUMMARY))?;
    montecarlo::write_dominance(&report.dominance, &directory.join(files::DOMINANCE))?;
    write_standard_errors(
        &report.standard_errors,
        &directory.join(files::STANDARD_ERROR),
    )?;
    write_standard_errors(
        &report.paired_errors,
        &directory.join(files::PAIRED_STANDARD_ERROR),
    )?;
    crate::experiment::output::write_atomically(&directory.join(files::SUMMARY_MD), |out| {
        out.write_all(holdout_markdown(report).as_bytes())
    })?;
    plots::write_svg(&directory.join(files::FIGURE), &holdout_svg(report)?)?;
    Ok(())
}

/// A row of `designs.csv`: the label and the design's values.
#[derive(Serialize)]
struct DesignCells<'a> {
    point: &'a str,
    values: Vec<Cell>,
}

/// Writes the designs as evaluated to `designs.csv`, in `mfde montecarlo`'s designs
/// layout (`point`, then one column per parameter of the first design), so that
/// `mfde holdout --designs` or `mfde montecarlo --designs` can rerun them.
pub fn write_designs(designs: &[Design], path: &Path) -> anyhow::Result<()> {
    let names = designs.first().map(Design::names).unwrap_or_default();
    let mut header = vec!["point".to_owned()];
    header.extend(names.iter().cloned());
    let rows = designs
        .iter()
        .map(|d| {
            Ok(DesignCells {
                point: &d.label,
                values: d
                    .values_of(&names)?
                    .into_iter()
                    .map(|v| Cell(Some(v)))
                    .collect(),
            })
        })
        .collect::<Result<Vec<_>, LiteratureError>>()?;
    write_table(path, &header, rows)
}

/// File names of the hold-out directory.
pub mod files {
    /// The designs as evaluated, in `mfde montecarlo --designs`' layout.
    pub const DESIGNS: &str = "designs.csv";
    /// Every design's values on every road (`montecarlo.csv`'s layout).
    pub const VALUES: &str = "holdout.csv";
    /// Statistics per design and objective.
    pub const SUMMARY: &str = "summary.csv";
    /// The summary, dominance and standard-error tables for reading.
    pub const SUMMARY_MD: &str = "summary.md";
    /// Dominance fractions per ordered pair.
    pub const DOMINANCE: &str = "dominance.csv";
    /// Standard error of the n-road mean.
    pub const STANDARD_ERROR: &str = "standard_error.csv";
    /// Standard error of the n-road mean difference from the first design.
    pub const PAIRED_STANDARD_ERROR: &str = "paired_standard_error.csv";
    /// Means and 5-95 % ranges relative to the first design.
    pub const FIGURE: &str = "holdout.svg";
}

/// Column names of `standard_error.csv`.
pub const STANDARD_ERROR_HEADER: [&str; 9] = [
    "design",
    "objective",
    "roads_per_mean",
    "blocks",
    "mean",
    "se_formula",
    "se_blocks",
    "se_formula_percent",
    "se_blocks_percent",
];

/// A row of `standard_error.csv`.
#[derive(Serialize)]
struct StandardErrorCells<'a> {
    design: &'a str,
    objective: &'a str,
    roads_per_mean: usize,
    blocks: usize,
    mean: Cell,
    formula: Cell,
    empirical: Cell,
    formula_percent: Cell,
    empirical_percent: Cell,
}

fn write_standard_errors(rows: &[StandardErrorRow], path: &Path) -> anyhow::Result<()> {
    let header: Vec<String> = STANDARD_ERROR_HEADER
        .iter()
        .map(|h| (*h).to_owned())
        .collect();
    let finite = |v: f64| Cell(v.is_finite().then_some(v));
    let rows = rows.iter().map(|r| StandardErrorCells {
        design: &r.design,
        objective: r.objective,
        roads_per_mean: r.error.n,
        blocks: r.error.blocks,
        mean: finite(r.mean),
        formula: finite(r.error.formula),
        empirical: finite(r.error.empirical),
        formula_percent: finite(r.formula_percent()),
        empirical_percent: finite(r.empirical_percent()),
    });
    write_table(path, &header, rows)
}

/// A number for a Markdown table: 4 significant digits, `-` when undefined.
fn number(v: f64) -> String {
    if !v.is_finite() {
        return "-".to_owned();
    }
    let magnitude = if v == 0.0 {
        0.0
    } else {
        v.abs().log10().floor()
    };
    let decimals = (3.0 - magnitude).clamp(0.0, 12.0) as usize;
    format!("{v:.decimals$}")
}

/// A percentage for a Markdown table.
fn percent(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2} %")
    } else {
        "-".to_owned()
    }
}

/// `summary.md`: what was run, the statistics, the best designs, the dominance matrix
/// and the standard-error table of the first design.
pub fn holdout_markdown(report: &HoldoutReport<'_>) -> String {
    let result = report.result;
    let mut text = format!(
        "# Hold-out validation: {} designs on random roads {}..={}\n\n\
         Each road is one {HORIZON} s run from rest (docs/MODEL.md §2.1); the objectives are \
         the paper's five peaks. None of these roads is one a design was tuned on \
         (the optimisation uses road 1, the robust preset roads 1-16). See docs/ROBUST.md.\n\n",
        result.designs.len(),
        result.first_road,
        result.road_seeds().end()
    );
    statistics_section(&mut text, report);
    tuned_section(&mut text, report);
    best_section(&mut text, report);
    dominance_section(&mut text, report);
    standard_error_section(&mut text, report);
    text
}

fn statistics_section(text: &mut String, report: &HoldoutReport<'_>) {
    let first = report.result.designs.first().map_or("", String::as_str);
    let _ = writeln!(
        text,
        "## Statistics per design and objective\n\n\
         Mean, sample sd and 95 % quantile (numpy's linear definition) over the roads; \
         `mean / {first}` is the mean relative to the first design's.\n\n\
         | design | objective | roads | failed | mean | sd | q95 | mean / {first} |\n\
         |---|---|---:|---:|---:|---:|---:|---:|"
    );
    for s in &report.summary {
        let reference = report
            .summary
            .iter()
            .find(|r| r.design == first && r.quantity == s.quantity)
            .map_or(f64::NAN, |r| r.mean);
        let _ = writeln!(
            text,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            s.design,
            s.quantity,
            s.roads,
            s.failed,
            number(s.mean),
            number(s.sd),
            number(s.quantiles[4]),
            number(s.mean / reference)
        );
    }
    text.push('\n');
}

/// The runs' objective values (on the roads they were tuned on) beside the hold-out
/// means: how far a run's own figures are from what the design does on new roads. A
/// run objective is matched to the paper objective its name contains (`peak_v_1`, or a
/// statistic of it such as `mean(peak_v_1)`); others are left out.
fn tuned_section(text: &mut String, report: &HoldoutReport<'_>) {
    if report.tuned.is_empty() {
        return;
    }
    text.push_str(
        "## The runs' own values against the hold-out\n\nEach run's objective values of its \
         trade-off design, on the roads it was tuned on, beside the design's mean on the \
         hold-out roads; a ratio above 1 means the run's figures were optimistic.\n\n\
         | design | run objective | run value | hold-out mean | hold-out / run |\n\
         |---|---|---:|---:|---:|\n",
    );
    for tuned in &report.tuned {
        for (name, value) in &tuned.values {
            let Some(objective) = PAPER_OBJECTIVES.iter().find(|o| name.contains(*o)) else {
                continue;
            };
            let mean = report
                .summary
                .iter()
                .find(|s| s.design == tuned.design && s.quantity == *objective)
                .map_or(f64::NAN, |s| s.mean);
            let _ = writeln!(
                text,
                "| {} | {name} | {} | {} | {} |",
                tuned.design,
                number(*value),
                number(mean),
                number(mean / value)
            );
        }
    }
    text.push('\n');
}

fn best_section(text: &mut String, report: &HoldoutReport<'_>) {
    text.push_str(
        "## Best design per objective\n\nAmong the designs that ran on every road (a design \
         with failed roads is not ranked: its statistics would leave its worst roads out).\n\n\
         | objective | lowest mean | lowest q95 |\n|---|---|---|\n",
    );
    for b in &report.best {
        let _ = writeln!(text, "| {} | {} | {} |", b.objective, b.mean, b.q95);
    }
    text.push('\n');
}

fn dominance_section(text: &mut String, report: &HoldoutReport<'_>) {
    let designs = &report.result.designs;
    text.push_str(
        "## Dominance in the five peaks\n\nFraction of the roads (on which both ran) on \
         which the row's design dominates the column's.\n\n| dominates → |",
    );
    for d in designs {
        let _ = write!(text, " {d} |");
    }
    text.push_str("\n|---|");
    text.push_str(&"---:|".repeat(designs.len()));
    text.push('\n');
    for a in designs {
        let _ = write!(text, "| {a} |");
        for b in designs {
            let cell = report
                .dominance
                .iter()
                .find(|r| &r.a == a && &r.b == b)
                .map_or_else(|| "-".to_owned(), |r| format!("{:.3}", r.peaks));
            let _ = write!(text, " {cell} |");
        }
        text.push('\n');
    }
    text.push('\n');
}

fn standard_error_section(text: &mut String, report: &HoldoutReport<'_>) {
    let Some(first) = report.result.designs.first() else {
        return;
    };
    let rows: Vec<&StandardErrorRow> = report
        .standard_errors
        .iter()
        .filter(|r| &r.design == first)
        .collect();
    let _ = writeln!(
        text,
        "## Standard error of an n-road mean ({first})\n\n\
         The robust objective is the mean of a peak over n roads; its standard error, in % \
         of the hold-out mean, is shown as sd/sqrt(n) (formula) and as the sd of the means \
         of disjoint blocks of n consecutive hold-out roads (blocks; `-` for fewer than two \
         blocks). Every design's values are in `standard_error.csv`.\n"
    );
    text.push_str("| n |");
    for objective in PAPER_OBJECTIVES {
        let _ = write!(text, " {objective} formula | {objective} blocks |");
    }
    text.push_str("\n|---:|");
    text.push_str(&"---:|".repeat(2 * PAPER_OBJECTIVES.len()));
    text.push('\n');
    for n in ROADS_PER_MEAN {
        let _ = write!(text, "| {n} |");
        for objective in PAPER_OBJECTIVES {
            let row = rows
                .iter()
                .find(|r| r.objective == objective && r.error.n == n);
            let (formula, blocks) = row.map_or((f64::NAN, f64::NAN), |r| {
                (r.formula_percent(), r.empirical_percent())
            });
            let _ = write!(text, " {} | {} |", percent(formula), percent(blocks));
        }
        text.push('\n');
    }
    paired_section(text, report, first);
    let paired: Vec<&StandardErrorRow> = report.paired_errors.iter().collect();
    let _ = writeln!(text, "\n{}", robust_roads_verdict(&rows, &paired));
}

fn paired_section(text: &mut String, report: &HoldoutReport<'_>, first: &str) {
    if report.paired_errors.is_empty() {
        return;
    }
    let _ = write!(
        text,
        "\n### Standard error of an n-road mean difference from {first}\n\n\
         Designs are compared on the same roads, so what decides a comparison is the noise \
         of the mean per-road difference, in % of {first}'s mean (formula). It is smaller \
         than one design's where a road moves both designs alike, and not much smaller where \
         it does not (a peak hit at another instant). All values, blocks included, are in \
         `paired_standard_error.csv`.\n\n| difference | objective |"
    );
    for n in ROADS_PER_MEAN {
        let _ = write!(text, " n = {n} |");
    }
    text.push_str("\n|---|---|");
    text.push_str(&"---:|".repeat(ROADS_PER_MEAN.len()));
    text.push('\n');
    for pair in report.paired_errors.chunks(ROADS_PER_MEAN.len()) {
        let _ = write!(text, "| {} | {} |", pair[0].design, pair[0].objective);
        for row in pair {
            let _ = write!(text, " {} |", percent(row.formula_percent()));
        }
        text.push('\n');
    }
}

/// Two sentences on the robust preset's 16 roads: the largest standard error of a
/// 16-road mean over the objectives, and of a 16-road mean difference from the first
/// design, both in % of the mean.
fn robust_roads_verdict(rows: &[&StandardErrorRow], paired: &[&StandardErrorRow]) -> String {
    let worst = |rows: &[&StandardErrorRow], n: usize| {
        rows.iter()
            .filter(|r| r.error.n == n)
            .map(|r| r.formula_percent())
            .fold(f64::NAN, f64::max)
    };
    let mut text = format!(
        "With n = {ROBUST_ROADS} roads, the largest standard error of one design's mean over \
         the five objectives is {} of the mean (formula; halving it takes four times the \
         roads)",
        percent(worst(rows, ROBUST_ROADS))
    );
    if paired.is_empty() {
        text.push('.');
    } else {
        let _ = write!(
            text,
            "; that of a mean difference between two designs on the same {ROBUST_ROADS} roads \
             is at most {}.",
            percent(worst(paired, ROBUST_ROADS))
        );
    }
    text
}

/// The figure: per objective (x), each design's mean (markers joined by a line per
/// design) and its 5-95 % range (a vertical bar), all relative to the first design's
/// mean. Why this figure: the five peaks have three units and magnitudes from 0.02 m to
/// 3 m/s^2, so only ratios share one axis; a per-road scatter of 1000 roads times four
/// designs is a cloud, while mean and range say at a glance which design is lower and by
/// how much compared with the road-to-road spread.
pub fn holdout_svg(report: &HoldoutReport<'_>) -> Result<String, PlotError> {
    let designs = &report.result.designs;
    let reference: Vec<f64> = PAPER_OBJECTIVES
        .iter()
        .map(|&o| {
            report
                .summary
                .iter()
                .find(|s| s.quantity == o)
                .map_or(f64::NAN, |s| s.mean)
        })
        .collect();
    let mut series = Vec::new();
    for (d, label) in designs.iter().enumerate() {
        let color = PALETTE[d % PALETTE.len()];
        let offset = 0.08 * (d as f64 - (designs.len() as f64 - 1.0) / 2.0);
        let rows = report.summary.iter().filter(|s| &s.design == label);
        let mut means = Vec::new();
        for (k, s) in rows.enumerate() {
            let x = (k + 1) as f64 + offset;
            means.push((x, s.mean / reference[k]));
            series.push(LineSeriesData {
                legend: String::new(),
                color,
                points: vec![
                    (x, s.quantiles[0] / reference[k]),
                    (x, s.quantiles[4] / reference[k]),
                ],
            });
        }
        series.push(LineSeriesData {
            legend: label.clone(),
            color,
            points: means,
        });
    }
    let objectives: Vec<String> = PAPER_OBJECTIVES.iter().map(|o| (*o).to_owned()).collect();
    let panel = LinePanel {
        title: format!(
            "Hold-out roads {}..={}: mean (line) and 5-95 % range (bars), relative to {}'s mean",
            report.result.first_road,
            report.result.road_seeds().end(),
            designs.first().map_or("", String::as_str)
        ),
        x_label: "objective".to_owned(),
        y_label: "value / first design's mean".to_owned(),
        series,
        x_categories: objectives,
    };
    plots::line_svg(&panel, (1100, 650))
}

/// A few lines for the terminal: the best designs by mean and by q95 and the dominance
/// fractions of every pair.
pub fn console_summary(report: &HoldoutReport<'_>) -> String {
    let counts = best_counts(&report.result.designs, &report.best);
    let objectives = PAPER_OBJECTIVES.len();
    let tally = |pick: fn(&(String, usize, usize)) -> usize| {
        counts
            .iter()
            .filter(|c| pick(c) > 0)
            .map(|c| format!("{} in {} of {objectives}", c.0, pick(c)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let designs = &report.result.designs;
    // Beyond a handful of designs every pair is a long list: keep the first design's.
    let all_pairs = designs.len() <= CONSOLE_ALL_PAIRS;
    let scope = if all_pairs {
        String::new()
    } else {
        format!(
            ", pairs with {} only; every pair in dominance.csv",
            designs[0]
        )
    };
    let mut text = format!(
        "lowest mean: {}\nlowest q95:  {}\ndominance in the five peaks (fraction of roads{scope}):\n",
        tally(|c| c.1),
        tally(|c| c.2)
    );
    for r in &report.dominance {
        if all_pairs || r.a == designs[0] || r.b == designs[0] {
            let _ = writeln!(text, "  {} dominates {}: {:.3}", r.a, r.b, r.peaks);
        }
    }
    text
}

/// Up to this many designs the terminal shows every ordered pair's dominance fraction.
const CONSOLE_ALL_PAIRS: usize = 5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problem::EvalError;

    /// Two designs on four roads; B is 10 % higher in every peak, and fails on road 4.
    fn synthetic() -> MonteCarlo {
        let v = |p: f64| vec![-p, p, p, 2.0 * p, 3.0 * p, 4.0 * p, 5.0 * p];
        let mut outcomes = Vec::new();
        for road in 0..4 {
            let p = 1.0 + f64::from(road);
            outcomes.push(Ok(v(p)));
            outcomes.push(if road == 3 {
                Err(EvalError {
                    message: "diverged".into(),
                })
            } else {
                Ok(v(1.1 * p))
            });
        }
        MonteCarlo {
            designs: vec!["A".into(), "B".into()],
            first_road: 1001,
            roads: 4,
            outcomes,
        }
    }

    #[test]
    fn the_summary_covers_the_five_peaks_and_counts_failures() {
        let result = synthetic();
        let summary = holdout_summary(&result);
        assert_eq!(summary.len(), 10);
        let a_v1 = &summary[1];
        assert_eq!((a_v1.design.as_str(), a_v1.quantity), ("A", "peak_v_1"));
        assert_eq!(a_v1.mean, 5.0, "2 x (1 + 2 + 3 + 4) / 4");
        let b_d2 = &summary[9];
        assert_eq!((b_d2.quantity, b_d2.roads, b_d2.failed), ("peak_d_2", 3, 1));
        // B's three successful roads have lower peaks than A's four, but a design that
        // failed on a road is not ranked.
        assert!(b_d2.mean < summary[4].mean);
        let best = best_per_objective(&summary);
        assert!(best.iter().all(|b| b.mean == "A" && b.q95 == "A"));
        assert_eq!(
            best_counts(&result.designs, &best),
            vec![("A".to_owned(), 5, 5), ("B".to_owned(), 0, 0)]
        );
    }

    #[test]
    fn standard_errors_cover_every_design_objective_and_n() {
        let result = synthetic();
        let rows = standard_errors(&result, &holdout_summary(&result));
        assert_eq!(rows.len(), 2 * 5 * ROADS_PER_MEAN.len());
        let a_acc_2 = rows
            .iter()
            .find(|r| r.design == "A" && r.objective == "peak_acc_seat" && r.error.n == 2)
            .unwrap();
        // Values 1, 2, 3, 4: blocks (1, 2), (3, 4) with means 1.5 and 3.5.
        assert_eq!(a_acc_2.mean, 2.5);
        assert_eq!(a_acc_2.error.blocks, 2);
        assert!((a_acc_2.error.empirical - 2f64.sqrt()).abs() < 1e-15);
        assert!((a_acc_2.empirical_percent() - 100.0 * 2f64.sqrt() / 2.5).abs() < 1e-12);
        let a_acc_64 = rows
            .iter()
            .find(|r| r.design == "A" && r.objective == "peak_acc_seat" && r.error.n == 64)
            .unwrap();
        assert_eq!(a_acc_64.error.blocks, 0);
        assert!(a_acc_64.empirical_percent().is_nan());
    }

    #[test]
    fn paired_differences_skip_failed_roads_and_are_relative_to_the_first_design() {
        let result = synthetic();
        let rows = paired_standard_errors(&result, &holdout_summary(&result));
        assert_eq!(rows.len(), 5 * ROADS_PER_MEAN.len());
        let acc_1 = &rows[0];
        assert_eq!(
            (acc_1.design.as_str(), acc_1.objective),
            ("A - B", "peak_acc_seat")
        );
        // Differences -0.1, -0.2, -0.3 on roads 1001-1003 (B failed on 1004).
        assert_eq!(acc_1.error.blocks, 3);
        assert!((acc_1.error.formula - 0.1).abs() < 1e-12);
        assert_eq!(acc_1.mean, 2.5);
    }

    #[test]
    fn the_markdown_and_the_figure_render() {
        let result = synthetic();
        let report = HoldoutReport::new(&result).with_tuned(vec![TunedObjectives {
            design: "A".into(),
            values: vec![("mean(peak_v_1)".into(), 4.0), ("rms_acc".into(), 1.0)],
        }]);
        let text = holdout_markdown(&report);
        assert!(
            text.contains("| A | mean(peak_v_1) | 4.000 | 5.000 | 1.250 |"),
            "{text}"
        );
        assert!(!text.contains("rms_acc"), "{text}");
        assert!(text.contains("roads 1001..=1004"), "{text}");
        assert!(text.contains("| A | - | 1.000 |"), "{text}");
        assert!(text.contains("With n = 16 roads"), "{text}");
        assert!(text.contains("| A - B | peak_v_1 |"), "{text}");
        assert!(holdout_svg(&report).unwrap().contains("peak_d_2"));
        let console = console_summary(&report);
        assert!(console.contains("A in 5 of 5"), "{console}");
        assert!(console.contains("A dominates B: 1.000"), "{console}");
    }
}
