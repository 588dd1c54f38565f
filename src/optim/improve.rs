//! Improving on a baseline design: a problem restricted to the designs that dominate a
//! baseline, and what a run found there.
//!
//! [`Dominating`] wraps any [`Problem`] and adds one constraint per objective, the
//! baseline's value as an upper bound, normalised as output constraints are:
//! `g_i = (f_i - b_i) / s_i` with `s_i = |b_i|` (1 for `b_i = 0`), in the optimizer's
//! sense (a maximised objective is negated, so its bound is a lower bound on the value
//! the user reads). A design meets them all exactly when it is at least as good as the
//! baseline in every objective, and Deb's feasibility rules then steer the search into
//! that region from the first generation: among designs that do not reach it, the one
//! with the smaller sum of relative shortfalls wins.
//!
//! The results ([`improvements`]) are the non-dominated designs that dominate the
//! baseline (weakly better in all objectives, strictly in one) and meet the problem's
//! own constraints, each with its gain in % per objective,
//! `gain_i = 100 (b_i - f_i) / s_i` (positive: better, whatever the sense). When there
//! is none, the closest design is reported by the multiplicative epsilon
//! `ε = 1 + max_i (f_i - b_i) / s_i`: for minimised objectives with a positive baseline
//! this is `max_i f_i / b_i`, the smallest factor by which the baseline's values must be
//! multiplied for the design to be at least as good in every objective; `ε <= 1` means the
//! design weakly dominates the baseline, `ε = 1.03` that it falls 3 % short in its worst
//! objective.

use serde::{Deserialize, Serialize};

use super::population::{Individual, dominates};
use super::problem::{EvalError, Evaluation, Problem};

/// The scale of a relative difference to `reference`: `|reference|`, or 1 for 0, so that
/// a zero baseline or limit is compared in absolute terms.
pub fn relative_scale(reference: f64) -> f64 {
    if reference == 0.0 {
        1.0
    } else {
        reference.abs()
    }
}

/// The baseline's relative shortfalls `g_i = (f_i - b_i) / s_i` (optimizer sense).
pub fn shortfalls(objectives: &[f64], baseline: &[f64]) -> impl Iterator<Item = f64> {
    objectives
        .iter()
        .zip(baseline)
        .map(|(f, b)| (f - b) / relative_scale(*b))
}

/// The multiplicative epsilon of `objectives` against `baseline` (see the module
/// documentation): `<= 1` when they are at least as good in every objective.
pub fn epsilon(objectives: &[f64], baseline: &[f64]) -> f64 {
    1.0 + shortfalls(objectives, baseline).fold(f64::NEG_INFINITY, f64::max)
}

/// The gain over the baseline in % per objective, positive when better.
pub fn gains_percent(objectives: &[f64], baseline: &[f64]) -> Vec<f64> {
    shortfalls(objectives, baseline)
        .map(|g| -100.0 * g)
        .collect()
}

/// A baseline design and its evaluation by the run's own problem.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// Its name: a label of a designs table, or `given` for a `name=value` list.
    pub label: String,
    /// Its design variables, in the problem's order.
    pub x: Vec<f64>,
    /// Its objectives in the optimizer's sense (all minimised).
    pub objectives: Vec<f64>,
    /// Its values of the problem's own constraints (`<= 0`: met).
    pub constraints: Vec<f64>,
}

impl Baseline {
    /// Evaluates `x` on `problem` (with the run's evaluator, scenarios and statistics).
    pub fn evaluate(
        problem: &dyn Problem,
        label: &str,
        x: Vec<f64>,
    ) -> Result<Baseline, EvalError> {
        let result = problem
            .evaluate_batch(std::slice::from_ref(&x))
            .pop()
            .unwrap_or_else(|| {
                Err(EvalError {
                    message: "the evaluator returned no result".to_owned(),
                })
            })?;
        if result.objectives.len() != problem.n_objectives()
            || result.objectives.iter().any(|v| !v.is_finite())
        {
            return Err(EvalError {
                message: format!(
                    "the baseline's objectives {:?} are not {} finite values",
                    result.objectives,
                    problem.n_objectives()
                ),
            });
        }
        Ok(Baseline {
            label: label.to_owned(),
            x,
            objectives: result.objectives,
            constraints: result.constraints,
        })
    }
}

/// `inner`, restricted to the designs at least as good as `baseline` in every objective
/// by one added constraint per objective (see the module documentation).
pub struct Dominating<'p> {
    inner: &'p dyn Problem,
    baseline: &'p Baseline,
}

impl<'p> Dominating<'p> {
    /// The restriction of `inner` to designs that are at least as good as `baseline`.
    pub fn new(inner: &'p dyn Problem, baseline: &'p Baseline) -> Dominating<'p> {
        Dominating { inner, baseline }
    }

    /// The baseline.
    pub fn baseline(&self) -> &Baseline {
        self.baseline
    }

    /// The problem without the baseline's bounds.
    pub fn inner(&self) -> &'p dyn Problem {
        self.inner
    }
}

impl Problem for Dominating<'_> {
    /// The inner problem's name: checkpoints and tables are the inner problem's.
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn bounds(&self) -> &[(f64, f64)] {
        self.inner.bounds()
    }
    fn n_objectives(&self) -> usize {
        self.inner.n_objectives()
    }
    fn variable_names(&self) -> Vec<String> {
        self.inner.variable_names()
    }
    fn objective_names(&self) -> Vec<String> {
        self.inner.objective_names()
    }
    fn n_constraints(&self) -> usize {
        self.inner.n_constraints() + self.inner.n_objectives()
    }
    /// The inner problem's constraints, then `<objective><=baseline` (`>=` for a
    /// maximised objective).
    fn constraint_names(&self) -> Vec<String> {
        let mut names = self.inner.constraint_names();
        let maximized = self.inner.maximized();
        for (k, objective) in self.inner.objective_names().into_iter().enumerate() {
            let relation = if maximized.get(k) == Some(&true) {
                ">="
            } else {
                "<="
            };
            names.push(format!("{objective}{relation}baseline"));
        }
        names
    }
    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        let mut results = self.inner.evaluate_batch(xs);
        for evaluation in results.iter_mut().flatten() {
            let bounds = shortfalls(&evaluation.objectives, &self.baseline.objectives);
            evaluation.constraints.extend(bounds);
        }
        results
    }
    fn objective_units(&self) -> Vec<Option<String>> {
        self.inner.objective_units()
    }
    fn maximized(&self) -> Vec<bool> {
        self.inner.maximized()
    }
    fn variable_units(&self) -> Vec<Option<String>> {
        self.inner.variable_units()
    }
}

/// One design compared with the baseline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Improvement {
    /// Its position in the population.
    pub index: usize,
    /// Its design variables.
    pub x: Vec<f64>,
    /// Its objectives in the optimizer's sense.
    pub objectives: Vec<f64>,
    /// Its gain over the baseline in % per objective ([`gains_percent`]).
    pub gains_percent: Vec<f64>,
    /// Its multiplicative epsilon ([`epsilon`]).
    pub epsilon: f64,
}

impl Improvement {
    fn of(index: usize, individual: &Individual, baseline: &[f64]) -> Option<Improvement> {
        let objectives = individual.objectives()?;
        Some(Improvement {
            index,
            x: individual.x.clone(),
            objectives: objectives.to_vec(),
            gains_percent: gains_percent(objectives, baseline),
            epsilon: epsilon(objectives, baseline),
        })
    }
}

/// What a population holds against a baseline.
#[derive(Clone, Debug, PartialEq)]
pub enum Improvements {
    /// The non-dominated designs that dominate the baseline, in population order.
    Found(Vec<Improvement>),
    /// None dominates it; the design with the smallest epsilon among those meeting the
    /// problem's own constraints (among all evaluated designs when none meets them), if
    /// any design was evaluated, with whether it meets them.
    NoneFound {
        /// The closest design.
        closest: Option<Improvement>,
        /// Whether the closest design meets the problem's own constraints.
        feasible: bool,
    },
}

/// The designs of `population` that dominate `baseline` and meet the first
/// `own_constraints` constraint values (the problem's own, before the baseline's bounds),
/// reduced to their non-dominated set; or the closest design.
pub fn improvements(
    population: &[Individual],
    baseline: &[f64],
    own_constraints: usize,
) -> Improvements {
    let meets_own = |i: &Individual| {
        i.constraints
            .iter()
            .take(own_constraints)
            .all(|g| *g <= 0.0)
    };
    let dominating: Vec<(usize, &[f64])> = population
        .iter()
        .enumerate()
        .filter(|(_, i)| meets_own(i))
        .filter_map(|(k, i)| i.objectives().map(|f| (k, f)))
        .filter(|(_, f)| dominates(f, baseline))
        .collect();
    let mut found: Vec<Improvement> = Vec::new();
    for (k, f) in &dominating {
        let dominated = dominating.iter().any(|(_, other)| dominates(other, f));
        let duplicate = found.iter().any(|i| i.objectives == *f);
        if !dominated && !duplicate {
            found.extend(Improvement::of(*k, &population[*k], baseline));
        }
    }
    if !found.is_empty() {
        return Improvements::Found(found);
    }
    let closest_of = |feasible_only: bool| {
        population
            .iter()
            .enumerate()
            .filter(|(_, i)| !feasible_only || meets_own(i))
            .filter_map(|(k, i)| Improvement::of(k, i, baseline))
            .min_by(|a, b| a.epsilon.total_cmp(&b.epsilon))
    };
    match closest_of(true) {
        Some(closest) => Improvements::NoneFound {
            closest: Some(closest),
            feasible: true,
        },
        None => Improvements::NoneFound {
            closest: closest_of(false),
            feasible: false,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::problems::Benchmark;

    fn member(objectives: &[f64], constraints: &[f64]) -> Individual {
        Individual::evaluated(
            vec![0.0],
            Ok(Evaluation {
                objectives: objectives.to_vec(),
                constraints: constraints.to_vec(),
            }),
        )
    }

    #[test]
    fn epsilon_is_the_worst_ratio_for_positive_minimised_objectives() {
        assert_eq!(epsilon(&[1.0, 3.0], &[2.0, 2.0]), 1.5);
        assert_eq!(epsilon(&[1.0, 1.0], &[2.0, 2.0]), 0.5);
        // A maximised objective of 4 (negated: -4) against a baseline of 5 (-5) falls
        // 20 % short.
        assert!((epsilon(&[-4.0], &[-5.0]) - 1.2).abs() < 1e-12);
        // A zero baseline is compared in absolute terms.
        assert_eq!(epsilon(&[0.25], &[0.0]), 1.25);
        assert_eq!(gains_percent(&[1.0, 3.0], &[2.0, 2.0]), [50.0, -50.0]);
        assert_eq!(gains_percent(&[-6.0], &[-5.0]), [20.0]);
    }

    #[test]
    fn the_bounds_are_appended_to_the_problems_own_constraints() {
        let problem = Benchmark::by_name("bnh").unwrap();
        let baseline = Baseline::evaluate(&problem, "given", vec![1.0, 1.0]).unwrap();
        assert_eq!(baseline.objectives, [8.0, 32.0]);
        let restricted = Dominating::new(&problem, &baseline);
        assert_eq!(restricted.n_constraints(), problem.n_constraints() + 2);
        let names = restricted.constraint_names();
        assert_eq!(names[names.len() - 2..], ["f1<=baseline", "f2<=baseline"]);
        let evaluation = restricted
            .evaluate_batch(&[vec![2.0, 1.0]])
            .remove(0)
            .unwrap();
        // f = (20, 25): 150 % worse in f1, 21.875 % better in f2.
        let bounds = &evaluation.constraints[problem.n_constraints()..];
        assert_eq!(bounds, [1.5, -0.21875]);
    }

    /// One variable; objective 1 is `x`, objective 2 `x` maximised (negated); fails
    /// for `x > 0.5`.
    struct Fragile;

    impl Problem for Fragile {
        fn name(&self) -> &str {
            "fragile"
        }
        fn bounds(&self) -> &[(f64, f64)] {
            &[(0.0, 1.0)]
        }
        fn n_objectives(&self) -> usize {
            2
        }
        fn maximized(&self) -> Vec<bool> {
            vec![false, true]
        }
        fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
            xs.iter()
                .map(|x| match x[0] {
                    v if v > 0.5 => Err(EvalError {
                        message: format!("diverged at x = {v}"),
                    }),
                    v => Ok(vec![v, -v].into()),
                })
                .collect()
        }
    }

    #[test]
    fn a_failed_baseline_evaluation_says_why_and_a_maximised_bound_reads_as_lower() {
        let error = Baseline::evaluate(&Fragile, "given", vec![0.75]).unwrap_err();
        assert_eq!(error.message, "diverged at x = 0.75");
        let baseline = Baseline::evaluate(&Fragile, "given", vec![0.25]).unwrap();
        let restricted = Dominating::new(&Fragile, &baseline);
        assert_eq!(
            restricted.constraint_names(),
            ["f1<=baseline", "f2>=baseline"]
        );
        // A failed evaluation stays failed, with no bounds added.
        let results = restricted.evaluate_batch(&[vec![0.2], vec![0.9]]);
        let bounds = &results[0].as_ref().unwrap().constraints;
        assert!(
            (bounds[0] + 0.2).abs() < 1e-12 && (bounds[1] - 0.2).abs() < 1e-12,
            "{bounds:?}"
        );
        assert!(results[1].is_err());
    }

    #[test]
    fn only_non_dominated_designs_that_dominate_the_baseline_are_kept() {
        let baseline = [2.0, 2.0];
        let population = [
            member(&[1.0, 2.0], &[]), // dominates the baseline
            member(&[1.5, 1.5], &[]), // dominates it, not dominated by the first
            member(&[1.6, 1.6], &[]), // dominates it, dominated by the second
            member(&[2.0, 2.0], &[]), // the baseline's values: no improvement
            member(&[0.5, 3.0], &[]), // better in one, worse in the other
            member(&[1.5, 1.5], &[]), // a duplicate of the second
        ];
        let Improvements::Found(found) = improvements(&population, &baseline, 0) else {
            panic!("designs dominate the baseline");
        };
        let indices: Vec<usize> = found.iter().map(|i| i.index).collect();
        assert_eq!(indices, [0, 1]);
        assert_eq!(found[1].gains_percent, [25.0, 25.0]);
        assert_eq!(found[1].epsilon, 0.75);
    }

    #[test]
    fn a_design_breaking_the_problems_own_constraints_does_not_count() {
        let baseline = [2.0, 2.0];
        let population = [member(&[1.0, 1.0], &[0.1]), member(&[2.2, 2.0], &[-1.0])];
        let Improvements::NoneFound { closest, feasible } = improvements(&population, &baseline, 1)
        else {
            panic!("the only dominating design breaks a constraint");
        };
        assert!(feasible);
        let closest = closest.unwrap();
        assert_eq!(closest.index, 1);
        assert!((closest.epsilon - 1.1).abs() < 1e-12);
    }

    #[test]
    fn with_no_feasible_design_the_closest_of_all_is_reported_as_infeasible() {
        let population = [member(&[3.0, 3.0], &[0.5]), member(&[2.5, 2.0], &[0.1])];
        let outcome = improvements(&population, &[2.0, 2.0], 1);
        let Improvements::NoneFound {
            closest: Some(closest),
            feasible: false,
        } = outcome
        else {
            panic!("{outcome:?}");
        };
        assert_eq!(closest.index, 1);
    }
}
