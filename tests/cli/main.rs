//! The `mfde` command line's tests, in one binary: every command end to end through
//! the built executable, against fixture FMUs and the vehicle FMU, with fmpy where it
//! is the reference; crash safety, isolation, the TUI under tmux, and the golden
//! results that refactors must keep bit for bit.

mod bench_cli;
mod calibration;
mod distributed_mpi;
mod experiment_optimize;
mod experiment_robust;
mod fmi_cli;
mod fmi_pythonfmu;
mod fmi_vehicle;
mod golden;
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
