//! Output constraints (`[[constraint]]` in a configuration): limits on an FMU output's
//! statistic over the scenarios, handled by the optimizer's feasibility rules.
//!
//! ```toml
//! [[constraint]]
//! output = "peak_d_1"      # a Real output
//! aggregate = "fmu"        # optional, as for objectives; default "fmu"
//! statistic = "max"        # optional, as for objectives; default "mean"
//! upper = 0.05             # and/or lower = ...
//! ```
//!
//! A constraint becomes one normalised value per bound, feasible when `<= 0`:
//! `g = (v - upper) / s` and `g = (lower - v) / s`, with the scale `s = |bound|` (1 for
//! a bound of 0), so that a violation is a fraction of its limit and limits of different
//! units add up fairly. A design's total violation is the sum of `max(0, g)` over every
//! bound of every constraint; the optimizer prefers feasible designs, and among
//! infeasible ones the smaller total violation (Deb's rules, `crate::optim::population`).

use serde::Serialize;

use super::pool::Aggregate;
use super::statistic::Statistic;
use crate::optim::improve::relative_scale as scale;

/// One validated constraint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutputConstraint {
    /// The output's name in the model description.
    pub output: String,
    /// How the output becomes one number per scenario.
    pub aggregate: Aggregate,
    /// How the scenarios' numbers become one.
    pub statistic: Statistic,
    /// Column name in result files.
    pub label: String,
    /// Lower limit, if any.
    pub lower: Option<f64>,
    /// Upper limit, if any.
    pub upper: Option<f64>,
    /// Unit for tables and screens.
    pub unit: Option<String>,
}

impl OutputConstraint {
    /// Number of normalised values it contributes: one per bound.
    pub fn n_values(&self) -> usize {
        usize::from(self.lower.is_some()) + usize::from(self.upper.is_some())
    }

    /// Names of its normalised values: `<label><=upper` and `<label>>=lower`.
    pub fn value_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(2);
        if let Some(lower) = self.lower {
            names.push(format!("{}>={lower}", self.label));
        }
        if let Some(upper) = self.upper {
            names.push(format!("{}<={upper}", self.label));
        }
        names
    }

    /// Appends its normalised values for the statistic `value` (lower bound first).
    pub fn push_values(&self, value: f64, out: &mut Vec<f64>) {
        if let Some(lower) = self.lower {
            out.push((lower - value) / scale(lower));
        }
        if let Some(upper) = self.upper {
            out.push((value - upper) / scale(upper));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constraint(lower: Option<f64>, upper: Option<f64>) -> OutputConstraint {
        OutputConstraint {
            output: "peak_d_1".to_owned(),
            aggregate: Aggregate::Fmu,
            statistic: Statistic::Max,
            label: "max_peak_d_1".to_owned(),
            lower,
            upper,
            unit: None,
        }
    }

    #[test]
    fn violations_are_fractions_of_the_limit() {
        let c = constraint(None, Some(0.05));
        let mut g = Vec::new();
        c.push_values(0.06, &mut g);
        c.push_values(0.04, &mut g);
        assert!((g[0] - 0.2).abs() < 1e-12, "{g:?}");
        assert!((g[1] + 0.2).abs() < 1e-12, "{g:?}");
        assert_eq!(c.value_names(), ["max_peak_d_1<=0.05"]);
    }

    #[test]
    fn both_bounds_give_two_values_and_a_zero_bound_scale_one() {
        let c = constraint(Some(0.0), Some(2.0));
        assert_eq!(c.n_values(), 2);
        let mut g = Vec::new();
        c.push_values(-0.5, &mut g);
        assert_eq!(g, [0.5, -1.25]);
        assert_eq!(c.value_names(), ["max_peak_d_1>=0", "max_peak_d_1<=2"]);
    }
}
