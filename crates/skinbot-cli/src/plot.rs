//! `skinbot plot`: the figures of a log read back (Figs. 4-7 of a run, or a walk's), drawn by
//! skinbot-plot.

use std::path::PathBuf;

use skinbot_files::Plan;
use skinbot_plot::{log_figure_names, log_figures, plan_figures, Series};

use crate::CliError;

/// Arguments of `skinbot plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log written by `skinbot run`.
    log: PathBuf,
    /// Directory for the figures (created if missing).
    #[arg(
        short = 'o',
        long = "output",
        value_name = "DIR",
        default_value = "figures"
    )]
    output: PathBuf,
}

/// Runs `skinbot plot`.
pub fn main(a: Args) -> Result<(), CliError> {
    let mut plan = Plan::reading(&[&a.log]);
    plan.directory("-o", &a.output)?;
    let s = Series::from_mcap(&a.log).map_err(|e| CliError::Input(e.to_string()))?;
    // a mission's log (it has /gait/phase) gets the walk's figures
    plan_figures(&mut plan, "-o", &a.output, log_figure_names(&s))?;
    for f in log_figures(&a.output, &a.log, &s)? {
        crate::say!("{}", f.display());
    }
    Ok(())
}
