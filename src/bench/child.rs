//! Whole `mfde` commands run as child processes: their wall time as a user sees it
//! (process start, FMU unpacking, the run, the result files) and their peak RSS, which
//! each child reports itself at exit (see [`super::memory`]).

use super::BenchError;
use super::memory::{PEAK_MARKER, REPORT_PEAK_ENV, reported_peak_kb};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

/// Wall time and peak memory of one child run.
#[derive(Clone, Copy, Debug)]
pub struct ChildRun {
    pub wall_seconds: f64,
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
    let peak_rss_kb = reported_peak_kb(&stderr).ok_or(BenchError::NoPeakReported {
        command,
        marker: PEAK_MARKER,
    })?;
    Ok(ChildRun {
        wall_seconds,
        peak_rss_kb,
    })
}
