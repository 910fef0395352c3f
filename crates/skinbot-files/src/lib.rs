//! How skinbot reads and writes files, for every crate that does: the log, the figures, the
//! sweep tables, the summaries.
//!
//! - An input must be a regular file ([`open_regular`]): a FIFO is refused, not waited on.
//! - The outputs of a command are checked together before anything runs ([`Plan`]): one that
//!   exists and is not a regular file, that is an input of the command (also through a hard
//!   link) or another of its outputs, is refused.
//! - Bytes go to a temporary file created exclusively beside the target and renamed onto it
//!   only when complete ([`Output`], [`write_file`]), so that no reader ever sees half a file
//!   and two writers of one target each leave a complete one.
//! - The temporary files alive are removed on SIGINT, SIGTERM, SIGHUP and the other signals
//!   of [`signals::CLEANUP_SIGNALS`], after which the process exits with 128 + the signal
//!   ([`signals::install_cleanup`], which a program calls first thing).
//!
//! This crate depends on no other skinbot crate; it writes nothing to stdout or stderr.

#![deny(missing_docs)]

mod error;
mod input;
mod output;
mod plan;
pub mod signals;

pub use input::open_regular;
pub use output::{write_file, Output};
pub use plan::Plan;

pub use error::{Context, Error, Result};
