//! The figures' errors are skinbot-files' ([`Error`]: bad input, or a figure that could not
//! be drawn or written); `bail!` and `error!` make the crate's own, I/O errors.

pub use skinbot_files::{Context, Error, Result};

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
