//! What observers of a run see, and the [`Observer`] trait (argmin-style): the run
//! directory, progress output, the TUI and the event stream all watch a run through it,
//! driven by [`super::driver::Driver`].

use std::ops::ControlFlow;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::algorithms::ControlInfo;
use super::population::Individual;
use super::problem::Problem;
use super::run::{Checkpoint, RunConfig};

/// One member of the current first front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontMember {
    /// Decision vector.
    pub x: Vec<f64>,
    /// Objective values.
    pub objectives: Vec<f64>,
}

/// The state of a run after one generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationSnapshot {
    /// Completed generations (0 = the evaluated initial population).
    pub generation: usize,
    /// Generations the run will make in total.
    pub generations: usize,
    /// Evaluations so far, failures included.
    pub evaluations: usize,
    /// Failed evaluations so far.
    pub failed_evaluations: usize,
    /// Adaptive parameters used to make this generation (`F`, fuzzy state, diversity).
    pub control: ControlInfo,
    /// The first non-dominated front of the population.
    pub first_front: Vec<FrontMember>,
    /// Objectives of every member of the population (`None` = failed evaluation).
    pub objectives: Vec<Option<Vec<f64>>>,
    /// Non-domination rank of every member (0 = first front).
    pub ranks: Vec<usize>,
    /// Hypervolume of the first front, when a reference point was given and the problem
    /// has at most three objectives.
    pub hypervolume: Option<f64>,
    /// Wall time since the runner was created (or resumed).
    pub elapsed: Duration,
}

/// What an observer sees of the run after each generation.
pub struct RunView<'a> {
    /// The problem being solved.
    pub problem: &'a dyn Problem,
    /// The run's configuration.
    pub config: &'a RunConfig,
    /// Counters, control state, first front and hypervolume.
    pub snapshot: &'a GenerationSnapshot,
    /// The parents of the next generation, ranked.
    pub population: &'a [Individual],
    /// The individuals evaluated to make this generation, in evaluation order: the
    /// initial sample at generation 0, the children after. Empty at the generation a
    /// run resumed from (they were evaluated before the checkpoint).
    pub evaluated: &'a [Individual],
    /// The generation this session started from (0, or the checkpoint's).
    pub start_generation: usize,
}

impl RunView<'_> {
    /// True at the generation a resumed session starts from: observers saw it (and
    /// wrote it) before the checkpoint, so they skip it.
    pub fn seen_before_resume(&self) -> bool {
        self.start_generation > 0 && self.snapshot.generation == self.start_generation
    }
}

/// An error an observer reports; it ends the run.
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// How a run ended, as observers are told.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// Every generation was made.
    Finished {
        /// The last generation.
        generation: usize,
    },
    /// The run stopped early; its checkpoint continues it.
    Stopped {
        /// The last completed generation.
        generation: usize,
        /// Who asked.
        reason: StopReason,
    },
}

/// Why a run stopped before its last generation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The stop signal was raised (Ctrl-C, SIGTERM).
    Signal,
    /// An observer asked to stop (the TUI's quit).
    Observer,
    /// The `stop_at` generation was reached.
    StopAt,
}

impl Ending {
    /// `finished`, `interrupted` (a signal or an observer) or `stopped` (`stop_at`), as
    /// `run.json` records it.
    pub fn name(&self) -> &'static str {
        match self {
            Ending::Finished { .. } => "finished",
            Ending::Stopped {
                reason: StopReason::StopAt,
                ..
            } => "stopped",
            Ending::Stopped { .. } => "interrupted",
        }
    }

    /// The last completed generation.
    pub fn generation(&self) -> usize {
        match *self {
            Ending::Finished { generation } | Ending::Stopped { generation, .. } => generation,
        }
    }
}

/// What the driver tells observers when the run ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Finish {
    /// How it ended.
    pub ending: Ending,
    /// Wall time of this session, less the time observers waited for their user.
    pub run_time: Duration,
    /// Evaluations made in this session.
    pub session_evaluations: usize,
}

/// Watches a run; see the module documentation. Only [`observe`](Self::observe) is
/// required.
pub trait Observer {
    /// Called once per generation, after survival, and once for the generation the
    /// session starts from. `Break` asks the run to stop after this generation.
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError>;

    /// Called when the driver takes a checkpoint: everything up to this generation
    /// must be saved, so that a resume from `checkpoint` continues from here.
    fn checkpoint(
        &mut self,
        _view: &RunView<'_>,
        _checkpoint: &Checkpoint,
    ) -> Result<(), ObserverError> {
        Ok(())
    }

    /// Called once when the run ends, after its last checkpoint.
    fn finish(&mut self, _view: &RunView<'_>, _finish: &Finish) -> Result<(), ObserverError> {
        Ok(())
    }

    /// Time this observer spent waiting for its user (a paused TUI): not run time.
    fn waited(&self) -> Duration {
        Duration::ZERO
    }
}

/// A closure is an observer that sees every generation and cannot fail.
impl<F: FnMut(&RunView<'_>) -> ControlFlow<()>> Observer for F {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        Ok(self(view))
    }
}

/// Stops a run whose initial population failed to the last design: then the problem
/// itself is broken (a wrong configuration, an FMU that cannot run), and every later
/// generation would fail alike, at the same cost. [`tripped`](Self::tripped) tells the
/// front end, which reports it as an error.
#[derive(Debug, Default)]
pub struct FailedStart {
    failed: Option<usize>,
}

impl FailedStart {
    /// How many evaluations the initial population had, all failed, if it stopped the
    /// run.
    pub fn tripped(&self) -> Option<usize> {
        self.failed
    }
}

impl Observer for FailedStart {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        let snapshot = view.snapshot;
        // Generation 0 with its evaluations: the initial population of a new run (a
        // resumed run shows its start generation without any).
        let start = snapshot.generation == 0 && !view.evaluated.is_empty();
        if start && snapshot.failed_evaluations == snapshot.evaluations {
            self.failed = Some(snapshot.evaluations);
            return Ok(ControlFlow::Break(()));
        }
        Ok(ControlFlow::Continue(()))
    }
}
