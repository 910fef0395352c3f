//! A walk's phases as the figures need them: from a mission log's `/gait/phase` messages, or
//! made by the caller from the walks themselves.

use skinbot_log::messages::PhaseEnd;

/// One phase, as the figures need it.
#[derive(Clone, Debug)]
pub struct WalkRow {
    /// `inner` or `outer`.
    pub mover: String,
    /// The holder's foothold (s m, φ °).
    pub holder: (f64, f64),
    /// The mover's planned foothold (s m, φ °).
    pub target: (f64, f64),
    /// Where the mover's foot ended (s m, φ °); none when the phase failed.
    pub end: Option<(f64, f64)>,
    /// Smallest clearance over the travel, m.
    pub clearance_min: f64,
    /// Smallest adhesion margin of the holder.
    pub margin_min: f64,
    /// Largest |e1|, m.
    pub error_max_abs: f64,
}

/// The phases of one walk.
#[derive(Clone, Debug, Default)]
pub struct WalkRows {
    /// The controller.
    pub controller: String,
    /// The fuselage's radius, m.
    pub radius: f64,
    /// Every phase, in order.
    pub rows: Vec<WalkRow>,
}

impl WalkRows {
    /// The phases of a mission log's `/gait/phase` messages (the one the walk stopped in
    /// too, up to where it stopped, as `compare --plot` draws it).
    pub fn from_phase_ends(controller: &str, ends: &[PhaseEnd]) -> Self {
        WalkRows {
            controller: controller.to_string(),
            radius: ends.first().map_or(1.0, |e| e.fuselage_radius),
            rows: ends
                .iter()
                .map(|e| WalkRow {
                    mover: e.mover.clone(),
                    holder: (e.holder_s, e.holder_phi_deg),
                    target: (e.target_s, e.target_phi_deg),
                    end: e.completed.then_some((e.end_s, e.end_phi_deg)),
                    clearance_min: e.clearance_min,
                    margin_min: e.adhesion_margin_min,
                    error_max_abs: e
                        .e1_min
                        .f64s()
                        .iter()
                        .chain(&e.e1_max.f64s())
                        .fold(0.0, |m, v| m.max(v.abs())),
                })
                .collect(),
        }
    }

    /// The footholds of `frame` in order as skin points (s m, φ °).
    pub(crate) fn footholds_deg(&self, frame: &str) -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for r in &self.rows {
            let p = if r.mover == frame {
                r.end
            } else {
                Some(r.holder)
            };
            if let Some(p) = p {
                let same = pts
                    .last()
                    .is_some_and(|q| (q.0 - p.0).abs() < 1e-6 && (q.1 - p.1).abs() < 1e-6);
                if !same {
                    pts.push(p);
                }
            }
        }
        pts
    }
}
