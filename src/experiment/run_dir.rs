//! The output directory of `mfde optimize`, written atomically file by file (through
//! [`crate::experiment::output`]) so that a reader or a crash never sees half a file:
//!
//! - `run.json`: [`RunRecord`]: configuration, seed, mfde version, FMU path and GUID,
//!   timings, evaluation and failure counts with the first failure messages;
//! - `config.toml`: the effective experiment configuration (FMU runs; read by `--resume`);
//! - `front.csv`: the final population, first front first: design variables and
//!   objectives by name, `rank` (0 = non-dominated), `crowding`;
//! - `population.csv`: every generation's population after survival (generation 0 is
//!   the evaluated initial sample): `generation`, `individual`, variables, objectives,
//!   `rank`, `crowding`; 80 x 241 rows for the paper runs. Failed evaluations have empty
//!   objective cells;
//! - `history.csv`: one row per generation: evaluations, failures, `F`, diversity, the
//!   fuzzy controller's memberships and rule firing strengths, hypervolume, elapsed
//!   seconds (cumulative across resumes);
//! - `tradeoff.json`: the trade-off point of the final first front ([`super::tradeoff`]);
//! - `front.svg`: the final population in the plane of the first two objectives, first
//!   front coloured, trade-off point marked; `history.svg`: F, diversity and
//!   hypervolume over the generations ([`super::plots`]);
//! - `checkpoint.json`: the runner's state, every `checkpoint_every` generations, on
//!   Ctrl-C and at the end; `--resume <dir>` continues from it.
//!
//! On resume, the rows of `history.csv` and `population.csv` up to the checkpoint's
//! generation are kept and the later ones replaced, so a resumed run's files equal an
//! uninterrupted run's (elapsed times aside).

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Serialize;

use super::fmu_problem::FailureLog;
use super::plots::{
    FrontPlot, HistoryPoint, NamedPoint, axis_label, front_plot_svg, history_plot_svg, write_svg,
};
use super::tradeoff::{Tradeoff, tradeoff_point};
use crate::experiment::output::{ensure_directory, write_csv_atomically, write_json_atomically};
use crate::optim::fuzzy::{FuzzyState, INPUT_SETS};
use crate::optim::observer::GenerationSnapshot;
use crate::optim::problem::Problem;
use crate::optim::run::{Checkpoint, RunConfig, Runner};

/// File names inside a run directory.
pub mod files {
    /// [`super::RunRecord`].
    pub const RUN: &str = "run.json";
    /// The effective experiment configuration.
    pub const CONFIG: &str = "config.toml";
    /// Final population.
    pub const FRONT: &str = "front.csv";
    /// Every generation's population.
    pub const POPULATION: &str = "population.csv";
    /// One row per generation.
    pub const HISTORY: &str = "history.csv";
    /// The trade-off point.
    pub const TRADEOFF: &str = "tradeoff.json";
    /// The runner's state.
    pub const CHECKPOINT: &str = "checkpoint.json";
    /// The front in the first two objectives' plane.
    pub const FRONT_SVG: &str = "front.svg";
    /// F, diversity and hypervolume over the generations.
    pub const HISTORY_SVG: &str = "history.svg";
}

/// The FMU a run used.
#[derive(Clone, Debug, Serialize)]
pub struct FmuRecord {
    /// Path as opened.
    pub path: PathBuf,
    /// `guid` of its model description.
    pub guid: String,
    /// `modelName` of its model description.
    pub model_name: String,
}

/// `run.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// Version of mfde that wrote the run.
    pub mfde_version: &'static str,
    /// Problem name (`fmu:Vehicle5Dof`, `zdt1`, ...).
    pub problem: String,
    /// Where the problem came from (`preset paper-5obj`, a config path, `benchmark`).
    pub source: String,
    /// The FMU, for FMU runs.
    pub fmu: Option<FmuRecord>,
    /// Optimizer settings.
    pub config: RunConfig,
    /// Seed of the run.
    pub seed: u64,
    /// Evaluation threads.
    pub threads: usize,
    /// `finished` or `interrupted`.
    pub outcome: &'static str,
    /// Completed generations.
    pub generations_completed: usize,
    /// Generation this session resumed from, if it did.
    pub resumed_from_generation: Option<usize>,
    /// Evaluations, failures included, since the start of the run.
    pub evaluations: usize,
    /// Failed evaluations since the start of the run.
    pub failed_evaluations: usize,
    /// Failures seen by this session, with the first messages.
    pub failures: FailureLog,
    /// Wall time of this session, s.
    pub wall_seconds: f64,
    /// Evaluations per second of this session.
    pub evaluations_per_second: f64,
    /// Hypervolume of the final first front, when defined.
    pub final_hypervolume: Option<f64>,
    /// IGD of the final first front, for benchmarks with a known front.
    pub final_igd: Option<f64>,
}

/// `tradeoff.json`.
#[derive(Clone, Debug, Serialize)]
struct TradeoffRecord<'a> {
    /// Size of the final first front.
    front_size: usize,
    /// Design variable names and values of the chosen point.
    #[serde(serialize_with = "as_map")]
    design: Vec<(&'a str, f64)>,
    /// Objective names and values of the chosen point.
    #[serde(serialize_with = "as_map")]
    objectives: Vec<(&'a str, f64)>,
    #[serde(flatten)]
    choice: Tradeoff,
}

/// Name-value pairs as a JSON object, in their order.
fn as_map<S: serde::Serializer>(pairs: &[(&str, f64)], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

/// The files of one run being written; see the module documentation.
pub struct RunDirectory {
    dir: PathBuf,
    population_header: Vec<String>,
    n_objectives: usize,
    population_rows: Vec<Vec<String>>,
    history_rows: Vec<Vec<String>>,
    /// Elapsed seconds before this session (from the kept history).
    elapsed_before: f64,
    last_recorded: Option<usize>,
}

impl RunDirectory {
    /// A new run in `dir` (created if missing).
    pub fn create(dir: &Path, problem: &dyn Problem) -> anyhow::Result<RunDirectory> {
        ensure_directory(dir)?;
        Ok(RunDirectory {
            dir: dir.to_owned(),
            population_header: population_header(problem),
            n_objectives: problem.n_objectives(),
            population_rows: Vec::new(),
            history_rows: Vec::new(),
            elapsed_before: 0.0,
            last_recorded: None,
        })
    }

    /// Continues the run in `dir` at `generation`: keeps the rows written up to it.
    pub fn resume(
        dir: &Path,
        problem: &dyn Problem,
        generation: usize,
    ) -> anyhow::Result<RunDirectory> {
        let mut run = RunDirectory::create(dir, problem)?;
        run.history_rows = rows_up_to(&dir.join(files::HISTORY), generation)?;
        run.population_rows = rows_up_to(&dir.join(files::POPULATION), generation)?;
        let elapsed_column = history_header().len() - 1;
        run.elapsed_before = run
            .history_rows
            .last()
            .and_then(|row| row.get(elapsed_column)?.parse().ok())
            .unwrap_or(0.0);
        run.last_recorded = run.history_rows.last().map(|_| generation);
        Ok(run)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A path inside the directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Reads the checkpoint of a run directory.
    pub fn load_checkpoint(dir: &Path) -> anyhow::Result<Checkpoint> {
        let path = dir.join(files::CHECKPOINT);
        Checkpoint::load(&path).with_context(|| {
            format!(
                "cannot resume from {}: it needs the {} of an earlier `mfde optimize --out {}`",
                dir.display(),
                files::CHECKPOINT,
                dir.display()
            )
        })
    }

    /// Records one generation's history row and population (once per generation).
    pub fn record(&mut self, runner: &Runner<'_>, snapshot: &GenerationSnapshot) {
        if self
            .last_recorded
            .is_some_and(|last| snapshot.generation <= last)
        {
            return;
        }
        self.last_recorded = Some(snapshot.generation);
        self.history_rows
            .push(history_row(snapshot, self.elapsed_before));
        let generation = snapshot.generation.to_string();
        for (index, individual) in runner.population().iter().enumerate() {
            let mut row = vec![generation.clone(), index.to_string()];
            row.extend(individual_cells(individual, self.n_objectives));
            self.population_rows.push(row);
        }
    }

    /// Writes `checkpoint.json` atomically.
    pub fn write_checkpoint(&self, runner: &Runner<'_>) -> anyhow::Result<()> {
        write_json_atomically(&self.file(files::CHECKPOINT), &runner.checkpoint())
    }

    /// Writes `history.csv` and `population.csv` (at checkpoints, so a resume finds them
    /// up to date).
    pub fn write_tables(&self) -> anyhow::Result<()> {
        write_csv_atomically(
            &self.file(files::HISTORY),
            &history_header(),
            self.history_rows.iter().cloned(),
        )?;
        write_csv_atomically(
            &self.file(files::POPULATION),
            &self.population_header,
            self.population_rows.iter().cloned(),
        )
    }

    /// Writes every result file and the checkpoint.
    pub fn write_results(
        &self,
        problem: &dyn Problem,
        runner: &Runner<'_>,
        record: &RunRecord,
    ) -> anyhow::Result<()> {
        self.write_tables()?;
        write_front(&self.file(files::FRONT), problem, runner)?;
        let tradeoff = self.write_tradeoff(problem, runner)?;
        self.write_plots(problem, runner, tradeoff.as_ref())?;
        self.write_checkpoint(runner)?;
        write_json_atomically(&self.file(files::RUN), record)
    }

    /// Writes `tradeoff.json` and returns the chosen point (`None` if no evaluation
    /// succeeded).
    fn write_tradeoff(
        &self,
        problem: &dyn Problem,
        runner: &Runner<'_>,
    ) -> anyhow::Result<Option<Vec<f64>>> {
        let front = runner.first_front();
        let objectives: Vec<Vec<f64>> = front
            .iter()
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect();
        let Some(choice) = tradeoff_point(&objectives) else {
            return Ok(None);
        };
        let variable_names = problem.variable_names();
        let objective_names = problem.objective_names();
        let chosen = front[choice.index];
        let record = TradeoffRecord {
            front_size: front.len(),
            design: variable_names
                .iter()
                .map(String::as_str)
                .zip(chosen.x.iter().copied())
                .collect(),
            objectives: objective_names
                .iter()
                .map(String::as_str)
                .zip(objectives[choice.index].iter().copied())
                .collect(),
            choice,
        };
        write_json_atomically(&self.file(files::TRADEOFF), &record)?;
        Ok(Some(objectives[record.choice.index].clone()))
    }

    /// `front.svg` (first two objectives; none for a single objective) and
    /// `history.svg`.
    fn write_plots(
        &self,
        problem: &dyn Problem,
        runner: &Runner<'_>,
        tradeoff: Option<&Vec<f64>>,
    ) -> anyhow::Result<()> {
        let names = problem.objective_names();
        let title = problem.name();
        if names.len() >= 2 {
            let plane = |f: &[f64]| (f[0], f[1]);
            let (mut first_front, mut dominated) = (Vec::new(), Vec::new());
            for individual in runner.population() {
                if let Some(f) = individual.objectives() {
                    let target = if individual.rank == 0 {
                        &mut first_front
                    } else {
                        &mut dominated
                    };
                    target.push(plane(f));
                }
            }
            let plot = FrontPlot {
                title: title.to_owned(),
                x_label: axis_label(&names[0], None),
                y_label: axis_label(&names[1], None),
                dominated,
                first_front,
                literature: Vec::new(),
                trade_off: tradeoff.map(|f| NamedPoint {
                    label: "trade-off".to_owned(),
                    x: f[0],
                    y: f[1],
                }),
            };
            write_svg(&self.file(files::FRONT_SVG), &front_plot_svg(&plot)?)?;
        }
        let svg = history_plot_svg(title, &self.history_points())?;
        write_svg(&self.file(files::HISTORY_SVG), &svg)?;
        Ok(())
    }

    /// The plotted quantities of the history rows.
    fn history_points(&self) -> Vec<HistoryPoint> {
        let hv_column = history_header().len() - 2;
        let number = |row: &[String], k: usize| row.get(k).and_then(|v| v.parse::<f64>().ok());
        self.history_rows
            .iter()
            .filter_map(|row| {
                Some(HistoryPoint {
                    generation: row.first()?.parse().ok()?,
                    mutation_factor: number(row, HISTORY_F_COLUMN),
                    diversity: number(row, HISTORY_F_COLUMN + 1),
                    hypervolume: number(row, hv_column),
                })
            })
            .collect()
    }
}

/// Position of `F` in `history.csv` (diversity follows it).
const HISTORY_F_COLUMN: usize = 3;

/// Rows of a CSV file whose first column (the generation) is at most `generation`.
fn rows_up_to(path: &Path, generation: usize) -> anyhow::Result<Vec<Vec<String>>> {
    let mut reader = csv::Reader::from_path(path).with_context(|| {
        format!(
            "cannot read {} to resume; the run directory is incomplete",
            path.display()
        )
    })?;
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.with_context(|| format!("{} is not valid CSV", path.display()))?;
        let row_generation: usize = record
            .get(0)
            .and_then(|g| g.parse().ok())
            .with_context(|| format!("{} has a row without a generation", path.display()))?;
        if row_generation <= generation {
            rows.push(record.iter().map(str::to_owned).collect());
        }
    }
    Ok(rows)
}

fn population_header(problem: &dyn Problem) -> Vec<String> {
    let mut header = vec!["generation".to_owned(), "individual".to_owned()];
    header.extend(individual_header(problem));
    header
}

/// Variables, objectives, rank, crowding.
fn individual_header(problem: &dyn Problem) -> Vec<String> {
    let mut header = problem.variable_names();
    header.extend(problem.objective_names());
    header.extend(["rank".to_owned(), "crowding".to_owned()]);
    header
}

fn individual_cells(individual: &crate::optim::population::Individual, m: usize) -> Vec<String> {
    let mut row: Vec<String> = individual.x.iter().map(f64::to_string).collect();
    match individual.objectives() {
        Some(f) => row.extend(f.iter().map(f64::to_string)),
        None => row.extend(std::iter::repeat_n(String::new(), m)),
    }
    row.push(individual.rank.to_string());
    row.push(individual.crowding.to_string());
    row
}

/// The final population, first front first: variables, objectives, rank, crowding.
pub fn write_front(path: &Path, problem: &dyn Problem, runner: &Runner<'_>) -> anyhow::Result<()> {
    let m = problem.n_objectives();
    let rows = runner
        .population()
        .iter()
        .map(|individual| individual_cells(individual, m));
    write_csv_atomically(path, &individual_header(problem), rows)
}

/// The columns of `history.csv`.
pub fn history_header() -> Vec<String> {
    let mut header: Vec<String> = [
        "generation",
        "evaluations",
        "failed_evaluations",
        "F",
        "diversity",
    ]
    .map(String::from)
    .to_vec();
    let set_name = |name: &str| name.to_ascii_lowercase().replace(' ', "_");
    for input in ["gen", "div"] {
        header.extend(
            INPUT_SETS
                .iter()
                .map(|s| format!("mu_{input}_{}", set_name(s.name))),
        );
    }
    for g in &INPUT_SETS {
        for d in &INPUT_SETS {
            header.push(format!(
                "rule_gen_{}_div_{}",
                set_name(g.name),
                set_name(d.name)
            ));
        }
    }
    header.extend(["hv", "elapsed_s"].map(String::from));
    header
}

/// One `history.csv` row; cells the algorithm does not define (e.g. `F` of NSGA-II) are
/// empty.
fn history_row(s: &GenerationSnapshot, elapsed_before: f64) -> Vec<String> {
    let cell = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    let mut row = vec![
        s.generation.to_string(),
        s.evaluations.to_string(),
        s.failed_evaluations.to_string(),
        cell(s.control.mutation_factor),
        cell(s.control.diversity),
    ];
    let fuzzy = s.control.fuzzy.as_ref();
    let memberships =
        |pick: fn(&FuzzyState) -> [f64; 3]| (0..3).map(move |k| cell(fuzzy.map(|f| pick(f)[k])));
    row.extend(memberships(|f| f.generation_memberships));
    row.extend(memberships(|f| f.diversity_memberships));
    for g in 0..3 {
        row.extend((0..3).map(|d| cell(fuzzy.map(|f| f.firing_strengths[g][d]))));
    }
    row.push(cell(s.hypervolume));
    row.push((elapsed_before + s.elapsed.as_secs_f64()).to_string());
    row
}
