//! Standard output and standard error that never panic.
//!
//! `println!` panics when stdout is closed or full (`skinbot run ... > /dev/full`), which
//! would abort a run before its summary file is written. [`say!`](crate::say) writes
//! through here instead: the first error is kept, the command goes on (its files are still
//! written), and `main` reports the error at the end: quietly exit 0 for a closed pipe
//! (`skinbot ... | head` is the reader's choice), exit 1 for anything else.

use std::io::{self, Write};
use std::sync::Mutex;

static FIRST_ERROR: Mutex<Option<io::ErrorKind>> = Mutex::new(None);

/// Writes to stdout; an error is kept for [`stdout_error`], never raised.
pub fn print(args: std::fmt::Arguments<'_>) {
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        record(e.kind());
    }
}

fn record(kind: io::ErrorKind) {
    let mut first = FIRST_ERROR.lock().unwrap_or_else(|e| e.into_inner());
    first.get_or_insert(kind);
}

/// Flushes stdout and returns the first error met writing it, if any.
pub fn stdout_error() -> Option<io::ErrorKind> {
    if let Err(e) = io::stdout().lock().flush() {
        record(e.kind());
    }
    *FIRST_ERROR.lock().unwrap_or_else(|e| e.into_inner())
}

/// Writes one line to stderr; if stderr itself cannot be written there is nobody left to
/// tell, and the exit code still says what happened.
pub fn error_line(line: &str) {
    let mut err = io::stderr().lock();
    let _ = writeln!(err, "{line}");
    let _ = err.flush();
}

/// `println!` that never panics (see the module docs).
#[macro_export]
macro_rules! say {
    () => {
        $crate::console::print(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::console::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}
