//! Signals: the temporary files removed on SIGINT, SIGTERM, SIGHUP and the rest of
//! [`CLEANUP_SIGNALS`], and the graceful stop a long run can ask for instead
//! ([`stop_gracefully`], [`stop_requested`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Mutex, MutexGuard};

/// Temporary files alive now, removed by the signal handler.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by a run that stops cleanly on SIGINT or SIGTERM (`run --live`, `sweep`): the first
/// such signal only sets [`STOP`], and the run finishes its outputs; a second one exits as
/// usual.
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// A graceful stop was asked for.
static STOP: AtomicBool = AtomicBool::new(false);
/// The signal that asked for it.
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

/// The exit code of a run stopped gracefully: 128 + the signal (130 for SIGINT, 143 for
/// SIGTERM).
pub fn stop_exit_code() -> u8 {
    u8::try_from(128 + STOP_SIGNAL.load(Ordering::SeqCst)).unwrap_or(130)
}

/// From now on, the first SIGINT or SIGTERM asks the run to stop ([`stop_requested`])
/// instead of ending the process.
pub fn stop_gracefully() {
    GRACEFUL.store(true, Ordering::SeqCst);
}

/// Whether a graceful stop was asked for (see [`stop_gracefully`]).
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// The list of live temporary files, locked (a panic while holding the lock leaves a usable
/// list: it is recovered).
pub(crate) fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Forgets a temporary file that was renamed or removed.
pub(crate) fn forget(p: &Path) {
    live().retain(|q| q != p);
}

/// The signals after which the process removes its temporary files and exits with 128 + the
/// signal: SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM. (SIGKILL cannot be
/// caught: a killed process can leave a hidden `.<name>.XXXXXX.partial` beside its target.)
pub const CLEANUP_SIGNALS: [i32; 7] = {
    use signal_hook::consts::*;
    [SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM]
};

/// Installs the handler for [`CLEANUP_SIGNALS`]: remove every live temporary file, then exit
/// with 128 + the signal while still holding the list, so that no new temporary file can be
/// created in between. SIGXFSZ gets a handler too (it only sets a flag), so that a file-size
/// limit makes the write fail with EFBIG, reported like a full disk, instead of killing the
/// process with its temporary file left. A program calls it first thing in `main`.
pub fn install_cleanup() -> std::io::Result<()> {
    let xfsz = std::sync::Arc::new(AtomicBool::new(false));
    signal_hook::flag::register(signal_hook::consts::SIGXFSZ, xfsz)?;
    let mut signals = signal_hook::iterator::Signals::new(CLEANUP_SIGNALS)?;
    std::thread::Builder::new()
        .name("skinbot-signals".into())
        .spawn(move || {
            for sig in signals.forever() {
                let graceful = GRACEFUL.load(Ordering::SeqCst)
                    && (sig == signal_hook::consts::SIGINT || sig == signal_hook::consts::SIGTERM);
                if graceful && !STOP.swap(true, Ordering::SeqCst) {
                    STOP_SIGNAL.store(sig, Ordering::SeqCst);
                    continue;
                }
                let mut list = live();
                for p in list.drain(..) {
                    let _ = std::fs::remove_file(p);
                }
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}
