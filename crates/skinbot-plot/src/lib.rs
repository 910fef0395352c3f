//! The figures of skinbot, as SVG and as PNG (the SVG rasterised at twice its size, for
//! print): the paper's Figs. 4-7 of a run ([`paper`]), the BLF-vs-SMC comparison, a walk's
//! footholds, phases and 3-D view ([`walk`]), its static margin map ([`margin_figure`], from
//! the log's `/gait/margin`), an inspection's coverage ([`coverage_figures`], from the log's
//! `/inspection/coverage`), a sweep's distributions ([`sweep`]). A run's figures are drawn
//! from its log read back ([`Series::from_mcap`], which streams it in bounded memory) or from
//! its own samples ([`Series::push`]); [`log_figures`] draws whichever figures a log holds.
//!
//! One style holds in every figure: the colours of the controllers and quantities, a frame
//! round each chart, plain-decimal ticks, units on every axis, and a title that names the
//! scenario. Text is DejaVu Sans compiled into the binary (the `dejavu` crate), laid out by
//! plotters and outlined for the rasteriser (`glyphs`), so figures are the same on a machine
//! with no fonts installed.
//!
//! Fig. 5 from a log:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let tmp = tempfile::tempdir()?;
//! # let log_path = tmp.path().join("paper.mcap");
//! # use skinbot_sim::{Actuation, ControllerKind, Metrics, Reference, SimConfig, Simulation};
//! # let about = skinbot_log::About { name: "paper", description: "", source: "", own_controller: "blf-fuzzy" };
//! # let reference = Reference::Sinusoid(skinbot_core::Sinusoid::paper());
//! # let timing = SimConfig::paper();
//! # let plane = skinbot_log::Plane { timing: &timing, reference: &reference, bounds: nalgebra::Vector3::repeat(0.005) };
//! # let spec = skinbot_log::LogSpec { path: Some(&log_path), every: 1, encoding: Default::default() };
//! # let mut log = skinbot_log::Logger::create(spec, &about, plane, "blf-fuzzy", None)?;
//! # let mut sim = Simulation::paper(ControllerKind::BlfFuzzy);
//! # let mut metrics = Metrics::new(sim.bounds());
//! # while sim.step_with(Actuation::Controller, &mut metrics, &mut |s| log.sample(s))? {}
//! # log.finish()?;
//! # let figures = tmp.path().join("figures");
//! let s = skinbot_plot::Series::from_mcap(&log_path)?;
//! for f in skinbot_plot::paper::fig5(&figures, &s)? {
//!     println!("{}", f.display()); // figures/fig5_errors.svg, figures/fig5_errors.png
//! }
//! # assert!(figures.join("fig5_errors.png").is_file() && figures.join("fig5_errors.svg").is_file());
//! # Ok(())
//! # }
//! ```
//!
//! The modules form a DAG, each using only those before it (and `error`, the crate's errors):
//!
//! - `series` (a run's time series) and `rows` (a walk's phases) hold the data;
//! - `font` (the bundled DejaVu Sans), `glyphs` (text as glyph outlines, for the PNG) and
//!   `axes` (tick labels, the legend's corner, lines cut at a panel's edges);
//! - `style` (the colours, the canvas, the SVG and PNG files), on `font` and `glyphs`;
//! - `draw` (a figure of stacked 2-D panels), on `axes`, `font` and `style`, and `view3d`
//!   (the 3-D views), on `axes`, `font`, `style`, `series` and `rows`;
//! - the figures: [`paper`] on `draw`, `series` and `view3d`; `margin` on `draw` and
//!   `style`; [`sweep`] on `axes`, `draw`, `font` and `style`; `coverage` on `draw`, `font`,
//!   `style`, `view3d` and `rows`; and [`walk`] on `draw`, `style`, `view3d`, `rows` and
//!   `coverage` (its cut at the seam).
//!
//! Depends on skinbot-log (the reader, the messages of a walk and an inspection, the
//! coverage colours), skinbot-core (the fuselage's geometry), skinbot-sim (a run's samples,
//! an inspection's kinds of cell), skinbot-table (the table a sweep's figures draw) and
//! skinbot-files (every file through a temporary, and the errors); writes nothing to stdout
//! or stderr.

#![deny(missing_docs)]

use std::path::{Path, PathBuf};

use skinbot_files::Plan;

mod axes;
mod coverage;
mod draw;
mod error;
mod font;
mod glyphs;
mod margin;
pub mod paper;
mod rows;
mod series;
mod style;
pub mod sweep;
mod view3d;
pub mod walk;

pub use coverage::{coverage_figures, COVERAGE_FIGURES};
pub use error::{Error, Result};
pub use margin::{margin_figure, MARGIN_FIGURE};
pub use paper::{compare_figures, figures, COMPARE_FIGURES, FIGURES};
pub use rows::{WalkRow, WalkRows};
pub use series::{Series, Q};
pub use sweep::{sweep_figures, SWEEP_FIGURES};
pub use walk::{walk_figures, WALK_FIGURES};

/// A walk log's figures: the walk's, and its static margin map.
pub const LOG_WALK_FIGURES: [&str; 4] = [
    WALK_FIGURES[0],
    WALK_FIGURES[1],
    WALK_FIGURES[2],
    MARGIN_FIGURE,
];

/// Checks the figure files `names` in `dir` (given by `flag`) as outputs of `plan`, before
/// anything runs: `dir` must be a directory or not exist, and every figure must be a file
/// that may be replaced.
pub fn plan_figures(
    plan: &mut Plan,
    flag: &str,
    dir: &Path,
    names: &[&str],
) -> std::result::Result<(), skinbot_files::Error> {
    plan.directory(flag, dir)?;
    for name in names {
        for ext in ["svg", "png"] {
            plan.output("figure", &dir.join(format!("{name}.{ext}")))?;
        }
    }
    Ok(())
}

/// An inspection log's figures: a walk's, and its coverage.
pub const LOG_INSPECTION_FIGURES: [&str; 6] = [
    WALK_FIGURES[0],
    WALK_FIGURES[1],
    WALK_FIGURES[2],
    MARGIN_FIGURE,
    COVERAGE_FIGURES[0],
    COVERAGE_FIGURES[1],
];

/// The figures a log read back gets: an inspection's (it has `/inspection/coverage`), a
/// walk's (it has `/gait/phase`) or a run's Figs. 4-7.
pub fn log_figure_names(s: &Series) -> &'static [&'static str] {
    if s.phases.is_empty() {
        &FIGURES
    } else if s.coverage.is_some() {
        &LOG_INSPECTION_FIGURES
    } else {
        &LOG_WALK_FIGURES
    }
}

/// Draws the figures of the log `log` read back as `s` into `dir` (those of
/// [`log_figure_names`]).
pub fn log_figures(dir: &Path, log: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    if s.phases.is_empty() {
        return figures(dir, s);
    }
    let rows = WalkRows::from_phase_ends(&s.controller, &s.phases);
    // the fuselage the figures draw is one skinbot-core accepts (a crafted log's is not)
    skinbot_core::Fuselage::try_new(rows.radius).map_err(|e| {
        Error::Input(format!(
            "{}: {} fuselage_radius = {}: {e}",
            log.display(),
            skinbot_log::topics::GAIT_PHASE,
            rows.radius
        ))
    })?;
    let name = &s.phases[0].scenario;
    let mut files = walk_figures(dir, std::slice::from_ref(&rows), name)?;
    let margin = s.margin.as_ref().ok_or_else(|| {
        Error::Input(format!(
            "{}: no {} (a walk's log carries its static margin map)",
            log.display(),
            skinbot_log::topics::GAIT_MARGIN
        ))
    })?;
    files.extend(margin_figure(dir, margin, name)?);
    if let Some(c) = &s.coverage {
        files.extend(
            coverage_figures(dir, c, &rows, name)
                .map_err(|e| Error::Input(format!("{}: {e}", log.display())))?,
        );
    }
    Ok(files)
}
