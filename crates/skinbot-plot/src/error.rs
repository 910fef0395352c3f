//! The figures' errors: a typed [`Error`], the `with_context` that puts what was being done in
//! front of a cause (keeping its kind), and `bail!`/`error!` for the crate's own.

use std::fmt::Display;

/// What went wrong drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input (a log, a table) is not what a figure can be drawn from.
    #[error("{0}")]
    Input(String),
    /// A figure could not be drawn, rasterised or written.
    #[error("{0}")]
    Io(String),
}

/// The figures' results.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// The same kind of error with `what` in front of its message (`what: message`).
    pub(crate) fn within(self, what: impl Display) -> Self {
        match self {
            Error::Input(m) => Error::Input(format!("{what}: {m}")),
            Error::Io(m) => Error::Io(format!("{what}: {m}")),
        }
    }
}

impl From<skinbot_files::Error> for Error {
    fn from(e: skinbot_files::Error) -> Self {
        match e {
            skinbot_files::Error::Refused(m) => Error::Input(m),
            skinbot_files::Error::Io(m) => Error::Io(m),
        }
    }
}

impl From<skinbot_log::Error> for Error {
    fn from(e: skinbot_log::Error) -> Self {
        match e {
            skinbot_log::Error::Input(m) => Error::Input(m),
            skinbot_log::Error::Io(m) => Error::Io(m),
            skinbot_log::Error::File(f) => f.into(),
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
io_errors!(std::io::Error, std::num::ParseFloatError);

/// `context` and `with_context` on results whose error becomes an [`Error`].
pub(crate) trait Context<T> {
    /// `what` in front of the error's message, made only on an error.
    fn with_context<D: Display>(self, what: impl FnOnce() -> D) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn with_context<D: Display>(self, what: impl FnOnce() -> D) -> Result<T> {
        self.map_err(|e| e.into().within(what()))
    }
}

impl<T> Context<T> for Option<T> {
    fn with_context<D: Display>(self, what: impl FnOnce() -> D) -> Result<T> {
        self.ok_or_else(|| Error::Io(what().to_string()))
    }
}

/// An [`Error::Io`] of a formatted message.
macro_rules! error {
    ($($t:tt)*) => {
        $crate::error::Error::Io(format!($($t)*))
    };
}

/// Returns an [`Error::Io`] of a formatted message.
macro_rules! bail {
    ($($t:tt)*) => {
        return Err($crate::error::Error::Io(format!($($t)*)))
    };
}

pub(crate) use {bail, error};
