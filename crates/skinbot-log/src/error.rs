//! The log's errors are skinbot-files' ([`Error`]: bad input, or a file that could not be read
//! or written); the libraries a log is written with report theirs as I/O errors.

pub use skinbot_files::{Context, Error, Result};

/// An error of a library the log is written and read with, as an I/O error.
pub(crate) trait Io<T> {
    /// The error as [`Error::Io`].
    fn io(self) -> Result<T>;
}

impl<T, E: std::fmt::Display> Io<T> for std::result::Result<T, E> {
    fn io(self) -> Result<T> {
        self.map_err(Error::io)
    }
}
