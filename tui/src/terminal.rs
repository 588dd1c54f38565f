//! Owns the real terminal: raw mode and the alternate screen on entry, restored on every
//! way out (return, error, panic), and the loop that merges keys and worker events.

use crate::app::{Action, App, UiEvent};
use crate::model::ProblemInfo;
use crate::ui;
use crossterm::{
    event::{self, Event},
    execute,
    terminal::{EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode},
};
use ratatui::{Terminal, backend::CrosstermBackend};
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
    problem: ProblemInfo,
    events: Receiver<UiEvent>,
    actions: Sender<Action>,
) -> io::Result<()> {
    install_panic_hook();
    let mut terminal = take_terminal()?;
    let result = event_loop(&mut terminal, App::new(problem), &events, &actions);
    let restored = restore_terminal();
    result.and(restored)
}

fn event_loop(
    terminal: &mut Terminal<CrosstermBackend<Stdout>>,
    mut app: App,
    events: &Receiver<UiEvent>,
    actions: &Sender<Action>,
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
    let mut last_frame = Instant::now() - FRAME_INTERVAL;
    loop {
        for _ in 0..MAX_EVENTS_PER_POLL {
            if !worker_connected {
                break;
            }
            match events.try_recv() {
                Ok(event) => {
                    send(app.apply(event));
                    dirty = true;
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    app.worker_disconnected();
                    worker_connected = false;
                    dirty = true;
                }
            }
        }
        if dirty && last_frame.elapsed() >= FRAME_INTERVAL {
            terminal.draw(|frame| ui::draw(frame, &app))?;
            last_frame = Instant::now();
            dirty = false;
        }
        if event::poll(
            FRAME_INTERVAL
                .saturating_sub(last_frame.elapsed())
                .max(Duration::from_millis(5)),
        )? {
            match event::read()? {
                Event::Key(key) => {
                    let action = app.handle_key(key);
                    if action == Some(Action::Quit) {
                        send(action);
                        return Ok(());
                    }
                    send(action);
                }
                Event::Resize(width, height) => send(app.resize(width, height)),
                _ => {}
            }
            dirty = true;
        }
    }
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
