//! What `mfde optimize` and `mfde tui` share: the command-line options of a run
//! ([`RunArgs`]), and turning them into a problem, a runner (new or resumed from a
//! checkpoint) and the observers every run has (the run directory, the event stream);
//! with `--improve-on`, the baseline design, evaluated first, and the problem restricted
//! to the designs that dominate it ([`Target`]). Both commands then hand the runner to
//! one [`Driver`].

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, anyhow, bail};
use clap::{ArgGroup, Args};

use mfde::experiment::baseline::{BaselineRecord, resolve_design};
use mfde::experiment::config::{ConfigSource, DEFAULT_ALGORITHM, ExperimentConfig, MAX_SEED};
use mfde::experiment::events::EventStream;
use mfde::experiment::fmu_problem::FmuProblem;
use mfde::experiment::isolate::{DEFAULT_EVAL_TIMEOUT_SECONDS, IsolatedPool, WorkerCommand};
use mfde::experiment::output::{claim_output_directory, write_atomically};
use mfde::experiment::presets::locate_fmu;
use mfde::experiment::run_dir::{
    FmuRecord, RecordExtras, RecordedGuid, RunDirectory, RunInfo, SpecRecord, files,
};
use mfde::fmi::Fmu;
use mfde::optim::algorithms::AlgorithmConfig;
use mfde::optim::driver::{Driver, DriverSettings};
use mfde::optim::improve::{Baseline, Dominating};
use mfde::optim::indicators::{hypervolume, igd};
use mfde::optim::observer::RunView;
use mfde::optim::problem::Problem;
use mfde::optim::problems::Benchmark;
use mfde::optim::run::{Checkpoint, RunConfig, Runner};
use mfde::paper::literature::LITERATURE_CSV;

use crate::distributed::{Cluster, Distributed, Timeouts};

/// The options of one run, the same for `mfde optimize` and `mfde tui`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("evaluation_mode").args(["isolate", "distributed"]).multiple(true)))]
pub struct RunArgs {
    /// Built-in experiment on the vehicle FMU: paper-acc-v1, paper-acc-v2, paper-acc-d1,
    /// paper-acc-d2, paper-5obj (the paper's), paper-5obj-robust (the mean over roads
    /// 1-16), paper-5obj-robust-q95, paper-5obj-robust-constrained (rattle space <= 5 cm),
    /// comfort-holding (ISO 2631-1 comfort against dynamic tyre load, rattle space <= 5 cm),
    /// comfort-holding-robust (the same over roads 1-16).
    #[arg(long, conflicts_with_all = ["config", "problem", "resume"])]
    pub preset: Option<String>,
    /// Experiment configuration file (TOML; see `mfde optimize --print-config paper-5obj`).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["problem", "resume"])]
    pub config: Option<PathBuf>,
    /// Benchmark problem: zdt1, zdt2, zdt3, zdt4, zdt6, dtlz1, dtlz2, dtlz2-5, and the
    /// constrained bnh, srn, tnk, osy.
    #[arg(long, conflicts_with = "resume")]
    pub problem: Option<String>,
    /// Continue the run in this directory from its checkpoint.json.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// The FMU (default for presets: $MFDE_FMU, then <exe dir>/../fmu/Vehicle5Dof.fmu,
    /// then ./target/fmu/Vehicle5Dof.fmu).
    #[arg(long, value_name = "FILE", conflicts_with = "problem")]
    pub fmu: Option<PathBuf>,
    /// Algorithm: mfde (faithful), mfde-plus (improved), mfde-hv (hypervolume survival),
    /// nsga2, gde3 [default: the configuration's; mfde-hv, the best on the benchmarks,
    /// for --problem and configurations that name none; the paper presets use mfde]. Over
    /// a configuration, its MFDE options (cr, diversity, repair, mutation) carry over to
    /// the MFDE variants and are left out, with a note, for nsga2 and gde3.
    #[arg(long)]
    pub algorithm: Option<String>,
    /// Population size [default: 80, or the configuration's].
    #[arg(long)]
    pub population: Option<usize>,
    /// Generations after the initial population [default: 240, or the configuration's].
    #[arg(long)]
    pub generations: Option<usize>,
    /// Seed of the run's random number generator, 0 to 9223372036854775807 (2^63 - 1,
    /// the largest integer of the run's saved TOML configuration) [default: 1, or the
    /// configuration's].
    #[arg(long, value_parser = parse_seed)]
    pub seed: Option<u64>,
    /// Evaluation threads, 0 (all cores) to 1024; results do not depend on it [default:
    /// all cores for FMU runs, 1 for benchmarks].
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Write checkpoint.json every K generations (0: only at the end) [default: 10, or
    /// the configuration's].
    #[arg(long, value_name = "K")]
    pub checkpoint_every: Option<usize>,
    /// Stop after generation G as Ctrl-C does (results and a checkpoint are written,
    /// exit code 0), e.g. to split a long run into time-limited batch jobs; continue
    /// with --resume. With --resume, G must be after the checkpoint's generation (else
    /// the resume is refused, naming it).
    #[arg(long, value_name = "G")]
    pub stop_at: Option<usize>,
    /// Also write every evaluation and generation as JSON lines to FILE (schema in
    /// `mfde::experiment::events`); appended to on --resume.
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// Evaluate in child processes: an FMU that crashes or hangs costs one evaluation.
    #[arg(long)]
    pub isolate: bool,
    /// FMU runs: also write every design's values on every scenario to
    /// evaluations.csv (kept on --resume).
    #[arg(long, conflicts_with = "problem")]
    pub per_scenario: bool,
    /// With --isolate: kill an evaluation's child after this many seconds [default: 60].
    /// With --distributed alone: abort the MPI job when an evaluation takes longer.
    /// From 0.001 to 1000000 s (about 11.6 days).
    #[arg(long, value_name = "SECONDS", requires = "evaluation_mode", value_parser = parse_eval_timeout)]
    pub eval_timeout: Option<f64>,
    /// Evaluate on the other ranks of an MPI job, `mpirun -np N mfde optimize ...
    /// --distributed mpi` (a build with the `mpi` feature; docs/CLUSTER.md): rank 0 runs
    /// the optimizer and writes every file; --threads is per rank [default: 1 per rank].
    #[arg(long, value_enum, value_name = "KIND")]
    pub distributed: Option<Distributed>,
    /// Search only for designs that dominate DESIGN, evaluated first in the run's own
    /// scenarios and statistics: a label (looked up in the literature table of the
    /// vehicle's published designs, e.g. "F'", or in --designs), or every design
    /// variable as name=value,... (e.g. x1=0.5,x2=0.1,... for zdt1). Its objective values
    /// become upper bounds, added to the configuration's constraints; the run ends with
    /// the designs that dominate it and their gain in % per objective, in
    /// improvements.csv, or, if none does, the closest one (docs/DECIDE.md).
    #[arg(long, value_name = "DESIGN")]
    pub improve_on: Option<String>,
    /// With --improve-on LABEL: the CSV to look the label up in (a `point` column of
    /// labels and one column per design variable) instead of the literature table.
    #[arg(long, value_name = "FILE", requires = "improve_on")]
    pub designs: Option<PathBuf>,
}

/// A `--seed`: a whole number from 0 to [`MAX_SEED`], the same range for every command
/// and every kind of run (an FMU run saves its seed in `config.toml`, whose integers are
/// 64-bit signed).
pub fn parse_seed(text: &str) -> Result<u64, String> {
    let range = format!("a whole number from 0 to {MAX_SEED} (2^63 - 1)");
    match text.parse::<u64>() {
        Ok(seed) if seed <= MAX_SEED => Ok(seed),
        _ => Err(format!("the seed must be {range}")),
    }
}

/// The most threads a `--threads` may ask for: more than the hardware threads of the
/// largest machines (two 192-core sockets with SMT give 768), and few enough that the
/// instances made up front (one FMU instance, or with `--isolate` one child process,
/// per thread) stay within a machine's memory and process limits. A fixed number
/// rather than a multiple of the cores: an MPI job's ranks parse the same command line
/// on nodes that may differ, and a script must not run on one machine and be refused
/// on the next.
pub const MAX_THREADS: usize = 1024;

/// A `--threads`: 0 (all cores) or a count up to [`MAX_THREADS`], for every command
/// that takes one.
pub fn parse_threads(text: &str) -> Result<usize, String> {
    let range = format!("0 (all cores) or a whole number from 1 to {MAX_THREADS}");
    match text.trim().parse::<u64>() {
        Ok(threads) if threads <= MAX_THREADS as u64 => Ok(threads as usize),
        Ok(threads) => Err(format!(
            "{threads} threads are more than the {MAX_THREADS} mfde allows (each thread gets its own FMU instance, made up front); give {range}, e.g. 0 for one per core"
        )),
        Err(_) => Err(format!("the thread count must be {range}")),
    }
}

/// The shortest `--eval-timeout`, s.
pub const MIN_EVAL_TIMEOUT_SECONDS: f64 = 1e-3;
/// The longest `--eval-timeout`, s (about 11.6 days): longer than any batch job's
/// wall-time limit, so in effect no limit, while the timeout arithmetic (a rank's
/// deadline is the timeout times its jobs) stays far from overflowing.
pub const MAX_EVAL_TIMEOUT_SECONDS: f64 = 1e6;

/// An `--eval-timeout` in seconds, from [`MIN_EVAL_TIMEOUT_SECONDS`] to
/// [`MAX_EVAL_TIMEOUT_SECONDS`].
pub fn parse_eval_timeout(text: &str) -> Result<f64, String> {
    let range = format!(
        "the evaluation timeout must be from {MIN_EVAL_TIMEOUT_SECONDS} to {MAX_EVAL_TIMEOUT_SECONDS:.0} seconds (about 11.6 days)"
    );
    let Ok(seconds) = text.trim().parse::<f64>() else {
        return Err(format!("`{text}` is not a number of seconds; {range}"));
    };
    check_eval_timeout(seconds).map_err(|why| format!("{why}; {range}"))
}

/// `seconds` if it is an evaluation timeout, else why not.
fn check_eval_timeout(seconds: f64) -> Result<f64, &'static str> {
    if seconds.is_nan() {
        Err("NaN is not a number of seconds")
    } else if seconds <= 0.0 {
        Err("a timeout must be more than 0 s")
    } else if seconds < MIN_EVAL_TIMEOUT_SECONDS {
        Err("too short for any evaluation to finish")
    } else if seconds > MAX_EVAL_TIMEOUT_SECONDS {
        Err("too long")
    } else {
        Ok(seconds)
    }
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
pub fn benchmark_run_config(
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
        derive_hv_reference: false,
        threads,
    }
}

/// Hypervolume (at the baseline's reference point) and IGD (against the sampled true
/// front) of a final population's non-dominated set, its feasible members only (HV 0 and
/// IGD infinite when none is feasible).
pub fn final_quality(
    population: &[mfde::optim::population::Individual],
    benchmark: &Benchmark,
) -> (f64, f64) {
    let front: Vec<Vec<f64>> = mfde::optim::population::first_front(population)
        .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
        .collect();
    (
        hypervolume(&front, &benchmark.hypervolume_reference()),
        igd(&front, &benchmark.pareto_front()),
    )
}

/// Where a run's problem comes from.
pub enum Source {
    /// A built-in benchmark.
    Benchmark(Benchmark),
    /// An FMU experiment, with what `run.json` records as its origin.
    Fmu {
        config: Box<ExperimentConfig>,
        origin: String,
    },
}

/// A run as the command line asked for it, before anything is opened.
pub struct Plan {
    /// The run directory.
    pub out: PathBuf,
    /// `paper-5obj`, `zdt1`, a config file's stem: names the TUI's default directory.
    pub name: String,
    pub source: Source,
    /// `None`: a new run; else the checkpoint to continue from.
    pub checkpoint: Option<Checkpoint>,
    /// The new run's configuration (for a resumed run, the checkpoint's).
    pub run_config: RunConfig,
    pub threads: Option<usize>,
    pub settings: DriverSettings,
    pub events: Option<PathBuf>,
    /// `Some(timeout)` with --isolate.
    pub isolate: Option<Duration>,
    /// Write evaluations.csv (--per-scenario, or a resumed run that has one).
    pub per_scenario: bool,
    /// `--distributed`, with `--eval-timeout` as rank 0 applies it.
    pub distributed: Option<(Distributed, Timeouts)>,
    /// The baseline of `--improve-on`, to be evaluated or as recorded.
    pub baseline: BaselineSource,
    /// A resumed run's record of its FMU's GUID, which the FMU opened must match.
    pub recorded_guid: Option<RecordedGuid>,
}

/// Where a run's baseline comes from.
pub enum BaselineSource {
    /// No `--improve-on`.
    None,
    /// A new run's `--improve-on DESIGN`, with the designs table to look labels up in:
    /// its text and its name.
    Given {
        design: String,
        table: (String, String),
    },
    /// A resumed run's `baseline.json`.
    Recorded(BaselineRecord),
}

impl BaselineSource {
    /// `--improve-on` and `--designs` as given for a new run; the designs file is read
    /// here, so that a missing one fails before anything is opened.
    fn of_args(args: &RunArgs) -> anyhow::Result<BaselineSource> {
        let Some(design) = &args.improve_on else {
            return Ok(BaselineSource::None);
        };
        let table = match &args.designs {
            Some(path) => (
                std::fs::read_to_string(path).with_context(|| {
                    format!(
                        "cannot read the designs file {} (--designs)",
                        path.display()
                    )
                })?,
                path.display().to_string(),
            ),
            None => (
                LITERATURE_CSV.to_owned(),
                "the literature table (data/literature_points.csv)".to_owned(),
            ),
        };
        Ok(BaselineSource::Given {
            design: design.clone(),
            table,
        })
    }
}

impl Plan {
    /// Reads the command line: a preset, a config file, a benchmark or a run to resume;
    /// `default_preset` when none is given (the TUI's), else an error. `default_out`
    /// names the run directory when `--out` is not given (the TUI's).
    pub fn from_args(
        args: &RunArgs,
        out: Option<&Path>,
        default_preset: Option<&str>,
        default_out: &dyn Fn(&str, u64) -> PathBuf,
        stop: Arc<AtomicBool>,
    ) -> anyhow::Result<Plan> {
        let mut plan = match &args.resume {
            Some(dir) => Self::resumed(args, dir)?,
            None => Self::new_run(args, default_preset)?,
        };
        if let Some(out) = out {
            if args.resume.is_some() && out != plan.out {
                bail!(
                    "--out {} and --resume {} name different directories; a resumed run continues in its own directory",
                    out.display(),
                    plan.out.display()
                );
            }
            plan.out = out.to_owned();
        } else if args.resume.is_none() {
            plan.out = default_out(&plan.name, plan.run_config.seed);
        }
        plan.settings.stop = Some(stop);
        Ok(plan)
    }

    fn new_run(args: &RunArgs, default_preset: Option<&str>) -> anyhow::Result<Plan> {
        let (name, source, run_config, every) = if let Some(name) = &args.problem {
            let benchmark = Benchmark::by_name(name)?;
            let algorithm =
                algorithm_by_name(args.algorithm.as_deref().unwrap_or(DEFAULT_ALGORITHM))?;
            let defaults = RunConfig::default();
            let config = benchmark_run_config(
                &benchmark,
                algorithm,
                args.population.unwrap_or(defaults.population_size),
                args.generations.unwrap_or(defaults.generations),
                args.seed.unwrap_or(defaults.seed),
                args.threads.unwrap_or(1),
            );
            (
                benchmark.name().to_owned(),
                Source::Benchmark(benchmark),
                config,
                10,
            )
        } else {
            let (name, source) = match (&args.preset, &args.config, default_preset) {
                (Some(name), _, _) => (name.clone(), ConfigSource::Preset(name)),
                (None, Some(path), _) => (
                    path.file_stem()
                        .map_or_else(|| "config".to_owned(), |s| s.to_string_lossy().into_owned()),
                    ConfigSource::File(path),
                ),
                (None, None, Some(name)) => (name.to_owned(), ConfigSource::Preset(name)),
                (None, None, None) => bail!("give --preset, --config, --problem or --resume"),
            };
            let (mut config, origin) = ExperimentConfig::load(source)?;
            let o = &mut config.optimizer;
            if let Some(algorithm) = &args.algorithm {
                let chosen = algorithm_by_name(algorithm)?;
                o.algorithm = algorithm.clone();
                // The rule for --algorithm over a configuration: the configuration's MFDE
                // options (cr, diversity, repair, mutation) carry over to every MFDE
                // variant, and are dropped, with a note, for an algorithm without them.
                let takes_mfde_options = matches!(
                    chosen,
                    AlgorithmConfig::Mfde(_)
                        | AlgorithmConfig::MfdePlus(_)
                        | AlgorithmConfig::MfdeHv(_)
                );
                let dropped = o.mfde_options_given();
                if !takes_mfde_options && !dropped.is_empty() {
                    eprintln!(
                        "note: --algorithm {algorithm} does not use the configuration's MFDE options ({}); they are left out",
                        dropped.join(", ")
                    );
                    o.clear_mfde_options();
                }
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
            let run_config = config.run_config()?;
            let every = config.output.checkpoint_every;
            let source = Source::Fmu {
                config: Box::new(config),
                origin,
            };
            (name, source, run_config, every)
        };
        Ok(Plan {
            out: PathBuf::new(),
            name,
            source,
            checkpoint: None,
            run_config,
            threads: args.threads,
            settings: driver_settings(args, every),
            events: args.events.clone(),
            isolate: isolation(args)?,
            per_scenario: args.per_scenario,
            distributed: distribution(args)?,
            baseline: BaselineSource::of_args(args)?,
            recorded_guid: None,
        })
    }

    fn resumed(args: &RunArgs, dir: &Path) -> anyhow::Result<Plan> {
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
        if args.improve_on.is_some() {
            bail!(
                "--improve-on cannot be given with --resume: a resumed run keeps the baseline it started with ({} in its directory, if it had one); drop --improve-on, or start a new run with --out",
                files::BASELINE
            );
        }
        let checkpoint = RunDirectory::load_checkpoint(dir)?;
        if let Some(stop_at) = args.stop_at
            && stop_at <= checkpoint.generation
        {
            bail!(
                "--stop-at {stop_at} is not after the checkpoint of {}, at generation {}: a resumed run goes on from there, so give a later generation (up to {}, the run's last), or leave --stop-at out",
                dir.display(),
                checkpoint.generation,
                checkpoint.config.generations
            );
        }
        let baseline = match BaselineRecord::read(&dir.join(files::BASELINE))? {
            Some(record) => BaselineSource::Recorded(record),
            None => BaselineSource::None,
        };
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
            let source = Source::Fmu {
                config: Box::new(config),
                origin,
            };
            (source, every)
        } else {
            let benchmark = Benchmark::by_name(&checkpoint.problem)?;
            (Source::Benchmark(benchmark), 10)
        };
        Ok(Plan {
            out: dir.to_owned(),
            name: checkpoint.problem.trim_start_matches("fmu:").to_owned(),
            source,
            run_config: checkpoint.config.clone(),
            checkpoint: Some(checkpoint),
            threads: args.threads,
            settings: driver_settings(args, every),
            events: args.events.clone(),
            isolate: isolation(args)?,
            per_scenario: args.per_scenario || RunDirectory::has_scenario_values(dir)?,
            distributed: distribution(args)?,
            baseline,
            recorded_guid: Some(RunDirectory::recorded_fmu_guid(dir)?),
        })
    }

    /// Opens the FMU (for FMU runs) and builds the problem; with `--distributed`, its
    /// evaluations go to the other ranks of `cluster`.
    pub fn open(&self, cluster: Option<&Cluster>) -> anyhow::Result<OpenProblem> {
        let cluster = match (self.distributed, cluster) {
            (None, _) => None,
            (Some((_, timeouts)), Some(cluster)) => Some((cluster, timeouts)),
            (Some(_), None) => bail!(
                "--distributed is for headless runs (`mpirun -np N mfde optimize ... --distributed mpi`); the terminal UI evaluates in its own process"
            ),
        };
        let out = self.out.display();
        let hint = format!(
            "; the run directory {out} keeps its last checkpoint, if a generation was checkpointed yet: continue with `mfde optimize --resume {out}`, with any number of ranks or in one process"
        );
        let stop = self.settings.stop.clone();
        match &self.source {
            Source::Benchmark(benchmark) => Ok(OpenProblem::Benchmark {
                benchmark: benchmark.clone(),
                threads: self.threads.unwrap_or(1),
                distributed: cluster
                    .map(|(cluster, timeouts)| cluster.benchmark(benchmark, timeouts, stop, hint))
                    .transpose()?,
            }),
            Source::Fmu { config, origin } => {
                let fmu_path = locate_fmu(config.fmu.path.as_deref())?;
                let fmu = open_fmu(&fmu_path)?;
                let model = fmu.model_description();
                if let Some(recorded) = &self.recorded_guid {
                    self.check_guid(recorded, &model.guid, &fmu_path)?;
                }
                let spec = config.problem_spec(model)?;
                let threads = self
                    .threads
                    .unwrap_or(if cluster.is_some() { 1 } else { 0 });
                let problem = match (self.isolate, cluster) {
                    (_, Some((cluster, timeouts))) => {
                        let evaluator = cluster
                            .fmu_evaluator(&fmu_path, &spec.plan, threads, timeouts, stop, hint)?;
                        FmuProblem::with_evaluator(spec, evaluator)
                    }
                    (None, None) => FmuProblem::new(&fmu, spec, threads)?,
                    (Some(timeout), None) => {
                        let command = WorkerCommand::current_exe()?;
                        let pool = IsolatedPool::new(&fmu, &spec.plan, threads, timeout, command)?;
                        FmuProblem::with_evaluator(spec, Box::new(pool))
                    }
                };
                let problem = if self.per_scenario {
                    problem.record_scenarios()
                } else {
                    problem
                };
                let record = FmuRecord {
                    path: fmu_path.clone(),
                    guid: model.guid.clone(),
                    model_name: model.model_name.clone(),
                };
                Ok(OpenProblem::Fmu {
                    problem: Box::new(problem),
                    fmu,
                    fmu_path,
                    record,
                    config: config.clone(),
                    origin: origin.clone(),
                })
            }
        }
    }

    /// A resumed run continues only with the FMU it was made with: the one whose model
    /// description has the GUID its checkpoint (or, for an older checkpoint, its
    /// `run.json`) records. A rebuilt FMU whose model description changed has another
    /// GUID, and its results would not continue the run's. Without a record, the check
    /// is skipped with a note.
    fn check_guid(&self, recorded: &RecordedGuid, guid: &str, fmu: &Path) -> anyhow::Result<()> {
        let (expected, file) = match recorded {
            RecordedGuid::Checkpoint(expected) => (expected, files::CHECKPOINT),
            RecordedGuid::RunRecord(expected) => (expected, files::RUN),
            RecordedGuid::None => {
                eprintln!(
                    "note: {} records no FMU GUID (it was written by an older mfde), so the check that {} is the FMU the run was made with was skipped",
                    self.out.join(files::CHECKPOINT).display(),
                    fmu.display()
                );
                return Ok(());
            }
        };
        if expected != guid {
            bail!(
                "cannot resume {out}: the run was made with the FMU of GUID {expected} ({file}), but {fmu} has GUID {guid}: another FMU, or one rebuilt from a changed model description, whose results would not continue the run's. Resume with the original FMU (--fmu FILE), or start a new run with --out",
                out = self.out.display(),
                file = self.out.join(file).display(),
                fmu = fmu.display(),
            );
        }
        Ok(())
    }

    /// With `--improve-on`: the baseline, evaluated by the opened problem (a new run;
    /// before any file is written, so that a bad design leaves no run directory) or as
    /// the run's `baseline.json` recorded it (a resumed run, not evaluated again).
    pub fn baseline(&self, open: &OpenProblem) -> anyhow::Result<Option<BaselineRecord>> {
        let problem = open.problem();
        let record = match &self.baseline {
            BaselineSource::None => return Ok(None),
            BaselineSource::Recorded(record) => {
                let evaluation = &record.evaluation;
                if evaluation.x.len() != problem.bounds().len()
                    || evaluation.objectives.len() != problem.n_objectives()
                {
                    bail!(
                        "{} does not fit the run's problem (its design or objectives have another length); it was not written by this run",
                        self.out.join(files::BASELINE).display()
                    );
                }
                record.clone()
            }
            BaselineSource::Given { design, table } => {
                let (text, origin) = table;
                let given = resolve_design(
                    design,
                    &problem.variable_names(),
                    problem.bounds(),
                    (text, origin),
                )?;
                let baseline = Baseline::evaluate(problem, &given.label, given.x).map_err(|e| {
                    anyhow!(
                        "the baseline design `{design}` could not be evaluated, so there is nothing to improve on: {e}; check its values, or choose another design"
                    )
                })?;
                if let OpenProblem::Fmu { problem, .. } = open {
                    // baseline.json holds its values; evaluations.csv holds the run's.
                    drop(problem.take_scenario_records());
                }
                BaselineRecord::of(&baseline, problem)
            }
        };
        if record.evaluation.constraints.iter().any(|g| *g > 0.0) {
            eprintln!(
                "note: the baseline `{}` does not meet the configuration's constraints; the designs found must meet them and dominate it",
                record.label
            );
        }
        Ok(Some(record))
    }

    /// The runner (new or resumed) and the observers every run has: the run directory
    /// and, with `--events`, the event stream. A new FMU run also gets its
    /// `config.toml`, which `--resume` reads, and a run with a baseline its
    /// `baseline.json`.
    pub fn start<'p>(
        &self,
        target: &'p Target<'p>,
    ) -> anyhow::Result<(Driver<'p>, RunDirectory<'p>, Option<EventStream>)> {
        let open = target.open;
        let problem = target.problem();
        let algorithm = match &self.checkpoint {
            Some(checkpoint) => &checkpoint.config.algorithm,
            None => &self.run_config.algorithm,
        };
        let info = RunInfo {
            operators: algorithm.operator_names(),
            ..open.info()
        };
        let extras = open.extras();
        let (runner, dir, events) = match &self.checkpoint {
            Some(checkpoint) => {
                let mut checkpoint = checkpoint.clone();
                if let OpenProblem::Benchmark { threads, .. } = open {
                    checkpoint.config.threads = *threads;
                }
                let runner = Runner::resume(problem, checkpoint)?;
                let events = self
                    .events
                    .as_deref()
                    .map(EventStream::append)
                    .transpose()?;
                let dir = RunDirectory::resume(&self.out, problem, info, extras)?;
                (runner, dir, events)
            }
            None => {
                let mut config = self.run_config.clone();
                if let OpenProblem::Benchmark { threads, .. } = open {
                    config.threads = *threads;
                }
                let runner = Runner::new(problem, config)?;
                // What can fail on the user's input is checked before the directory's
                // earlier run is removed.
                let saved = match open {
                    OpenProblem::Fmu {
                        config, fmu_path, ..
                    } => {
                        let mut saved = (**config).clone();
                        saved.fmu.path =
                            Some(std::path::absolute(fmu_path).unwrap_or(fmu_path.clone()));
                        Some(saved.to_toml()?)
                    }
                    OpenProblem::Benchmark { .. } => None,
                };
                // Claimed first, so that an event file inside the directory is not
                // created while another process writes there.
                let claim = claim_output_directory(&self.out)?;
                let events = self
                    .events
                    .as_deref()
                    .map(EventStream::create)
                    .transpose()?;
                let dir = RunDirectory::create_claimed(claim, &self.out, problem, info, extras)?;
                if let Some(saved) = saved {
                    write_atomically(&self.out.join(files::CONFIG), |out| {
                        out.write_all(saved.as_bytes())
                    })?;
                }
                (runner, dir, events)
            }
        };
        let dir = match open {
            OpenProblem::Fmu { problem, .. } if self.per_scenario => {
                dir.with_scenario_values(problem)?
            }
            _ => dir,
        };
        let dir = match target.baseline {
            Some(record) => {
                if self.checkpoint.is_none() {
                    record.write(&self.out.join(files::BASELINE))?;
                }
                dir.with_baseline(record.clone(), open.problem())
            }
            None => dir,
        };
        Ok((Driver::new(runner, self.settings.clone()), dir, events))
    }
}

/// The problem a run optimises: the opened one, or with `--improve-on`, the same
/// restricted to the designs that are at least as good as the baseline in every
/// objective ([`Dominating`]).
pub struct Target<'p> {
    open: &'p OpenProblem,
    baseline: Option<&'p BaselineRecord>,
    restricted: Option<Dominating<'p>>,
}

impl<'p> Target<'p> {
    /// `open`, restricted by `baseline` if there is one ([`Plan::baseline`]).
    pub fn new(open: &'p OpenProblem, baseline: Option<&'p BaselineRecord>) -> Target<'p> {
        Target {
            open,
            baseline,
            restricted: baseline.map(|b| Dominating::new(open.problem(), &b.evaluation)),
        }
    }

    /// The problem the optimizer sees.
    pub fn problem(&self) -> &dyn Problem {
        match &self.restricted {
            Some(restricted) => restricted,
            None => self.open.problem(),
        }
    }
}

/// The problem of a run, open for its duration.
pub enum OpenProblem {
    /// A benchmark, evaluated on `threads` threads, or on other MPI ranks.
    Benchmark {
        benchmark: Benchmark,
        threads: usize,
        distributed: Option<Box<dyn Problem>>,
    },
    /// An FMU experiment.
    Fmu {
        problem: Box<FmuProblem>,
        fmu: Fmu,
        fmu_path: PathBuf,
        record: FmuRecord,
        config: Box<ExperimentConfig>,
        origin: String,
    },
}

impl OpenProblem {
    /// The problem the optimizer sees.
    pub fn problem(&self) -> &dyn Problem {
        match self {
            OpenProblem::Benchmark {
                distributed: Some(problem),
                ..
            } => problem.as_ref(),
            OpenProblem::Benchmark { benchmark, .. } => benchmark,
            OpenProblem::Fmu { problem, .. } => problem.as_ref(),
        }
    }

    /// What `run.json` records besides the run itself; the operators are the
    /// algorithm's, which [`Plan::start`] fills in.
    pub fn info(&self) -> RunInfo {
        match self {
            OpenProblem::Benchmark { threads, .. } => RunInfo {
                source: "benchmark".to_owned(),
                fmu: None,
                threads: *threads,
                operators: &[],
            },
            OpenProblem::Fmu {
                problem,
                record,
                origin,
                ..
            } => RunInfo {
                source: origin.clone(),
                fmu: Some(record.clone()),
                threads: problem.threads(),
                operators: &[],
            },
        }
    }

    /// The first failure message of an FMU problem's evaluations, if one failed.
    pub fn first_failure(&self) -> Option<String> {
        match self {
            OpenProblem::Benchmark { .. } => None,
            OpenProblem::Fmu { problem, .. } => problem.failures().first_messages.first().cloned(),
        }
    }

    /// The figures `run.json` adds for this kind of problem: HV and IGD of a
    /// benchmark's final front, an FMU problem's failure messages.
    pub fn extras(&self) -> RecordExtras<'_> {
        match self {
            OpenProblem::Benchmark { benchmark, .. } => {
                Box::new(move |view: &RunView<'_>, record| {
                    let (hv, igd) = final_quality(view.population, benchmark);
                    record.final_hypervolume = Some(hv);
                    record.final_igd = Some(igd);
                })
            }
            OpenProblem::Fmu { problem, .. } => Box::new(move |_: &RunView<'_>, record| {
                record.failures = problem.failures();
                record.problem_spec = Some(SpecRecord::of(problem.spec()));
            }),
        }
    }
}

/// The error of a run that [`FailedStart`] stopped: its `evaluations` all failed.
pub fn failed_start_error(open: &OpenProblem, evaluations: usize, out: &Path) -> anyhow::Error {
    let first = open
        .first_failure()
        .map_or_else(String::new, |message| format!("; the first: {message}"));
    anyhow::anyhow!(
        "every one of the {evaluations} evaluations of the initial population failed, so the run stopped{first}. The configuration or the FMU needs fixing before a run can find anything: `mfde simulate FMU --set NAME=VALUE ...` runs one design and shows its log ({} holds the failures in run.json)",
        out.display()
    )
}

/// Opens an FMU for a command; the message names the file once, whatever failed.
pub fn open_fmu(path: &Path) -> anyhow::Result<Fmu> {
    Fmu::open(path).map_err(|error| naming_the_file(&error, path, "cannot open the FMU"))
}

/// `error` as a message that names `path` once: as it is when it names the file
/// already, else after `doing` and the path.
pub fn naming_the_file(error: &dyn std::fmt::Display, path: &Path, doing: &str) -> anyhow::Error {
    let message = error.to_string();
    if message.contains(&path.display().to_string()) {
        anyhow::anyhow!(message)
    } else {
        anyhow::anyhow!("{doing} {}: {message}", path.display())
    }
}

/// Checkpoints every `--checkpoint-every` generations (else the configuration's
/// `every`), `--stop-at`; the stop signal is set by [`Plan::from_args`].
fn driver_settings(args: &RunArgs, every: usize) -> DriverSettings {
    DriverSettings {
        checkpoint_every: args.checkpoint_every.unwrap_or(every),
        stop_at: args.stop_at,
        stop: None,
    }
}

/// The evaluation timeout of --isolate, checked.
fn isolation(args: &RunArgs) -> anyhow::Result<Option<Duration>> {
    if !args.isolate {
        return Ok(None);
    }
    eval_timeout(args.eval_timeout.unwrap_or(DEFAULT_EVAL_TIMEOUT_SECONDS)).map(Some)
}

/// `--distributed`, with the timeouts the ranks (`--isolate`) or rank 0 apply.
fn distribution(args: &RunArgs) -> anyhow::Result<Option<(Distributed, Timeouts)>> {
    let Some(kind) = args.distributed else {
        return Ok(None);
    };
    let timeouts = Timeouts {
        isolate: isolation(args)?,
        root: match (args.isolate, args.eval_timeout) {
            (false, Some(seconds)) => Some(eval_timeout(seconds)?),
            _ => None,
        },
    };
    Ok(Some((kind, timeouts)))
}

/// `--eval-timeout` as a duration; clap checked its range ([`parse_eval_timeout`]).
fn eval_timeout(seconds: f64) -> anyhow::Result<Duration> {
    check_eval_timeout(seconds)
        .map(Duration::from_secs_f64)
        .map_err(|why| anyhow!("--eval-timeout {seconds}: {why}"))
}

#[cfg(test)]
mod tests {
    use super::{MAX_THREADS, eval_timeout, parse_eval_timeout, parse_threads};

    #[test]
    fn thread_counts_are_zero_for_all_cores_up_to_the_cap() {
        assert_eq!(parse_threads("0"), Ok(0));
        assert_eq!(parse_threads("1"), Ok(1));
        assert_eq!(parse_threads("1024"), Ok(MAX_THREADS));
        for absurd in ["1025", "1000000", "18446744073709551615"] {
            let message = parse_threads(absurd).unwrap_err();
            assert!(message.contains(absurd), "{message}");
            assert!(
                message.contains("1024") && message.contains("0 (all cores)"),
                "{message}"
            );
        }
        for bad in ["-1", "two", "", "1.5", "99999999999999999999999"] {
            let message = parse_threads(bad).unwrap_err();
            assert!(message.contains("from 1 to 1024"), "{bad}: {message}");
        }
    }

    /// Before, `1e300` (a Duration overflow) was refused as "must be a positive number
    /// of seconds".
    #[test]
    fn an_eval_timeout_outside_its_range_says_why_and_gives_the_range() {
        for (text, why) in [
            ("1e300", "too long"),
            ("1000001", "too long"),
            ("inf", "too long"),
            ("nan", "NaN"),
            ("0", "more than 0"),
            ("-5", "more than 0"),
            ("1e-9", "too short"),
            ("soon", "not a number"),
        ] {
            let message = parse_eval_timeout(text).unwrap_err();
            assert!(message.contains(why), "{text}: {message}");
            assert!(
                message.contains("from 0.001 to 1000000 seconds"),
                "{text}: {message}"
            );
        }
        for (text, seconds) in [("0.001", 1e-3), ("60", 60.0), ("1e6", 1e6)] {
            assert_eq!(parse_eval_timeout(text), Ok(seconds));
            assert_eq!(
                eval_timeout(seconds).unwrap(),
                std::time::Duration::from_secs_f64(seconds)
            );
        }
    }
}
