//! Owns the real terminal: raw mode and the alternate screen on entry, restored on every
//! way out (return, error, panic), and the loop that merges keys and worker events.

use crate::app::{Action, App, UiEvent};
use crate::ui;
use crossterm::{
    event::{self, Event},
    execute,
    terminal::{EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode},
};
use ratatui::{
    Terminal,
    backend::{Backend, CrosstermBackend},
};
use std::io::{self, Stdout};
use std::sync::mpsc::{Receiver, Sender, TryRecvError};
use std::sync::{Mutex, MutexGuard, Once};
use std::thread::{self, ThreadId};
use std::time::{Duration, Instant};

/// At most 30 frames a second: snapshots can arrive far faster than anyone can read them.
const FRAME_INTERVAL: Duration = Duration::from_millis(33);
/// Events handled before the next key poll, so a flooding worker cannot starve the keys.
const MAX_EVENTS_PER_POLL: usize = 1024;

/// The thread that put the terminal in raw mode on the alternate screen, if any. Only a
/// panic on that thread restores it: a panicking worker must not pull the screen from
/// under a UI that keeps running (the UI shows the worker's hang-up instead).
static UI_THREAD: Mutex<Option<ThreadId>> = Mutex::new(None);
static PANIC_HOOK: Once = Once::new();

/// Runs the UI until the user quits (`q` or Ctrl-C), sending the user's requests on
/// `actions`. The UI stays open after [`UiEvent::Finished`] or an error, so the result
/// can be studied; it also stays open if the worker hangs up, showing that as an error.
/// A closed `actions` channel is ignored: the UI remains usable for reading.
pub fn run_terminal(
    app: App,
    events: Receiver<UiEvent>,
    actions: Sender<Action>,
) -> io::Result<()> {
    install_panic_hook();
    let mut terminal = take_terminal()?;
    let result = event_loop(&mut terminal, app, &events, &actions, |timeout| {
        event::poll(timeout)?.then(event::read).transpose()
    });
    let restored = restore_terminal();
    result.and(restored)
}

/// The UI loop on any backend; `next_input` waits up to its timeout for a terminal event.
fn event_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    mut app: App,
    events: &Receiver<UiEvent>,
    actions: &Sender<Action>,
    mut next_input: impl FnMut(Duration) -> io::Result<Option<Event>>,
) -> io::Result<()> {
    let send = |action: Option<Action>| {
        if let Some(action) = action {
            // The worker may have ended; the UI stays for reading, so a send error is fine.
            let _ = actions.send(action);
        }
    };
    let size = terminal.size()?;
    send(app.resize(size.width, size.height));
    let mut worker_connected = true;
    let mut dirty = true;
    let mut last_frame: Option<Instant> = None;
    loop {
        dirty |= drain_events(&mut app, events, &mut worker_connected, &send);
        let since_frame = last_frame.map_or(FRAME_INTERVAL, |t| t.elapsed());
        if dirty && since_frame >= FRAME_INTERVAL {
            terminal.draw(|frame| ui::draw(frame, &app))?;
            last_frame = Some(Instant::now());
            dirty = false;
        }
        // Idle: check the channel once a frame. Throttled: wake when the frame is due.
        let timeout = match (dirty, last_frame) {
            (true, Some(t)) => FRAME_INTERVAL.saturating_sub(t.elapsed()),
            _ => FRAME_INTERVAL,
        }
        .max(Duration::from_millis(1));
        let Some(input) = next_input(timeout)? else {
            continue;
        };
        dirty = true;
        match input {
            Event::Key(key) => match app.handle_key(key) {
                Some(Action::Quit) => {
                    send(Some(Action::Quit));
                    return Ok(());
                }
                action => send(action),
            },
            Event::Resize(width, height) => send(app.resize(width, height)),
            _ => {}
        }
    }
}

/// Applies the worker's pending events (at most [`MAX_EVENTS_PER_POLL`]); true if any
/// changed the state.
fn drain_events(
    app: &mut App,
    events: &Receiver<UiEvent>,
    worker_connected: &mut bool,
    send: &impl Fn(Option<Action>),
) -> bool {
    let mut changed = false;
    for _ in 0..MAX_EVENTS_PER_POLL {
        if !*worker_connected {
            break;
        }
        match events.try_recv() {
            Ok(event) => send(app.apply(event)),
            Err(TryRecvError::Empty) => break,
            Err(TryRecvError::Disconnected) => {
                app.worker_disconnected();
                *worker_connected = false;
            }
        }
        changed = true;
    }
    changed
}

fn take_terminal() -> io::Result<Terminal<CrosstermBackend<Stdout>>> {
    enable_raw_mode()?;
    *ui_thread() = Some(thread::current().id());
    if let Err(error) = execute!(io::stdout(), EnterAlternateScreen) {
        let _ = restore_terminal();
        return Err(error);
    }
    Terminal::new(CrosstermBackend::new(io::stdout())).inspect_err(|_| {
        let _ = restore_terminal();
    })
}

/// Leaves the alternate screen and raw mode, once, whoever calls first.
fn restore_terminal() -> io::Result<()> {
    if ui_thread().take().is_none() {
        return Ok(());
    }
    let left = execute!(io::stdout(), LeaveAlternateScreen, crossterm::cursor::Show);
    disable_raw_mode().and(left)
}

/// Restores the terminal before the previous hook prints the panic, so the message is
/// readable and the shell is usable afterwards.
fn install_panic_hook() {
    PANIC_HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let on_ui_thread = *ui_thread() == Some(thread::current().id());
            if on_ui_thread {
                let _ = restore_terminal();
            }
            previous(info);
        }));
    });
}

/// The lock survives a panic while held: the state it guards is a plain id.
fn ui_thread() -> MutexGuard<'static, Option<ThreadId>> {
    UI_THREAD
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo;
    use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
    use ratatui::backend::TestBackend;
    use std::collections::VecDeque;
    use std::sync::mpsc;

    fn key(c: char) -> Option<Event> {
        Some(Event::Key(KeyEvent::new(
            KeyCode::Char(c),
            KeyModifiers::NONE,
        )))
    }

    /// Runs the loop on a 100x30 test terminal with scripted input (`None` = a timeout);
    /// returns the actions sent and the last screen.
    fn run(events: Receiver<UiEvent>, script: Vec<Option<Event>>) -> (Vec<Action>, String) {
        let mut terminal = Terminal::new(TestBackend::new(100, 30)).expect("test backend");
        let (actions_tx, actions_rx) = mpsc::channel();
        let mut script = VecDeque::from(script);
        // A scripted timeout waits like a real poll, so throttled frames get drawn.
        let input = |timeout| {
            let next = script.pop_front().expect("the script ends with q");
            if next.is_none() {
                std::thread::sleep(timeout);
            }
            Ok(next)
        };
        event_loop(
            &mut terminal,
            App::new(demo::problem()),
            &events,
            &actions_tx,
            input,
        )
        .expect("loop");
        (
            actions_rx.try_iter().collect(),
            terminal.backend().to_string(),
        )
    }

    #[test]
    fn the_loop_shows_the_latest_snapshot_forwards_actions_and_quits_on_q() {
        let (events_tx, events_rx) = mpsc::channel();
        for generation in 0..=10 {
            events_tx
                .send(UiEvent::Snapshot(Box::new(demo::snapshot(generation))))
                .expect("send");
        }
        let (actions, screen) = run(
            events_rx,
            vec![None, key(' '), key('4'), None, None, key('q')],
        );
        assert_eq!(actions.first(), Some(&Action::Pause));
        assert!(matches!(actions.get(1), Some(Action::RequestResponse(r)) if r.generation == 10));
        assert_eq!(actions.last(), Some(&Action::Quit));
        assert_eq!(actions.len(), 3, "{actions:?}");
        assert!(screen.contains("gen 10/240"), "{screen}");
        assert!(screen.contains("paused"), "{screen}");
    }

    #[test]
    fn the_loop_stays_open_after_the_worker_hangs_up_and_says_so() {
        let (events_tx, events_rx) = mpsc::channel();
        events_tx
            .send(UiEvent::Snapshot(Box::new(demo::snapshot(3))))
            .expect("send");
        drop(events_tx);
        let (actions, screen) = run(events_rx, vec![None, None, key('x'), key('q')]);
        assert_eq!(actions, vec![Action::Quit]);
        assert!(
            screen.contains("error: the optimisation worker stopped"),
            "{screen}"
        );
    }

    #[test]
    fn the_loop_follows_a_resize_below_the_minimum() {
        let (_events_tx, events_rx) = mpsc::channel();
        let script = vec![Some(Event::Resize(70, 20)), None, None, key('q')];
        let (actions, screen) = run(events_rx, script);
        assert_eq!(actions, vec![Action::Quit]);
        assert!(
            screen.contains("terminal too small: 80x24 needed"),
            "{screen}"
        );
    }

    #[test]
    fn only_a_panic_on_the_ui_thread_restores_the_terminal() {
        install_panic_hook();
        let (start_tx, start_rx) = mpsc::channel::<()>();
        let ui = thread::spawn(move || {
            *ui_thread() = Some(thread::current().id());
            start_rx.recv().expect("go");
            panic!("a UI bug (expected by this test)");
        });
        while ui_thread().is_none() {
            thread::yield_now();
        }
        let worker = thread::spawn(|| panic!("a worker bug (expected by this test)"));
        assert!(worker.join().is_err());
        assert!(
            ui_thread().is_some(),
            "a worker panic must leave the UI's terminal alone"
        );
        start_tx.send(()).expect("go");
        assert!(ui.join().is_err());
        assert!(
            ui_thread().is_none(),
            "the UI thread's panic restored the terminal"
        );
    }
}
