//! The terminal UI on synthetic data, with a stand-in worker that speaks the same
//! protocol as the optimiser: it sends a snapshot per generation, obeys pause, step and
//! quit, and answers response requests. `cargo run -p mfde-tui --example demo`

use mfde_tui::{Action, App, UiEvent, demo, run_terminal};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread;
use std::time::Duration;

const GENERATION_TIME: Duration = Duration::from_millis(60);
const LAST_GENERATION: usize = 240;

fn main() -> std::io::Result<()> {
    let (events_tx, events_rx) = mpsc::channel();
    let (actions_tx, actions_rx) = mpsc::channel();
    let worker = thread::spawn(move || stand_in_worker(&events_tx, &actions_rx));
    let app = App::new(demo::problem()).with_decider(demo::decider());
    run_terminal(app, events_rx, actions_tx)?;
    // The worker ends when it sees Quit, or when the actions channel closes.
    let _ = worker.join();
    Ok(())
}

fn stand_in_worker(events: &Sender<UiEvent>, actions: &Receiver<Action>) {
    let mut generation = 0;
    let mut paused = false;
    let mut steps: usize = 0;
    loop {
        if generation <= LAST_GENERATION && (!paused || steps > 0) {
            steps = steps.saturating_sub(1);
            if events
                .send(UiEvent::Snapshot(Box::new(demo::snapshot(generation))))
                .is_err()
            {
                return;
            }
            if generation == LAST_GENERATION {
                let _ = events.send(UiEvent::Finished);
            }
            generation += 1;
        }
        match actions.recv_timeout(GENERATION_TIME) {
            Ok(Action::Pause) => paused = true,
            Ok(Action::Resume) => paused = false,
            Ok(Action::StepOne) => steps += 1,
            Ok(Action::Export) => {
                let _ = events.send(UiEvent::Notice("the demo has nothing to export".into()));
            }
            Ok(Action::RequestResponse(request)) => {
                let response = demo::response(&request.variables, request.road);
                let _ = events.send(UiEvent::Response(response));
            }
            Ok(Action::Quit) | Err(RecvTimeoutError::Disconnected) => return,
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}
