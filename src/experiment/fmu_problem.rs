//! [`FmuProblem`]: an optimisation [`Problem`] whose evaluation is an FMU simulation.
//!
//! A [`ProblemSpec`] (built from a configuration by
//! [`crate::experiment::config::ExperimentConfig::problem_spec`], which checks every name
//! and bound against the model description) lists the design variables and objectives
//! and carries the evaluation [`Plan`]: the design variables are the plan's inputs, the
//! objectives its probes, in the same order. The evaluation itself is delegated to an
//! [`Evaluator`] (the in-process [`FmuPool`] by default), so a child-process evaluator can
//! replace it without touching the optimizer.
//!
//! Failures (an FMU error status, or a NaN or infinite objective) become `Err(EvalError)`
//! for that individual, which the runner ranks last; the problem counts them and keeps
//! the first [`FailureLog::KEPT`] messages for `run.json`.

use std::sync::Mutex;

use serde::Serialize;

use super::pool::{Aggregate, Evaluator, FmuPool, Plan, PlanError};
use crate::fmi::Fmu;
use crate::optim::problem::{EvalError, Evaluation, Problem};

/// One design variable with its search bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignVariable {
    /// The parameter's name in the model description.
    pub name: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Unit from the model description, if any.
    pub unit: Option<String>,
}

/// One objective (minimised).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Objective {
    /// The output's name in the model description.
    pub output: String,
    /// How the output becomes one number.
    pub aggregate: Aggregate,
    /// Column name in result files: the label if given, else `output` for the `fmu`
    /// aggregate and `<aggregate>_<output>` otherwise.
    pub label: String,
    /// Unit for plots and tables.
    pub unit: Option<String>,
}

/// A validated problem: names, bounds and the evaluation plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProblemSpec {
    /// Problem name for checkpoints, e.g. `fmu:Vehicle5Dof`.
    pub name: String,
    /// Design variables, in the order of `plan.inputs`.
    pub design: Vec<DesignVariable>,
    /// Objectives, in the order of `plan.probes`.
    pub objectives: Vec<Objective>,
    /// What one evaluation does.
    pub plan: Plan,
}

/// Failed evaluations seen by a problem.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FailureLog {
    /// Failed evaluations.
    pub count: usize,
    /// The first [`KEPT`](Self::KEPT) messages.
    pub first_messages: Vec<String>,
}

impl FailureLog {
    /// How many messages are kept.
    pub const KEPT: usize = 5;

    fn record(&mut self, message: &str) {
        self.count += 1;
        if self.first_messages.len() < Self::KEPT {
            self.first_messages.push(message.to_owned());
        }
    }
}

/// See the module documentation.
pub struct FmuProblem {
    spec: ProblemSpec,
    bounds: Vec<(f64, f64)>,
    evaluator: Box<dyn Evaluator>,
    failures: Mutex<FailureLog>,
}

impl std::fmt::Debug for FmuProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuProblem")
            .field("spec", &self.spec)
            .finish()
    }
}

impl FmuProblem {
    /// The problem evaluated by an in-process pool of `threads` workers (0 = all cores).
    pub fn new(fmu: &Fmu, spec: ProblemSpec, threads: usize) -> Result<FmuProblem, PlanError> {
        let pool = FmuPool::new(fmu, spec.plan.clone(), threads)?;
        Ok(FmuProblem::with_evaluator(spec, Box::new(pool)))
    }

    /// The problem evaluated by any [`Evaluator`] that follows `spec.plan`.
    pub fn with_evaluator(spec: ProblemSpec, evaluator: Box<dyn Evaluator>) -> FmuProblem {
        let bounds = spec.design.iter().map(|d| (d.lower, d.upper)).collect();
        FmuProblem {
            spec,
            bounds,
            evaluator,
            failures: Mutex::new(FailureLog::default()),
        }
    }

    /// The validated specification.
    pub fn spec(&self) -> &ProblemSpec {
        &self.spec
    }

    /// Evaluation threads.
    pub fn threads(&self) -> usize {
        self.evaluator.threads()
    }

    /// Failures since the problem was made.
    pub fn failures(&self) -> FailureLog {
        self.lock_failures().clone()
    }

    fn lock_failures(&self) -> std::sync::MutexGuard<'_, FailureLog> {
        self.failures
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    fn check_finite(&self, values: Vec<f64>) -> Result<Vec<f64>, EvalError> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(values),
            Some(k) => Err(EvalError {
                message: format!(
                    "objective `{}` is {}; the simulation probably diverged for this design",
                    self.spec.objectives[k].label, values[k]
                ),
            }),
        }
    }
}

impl Problem for FmuProblem {
    fn name(&self) -> &str {
        &self.spec.name
    }

    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn n_objectives(&self) -> usize {
        self.spec.objectives.len()
    }

    fn variable_names(&self) -> Vec<String> {
        self.spec.design.iter().map(|d| d.name.clone()).collect()
    }

    fn objective_names(&self) -> Vec<String> {
        self.spec
            .objectives
            .iter()
            .map(|o| o.label.clone())
            .collect()
    }

    fn objective_units(&self) -> Vec<Option<String>> {
        self.spec
            .objectives
            .iter()
            .map(|o| o.unit.clone())
            .collect()
    }

    fn variable_units(&self) -> Vec<Option<String>> {
        self.spec.design.iter().map(|d| d.unit.clone()).collect()
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        let results: Vec<Result<Vec<f64>, EvalError>> = self
            .evaluator
            .evaluate(xs)
            .into_iter()
            .map(|r| r.and_then(|values| self.check_finite(values)))
            .collect();
        let mut failures = self.lock_failures();
        for error in results.iter().filter_map(|r| r.as_ref().err()) {
            failures.record(&error.message);
        }
        results
            .into_iter()
            .map(|r| r.map(Evaluation::from))
            .collect()
    }
}
