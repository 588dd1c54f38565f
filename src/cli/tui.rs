//! `mfde tui`: the optimisation with the terminal UI open. The run goes on a worker
//! thread ([`crate::tui_bridge::worker`]), the UI owns the main thread and the terminal,
//! time responses are simulated on a third thread. Results go to the run directory as
//! in batch mode, when the run ends and when the user quits early.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, sync_channel};
use std::thread;

use anyhow::Context;
use clap::Args;
use serde::Serialize;

use super::optimize::{algorithm_by_name, run_config};
use super::output::{ensure_directory, write_csv_atomically, write_json_atomically};
use crate::experiment::config::ExperimentConfig;
use crate::experiment::fmu_problem::FmuProblem;
use crate::experiment::pool::SettableKind;
use crate::experiment::presets::{locate_fmu, preset};
use crate::experiment::tradeoff::tradeoff_point;
use crate::fmi::Fmu;
use crate::fmi::model_description::Value;
use crate::optim::observer::{FrontMember, GenerationSnapshot};
use crate::optim::problem::Problem;
use crate::optim::problems::Benchmark;
use crate::optim::run::{RunConfig, Runner};
use crate::tui_bridge::convert;
use crate::tui_bridge::response::{self, ResponseSetup};
use crate::tui_bridge::worker::{
    self, Channels, RunRecorder, RunTiming, SNAPSHOT_CHANNEL_CAPACITY,
};

/// Arguments of `mfde tui`.
#[derive(Debug, Args)]
pub struct TuiArgs {
    /// Built-in experiment: paper-5obj, paper-acc-v1, paper-acc-v2, paper-acc-d1,
    /// paper-acc-d2.
    #[arg(long, default_value = "paper-5obj", conflicts_with_all = ["config", "problem"])]
    pub preset: String,
    /// Experiment configuration file (TOML, as printed by `mfde optimize --print-config`).
    #[arg(long, conflicts_with = "problem")]
    pub config: Option<PathBuf>,
    /// The FMU (default: $MFDE_FMU, else next to the executable, else target/fmu).
    #[arg(long, conflicts_with = "problem")]
    pub fmu: Option<PathBuf>,
    /// A built-in test problem instead of the FMU: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1,
    /// dtlz2, dtlz2-5.
    #[arg(long)]
    pub problem: Option<String>,
    /// Seed of the run's random number generator (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluation threads (results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Generations after the initial population (default: the experiment's).
    #[arg(long)]
    pub generations: Option<usize>,
    /// Population size (default: the experiment's).
    #[arg(long)]
    pub population: Option<usize>,
    /// Run directory (default: runs/tui-<preset or problem>-seed<seed>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A problem ready to run, with what the UI and the run directory need to know of it.
struct Experiment {
    /// `paper-5obj`, `zdt1`, ...: names the default run directory.
    name: String,
    problem: Box<dyn Problem>,
    config: RunConfig,
    /// Unit of each objective and design variable that has one, by name.
    units: BTreeMap<String, String>,
    responses: Option<ResponseSetup>,
}

/// Runs `mfde tui`.
pub fn run(args: TuiArgs) -> anyhow::Result<()> {
    let experiment = match &args.problem {
        Some(name) => benchmark_experiment(name, &args)?,
        None => fmu_experiment(&args)?,
    };
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("runs").join(format!(
            "tui-{}-seed{}",
            experiment.name, experiment.config.seed
        ))
    });
    ensure_directory(&out)?;
    let literature = convert::literature_designs(
        convert::LITERATURE_CSV,
        &experiment.problem.variable_names(),
    )?;
    let literature = convert::literature_points(experiment.problem.as_ref(), literature);
    let info = convert::problem_info(
        experiment.problem.as_ref(),
        &|name: &str| experiment.units.get(name).cloned(),
        literature,
    );

    let (events_tx, events) = sync_channel(SNAPSHOT_CHANNEL_CAPACITY);
    let (actions, actions_rx) = channel();
    let (responses_tx, responses_rx) = channel();
    let responder = response::spawn(
        experiment.responses.clone(),
        responses_rx,
        events_tx.clone(),
    )
    .context("cannot start the time-response thread")?;
    let channels = Channels {
        actions: actions_rx,
        events: events_tx,
        responses: responses_tx,
    };
    let mut recorder = RunDirectory::new(&out, experiment.problem.as_ref(), &experiment.config);
    let problem = experiment.problem.as_ref();
    let (ui, results) = thread::scope(|scope| {
        let optimiser = thread::Builder::new()
            .name("mfde-optimiser".into())
            .spawn_scoped(scope, || {
                worker::run(
                    problem,
                    experiment.config.clone(),
                    &mut recorder,
                    trade_off,
                    channels,
                )
            })
            .context("cannot start the optimisation thread")?;
        let ui = mfde_tui::run_terminal(info, events, actions);
        let results = optimiser
            .join()
            .map_err(|_| anyhow::anyhow!("the optimisation thread panicked"))?;
        anyhow::Ok((ui, results))
    })?;
    // The UI and the worker are gone, so the response thread's channels are closed.
    let _ = responder.join();
    ui.context("the terminal UI failed")?;
    let results = results?;
    println!("results in {}", results.display());
    Ok(())
}

/// The experiments' trade-off point of the first front (SPEC §3).
fn trade_off(front: &[FrontMember]) -> Option<usize> {
    let objectives: Vec<Vec<f64>> = front.iter().map(|m| m.objectives.clone()).collect();
    tradeoff_point(&objectives).map(|point| point.index)
}

/// A preset or a configuration file, evaluated through the FMU.
fn fmu_experiment(args: &TuiArgs) -> anyhow::Result<Experiment> {
    let (name, mut config, config_dir) = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| {
                format!(
                    "cannot read the configuration {}; check the path",
                    path.display()
                )
            })?;
            let name = path
                .file_stem()
                .map_or_else(|| "config".to_owned(), |s| s.to_string_lossy().into_owned());
            let config = ExperimentConfig::parse(&text, &path.display().to_string())?;
            (name, config, path.parent().map(Path::to_owned))
        }
        None => {
            let text = preset(&args.preset)?;
            (
                args.preset.clone(),
                ExperimentConfig::parse(text, &args.preset)?,
                None,
            )
        }
    };
    let optimizer = &mut config.optimizer;
    optimizer.seed = args.seed.unwrap_or(optimizer.seed);
    optimizer.population = args.population.unwrap_or(optimizer.population);
    optimizer.generations = args.generations.unwrap_or(optimizer.generations);
    let configured_fmu = config.fmu.path.as_ref().map(|p| {
        config_dir
            .as_deref()
            .map_or_else(|| p.clone(), |dir| dir.join(p))
    });
    let fmu_path = locate_fmu(args.fmu.as_deref().or(configured_fmu.as_deref()))?;
    let fmu = Fmu::open(&fmu_path)
        .with_context(|| format!("cannot open the FMU {}", fmu_path.display()))?;
    let spec = config.problem_spec(fmu.model_description())?;
    let run_config = config.run_config()?;
    let units = spec
        .design
        .iter()
        .filter_map(|d| Some((d.name.clone(), d.unit.clone()?)))
        .chain(
            spec.objectives
                .iter()
                .filter_map(|o| Some((o.label.clone(), o.unit.clone()?))),
        )
        .collect();
    let responses = ResponseSetup {
        fmu: fmu.clone(),
        road_start_values: spec
            .plan
            .fixed
            .iter()
            .map(|(settable, value)| (settable.name.clone(), start_value(settable.kind, *value)))
            .collect(),
        variable_names: spec.design.iter().map(|d| d.name.clone()).collect(),
        stop_time: spec.plan.stop_time,
    };
    let problem = FmuProblem::new(&fmu, spec, args.threads.unwrap_or(0))?;
    Ok(Experiment {
        name,
        problem: Box::new(problem),
        config: run_config,
        units,
        responses: Some(responses),
    })
}

/// A fixed parameter of the evaluation plan as the start value the importer sets.
fn start_value(kind: SettableKind, value: f64) -> Value {
    match kind {
        SettableKind::Real => Value::Real(value),
        // The plan checked that integer values are whole.
        SettableKind::Integer => Value::Integer(value as i32),
        SettableKind::Boolean => Value::Boolean(value != 0.0),
    }
}

fn benchmark_experiment(name: &str, args: &TuiArgs) -> anyhow::Result<Experiment> {
    let benchmark = Benchmark::by_name(name)?;
    let defaults = RunConfig::default();
    let config = run_config(
        &benchmark,
        algorithm_by_name("mfde")?,
        args.population.unwrap_or(defaults.population_size),
        args.generations.unwrap_or(defaults.generations),
        args.seed.unwrap_or(defaults.seed),
        args.threads.unwrap_or(defaults.threads),
    );
    Ok(Experiment {
        name: benchmark.name().to_owned(),
        problem: Box::new(benchmark),
        config,
        units: BTreeMap::new(),
        responses: None,
    })
}

/// The run directory. TODO(merge exp): replace by `crate::experiment`'s run-directory
/// writer, so that the TUI writes exactly what `mfde optimize` writes.
struct RunDirectory<'a> {
    out: &'a Path,
    problem: &'a dyn Problem,
    config: &'a RunConfig,
    exports: usize,
}

#[derive(Serialize)]
struct RunRecord<'a> {
    mfde_version: &'static str,
    problem: &'a str,
    config: &'a RunConfig,
    outcome: &'static str,
    generations_completed: usize,
    evaluations: usize,
    wall_seconds: f64,
    seconds_per_generation: f64,
    dropped_snapshots: u64,
}

impl<'a> RunDirectory<'a> {
    fn new(out: &'a Path, problem: &'a dyn Problem, config: &'a RunConfig) -> Self {
        RunDirectory {
            out,
            problem,
            config,
            exports: 0,
        }
    }

    fn write_front(&self, path: &Path, runner: &Runner<'_>) -> anyhow::Result<()> {
        let mut header = self.problem.variable_names();
        header.extend(self.problem.objective_names());
        header.push("rank".to_owned());
        let rows = runner.population().iter().filter_map(|individual| {
            let objectives = individual.objectives()?;
            let mut row: Vec<String> = individual.x.iter().map(f64::to_string).collect();
            row.extend(objectives.iter().map(f64::to_string));
            row.push(individual.rank.to_string());
            Some(row)
        });
        write_csv_atomically(path, &header, rows)
    }
}

impl RunRecorder for RunDirectory<'_> {
    type Error = anyhow::Error;

    fn record(&mut self, _snapshot: &GenerationSnapshot) {}

    fn export(&mut self, runner: &Runner<'_>) -> anyhow::Result<PathBuf> {
        self.exports += 1;
        let path = self.out.join(format!(
            "export-{:02}-gen{}.csv",
            self.exports,
            runner.generation()
        ));
        self.write_front(&path, runner)?;
        Ok(path)
    }

    fn finish(&mut self, runner: &Runner<'_>, timing: &RunTiming) -> anyhow::Result<PathBuf> {
        self.write_front(&self.out.join("front.csv"), runner)?;
        let generations = runner.generation();
        let record = RunRecord {
            mfde_version: env!("CARGO_PKG_VERSION"),
            problem: self.problem.name(),
            config: self.config,
            outcome: if timing.finished {
                "finished"
            } else {
                "stopped"
            },
            generations_completed: generations,
            evaluations: runner.snapshot().evaluations,
            wall_seconds: timing.optimisation_seconds,
            seconds_per_generation: timing.optimisation_seconds / generations.max(1) as f64,
            dropped_snapshots: timing.dropped_snapshots,
        };
        write_json_atomically(&self.out.join("run.json"), &record)?;
        Ok(self.out.to_path_buf())
    }
}
