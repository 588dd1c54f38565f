//! The one loop of every run (argmin's `Executor`): [`Driver`] makes generations with a
//! [`Runner`], shows each one to its [`Observer`]s, has them save a checkpoint every `K`
//! generations, stops when asked (a stop signal such as Ctrl-C, an observer such as the
//! TUI's quit, or `stop_at`), and tells them how the run ended.
//!
//! Headless runs, the TUI, `mfde paper` and `mfde bench-suite` all go through it; what
//! they do besides optimising (the run directory, progress output, the TUI, the event
//! stream) is an observer.
//!
//! A checkpoint is taken every `checkpoint_every` generations (never at the generation
//! the session started from, nor at the last one: the end takes one anyway), when the
//! run stops early, and at the end. A run resumed from any of them ends bit-identical to
//! the uninterrupted run.
//!
//! ```
//! use std::ops::ControlFlow;
//! use mfde::optim::driver::{Driver, DriverSettings};
//! use mfde::optim::observer::RunView;
//! use mfde::optim::problems::Benchmark;
//! use mfde::optim::run::{RunConfig, Runner};
//!
//! let zdt1 = Benchmark::by_name("zdt1")?;
//! let config = RunConfig { population_size: 20, generations: 5, ..RunConfig::default() };
//! let mut driver = Driver::new(Runner::new(&zdt1, config)?, DriverSettings::default());
//! let mut generations = Vec::new();
//! let mut watch = |view: &RunView<'_>| {
//!     generations.push(view.snapshot.generation);
//!     ControlFlow::Continue(())
//! };
//! let finish = driver.run(&mut [&mut watch])?;
//! assert_eq!(finish.ending.generation(), 5);
//! assert_eq!(generations, [0, 1, 2, 3, 4, 5]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::observer::{Ending, Finish, GenerationSnapshot, Observer, ObserverError, RunView};
use super::run::Runner;

pub use super::observer::StopReason;

/// When to checkpoint and when to stop.
#[derive(Clone, Debug, Default)]
pub struct DriverSettings {
    /// Checkpoint every this many generations (0: only when the run ends).
    pub checkpoint_every: usize,
    /// Stop after this generation, as a signal does, unless the run is finished.
    pub stop_at: Option<usize>,
    /// Raised by a signal handler (or anything else) to stop after the current
    /// generation.
    pub stop: Option<Arc<AtomicBool>>,
}

/// An observer failed; the run stopped there.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DriverError(#[source] pub ObserverError);

/// Owns the loop of one run; see the module documentation.
pub struct Driver<'p> {
    runner: Runner<'p>,
    settings: DriverSettings,
    start_generation: usize,
    start_evaluations: usize,
}

impl<'p> Driver<'p> {
    /// Drives `runner` (new or resumed) from its current generation.
    pub fn new(runner: Runner<'p>, settings: DriverSettings) -> Driver<'p> {
        Driver {
            start_generation: runner.generation(),
            start_evaluations: runner.evaluations(),
            runner,
            settings,
        }
    }

    /// The runner: the final population once [`run`](Self::run) returned.
    pub fn runner(&self) -> &Runner<'p> {
        &self.runner
    }

    /// The runner, given back.
    pub fn into_runner(self) -> Runner<'p> {
        self.runner
    }

    /// Runs until the end or a stop, informing `observers` in their order; then takes
    /// the last checkpoint and calls every observer's `finish`.
    pub fn run(&mut self, observers: &mut [&mut dyn Observer]) -> Result<Finish, DriverError> {
        let started = Instant::now();
        let ending = self.generations(observers)?;
        let snapshot = self.runner.snapshot();
        let view = self.view(&snapshot);
        let checkpoint = self.runner.checkpoint();
        for observer in observers.iter_mut() {
            observer
                .checkpoint(&view, &checkpoint)
                .map_err(DriverError)?;
        }
        let waited: Duration = observers.iter().map(|o| o.waited()).sum();
        let finish = Finish {
            ending,
            run_time: started.elapsed().saturating_sub(waited),
            session_evaluations: self.runner.evaluations() - self.start_evaluations,
        };
        for observer in observers.iter_mut() {
            observer.finish(&view, &finish).map_err(DriverError)?;
        }
        Ok(finish)
    }

    fn generations(&mut self, observers: &mut [&mut dyn Observer]) -> Result<Ending, DriverError> {
        loop {
            let snapshot = self.runner.snapshot();
            let generation = snapshot.generation;
            let finished = self.runner.is_finished();
            let mut asked_to_stop = false;
            let view = self.view(&snapshot);
            for observer in observers.iter_mut() {
                asked_to_stop |= observer.observe(&view).map_err(DriverError)?.is_break();
            }
            let every = self.settings.checkpoint_every;
            if every > 0
                && generation > self.start_generation
                && generation.is_multiple_of(every)
                && !finished
            {
                let checkpoint = self.runner.checkpoint();
                for observer in observers.iter_mut() {
                    observer
                        .checkpoint(&view, &checkpoint)
                        .map_err(DriverError)?;
                }
            }
            let stop = |reason| Ok(Ending::Stopped { generation, reason });
            let signalled = self.settings.stop.as_ref();
            if signalled.is_some_and(|flag| flag.load(Ordering::SeqCst)) {
                return stop(StopReason::Signal);
            }
            if asked_to_stop && !finished {
                return stop(StopReason::Observer);
            }
            if self.settings.stop_at == Some(generation) && !finished {
                return stop(StopReason::StopAt);
            }
            if finished {
                return Ok(Ending::Finished { generation });
            }
            self.runner.step();
        }
    }

    fn view<'a>(&'a self, snapshot: &'a GenerationSnapshot) -> RunView<'a> {
        // Right after a resume the runner has evaluated nothing yet (`last_evaluated`
        // is empty), which is what the view promises for that generation.
        RunView {
            problem: self.runner.problem(),
            config: self.runner.config(),
            snapshot,
            population: self.runner.population(),
            evaluated: self.runner.last_evaluated(),
            start_generation: self.start_generation,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use super::*;
    use crate::optim::algorithms::AlgorithmConfig;
    use crate::optim::problems::Benchmark;
    use crate::optim::run::{Checkpoint, RunConfig};

    fn zdt1_runner(zdt1: &Benchmark, generations: usize) -> Runner<'_> {
        let config = RunConfig {
            algorithm: AlgorithmConfig::default(),
            population_size: 12,
            generations,
            seed: 3,
            hv_reference: Some(vec![1.1, 1.1]),
            derive_hv_reference: false,
            threads: 1,
        };
        Runner::new(zdt1, config).expect("valid")
    }

    /// Records what the driver shows it.
    #[derive(Default)]
    struct Log {
        observed: Vec<(usize, usize)>,
        checkpoints: Vec<usize>,
        finish: Option<Finish>,
        stop_after: Option<usize>,
    }

    impl Observer for Log {
        fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
            self.observed
                .push((view.snapshot.generation, view.evaluated.len()));
            Ok(match self.stop_after {
                Some(g) if view.snapshot.generation >= g => ControlFlow::Break(()),
                _ => ControlFlow::Continue(()),
            })
        }
        fn checkpoint(
            &mut self,
            view: &RunView<'_>,
            checkpoint: &Checkpoint,
        ) -> Result<(), ObserverError> {
            assert_eq!(checkpoint.generation, view.snapshot.generation);
            self.checkpoints.push(checkpoint.generation);
            Ok(())
        }
        fn finish(&mut self, _: &RunView<'_>, finish: &Finish) -> Result<(), ObserverError> {
            self.finish = Some(*finish);
            Ok(())
        }
    }

    #[test]
    fn checkpoints_every_k_generations_and_at_the_end() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let settings = DriverSettings {
            checkpoint_every: 3,
            ..DriverSettings::default()
        };
        let mut log = Log::default();
        let finish = Driver::new(zdt1_runner(&zdt1, 7), settings)
            .run(&mut [&mut log])
            .expect("runs");
        assert_eq!(finish.ending, Ending::Finished { generation: 7 });
        assert_eq!(
            finish.session_evaluations,
            12 * 7,
            "the initial sample was made before the session"
        );
        assert_eq!(log.checkpoints, [3, 6, 7]);
        assert_eq!(log.finish, Some(finish));
        let generations: Vec<usize> = log.observed.iter().map(|o| o.0).collect();
        assert_eq!(generations, (0..=7).collect::<Vec<_>>());
        assert!(log.observed.iter().all(|&(_, evaluated)| evaluated == 12));
    }

    #[test]
    fn an_observer_a_signal_and_stop_at_each_stop_the_run() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let mut quitter = Log {
            stop_after: Some(2),
            ..Log::default()
        };
        let finish = Driver::new(zdt1_runner(&zdt1, 9), DriverSettings::default())
            .run(&mut [&mut quitter])
            .expect("runs");
        assert_eq!(
            finish.ending,
            Ending::Stopped {
                generation: 2,
                reason: StopReason::Observer
            }
        );
        assert_eq!(
            quitter.checkpoints,
            [2],
            "a stopped run leaves a checkpoint"
        );

        let flag = Arc::new(AtomicBool::new(true));
        let settings = DriverSettings {
            stop: Some(Arc::clone(&flag)),
            ..DriverSettings::default()
        };
        let finish = Driver::new(zdt1_runner(&zdt1, 9), settings)
            .run(&mut [])
            .expect("runs");
        assert_eq!(finish.ending.name(), "interrupted");
        assert_eq!(finish.ending.generation(), 0);

        let settings = DriverSettings {
            stop_at: Some(4),
            ..DriverSettings::default()
        };
        let finish = Driver::new(zdt1_runner(&zdt1, 9), settings)
            .run(&mut [])
            .expect("runs");
        assert_eq!(finish.ending.name(), "stopped");
        assert_eq!(finish.ending.generation(), 4);
    }

    #[test]
    fn a_resumed_session_sees_no_evaluations_at_its_first_generation() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let mut first = Driver::new(
            zdt1_runner(&zdt1, 6),
            DriverSettings {
                stop_at: Some(3),
                ..DriverSettings::default()
            },
        );
        first.run(&mut []).expect("runs");
        let checkpoint = first.runner().checkpoint();
        let mut log = Log::default();
        let resumed = Runner::resume(&zdt1, checkpoint).expect("resumes");
        let finish = Driver::new(resumed, DriverSettings::default())
            .run(&mut [&mut log])
            .expect("runs");
        assert_eq!(log.observed, [(3, 0), (4, 12), (5, 12), (6, 12)]);
        assert_eq!(finish.session_evaluations, 36);
    }

    struct Failing;
    impl Observer for Failing {
        fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
            if view.snapshot.generation == 1 {
                return Err("disk full".into());
            }
            Ok(ControlFlow::Continue(()))
        }
    }

    #[test]
    fn an_observer_error_ends_the_run_with_its_message() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let mut driver = Driver::new(zdt1_runner(&zdt1, 5), DriverSettings::default());
        let error = driver.run(&mut [&mut Failing]).expect_err("fails");
        assert_eq!(error.to_string(), "disk full");
        assert_eq!(driver.runner().generation(), 1);
    }
}
