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

use super::optimize::{algorithm_by_name, final_quality, run_config};
use crate::tui_bridge::convert;
use crate::tui_bridge::response::{self, ResponseSetup};
use crate::tui_bridge::worker::{
    self, Channels, RunRecorder, RunTiming, SNAPSHOT_CHANNEL_CAPACITY,
};
use mfde::experiment::config::{ConfigSource, ExperimentConfig};
use mfde::experiment::fmu_problem::{FailureLog, FmuProblem};
use mfde::experiment::plots::{FrontPlot, NamedPoint, axis_label, write_front_plot};
use mfde::experiment::pool::SettableKind;
use mfde::experiment::presets::locate_fmu;
use mfde::experiment::run_dir::{FmuRecord, RunDirectory, RunRecord, write_front};
use mfde::experiment::tradeoff::tradeoff_point;
use mfde::fmi::Fmu;
use mfde::fmi::model_description::Value;
use mfde::optim::observer::GenerationSnapshot;
use mfde::optim::problem::Problem;
use mfde::optim::problems::Benchmark;
use mfde::optim::run::{RunConfig, Runner};
use mfde::paper::literature::literature_points as published_points;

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
    /// What run.json records as the source (`preset paper-5obj`, a path, `benchmark`).
    source: String,
    problem: ExperimentProblem,
    config: RunConfig,
    /// Unit of each objective and design variable that has one, by name.
    units: BTreeMap<String, String>,
    responses: Option<ResponseSetup>,
    fmu: Option<FmuRecord>,
}

enum ExperimentProblem {
    Benchmark(Benchmark),
    Fmu(FmuProblem),
}

impl ExperimentProblem {
    fn as_problem(&self) -> &dyn Problem {
        match self {
            ExperimentProblem::Benchmark(benchmark) => benchmark,
            ExperimentProblem::Fmu(problem) => problem,
        }
    }

    fn threads(&self, config: &RunConfig) -> usize {
        match self {
            ExperimentProblem::Benchmark(_) => config.threads,
            ExperimentProblem::Fmu(problem) => problem.threads(),
        }
    }

    /// The figures batch mode adds to run.json for this kind of problem.
    fn complete(&self, runner: &Runner<'_>, record: &mut RunRecord) {
        match self {
            ExperimentProblem::Benchmark(benchmark) => {
                let (hypervolume, igd) = final_quality(runner, benchmark);
                record.final_hypervolume = Some(hypervolume);
                record.final_igd = Some(igd);
            }
            ExperimentProblem::Fmu(problem) => record.failures = problem.failures(),
        }
    }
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
    let problem = experiment.problem.as_problem();
    let designs = convert::literature_designs(published_points(), &problem.variable_names());
    let literature = convert::literature_points(problem, designs);
    let units = |name: &str| experiment.units.get(name).cloned();
    let info = convert::problem_info(problem, &units, literature.clone());
    let mut recorder = TuiRecorder {
        dir: RunDirectory::create(&out, problem)?,
        experiment: &experiment,
        literature,
        exports: 0,
    };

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
    let (ui, results) = thread::scope(|scope| {
        let optimiser = thread::Builder::new()
            .name("mfde-optimiser".into())
            .spawn_scoped(scope, || {
                worker::run(
                    problem,
                    experiment.config.clone(),
                    &mut recorder,
                    convert::trade_off_index,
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

/// A preset or a configuration file, evaluated through the FMU.
fn fmu_experiment(args: &TuiArgs) -> anyhow::Result<Experiment> {
    let (name, source) = match &args.config {
        Some(path) => (
            path.file_stem()
                .map_or_else(|| "config".to_owned(), |s| s.to_string_lossy().into_owned()),
            ConfigSource::File(path),
        ),
        None => (args.preset.clone(), ConfigSource::Preset(&args.preset)),
    };
    let (mut config, source) = ExperimentConfig::load(source)?;
    let optimizer = &mut config.optimizer;
    optimizer.seed = args.seed.unwrap_or(optimizer.seed);
    optimizer.population = args.population.unwrap_or(optimizer.population);
    optimizer.generations = args.generations.unwrap_or(optimizer.generations);
    let fmu_path = locate_fmu(args.fmu.as_deref().or(config.fmu.path.as_deref()))?;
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
    let model = fmu.model_description();
    let record = FmuRecord {
        path: fmu_path.clone(),
        guid: model.guid.clone(),
        model_name: model.model_name.clone(),
    };
    let problem = FmuProblem::new(&fmu, spec, args.threads.unwrap_or(0))?;
    Ok(Experiment {
        name,
        source,
        problem: ExperimentProblem::Fmu(problem),
        config: run_config,
        units,
        responses: Some(responses),
        fmu: Some(record),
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
        source: "benchmark".to_owned(),
        problem: ExperimentProblem::Benchmark(benchmark),
        config,
        units: BTreeMap::new(),
        responses: None,
        fmu: None,
    })
}

/// The run directory of batch mode, plus the snapshots the user exports.
struct TuiRecorder<'a> {
    dir: RunDirectory,
    experiment: &'a Experiment,
    /// The published designs as evaluated for the UI, for the exported plots.
    literature: Vec<mfde_tui::LiteraturePoint>,
    exports: usize,
}

impl TuiRecorder<'_> {
    /// The population in the plane of the first two objectives, as batch mode plots it.
    fn front_plot(&self, runner: &Runner<'_>) -> Option<FrontPlot> {
        let names = self.experiment.problem.as_problem().objective_names();
        if names.len() < 2 {
            return None;
        }
        let label = |k: usize| {
            axis_label(
                &names[k],
                self.experiment.units.get(&names[k]).map(String::as_str),
            )
        };
        let plane = |f: &[f64]| (f[0], f[1]);
        let (mut first_front, mut dominated) = (Vec::new(), Vec::new());
        for individual in runner.population() {
            if let Some(f) = individual.objectives() {
                let points = if individual.rank == 0 {
                    &mut first_front
                } else {
                    &mut dominated
                };
                points.push(plane(f));
            }
        }
        let front: Vec<Vec<f64>> = runner
            .first_front()
            .iter()
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect();
        let trade_off = tradeoff_point(&front).map(|t| {
            let (x, y) = plane(&front[t.index]);
            NamedPoint {
                label: "trade-off".to_owned(),
                x,
                y,
            }
        });
        let literature = self
            .literature
            .iter()
            .map(|p| {
                let (x, y) = plane(&p.objectives);
                NamedPoint {
                    label: p.label.clone(),
                    x,
                    y,
                }
            })
            .collect();
        Some(FrontPlot {
            title: format!(
                "{}, generation {}",
                self.experiment.name,
                runner.generation()
            ),
            x_label: label(0),
            y_label: label(1),
            dominated,
            first_front,
            literature,
            trade_off,
        })
    }
}

impl RunRecorder for TuiRecorder<'_> {
    type Error = anyhow::Error;

    fn record(&mut self, runner: &Runner<'_>, snapshot: &GenerationSnapshot) {
        self.dir.record(runner, snapshot);
    }

    /// `export-NN-genG.csv` (the population as in front.csv) and, with two objectives
    /// or more, `export-NN-genG.svg`.
    fn export(&mut self, runner: &Runner<'_>) -> anyhow::Result<PathBuf> {
        self.exports += 1;
        let stem = format!("export-{:02}-gen{}", self.exports, runner.generation());
        let csv = self.dir.file(&format!("{stem}.csv"));
        write_front(&csv, self.experiment.problem.as_problem(), runner)?;
        if let Some(plot) = self.front_plot(runner) {
            let svg = self.dir.file(&format!("{stem}.svg"));
            write_front_plot(&svg, &plot)?;
            return Ok(svg.with_extension("{csv,svg}"));
        }
        Ok(csv)
    }

    fn finish(&mut self, runner: &Runner<'_>, timing: &RunTiming) -> anyhow::Result<PathBuf> {
        let experiment = self.experiment;
        let snapshot = runner.snapshot();
        let config = runner.config().clone();
        let wall_seconds = timing.optimisation_seconds;
        let mut record = RunRecord {
            mfde_version: env!("CARGO_PKG_VERSION"),
            problem: experiment.problem.as_problem().name().to_owned(),
            source: experiment.source.clone(),
            fmu: experiment.fmu.clone(),
            seed: config.seed,
            threads: experiment.problem.threads(&config),
            config,
            outcome: if timing.finished {
                "finished"
            } else {
                "interrupted"
            },
            generations_completed: runner.generation(),
            resumed_from_generation: None,
            evaluations: snapshot.evaluations,
            failed_evaluations: snapshot.failed_evaluations,
            failures: FailureLog::default(),
            wall_seconds,
            evaluations_per_second: timing.timed_evaluations as f64 / wall_seconds.max(1e-9),
            final_hypervolume: snapshot.hypervolume,
            final_igd: None,
        };
        experiment.problem.complete(runner, &mut record);
        self.dir
            .write_results(experiment.problem.as_problem(), runner, &record)?;
        Ok(self.dir.path().to_owned())
    }
}
