//! One run's state: [`Runner`] makes one generation of an [`Algorithm`] over a
//! [`Problem`] at a time (propose: select base → mutate → cross → repair; evaluate in
//! parallel; survive), and saves and resumes [`Checkpoint`]s bit-identically. The loop
//! over generations, with observers, checkpoints and stopping, is
//! [`super::driver::Driver`]'s.

use std::path::Path;
use std::time::Instant;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::algorithms::{
    Algorithm, AlgorithmConfig, AlgorithmState, ControlInfo, GenerationContext,
};
use super::indicators::{derived_reference, hypervolume};
use super::observer::{FrontMember, GenerationSnapshot};
use super::parallel::ParallelEvaluator;
use super::population::Individual;
use super::problem::{EvalError, Evaluation, Problem};
use super::rng::{RngState, seeded};
use super::survival::nsga2_survival;

/// Everything that defines a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RunConfig {
    /// Algorithm and its parameters.
    pub algorithm: AlgorithmConfig,
    /// Population size `N` (at least 4 for DE's distinct donors).
    pub population_size: usize,
    /// Number of generations `G_max` after the initial population.
    pub generations: usize,
    /// Seed of the run's `ChaCha8Rng`.
    pub seed: u64,
    /// Reference point for the per-generation hypervolume (up to
    /// [`MAX_HV_OBJECTIVES`] objectives), in the optimizer's sense (maximised
    /// objectives negated).
    pub hv_reference: Option<Vec<f64>>,
    /// When `hv_reference` is `None`, derive one from the initial population
    /// ([`derived_reference`] of its feasible members, or of every evaluated member when
    /// none is feasible) and record it in `hv_reference`, so that checkpoints, a resumed
    /// run and `run.json` keep the same one. Stays `true` in the record to say the
    /// reference was derived.
    pub derive_hv_reference: bool,
    /// Evaluation threads; results do not depend on it.
    pub threads: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            algorithm: AlgorithmConfig::default(),
            population_size: 80,
            generations: 240,
            seed: 1,
            hv_reference: None,
            derive_hv_reference: false,
            threads: 1,
        }
    }
}

/// The most objectives the per-generation hypervolume is computed for: WFG's cost grows
/// steeply with the dimension (80 points in 5-D take about a millisecond, see
/// `docs/TUI.md`), and beyond five a front is not read by its hypervolume anyway.
pub const MAX_HV_OBJECTIVES: usize = 5;

/// Why a run cannot start or resume.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// DE needs a target and three distinct others.
    #[error("population size {0} is too small: use at least 4")]
    PopulationTooSmall(usize),
    /// Nothing to optimise.
    #[error(
        "problem `{0}` has no decision variables or no objectives: define at least one of each"
    )]
    EmptyProblem(String),
    /// Bounds must be finite and ordered.
    #[error(
        "variable {index} has bounds [{lower}, {upper}]: bounds must be finite with lower <= upper"
    )]
    InvalidBounds {
        /// Index of the variable.
        index: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// The hypervolume reference point has the wrong dimension.
    #[error(
        "hypervolume reference point has {found} values but the problem has {expected} objectives"
    )]
    ReferenceDimension {
        /// Number of objectives.
        expected: usize,
        /// Length of the reference point.
        found: usize,
    },
    /// The checkpoint belongs to another problem or is inconsistent.
    #[error("checkpoint does not fit this run: {0}")]
    CheckpointMismatch(String),
    /// The checkpoint file could not be read or written.
    #[error("checkpoint file {path}: {source}")]
    CheckpointIo {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The checkpoint file is not valid JSON for a checkpoint.
    #[error(
        "checkpoint file {path} is not a valid checkpoint ({source}); was it written by this version of mfde?"
    )]
    CheckpointFormat {
        /// The file.
        path: String,
        /// The cause.
        source: serde_json::Error,
    },
}

/// The complete, serialisable state of a run between two generations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Name of the problem, checked on resume.
    pub problem: String,
    /// The run's configuration.
    pub config: RunConfig,
    /// Completed generations.
    pub generation: usize,
    /// The current parents, ranked.
    pub population: Vec<Individual>,
    /// Exact position of the run's random number generator.
    pub rng: RngState,
    /// The algorithm's own state (e.g. MFDE's `D(0)`).
    pub algorithm: AlgorithmState,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Failed evaluations so far.
    pub failed_evaluations: usize,
    /// Adaptive parameters of the last generation.
    pub control: ControlInfo,
}

impl Checkpoint {
    /// Writes the checkpoint as JSON.
    pub fn save(&self, path: &Path) -> Result<(), RunError> {
        let io = |source| RunError::CheckpointIo {
            path: path.display().to_string(),
            source,
        };
        let json = serde_json::to_string(self).map_err(|e| io(std::io::Error::other(e)))?;
        std::fs::write(path, json).map_err(io)
    }

    /// Reads a checkpoint written by [`save`](Self::save).
    pub fn load(path: &Path) -> Result<Checkpoint, RunError> {
        let text = std::fs::read_to_string(path).map_err(|source| RunError::CheckpointIo {
            path: path.display().to_string(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| RunError::CheckpointFormat {
            path: path.display().to_string(),
            source,
        })
    }
}

/// Runs one algorithm on one problem.
pub struct Runner<'p> {
    problem: &'p dyn Problem,
    config: RunConfig,
    algorithm: Box<dyn Algorithm>,
    rng: ChaCha8Rng,
    evaluator: ParallelEvaluator,
    generation: usize,
    population: Vec<Individual>,
    /// The individuals evaluated by the last step (or the initial sample).
    last_evaluated: Vec<Individual>,
    evaluations: usize,
    failed_evaluations: usize,
    control: ControlInfo,
    started: Instant,
}

impl<'p> Runner<'p> {
    /// Checks the configuration, samples and evaluates the initial population and ranks
    /// it (generation 0).
    pub fn new(problem: &'p dyn Problem, config: RunConfig) -> Result<Runner<'p>, RunError> {
        validate(problem, &config)?;
        let mut runner = Runner {
            problem,
            algorithm: config.algorithm.build(),
            rng: seeded(config.seed),
            evaluator: ParallelEvaluator::new(config.threads),
            generation: 0,
            population: Vec::new(),
            last_evaluated: Vec::new(),
            evaluations: 0,
            failed_evaluations: 0,
            control: ControlInfo::default(),
            started: Instant::now(),
            config,
        };
        let n = runner.config.population_size;
        let xs = runner
            .algorithm
            .initial_population(problem.bounds(), n, &mut runner.rng);
        let initial = runner.evaluate(xs);
        runner.last_evaluated.clone_from(&initial);
        runner.population = nsga2_survival(initial, n);
        if runner.config.derive_hv_reference
            && runner.config.hv_reference.is_none()
            && problem.n_objectives() <= MAX_HV_OBJECTIVES
        {
            runner.config.hv_reference = initial_reference(&runner.population);
        }
        Ok(runner)
    }

    /// Continues a run from a checkpoint; it then ends bit-identical to the uninterrupted
    /// run. The thread count may be changed in `checkpoint.config` beforehand.
    pub fn resume(
        problem: &'p dyn Problem,
        checkpoint: Checkpoint,
    ) -> Result<Runner<'p>, RunError> {
        validate(problem, &checkpoint.config)?;
        if checkpoint.problem != problem.name() {
            return Err(RunError::CheckpointMismatch(format!(
                "it was made for problem `{}`, not `{}`",
                checkpoint.problem,
                problem.name()
            )));
        }
        if checkpoint.population.len() != checkpoint.config.population_size {
            return Err(RunError::CheckpointMismatch(format!(
                "it holds {} individuals but its population size is {}",
                checkpoint.population.len(),
                checkpoint.config.population_size
            )));
        }
        let mut algorithm = checkpoint.config.algorithm.build();
        algorithm.restore(checkpoint.algorithm);
        Ok(Runner {
            problem,
            algorithm,
            rng: checkpoint.rng.restore(),
            evaluator: ParallelEvaluator::new(checkpoint.config.threads),
            generation: checkpoint.generation,
            population: checkpoint.population,
            last_evaluated: Vec::new(),
            evaluations: checkpoint.evaluations,
            failed_evaluations: checkpoint.failed_evaluations,
            control: checkpoint.control,
            started: Instant::now(),
            config: checkpoint.config,
        })
    }

    /// True once `generations` generations have been made.
    pub fn is_finished(&self) -> bool {
        self.generation >= self.config.generations
    }

    /// Makes one generation: propose, evaluate, survive.
    pub fn step(&mut self) {
        let ctx = GenerationContext {
            bounds: self.problem.bounds(),
            generation: self.generation,
            generations: self.config.generations,
        };
        let proposal = self
            .algorithm
            .propose(&ctx, &self.population, &mut self.rng);
        self.control = proposal.control;
        let children = self.evaluate(proposal.children);
        self.last_evaluated.clone_from(&children);
        let parents = std::mem::take(&mut self.population);
        self.population = self
            .algorithm
            .survive(parents, children, self.config.population_size);
        self.generation += 1;
    }

    /// The current state for observers.
    pub fn snapshot(&self) -> GenerationSnapshot {
        let first_front: Vec<FrontMember> = self
            .first_front()
            .into_iter()
            .filter_map(|i| {
                i.objectives().map(|f| FrontMember {
                    x: i.x.clone(),
                    objectives: f.to_vec(),
                })
            })
            .collect();
        let hypervolume = self.front_hypervolume(&first_front);
        GenerationSnapshot {
            generation: self.generation,
            generations: self.config.generations,
            evaluations: self.evaluations,
            failed_evaluations: self.failed_evaluations,
            control: self.control.clone(),
            objectives: self
                .population
                .iter()
                .map(|i| i.objectives().map(<[f64]>::to_vec))
                .collect(),
            ranks: self.population.iter().map(|i| i.rank).collect(),
            first_front,
            hypervolume,
            elapsed: self.started.elapsed(),
        }
    }

    /// The run's state, to save and resume later.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            problem: self.problem.name().to_owned(),
            config: self.config.clone(),
            generation: self.generation,
            population: self.population.clone(),
            rng: RngState::capture(&self.rng),
            algorithm: self.algorithm.state(),
            evaluations: self.evaluations,
            failed_evaluations: self.failed_evaluations,
            control: self.control.clone(),
        }
    }

    /// The current parents, ordered by front.
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// Successfully evaluated members of the first front.
    pub fn first_front(&self) -> Vec<&Individual> {
        super::population::first_front(&self.population).collect()
    }

    /// Completed generations.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// The run's configuration.
    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    /// The problem being solved.
    pub fn problem(&self) -> &'p dyn Problem {
        self.problem
    }

    /// The individuals the last generation evaluated (the initial sample after
    /// [`new`](Self::new); none right after [`resume`](Self::resume)).
    pub fn last_evaluated(&self) -> &[Individual] {
        &self.last_evaluated
    }

    /// Evaluations since the start of the run, failures included.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn front_hypervolume(&self, front: &[FrontMember]) -> Option<f64> {
        let reference = self.config.hv_reference.as_deref()?;
        if reference.len() > MAX_HV_OBJECTIVES {
            return None;
        }
        let points: Vec<Vec<f64>> = front.iter().map(|m| m.objectives.clone()).collect();
        Some(hypervolume(&points, reference))
    }

    /// Evaluates in parallel and turns malformed results into failures, so survival only
    /// ever sees finite objective and constraint vectors of the right lengths.
    fn evaluate(&mut self, xs: Vec<Vec<f64>>) -> Vec<Individual> {
        let results = self.evaluator.evaluate(self.problem, &xs);
        let (m, c) = (self.problem.n_objectives(), self.problem.n_constraints());
        let individuals: Vec<Individual> = xs
            .into_iter()
            .zip(results)
            .map(|(x, result)| Individual::evaluated(x, result.and_then(|e| checked(e, m, c))))
            .collect();
        self.evaluations += individuals.len();
        self.failed_evaluations += individuals
            .iter()
            .filter(|i| i.objectives().is_none())
            .count();
        individuals
    }
}

/// The derived hypervolume reference of an initial population: from its feasible
/// members, or from every evaluated one when none is feasible.
fn initial_reference(population: &[Individual]) -> Option<Vec<f64>> {
    let of = |feasible_only: bool| -> Vec<Vec<f64>> {
        population
            .iter()
            .filter(|i| !feasible_only || i.is_feasible())
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect()
    };
    let feasible = of(true);
    let points = if feasible.is_empty() {
        of(false)
    } else {
        feasible
    };
    derived_reference(&points)
}

fn checked(e: Evaluation, m: usize, c: usize) -> Result<Evaluation, EvalError> {
    let fail = |message: String| Err(EvalError { message });
    let (f, g) = (&e.objectives, &e.constraints);
    if f.len() != m {
        fail(format!(
            "the problem returned {} objective values, expected {m}",
            f.len()
        ))
    } else if f.iter().any(|v| !v.is_finite()) {
        fail(format!(
            "the problem returned a non-finite objective vector {f:?}"
        ))
    } else if g.len() != c {
        fail(format!(
            "the problem returned {} constraint values, expected {c}",
            g.len()
        ))
    } else if g.iter().any(|v| !v.is_finite()) {
        fail(format!(
            "the problem returned a non-finite constraint vector {g:?}"
        ))
    } else {
        Ok(e)
    }
}

fn validate(problem: &dyn Problem, config: &RunConfig) -> Result<(), RunError> {
    if config.population_size < 4 {
        return Err(RunError::PopulationTooSmall(config.population_size));
    }
    if problem.bounds().is_empty() || problem.n_objectives() == 0 {
        return Err(RunError::EmptyProblem(problem.name().to_owned()));
    }
    for (index, &(lower, upper)) in problem.bounds().iter().enumerate() {
        if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
            return Err(RunError::InvalidBounds {
                index,
                lower,
                upper,
            });
        }
    }
    match &config.hv_reference {
        Some(r) if r.len() != problem.n_objectives() => Err(RunError::ReferenceDimension {
            expected: problem.n_objectives(),
            found: r.len(),
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::algorithms::{
        Gde3Config, MfdeConfig, MfdePlusConfig, MutationFactor, Nsga2Config,
    };
    use crate::optim::driver::{Driver, DriverSettings};
    use crate::optim::problems::Benchmark;

    /// Runs every remaining generation through the driver, without observers.
    fn to_the_end(runner: Runner<'_>) -> Runner<'_> {
        let mut driver = Driver::new(runner, DriverSettings::default());
        driver.run(&mut []).expect("no observer can fail");
        driver.into_runner()
    }

    fn config(algorithm: AlgorithmConfig, generations: usize, threads: usize) -> RunConfig {
        RunConfig {
            algorithm,
            population_size: 40,
            generations,
            seed: 42,
            hv_reference: Some(vec![1.1, 1.1]),
            derive_hv_reference: false,
            threads,
        }
    }

    fn all_algorithms() -> Vec<AlgorithmConfig> {
        vec![
            AlgorithmConfig::Mfde(MfdeConfig::default()),
            AlgorithmConfig::MfdePlus(MfdePlusConfig::default()),
            AlgorithmConfig::Nsga2(Nsga2Config::default()),
            AlgorithmConfig::Gde3(Gde3Config::default()),
        ]
    }

    fn final_population(problem: &dyn Problem, config: RunConfig) -> Vec<Individual> {
        let runner = Runner::new(problem, config).expect("valid config");
        to_the_end(runner).population().to_vec()
    }

    #[test]
    fn identical_results_for_one_and_four_threads() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        for algorithm in all_algorithms() {
            let one = final_population(&zdt1, config(algorithm.clone(), 15, 1));
            let four = final_population(&zdt1, config(algorithm.clone(), 15, 4));
            assert_eq!(one, four, "{}", algorithm.name());
        }
    }

    #[test]
    fn resumed_run_ends_bit_identical() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        for algorithm in all_algorithms() {
            let uninterrupted = final_population(&zdt1, config(algorithm.clone(), 20, 1));
            let mut first = Runner::new(&zdt1, config(algorithm.clone(), 20, 1)).expect("valid");
            for _ in 0..7 {
                first.step();
            }
            let json = serde_json::to_string(&first.checkpoint()).expect("serialise");
            drop(first);
            let checkpoint: Checkpoint = serde_json::from_str(&json).expect("parse");
            let resumed = Runner::resume(&zdt1, checkpoint).expect("resume");
            assert_eq!(resumed.generation(), 7);
            let resumed = to_the_end(resumed);
            assert_eq!(
                resumed.population(),
                uninterrupted.as_slice(),
                "{}",
                algorithm.name()
            );
        }
    }

    fn every_algorithm() -> Vec<AlgorithmConfig> {
        AlgorithmConfig::NAMES
            .iter()
            .map(|name| AlgorithmConfig::from_name(name).expect("listed name"))
            .collect()
    }

    fn constrained_config(
        algorithm: AlgorithmConfig,
        threads: usize,
        problem: &Benchmark,
    ) -> RunConfig {
        RunConfig {
            hv_reference: Some(problem.hypervolume_reference()),
            ..config(algorithm, 16, threads)
        }
    }

    #[test]
    fn constrained_runs_are_identical_for_one_and_two_threads_and_after_a_resume() {
        for name in ["osy", "tnk"] {
            let problem = Benchmark::by_name(name).expect("benchmark");
            for algorithm in every_algorithm() {
                let label = format!("{name} {}", algorithm.name());
                let one =
                    final_population(&problem, constrained_config(algorithm.clone(), 1, &problem));
                let two =
                    final_population(&problem, constrained_config(algorithm.clone(), 2, &problem));
                assert_eq!(one, two, "{label}");
                assert!(one.iter().any(|i| !i.constraints.is_empty()), "{label}");
                let mut first =
                    Runner::new(&problem, constrained_config(algorithm.clone(), 1, &problem))
                        .expect("valid");
                for _ in 0..5 {
                    first.step();
                }
                let json = serde_json::to_string(&first.checkpoint()).expect("serialise");
                assert!(json.contains("\"constraints\""), "{label}");
                drop(first);
                let checkpoint: Checkpoint = serde_json::from_str(&json).expect("parse");
                let resumed = to_the_end(Runner::resume(&problem, checkpoint).expect("resume"));
                assert_eq!(resumed.population(), one.as_slice(), "{label}");
            }
        }
    }

    #[test]
    fn a_constrained_run_reports_only_feasible_members() {
        // OSY's random designs are mostly infeasible; within 16 generations NSGA-II finds
        // feasible ones, and only they are reported and counted in the hypervolume.
        let osy = Benchmark::by_name("osy").expect("osy");
        let runner = Runner::new(
            &osy,
            constrained_config(AlgorithmConfig::Nsga2(Nsga2Config::default()), 1, &osy),
        )
        .expect("valid");
        let initial = runner
            .population()
            .iter()
            .filter(|i| i.is_feasible())
            .count();
        let runner = to_the_end(runner);
        let snapshot = runner.snapshot();
        assert!(!snapshot.first_front.is_empty());
        assert!(runner.first_front().iter().all(|i| i.is_feasible()));
        let feasible = runner
            .population()
            .iter()
            .filter(|i| i.is_feasible())
            .count();
        assert!(
            feasible > initial,
            "{feasible} feasible, {initial} at the start"
        );
        let front: Vec<Vec<f64>> = snapshot
            .first_front
            .iter()
            .map(|m| m.objectives.clone())
            .collect();
        let expected = hypervolume(&front, &osy.hypervolume_reference());
        assert_eq!(snapshot.hypervolume, Some(expected));
        assert!(expected > 0.0);
    }

    #[test]
    fn a_derived_reference_comes_from_the_initial_feasible_members_and_survives_a_resume() {
        let osy = Benchmark::by_name("osy").expect("osy");
        let derived = RunConfig {
            hv_reference: None,
            derive_hv_reference: true,
            ..config(AlgorithmConfig::default(), 6, 1)
        };
        let runner = Runner::new(&osy, derived.clone()).expect("valid");
        let feasible: Vec<Vec<f64>> = runner
            .population()
            .iter()
            .filter(|i| i.is_feasible())
            .filter_map(|i| i.objectives().map(<[f64]>::to_vec))
            .collect();
        assert!(
            feasible.len() < runner.population().len(),
            "OSY has infeasible starts"
        );
        let reference = derived_reference(&feasible).expect("feasible members");
        assert_eq!(runner.config().hv_reference.as_ref(), Some(&reference));
        assert!(runner.snapshot().hypervolume.is_some_and(|hv| hv > 0.0));
        let mut first = runner;
        first.step();
        let checkpoint = first.checkpoint();
        assert_eq!(checkpoint.config.hv_reference.as_ref(), Some(&reference));
        let resumed = to_the_end(Runner::resume(&osy, checkpoint).expect("resume"));
        let uninterrupted = to_the_end(Runner::new(&osy, derived).expect("valid"));
        assert_eq!(resumed.config().hv_reference.as_ref(), Some(&reference));
        assert_eq!(
            resumed.snapshot().hypervolume,
            uninterrupted.snapshot().hypervolume
        );
    }

    #[test]
    fn five_objectives_get_a_hypervolume_and_a_given_reference_is_kept() {
        let dtlz2 = Benchmark::by_name("dtlz2-5").expect("dtlz2-5");
        let derived = RunConfig {
            hv_reference: None,
            derive_hv_reference: true,
            ..config(AlgorithmConfig::default(), 0, 1)
        };
        let runner = Runner::new(&dtlz2, derived.clone()).expect("valid");
        assert_eq!(runner.config().hv_reference.as_ref().map(Vec::len), Some(5));
        assert!(runner.snapshot().hypervolume.is_some_and(|hv| hv > 0.0));
        let given = RunConfig {
            hv_reference: Some(vec![3.0; 5]),
            ..derived
        };
        let runner = Runner::new(&dtlz2, given).expect("valid");
        assert_eq!(runner.config().hv_reference, Some(vec![3.0; 5]));
    }

    /// One constraint, `x1 - 0.9 <= 0`; returns none for `x1 < 0.2` and NaN for `x1 < 0.3`.
    struct MalformedConstraints;
    impl Problem for MalformedConstraints {
        fn name(&self) -> &str {
            "malformed-constraints"
        }
        fn bounds(&self) -> &[(f64, f64)] {
            &[(0.0, 1.0), (0.0, 1.0)]
        }
        fn n_objectives(&self) -> usize {
            2
        }
        fn n_constraints(&self) -> usize {
            1
        }
        fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
            xs.iter()
                .map(|x| {
                    let constraints = match x[0] {
                        v if v < 0.2 => vec![],
                        v if v < 0.3 => vec![f64::NAN],
                        v => vec![v - 0.9],
                    };
                    Ok(Evaluation {
                        objectives: vec![x[0], 1.0 - x[0] + x[1]],
                        constraints,
                    })
                })
                .collect()
        }
    }

    #[test]
    fn malformed_constraints_are_failures_and_violations_are_ranked_below_feasibility() {
        let runner = Runner::new(
            &MalformedConstraints,
            config(AlgorithmConfig::default(), 0, 1),
        )
        .expect("valid");
        let pop = runner.population();
        let message = |i: &Individual| i.evaluation.as_ref().err().map(|e| e.message.clone());
        for i in pop {
            match i.x[0] {
                v if v < 0.2 => assert!(
                    message(i).is_some_and(|m| m.contains("0 constraint values, expected 1")),
                    "{:?}",
                    message(i)
                ),
                v if v < 0.3 => {
                    assert!(message(i).is_some_and(|m| m.contains("non-finite constraint")))
                }
                v if v > 0.9 => assert!(i.violation > 0.0 && i.objectives().is_some()),
                _ => assert!(i.is_feasible()),
            }
        }
        // Feasible, then infeasible, then failed: ranks never go back.
        let class = |i: &Individual| {
            if i.is_feasible() {
                0
            } else if i.objectives().is_some() {
                1
            } else {
                2
            }
        };
        assert!(pop.windows(2).all(|w| class(&w[0]) <= class(&w[1])));
        assert!(pop.iter().any(|i| class(i) == 1) && pop.iter().any(|i| class(i) == 2));
    }

    fn zdt1_final_hv(algorithm: AlgorithmConfig) -> (f64, f64) {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let run = RunConfig {
            population_size: 60,
            ..config(algorithm, 100, 2)
        };
        let runner = Runner::new(&zdt1, run).expect("valid");
        let initial = runner.snapshot().hypervolume.expect("reference given");
        let runner = to_the_end(runner);
        (
            initial,
            runner.snapshot().hypervolume.expect("reference given"),
        )
    }

    #[test]
    fn mfde_on_zdt1_reaches_a_hypervolume_a_broken_operator_would_miss() {
        let (initial, hv) = zdt1_final_hv(AlgorithmConfig::default());
        // The true front's HV is 0.8700; a random sample scores about 0.
        assert!(initial < 0.2, "initial HV {initial}");
        assert!(
            hv > 0.8,
            "MFDE reached only HV {hv} on ZDT1 in 100 generations"
        );
        // Negative control: without the difference vector (F = 0) the same budget fails.
        let no_difference = MfdeConfig {
            mutation_factor: MutationFactor::Fixed(0.0),
            ..MfdeConfig::default()
        };
        let (_, broken) = zdt1_final_hv(AlgorithmConfig::Mfde(no_difference));
        assert!(
            broken < 0.8,
            "the threshold does not discriminate: F = 0 reached {broken}"
        );
    }

    #[test]
    fn checkpoint_files_round_trip_and_bad_files_say_why() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let mut runner =
            Runner::new(&zdt1, config(AlgorithmConfig::default(), 5, 1)).expect("valid");
        runner.step();
        let dir = tempfile::tempdir().expect("temporary directory");
        let path = dir.path().join("run.json");
        runner.checkpoint().save(&path).expect("save");
        assert_eq!(Checkpoint::load(&path).expect("load"), runner.checkpoint());
        std::fs::write(&path, "{ not json").expect("write");
        let err = Checkpoint::load(&path).expect_err("rejected");
        assert!(matches!(err, RunError::CheckpointFormat { .. }), "{err}");
        let zdt2 = Benchmark::by_name("zdt2").expect("zdt2");
        let err = Runner::resume(&zdt2, runner.checkpoint())
            .err()
            .expect("rejected");
        assert!(err.to_string().contains("`zdt1`"), "{err}");
    }

    struct FailsLeftHalf;
    impl Problem for FailsLeftHalf {
        fn name(&self) -> &str {
            "fails-left-half"
        }
        fn bounds(&self) -> &[(f64, f64)] {
            &[(0.0, 1.0), (0.0, 1.0)]
        }
        fn n_objectives(&self) -> usize {
            2
        }
        fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Result<Evaluation, EvalError>> {
            xs.iter()
                .map(|x| match x[0] {
                    v if v < 0.3 => Err(EvalError {
                        message: "solver diverged".into(),
                    }),
                    v if v < 0.35 => Ok(vec![f64::NAN, 0.0].into()),
                    v => Ok(vec![v, 1.0 - v + x[1]].into()),
                })
                .collect()
        }
    }

    #[test]
    fn failed_and_non_finite_evaluations_are_counted_and_ranked_last() {
        let runner =
            Runner::new(&FailsLeftHalf, config(AlgorithmConfig::default(), 10, 1)).expect("valid");
        let first = runner.snapshot();
        assert!(
            first.failed_evaluations > 0,
            "about a third of a uniform sample fails"
        );
        let runner = to_the_end(runner);
        let pop = runner.population();
        let worst_ok = pop
            .iter()
            .filter(|i| i.objectives().is_some())
            .map(|i| i.rank)
            .max();
        for failed in pop.iter().filter(|i| i.objectives().is_none()) {
            assert!(Some(failed.rank) > worst_ok);
        }
        assert!(runner.first_front().iter().all(|i| i.x[0] >= 0.35));
    }

    #[test]
    fn invalid_configurations_are_rejected_with_a_reason() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let small = RunConfig {
            population_size: 3,
            ..RunConfig::default()
        };
        assert!(matches!(
            Runner::new(&zdt1, small),
            Err(RunError::PopulationTooSmall(3))
        ));
        let bad_ref = RunConfig {
            hv_reference: Some(vec![1.0]),
            ..RunConfig::default()
        };
        let err = Runner::new(&zdt1, bad_ref).err().expect("rejected");
        assert!(err.to_string().contains("2 objectives"), "{err}");
    }
}
