//! The summary of a run: what `run --summary` writes as JSON, what the terminal shows and
//! what a sweep's row holds.

use nalgebra::Vector3;
use serde::Serialize;
use skinbot_sim::{RunResult, NS_PER_S};

use skinbot_scenario::Scenario;

/// A fault in the summary.
#[derive(Serialize, Debug, Clone)]
pub struct FaultEntry {
    /// When, s.
    pub time_s: f64,
    /// Stable kind (`barrier_reached`, `pitch_out_of_range`, ...).
    pub kind: &'static str,
    /// The message.
    pub message: String,
}

/// The JSON summary (`skinbot run --summary FILE`). Per-axis values in x, y, z order;
/// metres and newton-metres.
#[derive(Serialize, Debug, Clone)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// `blf-fuzzy` or `smc`.
    pub controller: &'static str,
    /// Scheduled duration, s.
    pub duration_s: f64,
    /// Control periods run (`steps` before: a walk's steps are its phases).
    pub periods: u64,
    /// Whether the run reached its end without a fault.
    pub completed: bool,
    /// Whether a signal stopped the run before its end (`run --live`).
    pub interrupted: bool,
    /// min e1 per axis, m.
    pub error_min: [f64; 3],
    /// max e1 per axis, m.
    pub error_max: [f64; 3],
    /// RMS e1 per axis, m.
    pub error_rms: [f64; 3],
    /// Barrier half-widths b, m.
    pub barrier: [f64; 3],
    /// max |e1i| / b_i.
    pub barrier_usage_max: f64,
    /// Samples at or past the barrier.
    pub barrier_violations: u64,
    /// max |τ| per joint, N·m.
    pub torque_max_abs: [f64; 3],
    /// Σ |τ_{k+1} − τ_k| per joint, N·m.
    pub torque_total_variation: [f64; 3],
    /// RMS of f − Φ per axis, N (how well the fuzzy system tracked the unknown dynamics).
    pub approximation_error_rms: [f64; 3],
    /// The smallest adhesion margin of the holder's cups (MODEL.md section 9; ≤ 0: they let
    /// go), 0 before any sample.
    pub adhesion_margin_min: f64,
    /// The limit that set it: detach, slip, tip or twist ("" before any sample).
    pub adhesion_limit: &'static str,
    /// When, s.
    pub adhesion_time_s: f64,
    /// Smallest contact normal force N, N.
    pub normal_force_min: f64,
    /// Largest contact normal force N, N.
    pub normal_force_max: f64,
    /// Σ |ΔN| over the control samples, N: the paper's "violent change in the adsorption
    /// force".
    pub normal_force_total_variation: f64,
    /// Faults with their times.
    pub faults: Vec<FaultEntry>,
}

fn a(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Summary {
    /// Builds the summary of `r`.
    pub fn new(s: &Scenario, r: &RunResult) -> Self {
        let m = &r.metrics;
        let (emin, emax) = if m.samples == 0 {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (m.error_min, m.error_max)
        };
        Summary {
            scenario: s.name().to_string(),
            controller: r.controller.name(),
            duration_s: s.simulation().duration_s(),
            periods: r.periods,
            completed: r.completed,
            interrupted: r.interrupted,
            error_min: a(emin),
            error_max: a(emax),
            error_rms: a(m.error_rms()),
            barrier: a(m.bounds),
            barrier_usage_max: m.barrier_usage_max,
            barrier_violations: m.barrier_violations,
            torque_max_abs: a(m.torque_max_abs),
            torque_total_variation: a(m.torque_total_variation),
            approximation_error_rms: a(m.approximation_rms()),
            adhesion_margin_min: m.adhesion_min.map_or(0.0, |(v, _, _)| v),
            adhesion_limit: m.adhesion_min.map_or("", |(_, l, _)| l.name()),
            adhesion_time_s: m.adhesion_min.map_or(0.0, |(_, _, t)| t),
            normal_force_min: if m.samples == 0 {
                0.0
            } else {
                m.normal_force_range.0
            },
            normal_force_max: if m.samples == 0 {
                0.0
            } else {
                m.normal_force_range.1
            },
            normal_force_total_variation: m.normal_force_total_variation,
            faults: r
                .faults
                .iter()
                .map(|f| FaultEntry {
                    time_s: f.time_ns as f64 / NS_PER_S as f64,
                    kind: f.fault.kind(),
                    message: f.fault.to_string(),
                })
                .collect(),
        }
    }

    /// One line for the end of the log.
    pub fn one_line(&self) -> String {
        format!(
            "{} {}: {} after {} steps; e1 x ({:.4}, {:.4}) y ({:.4}, {:.4}) z ({:.4}, {:.4}) m; barrier usage {:.3}; torque TV {:.1} {:.1} {:.1} N·m",
            if self.completed { "completed" } else { "ended early" },
            self.controller,
            match (self.completed, self.interrupted) {
                (true, _) => "ok",
                (false, true) => "stopped by a signal",
                (false, false) => "fault",
            },
            // ("steps" in the text: the log's /log message, which keeps its words)
            self.periods,
            self.error_min[0],
            self.error_max[0],
            self.error_min[1],
            self.error_max[1],
            self.error_min[2],
            self.error_max[2],
            self.barrier_usage_max,
            self.torque_total_variation[0],
            self.torque_total_variation[1],
            self.torque_total_variation[2],
        )
    }
}
