//! The static margin map of a walk (MODEL.md section 12): m_s against the angle from the
//! crown, with the inspection's `margin_min` when it has one, as a mission log holds it
//! (`/gait/margin`).

use std::path::{Path, PathBuf};

use skinbot_log::messages::StaticMargin;

use crate::draw::{register_font, write_figure, Figure, Trace};
use crate::style::{printable, C_REF};

/// The figure's file name (without extension).
pub const MARGIN_FIGURE: &str = "fig_static_margin";

/// Draws the static margin map `m` (m_s every degree from 0° to 180°) of the scenario named
/// `scenario` into `dir`, with its `margin_min` when it is an inspection's.
pub fn margin_figure(dir: &Path, m: &StaticMargin, scenario: &str) -> crate::Result<Vec<PathBuf>> {
    register_font();
    let map: Vec<(f64, f64)> = m
        .phi_deg
        .iter()
        .copied()
        .zip(m.margin.iter().copied())
        .collect();
    let mut traces = vec![Trace::line(
        "static margin m_s, the worst stance at rest",
        map,
        C_REF,
    )];
    if m.inspection {
        let min = m.margin_min;
        traces.push(Trace::limit(
            format!("margin_min = {min}: a foothold needs at least this"),
            vec![(0.0, min), (180.0, min)],
        ));
    }
    let name = printable(scenario);
    let fig = Figure {
        title: format!("Where the cups hold at rest: the static margin map of {name}"),
        x_label: "angle from the crown |φ| (°)".into(),
        panels: vec![("static margin m_s (dimensionless)".into(), traces)],
    };
    write_figure(dir, MARGIN_FIGURE, &fig)
}
