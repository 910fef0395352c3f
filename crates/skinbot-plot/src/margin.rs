//! The static margin map of a walk (MODEL.md section 12): m_s against the angle from the
//! crown, with the inspection's `margin_min` when it has one, read back from the scenario a
//! log attaches.

use std::path::{Path, PathBuf};

use skinbot_scenario::Mission;

use crate::draw::{register_font, write_figure, Figure, Trace};
use crate::style::{printable, C_BOUND, C_REF};

/// The figure's file name (without extension).
pub const MARGIN_FIGURE: &str = "fig_static_margin";

/// Draws m_s(φ) every degree from 0° to 180° for the mission `m` of the scenario named
/// `scenario` into `dir`, with `margin_min` when `m` is an inspection.
pub fn margin_figure(dir: &Path, m: &Mission, scenario: &str) -> crate::Result<Vec<PathBuf>> {
    register_font();
    let map: Vec<(f64, f64)> = m
        .static_margin(1.0)
        .iter()
        .map(|r| (r.phi_deg, r.margin))
        .collect();
    let mut traces = vec![Trace {
        label: "static margin m_s, the worst stance at rest".into(),
        points: map,
        color: C_REF,
        dashed: false,
        marker: false,
        clipped: false,
    }];
    if let Some(p) = &m.inspection {
        let min = p.inspection.margin_min;
        traces.push(Trace {
            label: format!("margin_min = {min}: a foothold needs at least this"),
            points: vec![(0.0, min), (180.0, min)],
            color: C_BOUND,
            dashed: true,
            marker: false,
            clipped: false,
        });
    }
    let name = printable(scenario);
    let fig = Figure {
        title: format!("Where the cups hold at rest: the static margin map of {name}"),
        x_label: "angle from the crown |φ| (°)".into(),
        panels: vec![("static margin m_s (dimensionless)".into(), traces)],
    };
    write_figure(dir, MARGIN_FIGURE, &fig)
}
