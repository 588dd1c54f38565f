//! The Monte Carlo check of the paper's Figures 6 and 11: every design driven over the
//! random roads `road_seed = 1..=N` (MODEL.md §2.1, one 5 s run each, read in one large
//! step from the FMU's running aggregates), with per-road extremes of the seat
//! acceleration, the five peak objectives and the field's measures (docs/MEASURES.md,
//! scored by [`super::measures`]), summary statistics per design and, for each ordered
//! pair of designs, the fraction of roads on which one dominates the other.
//! It is also the one home of the road-by-road evaluation for any range of seeds, which
//! the hold-out validation ([`super::holdout`]) runs on roads 1001..=2000.
//!
//! Jobs are ordered road-major (all designs on road 1, then road 2, ...): the FMU caches
//! the generated road per instance, so consecutive jobs on one worker mostly reuse it.

use std::path::Path;

use serde::Serialize;

use super::literature::{Design, LiteratureError, PAPER_OBJECTIVES};
use crate::experiment::plots::{self, Marker, PALETTE, PlotError, ScatterPanel};
use crate::experiment::pool::{Aggregate, Evaluator, FmuPool, Plan, PlanError, Probe, Settable};
use crate::experiment::table::{Cell, write_table};
use crate::fmi::{Fmu, ModelDescription};
use crate::optim::parallel::join;
use crate::optim::population::dominates;
use crate::optim::problem::EvalError;

/// The field's measures the FMU reports as running aggregates (docs/MEASURES.md), read
/// with the paper's peaks; [`super::measures`] scores the designs by them.
pub const FIELD_OUTPUTS: [&str; 9] = [
    "awk_seat",
    "vdv_seat",
    "crest_seat",
    "dtl_rms_1",
    "dtl_rms_2",
    "dtl_peak_1",
    "dtl_peak_2",
    "lift_off_1",
    "lift_off_2",
];

/// Outputs read per road and design, in this order: the extremes of the seat
/// acceleration, the paper's five peaks ([`PAPER_OBJECTIVES`]), then the
/// [`FIELD_OUTPUTS`] (the W_k filter is on, the FMU's default).
pub const QUANTITIES: [&str; 16] = concatenated(
    &["min_acc_seat", "max_acc_seat"],
    &PAPER_OBJECTIVES,
    &FIELD_OUTPUTS,
);

/// `a`, `b` and `c` one after the other, as a constant.
const fn concatenated<const N: usize>(
    a: &[&'static str],
    b: &[&'static str],
    c: &[&'static str],
) -> [&'static str; N] {
    assert!(a.len() + b.len() + c.len() == N, "the lengths add up");
    let mut all = [""; N];
    let mut i = 0;
    while i < N {
        all[i] = if i < a.len() {
            a[i]
        } else if i < a.len() + b.len() {
            b[i - a.len()]
        } else {
            c[i - a.len() - b.len()]
        };
        i += 1;
    }
    all
}

/// Horizon of every road run, s (MODEL.md §3).
pub const HORIZON: f64 = 5.0;

/// The largest road seed, `i32::MAX` (`road_seed` is an FMI Integer). The road seeds
/// the commands drive are 0 to this, one rule for all of them: the Monte Carlo's and
/// the hold-out's roads (`--roads`, `--first-road`) and `mfde response --road
/// random:SEED`.
pub const MAX_ROAD_SEED: i32 = i32::MAX;

/// Parameters the Monte Carlo sets itself; a design may not set them.
pub const RESERVED: [&str; 2] = ["road_seed", "road_type"];

/// Why the Monte Carlo cannot run.
#[derive(Debug, thiserror::Error)]
pub enum MonteCarloError {
    /// The designs file has no `point` column.
    #[error(
        "{origin}: no `point` column; the first row must name the designs' label column `point`"
    )]
    NoLabelColumn {
        /// The file.
        origin: String,
    },
    /// The CSV could not be read.
    #[error("{origin}: {message}")]
    Csv {
        /// The file.
        origin: String,
        /// What went wrong.
        message: String,
    },
    /// A numeric column that names nothing in the model.
    #[error(
        "{origin}: column `{column}` is not a design variable: {reason}. Rename it to one of the model's Real parameters, or remove it"
    )]
    UnknownDesignVariable {
        /// The file.
        origin: String,
        /// The column.
        column: String,
        /// Why (the model lookup's message, with "did you mean").
        reason: String,
    },
    /// A column the experiment sets itself.
    #[error(
        "{origin}: column `{column}` is set by the Monte Carlo itself (one road per seed); remove it"
    )]
    Reserved {
        /// The file.
        origin: String,
        /// The column.
        column: String,
    },
    /// A design variable cell that is not a number.
    #[error("{origin}: design `{design}`, column `{column}`: `{value}` is not a number")]
    NotANumber {
        /// The file.
        origin: String,
        /// The row's label.
        design: String,
        /// The column.
        column: String,
        /// The cell.
        value: String,
    },
    /// Two designs with one label.
    #[error("{origin}: the label `{label}` appears twice; labels must be unique")]
    DuplicateLabel {
        /// The file.
        origin: String,
        /// The label.
        label: String,
    },
    /// Nothing to do.
    #[error("{0}")]
    Empty(&'static str),
    /// Road seeds past the model's Integer range.
    #[error(
        "road seeds {first}..={last} go past {max}, the largest `road_seed` (an FMI Integer); lower the first road or the number of roads"
    )]
    RoadSeedRange {
        /// The first seed.
        first: u32,
        /// The last seed asked for.
        last: u64,
        /// The largest seed the model takes.
        max: i32,
    },
    /// The designs do not all set the same parameters.
    #[error(transparent)]
    Design(#[from] LiteratureError),
    /// The evaluation plan was refused.
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// Reads a designs table: a `point` column with the labels, and columns named after the
/// model's Real parameters. Columns naming a model output (e.g. the printed objectives
/// of `data/literature_points.csv`) and non-numeric text columns (`source`, `found_by`)
/// are ignored; a numeric column naming nothing in the model is an error.
pub fn parse_designs(
    text: &str,
    origin: &str,
    model: &ModelDescription,
) -> Result<Vec<Design>, MonteCarloError> {
    let csv_error = |e: csv::Error| MonteCarloError::Csv {
        origin: origin.to_owned(),
        message: e.to_string(),
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(str::to_owned)
        .collect();
    let rows: Vec<csv::StringRecord> = reader
        .records()
        .collect::<Result<_, _>>()
        .map_err(csv_error)?;
    let label_column =
        header
            .iter()
            .position(|h| h == "point")
            .ok_or_else(|| MonteCarloError::NoLabelColumn {
                origin: origin.to_owned(),
            })?;
    let columns = design_columns(&header, &rows, label_column, origin, model)?;
    let mut designs: Vec<Design> = Vec::with_capacity(rows.len());
    for row in &rows {
        let design = design_of(row, label_column, &columns, &header, origin)?;
        if designs.iter().any(|d| d.label == design.label) {
            return Err(MonteCarloError::DuplicateLabel {
                origin: origin.to_owned(),
                label: design.label,
            });
        }
        designs.push(design);
    }
    if designs.is_empty() {
        return Err(MonteCarloError::Empty(
            "the designs file has no rows; add one row per design",
        ));
    }
    Ok(designs)
}

/// Indices of the columns that hold design variables.
fn design_columns(
    header: &[String],
    rows: &[csv::StringRecord],
    label_column: usize,
    origin: &str,
    model: &ModelDescription,
) -> Result<Vec<usize>, MonteCarloError> {
    let mut columns = Vec::new();
    for (k, name) in header.iter().enumerate() {
        if k == label_column {
            continue;
        }
        if RESERVED.contains(&name.as_str()) {
            return Err(MonteCarloError::Reserved {
                origin: origin.to_owned(),
                column: name.clone(),
            });
        }
        let numeric = rows
            .iter()
            .all(|r| r.get(k).is_some_and(|v| v.parse::<f64>().is_ok()));
        if is_design_column(name, numeric, model).map_err(|reason| unknown(origin, name, reason))? {
            columns.push(k);
        }
    }
    if columns.is_empty() {
        return Err(MonteCarloError::Empty(
            "the designs file has no design-variable column; name columns after the model's parameters (k_ss, c_ss, ...)",
        ));
    }
    Ok(columns)
}

/// Whether a column holds a design variable (`Ok(true)`), is to be ignored (`Ok(false)`:
/// a model output, or text), or is a numeric column the model cannot take (`Err`).
fn is_design_column(name: &str, numeric: bool, model: &ModelDescription) -> Result<bool, String> {
    use crate::fmi::model_description::{Causality, VariableType};
    match model.variable(name) {
        Ok(v) if v.causality == Causality::Output => Ok(false),
        Ok(v) if v.causality == Causality::Parameter && v.kind() == VariableType::Real => Ok(true),
        _ if !numeric => Ok(false),
        Ok(v) => Err(format!(
            "it is a {:?} variable of type {:?}, not a Real parameter",
            v.causality,
            v.kind()
        )),
        Err(e) => Err(e.to_string()),
    }
}

fn unknown(origin: &str, column: &str, reason: String) -> MonteCarloError {
    MonteCarloError::UnknownDesignVariable {
        origin: origin.to_owned(),
        column: column.to_owned(),
        reason,
    }
}

fn design_of(
    row: &csv::StringRecord,
    label_column: usize,
    columns: &[usize],
    header: &[String],
    origin: &str,
) -> Result<Design, MonteCarloError> {
    let label = row.get(label_column).unwrap_or_default().to_owned();
    let assignments = columns
        .iter()
        .map(|&k| {
            let cell = row.get(k).unwrap_or_default();
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .map(|v| (header[k].clone(), v))
                .ok_or_else(|| MonteCarloError::NotANumber {
                    origin: origin.to_owned(),
                    design: label.clone(),
                    column: header[k].clone(),
                    value: cell.to_owned(),
                })
        })
        .collect::<Result<_, _>>()?;
    Ok(Design { label, assignments })
}

/// Every road run of every design.
#[derive(Clone, Debug, PartialEq)]
pub struct MonteCarlo {
    /// Design labels, in input order.
    pub designs: Vec<String>,
    /// The first road's seed: the roads are `first_road..first_road + roads`.
    pub first_road: u32,
    /// Number of roads.
    pub roads: u32,
    /// Road-major: road `r`, design `d` at `(r - first_road) * designs.len() + d`;
    /// values in [`QUANTITIES`] order.
    pub outcomes: Vec<Result<Vec<f64>, EvalError>>,
}

/// Runs every design on the `roads` roads from seed `first_road` on, with `threads`
/// workers (0 = all cores). The results do not depend on the thread count.
pub fn run_monte_carlo(
    fmu: &Fmu,
    designs: &[Design],
    first_road: u32,
    roads: u32,
    threads: usize,
) -> Result<MonteCarlo, MonteCarloError> {
    let work = MonteCarloJobs::new(fmu, designs, first_road, roads)?;
    let pool = FmuPool::new(fmu, work.plan.clone(), threads)?;
    Ok(work.evaluate(&pool))
}

/// The evaluations of a Monte Carlo, for any [`Evaluator`] that follows `plan` (the
/// in-process pool of [`run_monte_carlo`], or other processes).
#[derive(Clone, Debug)]
pub struct MonteCarloJobs {
    /// One evaluation: the designs' parameters, then `road_seed`.
    pub plan: Plan,
    /// Road-major: every design on the first road, then on the next, ...
    pub jobs: Vec<Vec<f64>>,
    designs: Vec<String>,
    first_road: u32,
    roads: u32,
}

impl MonteCarloJobs {
    /// Every design of `designs` on roads `first_road..first_road + roads`.
    pub fn new(
        fmu: &Fmu,
        designs: &[Design],
        first_road: u32,
        roads: u32,
    ) -> Result<MonteCarloJobs, MonteCarloError> {
        let first = designs.first().ok_or(MonteCarloError::Empty(
            "no designs to evaluate; give at least one",
        ))?;
        if roads == 0 {
            return Err(MonteCarloError::Empty("--roads must be at least 1"));
        }
        let last = u64::from(first_road) + u64::from(roads) - 1;
        if last > MAX_ROAD_SEED as u64 {
            return Err(MonteCarloError::RoadSeedRange {
                first: first_road,
                last,
                max: MAX_ROAD_SEED,
            });
        }
        let names = first.names();
        let design_values = designs
            .iter()
            .map(|d| d.values_of(&names))
            .collect::<Result<Vec<_>, _>>()?;
        let jobs: Vec<Vec<f64>> = (first_road..=last as u32)
            .flat_map(|road| {
                design_values.iter().map(move |values| {
                    let mut job = values.clone();
                    job.push(f64::from(road));
                    job
                })
            })
            .collect();
        Ok(MonteCarloJobs {
            plan: road_plan(fmu.model_description(), &names)?,
            jobs,
            designs: designs.iter().map(|d| d.label.clone()).collect(),
            first_road,
            roads,
        })
    }

    /// Runs the evaluations on `evaluator`.
    pub fn evaluate(&self, evaluator: &dyn Evaluator) -> MonteCarlo {
        MonteCarlo {
            designs: self.designs.clone(),
            first_road: self.first_road,
            roads: self.roads,
            // Road by road: every design on one road stays on one worker, whose FMU
            // instance then generates that road once.
            outcomes: evaluator.evaluate_in_groups(&self.jobs, self.designs.len()),
        }
    }
}

/// The plan of one road run: the design's parameters then `road_seed` per job, the
/// random road, the [`QUANTITIES`] read from the FMU after one step to [`HORIZON`].
fn road_plan(model: &ModelDescription, names: &[String]) -> Result<Plan, PlanError> {
    let mut inputs = names
        .iter()
        .map(|n| Settable::parameter_for(model, n, "design variable"))
        .collect::<Result<Vec<_>, _>>()?;
    inputs.push(Settable::parameter(model, "road_seed")?);
    let probes = QUANTITIES
        .iter()
        .map(|q| Probe::output(model, q, Aggregate::Fmu))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Plan {
        fixed: vec![(Settable::parameter(model, "road_type")?, 0.0)],
        inputs,
        probes,
        start_time: 0.0,
        stop_time: HORIZON,
        step: HORIZON,
    })
}

/// Statistics of one quantity of one design over the roads.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// Design label.
    pub design: String,
    /// `max_acc_seat` or `-min_acc_seat` (both positive, lower is better).
    pub quantity: &'static str,
    /// Roads evaluated successfully.
    pub roads: usize,
    /// Roads whose evaluation failed.
    pub failed: usize,
    /// Mean, m/s^2.
    pub mean: f64,
    /// Sample standard deviation (n - 1), m/s^2.
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// Quantiles 5, 25, 50, 75, 95 % (linear interpolation between order statistics).
    pub quantiles: [f64; 5],
    /// Largest value.
    pub max: f64,
}

/// Probabilities of [`SummaryRow::quantiles`].
pub const QUANTILE_LEVELS: [f64; 5] = [0.05, 0.25, 0.5, 0.75, 0.95];

/// How often design `a` dominates design `b` over the roads both ran on.
#[derive(Clone, Debug, PartialEq)]
pub struct DominanceRow {
    /// The dominating design.
    pub a: String,
    /// The dominated design.
    pub b: String,
    /// Roads on which both evaluations succeeded.
    pub roads: usize,
    /// Fraction of those roads on which `a` dominates `b` in (`max_acc_seat`,
    /// `-min_acc_seat`).
    pub envelope: f64,
    /// Fraction on which `a` dominates `b` in the five peak objectives.
    pub peaks: f64,
}

impl MonteCarlo {
    /// The road seeds, in order.
    pub fn road_seeds(&self) -> std::ops::RangeInclusive<u32> {
        self.first_road..=self.first_road + (self.roads - 1)
    }

    /// The outcome of one design on one road (`road` in [`Self::road_seeds`]).
    pub fn outcome(&self, road: u32, design: usize) -> &Result<Vec<f64>, EvalError> {
        &self.outcomes[(road - self.first_road) as usize * self.designs.len() + design]
    }

    /// The designs at `indices` (in that order) on the same roads, with their outcomes.
    pub fn subset(&self, indices: &[usize]) -> MonteCarlo {
        let outcomes = self
            .road_seeds()
            .flat_map(|road| indices.iter().map(move |&d| self.outcome(road, d).clone()))
            .collect();
        MonteCarlo {
            designs: indices.iter().map(|&d| self.designs[d].clone()).collect(),
            first_road: self.first_road,
            roads: self.roads,
            outcomes,
        }
    }

    /// The successful outcomes of one design, with their road, in road order.
    pub fn successes(&self, design: usize) -> impl Iterator<Item = (u32, &[f64])> + '_ {
        self.road_seeds().filter_map(move |road| {
            self.outcome(road, design)
                .as_ref()
                .ok()
                .map(|v| (road, v.as_slice()))
        })
    }

    /// Per design: statistics of `max_acc_seat` and of `-min_acc_seat`.
    pub fn summary(&self) -> Vec<SummaryRow> {
        type Quantity = (&'static str, fn(&[f64]) -> f64);
        let quantities: [Quantity; 2] = [("max_acc_seat", |v| v[1]), ("-min_acc_seat", |v| -v[0])];
        let mut rows = Vec::with_capacity(2 * self.designs.len());
        for (d, label) in self.designs.iter().enumerate() {
            for (quantity, pick) in quantities {
                let values: Vec<f64> = self.successes(d).map(|(_, v)| pick(v)).collect();
                rows.push(summarise(label, quantity, values, self.roads as usize));
            }
        }
        rows
    }

    /// Every ordered pair of distinct designs.
    pub fn dominance(&self) -> Vec<DominanceRow> {
        let n = self.designs.len();
        let mut rows = Vec::with_capacity(n * n.saturating_sub(1));
        for a in 0..n {
            for b in (0..n).filter(|&b| b != a) {
                rows.push(self.dominance_of(a, b));
            }
        }
        rows
    }

    fn dominance_of(&self, a: usize, b: usize) -> DominanceRow {
        let (mut roads, mut envelope, mut peaks) = (0usize, 0usize, 0usize);
        for road in self.road_seeds() {
            let (Ok(va), Ok(vb)) = (self.outcome(road, a), self.outcome(road, b)) else {
                continue;
            };
            roads += 1;
            envelope += usize::from(dominates(&[va[1], -va[0]], &[vb[1], -vb[0]]));
            peaks += usize::from(dominates(&va[2..7], &vb[2..7]));
        }
        let fraction = |count: usize| {
            if roads == 0 {
                f64::NAN
            } else {
                count as f64 / roads as f64
            }
        };
        DominanceRow {
            a: self.designs[a].clone(),
            b: self.designs[b].clone(),
            roads,
            envelope: fraction(envelope),
            peaks: fraction(peaks),
        }
    }
}

/// The statistics of one quantity's successful values out of `total` roads.
pub fn summarise(
    design: &str,
    quantity: &'static str,
    mut values: Vec<f64>,
    total: usize,
) -> SummaryRow {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    SummaryRow {
        design: design.to_owned(),
        quantity,
        roads: n,
        failed: total - n,
        mean: mean(&values),
        sd: sample_sd(&values),
        min: values.first().copied().unwrap_or(f64::NAN),
        quantiles: QUANTILE_LEVELS.map(|p| quantile(&values, p)),
        max: values.last().copied().unwrap_or(f64::NAN),
    }
}

pub use crate::optim::statistics::quantile;
use crate::optim::statistics::{mean, sample_sd};

/// Writes `montecarlo.csv`, `summary.csv`, `summary.md`, `dominance.csv` and
/// `montecarlo.svg` (all designs) into `directory`.
pub fn write_monte_carlo(result: &MonteCarlo, directory: &Path) -> anyhow::Result<()> {
    // The files are independent: the per-road values (18,000 rows for 1000 roads) and
    // the plot, the largest, are written side by side with the statistics.
    let ((values, plot), statistics) = join(
        || {
            join(
                || write_values(result, &directory.join("montecarlo.csv")),
                || {
                    let all: Vec<usize> = (0..result.designs.len()).collect();
                    let title = format!(
                        "Seat acceleration extremes on {} random roads",
                        result.roads
                    );
                    plots::write_svg(
                        &directory.join("montecarlo.svg"),
                        &monte_carlo_svg(result, &all, &title)?,
                    )
                },
            )
        },
        || -> anyhow::Result<()> {
            let summary = result.summary();
            write_summary_csv(&summary, &directory.join("summary.csv"))?;
            crate::experiment::output::write_atomically(&directory.join("summary.md"), |out| {
                out.write_all(summary_markdown(result, &summary).as_bytes())
            })?;
            write_dominance(&result.dominance(), &directory.join("dominance.csv"))
        },
    );
    values?;
    plot?;
    statistics
}

/// A row of `montecarlo.csv`: one design on one road; a failed evaluation has empty
/// values and the FMU's message.
#[derive(Serialize)]
struct ValuesRow<'a> {
    road: u32,
    design: &'a str,
    values: Vec<Cell>,
    error: &'a str,
}

/// Writes every design's [`QUANTITIES`] on every road (`montecarlo.csv`'s layout).
pub fn write_values(result: &MonteCarlo, path: &Path) -> anyhow::Result<()> {
    let mut header = vec!["road".to_owned(), "design".to_owned()];
    header.extend(QUANTITIES.iter().map(|q| (*q).to_owned()));
    header.push("error".to_owned());
    let rows = result.road_seeds().flat_map(|road| {
        result
            .designs
            .iter()
            .enumerate()
            .map(move |(d, label)| match result.outcome(road, d) {
                Ok(values) => ValuesRow {
                    road,
                    design: label,
                    values: values.iter().map(|&v| Cell(Some(v))).collect(),
                    error: "",
                },
                Err(error) => ValuesRow {
                    road,
                    design: label,
                    values: vec![Cell(None); QUANTITIES.len()],
                    error: &error.message,
                },
            })
    });
    write_table(path, &header, rows)
}

/// Column names of `summary.csv`.
pub const SUMMARY_HEADER: [&str; 13] = [
    "design", "quantity", "roads", "failed", "mean", "sd", "min", "q05", "q25", "median", "q75",
    "q95", "max",
];

/// A row of `summary.csv`; the first columns of `measures.csv` ([`super::measures`]).
#[derive(Serialize)]
pub(crate) struct SummaryCells<'a> {
    design: &'a str,
    quantity: &'a str,
    roads: usize,
    failed: usize,
    mean: Cell,
    sd: Cell,
    min: Cell,
    quantiles: [Cell; 5],
    max: Cell,
}

/// Writes summary rows in `summary.csv`'s layout ([`SUMMARY_HEADER`]).
pub fn write_summary_csv(summary: &[SummaryRow], path: &Path) -> anyhow::Result<()> {
    let header: Vec<String> = SUMMARY_HEADER.iter().map(|h| (*h).to_owned()).collect();
    write_table(path, &header, summary.iter().map(SummaryCells::of))
}

impl<'a> SummaryCells<'a> {
    /// The cells of one summary row.
    pub(crate) fn of(s: &'a SummaryRow) -> Self {
        SummaryCells {
            design: &s.design,
            quantity: s.quantity,
            roads: s.roads,
            failed: s.failed,
            mean: Cell(Some(s.mean)),
            sd: Cell(Some(s.sd)),
            min: Cell(Some(s.min)),
            quantiles: s.quantiles.map(|q| Cell(Some(q))),
            max: Cell(Some(s.max)),
        }
    }
}

/// Column names of `dominance.csv`.
pub const DOMINANCE_HEADER: [&str; 5] = [
    "design_a",
    "design_b",
    "roads",
    "a_dominates_b_envelope",
    "a_dominates_b_peaks",
];

/// A row of `dominance.csv`.
#[derive(Serialize)]
struct DominanceCells<'a> {
    design_a: &'a str,
    design_b: &'a str,
    roads: usize,
    envelope: Cell,
    peaks: Cell,
}

/// Writes dominance rows in `dominance.csv`'s layout ([`DOMINANCE_HEADER`]).
pub fn write_dominance(rows: &[DominanceRow], path: &Path) -> anyhow::Result<()> {
    let header: Vec<String> = DOMINANCE_HEADER.iter().map(|h| (*h).to_owned()).collect();
    let rows = rows.iter().map(|r| DominanceCells {
        design_a: &r.a,
        design_b: &r.b,
        roads: r.roads,
        envelope: Cell(Some(r.envelope)),
        peaks: Cell(Some(r.peaks)),
    });
    write_table(path, &header, rows)
}

/// The summary as a Markdown table (values in m/s^2, 3 decimals).
pub fn summary_markdown(result: &MonteCarlo, summary: &[SummaryRow]) -> String {
    let mut text = format!(
        "# Monte Carlo: {} designs on random roads {}..={}\n\n\
         Per design, statistics over the roads of the largest seat acceleration \
         (`max_acc_seat`) and of the largest deceleration (`-min_acc_seat`), m/s^2; \
         each road is one {HORIZON} s run from rest (docs/MODEL.md §2.1).\n\n\
         | design | quantity | roads | failed | mean | sd | min | q05 | median | q95 | max |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        result.designs.len(),
        result.first_road,
        result.road_seeds().end()
    );
    let f = |v: f64| {
        if v.is_finite() {
            format!("{v:.3}")
        } else {
            "-".to_owned()
        }
    };
    for s in summary {
        text.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            s.design,
            s.quantity,
            s.roads,
            s.failed,
            f(s.mean),
            f(s.sd),
            f(s.min),
            f(s.quantiles[0]),
            f(s.quantiles[2]),
            f(s.quantiles[4]),
            f(s.max)
        ));
    }
    text
}

/// Figures 6 and 11: per road, the maximum (filled) and minimum (open) seat
/// acceleration of each selected design; `title` gets the marker key appended.
pub fn monte_carlo_svg(
    result: &MonteCarlo,
    designs: &[usize],
    title: &str,
) -> Result<String, PlotError> {
    let mut layers = Vec::with_capacity(2 * designs.len());
    for (k, &d) in designs.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let label = &result.designs[d];
        let extremes: Vec<(f64, f64, f64)> = result
            .successes(d)
            .map(|(road, v)| (f64::from(road), v[0], v[1]))
            .collect();
        let max: Vec<(f64, f64)> = extremes.iter().map(|&(r, _, hi)| (r, hi)).collect();
        let min: Vec<(f64, f64)> = extremes.iter().map(|&(r, lo, _)| (r, lo)).collect();
        // One legend entry per design; the title explains filled and open markers.
        layers.push(plots::plain_layer(label, color, Marker::Dot, 2, &max));
        layers.push(plots::plain_layer("", color, Marker::Ring, 2, &min));
    }
    let panel = ScatterPanel {
        title: format!("{title} (filled: max, open: min)"),
        x_label: "road (road_seed)".to_owned(),
        y_label: plots::axis_label("acc_seat extremes", Some("m/s^2")),
        layers,
    };
    plots::scatter_svg(&panel, (1100, 650))
}

/// Selects designs by label, in the order given.
pub fn design_indices(result: &MonteCarlo, labels: &[&str]) -> Vec<usize> {
    labels
        .iter()
        .filter_map(|l| result.designs.iter().position(|d| d == l))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let sorted = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&sorted, 0.0), 1.0);
        assert_eq!(quantile(&sorted, 0.5), 3.0);
        assert_eq!(quantile(&sorted, 0.95), 4.8);
        assert_eq!(quantile(&sorted, 1.0), 5.0);
        assert!(quantile(&[], 0.5).is_nan());
    }

    fn synthetic() -> MonteCarlo {
        // Road-major: (road 1: A, B), (road 2: A, B), (road 3: A failed, B).
        let v = |lo: f64, hi: f64, p: f64| {
            let mut values = vec![lo, hi, p, p, p, p, p];
            values.resize(QUANTITIES.len(), 0.25);
            values
        };
        MonteCarlo {
            designs: vec!["A".into(), "B".into()],
            first_road: 1,
            roads: 3,
            outcomes: vec![
                Ok(v(-1.0, 1.0, 1.0)),
                Ok(v(-2.0, 2.0, 2.0)),
                Ok(v(-3.0, 1.0, 1.0)),
                Ok(v(-2.0, 2.0, 2.0)),
                Err(EvalError {
                    message: "diverged".into(),
                }),
                Ok(v(-1.0, 1.0, 1.0)),
            ],
        }
    }

    #[test]
    fn dominance_counts_only_roads_where_both_ran() {
        let rows = synthetic().dominance();
        assert_eq!(rows.len(), 2);
        let a_over_b = &rows[0];
        assert_eq!((a_over_b.a.as_str(), a_over_b.b.as_str()), ("A", "B"));
        assert_eq!(a_over_b.roads, 2);
        assert_eq!(
            a_over_b.envelope, 0.5,
            "road 1 only: road 2 has a deeper minimum"
        );
        assert_eq!(a_over_b.peaks, 1.0);
        assert_eq!(rows[1].envelope, 0.0);
    }

    #[test]
    fn a_subset_keeps_each_designs_outcomes_on_each_road() {
        let all = synthetic();
        let b = all.subset(&[1]);
        assert_eq!(b.designs, ["B"]);
        assert_eq!(b.roads, 3);
        for road in all.road_seeds() {
            assert_eq!(b.outcome(road, 0), all.outcome(road, 1));
        }
        let swapped = all.subset(&[1, 0]);
        assert_eq!(swapped.outcome(3, 1), all.outcome(3, 0));
        assert!(swapped.outcome(3, 1).is_err());
    }

    #[test]
    fn summary_uses_minus_the_minimum_and_counts_failures() {
        let summary = synthetic().summary();
        let a_min = summary
            .iter()
            .find(|s| s.design == "A" && s.quantity == "-min_acc_seat")
            .unwrap();
        assert_eq!((a_min.roads, a_min.failed), (2, 1));
        assert_eq!(a_min.mean, 2.0);
        assert_eq!((a_min.min, a_min.max), (1.0, 3.0));
        assert!((a_min.sd - 2f64.sqrt()).abs() < 1e-15);
    }
}
