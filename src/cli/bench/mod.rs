//! `mfde bench`: how fast mfde is, measured in one run and side by side with its Python
//! peers (fmpy, pymoo) driving the same `Vehicle5Dof.fmu`.
//!
//! Every figure is a median over repetitions, never a single timing. The parts:
//! [`evaluation`] times one 5 s evaluation through the importer's C ABI and as a direct
//! Rust call, [`throughput`] counts evaluations per second through the experiment's
//! pool, [`child`] runs whole `mfde` commands in child processes for their wall time,
//! CPU time and peak memory, [`memory`] reads those, [`master`] takes the evaluations'
//! own time out of a whole run, [`peers`] runs the scripts in `benches/peers/`,
//! [`machine`] records where it all ran, [`timing`] takes medians, and [`report`] holds
//! the results and renders the table of `bench.md`.

pub mod child;
pub mod command;
pub mod evaluation;
pub mod machine;
pub mod master;
pub mod memory;
pub mod peers;
pub mod report;
pub mod throughput;
pub mod timing;

use crate::session::open_fmu;
use evaluation::{AbiEvaluator, DirectEvaluator, check_agreement, design};
use mfde::fmi::Fmu;
use report::{
    BenchReport, CommandFigures, EvaluationFigures, MasterFigures, PipelineFigures, Settings,
};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;
use timing::Measured;

/// What went wrong while benchmarking, and what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// `message` is [`open_fmu`]'s, which names the path once.
    #[error("{message}; build it with `cargo xtask fmu` or pass --fmu")]
    OpenFmu { message: String },
    #[error("the FMU does not have the variable the benchmark needs: {0}")]
    Variable(#[from] mfde::fmi::model_description::ModelDescriptionError),
    #[error("an evaluation through the C ABI failed: {0}")]
    Instance(#[from] mfde::fmi::InstanceError),
    #[error("the direct model call failed: {0}")]
    Model(#[from] vehicle5dof::model::ModelError),
    #[error(
        "the C ABI and the direct call disagree on design {design}: {abi:?} vs {direct:?}; \
         the FMU was built from other sources than the linked model (rebuild with `cargo xtask fmu`)"
    )]
    Disagreement {
        design: usize,
        abi: [f64; 5],
        direct: [f64; 5],
    },
    #[error("the paper-5obj preset cannot be used: {0}")]
    Preset(#[from] mfde::experiment::presets::PresetError),
    #[error("the paper-5obj preset does not fit this FMU: {0}")]
    Config(#[from] mfde::experiment::config::ConfigError),
    #[error("cannot start the evaluation pool: {0}")]
    Pool(#[from] mfde::experiment::pool::PlanError),
    #[error("an evaluation in the pool failed: {0}")]
    Evaluation(String),
    #[error("cannot run `{command}`: {source}")]
    Spawn {
        command: String,
        source: std::io::Error,
    },
    #[error("`{command}` failed ({status}); its error output:\n{stderr}")]
    ChildFailed {
        command: String,
        status: std::process::ExitStatus,
        stderr: String,
    },
    #[error(
        "`{command}` did not report its peak memory and CPU time (the line `{marker} <number>` \
         on stderr); is it an mfde binary of this version?"
    )]
    NoPeakReported {
        command: String,
        marker: &'static str,
    },
    #[error("--peers: {0}")]
    PeersUnavailable(String),
    #[error("cannot read the recorded run {path}: {reason}")]
    Recorded { path: String, reason: String },
    #[error(
        "replaying the recorded run gave other objectives at evaluation {index}: {replayed:?} \
         instead of {recorded:?}; the run and the bench used different FMUs or settings"
    )]
    ReplayDiffers {
        index: usize,
        replayed: [f64; 5],
        recorded: [f64; 5],
    },
    #[error("the peer script {script} printed no valid JSON ({reason}); its output:\n{output}")]
    PeerOutput {
        script: String,
        reason: String,
        output: String,
    },
}

/// What to measure and how much.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    pub fmu: PathBuf,
    /// The `mfde` binary run for the whole-command figures (normally this one).
    pub mfde_binary: PathBuf,
    pub quick: bool,
    pub repetitions: usize,
    /// Evaluations timed together in one repetition of (a) and (b).
    pub evaluations_per_repetition: usize,
    /// Directory of the peer scripts, or `None` not to run the peers.
    pub peers_dir: Option<PathBuf>,
}

/// Runs every measurement; progress goes to stderr, one line per part.
pub fn run(config: &BenchConfig) -> Result<BenchReport, BenchError> {
    let machine = machine::Machine::describe();
    let fmu = open_fmu(&config.fmu).map_err(|error| BenchError::OpenFmu {
        message: error.to_string(),
    })?;
    let (repetitions, n) = (config.repetitions, config.evaluations_per_repetition);
    eprintln!("(a) one evaluation, through the C ABI and directly ...");
    let evaluation = measure_evaluation(&fmu, config)?;
    eprintln!(
        "    C ABI {:.4} ms, direct {:.4} ms",
        evaluation.c_abi_ms.median, evaluation.direct_ms.median
    );
    eprintln!("(b) evaluations per second, 1 thread and all threads ...");
    let throughput = throughput::measure(&fmu, n, repetitions)?;
    eprintln!(
        "    {:.0} /s on 1 thread, {:.0} /s on {}",
        throughput.one_thread_per_second.median,
        throughput.all_threads_per_second.median,
        throughput.threads
    );
    let scratch = tempfile::tempdir().map_err(|source| BenchError::Spawn {
        command: "a temporary directory for the child runs".to_owned(),
        source,
    })?;
    if config.peers_dir.is_some() {
        peers::availability().map_err(BenchError::PeersUnavailable)?;
    }
    let paper = paper_runs(config, &fmu, throughput.threads, scratch.path())?;
    eprintln!("(d) the Monte Carlo, in a child process ...");
    let monte_carlo = child::monte_carlo(config, scratch.path())?;
    let peers = match &config.peers_dir {
        None => None,
        Some(dir) => {
            eprintln!("peers: fmpy simulate_fmu, fmpy FMU2Slave ...");
            let budget = peers::PeerBudget {
                repetitions,
                simulate_evaluations: if config.quick { 2 } else { 5 },
                slave_evaluations: n,
            };
            Some(peers::run_all(dir, &config.fmu, budget)?)
        }
    };
    Ok(BenchReport {
        machine,
        settings: Settings {
            quick: config.quick,
            repetitions,
            evaluations_per_repetition: n,
            fmu: config.fmu.display().to_string(),
        },
        evaluation,
        throughput,
        paper_one_thread: paper.one_thread,
        paper_run: paper.all_threads,
        master: paper.master,
        monte_carlo,
        bench_peak_rss_mb: memory::peak_rss_kb().map_or(f64::NAN, |kb| kb as f64 / 1024.0),
        peers,
        pipelines: paper.pipelines,
    })
}

/// What [`paper_runs`] measured.
struct PaperFigures {
    one_thread: CommandFigures,
    all_threads: CommandFigures,
    master: MasterFigures,
    pipelines: Option<PipelineFigures>,
}

/// (c), (e) and peer (iii), interleaved repetition by repetition so that a slow phase of
/// a shared machine hits all alike: the paper run on one thread, the replay of its
/// evaluations alone, the run on `threads` threads, then (with `--peers`) the pymoo +
/// fmpy pipeline serial and on a pool of `threads` processes, all on the same budget.
fn paper_runs(
    config: &BenchConfig,
    fmu: &Fmu,
    threads: usize,
    scratch: &Path,
) -> Result<PaperFigures, BenchError> {
    let paper = child::PaperRun::new(config);
    let with_peers = if config.peers_dir.is_some() {
        ", pymoo + fmpy"
    } else {
        ""
    };
    eprintln!(
        "(c) the paper's five-objective run on 1 and {threads} threads{with_peers}; \
         (e) its evaluations replayed alone ..."
    );
    let recorded = master::record(config, &paper, scratch)?;
    let evaluations = recorded.designs.len();
    if evaluations != paper.evaluations() {
        return Err(BenchError::Recorded {
            path: scratch.join("recorded").display().to_string(),
            reason: format!(
                "{evaluations} evaluations recorded where the run makes {}",
                paper.evaluations()
            ),
        });
    }
    let (mut one, mut all) = (vec![], vec![]);
    let (mut replays, mut replays_cpu, mut costs, mut costs_cpu) = (vec![], vec![], vec![], vec![]);
    let (mut serial, mut pool) = (vec![], vec![]);
    for k in 0..config.repetitions {
        let out = scratch.join(format!("paper-1-{k}"));
        let run = child::run_mfde(&config.mfde_binary, &paper.arguments(1, &out))?;
        let replay = master::replay(fmu, &recorded)?;
        let (cost, cost_cpu) = master::cost_per_evaluation_us(&run, &replay, evaluations);
        costs.push(cost);
        costs_cpu.push(cost_cpu);
        replays.push(replay.wall_seconds);
        replays_cpu.push(replay.cpu_seconds);
        one.push(run);
        let out = scratch.join(format!("paper-{threads}-{k}"));
        all.push(child::run_mfde(
            &config.mfde_binary,
            &paper.arguments(threads, &out),
        )?);
        if let Some(dir) = &config.peers_dir {
            let seed = 1 + k as u64;
            let generations = paper.generations();
            serial.push(peers::pipeline(dir, &config.fmu, 1, generations, seed)?);
            pool.push(peers::pipeline(
                dir,
                &config.fmu,
                threads,
                generations,
                seed,
            )?);
        }
    }
    let shown = scratch.join("paper");
    let figures = |threads: usize, runs: &[child::ChildRun]| {
        child::figures(&paper.arguments(threads, &shown), evaluations, runs)
    };
    let (one_thread, all_threads) = (figures(1, &one), figures(threads, &all));
    let master = MasterFigures {
        evaluations,
        replay_seconds: Measured::from_samples(replays),
        replay_cpu_seconds: Measured::from_samples(replays_cpu),
        us_per_evaluation: Measured::from_samples(costs),
        cpu_us_per_evaluation: Measured::from_samples(costs_cpu),
    };
    eprintln!(
        "    {:.2} s wall on 1 thread, {:.2} s on {threads}; the master costs {:.1} us \
         (wall) or {:.1} us (CPU) per evaluation",
        one_thread.wall_seconds.median,
        all_threads.wall_seconds.median,
        master.us_per_evaluation.median,
        master.cpu_us_per_evaluation.median
    );
    let pipelines = config.peers_dir.as_ref().map(|_| PipelineFigures {
        serial: peers::PipelineFigure::from_runs(&serial),
        pool: peers::PipelineFigure::from_runs(&pool),
    });
    Ok(PaperFigures {
        one_thread,
        all_threads,
        master,
        pipelines,
    })
}

/// (a): both paths interleaved repetition by repetition, so that a slow phase of a
/// shared machine hits both alike.
fn measure_evaluation(fmu: &Fmu, config: &BenchConfig) -> Result<EvaluationFigures, BenchError> {
    let mut abi = AbiEvaluator::new(fmu)?;
    let mut direct = DirectEvaluator::default();
    check_agreement(&mut abi, &mut direct)?;
    let n = config.evaluations_per_repetition;
    let (mut abi_samples, mut direct_samples) = (Vec::new(), Vec::new());
    for _ in 0..config.repetitions {
        abi_samples.push(ms_per_evaluation(n, |x| abi.evaluate(x))?);
        direct_samples.push(ms_per_evaluation(n, |x| direct.evaluate(x))?);
    }
    let (c_abi_ms, direct_ms) = (
        Measured::from_samples(abi_samples),
        Measured::from_samples(direct_samples),
    );
    Ok(EvaluationFigures {
        c_abi_overhead_percent: (c_abi_ms.median / direct_ms.median - 1.0) * 100.0,
        c_abi_ms,
        direct_ms,
    })
}

/// Designs `0..n` evaluated one after the other, each timed alone: the median of the
/// `n` timings, ms. On a shared machine a batch's wall time includes other processes'
/// time slices; the median of single evaluations does not.
fn ms_per_evaluation(
    n: usize,
    mut evaluate: impl FnMut(&[f64; 7]) -> Result<[f64; 5], BenchError>,
) -> Result<f64, BenchError> {
    let mut timings = Vec::with_capacity(n);
    for index in 0..n {
        let x = design(index);
        let start = Instant::now();
        black_box(evaluate(&x)?);
        timings.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(Measured::from_samples(timings).median)
}
