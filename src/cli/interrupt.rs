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
