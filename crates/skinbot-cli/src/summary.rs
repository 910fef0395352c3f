//! The terminal summary of a run.

use skinbot_run::Summary;

/// Prints the terminal summary of a run.
pub fn print(s: &Summary) {
    let status = match (s.completed, s.interrupted) {
        (true, _) => "completed",
        (false, true) => "STOPPED BY A SIGNAL",
        (false, false) => "ENDED IN A FAULT",
    };
    crate::say!(
        "scenario {} · controller {} · {} s · {} periods · {}",
        s.scenario,
        s.controller,
        s.duration_s,
        s.periods,
        status
    );
    crate::say!("  axis   e1 min (m)   e1 max (m)   e1 RMS (m)   |e1|/b max   max |τ| (N·m)   τ total variation (N·m)");
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        let usage = s.error_min[i].abs().max(s.error_max[i].abs()) / s.barrier[i];
        crate::say!(
            "  {axis}   {:>11.6} {:>12.6} {:>12.6} {:>12.3} {:>15.3} {:>25.1}",
            s.error_min[i],
            s.error_max[i],
            s.error_rms[i],
            usage,
            s.torque_max_abs[i],
            s.torque_total_variation[i]
        );
    }
    crate::say!(
        "  barrier ±b = ({}, {}, {}) m · max usage {:.3} · samples at or past the barrier: {}",
        s.barrier[0],
        s.barrier[1],
        s.barrier[2],
        s.barrier_usage_max,
        s.barrier_violations
    );
    crate::say!(
        "  adhesion: min margin {:.3} ({}) at t = {:.3} s{} · contact force N in [{:.1}, {:.1}] N · Σ|ΔN| = {:.1} N",
        s.adhesion_margin_min,
        s.adhesion_limit,
        s.adhesion_time_s,
        if s.adhesion_margin_min <= 0.0 { ": the cups let go" } else { "" },
        s.normal_force_min,
        s.normal_force_max,
        s.normal_force_total_variation
    );
    if s.faults.is_empty() {
        crate::say!("  faults: none");
    }
    for f in &s.faults {
        crate::say!(
            "  fault at t = {:.3} s: {} ({})",
            f.time_s,
            f.message,
            f.kind
        );
    }
}
