//! Benchmark test problems (ZDT, DTLZ) with their sampled true fronts and the
//! hypervolume reference points of the pymoo baseline, looked up by name.
//!
//! Definitions, variable counts and front samples follow pymoo 0.6.2 so that our HV and
//! IGD figures can be compared with `data/pymoo_nsga2_baseline.csv`.

mod dtlz;
mod zdt;

pub use dtlz::das_dennis;

use crate::optim::problem::{EvalError, Problem};

/// The registered names, in the order the benchmark suite reports them.
pub const NAMES: [&str; 8] = [
    "zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2", "dtlz2-5",
];

/// A name that is not in [`NAMES`].
#[derive(Debug, thiserror::Error)]
#[error("unknown problem `{name}`; valid problems are: {}", NAMES.join(", "))]
pub struct UnknownProblem {
    pub name: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Family {
    Zdt1,
    Zdt2,
    Zdt3,
    Zdt4,
    Zdt6,
    Dtlz1,
    Dtlz2,
}

/// One benchmark problem instance: box bounds, objective function and true front.
#[derive(Clone, Debug)]
pub struct Benchmark {
    name: &'static str,
    family: Family,
    n_objectives: usize,
    bounds: Vec<(f64, f64)>,
}

impl Benchmark {
    /// Looks a problem up by its registered name (case-insensitive).
    pub fn by_name(name: &str) -> Result<Self, UnknownProblem> {
        let registered = NAMES
            .into_iter()
            .find(|n| n.eq_ignore_ascii_case(name))
            .ok_or_else(|| UnknownProblem {
                name: name.to_owned(),
            })?;
        let (family, n_variables, n_objectives) = match registered {
            "zdt1" => (Family::Zdt1, 30, 2),
            "zdt2" => (Family::Zdt2, 30, 2),
            "zdt3" => (Family::Zdt3, 30, 2),
            "zdt4" => (Family::Zdt4, 10, 2),
            "zdt6" => (Family::Zdt6, 10, 2),
            "dtlz1" => (Family::Dtlz1, 7, 3),
            "dtlz2" => (Family::Dtlz2, 12, 3),
            "dtlz2-5" => (Family::Dtlz2, 14, 5),
            _ => unreachable!("every name in NAMES has a definition"),
        };
        let mut bounds = vec![(0.0, 1.0); n_variables];
        if family == Family::Zdt4 {
            bounds[1..].fill((-5.0, 5.0));
        }
        Ok(Self {
            name: registered,
            family,
            n_objectives,
            bounds,
        })
    }

    /// Objective values at one decision vector.
    pub fn objectives(&self, x: &[f64]) -> Vec<f64> {
        match self.family {
            Family::Zdt1 => zdt::zdt1(x),
            Family::Zdt2 => zdt::zdt2(x),
            Family::Zdt3 => zdt::zdt3(x),
            Family::Zdt4 => zdt::zdt4(x),
            Family::Zdt6 => zdt::zdt6(x),
            Family::Dtlz1 => dtlz::dtlz1(x, self.n_objectives),
            Family::Dtlz2 => dtlz::dtlz2(x, self.n_objectives),
        }
    }

    /// The true front sampled as pymoo's `pareto_front()` samples it (100 points for
    /// ZDT; Das-Dennis directions, 136 for three objectives), for IGD.
    pub fn pareto_front(&self) -> Vec<Vec<f64>> {
        match self.family {
            Family::Zdt1 | Family::Zdt4 => zdt::convex_front(),
            Family::Zdt2 => zdt::zdt2_front(),
            Family::Zdt3 => zdt::zdt3_front(),
            Family::Zdt6 => zdt::zdt6_front(),
            Family::Dtlz1 => dtlz::dtlz1_front(self.n_objectives),
            Family::Dtlz2 => dtlz::dtlz2_front(self.n_objectives),
        }
    }

    /// The hypervolume reference point of the pymoo baseline: 1.1 in every objective,
    /// except DTLZ1 (front in [0, 0.5]) at 0.6. `dtlz2-5` has no baseline row; it uses
    /// 1.1 as well.
    pub fn hypervolume_reference(&self) -> Vec<f64> {
        let corner = if self.family == Family::Dtlz1 {
            0.6
        } else {
            1.1
        };
        vec![corner; self.n_objectives]
    }
}

impl Problem for Benchmark {
    fn name(&self) -> &str {
        self.name
    }

    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn n_objectives(&self) -> usize {
        self.n_objectives
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        xs.iter().map(|x| Ok(self.objectives(x))).collect()
    }
}

#[cfg(test)]
mod tests;
