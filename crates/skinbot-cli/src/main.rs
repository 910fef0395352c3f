//! `skinbot`: the command line of skinbot. One module per subcommand; this file only parses
//! arguments and maps errors to the documented exit codes:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | an I/O or internal error (a file could not be written, ...) |
//! | 2 | bad input: a usage error, an invalid scenario or robot file, a state outside the guards |
//! | 3 | the run ended in a fault (the summary and the log are still written) |

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use skinbot_cli::{check, compare, console, inspect, pil, plot, run, sweep};

/// Motion control of the aircraft skin inspection robot (Jiang & Wang), from the command line.
///
/// Units are SI throughout: metres, seconds, radians, newtons and newton-metres, except where
/// an option or field name ends in `-deg`/`_deg` (degrees).
#[derive(Parser, Debug)]
#[command(name = "skinbot", version, after_help = EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const EXIT_CODES: &str = "Exit codes: 0 success; 1 I/O or internal error; 2 bad input (usage, \
invalid scenario, state outside the guards); 3 the run ended in a fault; 130/143 stopped by \
SIGINT/SIGTERM (the finished part is written).";

#[derive(Subcommand, Debug)]
enum Command {
    /// Evaluate the model (kinematics, Jacobian, dynamics) at one joint state.
    Inspect(inspect::Args),
    /// Validate a scenario file without running it.
    Check(check::CheckArgs),
    /// Run a scenario: summary on the terminal, MCAP log, optional JSON summary.
    Run(run::RunArgs),
    /// Run a scenario with both controllers and print the paper's Table 1 beside the result.
    Compare(compare::Args),
    /// Render the paper's figures (Figs. 4-7) from an MCAP log.
    Plot(plot::Args),
    /// Run a parameter sweep or Monte Carlo study of a scenario, in parallel or as one shard
    /// of a cluster job: a Parquet table of every run and a sweep.json of the totals.
    Sweep(sweep::Args),
    /// Merge the part files of a sharded sweep into one table and recompute its totals.
    #[command(name = "sweep-merge")]
    SweepMerge(sweep::MergeArgs),
    /// Processor in the loop: the controller on the firmware (QEMU or a board on a serial
    /// port), the plant here, one frame pair per control period, with fault injection.
    Pil(pil::Args),
}

fn main() -> ExitCode {
    // A panic is a bug; still, report it on one line without a backtrace.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        console::error_line(&format!(
            "skinbot: internal error: {msg} (please report this)"
        ));
    }));
    // first of all: SIGINT, SIGTERM, SIGHUP, ... remove the temporary files of unfinished
    // outputs and exit 128 + n
    if let Err(e) = skinbot_files::signals::install_cleanup() {
        console::error_line(&format!(
            "skinbot: error: cannot install the signal handler: {e}"
        ));
        return ExitCode::from(1);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Inspect(a) => inspect::main(a),
        Command::Check(a) => check::main(a),
        Command::Run(a) => run::main(a),
        Command::Compare(a) => compare::main(a),
        Command::Plot(a) => plot::main(a),
        Command::Sweep(a) => sweep::main(a),
        Command::SweepMerge(a) => sweep::merge(a),
        Command::Pil(a) => pil::main(a),
    };
    let code = match result {
        Ok(()) => 0,
        Err(e) => {
            // one line, and no terminal control sequences from file contents (a TOML key
            // with an escape in it is echoed as \u{1b})
            let text: String = e
                .to_string()
                .chars()
                .map(|c| match c {
                    '\n' | '\r' | '\t' => " ".to_string(),
                    c if c.is_control() => c.escape_unicode().to_string(),
                    c => c.to_string(),
                })
                .collect();
            console::error_line(&format!("skinbot: error: {text}"));
            e.exit_code()
        }
    };
    match console::stdout_error() {
        // `skinbot ... | head` closes stdout early: that is the reader's choice, not an error
        None | Some(std::io::ErrorKind::BrokenPipe) => ExitCode::from(code),
        Some(kind) => {
            let e = std::io::Error::from(kind);
            console::error_line(&format!(
                "skinbot: error: cannot write to standard output: {e}"
            ));
            ExitCode::from(if code == 0 { 1 } else { code })
        }
    }
}
