//! The paper's experiments on Vehicle5Dof (Salehpour et al., IJAE 2018): the published
//! designs ([`literature`]), the comparison of our runs with them ([`analysis`], pure
//! data), the Monte Carlo over random roads ([`montecarlo`]), the designs scored by the
//! field's measures instead of the paper's peaks ([`measures`]), the hold-out validation of
//! designs on roads none was tuned on ([`holdout`]), time responses
//! ([`response`]), and the files, figures and report written from them ([`writer`],
//! [`report`]). It builds on [`crate::experiment`], which knows nothing of the paper.

pub mod analysis;
pub mod files;
pub mod holdout;
pub mod literature;
pub mod measures;
pub mod montecarlo;
pub mod report;
pub mod response;
pub mod writer;
