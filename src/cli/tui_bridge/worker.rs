//! The optimisation thread behind the terminal UI: makes one generation at a time, sends
//! each generation's view with `try_send` (a full channel loses a snapshot, the
//! optimiser never waits for the UI), and between generations obeys the UI's actions.
//!
//! Pausing blocks this thread on the action channel: that is what the user asked for.
//! When the run ends the results are written at once and the thread stays to answer
//! exports and time-response requests until the UI quits. A panic in the run becomes an
//! [`UiEvent::Error`] for the UI instead of a silent hang-up.

use std::any::Any;
use std::fmt::Display;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, Sender, SyncSender, TrySendError};
use std::time::{Duration, Instant};

use mfde_tui::{Action, ResponseRequest, UiEvent};

use super::convert;
use mfde::optim::observer::{FrontMember, GenerationSnapshot};
use mfde::optim::problem::Problem;
use mfde::optim::run::{RunConfig, RunError, Runner};

/// Snapshots the channel to the UI holds: the UI takes one a frame, so this many
/// generations may pass in one frame before any is lost.
pub const SNAPSHOT_CHANNEL_CAPACITY: usize = 256;

/// How the run went, as the result files record it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunTiming {
    /// Wall time from the evaluated initial population to the last generation
    /// (publishing included, pauses excluded), s: what batch mode reports as
    /// `wall_seconds`.
    pub optimisation_seconds: f64,
    /// Evaluations made in that time.
    pub timed_evaluations: usize,
    /// Snapshots the UI did not receive because its channel was full.
    pub dropped_snapshots: u64,
    /// True when every generation was made; false after a quit mid-run.
    pub finished: bool,
}

/// Where the run's files go: the same writers batch mode uses.
pub trait RunRecorder {
    type Error: Display;
    /// Sees every generation's state (e.g. for the history file).
    fn record(&mut self, runner: &Runner<'_>, snapshot: &GenerationSnapshot);
    /// Writes the current state as a snapshot on request; returns where it went.
    fn export(&mut self, runner: &Runner<'_>) -> Result<PathBuf, Self::Error>;
    /// Writes the run's results; returns the directory they went to.
    fn finish(&mut self, runner: &Runner<'_>, timing: &RunTiming) -> Result<PathBuf, Self::Error>;
}

/// Picks the trade-off point of a first front (an index into it).
pub type TradeOff = fn(&[FrontMember]) -> Option<usize>;

/// The channels between the worker, the UI and the response thread.
pub struct Channels {
    pub actions: Receiver<Action>,
    pub events: SyncSender<UiEvent>,
    pub responses: Sender<ResponseRequest>,
}

/// Why the worker stopped without results.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    #[error("the optimisation cannot start: {0}")]
    Start(#[from] RunError),
    #[error("cannot write the results: {0}")]
    Results(String),
    #[error("the optimisation worker panicked: {0}; this is a bug, please report it")]
    Panic(String),
}

/// Runs the optimisation and serves the UI until it quits; returns the results
/// directory. Any failure, a panic included, is also sent to the UI as an error.
pub fn run<R: RunRecorder>(
    problem: &dyn Problem,
    config: RunConfig,
    recorder: &mut R,
    trade_off: TradeOff,
    channels: Channels,
) -> Result<PathBuf, WorkerError> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        Worker::new(recorder, trade_off, &channels).run(problem, config)
    }))
    .unwrap_or_else(|panic| Err(WorkerError::Panic(panic_message(panic.as_ref()))));
    if let Err(error) = &result {
        // The UI may have quit already; then nobody needs to hear it.
        let _ = channels.events.send(UiEvent::Error(error.to_string()));
    }
    result
}

fn panic_message(panic: &(dyn Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_owned())
}

/// What the user wants the optimisation to do next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Running,
    /// Paused, with this many single generations still to make.
    Paused {
        steps: usize,
    },
    Quitting,
}

struct Worker<'a, R: RunRecorder> {
    recorder: &'a mut R,
    trade_off: TradeOff,
    channels: &'a Channels,
    mode: Mode,
    paused_for: Duration,
    dropped_snapshots: u64,
    /// The newest snapshot the UI has not received (the channel was full).
    undelivered: Option<UiEvent>,
}

impl<'a, R: RunRecorder> Worker<'a, R> {
    fn new(recorder: &'a mut R, trade_off: TradeOff, channels: &'a Channels) -> Self {
        Worker {
            recorder,
            trade_off,
            channels,
            mode: Mode::Running,
            paused_for: Duration::ZERO,
            dropped_snapshots: 0,
            undelivered: None,
        }
    }

    fn run(mut self, problem: &dyn Problem, config: RunConfig) -> Result<PathBuf, WorkerError> {
        let mut runner = Runner::new(problem, config)?;
        let started = Instant::now();
        let initial_evaluations = runner.snapshot().evaluations;
        self.publish(&runner);
        while !runner.is_finished() && self.wait_for_permission(&runner) {
            runner.step();
            self.publish(&runner);
        }
        let timing = RunTiming {
            optimisation_seconds: started
                .elapsed()
                .saturating_sub(self.paused_for)
                .as_secs_f64(),
            timed_evaluations: runner.snapshot().evaluations - initial_evaluations,
            dropped_snapshots: self.dropped_snapshots,
            finished: runner.is_finished(),
        };
        let results = self
            .recorder
            .finish(&runner, &timing)
            .map_err(|e| WorkerError::Results(e.to_string()))?;
        if self.mode != Mode::Quitting {
            self.deliver_final_state(&results);
            self.serve_until_quit(&runner);
        }
        Ok(results)
    }

    /// Applies the waiting actions; while paused, blocks until a step, a resume or a
    /// quit. True if the next generation may be made.
    fn wait_for_permission(&mut self, runner: &Runner<'_>) -> bool {
        while let Ok(action) = self.channels.actions.try_recv() {
            self.apply(action, runner);
        }
        while self.mode == (Mode::Paused { steps: 0 }) {
            let paused = Instant::now();
            let action = self.channels.actions.recv();
            self.paused_for += paused.elapsed();
            match action {
                Ok(action) => self.apply(action, runner),
                Err(_) => self.mode = Mode::Quitting,
            }
        }
        match self.mode {
            Mode::Running => true,
            Mode::Paused { steps } => {
                self.mode = Mode::Paused { steps: steps - 1 };
                true
            }
            Mode::Quitting => false,
        }
    }

    fn apply(&mut self, action: Action, runner: &Runner<'_>) {
        match action {
            Action::Pause => {
                if self.mode == Mode::Running {
                    self.mode = Mode::Paused { steps: 0 };
                }
            }
            Action::Resume => {
                if matches!(self.mode, Mode::Paused { .. }) {
                    self.mode = Mode::Running;
                }
            }
            Action::StepOne => {
                if let Mode::Paused { steps } = self.mode {
                    self.mode = Mode::Paused { steps: steps + 1 };
                }
            }
            Action::Quit => self.mode = Mode::Quitting,
            Action::Export => self.export(runner),
            Action::RequestResponse(request) => {
                // The response thread ends only with the UI; a closed channel means the
                // UI is going away, so the request is moot.
                let _ = self.channels.responses.send(request);
            }
        }
    }

    fn export(&mut self, runner: &Runner<'_>) {
        let notice = match self.recorder.export(runner) {
            Ok(path) => format!("exported to {}", path.display()),
            Err(error) => format!("export failed: {error}"),
        };
        self.notify(UiEvent::Notice(notice));
    }

    /// Records the generation and offers its view to the UI without waiting.
    fn publish(&mut self, runner: &Runner<'_>) {
        let snapshot = runner.snapshot();
        self.recorder.record(runner, &snapshot);
        let trade_off = (self.trade_off)(&snapshot.first_front);
        let event = UiEvent::Snapshot(Box::new(convert::snapshot(&snapshot, trade_off)));
        match self.channels.events.try_send(event) {
            Ok(()) => self.undelivered = None,
            Err(TrySendError::Full(event)) => {
                self.dropped_snapshots += 1;
                self.undelivered = Some(event);
            }
            Err(TrySendError::Disconnected(_)) => self.mode = Mode::Quitting,
        }
    }

    /// After the run the UI must see the final front, even if its snapshot was dropped.
    fn deliver_final_state(&mut self, results: &std::path::Path) {
        if let Some(event) = self.undelivered.take() {
            self.notify(event);
        }
        self.notify(UiEvent::Notice(format!(
            "results written to {}",
            results.display()
        )));
        self.notify(UiEvent::Finished);
    }

    /// Answers exports and response requests until the UI quits or hangs up.
    fn serve_until_quit(&mut self, runner: &Runner<'_>) {
        while self.mode != Mode::Quitting {
            match self.channels.actions.recv() {
                Ok(action) => self.apply(action, runner),
                Err(_) => self.mode = Mode::Quitting,
            }
        }
    }

    /// Sends an event that must arrive; waits for room (the optimisation is not running).
    fn notify(&mut self, event: UiEvent) {
        if self.channels.events.send(event).is_err() {
            self.mode = Mode::Quitting;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mfde::optim::problems::Benchmark;
    use std::sync::mpsc::{channel, sync_channel};

    /// Records what the worker asked for, without files.
    #[derive(Default)]
    struct MemoryRecorder {
        generations: Vec<usize>,
        exports: usize,
        finished: Option<(usize, RunTiming)>,
        fail_finish: bool,
        on_finish: Option<Sender<()>>,
    }

    impl RunRecorder for MemoryRecorder {
        type Error = String;
        fn record(&mut self, _runner: &Runner<'_>, snapshot: &GenerationSnapshot) {
            self.generations.push(snapshot.generation);
        }
        fn export(&mut self, runner: &Runner<'_>) -> Result<PathBuf, String> {
            self.exports += 1;
            Ok(PathBuf::from(format!("export-{}", runner.generation())))
        }
        fn finish(&mut self, runner: &Runner<'_>, timing: &RunTiming) -> Result<PathBuf, String> {
            if self.fail_finish {
                return Err("disk full".to_owned());
            }
            self.finished = Some((runner.generation(), *timing));
            if let Some(signal) = &self.on_finish {
                signal.send(()).expect("the test waits for the signal");
            }
            Ok(PathBuf::from("results"))
        }
    }

    struct Harness {
        actions: Sender<Action>,
        events: Receiver<UiEvent>,
        responses: Receiver<ResponseRequest>,
    }

    fn harness(capacity: usize) -> (Harness, Channels) {
        let (actions, actions_rx) = channel();
        let (events_tx, events) = sync_channel(capacity);
        let (responses_tx, responses) = channel();
        let channels = Channels {
            actions: actions_rx,
            events: events_tx,
            responses: responses_tx,
        };
        (
            Harness {
                actions,
                events,
                responses,
            },
            channels,
        )
    }

    fn config(generations: usize) -> RunConfig {
        RunConfig {
            population_size: 8,
            generations,
            ..RunConfig::default()
        }
    }

    fn no_trade_off(_: &[FrontMember]) -> Option<usize> {
        None
    }

    fn generations(events: &Receiver<UiEvent>) -> Vec<usize> {
        events
            .try_iter()
            .filter_map(|e| match e {
                UiEvent::Snapshot(s) => Some(s.generation),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_full_run_sends_every_generation_writes_results_then_waits_for_quit() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder::default();
        h.actions.send(Action::Export).expect("queued");
        std::thread::scope(|scope| {
            let worker = {
                let recorder = &mut recorder;
                scope.spawn(|| run(&zdt1, config(5), recorder, no_trade_off, channels))
            };
            let mut seen = Vec::new();
            loop {
                match h.events.recv().expect("the worker reports the end") {
                    UiEvent::Snapshot(s) => seen.push(s.generation),
                    UiEvent::Finished => break,
                    _ => {}
                }
            }
            assert_eq!(seen, vec![0, 1, 2, 3, 4, 5]);
            h.actions.send(Action::Quit).expect("worker listening");
            let results = worker.join().expect("no panic").expect("results");
            assert_eq!(results, PathBuf::from("results"));
        });
        assert_eq!(recorder.generations, vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(recorder.exports, 1);
        let (generation, timing) = recorder.finished.expect("results written");
        assert_eq!(generation, 5);
        assert!(timing.finished);
        assert_eq!(timing.dropped_snapshots, 0);
        assert_eq!(timing.timed_evaluations, 5 * 8, "five generations of eight");
    }

    #[test]
    fn pause_blocks_step_one_makes_one_generation_and_quit_writes_a_stopped_run() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder::default();
        // Queued before the first generation: pause, two single steps, then quit.
        for action in [Action::Pause, Action::StepOne, Action::StepOne] {
            h.actions.send(action).expect("queued");
        }
        std::thread::scope(|scope| {
            let worker = {
                let recorder = &mut recorder;
                scope.spawn(|| run(&zdt1, config(50), recorder, no_trade_off, channels))
            };
            let mut seen = Vec::new();
            while seen.len() < 3 {
                seen.extend(generations(&h.events));
                std::thread::yield_now();
            }
            h.actions.send(Action::Quit).expect("worker listening");
            worker.join().expect("no panic").expect("results");
            seen.extend(generations(&h.events));
            assert_eq!(seen, vec![0, 1, 2], "paused after the two steps");
        });
        let (generation, timing) = recorder.finished.expect("results written on quit");
        assert_eq!(generation, 2);
        assert!(!timing.finished);
    }

    #[test]
    fn a_full_channel_drops_snapshots_but_the_ui_gets_the_final_one() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(2);
        let (finished_tx, finished) = channel();
        let mut recorder = MemoryRecorder {
            on_finish: Some(finished_tx),
            ..MemoryRecorder::default()
        };
        std::thread::scope(|scope| {
            let worker = {
                let recorder = &mut recorder;
                scope.spawn(|| run(&zdt1, config(10), recorder, no_trade_off, channels))
            };
            // Not reading until the results are written: generations 0 and 1 fill the
            // channel and the other nine are dropped.
            finished.recv().expect("the run finishes");
            let mut last = None;
            loop {
                match h.events.recv().expect("the worker reports the end") {
                    UiEvent::Snapshot(s) => last = Some(s.generation),
                    UiEvent::Finished => break,
                    _ => {}
                }
            }
            assert_eq!(last, Some(10), "the final front reaches the UI");
            h.actions.send(Action::Quit).expect("worker listening");
            worker.join().expect("no panic").expect("results");
        });
        let (_, timing) = recorder.finished.expect("results");
        assert_eq!(timing.dropped_snapshots, 9);
    }

    #[test]
    fn response_requests_go_to_the_response_thread() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder::default();
        let request = ResponseRequest {
            generation: 0,
            front_index: 0,
            variables: vec![0.5; 30],
            road: mfde_tui::Road::DoubleBump,
        };
        h.actions
            .send(Action::RequestResponse(request.clone()))
            .expect("queued");
        h.actions.send(Action::Quit).expect("queued");
        run(&zdt1, config(3), &mut recorder, no_trade_off, channels).expect("results");
        assert_eq!(h.responses.try_recv().ok(), Some(request));
    }

    #[test]
    fn a_failure_to_write_results_is_sent_to_the_ui() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder {
            fail_finish: true,
            ..MemoryRecorder::default()
        };
        let error =
            run(&zdt1, config(2), &mut recorder, no_trade_off, channels).expect_err("finish fails");
        assert!(matches!(error, WorkerError::Results(_)));
        let reported = h
            .events
            .try_iter()
            .any(|e| matches!(e, UiEvent::Error(m) if m.contains("disk full")));
        assert!(reported);
    }

    #[test]
    fn a_panic_in_the_run_becomes_an_error_event() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder::default();
        fn exploding(_: &[FrontMember]) -> Option<usize> {
            panic!("trade-off exploded")
        }
        let error = run(&zdt1, config(2), &mut recorder, exploding, channels)
            .expect_err("the panic is caught");
        assert!(matches!(error, WorkerError::Panic(ref m) if m.contains("trade-off exploded")));
        let reported = h
            .events
            .try_iter()
            .any(|e| matches!(e, UiEvent::Error(m) if m.contains("panicked")));
        assert!(reported);
    }

    #[test]
    fn an_impossible_configuration_is_reported() {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let (_ui, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut recorder = MemoryRecorder::default();
        let config = RunConfig {
            population_size: 2,
            ..config(2)
        };
        let error = run(&zdt1, config, &mut recorder, no_trade_off, channels)
            .expect_err("population too small");
        assert!(matches!(
            error,
            WorkerError::Start(RunError::PopulationTooSmall(2))
        ));
    }
}
