//! mfde: multi-objective differential evolution with a fuzzy adaptive mutation factor,
//! driving FMI 2.0 Co-Simulation FMUs.
//!
//! The library has no command line and no terminal UI (those are the `mfde-cli` crate
//! in `src/cli/`); its layers, from the bottom (`docs/ARCHITECTURE.md`):
//! - [`fmi`]: an FMI 2.0 Co-Simulation importer (archive → model description → library →
//!   instance → simulation), independent of the optimizer;
//! - [`optim`]: the optimizer (problems, operators, the fuzzy controller, MFDE and its
//!   baselines, indicators, the run driver), independent of FMI;
//! - [`experiment`]: optimising any FMU: configurations and presets, the FMU-backed
//!   problem, parallel and isolated evaluation, run directories, result tables;
//! - [`paper`]: the paper's experiments on Vehicle5Dof: literature points, analyses,
//!   Monte Carlo, time responses, figures and the report.

pub mod experiment;
pub mod fmi;
pub mod optim;
pub mod paper;
