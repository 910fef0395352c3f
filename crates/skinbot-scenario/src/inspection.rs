//! `[inspection]`: a barrel to inspect (MODEL.md section 12) instead of a drawn path. Its
//! values become the simulator's validated `Inspection` (skinbot-run's planner turns it into
//! the mission's path), and every error names the field.

use serde::Deserialize;
use skinbot_core::SuctionCups;
use skinbot_sim::gait::Walk;
use skinbot_sim::inspection::{Inspection, KeepOut};

use crate::arr::Arr;
use crate::error::{At, ScenarioError};

/// The `[inspection]` table.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInspection {
    /// [s0, s1], m
    pub s: Arr<2>,
    /// [φ0, φ1], ° (default: the whole ring)
    #[serde(default = "whole_ring")]
    pub phi_deg: Arr<2>,
    /// [[s_a, s_b, φ_a, φ_b], ...], m and °
    #[serde(default)]
    pub keep_out: Vec<Arr<4>>,
    /// m
    #[serde(default = "sensor_width")]
    pub sensor_width: f64,
    /// [min, max], m (default: -0.005 and the lift plus the skin's fall under a step + 0.005)
    pub standoff: Option<Arr<2>>,
    #[serde(default = "overlap")]
    pub overlap: f64,
    /// m
    #[serde(default = "cell")]
    pub cell: f64,
    #[serde(default = "margin_min")]
    pub margin_min: f64,
    #[serde(default = "kappa")]
    pub kappa: f64,
}

fn whole_ring() -> Arr<2> {
    Arr([-180.0, 180.0])
}
fn sensor_width() -> f64 {
    0.12
}
fn overlap() -> f64 {
    0.1
}
fn cell() -> f64 {
    0.01
}
fn margin_min() -> f64 {
    0.2
}
fn kappa() -> f64 {
    4.0
}

/// The default standoffs (MODEL.md section 12): a foot at rest reads 0 or a little below;
/// at most the lift h plus what the skin falls away under a step, (r_max² − r_min²)/2R, and
/// 5 mm.
pub(crate) fn default_standoff(w: &Walk) -> (f64, f64) {
    let (lo, hi) = w.stroke;
    let fall = (hi * hi - lo * lo) / (2.0 * w.fuselage.radius());
    (-0.005, w.clearance + fall + 0.005)
}

/// The inspection of `raw` for the walk `w`, validated (skinbot-run plans its route).
pub(crate) fn inspection(
    raw: &RawInspection,
    w: &Walk,
    cups: &SuctionCups<f64>,
    at: &At<'_>,
) -> Result<Inspection, ScenarioError> {
    let rad = |a: Arr<2>| (a.0[0].to_radians(), a.0[1].to_radians());
    let keep_outs = raw
        .keep_out
        .iter()
        .map(|k| KeepOut {
            s: (k.0[0], k.0[1]),
            phi: (k.0[2].to_radians(), k.0[3].to_radians()),
        })
        .collect();
    // the cups' footprint: a foothold keeps R_c + d_cup/2 from every keep-out
    let d_cup = 2.0 * (cups.cup_area() / std::f64::consts::PI).sqrt();
    let standoff = raw
        .standoff
        .map_or_else(|| default_standoff(w), |a| (a.0[0], a.0[1]));
    Inspection::try_new(skinbot_sim::inspection::InspectionParts {
        s: (raw.s.0[0], raw.s.0[1]),
        phi: rad(raw.phi_deg),
        keep_outs,
        sensor_width: raw.sensor_width,
        standoff,
        overlap: raw.overlap,
        cell: raw.cell,
        margin_min: raw.margin_min,
        kappa: raw.kappa,
        clear: cups.ring_radius() + 0.5 * d_cup,
    })
    .map_err(at.in_table("inspection"))
}
