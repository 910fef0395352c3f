//! Sweeps and Monte Carlo studies of a scenario (docs/sweep.md): each case is a function of
//! (sweep file, seed, index) alone, run in parallel over the cores ([`run`], rayon) or over a
//! cluster's array jobs ([`Shard`]); its rows go into a typed [`Table`], written as Parquet
//! (and CSV) with a `sweep.json` of the totals beside it ([`write_outputs`]), and the part
//! files of a sharded sweep merge into the table of the whole ([`merge()`]).
//!
//! The same sweep gives the same rows to the last bit whatever the number of threads or
//! shards. Depends on skinbot-scenario (the sweep file, the scenarios of its cases),
//! skinbot-run (each case's run or walk, and the summaries that become rows), skinbot-table
//! (the table, as Parquet and CSV) and skinbot-files (writing the outputs, and its errors);
//! progress and cancellation reach it as callbacks, and it writes nothing to stdout or
//! stderr.

#![deny(missing_docs)]

pub mod merge;
mod rows;
mod run;

pub use merge::{merge, parts, Merged};
pub use rows::{check_names, reserved, table, totals, walk_sweep, Ran, Row};
pub use run::{output_names, run, write_outputs, Finished, Shard, MAX_JOBS, MAX_SHARDS};
pub use skinbot_table::{Column, Table};

/// What went wrong in a sweep: bad input (a sweep file, a shard, a part file that is not what
/// it should be), or a file that could not be read or written.
pub use skinbot_files::Error;
