//! The optimizer: problems, operators, the fuzzy controller, algorithms and indicators.
//! It knows nothing of FMI.
//!
//! Entry point: [`driver::Driver`] runs a [`run::Runner`] (the state of one run: a
//! [`run::RunConfig`] with the algorithm as an [`algorithms::AlgorithmConfig`],
//! population size, generations, seed, HV reference, threads, over any
//! [`problem::Problem`]) to its end, showing every generation to its
//! [`observer::Observer`]s (closures work), checkpointing and stopping on request;
//! `Runner::checkpoint` / `Runner::resume` save and continue runs bit-identically.

pub mod algorithms;
pub mod driver;
pub mod fuzzy;
pub mod improve;
pub mod indicators;
pub mod observer;
pub mod operators;
pub mod parallel;
pub mod population;
pub mod problem;
pub mod problems;
pub mod rng;
pub mod run;
pub mod statistics;
pub mod survival;
