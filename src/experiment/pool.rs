//! Parallel FMU evaluation: a pool of workers, each owning one FMU [`Instance`]
//! instantiated once and reset before every evaluation, run over a batch by
//! [`indexed_map_in_groups`] (inline on the calling thread when there is one worker).
//!
//! A [`Plan`] says what one evaluation is: which parameters are fixed, which are set per
//! job (design variables, a per-job `road_seed`, ...), which outputs are read and how
//! they are aggregated, the stop time and the communication step. Its names are resolved
//! to value references once, when the pool is made; the per-evaluation path only sets
//! and gets by reference into reused buffers.
//!
//! Work is handed out dynamically (an idle worker takes the next job) and every result
//! is stored at its job's index, so the results are bit-identical whatever the thread
//! count: each evaluation starts from `fmi2Reset` and depends on its job only.
//! A failed evaluation (an FMU error status, with the messages the FMU logged during
//! the call) is an `Err(EvalError)` for that job; the other jobs go on.
//!
//! ```no_run
//! use mfde::experiment::pool::{Aggregate, FmuPool, Plan, Probe, Settable};
//! use mfde::fmi::Fmu;
//! # fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! let fmu = Fmu::open("target/fmu/Vehicle5Dof.fmu".as_ref())?;
//! let model = fmu.model_description();
//! let plan = Plan {
//!     fixed: vec![],
//!     inputs: vec![Settable::parameter(model, "k_ss")?, Settable::parameter(model, "road_seed")?],
//!     probes: vec![
//!         Probe::output(model, "min_acc_seat", Aggregate::Fmu)?,
//!         Probe::output(model, "max_acc_seat", Aggregate::Fmu)?,
//!     ],
//!     start_time: 0.0,
//!     stop_time: 5.0,
//!     step: 1e-3,
//! };
//! let pool = FmuPool::new(&fmu, plan, 0)?; // 0 = all cores
//! // One job per (design, road): values in `plan.inputs` order.
//! let jobs: Vec<Vec<f64>> = (1..=1000).map(|seed| vec![100_000.0, f64::from(seed)]).collect();
//! let extremes = pool.evaluate_jobs(&jobs); // one Ok([min, max]) or Err per job
//! let series = pool.time_series(&jobs[..1]); // t = 0, step, 2 step, ..., stop_time
//! # Ok(()) }
//! ```

use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use crate::fmi::library::ValueReference;
use crate::fmi::model_description::{
    Causality, ModelDescription, ModelDescriptionError, VariableType,
};
use crate::fmi::{Fmu, Instance, InstanceError};
use crate::optim::parallel::indexed_map_in_groups;
use crate::optim::problem::EvalError;

/// How an output becomes one number per evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    /// The output's own value at `stop_time` (e.g. the FMU's running `peak_acc_seat`).
    /// When every probe is `fmu`, the evaluation is one large step to `stop_time`.
    Fmu,
    /// `max |y|` over the communication points.
    Peak,
    /// `sqrt(mean y^2)` over the communication points.
    Rms,
    /// Smallest value over the communication points.
    Min,
    /// Largest value over the communication points.
    Max,
    /// The value at `stop_time` after stepping at the communication step.
    Final,
    /// `sqrt(mean (y - r)^2)` over the communication points, `r` the probe's reference
    /// samples (a measured series interpolated onto the same points).
    Rmse,
    /// `mean |y - r|` over the communication points, as [`Rmse`](Aggregate::Rmse).
    Mae,
}

impl Aggregate {
    /// Names accepted in configuration files.
    pub const NAMES: [&'static str; 8] =
        ["fmu", "peak", "rms", "min", "max", "final", "rmse", "mae"];

    /// True when the master must step at the communication step to compute it.
    pub fn needs_steps(self) -> bool {
        self != Aggregate::Fmu
    }

    /// True when it compares the output with reference samples (calibration).
    pub fn needs_reference(self) -> bool {
        matches!(self, Aggregate::Rmse | Aggregate::Mae)
    }
}

/// The base type of a parameter the pool can set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SettableKind {
    /// `fmi2SetReal`.
    Real,
    /// `fmi2SetInteger` (Integer and Enumeration); job values must be whole numbers.
    Integer,
    /// `fmi2SetBoolean`; a job value is true when it is not 0.
    Boolean,
}

/// A parameter resolved against the model description.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Settable {
    /// Its name in the model description.
    pub name: String,
    /// Its value reference.
    pub reference: ValueReference,
    /// Which setter it needs.
    pub kind: SettableKind,
}

/// An output resolved against the model description, with its aggregate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Probe {
    /// Its name in the model description.
    pub name: String,
    /// Its value reference.
    pub reference: ValueReference,
    /// How it becomes one number (ignored by [`FmuPool::time_series`]).
    pub aggregate: Aggregate,
    /// The reference value at every communication point ([`communication_points`]),
    /// for [`Aggregate::Rmse`] and [`Aggregate::Mae`] only; shared, not copied, by the
    /// workers. Not serialised: it is data read from the reference file, not settings.
    #[serde(skip)]
    pub reference_samples: Option<Arc<[f64]>>,
}

/// Why a name cannot be used the way a plan asks.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The model has no variable of that name.
    #[error("{role} `{name}`: {lookup}")]
    UnknownVariable {
        /// Where the name was used ("design variable", "objective", "parameter").
        role: &'static str,
        /// The name.
        name: String,
        /// The lookup error, with "did you mean" or the list of names.
        lookup: ModelDescriptionError,
    },
    /// Only parameters may be set before initialisation.
    #[error(
        "`{name}` has causality {causality:?}, not parameter, so it cannot be set per evaluation; use one of the model's parameters ({parameters})"
    )]
    NotAParameter {
        /// The name.
        name: String,
        /// Its causality.
        causality: Causality,
        /// The model's parameters.
        parameters: String,
    },
    /// Only outputs are read as results.
    #[error(
        "`{name}` has causality {causality:?}, not output, so it cannot be {role}; use one of the model's outputs ({outputs})"
    )]
    NotAnOutput {
        /// `an objective`, `a constraint`.
        role: &'static str,
        /// The name.
        name: String,
        /// Its causality.
        causality: Causality,
        /// The model's outputs.
        outputs: String,
    },
    /// A String parameter or a non-Real output.
    #[error("`{name}` is of type {kind:?}; {what}")]
    WrongType {
        /// The name.
        name: String,
        /// Its type.
        kind: VariableType,
        /// What is supported instead.
        what: &'static str,
    },
    /// A start time that is not finite, a stop time not after it, a step that is not
    /// finite and positive, or a step longer than the run.
    #[error(
        "simulation start_time {start_time}, stop_time {stop_time} and step {step}: all must be finite, with stop_time > start_time and 0 < step <= stop_time - start_time"
    )]
    BadTimes {
        /// Start time, s.
        start_time: f64,
        /// Stop time, s.
        stop_time: f64,
        /// Communication step, s.
        step: f64,
    },
    /// A fixed-step FMU and a stop time that is not a whole number of steps.
    #[error(
        "the FMU cannot handle a variable communication step size (canHandleVariableCommunicationStepSize=\"false\"), and stop_time {stop_time} is not a whole number of steps of {step} s after the start time {start_time}: the last step would be {last_step} s; choose a stop_time a whole number of steps after the start (such as {shorter} or {longer}), or a step that divides the run"
    )]
    NotWholeSteps {
        /// Start time, s.
        start_time: f64,
        /// Stop time, s.
        stop_time: f64,
        /// Communication step, s.
        step: f64,
        /// The step that would end the run, s.
        last_step: f64,
        /// The whole numbers of steps around the stop time, s.
        shorter: f64,
        longer: f64,
    },
    /// `rmse` or `mae` without reference samples, or samples for another aggregate.
    #[error(
        "output `{name}`: {problem}; give reference samples exactly when the aggregate is rmse or mae"
    )]
    Reference {
        /// The probe's output.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// The FMU allows only one instance per process but several threads were asked for.
    #[error(
        "the FMU declares canBeInstantiatedOnlyOncePerProcess, so it cannot run on {threads} threads; use --threads 1"
    )]
    SingleInstance {
        /// Threads asked for.
        threads: usize,
    },
    /// A fixed Integer parameter given a fraction.
    #[error("`{name}` is an Integer parameter but was given {value}; give a whole number")]
    NotWhole {
        /// The name.
        name: String,
        /// The value given.
        value: f64,
    },
    /// The operating system refused a worker thread.
    #[error("cannot start an evaluation thread: {0}; try fewer --threads")]
    Spawn(std::io::Error),
    /// `fmi2Instantiate` failed.
    #[error("cannot create an FMU instance for the evaluation pool: {0}")]
    Instantiate(InstanceError),
}

fn lookup<'m>(
    model: &'m ModelDescription,
    name: &str,
    role: &'static str,
) -> Result<&'m crate::fmi::model_description::ScalarVariable, PlanError> {
    model
        .variable(name)
        .map_err(|lookup| PlanError::UnknownVariable {
            role,
            name: name.to_owned(),
            lookup,
        })
}

fn names_with(model: &ModelDescription, causality: Causality) -> String {
    let names: Vec<&str> = model
        .variables()
        .iter()
        .filter(|v| v.causality == causality)
        .map(|v| v.name.as_str())
        .collect();
    crate::fmi::model_description::name_list(&names)
}

impl Settable {
    /// Resolves a parameter (causality `parameter`, type Real, Integer, Enumeration or
    /// Boolean).
    pub fn parameter(model: &ModelDescription, name: &str) -> Result<Settable, PlanError> {
        Self::parameter_for(model, name, "parameter")
    }

    /// As [`parameter`](Self::parameter), naming the role in errors.
    pub fn parameter_for(
        model: &ModelDescription,
        name: &str,
        role: &'static str,
    ) -> Result<Settable, PlanError> {
        let variable = lookup(model, name, role)?;
        if variable.causality != Causality::Parameter {
            return Err(PlanError::NotAParameter {
                name: name.to_owned(),
                causality: variable.causality,
                parameters: names_with(model, Causality::Parameter),
            });
        }
        let kind = match variable.kind() {
            VariableType::Real => SettableKind::Real,
            VariableType::Integer | VariableType::Enumeration => SettableKind::Integer,
            VariableType::Boolean => SettableKind::Boolean,
            kind @ VariableType::String => {
                return Err(PlanError::WrongType {
                    name: name.to_owned(),
                    kind,
                    what: "only Real, Integer, Enumeration and Boolean parameters can be set",
                });
            }
        };
        Ok(Settable {
            name: name.to_owned(),
            reference: variable.value_reference,
            kind,
        })
    }
}

impl Probe {
    /// Resolves a Real output.
    pub fn output(
        model: &ModelDescription,
        name: &str,
        aggregate: Aggregate,
    ) -> Result<Probe, PlanError> {
        Self::output_for(model, name, aggregate, "objective")
    }

    /// As [`output`](Self::output), naming the role (`objective`, `constraint`) in errors.
    pub fn output_for(
        model: &ModelDescription,
        name: &str,
        aggregate: Aggregate,
        role: &'static str,
    ) -> Result<Probe, PlanError> {
        let variable = lookup(model, name, role)?;
        if variable.causality != Causality::Output {
            return Err(PlanError::NotAnOutput {
                role: if role == "constraint" {
                    "a constraint"
                } else {
                    "an objective"
                },
                name: name.to_owned(),
                causality: variable.causality,
                outputs: names_with(model, Causality::Output),
            });
        }
        if variable.kind() != VariableType::Real {
            return Err(PlanError::WrongType {
                name: name.to_owned(),
                kind: variable.kind(),
                what: "only Real outputs can be read as results",
            });
        }
        Ok(Probe {
            name: name.to_owned(),
            reference: variable.value_reference,
            aggregate,
            reference_samples: None,
        })
    }
}

/// What one evaluation does; see the module documentation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// Set before every evaluation, before the job's own values.
    pub fixed: Vec<(Settable, f64)>,
    /// Set per job: a job is one value per entry, in this order.
    pub inputs: Vec<Settable>,
    /// Read per evaluation: a result is one value per entry, in this order.
    pub probes: Vec<Probe>,
    /// Start of the simulated interval, s: the `startTime` of `fmi2SetupExperiment` and
    /// the first communication point.
    pub start_time: f64,
    /// End of the simulated interval, s (absolute, as FMI's `stopTime`).
    pub stop_time: f64,
    /// Communication step for stepped aggregates and time series, s; the last step is
    /// shortened to end at `stop_time`.
    pub step: f64,
}

impl Plan {
    fn check(&self) -> Result<(), PlanError> {
        check_times(self.start_time, self.stop_time, self.step)?;
        for (settable, value) in &self.fixed {
            if settable.kind == SettableKind::Integer && whole(&settable.name, *value).is_err() {
                return Err(PlanError::NotWhole {
                    name: settable.name.clone(),
                    value: *value,
                });
            }
        }
        let points = communication_points(self.start_time, self.stop_time, self.step).count();
        for probe in &self.probes {
            let problem = match (&probe.reference_samples, probe.aggregate.needs_reference()) {
                (None, true) => format!("aggregate {:?} has no reference samples", probe.aggregate),
                (Some(_), false) => {
                    format!("aggregate {:?} takes no reference samples", probe.aggregate)
                }
                (Some(samples), true) if samples.len() != points => format!(
                    "{} reference samples for {points} communication points",
                    samples.len()
                ),
                _ => continue,
            };
            return Err(PlanError::Reference {
                name: probe.name.clone(),
                problem,
            });
        }
        Ok(())
    }

    fn needs_steps(&self) -> bool {
        self.probes.iter().any(|p| p.aggregate.needs_steps())
    }
}

/// Refuses a start time that is not finite, a stop time that is not finite and after
/// it, a step that is not finite and positive, or a step longer than the run: the
/// conditions under which [`communication_points`] is a finite grid.
pub fn check_times(start_time: f64, stop_time: f64, step: f64) -> Result<(), PlanError> {
    let finite = start_time.is_finite() && stop_time.is_finite() && step.is_finite();
    if finite && stop_time > start_time && step > 0.0 && step <= stop_time - start_time {
        Ok(())
    } else {
        Err(PlanError::BadTimes {
            start_time,
            stop_time,
            step,
        })
    }
}

/// The communication points of a stepped evaluation, s: `start_time` (after
/// initialisation), then every `step` up to `stop_time`, the last step shortened to end
/// at `stop_time`. This is the grid of [`FmuPool::time_series`] and of the stepped
/// aggregates, and the grid a reference series is interpolated onto. Endless unless
/// [`check_times`] accepts the times.
pub fn communication_points(
    start_time: f64,
    stop_time: f64,
    step: f64,
) -> impl Iterator<Item = f64> {
    let mut t = start_time;
    let mut k = 0u64;
    std::iter::once(start_time).chain(std::iter::from_fn(move || {
        if t >= stop_time {
            return None;
        }
        k += 1;
        // From the step index, not by summing, so no round-off drift over long runs;
        // a remainder below a millionth of a step is merged into the last step. (From a
        // start at 0 this is `k step` exactly: `0 + x` is `x` for every `x > 0`.)
        let mut next = (start_time + k as f64 * step).min(stop_time);
        if stop_time - next <= step * 1e-6 {
            next = stop_time;
        }
        t = next;
        Some(t)
    }))
}

/// Sampled outputs of one evaluation at its start time (after initialisation) and every
/// communication point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeSeries {
    /// The probes' names, one per column of `values`.
    pub names: Vec<String>,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// `values[k][i]`: probe `k` at `time[i]`.
    pub values: Vec<Vec<f64>>,
}

/// Something that evaluates jobs; the FMU pool in-process, or (later) child processes
/// that survive a crashing FMU (`--isolate`).
pub trait Evaluator: Send + Sync {
    /// One result per job, in order. A job holds one value per plan input; a result one
    /// value per plan probe, or why the evaluation failed.
    fn evaluate(&self, jobs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>>;
    /// [`Evaluator::evaluate`], with `group` consecutive jobs kept on one worker where
    /// the evaluator can (the same results): jobs that share work, such as a Monte
    /// Carlo's designs on one road, so each instance generates the road once.
    fn evaluate_in_groups(
        &self,
        jobs: &[Vec<f64>],
        group: usize,
    ) -> Vec<Result<Vec<f64>, EvalError>> {
        let _ = group;
        self.evaluate(jobs)
    }
    /// Number of evaluations that can run at once.
    fn threads(&self) -> usize;
}

/// Threads to use for `requested` (0 = all cores).
pub fn resolve_threads(requested: usize) -> usize {
    if requested > 0 {
        requested
    } else {
        std::thread::available_parallelism().map_or(1, usize::from)
    }
}

#[derive(Clone, Copy)]
enum Task {
    Aggregates,
    TimeSeries,
}

enum Outcome {
    Values(Result<Vec<f64>, EvalError>),
    Series(Result<TimeSeries, EvalError>),
}

/// The evaluation pool; see the module documentation.
pub struct FmuPool {
    /// One batch at a time: a batch takes every worker.
    workers: Mutex<Vec<Worker>>,
    threads: usize,
    width: usize,
}

impl std::fmt::Debug for FmuPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuPool")
            .field("threads", &self.threads)
            .finish()
    }
}

impl FmuPool {
    /// Makes `threads` workers (0 = all cores), each with its own instance of `fmu`.
    pub fn new(fmu: &Fmu, plan: Plan, threads: usize) -> Result<FmuPool, PlanError> {
        plan.check()?;
        let threads = resolve_threads(threads);
        let single = fmu
            .model_description()
            .co_simulation()
            .can_be_instantiated_only_once_per_process;
        if single && threads > 1 {
            return Err(PlanError::SingleInstance { threads });
        }
        let plan = Arc::new(plan);
        let workers = (0..threads)
            .map(|index| {
                let name = format!("mfde-worker-{index}");
                let instance = fmu.instantiate(&name).map_err(PlanError::Instantiate)?;
                Ok(Worker::new(fmu.clone(), name, instance, Arc::clone(&plan)))
            })
            .collect::<Result<Vec<Worker>, PlanError>>()?;
        Ok(FmuPool {
            workers: Mutex::new(workers),
            threads,
            width: plan.inputs.len(),
        })
    }

    /// Number of workers (threads during a batch).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// One aggregate vector (one value per probe) per job, in job order.
    pub fn evaluate_jobs(&self, jobs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        self.aggregates(jobs, 1)
    }

    /// [`FmuPool::evaluate_jobs`] with `group` consecutive jobs on one worker.
    fn aggregates(&self, jobs: &[Vec<f64>], group: usize) -> Vec<Result<Vec<f64>, EvalError>> {
        self.run(Task::Aggregates, jobs, group)
            .into_iter()
            .map(|outcome| match outcome {
                Outcome::Values(values) => values,
                Outcome::Series(_) => unreachable!("an aggregate batch yields values"),
            })
            .collect()
    }

    /// The probes' raw values at every communication point, one series per job.
    pub fn time_series(&self, jobs: &[Vec<f64>]) -> Vec<Result<TimeSeries, EvalError>> {
        self.run(Task::TimeSeries, jobs, 1)
            .into_iter()
            .map(|outcome| match outcome {
                Outcome::Series(series) => series,
                Outcome::Values(_) => unreachable!("a time-series batch yields series"),
            })
            .collect()
    }

    fn run(&self, task: Task, jobs: &[Vec<f64>], group: usize) -> Vec<Outcome> {
        // A worker that panicked left its instance reset-pending; the next job resets it.
        let mut workers = self
            .workers
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let width = self.width;
        indexed_map_in_groups(&mut workers, jobs, group, |worker, index, job| {
            if job.len() != width {
                let error = EvalError {
                    message: format!(
                        "job {index} has {} values but the plan sets {width} inputs",
                        job.len()
                    ),
                };
                return match task {
                    Task::Aggregates => Outcome::Values(Err(error)),
                    Task::TimeSeries => Outcome::Series(Err(error)),
                };
            }
            match task {
                Task::Aggregates => Outcome::Values(worker.evaluate(job)),
                Task::TimeSeries => Outcome::Series(worker.record(job)),
            }
        })
    }
}

impl Evaluator for FmuPool {
    fn evaluate(&self, jobs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, EvalError>> {
        self.evaluate_jobs(jobs)
    }

    fn evaluate_in_groups(
        &self,
        jobs: &[Vec<f64>],
        group: usize,
    ) -> Vec<Result<Vec<f64>, EvalError>> {
        self.aggregates(jobs, group)
    }

    fn threads(&self) -> usize {
        FmuPool::threads(self)
    }
}

/// Value references and values grouped by setter, reused across evaluations.
#[derive(Default)]
struct SetBuffers {
    real_refs: Vec<ValueReference>,
    real: Vec<f64>,
    integer_refs: Vec<ValueReference>,
    integer: Vec<i32>,
    boolean_refs: Vec<ValueReference>,
    boolean: Vec<bool>,
}

impl SetBuffers {
    fn for_settables<'a>(settables: impl Iterator<Item = &'a Settable>) -> SetBuffers {
        let mut buffers = SetBuffers::default();
        for s in settables {
            match s.kind {
                SettableKind::Real => buffers.real_refs.push(s.reference),
                SettableKind::Integer => buffers.integer_refs.push(s.reference),
                SettableKind::Boolean => buffers.boolean_refs.push(s.reference),
            }
        }
        buffers.real = vec![0.0; buffers.real_refs.len()];
        buffers.integer = vec![0; buffers.integer_refs.len()];
        buffers.boolean = vec![false; buffers.boolean_refs.len()];
        buffers
    }

    /// Sorts `values` (one per settable, in order) into the typed buffers.
    fn fill(&mut self, settables: &[Settable], values: &[f64]) -> Result<(), EvalError> {
        let (mut r, mut i, mut b) = (0, 0, 0);
        for (s, &v) in settables.iter().zip(values) {
            match s.kind {
                SettableKind::Real => {
                    self.real[r] = v;
                    r += 1;
                }
                SettableKind::Integer => {
                    self.integer[i] = whole(&s.name, v)?;
                    i += 1;
                }
                SettableKind::Boolean => {
                    self.boolean[b] = v != 0.0;
                    b += 1;
                }
            }
        }
        Ok(())
    }

    fn apply(&self, instance: &mut Instance) -> Result<(), InstanceError> {
        if !self.real_refs.is_empty() {
            instance.set_real(&self.real_refs, &self.real)?;
        }
        if !self.integer_refs.is_empty() {
            instance.set_integer(&self.integer_refs, &self.integer)?;
        }
        if !self.boolean_refs.is_empty() {
            instance.set_boolean(&self.boolean_refs, &self.boolean)?;
        }
        Ok(())
    }
}

fn whole(name: &str, value: f64) -> Result<i32, EvalError> {
    if value.fract() == 0.0 && value >= f64::from(i32::MIN) && value <= f64::from(i32::MAX) {
        Ok(value as i32)
    } else {
        Err(EvalError {
            message: format!("`{name}` is an Integer parameter but was given {value}"),
        })
    }
}

/// Running aggregate of one probe over the communication points.
#[derive(Clone, Copy)]
struct Accumulator {
    peak: f64,
    sum_of_squares: f64,
    min: f64,
    max: f64,
    last: f64,
    /// Sums of `(y - r)^2` and `|y - r|` against the reference samples, if any.
    sum_of_squared_errors: f64,
    sum_of_absolute_errors: f64,
    samples: usize,
    /// The first sample that was NaN or infinite, and its time: `f64::max` and
    /// `f64::min` pass over a NaN, so without it a run that diverged part way would
    /// keep the peak of its samples before.
    first_non_finite: Option<(f64, f64)>,
}

impl Accumulator {
    const EMPTY: Accumulator = Accumulator {
        peak: 0.0,
        sum_of_squares: 0.0,
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        last: f64::NAN,
        sum_of_squared_errors: 0.0,
        sum_of_absolute_errors: 0.0,
        samples: 0,
        first_non_finite: None,
    };

    /// Adds the next sample `y`, at time `t`; `reference` holds one value per
    /// communication point (checked by `Plan::check`), so the sample's index is the
    /// count so far.
    fn add(&mut self, t: f64, y: f64, reference: Option<&[f64]>) {
        if !y.is_finite() && self.first_non_finite.is_none() {
            self.first_non_finite = Some((t, y));
        }
        self.peak = self.peak.max(y.abs());
        self.sum_of_squares += y * y;
        self.min = self.min.min(y);
        self.max = self.max.max(y);
        self.last = y;
        if let Some(reference) = reference {
            let error = y - reference[self.samples];
            self.sum_of_squared_errors += error * error;
            self.sum_of_absolute_errors += error.abs();
        }
        self.samples += 1;
    }

    fn value(&self, aggregate: Aggregate) -> f64 {
        match aggregate {
            Aggregate::Peak => self.peak,
            Aggregate::Rms => (self.sum_of_squares / self.samples.max(1) as f64).sqrt(),
            Aggregate::Min => self.min,
            Aggregate::Max => self.max,
            Aggregate::Fmu | Aggregate::Final => self.last,
            Aggregate::Rmse => (self.sum_of_squared_errors / self.samples.max(1) as f64).sqrt(),
            Aggregate::Mae => self.sum_of_absolute_errors / self.samples.max(1) as f64,
        }
    }
}

/// One worker's instance and buffers.
struct Worker {
    fmu: Fmu,
    name: String,
    instance: Option<Instance>,
    plan: Arc<Plan>,
    fixed: SetBuffers,
    job: SetBuffers,
    probe_refs: Vec<ValueReference>,
    probe_values: Vec<f64>,
    accumulators: Vec<Accumulator>,
    needs_reset: bool,
}

impl Worker {
    fn new(fmu: Fmu, name: String, instance: Instance, plan: Arc<Plan>) -> Worker {
        let mut fixed = SetBuffers::for_settables(plan.fixed.iter().map(|(s, _)| s));
        let settables: Vec<Settable> = plan.fixed.iter().map(|(s, _)| s.clone()).collect();
        let values: Vec<f64> = plan.fixed.iter().map(|(_, v)| *v).collect();
        fixed
            .fill(&settables, &values)
            .expect("Plan::check accepted only whole Integer values");
        let probe_refs: Vec<ValueReference> = plan.probes.iter().map(|p| p.reference).collect();
        let n = probe_refs.len();
        Worker {
            fmu,
            name,
            instance: Some(instance),
            job: SetBuffers::for_settables(plan.inputs.iter()),
            fixed,
            probe_refs,
            probe_values: vec![0.0; n],
            accumulators: vec![Accumulator::EMPTY; n],
            needs_reset: false,
            plan,
        }
    }

    /// One evaluation's aggregates.
    fn evaluate(&mut self, job: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.accumulators.fill(Accumulator::EMPTY);
        let stepped = self.plan.needs_steps();
        self.simulate(job, stepped, |_, _| {})?;
        if !stepped {
            return Ok(self.probe_values.clone());
        }
        let probes = &self.plan.probes;
        let diverged = self
            .accumulators
            .iter()
            .zip(probes)
            .find_map(|(a, p)| a.first_non_finite.map(|(t, y)| (p, t, y)));
        if let Some((probe, t, y)) = diverged {
            return Err(EvalError {
                message: format!(
                    "output `{}` was {y} at t = {t} s; the simulation probably diverged for this design (`mfde simulate` with `--set` for its values shows the whole trajectory)",
                    probe.name
                ),
            });
        }
        Ok(self
            .accumulators
            .iter()
            .zip(probes)
            .map(|(a, p)| a.value(p.aggregate))
            .collect())
    }

    /// One evaluation's sampled probes.
    fn record(&mut self, job: &[f64]) -> Result<TimeSeries, EvalError> {
        let n = self.probe_refs.len();
        let mut time = Vec::new();
        let mut values = vec![Vec::new(); n];
        self.simulate(job, true, |t, sample| {
            time.push(t);
            for (column, &v) in values.iter_mut().zip(sample) {
                column.push(v);
            }
        })?;
        Ok(TimeSeries {
            names: self.plan.probes.iter().map(|p| p.name.clone()).collect(),
            time,
            values,
        })
    }

    /// Resets (or recreates) the instance, sets the values, initialises and runs to the
    /// stop time, in one step or at the communication step calling `sample` at every
    /// communication point; `probe_values` holds the last sample.
    fn simulate(
        &mut self,
        job: &[f64],
        stepped: bool,
        mut sample: impl FnMut(f64, &[f64]),
    ) -> Result<(), EvalError> {
        self.job.fill(&self.plan.inputs, job)?;
        self.prepare_instance()?;
        let plan = Arc::clone(&self.plan);
        let Some(instance) = self.instance.as_mut() else {
            unreachable!("prepare_instance leaves an instance or fails");
        };
        self.needs_reset = true;
        let result = run_instance(
            instance,
            &plan,
            &self.fixed,
            &self.job,
            &self.probe_refs,
            &mut self.probe_values,
            stepped,
            |t, values| {
                let accumulators = self.accumulators.iter_mut().zip(&plan.probes);
                for ((a, probe), &v) in accumulators.zip(values) {
                    a.add(t, v, probe.reference_samples.as_deref());
                }
                sample(t, values);
            },
        );
        // Warnings accumulate in the instance log otherwise; errors already carry theirs.
        instance.take_messages();
        result.map_err(|e| EvalError {
            message: e.to_string(),
        })
    }

    fn prepare_instance(&mut self) -> Result<(), EvalError> {
        if let Some(instance) = self.instance.as_mut()
            && (!self.needs_reset || instance.reset().is_ok())
        {
            return Ok(());
        }
        // After fmi2Fatal (or a failed reset) only a new instance is usable.
        self.instance = None;
        let instance = self.fmu.instantiate(&self.name).map_err(|e| EvalError {
            message: format!("cannot recreate the FMU instance after a failure: {e}"),
        })?;
        self.instance = Some(instance);
        self.needs_reset = false;
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
fn run_instance(
    instance: &mut Instance,
    plan: &Plan,
    fixed: &SetBuffers,
    job: &SetBuffers,
    probe_refs: &[ValueReference],
    probe_values: &mut [f64],
    stepped: bool,
    mut sample: impl FnMut(f64, &[f64]),
) -> Result<(), InstanceError> {
    fixed.apply(instance)?;
    job.apply(instance)?;
    let start = plan.start_time;
    instance.setup_experiment(None, start, Some(plan.stop_time))?;
    instance.enter_initialization_mode()?;
    instance.exit_initialization_mode()?;
    if !stepped {
        let stepped = instance.do_step(start, plan.stop_time - start, true);
        instance.ended_by_the_model(stepped)?;
        return instance.get_real(probe_refs, probe_values);
    }
    instance.get_real(probe_refs, probe_values)?;
    sample(start, probe_values);
    // A fixed-step FMU gets the step itself every time, from the end of the last step
    // (FMI 2.0 §4.2.2: each communication point is the last plus its step), not the
    // grid's `next - t`, which differs from the step in the last bits. The plan ends on
    // a whole number of steps for it (`check_fixed_step`).
    let fixed_step = !instance
        .model_description()
        .co_simulation()
        .can_handle_variable_communication_step_size;
    let (mut t, mut fmu_time) = (start, start);
    for next in communication_points(start, plan.stop_time, plan.step).skip(1) {
        let stepped = if fixed_step {
            let stepped = instance.do_step(fmu_time, plan.step, true);
            fmu_time += plan.step;
            stepped
        } else {
            instance.do_step(t, next - t, true)
        };
        if instance.ended_by_the_model(stepped)? {
            // Its last sample is where it ended, as `mfde simulate` records it.
            let last = instance.last_successful_time()?;
            instance.get_real(probe_refs, probe_values)?;
            sample(last, probe_values);
            return Ok(());
        }
        t = next;
        instance.get_real(probe_refs, probe_values)?;
        sample(t, probe_values);
    }
    Ok(())
}

/// Refuses a stepped plan whose last step would be shorter (or longer) than the others
/// for an FMU that cannot handle a variable communication step size.
pub fn check_fixed_step(
    model: &ModelDescription,
    (start_time, stop_time): (f64, f64),
    step: f64,
    stepped: bool,
) -> Result<(), PlanError> {
    if !stepped
        || model
            .co_simulation()
            .can_handle_variable_communication_step_size
    {
        return Ok(());
    }
    let (mut last, mut before) = (start_time, start_time);
    for t in communication_points(start_time, stop_time, step) {
        (before, last) = (last, t);
    }
    let last_step = last - before;
    if (last_step - step).abs() <= step * 1e-6 {
        return Ok(());
    }
    let steps = ((stop_time - start_time) / step).floor();
    // `3.0 * 0.3` is 0.8999999999999999: suggest the number a user would type.
    let typed = |t: f64| format!("{t:.12e}").parse::<f64>().unwrap_or(t);
    Err(PlanError::NotWholeSteps {
        start_time,
        stop_time,
        step,
        last_step,
        shorter: typed(start_time + steps * step),
        longer: typed(start_time + (steps + 1.0) * step),
    })
}
