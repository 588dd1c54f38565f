//! The Python peers in `benches/peers/`: fmpy's `simulate_fmu` (i), fmpy's
//! `FMU2Slave` with one large step (ii) and the whole paper run as pymoo's NSGA-II
//! through `FMU2Slave` (iii), serial and with a process pool, each driving the same FMU
//! and printing JSON. They run in the same `mfde bench` as mfde's own figures, (iii)
//! interleaved with mfde's paper runs, so that both sides see the same machine load.

use super::BenchError;
use super::timing::Measured;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where the peer scripts are when no other directory is given: the source tree.
pub const DEFAULT_PEERS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../benches/peers");

/// What one peer script prints.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PeerFigure {
    /// What was measured.
    pub peer: String,
    /// Median over the repetitions, s.
    pub seconds_per_evaluation: f64,
    pub samples: Vec<f64>,
    pub evaluations_per_repetition: usize,
    /// Python, fmpy, numpy (and pymoo) versions.
    pub versions: BTreeMap<String, String>,
}

/// Peers (i) and (ii): one evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct PeerFigures {
    pub fmpy_simulate_fmu: PeerFigure,
    pub fmpy_fmu2slave: PeerFigure,
}

/// What one run of peer (iii), `pymoo_nsga2.py`, prints.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PipelineRun {
    pub peer: String,
    pub processes: usize,
    pub generations: usize,
    pub population: usize,
    pub evaluations: usize,
    /// One value per repetition the script ran (the bench asks for one).
    pub wall_seconds: Vec<f64>,
    pub versions: BTreeMap<String, String>,
}

/// Peer (iii) over the bench's repetitions.
#[derive(Clone, Debug, Serialize)]
pub struct PipelineFigure {
    pub peer: String,
    pub processes: usize,
    pub evaluations: usize,
    pub wall_seconds: Measured,
    pub versions: BTreeMap<String, String>,
}

impl PipelineFigure {
    /// The figure of `runs` of the same pipeline (at least one).
    pub fn from_runs(runs: &[PipelineRun]) -> PipelineFigure {
        let first = &runs[0];
        PipelineFigure {
            peer: first.peer.clone(),
            processes: first.processes,
            evaluations: first.evaluations,
            wall_seconds: Measured::from_samples(
                runs.iter()
                    .flat_map(|r| r.wall_seconds.iter().copied())
                    .collect(),
            ),
            versions: first.versions.clone(),
        }
    }
}

/// One whole pymoo + fmpy paper run of `generations` generations after the initial
/// population (the script counts the initial one as its first), with `processes`
/// evaluating processes, seed `seed`.
pub fn pipeline(
    dir: &Path,
    fmu: &Path,
    processes: usize,
    generations: usize,
    seed: u64,
) -> Result<PipelineRun, BenchError> {
    run_script(
        &dir.join("pymoo_nsga2.py"),
        &[
            "--fmu".to_owned(),
            fmu.display().to_string(),
            "--processes".to_owned(),
            processes.to_string(),
            "--generations".to_owned(),
            (generations + 1).to_string(),
            "--seed".to_owned(),
            seed.to_string(),
            "--repeat".to_owned(),
            "1".to_owned(),
        ],
    )
}

/// How much work each peer does.
#[derive(Clone, Copy, Debug)]
pub struct PeerBudget {
    pub repetitions: usize,
    pub simulate_evaluations: usize,
    pub slave_evaluations: usize,
}

/// Whether `python3` with fmpy and pymoo can run the peers, and if not why.
pub fn availability() -> Result<(), String> {
    let probe = Command::new("python3")
        .args(["-c", "import fmpy, pymoo, numpy"])
        .output();
    match probe {
        Err(e) => Err(format!("python3 cannot be started ({e})")),
        Ok(o) if !o.status.success() => Err(format!(
            "python3 cannot import fmpy, pymoo and numpy ({}); \
             install them with `python3 -m pip install -r benches/peers/requirements.txt`",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Ok(_) => Ok(()),
    }
}

/// Runs peers (i) and (ii) on `fmu` with the scripts in `dir`.
pub fn run_all(dir: &Path, fmu: &Path, budget: PeerBudget) -> Result<PeerFigures, BenchError> {
    let repeat = budget.repetitions.to_string();
    let fmu = fmu.display().to_string();
    let common = |evaluations: usize| {
        vec![
            "--fmu".to_owned(),
            fmu.clone(),
            "--repeat".to_owned(),
            repeat.clone(),
            "--evaluations".to_owned(),
            evaluations.to_string(),
        ]
    };
    Ok(PeerFigures {
        fmpy_simulate_fmu: run_script(
            &dir.join("fmpy_simulate.py"),
            &common(budget.simulate_evaluations),
        )?,
        fmpy_fmu2slave: run_script(
            &dir.join("fmpy_slave.py"),
            &common(budget.slave_evaluations),
        )?,
    })
}

fn run_script<T: serde::de::DeserializeOwned>(
    script: &PathBuf,
    arguments: &[String],
) -> Result<T, BenchError> {
    let command = format!("python3 {} {}", script.display(), arguments.join(" "));
    let output = Command::new("python3")
        .arg(script)
        .args(arguments)
        .output()
        .map_err(|source| BenchError::Spawn {
            command: command.clone(),
            source,
        })?;
    if !output.status.success() {
        return Err(BenchError::ChildFailed {
            command,
            status: output.status,
            stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        });
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&stdout).map_err(|e| BenchError::PeerOutput {
        script: script.display().to_string(),
        reason: e.to_string(),
        output: stdout.into_owned(),
    })
}
