//! The files `mfde paper` writes, relative to its output directory.

/// The report.
pub const REPORT: &str = "report.md";
/// Every point with its design and objectives.
pub const POINTS: &str = "points.csv";
/// One row per verdict.
pub const VERDICTS: &str = "verdicts.csv";
/// Figures 7-10.
pub const FRONTS: &str = "fronts.svg";
/// The Monte Carlo directory (`mfde montecarlo`'s files).
pub const MONTE_CARLO: &str = "montecarlo";
/// Figure 6.
pub const MONTE_CARLO_C1: &str = "montecarlo/montecarlo_c1.svg";
/// Figure 11.
pub const MONTE_CARLO_F: &str = "montecarlo/montecarlo_f.svg";
/// The double-bump directory (`mfde response`'s files).
pub const DOUBLE_BUMP: &str = "double_bump";
/// The field's measures directory: every point's per-road values
/// (`montecarlo.csv`), their statistics and ranks (`measures.csv`) and the winners by
/// the paper's and the field's measures (`winners.csv`).
pub const MEASURES: &str = "measures";
