//! The reference of a scenario: one of the core's trajectories.

use skinbot_core::{Hold, RefSample, Sinusoid, Time, Trajectory, Waypoints};

/// Most waypoints a path may have.
pub const MAX_WAYPOINTS: usize = 64;

/// The reference of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Per-axis sinusoid (the paper's).
    Sinusoid(Sinusoid<f64>),
    /// Hold a point.
    Hold(Hold<f64>),
    /// Rest-to-rest quintic path through waypoints.
    Waypoints(Box<Waypoints<f64, MAX_WAYPOINTS>>),
}

impl Trajectory<f64> for Reference {
    fn sample(&self, t: Time) -> RefSample<f64> {
        match self {
            Reference::Sinusoid(s) => s.sample(t),
            Reference::Hold(h) => h.sample(t),
            Reference::Waypoints(w) => w.sample(t),
        }
    }
}
