//! Optimising any FMI 2.0 Co-Simulation FMU: experiment configurations and presets
//! ([`config`], [`presets`]), the FMU-backed problem ([`fmu_problem`]), evaluation in
//! threads ([`pool`]), child processes ([`isolate`]) or, with the `mpi` feature, MPI
//! ranks (`distributed`), the run directory ([`run_dir`])
//! with its typed result tables ([`table`]) and event stream ([`events`]), the
//! trade-off point ([`tradeoff`]), plots ([`plots`]) and atomic file writing
//! ([`output`]). Nothing here knows the paper; that is [`crate::paper`].

pub mod config;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod events;
pub mod fmu_problem;
pub mod isolate;
pub mod output;
pub mod plots;
pub mod pool;
pub mod presets;
pub mod run_dir;
pub mod table;
pub mod tradeoff;
