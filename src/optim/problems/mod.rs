//! Benchmark test problems (ZDT, DTLZ, and the constrained BNH, SRN, TNK, OSY) with
//! their sampled true fronts and the hypervolume reference points of the pymoo
//! baselines, looked up by name.
//!
//! Definitions, variable counts and front samples follow pymoo 0.6.2 so that our HV and
//! IGD figures can be compared with `data/pymoo_nsga2_baseline.csv` and
//! `data/pymoo_constrained_baseline.csv`.

mod constrained;
mod dtlz;
mod zdt;

pub use dtlz::das_dennis;

use crate::optim::problem::{EvalError, Evaluation, Problem};

/// The registered names, in the order the benchmark suite reports them.
pub const NAMES: [&str; 12] = [
    "zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2", "dtlz2-5", "bnh", "srn", "tnk", "osy",
];

/// The seven unconstrained problems of the pymoo baseline (`data/pymoo_nsga2_baseline.csv`),
/// in report order: the suite of `mfde bench-suite` and of the benchmark examples.
pub const SUITE: [&str; 7] = ["zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2"];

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
    Bnh,
    Srn,
    Tnk,
    Osy,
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
            "bnh" => (Family::Bnh, 2, 2),
            "srn" => (Family::Srn, 2, 2),
            "tnk" => (Family::Tnk, 2, 2),
            "osy" => (Family::Osy, 6, 2),
            _ => unreachable!("every name in NAMES has a definition"),
        };
        let mut bounds = vec![(0.0, 1.0); n_variables];
        match family {
            Family::Zdt4 => bounds[1..].fill((-5.0, 5.0)),
            Family::Bnh => bounds.copy_from_slice(&constrained::BNH_BOUNDS),
            Family::Srn => bounds.copy_from_slice(&constrained::SRN_BOUNDS),
            Family::Tnk => bounds.copy_from_slice(&constrained::TNK_BOUNDS),
            Family::Osy => bounds.copy_from_slice(&constrained::OSY_BOUNDS),
            _ => {}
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
        self.evaluation(x).objectives
    }

    /// Objective and constraint values at one decision vector.
    pub fn evaluation(&self, x: &[f64]) -> Evaluation {
        let constrained = |(objectives, constraints)| Evaluation {
            objectives,
            constraints,
        };
        match self.family {
            Family::Zdt1 => zdt::zdt1(x).into(),
            Family::Zdt2 => zdt::zdt2(x).into(),
            Family::Zdt3 => zdt::zdt3(x).into(),
            Family::Zdt4 => zdt::zdt4(x).into(),
            Family::Zdt6 => zdt::zdt6(x).into(),
            Family::Dtlz1 => dtlz::dtlz1(x, self.n_objectives).into(),
            Family::Dtlz2 => dtlz::dtlz2(x, self.n_objectives).into(),
            Family::Bnh => constrained(constrained::bnh(x)),
            Family::Srn => constrained(constrained::srn(x)),
            Family::Tnk => constrained(constrained::tnk(x)),
            Family::Osy => constrained(constrained::osy(x)),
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
            Family::Bnh => constrained::bnh_front(),
            Family::Srn => constrained::srn_front(),
            Family::Tnk => constrained::tnk_front(),
            Family::Osy => constrained::osy_front(),
        }
    }

    /// The hypervolume reference point of the pymoo baselines: 1.1 in every objective,
    /// except DTLZ1 (front in [0, 0.5]) at 0.6. `dtlz2-5` has no baseline row; it uses
    /// 1.1 as well. For the constrained problems, the nadir of the true front plus a
    /// tenth of its range, rounded up to a multiple of 5 (of 0.05 for TNK): BNH's front
    /// spans [0, 136] x [4, 50], SRN's [24.5, 212.4] x [-212.7, -24.75], TNK's
    /// [0.042, 1.038] in both, OSY's [-274, -42] x [4, 76].
    pub fn hypervolume_reference(&self) -> Vec<f64> {
        match self.family {
            Family::Dtlz1 => vec![0.6; self.n_objectives],
            Family::Bnh => vec![150.0, 55.0],
            Family::Srn => vec![235.0, -5.0],
            Family::Tnk => vec![1.15, 1.15],
            Family::Osy => vec![-15.0, 85.0],
            _ => vec![1.1; self.n_objectives],
        }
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

    fn n_constraints(&self) -> usize {
        match self.family {
            Family::Bnh | Family::Srn | Family::Tnk => 2,
            Family::Osy => 6,
            _ => 0,
        }
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        xs.iter().map(|x| Ok(self.evaluation(x))).collect()
    }
}

#[cfg(test)]
mod tests;
