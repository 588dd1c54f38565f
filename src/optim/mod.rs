//! The optimizer: problems, operators, the fuzzy controller, algorithms and indicators.
//! It knows nothing of FMI.
//!
//! Entry point: [`run::Runner`] with a [`run::RunConfig`] (algorithm as an
//! [`algorithms::AlgorithmConfig`], population size, generations, seed, HV reference,
//! threads) over any [`problem::Problem`]; `Runner::run` takes an [`observer::Observer`]
//! (closures work; [`observer::ChannelObserver`] feeds another thread), and
//! `Runner::checkpoint` / `Runner::resume` save and continue runs bit-identically.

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
