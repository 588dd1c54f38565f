//! (b) Evaluations per second through the optimiser's own evaluation path: the
//! `paper-5obj` preset's [`FmuProblem`] over the experiment's FMU pool, with one worker
//! and with one per core. Designs go in batches of 80, one generation of the paper's
//! run, as the optimiser hands them over.

use super::BenchError;
use super::evaluation::design;
use super::report::ThroughputFigures;
use super::timing::{Measured, repeat};
use mfde::experiment::config::ExperimentConfig;
use mfde::experiment::fmu_problem::FmuProblem;
use mfde::experiment::pool::resolve_threads;
use mfde::experiment::presets::preset;
use mfde::fmi::Fmu;
use mfde::optim::problem::Problem;

/// The preset whose problem is timed.
pub const PRESET: &str = "paper-5obj";
/// Designs per batch: the paper's population.
pub const BATCH: usize = 80;

/// Evaluations per second with 1 and with all threads; `evaluations` per repetition.
pub fn measure(
    fmu: &Fmu,
    evaluations: usize,
    repetitions: usize,
) -> Result<ThroughputFigures, BenchError> {
    let config = ExperimentConfig::parse(preset(PRESET)?, PRESET)?;
    let spec = config.problem_spec(fmu.model_description())?;
    let batches: Vec<Vec<Vec<f64>>> = (0..evaluations.max(1))
        .map(|i| design(i).to_vec())
        .collect::<Vec<_>>()
        .chunks(BATCH)
        .map(<[_]>::to_vec)
        .collect();
    let per_second = |threads: usize| -> Result<Measured, BenchError> {
        let problem = FmuProblem::new(fmu, spec.clone(), threads)?;
        // Untimed: each worker's instance generates and caches the road on its first
        // evaluation, once per run in an optimisation.
        problem.evaluate_batch(&batches[0]);
        let seconds = repeat(repetitions, evaluations as f64, || {
            for batch in &batches {
                if let Some(Err(e)) = problem
                    .evaluate_batch(batch)
                    .into_iter()
                    .find(Result::is_err)
                {
                    return Err(BenchError::Evaluation(e.message));
                }
            }
            Ok(())
        })?;
        Ok(Measured::from_samples(
            seconds.samples.iter().map(|s| 1.0 / s).collect(),
        ))
    };
    Ok(ThroughputFigures {
        threads: resolve_threads(0),
        one_thread_per_second: per_second(1)?,
        all_threads_per_second: per_second(0)?,
    })
}
