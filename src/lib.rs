//! mfde: multi-objective differential evolution with a fuzzy adaptive mutation factor,
//! driving FMI 2.0 Co-Simulation FMUs.
//!
//! The crate is layered so that each part is usable alone:
//! - [`fmi`]: an FMI 2.0 Co-Simulation importer (archive → model description → library →
//!   instance → simulation), independent of the optimizer;
//! - [`optim`]: the optimizer (problems, operators, the fuzzy controller, MFDE and its
//!   baselines, indicators), independent of FMI;
//! - [`bench`]: `mfde bench`, mfde's speed on Vehicle5Dof beside fmpy and pymoo;
//! - [`tui_bridge`]: the optimiser behind the terminal UI of `mfde-tui`;
//! - the command line in `src/main.rs` and [`cli`] joins them.

pub mod bench;
pub mod cli;
pub mod experiment;
pub mod fmi;
pub mod optim;
pub mod tui_bridge;
