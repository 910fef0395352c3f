//! A mission's static margin map m_s(φ) (MODEL.md section 12) as the summary and `skinbot
//! check` list it: rows every few degrees from the crown to the belly, and the minimum.

use serde::Serialize;
use skinbot_core::MarginMap;

use skinbot_sim::gait::Walk;

/// m_s at one angle.
#[derive(Serialize, Debug, Clone, Copy, PartialEq)]
pub struct MarginRow {
    /// Angle from the crown, °.
    pub phi_deg: f64,
    /// The static margin (≤ 0: the cups would not hold there even at rest).
    pub margin: f64,
    /// The limit that sets it: detach, slip, twist or tip.
    pub limit: &'static str,
}

/// The walk's margin map (None only for frames the map's reach does not fit, which a
/// mission's own checks refuse first).
pub fn margin_map(w: &Walk) -> Option<MarginMap<f64>> {
    skinbot_sim::gait::margin_map(w).ok()
}

/// m_s every `every_deg` degrees (> 0) from 0° to 180° inclusive; by symmetry the same for
/// -φ.
pub fn static_margin(w: &Walk, every_deg: f64) -> Vec<MarginRow> {
    let Some(map) = margin_map(w) else {
        return Vec::new();
    };
    let n = (180.0 / every_deg).round() as u32;
    (0..=n)
        .filter_map(|i| {
            let phi_deg = f64::from(i) * every_deg;
            map.at(phi_deg.to_radians()).ok().map(|m| MarginRow {
                phi_deg,
                margin: m.margin,
                limit: m.limit.name(),
            })
        })
        .collect()
}

/// The smallest m_s on the ring, on a 0.1° grid.
pub fn static_margin_min(w: &Walk) -> Option<MarginRow> {
    static_margin(w, 0.1)
        .into_iter()
        .min_by(|a, b| a.margin.total_cmp(&b.margin))
}
