//! `mfde optimize`: one optimisation run, of the vehicle FMU (a built-in `--preset` or a
//! `--config` file) or of a benchmark `--problem`, writing its run directory
//! ([`crate::experiment::run_dir`]). `--print-config` prints a preset's TOML, `--resume`
//! continues a run from its checkpoint.
//!
//! Ctrl-C stops after the current generation, writes the results and a checkpoint, says
//! where, and exits with code 130; `--resume <dir>` then ends with the same results as
//! an uninterrupted run.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{ArgGroup, Args};

use crate::experiment::config::{ConfigSource, ExperimentConfig};
use crate::experiment::fmu_problem::{FailureLog, FmuProblem};
use crate::experiment::interrupt::{INTERRUPTED_EXIT_CODE, stop_flag};
use crate::experiment::presets::{locate_fmu, preset};
use crate::experiment::progress::Progress;
use crate::experiment::run_dir::{FmuRecord, RunDirectory, RunRecord, files};
use crate::fmi::Fmu;
use crate::optim::algorithms::AlgorithmConfig;
use crate::optim::indicators::{hypervolume, igd};
use crate::optim::problem::Problem;
use crate::optim::problems::Benchmark;
use crate::optim::run::{Checkpoint, RunConfig, Runner};

/// Arguments of `mfde optimize`.
#[derive(Debug, Args)]
#[command(group(
    ArgGroup::new("source")
        .required(true)
        .args(["problem", "preset", "config", "resume", "print_config"])
))]
pub struct OptimizeArgs {
    /// Built-in experiment on the vehicle FMU: paper-acc-v1, paper-acc-v2, paper-acc-d1,
    /// paper-acc-d2, paper-5obj.
    #[arg(long)]
    pub preset: Option<String>,
    /// Experiment configuration file (TOML; see `--print-config paper-5obj`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Benchmark problem: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, dtlz2-5.
    #[arg(long)]
    pub problem: Option<String>,
    /// Continue the run in this directory from its checkpoint.json.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Print a preset's TOML configuration and exit.
    #[arg(long, value_name = "PRESET")]
    pub print_config: Option<String>,
    /// The FMU (default for presets: $MFDE_FMU, then <exe dir>/../fmu/Vehicle5Dof.fmu,
    /// then ./target/fmu/Vehicle5Dof.fmu).
    #[arg(long, value_name = "FILE")]
    pub fmu: Option<PathBuf>,
    /// Algorithm: mfde (faithful), mfde-plus (improved), mfde-hv (hypervolume survival),
    /// nsga2, gde3 [default: mfde, or the configuration's].
    #[arg(long)]
    pub algorithm: Option<String>,
    /// Population size [default: 80, or the configuration's].
    #[arg(long)]
    pub population: Option<usize>,
    /// Generations after the initial population [default: 240, or the configuration's].
    #[arg(long)]
    pub generations: Option<usize>,
    /// Seed of the run's random number generator [default: 1, or the configuration's].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluation threads; results do not depend on it [default: all cores for FMU runs,
    /// 1 for benchmarks].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write checkpoint.json every K generations (0: only at the end) [default: 10, or
    /// the configuration's].
    #[arg(long, value_name = "K")]
    pub checkpoint_every: Option<usize>,
    /// Stop after generation G as Ctrl-C does (results and a checkpoint are written,
    /// exit code 0), e.g. to split a long run into time-limited batch jobs; continue
    /// with --resume.
    #[arg(long, value_name = "G")]
    pub stop_at: Option<usize>,
    /// Evaluate in child processes: an FMU that crashes or hangs costs one evaluation.
    #[arg(long)]
    pub isolate: bool,
    /// With --isolate: kill an evaluation's child after this many seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = crate::experiment::isolate::DEFAULT_EVAL_TIMEOUT_SECONDS, requires = "isolate")]
    pub eval_timeout: f64,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", required_unless_present_any = ["print_config", "resume"])]
    pub out: Option<PathBuf>,
}

/// The default configuration of a named algorithm, or an error listing the valid names.
pub fn algorithm_by_name(name: &str) -> anyhow::Result<AlgorithmConfig> {
    AlgorithmConfig::from_name(name).with_context(|| {
        format!(
            "unknown algorithm `{name}`; valid algorithms are: {}",
            AlgorithmConfig::NAMES.join(", ")
        )
    })
}

/// A run's settings for one benchmark, with the baseline's HV reference point.
pub fn run_config(
    benchmark: &Benchmark,
    algorithm: AlgorithmConfig,
    population: usize,
    generations: usize,
    seed: u64,
    threads: usize,
) -> RunConfig {
    RunConfig {
        algorithm,
        population_size: population,
        generations,
        seed,
        hv_reference: Some(benchmark.hypervolume_reference()),
        threads,
    }
}

/// Hypervolume (at the baseline's reference point) and IGD (against the sampled true
/// front) of the final non-dominated set.
pub fn final_quality(runner: &Runner<'_>, benchmark: &Benchmark) -> (f64, f64) {
    let front: Vec<Vec<f64>> = runner
        .first_front()
        .into_iter()
        .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
        .collect();
    (
        hypervolume(&front, &benchmark.hypervolume_reference()),
        igd(&front, &benchmark.pareto_front()),
    )
}

/// Runs `mfde optimize`; a run stopped by Ctrl-C exits with code 130 once its files are
/// written and every FMU instance and temporary directory is released.
pub fn run(args: OptimizeArgs) -> anyhow::Result<()> {
    if let Some(name) = &args.print_config {
        print!("{}", preset(name)?);
        return Ok(());
    }
    match run_session(&args)? {
        Ending::Interrupted { .. } => std::process::exit(INTERRUPTED_EXIT_CODE),
        Ending::Finished | Ending::StoppedAt { .. } => Ok(()),
    }
}

/// How a session ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ending {
    /// All generations made.
    Finished,
    /// Ctrl-C after this generation.
    Interrupted { generation: usize },
    /// `--stop-at` reached.
    StoppedAt { generation: usize },
}

impl Ending {
    fn name(self) -> &'static str {
        match self {
            Ending::Finished => "finished",
            Ending::Interrupted { .. } => "interrupted",
            Ending::StoppedAt { .. } => "stopped",
        }
    }
}

/// Where a session's problem comes from.
enum Source {
    Benchmark(Benchmark),
    Fmu {
        config: Box<ExperimentConfig>,
        origin: String,
    },
}

/// What one session does besides the problem.
struct Session {
    out: PathBuf,
    source: Source,
    /// `None` = a new run; else the checkpoint to continue from.
    checkpoint: Option<Checkpoint>,
    threads: Option<usize>,
    checkpoint_every: usize,
    stop_at: Option<usize>,
    quiet: bool,
    /// `Some(timeout)` with --isolate.
    isolate: Option<std::time::Duration>,
}

fn run_session(args: &OptimizeArgs) -> anyhow::Result<Ending> {
    let session = match &args.resume {
        Some(dir) => resumed_session(args, dir)?,
        None => new_session(args)?,
    };
    match &session.source {
        Source::Benchmark(benchmark) => run_benchmark(&session, benchmark, args),
        Source::Fmu { config, origin } => run_fmu(&session, config, origin),
    }
}

fn new_session(args: &OptimizeArgs) -> anyhow::Result<Session> {
    let out = args.out.clone().context("--out is required")?;
    let (source, checkpoint_every) = if let Some(name) = &args.problem {
        (Source::Benchmark(Benchmark::by_name(name)?), 10)
    } else {
        let (config, origin) = experiment_config(args)?;
        let every = config.output.checkpoint_every;
        (
            Source::Fmu {
                config: Box::new(config),
                origin,
            },
            every,
        )
    };
    Ok(Session {
        out,
        source,
        checkpoint: None,
        threads: args.threads,
        checkpoint_every: args.checkpoint_every.unwrap_or(checkpoint_every),
        stop_at: args.stop_at,
        quiet: args.quiet,
        isolate: isolation(args)?,
    })
}

/// The preset or file, with the command line's overrides applied.
fn experiment_config(args: &OptimizeArgs) -> anyhow::Result<(ExperimentConfig, String)> {
    let source = match (&args.preset, &args.config) {
        (Some(name), _) => ConfigSource::Preset(name),
        (None, Some(path)) => ConfigSource::File(path),
        (None, None) => bail!("give --preset or --config"),
    };
    let (mut config, origin) = ExperimentConfig::load(source)?;
    let o = &mut config.optimizer;
    if let Some(algorithm) = &args.algorithm {
        algorithm_by_name(algorithm)?;
        o.algorithm = algorithm.clone();
    }
    o.population = args.population.unwrap_or(o.population);
    o.generations = args.generations.unwrap_or(o.generations);
    o.seed = args.seed.unwrap_or(o.seed);
    if let Some(every) = args.checkpoint_every {
        config.output.checkpoint_every = every;
    }
    if let Some(fmu) = &args.fmu {
        config.fmu.path = Some(fmu.clone());
    }
    Ok((config, origin))
}

/// The evaluation timeout of --isolate, checked.
fn isolation(args: &OptimizeArgs) -> anyhow::Result<Option<std::time::Duration>> {
    if !args.isolate {
        return Ok(None);
    }
    match std::time::Duration::try_from_secs_f64(args.eval_timeout) {
        Ok(timeout) if !timeout.is_zero() => Ok(Some(timeout)),
        _ => bail!(
            "--eval-timeout {} must be a positive number of seconds",
            args.eval_timeout
        ),
    }
}

fn resumed_session(args: &OptimizeArgs, dir: &Path) -> anyhow::Result<Session> {
    let changed = [
        ("--algorithm", args.algorithm.is_some()),
        ("--population", args.population.is_some()),
        ("--generations", args.generations.is_some()),
        ("--seed", args.seed.is_some()),
    ];
    if let Some((flag, _)) = changed.iter().find(|(_, given)| *given) {
        bail!(
            "{flag} cannot change a resumed run (its results would no longer match the uninterrupted run); start a new run with --out instead"
        );
    }
    let checkpoint = RunDirectory::load_checkpoint(dir)?;
    let (source, every) = if checkpoint.problem.starts_with("fmu:") {
        let path = dir.join(files::CONFIG);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {} to resume", path.display()))?;
        let mut config = ExperimentConfig::parse(&text, &path.display().to_string())?;
        if let Some(fmu) = &args.fmu {
            config.fmu.path = Some(fmu.clone());
        }
        let every = config.output.checkpoint_every;
        let origin = format!("resumed {}", dir.display());
        (
            Source::Fmu {
                config: Box::new(config),
                origin,
            },
            every,
        )
    } else {
        (
            Source::Benchmark(Benchmark::by_name(&checkpoint.problem)?),
            10,
        )
    };
    Ok(Session {
        out: dir.to_owned(),
        source,
        checkpoint: Some(checkpoint),
        threads: args.threads,
        checkpoint_every: args.checkpoint_every.unwrap_or(every),
        stop_at: args.stop_at,
        quiet: args.quiet,
        isolate: isolation(args)?,
    })
}

fn run_benchmark(
    session: &Session,
    benchmark: &Benchmark,
    args: &OptimizeArgs,
) -> anyhow::Result<Ending> {
    let threads = session.threads.unwrap_or(1);
    let runner = match &session.checkpoint {
        Some(checkpoint) => {
            let mut checkpoint = checkpoint.clone();
            checkpoint.config.threads = threads;
            Runner::resume(benchmark, checkpoint)?
        }
        None => {
            let algorithm = algorithm_by_name(args.algorithm.as_deref().unwrap_or("mfde"))?;
            let config = run_config(
                benchmark,
                algorithm,
                args.population.unwrap_or(80),
                args.generations.unwrap_or(240),
                args.seed.unwrap_or(1),
                threads,
            );
            Runner::new(benchmark, config)?
        }
    };
    let context = RecordContext {
        source: "benchmark".to_owned(),
        fmu: None,
        threads,
    };
    drive(session, benchmark, runner, &context, &|runner, record| {
        let (hv, igd) = final_quality(runner, benchmark);
        record.final_hypervolume = Some(hv);
        record.final_igd = Some(igd);
    })
}

fn run_fmu(session: &Session, config: &ExperimentConfig, origin: &str) -> anyhow::Result<Ending> {
    let fmu_path = locate_fmu(config.fmu.path.as_deref())?;
    let fmu = Fmu::open(&fmu_path)
        .with_context(|| format!("cannot open the FMU {}", fmu_path.display()))?;
    let model = fmu.model_description();
    let spec = config.problem_spec(model)?;
    let threads = session.threads.unwrap_or(0);
    let problem = match session.isolate {
        None => FmuProblem::new(&fmu, spec, threads)?,
        Some(timeout) => {
            let command = crate::experiment::isolate::WorkerCommand::current_exe()?;
            let pool = crate::experiment::isolate::IsolatedPool::new(
                &fmu_path, &spec.plan, threads, timeout, command,
            )?;
            FmuProblem::with_evaluator(spec, Box::new(pool))
        }
    };
    let runner = match &session.checkpoint {
        Some(checkpoint) => Runner::resume(&problem, checkpoint.clone())?,
        None => {
            std::fs::create_dir_all(&session.out).with_context(|| {
                format!(
                    "cannot create the output directory {}",
                    session.out.display()
                )
            })?;
            let mut saved = config.clone();
            saved.fmu.path = Some(std::path::absolute(&fmu_path).unwrap_or(fmu_path.clone()));
            crate::cli::output::write_atomically(&session.out.join(files::CONFIG), |out| {
                std::io::Write::write_all(out, saved.to_toml().as_bytes())
            })?;
            Runner::new(&problem, config.run_config()?)?
        }
    };
    let context = RecordContext {
        source: origin.to_owned(),
        fmu: Some(FmuRecord {
            path: fmu_path.clone(),
            guid: model.guid.clone(),
            model_name: model.model_name.clone(),
        }),
        threads: problem.threads(),
    };
    drive(session, &problem, runner, &context, &|_, record| {
        record.failures = problem.failures();
        record.final_hypervolume = None;
    })
}

/// What run.json needs beyond the runner.
struct RecordContext {
    source: String,
    fmu: Option<FmuRecord>,
    threads: usize,
}

/// Runs generations until the end or Ctrl-C, checkpointing on the way, then writes the
/// results; `finish_record` adds problem-specific figures to run.json.
fn drive(
    session: &Session,
    problem: &dyn Problem,
    mut runner: Runner<'_>,
    context: &RecordContext,
    finish_record: &dyn Fn(&Runner<'_>, &mut RunRecord),
) -> anyhow::Result<Ending> {
    let started = Instant::now();
    let start_generation = runner.generation();
    let evaluations_before = runner.snapshot().evaluations;
    let resumed = session.checkpoint.as_ref().map(|c| c.generation);
    let mut dir = match resumed {
        Some(generation) => RunDirectory::resume(&session.out, problem, generation)?,
        None => RunDirectory::create(&session.out, problem)?,
    };
    let stop = stop_flag();
    let total = runner.snapshot().generations;
    let mut progress = Progress::new(total, start_generation, session.quiet);
    let outcome = generations(&mut runner, &mut dir, &mut progress, session, &stop)?;
    progress.finish();
    let snapshot = runner.snapshot();
    let wall_seconds = started.elapsed().as_secs_f64();
    let session_evaluations = snapshot.evaluations - evaluations_before;
    let mut record = RunRecord {
        mfde_version: env!("CARGO_PKG_VERSION"),
        problem: problem.name().to_owned(),
        source: context.source.clone(),
        fmu: context.fmu.clone(),
        config: runner.checkpoint().config,
        seed: runner.checkpoint().config.seed,
        threads: context.threads,
        outcome: outcome.name(),
        generations_completed: runner.generation(),
        resumed_from_generation: resumed,
        evaluations: snapshot.evaluations,
        failed_evaluations: snapshot.failed_evaluations,
        failures: FailureLog::default(),
        wall_seconds,
        evaluations_per_second: session_evaluations as f64 / wall_seconds.max(1e-9),
        final_hypervolume: snapshot.hypervolume,
        final_igd: None,
    };
    finish_record(&runner, &mut record);
    if record.final_hypervolume.is_none() {
        record.final_hypervolume = snapshot.hypervolume;
    }
    dir.write_results(problem, &runner, &record)?;
    report(&record, &session.out, outcome);
    Ok(outcome)
}

/// The generation loop: record, checkpoint, stop on request, step.
fn generations(
    runner: &mut Runner<'_>,
    dir: &mut RunDirectory,
    progress: &mut Progress,
    session: &Session,
    stop: &AtomicBool,
) -> anyhow::Result<Ending> {
    let start = runner.generation();
    loop {
        let snapshot = runner.snapshot();
        dir.record(runner, &snapshot);
        progress.update(&snapshot);
        let generation = snapshot.generation;
        let every = session.checkpoint_every;
        if every > 0
            && generation > start
            && generation.is_multiple_of(every)
            && !runner.is_finished()
        {
            dir.write_tables()?;
            dir.write_checkpoint(runner)?;
        }
        if stop.load(Ordering::SeqCst) {
            return Ok(Ending::Interrupted { generation });
        }
        if session.stop_at == Some(generation) && !runner.is_finished() {
            return Ok(Ending::StoppedAt { generation });
        }
        if runner.is_finished() {
            return Ok(Ending::Finished);
        }
        runner.step();
    }
}

fn report(record: &RunRecord, out: &Path, outcome: Ending) {
    let failures = if record.failed_evaluations > 0 {
        format!(", {} failed evaluations", record.failed_evaluations)
    } else {
        String::new()
    };
    let hv = record
        .final_hypervolume
        .map_or_else(String::new, |hv| format!(", HV {hv:.6}"));
    let igd = record
        .final_igd
        .map_or_else(String::new, |igd| format!(", IGD {igd:.6}"));
    match outcome {
        Ending::Finished => println!(
            "{} on {}: {} generations, {} evaluations{failures}{hv}{igd}, {:.2} s; results in {}",
            record.config.algorithm.name(),
            record.problem,
            record.generations_completed,
            record.evaluations,
            record.wall_seconds,
            out.display()
        ),
        Ending::Interrupted { generation } | Ending::StoppedAt { generation } => eprintln!(
            "{} after generation {generation}: results and checkpoint written to {}; continue with `mfde optimize --resume {}`",
            outcome.name(),
            out.display(),
            out.display()
        ),
    }
}
