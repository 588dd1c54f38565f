//! The [`Problem`] trait: what an algorithm needs to know about what it optimises.

use std::fmt;

/// Why one individual could not be evaluated. The individual is ranked last and the
/// run goes on.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalError {
    /// What went wrong, for the run log (e.g. the FMU's logged message).
    pub message: String,
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for EvalError {}

/// One successful evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The `n_objectives()` objective values, all minimised.
    pub objectives: Vec<f64>,
    /// Constraint values g_j, already normalised by the problem; feasible when every g_j <= 0.
    pub constraints: Vec<f64>,
}

impl From<Vec<f64>> for Evaluation {
    /// An evaluation of an unconstrained problem.
    fn from(objectives: Vec<f64>) -> Evaluation {
        Evaluation {
            objectives,
            constraints: Vec::new(),
        }
    }
}

/// A box-bounded multi-objective minimisation problem, optionally with inequality
/// constraints `g_j(x) <= 0`, which the algorithms handle by Deb's feasibility rules
/// ([`crate::optim::population::constrained_dominance`]).
///
/// Evaluation must be a pure function of the decision vector, so that results do not
/// depend on how a batch is split across threads.
pub trait Problem: Sync {
    /// A short identifier, e.g. `zdt1`.
    fn name(&self) -> &str;
    /// `(lower, upper)` for each decision variable; `lower <= upper`.
    fn bounds(&self) -> &[(f64, f64)];
    /// Number of objectives, all minimised.
    fn n_objectives(&self) -> usize;
    /// Names of the decision variables, for result files.
    fn variable_names(&self) -> Vec<String> {
        (1..=self.bounds().len()).map(|i| format!("x{i}")).collect()
    }
    /// Names of the objectives, for result files.
    fn objective_names(&self) -> Vec<String> {
        (1..=self.n_objectives()).map(|i| format!("f{i}")).collect()
    }
    /// Number of inequality constraints `g_j(x) <= 0`; none unless overridden.
    fn n_constraints(&self) -> usize {
        0
    }
    /// Names of the constraints, for result files.
    fn constraint_names(&self) -> Vec<String> {
        (1..=self.n_constraints())
            .map(|j| format!("g{j}"))
            .collect()
    }
    /// Evaluates a batch of decision vectors; one result per input, in order.
    /// Each result holds `n_objectives()` objective values and `n_constraints()`
    /// constraint values, or says why it failed.
    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>>;
    /// Unit of each objective (e.g. `m/s^2`), where the problem knows one; for axis
    /// labels and screens. An FMU problem takes them from its model description.
    fn objective_units(&self) -> Vec<Option<String>> {
        vec![None; self.n_objectives()]
    }
    /// Which objectives the user maximises. The optimizer minimises every objective, so a
    /// maximised one reaches it negated; files and screens show it in the user's sense
    /// ([`in_user_sense`]).
    fn maximized(&self) -> Vec<bool> {
        vec![false; self.n_objectives()]
    }
    /// Unit of each decision variable, where the problem knows one.
    fn variable_units(&self) -> Vec<Option<String>> {
        vec![None; self.bounds().len()]
    }
}

/// Objective values as the user reads them: maximised objectives negated back.
pub fn in_user_sense(problem: &dyn Problem, objectives: &[f64]) -> Vec<f64> {
    negate_maximized(&problem.maximized(), objectives)
}

/// `objectives` with every entry flagged in `maximized` negated (missing flags: not
/// maximised); the one conversion between the optimizer's sense and the user's.
pub fn negate_maximized(maximized: &[bool], objectives: &[f64]) -> Vec<f64> {
    objectives
        .iter()
        .zip(maximized.iter().chain(std::iter::repeat(&false)))
        .map(|(&v, &max)| if max { -v } else { v })
        .collect()
}
