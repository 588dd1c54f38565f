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
//! With scenarios ([`super::scenarios`]) every design is one job per scenario: the
//! design's values followed by the scenario's. Each objective and constraint is then its
//! statistic ([`super::statistic`]) over the scenarios' values, in scenario order, so a
//! robust objective equals the statistic of single-scenario evaluations bit for bit.
//! A maximised objective is handed to the optimizer negated ([`Problem::maximized`]).
//!
//! Failures (an FMU error status, or a NaN or infinite output) in any scenario make the
//! whole design `Err(EvalError)`, naming the scenario: the runner ranks it last, below
//! every infeasible design, and a failed scenario is never dropped from a statistic.
//! The problem counts failed designs and failed scenario evaluations and keeps the first
//! [`FailureLog::KEPT`] messages for `run.json`.

use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::constraint::OutputConstraint;
use super::pool::{Aggregate, Evaluator, FmuPool, Plan, PlanError};
use super::scenarios::ScenarioSet;
use super::statistic::Statistic;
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

/// Whether an objective is minimised or maximised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// Smaller is better (the default).
    #[default]
    Minimize,
    /// Larger is better.
    Maximize,
}

/// One objective.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Objective {
    /// The output's name in the model description.
    pub output: String,
    /// How the output becomes one number per scenario.
    pub aggregate: Aggregate,
    /// How the scenarios' numbers become one.
    pub statistic: Statistic,
    /// Minimised or maximised; files show values in this sense.
    pub sense: Sense,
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
    /// Objectives, in the order of the first `plan.probes`.
    pub objectives: Vec<Objective>,
    /// Output constraints, in the order of the probes after the objectives'.
    pub constraints: Vec<OutputConstraint>,
    /// The scenarios every design is evaluated on; their parameters are the last
    /// `plan.inputs`.
    pub scenarios: ScenarioSet,
    /// What one evaluation (one design on one scenario) does.
    pub plan: Plan,
}

/// Failed evaluations seen by a problem.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FailureLog {
    /// Failed designs.
    pub count: usize,
    /// Failed single-scenario evaluations (equal to `count` without scenarios).
    pub failed_scenarios: usize,
    /// The first [`KEPT`](Self::KEPT) messages.
    pub first_messages: Vec<String>,
}

impl FailureLog {
    /// How many messages are kept.
    pub const KEPT: usize = 5;

    fn record(&mut self, message: &str, failed_scenarios: usize) {
        self.count += 1;
        self.failed_scenarios += failed_scenarios;
        if self.first_messages.len() < Self::KEPT {
            self.first_messages.push(message.to_owned());
        }
    }
}

/// One design's values on one scenario, for `evaluations.csv` (`--per-scenario`).
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioRecord {
    /// Position of the design in its batch.
    pub design: usize,
    /// Index of the scenario in [`ProblemSpec::scenarios`].
    pub scenario: usize,
    /// The design's variables.
    pub x: Vec<f64>,
    /// One value per plan probe (objectives' outputs, then constraints' not read
    /// already), or why it failed.
    pub values: Result<Vec<f64>, String>,
}

/// See the module documentation.
pub struct FmuProblem {
    spec: ProblemSpec,
    bounds: Vec<(f64, f64)>,
    evaluator: Box<dyn Evaluator>,
    failures: Mutex<FailureLog>,
    /// The probe each constraint reads.
    constraint_probes: Vec<usize>,
    /// With `--per-scenario`: every scenario's values since the last
    /// [`take_scenario_records`](Self::take_scenario_records).
    scenario_records: Option<Mutex<Vec<ScenarioRecord>>>,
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
        let constraint_probes = spec
            .constraints
            .iter()
            .map(|c| {
                spec.plan
                    .probes
                    .iter()
                    .position(|p| p.name == c.output && p.aggregate == c.aggregate)
                    .expect("the plan reads every constraint's output")
            })
            .collect();
        FmuProblem {
            constraint_probes,
            spec,
            bounds,
            evaluator,
            failures: Mutex::new(FailureLog::default()),
            scenario_records: None,
        }
    }

    /// Keeps every scenario's values for [`take_scenario_records`](Self::take_scenario_records).
    pub fn record_scenarios(mut self) -> FmuProblem {
        self.scenario_records = Some(Mutex::new(Vec::new()));
        self
    }

    /// The scenario values kept since the last call (empty unless
    /// [`record_scenarios`](Self::record_scenarios) was asked for), in evaluation order.
    pub fn take_scenario_records(&self) -> Vec<ScenarioRecord> {
        self.scenario_records
            .as_ref()
            .map_or_else(Vec::new, |records| {
                std::mem::take(&mut *records.lock().unwrap_or_else(|p| p.into_inner()))
            })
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

    /// Evaluates every design on every scenario and reduces the scenarios' values to
    /// objectives and constraint values; one result per design, in order.
    pub fn evaluate_designs(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        let scenarios = &self.spec.scenarios.scenarios;
        // Without scenario parameters (one scenario that sets nothing) a design is its
        // own job: no copy of the batch.
        let results = if self.spec.scenarios.parameters.is_empty() {
            self.evaluator.evaluate(xs)
        } else {
            let jobs: Vec<Vec<f64>> = xs
                .iter()
                .flat_map(|x| {
                    scenarios.iter().map(move |s| {
                        let mut job = Vec::with_capacity(x.len() + s.values.len());
                        job.extend_from_slice(x);
                        job.extend_from_slice(&s.values);
                        job
                    })
                })
                .collect();
            self.evaluator.evaluate(&jobs)
        };
        let per_design = scenarios.len();
        if let Some(records) = &self.scenario_records {
            let mut records = records.lock().unwrap_or_else(|p| p.into_inner());
            records.extend(results.iter().enumerate().map(|(job, r)| ScenarioRecord {
                design: job / per_design,
                scenario: job % per_design,
                x: xs[job / per_design].clone(),
                values: r.clone().map_err(|e| e.message),
            }));
        }
        let designs: Vec<Result<Evaluation, (EvalError, usize)>> = results
            .chunks(per_design)
            .map(|design| self.reduce(design))
            .collect();
        let mut failures = self.lock_failures();
        designs
            .into_iter()
            .map(|design| {
                design.map_err(|(error, failed)| {
                    failures.record(&error.message, failed);
                    error
                })
            })
            .collect()
    }

    /// One design's statistics over its scenarios' results, or the first failure with
    /// the number of failed scenarios.
    fn reduce(
        &self,
        results: &[Result<Vec<f64>, EvalError>],
    ) -> Result<Evaluation, (EvalError, usize)> {
        let spec = &self.spec;
        let declared = spec.scenarios.declared;
        let mut first_failure = None;
        let mut failed = 0;
        for (s, result) in results.iter().enumerate() {
            let problem = match result {
                Err(error) => Some(error.message.clone()),
                Ok(values) => values
                    .iter()
                    .position(|v| !v.is_finite())
                    .map(|k| self.not_finite(k, values[k])),
            };
            if let Some(message) = problem {
                failed += 1;
                first_failure.get_or_insert_with(|| match declared {
                    true => format!(
                        "scenario {} ({}): {message}",
                        s + 1,
                        spec.scenarios.scenarios[s].label
                    ),
                    false => message,
                });
            }
        }
        if let Some(message) = first_failure {
            let message = if failed > 1 {
                format!(
                    "{message} (and {} more of its scenarios failed)",
                    failed - 1
                )
            } else {
                message
            };
            return Err((EvalError { message }, failed));
        }
        let mut column = Vec::with_capacity(results.len());
        let mut statistic_of = |probe: usize, statistic: Statistic| {
            column.clear();
            column.extend(results.iter().map(|r| match r {
                Ok(values) => values[probe],
                Err(_) => unreachable!("failures returned above"),
            }));
            statistic.of(&column)
        };
        let objectives = spec
            .objectives
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let value = statistic_of(k, o.statistic);
                match o.sense {
                    Sense::Minimize => value,
                    Sense::Maximize => -value,
                }
            })
            .collect();
        let mut constraints = Vec::new();
        for (c, &probe) in spec.constraints.iter().zip(&self.constraint_probes) {
            let value = statistic_of(probe, c.statistic);
            c.push_values(value, &mut constraints);
        }
        Ok(Evaluation {
            objectives,
            constraints,
        })
    }

    fn not_finite(&self, probe: usize, value: f64) -> String {
        let (what, label) = match self.spec.objectives.get(probe) {
            Some(o) => ("objective", o.label.as_str()),
            None => (
                "constraint output",
                self.spec.plan.probes[probe].name.as_str(),
            ),
        };
        format!("{what} `{label}` is {value}; the simulation probably diverged for this design")
    }

    /// The names of the constraint values, one per bound.
    pub fn constraint_value_names(&self) -> Vec<String> {
        self.spec
            .constraints
            .iter()
            .flat_map(OutputConstraint::value_names)
            .collect()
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

    fn maximized(&self) -> Vec<bool> {
        self.spec
            .objectives
            .iter()
            .map(|o| o.sense == Sense::Maximize)
            .collect()
    }

    fn n_constraints(&self) -> usize {
        self.spec
            .constraints
            .iter()
            .map(OutputConstraint::n_values)
            .sum()
    }

    fn constraint_names(&self) -> Vec<String> {
        self.constraint_value_names()
    }

    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
        self.evaluate_designs(xs)
    }
}
