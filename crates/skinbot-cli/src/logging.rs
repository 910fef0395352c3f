//! The log options `run`, `compare` and `pil` share ([`LogArgs`]), and the checks of a log's
//! size before anything runs.

use std::path::Path;

use skinbot_log::{
    LogSpec, INSPECTION_BYTES_PER_SAMPLE, MAX_LOG_SAMPLES, PLANE_BYTES_PER_SAMPLE,
    WALK_BYTES_PER_SAMPLE,
};
use skinbot_scenario::Scenario;
use skinbot_sim::Mission;

use crate::CliError;

/// The log's message encoding, as the command line names it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Encoding {
    /// Protobuf, with the schemas as protobuf FileDescriptorSets (compact; the default).
    #[default]
    Protobuf,
    /// JSON, with JSON schemas (readable by eye; the paper's log is 1.2 times larger and
    /// 3 times slower to write).
    Json,
}

impl From<Encoding> for skinbot_log::Encoding {
    fn from(e: Encoding) -> Self {
        match e {
            Encoding::Protobuf => skinbot_log::Encoding::Protobuf,
            Encoding::Json => skinbot_log::Encoding::Json,
        }
    }
}

/// How a command's log is written: its rate, its encoding, or none.
#[derive(clap::Args, Debug, Clone)]
pub struct LogArgs {
    /// Log rate in Hz; must divide the control rate [default: the control rate; an
    /// inspection's 20 Hz]. A lower rate decimates the log without changing the simulation.
    #[arg(long, value_name = "HZ", conflicts_with = "no_log")]
    pub log_rate: Option<u32>,
    /// The log's message encoding: protobuf (compact, the default) or json (readable by eye).
    #[arg(long, value_enum, default_value_t, conflicts_with = "no_log")]
    pub encoding: Encoding,
    /// Write no log.
    #[arg(long)]
    pub no_log: bool,
}

impl LogArgs {
    /// The decimation `--log-rate` asks for `s` (every `every`-th control tick is logged), or
    /// a one-line input error.
    pub fn every(&self, s: &Scenario) -> Result<u64, CliError> {
        skinbot_run::decimation(s, self.log_rate).map_err(CliError::Input)
    }

    /// The log at `path` at decimation `every`, unless `--no-log`.
    pub fn spec<'a>(&self, path: &'a Path, every: u64) -> Option<LogSpec<'a>> {
        (!self.no_log).then_some(LogSpec {
            path: Some(path),
            every,
            encoding: self.encoding.into(),
        })
    }

    /// Refuses a log of `s` (its `mission` planned, if any) at decimation `every` that would
    /// hold more than [`MAX_LOG_SAMPLES`] samples, unless `--no-log`.
    pub fn check_size(
        &self,
        file: &Path,
        s: &Scenario,
        mission: Option<&Mission>,
        every: u64,
    ) -> Result<(), CliError> {
        if self.no_log {
            return Ok(());
        }
        match mission {
            Some(m) => check_samples(file, m.log_samples(every), || {
                format!("a walk of {} phases", m.phases.len())
            }),
            None => check_log_size(file, s, every),
        }
    }
}

/// Bytes a log of `samples` of this kind is about on disk.
pub fn log_bytes(samples: u64, mission: Option<&Mission>) -> u64 {
    samples
        * match mission {
            None => PLANE_BYTES_PER_SAMPLE,
            Some(m) if m.inspection.is_some() => INSPECTION_BYTES_PER_SAMPLE,
            Some(_) => WALK_BYTES_PER_SAMPLE,
        }
}

/// Refuses a log that would hold more than [`MAX_LOG_SAMPLES`] samples: `n` of them, of
/// what `what` says.
pub fn check_samples(file: &Path, n: u64, what: impl Fn() -> String) -> Result<(), CliError> {
    if n > MAX_LOG_SAMPLES {
        return Err(CliError::Input(format!(
            "{}: the log would hold {n} samples ({}): at most {MAX_LOG_SAMPLES}; \
             use --log-rate to decimate it or --no-log",
            file.display(),
            what()
        )));
    }
    Ok(())
}

/// Refuses a log of `s` at decimation `every` that would hold more than
/// [`MAX_LOG_SAMPLES`] samples.
pub fn check_log_size(file: &Path, s: &Scenario, every: u64) -> Result<(), CliError> {
    let n = s.simulation().steps().div_ceil(every.max(1));
    let rate = u64::from(s.simulation().control_rate_hz()) / every.max(1);
    check_samples(file, n, || {
        format!("{} s at {rate} Hz", s.simulation().duration_s())
    })
}
