//! Observers see the run once per generation (argmin-style) and may ask it to stop.
//! Progress bars, the TUI and logs are observers; [`ChannelObserver`] hands snapshots to
//! another thread without ever blocking the optimizer.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::algorithms::ControlInfo;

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

/// Sees every generation; returning `ControlFlow::Break(())` stops the run after it.
pub trait Observer {
    /// Called once per generation, after survival.
    fn observe(&mut self, snapshot: &GenerationSnapshot) -> ControlFlow<()>;
}

impl<F: FnMut(&GenerationSnapshot) -> ControlFlow<()>> Observer for F {
    fn observe(&mut self, snapshot: &GenerationSnapshot) -> ControlFlow<()> {
        self(snapshot)
    }
}

/// Sends a clone of each snapshot into a bounded channel with `try_send`: a slow reader
/// loses snapshots, the optimizer never waits. Stops the run when the shared stop flag
/// is raised (Ctrl-C, TUI quit) or when the receiver is gone.
pub struct ChannelObserver {
    sender: SyncSender<GenerationSnapshot>,
    stop: Arc<AtomicBool>,
}

impl ChannelObserver {
    /// An observer and the receiving end of its channel holding up to `capacity`
    /// snapshots.
    pub fn new(capacity: usize) -> (ChannelObserver, Receiver<GenerationSnapshot>) {
        let (sender, receiver) = sync_channel(capacity);
        (
            ChannelObserver {
                sender,
                stop: Arc::new(AtomicBool::new(false)),
            },
            receiver,
        )
    }

    /// The flag that, once set to `true` from any thread, stops the run.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }
}

impl Observer for ChannelObserver {
    fn observe(&mut self, snapshot: &GenerationSnapshot) -> ControlFlow<()> {
        use std::sync::mpsc::TrySendError;
        if let Err(TrySendError::Disconnected(_)) = self.sender.try_send(snapshot.clone()) {
            return ControlFlow::Break(());
        }
        if self.stop.load(Ordering::Relaxed) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}
