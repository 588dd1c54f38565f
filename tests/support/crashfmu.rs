//! Builds the CrashOscillator FMUs (`crash.c`: the test oscillator whose `fail_at_time`
//! aborts or hangs instead of failing the step) for the isolation tests.
#![allow(dead_code)]

use crate::testfmu;

use std::path::{Path, PathBuf};

pub use testfmu::oscillator;

/// What the step passing `fail_at_time` does.
#[derive(Clone, Copy, Debug)]
pub enum Crash {
    Abort,
    Hang,
}

/// Builds `<dir>/crash-<mode>.fmu` with the oscillator's model description.
pub fn crash_fmu(dir: &Path, crash: Crash) -> PathBuf {
    let (name, flag) = match crash {
        Crash::Abort => ("crash-abort", "-DCRASH_ABORT"),
        Crash::Hang => ("crash-hang", "-DCRASH_HANG"),
    };
    let source = crate::workspace_root().join("tests/fixtures/crashfmu/crash.c");
    testfmu::package_variant(dir, name, &source, &[flag], testfmu::XML)
}

/// `<dir>/crash.toml`: an experiment on the aborting CrashOscillator, in which designs
/// whose `fail_at_time` falls before the stop time abort the evaluating process.
pub fn crash_config(dir: &Path) -> PathBuf {
    let fmu = crash_fmu(dir, Crash::Abort);
    testfmu::Experiment {
        fmu: &fmu,
        stop_time: 1.0,
        step: 0.01,
        design: &[("k", 0.5, 2.0), ("fail_at_time", 0.5, 5.0)],
        objectives: &[("x", "fmu"), ("v", "fmu")],
        population: 8,
        generations: 2,
    }
    .write(&dir.join("crash.toml"))
}
