//! The optimisation thread behind the terminal UI. The run goes through the library's
//! one driver; the TUI is one of its observers ([`Publisher`]), beside the run
//! directory (so a TUI run has the same files, checkpoints and `--resume` as a
//! headless one). The publisher offers each generation's view with `try_send` (a full
//! channel loses a snapshot, the optimiser never waits for the UI) and between
//! generations obeys the UI's actions.
//!
//! Pausing blocks this thread on the action channel: that is what the user asked for,
//! and the time paused is not counted as run time. A quit stops the run like Ctrl-C
//! does: the results and a checkpoint are written. When the run ends the thread stays
//! to answer exports and time-response requests until the UI quits. A panic in the run
//! becomes an [`UiEvent::Error`] for the UI instead of a silent hang-up.

use std::any::Any;
use std::ops::ControlFlow;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, SyncSender, TrySendError};
use std::time::{Duration, Instant};

use mfde_tui::{Action, ResponseRequest, UiEvent};

use super::convert;
use mfde::optim::driver::{Driver, DriverError};
use mfde::optim::observer::{Finish, FrontMember, Observer, ObserverError, RunView};
use mfde::optim::population::Individual;
use mfde::optim::problem::Problem;

/// Snapshots the channel to the UI holds: the UI takes one a frame, so this many
/// generations may pass in one frame before any is lost.
pub const SNAPSHOT_CHANNEL_CAPACITY: usize = 256;

/// Writes what the user exports: the current population, as files; returns where.
pub trait Exporter {
    fn export(
        &mut self,
        problem: &dyn Problem,
        population: &[Individual],
        generation: usize,
    ) -> Result<PathBuf, String>;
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
    #[error("the optimisation failed: {0}")]
    Run(#[from] DriverError),
    #[error("the optimisation worker panicked: {0}; this is a bug, please report it")]
    Panic(String),
}

/// Runs the driver with the TUI's publisher after `observers` (the run directory, the
/// event stream), then serves the UI until it quits. Any failure, a panic included, is
/// also sent to the UI as an error.
pub fn run(
    driver: &mut Driver<'_>,
    observers: &mut [&mut dyn Observer],
    results: &Path,
    exporter: &mut dyn Exporter,
    trade_off: TradeOff,
    channels: &Channels,
) -> Result<Finish, WorkerError> {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let mut publisher = Publisher::new(exporter, trade_off, channels);
        let finish = {
            let mut all: Vec<&mut dyn Observer> = Vec::with_capacity(observers.len() + 1);
            for observer in observers.iter_mut() {
                all.push(&mut **observer);
            }
            all.push(&mut publisher);
            driver.run(&mut all)?
        };
        if publisher.mode != Mode::Quitting {
            publisher.deliver_final_state(results);
            publisher.serve_until_quit(
                driver.runner().problem(),
                driver.runner().population(),
                driver.runner().generation(),
            );
        }
        Ok(finish)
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

/// The TUI as an observer of the run; see the module documentation.
pub struct Publisher<'a> {
    exporter: &'a mut dyn Exporter,
    trade_off: TradeOff,
    channels: &'a Channels,
    mode: Mode,
    paused_for: Duration,
    dropped_snapshots: u64,
    /// The newest snapshot the UI has not received (the channel was full).
    undelivered: Option<UiEvent>,
}

impl Observer for Publisher<'_> {
    fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
        self.publish(view);
        let last = view.snapshot.generation >= view.config.generations;
        if last || self.wait_for_permission(view) {
            Ok(ControlFlow::Continue(()))
        } else {
            Ok(ControlFlow::Break(()))
        }
    }

    fn waited(&self) -> Duration {
        self.paused_for
    }
}

impl<'a> Publisher<'a> {
    fn new(exporter: &'a mut dyn Exporter, trade_off: TradeOff, channels: &'a Channels) -> Self {
        Publisher {
            exporter,
            trade_off,
            channels,
            mode: Mode::Running,
            paused_for: Duration::ZERO,
            dropped_snapshots: 0,
            undelivered: None,
        }
    }

    /// Applies the waiting actions; while paused, blocks until a step, a resume or a
    /// quit. True if the next generation may be made.
    fn wait_for_permission(&mut self, view: &RunView<'_>) -> bool {
        while let Ok(action) = self.channels.actions.try_recv() {
            self.apply(
                action,
                view.problem,
                view.population,
                view.snapshot.generation,
            );
        }
        while self.mode == (Mode::Paused { steps: 0 }) {
            let paused = Instant::now();
            let action = self.channels.actions.recv();
            self.paused_for += paused.elapsed();
            match action {
                Ok(action) => self.apply(
                    action,
                    view.problem,
                    view.population,
                    view.snapshot.generation,
                ),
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

    fn apply(
        &mut self,
        action: Action,
        problem: &dyn Problem,
        population: &[Individual],
        generation: usize,
    ) {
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
            Action::Export => {
                let notice = match self.exporter.export(problem, population, generation) {
                    Ok(path) => format!("exported to {}", path.display()),
                    Err(error) => format!("export failed: {error}"),
                };
                self.notify(UiEvent::Notice(notice));
            }
            Action::RequestResponse(request) => {
                // The response thread ends only with the UI; a closed channel means the
                // UI is going away, so the request is moot.
                let _ = self.channels.responses.send(request);
            }
        }
    }

    /// Offers the generation's view to the UI without waiting.
    fn publish(&mut self, view: &RunView<'_>) {
        let trade_off = (self.trade_off)(&view.snapshot.first_front);
        let maximized = view.problem.maximized();
        let feasible: Vec<bool> = view.population.iter().map(|i| i.is_feasible()).collect();
        let event = UiEvent::Snapshot(Box::new(convert::snapshot(
            view.snapshot,
            trade_off,
            &maximized,
            &feasible,
        )));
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
    fn deliver_final_state(&mut self, results: &Path) {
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
    fn serve_until_quit(
        &mut self,
        problem: &dyn Problem,
        population: &[Individual],
        generation: usize,
    ) {
        while self.mode != Mode::Quitting {
            match self.channels.actions.recv() {
                Ok(action) => self.apply(action, problem, population, generation),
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
    use mfde::optim::driver::DriverSettings;
    use mfde::optim::problems::Benchmark;
    use mfde::optim::run::{RunConfig, Runner};
    use std::sync::mpsc::{channel, sync_channel};

    /// Records what the driver showed it, as the run directory would see it.
    #[derive(Default)]
    struct Memory {
        generations: Vec<usize>,
        finished: Option<Finish>,
        fail_finish: bool,
        on_finish: Option<Sender<()>>,
    }

    impl Observer for Memory {
        fn observe(&mut self, view: &RunView<'_>) -> Result<ControlFlow<()>, ObserverError> {
            self.generations.push(view.snapshot.generation);
            Ok(ControlFlow::Continue(()))
        }
        fn finish(&mut self, _: &RunView<'_>, finish: &Finish) -> Result<(), ObserverError> {
            if self.fail_finish {
                return Err("disk full".into());
            }
            self.finished = Some(*finish);
            if let Some(signal) = &self.on_finish {
                signal.send(()).expect("the test waits for the signal");
            }
            Ok(())
        }
    }

    #[derive(Default)]
    struct Exports(Vec<usize>);
    impl Exporter for Exports {
        fn export(
            &mut self,
            _: &dyn Problem,
            _: &[Individual],
            generation: usize,
        ) -> Result<PathBuf, String> {
            self.0.push(generation);
            Ok(PathBuf::from(format!("export-{generation}")))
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

    /// The worker on ZDT1, population 8, for `generations` generations.
    fn run_zdt1(
        generations: usize,
        observers: &mut [&mut dyn Observer],
        exporter: &mut dyn Exporter,
        trade_off: TradeOff,
        channels: &Channels,
    ) -> Result<Finish, WorkerError> {
        let zdt1 = Benchmark::by_name("zdt1").expect("zdt1");
        let config = RunConfig {
            population_size: 8,
            generations,
            ..RunConfig::default()
        };
        let runner = Runner::new(&zdt1, config).expect("valid");
        let mut driver = Driver::new(runner, DriverSettings::default());
        run(
            &mut driver,
            observers,
            results(),
            exporter,
            trade_off,
            channels,
        )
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

    fn results() -> &'static Path {
        Path::new("results")
    }

    #[test]
    fn a_full_run_sends_every_generation_writes_results_then_waits_for_quit() {
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let (mut memory, mut exports) = (Memory::default(), Exports::default());
        h.actions.send(Action::Export).expect("queued");
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                let channels = channels;
                run_zdt1(5, &mut [&mut memory], &mut exports, no_trade_off, &channels)
            });
            let mut seen = Vec::new();
            loop {
                match h.events.recv().expect("the worker reports the end") {
                    UiEvent::Snapshot(s) => seen.push(s.generation),
                    UiEvent::Notice(n) if n.contains("results written") => {
                        assert!(n.ends_with("results"), "{n}")
                    }
                    UiEvent::Finished => break,
                    _ => {}
                }
            }
            assert_eq!(seen, vec![0, 1, 2, 3, 4, 5]);
            h.actions.send(Action::Quit).expect("worker listening");
            worker.join().expect("no panic").expect("results");
        });
        assert_eq!(memory.generations, vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(
            exports.0,
            [0],
            "the export queued before the run saw generation 0"
        );
        let finish = memory.finished.expect("results written");
        assert_eq!(finish.ending.name(), "finished");
        assert_eq!(finish.ending.generation(), 5);
        assert_eq!(
            finish.session_evaluations,
            5 * 8,
            "five generations of eight"
        );
    }

    #[test]
    fn pause_blocks_step_one_makes_one_generation_and_quit_writes_a_stopped_run() {
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let (mut memory, mut exports) = (Memory::default(), Exports::default());
        // Queued before the first generation: pause, two single steps, then quit.
        for action in [Action::Pause, Action::StepOne, Action::StepOne] {
            h.actions.send(action).expect("queued");
        }
        let started = Instant::now();
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                let channels = channels;
                run_zdt1(
                    50,
                    &mut [&mut memory],
                    &mut exports,
                    no_trade_off,
                    &channels,
                )
            });
            let mut seen = Vec::new();
            while seen.len() < 3 {
                seen.extend(generations(&h.events));
                std::thread::yield_now();
            }
            std::thread::sleep(Duration::from_millis(30));
            h.actions.send(Action::Quit).expect("worker listening");
            let finish = worker.join().expect("no panic").expect("results");
            // The worker sat paused through the 30 ms sleep; that is not run time.
            let wall = started.elapsed();
            assert!(
                wall.saturating_sub(finish.run_time) >= Duration::from_millis(20),
                "run time {:?} of a {wall:?} session counts the pause",
                finish.run_time
            );
            seen.extend(generations(&h.events));
            assert_eq!(seen, vec![0, 1, 2], "paused after the two steps");
        });
        let finish = memory.finished.expect("results written on quit");
        assert_eq!(finish.ending.generation(), 2);
        assert_eq!(finish.ending.name(), "interrupted");
    }

    #[test]
    fn a_full_channel_drops_snapshots_but_the_ui_gets_the_final_one() {
        let (h, channels) = harness(2);
        let (finished_tx, finished) = channel();
        let mut memory = Memory {
            on_finish: Some(finished_tx),
            ..Memory::default()
        };
        let mut exports = Exports::default();
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                let channels = channels;
                run_zdt1(
                    10,
                    &mut [&mut memory],
                    &mut exports,
                    no_trade_off,
                    &channels,
                )
            });
            // Not reading until the results are written: generations 0 and 1 fill the
            // channel and the other nine are dropped, but the last is delivered.
            finished.recv().expect("the run finishes");
            let mut seen = Vec::new();
            loop {
                match h.events.recv().expect("the worker reports the end") {
                    UiEvent::Snapshot(s) => seen.push(s.generation),
                    UiEvent::Finished => break,
                    _ => {}
                }
            }
            assert_eq!(seen, [0, 1, 10], "the final front reaches the UI");
            h.actions.send(Action::Quit).expect("worker listening");
            worker.join().expect("no panic").expect("results");
        });
    }

    #[test]
    fn response_requests_go_to_the_response_thread() {
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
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
        run_zdt1(3, &mut [], &mut Exports::default(), no_trade_off, &channels).expect("results");
        assert_eq!(h.responses.try_recv().ok(), Some(request));
    }

    #[test]
    fn a_failure_to_write_results_is_sent_to_the_ui() {
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        let mut memory = Memory {
            fail_finish: true,
            ..Memory::default()
        };
        let error = run_zdt1(
            2,
            &mut [&mut memory],
            &mut Exports::default(),
            no_trade_off,
            &channels,
        )
        .expect_err("finish fails");
        assert!(matches!(error, WorkerError::Run(_)));
        let reported = h
            .events
            .try_iter()
            .any(|e| matches!(e, UiEvent::Error(m) if m.contains("disk full")));
        assert!(reported);
    }

    #[test]
    fn a_panic_in_the_run_becomes_an_error_event() {
        let (h, channels) = harness(SNAPSHOT_CHANNEL_CAPACITY);
        fn exploding(_: &[FrontMember]) -> Option<usize> {
            panic!("trade-off exploded")
        }
        let error = run_zdt1(2, &mut [], &mut Exports::default(), exploding, &channels)
            .expect_err("the panic is caught");
        assert!(matches!(error, WorkerError::Panic(ref m) if m.contains("trade-off exploded")));
        let reported = h
            .events
            .try_iter()
            .any(|e| matches!(e, UiEvent::Error(m) if m.contains("panicked")));
        assert!(reported);
    }
}
