//! Ctrl-C as a request to stop: the first SIGINT or SIGTERM (a batch scheduler's time
//! limit, mpirun passing on a kill)
//! raises a flag that the run loop reads between generations, so the current
//! generation finishes and the results and a checkpoint are written; a second one ends
//! the process at once with exit code 130 (128 + SIGINT, the shell convention).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit code of a run stopped by Ctrl-C.
pub const INTERRUPTED_EXIT_CODE: i32 = 130;

/// A command stopped by Ctrl-C after writing its results (and saying where); the
/// process ends with [`INTERRUPTED_EXIT_CODE`] and no further message.
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// The process-wide stop flag, with the signal handler installed on first use. If the
/// handler cannot be installed (another one is already set), the flag still works when
/// raised by other means and Ctrl-C keeps its default behaviour.
#[allow(
    clippy::exit,
    reason = "a second Ctrl-C ends the process at once, as a user expects"
)]
pub fn stop_flag() -> Arc<AtomicBool> {
    Arc::clone(FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let raised = Arc::clone(&flag);
        let installed = ctrlc::set_handler(move || {
            if raised.swap(true, Ordering::SeqCst) {
                std::process::exit(INTERRUPTED_EXIT_CODE);
            }
            eprintln!(
                "\ninterrupt: finishing the current generation, then writing results and a checkpoint (Ctrl-C again to quit at once)"
            );
        });
        if let Err(e) = installed {
            eprintln!("warning: Ctrl-C will not save results: {e}");
        }
        flag
    }))
}

/// On the evaluating ranks of an MPI job: the first signal is left to rank 0, which
/// finishes the generation, checkpoints and shuts them down; a second one ends the
/// process at once.
#[cfg(feature = "mpi")]
#[allow(
    clippy::exit,
    reason = "a second signal ends an evaluating rank at once, as on rank 0"
)]
pub fn defer_to_root() {
    let seen = AtomicBool::new(false);
    let installed = ctrlc::set_handler(move || {
        if seen.swap(true, Ordering::SeqCst) {
            std::process::exit(INTERRUPTED_EXIT_CODE);
        }
    });
    if let Err(e) = installed {
        eprintln!("warning: a signal will end this rank at once: {e}");
    }
}

/// How often a worker looks whether its parent is still there.
const PARENT_POLL: std::time::Duration = std::time::Duration::from_millis(100);

/// In an `mfde worker` (`--isolate`): its parent decides when it ends. SIGINT, SIGTERM
/// and SIGHUP are ignored (the parent finishes the generation with its children, then
/// stops them), and the worker ends itself as soon as its parent is gone, even in the
/// middle of an evaluation that hangs: a parent killed by SIGKILL, or ended at once by a
/// second Ctrl-C, cannot stop its children, and a child that waits for a request its
/// dead parent will never send would live on. The parent's pid comes from
/// [`PARENT_PID_ENV`]; a worker whose parent is not that process (its parent died
/// before it started) ends at once.
#[allow(
    clippy::exit,
    reason = "a worker whose parent is gone has nobody to answer; a hung FMU call cannot be returned from"
)]
pub fn serve_parent() {
    use mfde::experiment::isolate::PARENT_PID_ENV;
    if let Err(e) = ctrlc::set_handler(|| {}) {
        eprintln!("warning: a signal will end this worker at once: {e}");
    }
    let expected = std::env::var(PARENT_PID_ENV)
        .ok()
        .and_then(|pid| pid.parse::<u32>().ok())
        .unwrap_or_else(std::os::unix::process::parent_id);
    let watch = std::thread::Builder::new()
        .name("parent-watch".to_owned())
        .spawn(move || {
            loop {
                if std::os::unix::process::parent_id() != expected {
                    std::process::exit(1);
                }
                std::thread::sleep(PARENT_POLL);
            }
        });
    if let Err(e) = watch {
        eprintln!("warning: this worker will not notice its parent's end: {e}");
    }
}
