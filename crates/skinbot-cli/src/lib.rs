//! The `skinbot` command line, a shell over the libraries: one module per subcommand (its
//! arguments, its terminal output), the terminal streams (`console`) and the exit codes
//! ([`CliError`]). What a command computes (a run and its log, a sweep, the figures) is
//! the libraries'; `main.rs` only parses arguments and maps [`CliError`] to exit codes.

#![deny(missing_docs)]

pub mod check;
pub mod compare;
pub mod console;
pub mod inspect;
pub mod logging;
pub mod mission;
pub mod pil;
pub mod plot;
pub mod run;
pub mod summary;
pub mod sweep;

/// `--set KEY=VALUE` for clap.
pub fn parse_override(text: &str) -> Result<skinbot_scenario::Override, String> {
    skinbot_scenario::Override::parse(text)
}

/// An error with its exit code. Messages are one line.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (exit code 2).
    #[error("{0}")]
    Input(String),
    /// The run ended in a fault (exit code 3); the message says which.
    #[error("{0}")]
    Faulted(String),
    /// A live run stopped by SIGINT or SIGTERM, its log finished (exit code 128 + the signal:
    /// 130, 143).
    #[error("{0}")]
    Interrupted(String),
    /// Anything else (exit code 1).
    #[error("{0:#}")]
    Other(#[from] anyhow::Error),
}

impl CliError {
    /// The documented exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Faulted(_) => 3,
            CliError::Interrupted(_) => skinbot_files::signals::stop_exit_code(),
            CliError::Other(_) => 1,
        }
    }
}

/// The libraries' errors (skinbot-files' one type: the log's, the figures', the sweep's):
/// bad input is exit code 2, the rest 1.
impl From<skinbot_files::Error> for CliError {
    fn from(e: skinbot_files::Error) -> Self {
        match e {
            skinbot_files::Error::Input(m) => CliError::Input(m),
            skinbot_files::Error::Io(m) => CliError::Other(anyhow::anyhow!(m)),
        }
    }
}

impl From<skinbot_scenario::ScenarioError> for CliError {
    fn from(e: skinbot_scenario::ScenarioError) -> Self {
        CliError::Input(e.to_string())
    }
}
