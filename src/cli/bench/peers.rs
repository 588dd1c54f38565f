//! The Python peers in `benches/peers/`: fmpy's `simulate_fmu` (i), fmpy's
//! `FMU2Slave` with one large step (ii) and pymoo's NSGA-II (iii), each driving the
//! same FMU and printing JSON. They run in the same `mfde bench` as mfde's own figures,
//! so that both sides see the same machine load.

use super::BenchError;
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
    /// Peer (iii) only: the per-evaluation time times the paper's 19,280 evaluations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_run_seconds_extrapolated: Option<f64>,
    /// Python, fmpy, numpy (and pymoo) versions.
    pub versions: BTreeMap<String, String>,
}

/// The three peers' figures.
#[derive(Clone, Debug, Serialize)]
pub struct PeerFigures {
    pub fmpy_simulate_fmu: PeerFigure,
    pub fmpy_fmu2slave: PeerFigure,
    pub pymoo_nsga2: PeerFigure,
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

/// Runs the three peers on `fmu` with the scripts in `dir`.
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
        pymoo_nsga2: run_script(
            &dir.join("pymoo_nsga2.py"),
            &[
                "--fmu".to_owned(),
                fmu.clone(),
                "--repeat".to_owned(),
                repeat.clone(),
            ],
        )?,
    })
}

fn run_script(script: &PathBuf, arguments: &[String]) -> Result<PeerFigure, BenchError> {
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
