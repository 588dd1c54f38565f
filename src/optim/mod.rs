//! The optimizer: problems, operators, the fuzzy controller, algorithms and indicators.
//! It knows nothing of FMI.

pub mod indicators;
pub mod problem;
pub mod problems;
