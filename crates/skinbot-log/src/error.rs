//! The log's errors: a typed [`Error`], and the `context` that puts what was being done in
//! front of a cause, keeping its kind.

use std::fmt::Display;

/// What went wrong writing or reading a log.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file is not a skinbot log, or not a valid one: bad input.
    #[error("{0}")]
    Input(String),
    /// A file could not be written or read, or a message could not be encoded.
    #[error("{0}")]
    Io(String),
    /// An output refused or not written (skinbot-files).
    #[error(transparent)]
    File(#[from] skinbot_files::Error),
}

/// The log's results.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The same kind of error with `what` in front of its message (`what: message`).
    pub(crate) fn within(self, what: impl Display) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{what}: {m}")),
            Error::Io(m) => Error::Io(format!("{what}: {m}")),
            Error::File(skinbot_files::Error::Refused(m)) => Error::Input(format!("{what}: {m}")),
            Error::File(skinbot_files::Error::Io(m)) => Error::Io(format!("{what}: {m}")),
        }
    }
}

macro_rules! io_errors {
    ($($t:ty),*) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Error::Io(e.to_string())
            }
        }
    )*};
}
io_errors!(
    std::io::Error,
    mcap::McapError,
    prost::EncodeError,
    serde_json::Error
);

/// `context` and `with_context` on results whose error becomes an [`Error`].
pub(crate) trait Context<T> {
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
