//! Optimising any FMI 2.0 Co-Simulation FMU: experiment configurations and presets
//! ([`config`], [`presets`]), the FMU-backed problem ([`fmu_problem`]) with its
//! scenarios ([`scenarios`]), statistics over them ([`statistic`]) and output
//! constraints ([`constraint`]), evaluation in threads ([`pool`]), child processes
//! ([`isolate`]) or, with the `mpi` feature, MPI ranks (`distributed`), measured
//! references for calibration objectives ([`reference`](mod@reference)), the run directory ([`run_dir`])
//! with its typed result tables ([`table`]) and event stream ([`events`]), the
//! trade-off point ([`tradeoff`]), the decision methods ([`decide`]) on a front read back
//! from a run or a CSV file ([`front`]), the baseline of `--improve-on` ([`baseline`]),
//! plots ([`plots`]) and atomic file writing ([`output`]). Nothing here knows the paper;
//! that is [`crate::paper`].

pub mod baseline;
pub mod config;
pub mod constraint;
pub mod decide;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod events;
pub mod fmu_problem;
pub mod front;
pub mod isolate;
pub mod output;
pub mod plots;
pub mod pool;
pub mod presets;
pub mod reference;
pub mod run_dir;
pub mod scenarios;
pub mod statistic;
pub mod table;
pub mod tradeoff;
