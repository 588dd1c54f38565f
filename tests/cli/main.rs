//! The `mfde` command line's tests, in one binary: every command end to end through
//! the built executable, against fixture FMUs and the vehicle FMU, with fmpy where it
//! is the reference; crash safety, isolation, the TUI under tmux, and the golden
//! results that refactors must keep bit for bit.

mod bench_cli;
mod calibration;
mod decide_cli;
mod distributed_mpi;
mod experiment_optimize;
mod experiment_robust;
mod fmi_cli;
mod fmi_pythonfmu;
mod fmi_vehicle;
mod golden;
mod hardening_inputs;
mod hardening_isolate;
mod hardening_kill;
mod holdout_cli;
mod improve_cli;
mod optim_cli;
mod paper_cli;
mod tui_e2e;

use std::process::{Command, Output};

/// The `mfde` binary under test.
pub const MFDE: &str = env!("CARGO_BIN_EXE_mfde");

/// Runs the `mfde` binary with `args`.
pub fn mfde(args: &[&str]) -> Output {
    Command::new(MFDE)
        .args(args)
        .output()
        .expect("run the mfde binary")
}

/// Runs `command` with a backtrace asked for; it must fail with a message naming every
/// one of `needles`, and print no backtrace. Returns its standard error.
pub fn assert_refused(mut command: Command, needles: &[&str]) -> String {
    let output = command
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the mfde binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{command:?} should fail");
    for needle in needles {
        assert!(stderr.contains(needle), "{needle} in:\n{stderr}");
    }
    for symptom in ["panicked", "stack backtrace", "RUST_BACKTRACE"] {
        assert!(!stderr.contains(symptom), "{symptom} in:\n{stderr}");
    }
    stderr.into_owned()
}
