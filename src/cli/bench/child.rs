//! Whole `mfde` commands run as child processes: their wall time as a user sees it
//! (process start, FMU unpacking, the run, the result files) and their peak RSS, which
//! each child reports itself at exit (see [`super::memory`]).

use super::memory::{CPU_MARKER, PEAK_MARKER, REPORT_PEAK_ENV, reported};
use super::report::CommandFigures;
use super::throughput::PRESET;
use super::timing::Measured;
use super::{BenchConfig, BenchError};
use mfde::paper::literature::LITERATURE_CSV;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Wall time and peak memory of one child run.
#[derive(Clone, Copy, Debug)]
pub struct ChildRun {
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    pub peak_rss_kb: u64,
}

/// Runs `mfde arguments...` (this very binary, `mfde_binary`) to completion.
pub fn run_mfde(mfde_binary: &Path, arguments: &[String]) -> Result<ChildRun, BenchError> {
    let command = format!("{} {}", mfde_binary.display(), arguments.join(" "));
    let start = Instant::now();
    let output = Command::new(mfde_binary)
        .args(arguments)
        .env(REPORT_PEAK_ENV, "1")
        .stdin(Stdio::null())
        .output()
        .map_err(|source| BenchError::Spawn {
            command: command.clone(),
            source,
        })?;
    let wall_seconds = start.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    if !output.status.success() {
        return Err(BenchError::ChildFailed {
            command,
            status: output.status,
            stderr,
        });
    }
    let missing = |marker| BenchError::NoPeakReported {
        command: command.clone(),
        marker,
    };
    Ok(ChildRun {
        wall_seconds,
        cpu_seconds: reported(&stderr, CPU_MARKER).ok_or_else(|| missing(CPU_MARKER))?,
        peak_rss_kb: reported(&stderr, PEAK_MARKER).ok_or_else(|| missing(PEAK_MARKER))?,
    })
}

/// (c) `mfde optimize --preset paper-5obj` as a child process, on a given number of
/// threads; `--quick` runs 10 generations instead of 240.
pub struct PaperRun {
    fmu: String,
    generations: Option<usize>,
}

impl PaperRun {
    pub fn new(config: &BenchConfig) -> PaperRun {
        PaperRun {
            fmu: config.fmu.display().to_string(),
            generations: config.quick.then_some(QUICK_GENERATIONS),
        }
    }

    /// Generations after the initial population (the preset's 240 unless `--quick`).
    pub fn generations(&self) -> usize {
        self.generations.unwrap_or(PAPER_GENERATIONS)
    }

    /// Evaluations of one run: 80 designs x (1 + generations).
    pub fn evaluations(&self) -> usize {
        PAPER_POPULATION * (1 + self.generations())
    }

    /// The command line of one run on `threads` threads writing to `out`.
    pub fn arguments(&self, threads: usize, out: &Path) -> Vec<String> {
        let mut arguments: Vec<String> = [
            "optimize",
            "--preset",
            PRESET,
            "--quiet",
            "--threads",
            &threads.to_string(),
            "--fmu",
            &self.fmu,
            "--out",
            &out.display().to_string(),
        ]
        .map(str::to_owned)
        .to_vec();
        if let Some(generations) = self.generations {
            arguments.extend(["--generations".to_owned(), generations.to_string()]);
        }
        arguments
    }
}

/// The figures of `runs` of the command `arguments`, each doing `evaluations`.
pub fn figures(arguments: &[String], evaluations: usize, runs: &[ChildRun]) -> CommandFigures {
    CommandFigures {
        command: format!("mfde {}", arguments.join(" ")),
        evaluations,
        wall_seconds: Measured::from_samples(runs.iter().map(|r| r.wall_seconds).collect()),
        cpu_seconds: Measured::from_samples(runs.iter().map(|r| r.cpu_seconds).collect()),
        peak_rss_mb: runs.iter().map(|r| r.peak_rss_kb).max().unwrap_or(0) as f64 / 1024.0,
    }
}

/// (d) `mfde montecarlo` over the 18 literature designs x 1000 roads,
/// `config.repetitions` times.
pub fn monte_carlo(config: &BenchConfig, scratch: &Path) -> Result<CommandFigures, BenchError> {
    let designs = scratch.join("literature_points.csv");
    std::fs::write(&designs, LITERATURE_CSV).map_err(|source| BenchError::Spawn {
        command: format!("writing {}", designs.display()),
        source,
    })?;
    let arguments = |k: usize| {
        vec![
            "montecarlo".to_owned(),
            "--designs".to_owned(),
            designs.display().to_string(),
            "--roads".to_owned(),
            MONTE_CARLO_ROADS.to_string(),
            "--fmu".to_owned(),
            config.fmu.display().to_string(),
            "--out".to_owned(),
            scratch
                .join(format!("montecarlo-{k}"))
                .display()
                .to_string(),
        ]
    };
    repeated(config, MONTE_CARLO_ROADS * MONTE_CARLO_DESIGNS, arguments)
}

/// The paper's five-objective run: 80 designs x (1 initial + 240) generations.
pub const PAPER_POPULATION: usize = 80;
pub const PAPER_GENERATIONS: usize = 240;
/// Generations of a `--quick` paper run.
const QUICK_GENERATIONS: usize = 10;
/// Roads and designs of the Monte Carlo check.
pub const MONTE_CARLO_ROADS: usize = 1000;
pub const MONTE_CARLO_DESIGNS: usize = 18;

fn repeated(
    config: &BenchConfig,
    evaluations: usize,
    arguments: impl Fn(usize) -> Vec<String>,
) -> Result<CommandFigures, BenchError> {
    let mut runs = Vec::with_capacity(config.repetitions);
    for k in 0..config.repetitions.max(1) {
        runs.push(run_mfde(&config.mfde_binary, &arguments(k))?);
    }
    Ok(figures(&arguments(0), evaluations, &runs))
}
