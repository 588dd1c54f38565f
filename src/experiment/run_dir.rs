//! The output directory of a run, written by [`RunDirectory`], an observer of the run's
//! [`Driver`](crate::optim::driver::Driver). Every file is written atomically or only
//! appended to (a reader or a crash never sees half a file), and every number follows
//! the result files' float rule ([`super::table`]):
//!
//! - `run.json`: [`RunRecord`]: configuration, seed, mfde version, FMU path and GUID,
//!   timings, evaluation and failure counts with the first failure messages;
//! - `config.toml`: the effective experiment configuration (FMU runs; read by `--resume`);
//! - `front.csv`: the final population, first front first: design variables and
//!   objectives by name, `rank` (0 = non-dominated), `crowding`;
//! - `population.csv`: every generation's population after survival (generation 0 is
//!   the evaluated initial sample): `generation`, `individual`, variables, objectives,
//!   (`violation`, for problems with constraints), `rank`, `crowding`; 80 x 241 rows for
//!   the paper runs. Failed evaluations have empty objective cells. Objectives are shown
//!   in the user's sense: a maximised objective is written as the FMU gives it, not as
//!   the optimizer's negation;
//! - `history.csv`: one row per generation: evaluations, failures, `F`, diversity, the
//!   fuzzy controller's memberships and rule firing strengths, for algorithms that
//!   adapt operator shares (`mfde-hv`) one `share_<operator>` column each (the shares
//!   the generation's children were drawn with), hypervolume (of the first front, up to
//!   five objectives, at `run.json`'s `config.hv_reference`: the configuration's, or
//!   when it gives none one derived from the initial population,
//!   `config.derive_hv_reference`), elapsed seconds (cumulative across resumes);
//! - `evaluations.csv` (FMU runs with `--per-scenario`): every design's values on every
//!   scenario: `generation`, `design` (its position in the generation's batch),
//!   `scenario`, `scenario_label`, variables, one column per output read (the
//!   objectives', then the constraints' not read already; `<output>` or
//!   `<aggregate>_<output>`, as the FMU gives it per scenario, before any statistic or
//!   change of sense) and `error`;
//! - `tradeoff.json`: the trade-off point of the final first front ([`super::tradeoff`]),
//!   among feasible designs only; `feasible` is false when no design meets every
//!   constraint, and the record then holds the least violating design;
//! - `front.svg`: the final population in the plane of the first two objectives, first
//!   front coloured, trade-off point marked; `history.svg`: F, diversity and
//!   hypervolume over the generations ([`super::plots`]);
//! - `baseline.json` and `improvements.csv` (`--improve-on`): the baseline as evaluated,
//!   and the non-dominated designs of the final population that dominate it, with their
//!   gain in % per objective and their epsilon ([`super::baseline`]); `run.json`'s
//!   `improve_on` sums them up;
//! - `checkpoint.json`: the runner's state, the length of the two growing tables and,
//!   for FMU runs, the GUID of the FMU (`fmu_guid`, which `--resume` compares with the
//!   FMU it opens) (compact JSON, one line: it is state for `--resume`, not a report), every
//!   `checkpoint_every` generations, when a run stops early and at the end;
//!   `--resume <dir>` continues from it;
//! - `.mfde-out.lock`: the claim of the directory by the process writing it
//!   ([`claim_output_directory`]): a second run in the same directory is refused.
//!
//! A new run in a directory that holds an earlier run removes every file above of the
//! earlier run first (the checkpoint before the others), so that the directory never
//! mixes two runs' files. A resume keeps them.
//!
//! `history.csv` and `population.csv` grow: each checkpoint appends the rows of the
//! generations since the last one, then replaces `checkpoint.json`, which records how
//! long both tables were. A resume cuts them back to those lengths, so a resumed run's
//! files equal an uninterrupted run's (elapsed times aside), whenever it was killed.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::baseline::{BaselineRecord, ImprovementSummary, write_improvements};
use super::fmu_problem::{FailureLog, FmuProblem, ProblemSpec};
use super::output::{
    OutputClaim, claim_output_directory, write_compact_json_atomically, write_json_atomically,
};
use super::plots::{
    FrontPlot, HistoryPoint, NamedPoint, axis_label, front_plot_svg, history_plot_svg, write_svg,
};
use super::table::{AppendTable, Cell, Num, push_float_cell, write_table};
use super::tradeoff::{Tradeoff, tradeoff_point};
use crate::optim::fuzzy::{FuzzyState, INPUT_SETS};
use crate::optim::observer::{Finish, GenerationSnapshot, Observer, ObserverError, RunView};
use crate::optim::population::{Feasibility, Individual, feasibility, first_front};
use crate::optim::problem::{Problem, in_user_sense, negate_maximized};
use crate::optim::run::{Checkpoint, RunConfig};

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
    /// Every design on every scenario (`--per-scenario`).
    pub const EVALUATIONS: &str = "evaluations.csv";
    /// The runner's state.
    pub const CHECKPOINT: &str = "checkpoint.json";
    /// The front in the first two objectives' plane.
    pub const FRONT_SVG: &str = "front.svg";
    /// F, diversity and hypervolume over the generations.
    pub const HISTORY_SVG: &str = "history.svg";
    /// The baseline of `--improve-on`, as evaluated.
    pub const BASELINE: &str = "baseline.json";
    /// The designs that dominate the baseline (`--improve-on`).
    pub const IMPROVEMENTS: &str = "improvements.csv";

    /// Every file a run may write, the checkpoint first: a new run removes these from
    /// its directory before writing any ([`super::RunDirectory::create`]).
    pub const ALL: [&str; 12] = [
        CHECKPOINT,
        RUN,
        CONFIG,
        FRONT,
        POPULATION,
        HISTORY,
        TRADEOFF,
        EVALUATIONS,
        FRONT_SVG,
        HISTORY_SVG,
        BASELINE,
        IMPROVEMENTS,
    ];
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

/// Where a run directory records the GUID of its FMU
/// ([`RunDirectory::recorded_fmu_guid`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RecordedGuid {
    /// `checkpoint.json`'s `fmu_guid`, the GUID at the last checkpoint.
    Checkpoint(String),
    /// No GUID in the checkpoint (an older mfde's), but `run.json`'s `fmu.guid`.
    RunRecord(String),
    /// Neither: a benchmark run, or an older mfde's run killed before it wrote
    /// `run.json`.
    None,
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
    /// `finished`, `interrupted` (Ctrl-C, a TUI quit) or `stopped` (`--stop-at`).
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
    /// Wall time of this session, s (without the time a paused TUI waited).
    pub wall_seconds: f64,
    /// Evaluations per second of this session.
    pub evaluations_per_second: f64,
    /// Hypervolume of the final first front, when defined.
    pub final_hypervolume: Option<f64>,
    /// IGD of the final first front, for benchmarks with a known front.
    pub final_igd: Option<f64>,
    /// What an FMU problem's objectives and constraints are: outputs, aggregates,
    /// statistics over the scenarios, senses and limits, and the scenarios.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub problem_spec: Option<SpecRecord>,
    /// With `--improve-on`: the baseline and the designs found that dominate it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub improve_on: Option<ImprovementSummary>,
}

/// The part of an FMU problem's specification that `run.json` records.
#[derive(Clone, Debug, Serialize)]
pub struct SpecRecord {
    /// Objectives with their statistic and sense.
    pub objectives: Vec<super::fmu_problem::Objective>,
    /// Output constraints with their statistic and limits.
    pub constraints: Vec<super::constraint::OutputConstraint>,
    /// Number of scenarios each design is evaluated on.
    pub scenario_count: usize,
    /// Parameters the scenarios set.
    pub scenario_parameters: Vec<String>,
    /// The scenarios' labels, in evaluation order.
    pub scenario_labels: Vec<String>,
    /// Feasible members of the final population (problems with constraints).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_feasible: Option<usize>,
}

impl SpecRecord {
    /// The record of `spec`.
    pub fn of(spec: &ProblemSpec) -> SpecRecord {
        SpecRecord {
            objectives: spec.objectives.clone(),
            constraints: spec.constraints.clone(),
            scenario_count: spec.scenarios.len(),
            scenario_parameters: spec
                .scenarios
                .parameters
                .iter()
                .map(|p| p.name.clone())
                .collect(),
            scenario_labels: spec
                .scenarios
                .scenarios
                .iter()
                .map(|s| s.label.clone())
                .collect(),
            final_feasible: None,
        }
    }
}

/// What `run.json` says of a run besides what the driver knows.
#[derive(Clone, Debug)]
pub struct RunInfo {
    /// Where the problem came from (`preset paper-5obj`, a config path, `benchmark`).
    pub source: String,
    /// The FMU, for FMU runs.
    pub fmu: Option<FmuRecord>,
    /// Evaluation threads.
    pub threads: usize,
    /// The algorithm's operators with adapted shares
    /// ([`AlgorithmConfig::operator_names`](crate::optim::algorithms::AlgorithmConfig::operator_names)):
    /// `history.csv` gets a `share_<name>` column for each.
    pub operators: &'static [&'static str],
}

/// Adds problem-specific figures to `run.json` (failure messages, IGD, ...).
pub type RecordExtras<'a> = Box<dyn Fn(&RunView<'_>, &mut RunRecord) + Send + 'a>;

/// `checkpoint.json`, read back: the runner's state and the lengths of the growing
/// tables.
#[derive(Debug, Deserialize)]
struct RunCheckpoint {
    #[serde(flatten)]
    run: Checkpoint,
    /// Bytes of `history.csv` and `population.csv` at the checkpoint.
    tables: TableLengths,
    /// The `guid` of the FMU's model description (FMU runs; checkpoints written before
    /// it was recorded have none, and still load).
    #[serde(default)]
    fmu_guid: Option<String>,
}

/// [`RunCheckpoint`] as written, with the runner's checkpoint borrowed rather than
/// copied.
#[derive(Serialize)]
struct RunCheckpointOut<'c> {
    #[serde(flatten)]
    run: &'c Checkpoint,
    tables: TableLengths,
    #[serde(skip_serializing_if = "Option::is_none")]
    fmu_guid: Option<&'c str>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct TableLengths {
    history: u64,
    population: u64,
    /// `evaluations.csv`, for runs with `--per-scenario`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    evaluations: Option<u64>,
}

/// `tradeoff.json`.
#[derive(Clone, Debug, Serialize)]
struct TradeoffRecord<'a> {
    /// Size of the final first front (of feasible designs).
    front_size: usize,
    /// False when no design of the final population meets every constraint: the
    /// record then holds the least violating design.
    feasible: bool,
    /// The chosen design's total constraint violation (problems with constraints).
    #[serde(skip_serializing_if = "Option::is_none")]
    violation: Option<f64>,
    /// Design variable names and values of the chosen point, in the problem's order.
    #[serde(serialize_with = "as_map")]
    design: Vec<(&'a str, f64)>,
    /// Objective names and values of the chosen point, in the problem's order.
    #[serde(serialize_with = "as_map")]
    objectives: Vec<(&'a str, f64)>,
    #[serde(flatten)]
    choice: Tradeoff,
}

/// The files of one run; see the module documentation.
pub struct RunDirectory<'a> {
    dir: PathBuf,
    info: RunInfo,
    extras: RecordExtras<'a>,
    history: AppendTable,
    population: AppendTable,
    /// The cell texts of the members last written to `population.csv`.
    member_texts: MemberTexts,
    /// The plotted quantities of every generation so far, for `history.svg`.
    history_points: Vec<HistoryPoint>,
    /// Elapsed seconds before this session (from the kept history).
    elapsed_before: f64,
    resumed_from: Option<usize>,
    /// `evaluations.csv` and the problem whose scenario values it holds.
    evaluations: Option<(AppendTable, &'a FmuProblem)>,
    /// With `--improve-on`: the baseline, and the problem without its bounds.
    baseline: Option<(BaselineRecord, &'a dyn Problem)>,
    /// The directory is this run's while the value lives.
    _claim: OutputClaim,
}

impl<'a> RunDirectory<'a> {
    /// A new run of `problem` in `dir` (created if missing). It replaces a run that was
    /// there: that run's files are removed first, its checkpoint before the others, so
    /// that neither a file nor the checkpoint of the old run is taken for the new one's
    /// (a new run stopped before its first checkpoint cannot be "resumed" as the old).
    pub fn create(
        dir: &Path,
        problem: &dyn Problem,
        info: RunInfo,
        extras: RecordExtras<'a>,
    ) -> anyhow::Result<RunDirectory<'a>> {
        let claim = claim_output_directory(dir)?;
        Self::create_claimed(claim, dir, problem, info, extras)
    }

    /// [`create`](Self::create) in `dir`, claimed already by `claim`
    /// ([`claim_output_directory`]): a caller claims the directory, then checks what
    /// can still fail on the user's input (an event file that cannot be created), and
    /// only then removes the earlier run's files, so that a mistake leaves that run
    /// as it was.
    pub fn create_claimed(
        claim: OutputClaim,
        dir: &Path,
        problem: &dyn Problem,
        info: RunInfo,
        extras: RecordExtras<'a>,
    ) -> anyhow::Result<RunDirectory<'a>> {
        for name in files::ALL {
            let path = dir.join(name);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(e).with_context(|| {
                        format!(
                            "cannot remove {} of the run that was in {}; check its permissions, or choose another --out",
                            path.display(),
                            dir.display()
                        )
                    });
                }
                _ => {}
            }
        }
        Ok(RunDirectory {
            history: AppendTable::create(
                &dir.join(files::HISTORY),
                &history_header(info.operators),
            )?,
            population: AppendTable::create(
                &dir.join(files::POPULATION),
                &population_header(problem),
            )?,
            member_texts: MemberTexts::default(),
            dir: dir.to_owned(),
            info,
            extras,
            history_points: Vec::new(),
            elapsed_before: 0.0,
            resumed_from: None,
            evaluations: None,
            baseline: None,
            _claim: claim,
        })
    }

    /// Also writes `evaluations.csv`: every scenario's values of every design `problem`
    /// evaluates, which must be made with [`FmuProblem::record_scenarios`]. On a resumed
    /// run the table is cut back to the checkpoint, like the others.
    pub fn with_scenario_values(mut self, problem: &'a FmuProblem) -> anyhow::Result<Self> {
        let path = self.file(files::EVALUATIONS);
        let header = evaluations_header(problem);
        let table = match self.resumed_from {
            None => AppendTable::create(&path, &header)?,
            Some(_) => {
                let checkpoint = read_checkpoint(&self.dir)?;
                let length = checkpoint.tables.evaluations.with_context(|| {
                    format!(
                        "{} has no {}: the run was started without --per-scenario; resume it without that option",
                        self.dir.display(),
                        files::EVALUATIONS
                    )
                })?;
                AppendTable::resume(&path, &header, length)?
            }
        };
        self.evaluations = Some((table, problem));
        Ok(self)
    }

    /// Also writes `improvements.csv` and the `improve_on` summary of `run.json`: the
    /// designs that dominate `baseline`, which `problem` (the problem without the
    /// baseline's bounds) evaluated.
    pub fn with_baseline(mut self, baseline: BaselineRecord, problem: &'a dyn Problem) -> Self {
        self.baseline = Some((baseline, problem));
        self
    }

    /// Continues the run in `dir` from its checkpoint: keeps the rows written up to it
    /// and cuts off any written after.
    pub fn resume(
        dir: &Path,
        problem: &dyn Problem,
        info: RunInfo,
        extras: RecordExtras<'a>,
    ) -> anyhow::Result<RunDirectory<'a>> {
        let claim = claim_output_directory(dir)?;
        let checkpoint = read_checkpoint(dir)?;
        let generation = checkpoint.run.generation;
        let history_path = dir.join(files::HISTORY);
        let history = AppendTable::resume(
            &history_path,
            &history_header(info.operators),
            checkpoint.tables.history,
        )?;
        let population = AppendTable::resume(
            &dir.join(files::POPULATION),
            &population_header(problem),
            checkpoint.tables.population,
        )?;
        let kept = read_history(&history_path)?;
        Ok(RunDirectory {
            dir: dir.to_owned(),
            info,
            extras,
            history,
            population,
            member_texts: MemberTexts::default(),
            elapsed_before: kept.last().map_or(0.0, |row| row.elapsed_s),
            history_points: kept.iter().map(HistoryReadBack::point).collect(),
            resumed_from: Some(generation),
            evaluations: None,
            baseline: None,
            _claim: claim,
        })
    }

    /// True when the run in `dir` writes `evaluations.csv` (it was started with
    /// `--per-scenario`).
    pub fn has_scenario_values(dir: &Path) -> anyhow::Result<bool> {
        Ok(read_checkpoint(dir)?.tables.evaluations.is_some())
    }

    /// Reads the runner's checkpoint of a run directory.
    pub fn load_checkpoint(dir: &Path) -> anyhow::Result<Checkpoint> {
        Ok(read_checkpoint(dir)?.run)
    }

    /// The GUID of the FMU the run in `dir` was made with, for a resume to compare with
    /// the FMU it opens: as its checkpoint records it, else (a checkpoint written before
    /// checkpoints recorded it) as its `run.json` does, if the run wrote one.
    pub fn recorded_fmu_guid(dir: &Path) -> anyhow::Result<RecordedGuid> {
        if let Some(guid) = read_checkpoint(dir)?.fmu_guid {
            return Ok(RecordedGuid::Checkpoint(guid));
        }
        let record = run_record_if_any(dir);
        Ok(
            match record.as_ref().and_then(|r| r["fmu"]["guid"].as_str()) {
                Some(guid) => RecordedGuid::RunRecord(guid.to_owned()),
                None => RecordedGuid::None,
            },
        )
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A path inside the directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Queues one generation's history row and population; the generation a resume
    /// starts from is in the tables already.
    fn record(&mut self, view: &RunView<'_>) -> Result<(), ObserverError> {
        let snapshot = view.snapshot;
        if let Some((table, problem)) = &mut self.evaluations {
            // Drained every generation, so that a resumed generation's values (there are
            // none: it is not evaluated again) never mix with the next one's.
            for record in problem.take_scenario_records() {
                let label = &problem.spec().scenarios.scenarios[record.scenario].label;
                table.push(EvaluationRow::of(
                    snapshot.generation,
                    &record,
                    label,
                    problem,
                ))?;
            }
        }
        if view.seen_before_resume() {
            return Ok(());
        }
        let row = HistoryRow::of(snapshot, self.elapsed_before, self.info.operators.len());
        self.history_points.push(row.point());
        self.history.push(row)?;
        let maximized = view.problem.maximized();
        self.member_texts.next_generation();
        let mut row = String::new();
        for (index, individual) in view.population.iter().enumerate() {
            let cells = self.member_texts.cells(individual, || {
                MemberCells::of(individual, view.problem, &maximized)
            });
            row.clear();
            // The header's order: generation, individual, variables, objectives,
            // violation, rank, crowding.
            write!(
                row,
                "{},{index},{cells},{},",
                snapshot.generation, individual.rank
            )
            .expect("writing to a String cannot fail");
            push_float_cell(&mut row, Some(individual.crowding));
            self.population.push_number_row(&row)?;
        }
        Ok(())
    }

    /// `front.svg` (first two objectives; none for a single objective) and
    /// `history.svg`.
    fn write_plots(&self, view: &RunView<'_>, tradeoff: Option<&[f64]>) -> anyhow::Result<()> {
        let title = view.problem.name();
        if let Some(plot) = front_plot(view.problem, view.population, title, tradeoff) {
            write_svg(&self.file(files::FRONT_SVG), &front_plot_svg(&plot)?)?;
        }
        let svg = history_plot_svg(title, &self.history_points)?;
        write_svg(&self.file(files::HISTORY_SVG), &svg)?;
        Ok(())
    }

    /// `tradeoff.json`; returns the chosen objectives (`None` if no evaluation
    /// succeeded).
    fn write_tradeoff(&self, view: &RunView<'_>) -> anyhow::Result<Option<Vec<f64>>> {
        let front: Vec<&Individual> = first_front(view.population).collect();
        // No feasible design: the least violating one stands in, marked as such.
        let (front, feasible) = match (front.is_empty(), feasibility(view.population)) {
            (true, Feasibility::Infeasible(least)) => (vec![least], false),
            _ => (front, true),
        };
        let objectives: Vec<Vec<f64>> = front
            .iter()
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect();
        let Some(choice) = tradeoff_point(&objectives) else {
            return Ok(None);
        };
        let variable_names = view.problem.variable_names();
        let objective_names = view.problem.objective_names();
        let chosen = front[choice.index];
        let shown = in_user_sense(view.problem, &objectives[choice.index]);
        let record = TradeoffRecord {
            front_size: front.len(),
            feasible,
            violation: (view.problem.n_constraints() > 0).then_some(chosen.violation),
            design: names_to_values(&variable_names, &chosen.x),
            objectives: names_to_values(&objective_names, &shown),
            choice,
        };
        write_json_atomically(&self.file(files::TRADEOFF), &record)?;
        Ok(Some(shown))
    }

    fn record_of(&self, view: &RunView<'_>, finish: &Finish) -> RunRecord {
        let snapshot = view.snapshot;
        let wall_seconds = finish.run_time.as_secs_f64();
        let mut record = RunRecord {
            mfde_version: env!("CARGO_PKG_VERSION"),
            problem: view.problem.name().to_owned(),
            source: self.info.source.clone(),
            fmu: self.info.fmu.clone(),
            config: view.config.clone(),
            seed: view.config.seed,
            threads: self.info.threads,
            outcome: finish.ending.name(),
            generations_completed: snapshot.generation,
            resumed_from_generation: self.resumed_from,
            evaluations: snapshot.evaluations,
            failed_evaluations: snapshot.failed_evaluations,
            failures: FailureLog::default(),
            wall_seconds,
            evaluations_per_second: finish.session_evaluations as f64 / wall_seconds.max(1e-9),
            final_hypervolume: snapshot.hypervolume,
            final_igd: None,
            problem_spec: None,
            improve_on: None,
        };
        (self.extras)(view, &mut record);
        if let Some(spec) = &mut record.problem_spec
            && !spec.constraints.is_empty()
        {
            spec.final_feasible = Some(view.population.iter().filter(|i| i.is_feasible()).count());
        }
        record
    }
}

impl Observer for RunDirectory<'_> {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        self.record(view)?;
        Ok(ControlFlow::Continue(()))
    }

    /// Appends the queued rows, then replaces `checkpoint.json` with their lengths.
    fn checkpoint(
        &mut self,
        _view: &RunView<'_>,
        checkpoint: &Checkpoint,
    ) -> Result<(), ObserverError> {
        let tables = TableLengths {
            history: self.history.flush()?,
            population: self.population.flush()?,
            evaluations: match &mut self.evaluations {
                Some((table, _)) => Some(table.flush()?),
                None => None,
            },
        };
        let file = RunCheckpointOut {
            run: checkpoint,
            tables,
            fmu_guid: self.info.fmu.as_ref().map(|fmu| fmu.guid.as_str()),
        };
        write_compact_json_atomically(&self.file(files::CHECKPOINT), &file)?;
        Ok(())
    }

    fn finish(&mut self, view: &RunView<'_>, finish: &Finish) -> Result<(), ObserverError> {
        write_front(&self.file(files::FRONT), view.problem, view.population)?;
        let tradeoff = self.write_tradeoff(view)?;
        self.write_plots(view, tradeoff.as_deref())?;
        let mut record = self.record_of(view, finish);
        if let Some((baseline, problem)) = &self.baseline {
            let path = self.file(files::IMPROVEMENTS);
            record.improve_on = Some(write_improvements(
                &path,
                *problem,
                baseline,
                view.population,
            )?);
        }
        write_json_atomically(&self.file(files::RUN), &record)?;
        Ok(())
    }
}

fn read_checkpoint(dir: &Path) -> anyhow::Result<RunCheckpoint> {
    let path = dir.join(files::CHECKPOINT);
    let resume_hint = || {
        format!(
            "cannot resume from {}: it needs the {} of an earlier `mfde optimize --out {}` or `mfde tui --out {}`",
            dir.display(),
            files::CHECKPOINT,
            dir.display(),
            dir.display()
        )
    };
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))
        .with_context(resume_hint)?;
    serde_json::from_str(&text)
        .with_context(|| {
            format!(
                "{} is not a checkpoint of this version of mfde",
                path.display()
            )
        })
        .with_context(resume_hint)
}

fn names_to_values<'n>(names: &'n [String], values: &[f64]) -> Vec<(&'n str, f64)> {
    names
        .iter()
        .map(String::as_str)
        .zip(values.iter().copied())
        .collect()
}

/// What `tradeoff.json` says of the chosen design, read back.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ChosenDesign {
    /// Design variable names and values, in the run's order.
    #[serde(deserialize_with = "from_map")]
    pub design: Vec<(String, f64)>,
    /// Objective names and values as the run saw them, in the run's order.
    #[serde(deserialize_with = "from_map")]
    pub objectives: Vec<(String, f64)>,
}

/// Reads the trade-off design of the run in `dir` from its `tradeoff.json`.
pub fn read_chosen_design(dir: &Path) -> anyhow::Result<ChosenDesign> {
    let path = dir.join(files::TRADEOFF);
    let hint = || {
        format!(
            "{} is not a finished run directory: it needs the {} that `mfde optimize --out {}` \
             writes when the run ends (e.g. `mfde optimize --preset paper-5obj --out {}`)",
            dir.display(),
            files::TRADEOFF,
            dir.display(),
            dir.display()
        )
    };
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))
        .with_context(hint)?;
    serde_json::from_str(&text)
        .with_context(|| format!("{} is not a trade-off record", path.display()))
        .with_context(hint)
}

/// The run record (`run.json`) of the run in `dir`, parsed: an error with
/// `unreadable(path)` if it cannot be read, or saying it is not a run record.
pub fn read_run_record(
    dir: &Path,
    unreadable: impl FnOnce(&Path) -> String,
) -> anyhow::Result<serde_json::Value> {
    let path = dir.join(files::RUN);
    let text = std::fs::read_to_string(&path).with_context(|| unreadable(&path))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not a run record", path.display()))
}

/// The run record of the run in `dir`, if it has one that parses (a run killed before
/// its end has none).
pub fn run_record_if_any(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join(files::RUN)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Checks that the run in `dir` finished: its `run.json` says `finished`. A run
/// stopped early (Ctrl-C, a TUI quit, `--stop-at`) has a `tradeoff.json` too, but of
/// the population it stopped at, not of the run's last generation; the error says so,
/// with the generation it stopped at and how to finish it (`--resume`).
pub fn require_finished(dir: &Path) -> anyhow::Result<()> {
    let path = dir.join(files::RUN);
    let record = read_run_record(dir, |path| {
        format!(
            "cannot read {}: {} is not a finished run directory (a run writes {} when it ends; one killed before has none): finish it with `mfde optimize --resume {}`, or run it with `mfde optimize --out {}`",
            path.display(),
            dir.display(),
            files::RUN,
            dir.display(),
            dir.display()
        )
    })?;
    match record["outcome"].as_str() {
        Some("finished") => Ok(()),
        Some(outcome) => {
            let done = record["generations_completed"].as_u64();
            let total = record["config"]["generations"].as_u64();
            let when = match (done, total) {
                (Some(done), Some(total)) => {
                    format!(" after generation {done} of {total}")
                }
                _ => String::new(),
            };
            anyhow::bail!(
                "the run in {dir} is unfinished: it was {outcome}{when} ({path} says so), so its trade-off design is that of the population it stopped at, not the run's result; finish the run with `mfde optimize --resume {dir}` (or `mfde tui --resume {dir}`), then validate it",
                dir = dir.display(),
                path = path.display(),
            )
        }
        None => anyhow::bail!(
            "{} has no `outcome`: it is not the record of a run of this version of mfde",
            path.display()
        ),
    }
}

/// Name-value pairs as a JSON object, in their order.
pub(crate) fn as_map<K: Serialize, S: serde::Serializer>(
    pairs: &[(K, f64)],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

/// A JSON object of numbers as name-value pairs, in the file's order (the inverse of
/// `as_map`).
pub(crate) fn from_map<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<(String, f64)>, D::Error> {
    struct Pairs;
    impl<'de> serde::de::Visitor<'de> for Pairs {
        type Value = Vec<(String, f64)>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("an object of names and numbers")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut pairs = Vec::new();
            while let Some(pair) = map.next_entry()? {
                pairs.push(pair);
            }
            Ok(pairs)
        }
    }
    deserializer.deserialize_map(Pairs)
}

/// The population in the plane of its first two objectives, as `front.svg` and the
/// TUI's exports draw it (`None` for a single objective).
pub fn front_plot(
    problem: &dyn Problem,
    population: &[Individual],
    title: &str,
    tradeoff: Option<&[f64]>,
) -> Option<FrontPlot> {
    let names = problem.objective_names();
    if names.len() < 2 {
        return None;
    }
    let units = problem.objective_units();
    let label = |k: usize| axis_label(&names[k], units.get(k).and_then(Option::as_deref));
    let maximized = problem.maximized();
    let plane = |f: &[f64]| {
        let f = negate_maximized(&maximized, f);
        (f[0], f[1])
    };
    let (mut first, mut dominated) = (Vec::new(), Vec::new());
    for individual in population {
        if let Some(f) = individual.objectives() {
            let target = if individual.rank == 0 && individual.is_feasible() {
                &mut first
            } else {
                &mut dominated
            };
            target.push(plane(f));
        }
    }
    Some(FrontPlot {
        title: title.to_owned(),
        x_label: label(0),
        y_label: label(1),
        dominated,
        first_front: first,
        literature: Vec::new(),
        trade_off: tradeoff.map(|f| NamedPoint {
            label: "trade-off".to_owned(),
            x: f[0],
            y: f[1],
        }),
    })
}

fn population_header(problem: &dyn Problem) -> Vec<String> {
    let mut header = vec!["generation".to_owned(), "individual".to_owned()];
    header.extend(individual_header(problem));
    header
}

/// Variables, objectives, `violation` (problems with constraints), rank, crowding.
fn individual_header(problem: &dyn Problem) -> Vec<String> {
    let mut header = problem.variable_names();
    header.extend(problem.objective_names());
    if problem.n_constraints() > 0 {
        header.push("violation".to_owned());
    }
    header.extend(["rank".to_owned(), "crowding".to_owned()]);
    header
}

/// One individual's cells: variables, objectives (empty for a failed evaluation),
/// rank, crowding.
#[derive(Serialize)]
struct MemberCells {
    x: Vec<Num>,
    objectives: Vec<Cell>,
    /// Total constraint violation, for problems with constraints (empty for a failed
    /// evaluation).
    #[serde(skip_serializing_if = "Option::is_none")]
    violation: Option<Cell>,
    rank: usize,
    crowding: Num,
}

impl MemberCells {
    /// `maximized`: the problem's [`Problem::maximized`], asked once per table.
    fn of(individual: &Individual, problem: &dyn Problem, maximized: &[bool]) -> MemberCells {
        MemberCells {
            x: individual.x.iter().map(|&v| Num(v)).collect(),
            objectives: match individual.objectives() {
                Some(f) => negate_maximized(maximized, f)
                    .into_iter()
                    .map(|v| Cell(Some(v)))
                    .collect(),
                None => vec![Cell(None); problem.n_objectives()],
            },
            violation: (problem.n_constraints() > 0)
                .then(|| Cell(individual.objectives().map(|_| individual.violation))),
            rank: individual.rank,
            crowding: Num(individual.crowding),
        }
    }
}

impl MemberCells {
    /// The variable, objective and violation cells as one piece of a row: their texts
    /// by the float rule, comma-separated.
    fn value_cells(&self) -> String {
        let x = self.x.iter().map(|v| v.0);
        let objectives = self.objectives.iter().map(|v| v.0);
        let violation = self.violation.iter().map(|v| v.0);
        let mut text = String::new();
        for (k, value) in x.map(Some).chain(objectives).chain(violation).enumerate() {
            if k > 0 {
                text.push(',');
            }
            push_float_cell(&mut text, value);
        }
        text
    }
}

/// The variable, objective and violation cells of the members of the generation last
/// written to `population.csv`, by the bits of those values (objectives and violation
/// as the optimizer holds them).
///
/// Most members survive into the next generation (about 77 % of `paper-5obj`'s rows
/// repeat a row of the generation before), and formatting their floats again was most
/// of the table's cost; a survivor's cells are the same text, found by its values'
/// bits. Rank and crowding change with the generation and are written each time.
#[derive(Default)]
struct MemberTexts {
    /// The generation before: entries move to `current` as their members reappear.
    previous: HashMap<Vec<u64>, String, BuildBitsHasher>,
    current: HashMap<Vec<u64>, String, BuildBitsHasher>,
    /// The key being looked up (kept to save its allocation).
    key: Vec<u64>,
}

impl MemberTexts {
    /// Starts a generation: what the last one wrote becomes what this one may reuse.
    fn next_generation(&mut self) {
        std::mem::swap(&mut self.previous, &mut self.current);
        self.current.clear();
    }

    /// The value cells of `individual` ([`MemberCells::value_cells`]), from the last
    /// generation or from `cells`.
    fn cells(&mut self, individual: &Individual, cells: impl FnOnce() -> MemberCells) -> &str {
        self.key.clear();
        self.key.extend(individual.x.iter().map(|v| v.to_bits()));
        // A failed evaluation has no objectives: its length tells it from a success.
        match individual.objectives() {
            Some(f) => {
                self.key.extend(f.iter().map(|v| v.to_bits()));
                self.key.push(individual.violation.to_bits());
            }
            None => self.key.push(u64::MAX),
        }
        let (key, text) = match self.previous.remove_entry(self.key.as_slice()) {
            Some(entry) => entry,
            None => match self.current.remove_entry(self.key.as_slice()) {
                Some(entry) => entry,
                None => (self.key.clone(), cells().value_cells()),
            },
        };
        self.current.entry(key).or_insert(text)
    }
}

/// [`MemberTexts`]' hasher: a multiply-rotate hash of the keys' words (FxHash's). The
/// keys are the bits of a run's own values, not input chosen to collide, so the
/// standard hasher's protection (SipHash, keyed at random) bought nothing and cost a
/// fifth of the table's time.
type BuildBitsHasher = std::hash::BuildHasherDefault<BitsHasher>;

#[derive(Default)]
struct BitsHasher(u64);

impl BitsHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl std::hash::Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.add(word);
    }

    fn write_usize(&mut self, word: usize) {
        self.add(word as u64);
    }

    fn finish(&self) -> u64 {
        // The multiplication leaves the high bits best mixed; the table indexes by the
        // low ones.
        self.0.rotate_left(26)
    }
}

/// The final population, first front first: variables, objectives, rank, crowding.
pub fn write_front(
    path: &Path,
    problem: &dyn Problem,
    population: &[Individual],
) -> anyhow::Result<()> {
    let maximized = problem.maximized();
    let rows = population
        .iter()
        .map(|i| MemberCells::of(i, problem, &maximized));
    write_table(path, &individual_header(problem), rows)
}

fn evaluations_header(problem: &FmuProblem) -> Vec<String> {
    let spec = problem.spec();
    let mut header: Vec<String> = ["generation", "design", "scenario", "scenario_label"]
        .map(String::from)
        .to_vec();
    header.extend(spec.design.iter().map(|d| d.name.clone()));
    header.extend(spec.plan.probes.iter().map(|p| match p.aggregate {
        super::pool::Aggregate::Fmu => p.name.clone(),
        other => format!("{}_{}", super::config::aggregate_name(other), p.name),
    }));
    header.push("error".to_owned());
    header
}

/// A row of `evaluations.csv`.
#[derive(Serialize)]
struct EvaluationRow<'r> {
    generation: usize,
    design: usize,
    scenario: usize,
    scenario_label: &'r str,
    x: Vec<Num>,
    values: Vec<Cell>,
    error: Option<&'r str>,
}

impl<'r> EvaluationRow<'r> {
    fn of(
        generation: usize,
        record: &'r super::fmu_problem::ScenarioRecord,
        label: &'r str,
        problem: &FmuProblem,
    ) -> EvaluationRow<'r> {
        let probes = problem.spec().plan.probes.len();
        EvaluationRow {
            generation,
            design: record.design,
            scenario: record.scenario,
            scenario_label: label,
            x: record.x.iter().map(|&v| Num(v)).collect(),
            values: match &record.values {
                Ok(values) => values.iter().map(|&v| Cell(Some(v))).collect(),
                Err(_) => vec![Cell(None); probes],
            },
            error: record.values.as_ref().err().map(String::as_str),
        }
    }
}

/// The columns of `history.csv`; `operators` adds a `share_<name>` column for each
/// operator whose share the algorithm adapts (none for most).
pub fn history_header(operators: &[&str]) -> Vec<String> {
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
    header.extend(operators.iter().map(|name| format!("share_{name}")));
    header.extend(["hv", "elapsed_s"].map(String::from));
    header
}

/// A row of `history.csv`; cells the algorithm does not define (e.g. `F` of NSGA-II)
/// are empty.
#[derive(Serialize)]
struct HistoryRow {
    generation: usize,
    evaluations: usize,
    failed_evaluations: usize,
    mutation_factor: Cell,
    diversity: Cell,
    generation_memberships: [Cell; 3],
    diversity_memberships: [Cell; 3],
    firing_strengths: [Cell; 9],
    /// One cell per operator of the header (empty where the generation drew none, as
    /// the initial population).
    operator_shares: Vec<Cell>,
    hypervolume: Cell,
    elapsed_s: Num,
}

impl HistoryRow {
    fn of(s: &GenerationSnapshot, elapsed_before: f64, operators: usize) -> HistoryRow {
        let shares = s.control.operator_shares.as_deref();
        let fuzzy = s.control.fuzzy.as_ref();
        let cells = |pick: fn(&FuzzyState) -> [f64; 3]| {
            std::array::from_fn(|k| Cell(fuzzy.map(|f| pick(f)[k])))
        };
        HistoryRow {
            generation: s.generation,
            evaluations: s.evaluations,
            failed_evaluations: s.failed_evaluations,
            mutation_factor: Cell(s.control.mutation_factor),
            diversity: Cell(s.control.diversity),
            generation_memberships: cells(|f| f.generation_memberships),
            diversity_memberships: cells(|f| f.diversity_memberships),
            firing_strengths: std::array::from_fn(|k| {
                Cell(fuzzy.map(|f| f.firing_strengths[k / 3][k % 3]))
            }),
            operator_shares: (0..operators)
                .map(|k| Cell(shares.and_then(|v| v.get(k).copied())))
                .collect(),
            hypervolume: Cell(s.hypervolume),
            elapsed_s: Num(elapsed_before + s.elapsed.as_secs_f64()),
        }
    }

    fn point(&self) -> HistoryPoint {
        HistoryPoint {
            generation: self.generation,
            mutation_factor: self.mutation_factor.0,
            diversity: self.diversity.0,
            hypervolume: self.hypervolume.0,
        }
    }
}

/// What a resume reads back of `history.csv`: the plotted columns and the elapsed time.
#[derive(Deserialize)]
struct HistoryReadBack {
    generation: usize,
    #[serde(rename = "F")]
    mutation_factor: Option<f64>,
    diversity: Option<f64>,
    hv: Option<f64>,
    elapsed_s: f64,
}

impl HistoryReadBack {
    fn point(&self) -> HistoryPoint {
        HistoryPoint {
            generation: self.generation,
            mutation_factor: self.mutation_factor,
            diversity: self.diversity,
            hypervolume: self.hv,
        }
    }
}

fn read_history(path: &Path) -> anyhow::Result<Vec<HistoryReadBack>> {
    let mut reader = csv::Reader::from_path(path)
        .with_context(|| format!("cannot read {} to resume", path.display()))?;
    reader
        .deserialize()
        .collect::<Result<Vec<HistoryReadBack>, _>>()
        .with_context(|| format!("{} is not a history written by mfde", path.display()))
}
