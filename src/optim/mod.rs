//! The optimizer: problems, operators, the fuzzy controller, algorithms and indicators.
//! It knows nothing of FMI.

pub mod algorithms;
pub mod fuzzy;
pub mod indicators;
pub mod observer;
pub mod operators;
pub mod parallel;
pub mod population;
pub mod problem;
pub mod problems;
pub mod rng;
pub mod run;
pub mod survival;
