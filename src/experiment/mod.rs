//! The paper's experiments through the FMU: configurations and presets, the FMU-backed
//! optimisation problem, the parallel evaluation pool, run directories and the
//! trade-off point.

pub mod config;
pub mod fmu_problem;
pub mod interrupt;
pub mod literature;
pub mod montecarlo;
pub mod plots;
pub mod pool;
pub mod presets;
pub mod progress;
pub mod response;
pub mod run_dir;
pub mod tradeoff;
