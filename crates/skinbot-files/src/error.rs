//! The two kinds of error every skinbot library returns, which a command tells apart by its
//! exit code: bad input, or a file that could not be read or written. `context` puts what was
//! being done in front of a cause and keeps its kind.

use std::fmt::Display;

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input, refused: an output the command must not write (a directory, an input,
    /// another output), or a file that is not what it should be (not a skinbot log, a table
    /// of the wrong shape).
    #[error("{0}")]
    Input(String),
    /// A file could not be created, read, written or renamed (the message names it and gives
    /// the system's words), or data could not be encoded.
    #[error("{0}")]
    Io(String),
}

/// Results with an [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The same kind of error with `what` in front of its message (`what: message`).
    pub fn within(self, what: impl Display) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{what}: {m}")),
            Error::Io(m) => Error::Io(format!("{what}: {m}")),
        }
    }

    /// An I/O error of `e`'s words (for `map_err` on another library's error).
    pub fn io(e: impl Display) -> Self {
        Error::Io(e.to_string())
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::io(e)
    }
}

/// `context` and `with_context` on results whose error becomes an [`Error`].
pub trait Context<T> {
    /// `what` in front of the error's message.
    fn context(self, what: impl Display) -> Result<T>;
    /// The same, `what` made only on an error.
    fn with_context<D: Display>(self, what: impl FnOnce() -> D) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context(self, what: impl Display) -> Result<T> {
        self.map_err(|e| e.into().within(what))
    }

    fn with_context<D: Display>(self, what: impl FnOnce() -> D) -> Result<T> {
        self.map_err(|e| e.into().within(what()))
    }
}
