//! Missions (`[mission]`): the walk on a fuselage with `skinbot run` (its phase table in the
//! terminal, the JSON summary, the MCAP log in world coordinates) and `skinbot compare` (the
//! walk with each controller).

use std::path::Path;

use anyhow::Context;
use skinbot_log::{LogSpec, Sink};
use skinbot_plot::{WalkRow, WalkRows};
use skinbot_run::compare::Part;
use skinbot_run::record::{walk, Walked};
use skinbot_run::{InspectionSummary, WalkSummary};
use skinbot_scenario::Scenario;
use skinbot_sim::gait::GaitError;
use skinbot_sim::{ControllerKind, Mission};

use crate::CliError;

/// The phases of a walk's summary, as the figures draw them.
fn rows_of(w: &WalkSummary, radius: f64) -> WalkRows {
    WalkRows {
        controller: w.controller.to_string(),
        radius,
        rows: w
            .phases
            .iter()
            .map(|p| WalkRow {
                mover: p.mover.to_string(),
                holder: (p.holder_s_m, p.holder_phi_deg),
                target: (p.foothold_s_m, p.foothold_phi_deg),
                // a phase the walk stopped in did not land
                end: p.completed.then_some((p.end_s_m, p.end_phi_deg)),
                clearance_min: p.clearance_min,
                margin_min: p.adhesion_margin_min,
                error_max_abs: p.error_max_abs(),
            })
            .collect(),
    }
}

/// A walk goes on until a signal asks it to stop.
fn keep_going(_: &skinbot_sim::gait::WalkSample<'_>) -> bool {
    !skinbot_files::signals::stop_requested()
}

/// `x` as printed with `decimals` decimals, without a "-0.000" for a tiny negative.
fn nonneg_zero(x: f64, decimals: i32) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-decimals) {
        0.0
    } else {
        x
    }
}

/// Prints the phase table of a walk.
fn print_table(w: &WalkSummary) {
    crate::say!(
        "  phase holder mover  holder s (m)  φ (°)   α (°)  step (m)  |e1| max (mm)  clearance min (mm)  tilt (°)  adhesion margin, limit"
    );
    for p in &w.phases {
        crate::say!(
            "  {:>5} {:<6} {:<6} {:>12.3} {:>6.1} {:>7.1} {:>9.3} {:>14.2} {:>19.1} {:>9.2} {:>9.3} {:<6}",
            p.index,
            p.holder,
            p.mover,
            nonneg_zero(p.holder_s_m, 3),
            p.holder_phi_deg,
            p.alpha_deg,
            p.step_length_m,
            p.error_max_abs() * 1e3,
            nonneg_zero(p.clearance_min * 1e3, 1),
            p.landing_tilt_deg,
            p.adhesion_margin_min,
            p.adhesion_limit
        );
    }
    for c in &w.skin_contact {
        // the phases before it ran to their ends: it started where they add up to
        let start = w
            .phases
            .iter()
            .take(c.phase)
            .fold(0.0, |t, q| t + q.elapsed_s);
        let into = format!(" ({:.3} s into the phase)", c.time_s - start);
        let depth = if c.depth_m < 5e-6 {
            "the walk stopped at the touch".to_string()
        } else {
            format!("at most {:.2} mm into it", c.depth_m * 1e3)
        };
        crate::say!(
            "  skin_contact: phase {}, the foot touched the skin before its lowering at t = {:.3} s of the mission{into}; {depth}",
            c.phase,
            c.time_s,
        );
    }
}

/// Prints an inspection's stripe table and what the sensor saw.
fn print_inspection(i: &InspectionSummary) {
    crate::say!(
        "  stripe  φ (°)   s from (m)  s to (m)  phases  adhesion margin min  clearance min (mm)"
    );
    for (k, st) in i.stripes.iter().enumerate() {
        crate::say!(
            "  {k:>6} {:>7.2} {:>11.3} {:>9.3} {:>7} {:>20.3} {:>19.1}",
            st.phi_deg,
            st.s[0],
            st.s[1],
            st.phases,
            st.adhesion_margin_min,
            nonneg_zero(st.clearance_min * 1e3, 1)
        );
    }
    let reachable = i.seen.target_area_m2 - i.seen.unreachable_area_m2 - i.seen.owed_area_m2;
    crate::say!(
        "  coverage {:.2} % of the target ({:.3} of {:.3} m²), {:.2} % of the reachable skin ({reachable:.3} m²); overlap {:.1} %",
        100.0 * i.seen.coverage,
        i.seen.covered_area_m2,
        i.seen.target_area_m2,
        100.0 * i.seen.reachable_coverage,
        100.0 * i.seen.overlap
    );
    crate::say!(
        "  unreachable {:.3} m², owed to a person {:.3} m², keep-outs {:.3} m²; {} missed regions{}",
        i.seen.unreachable_area_m2,
        i.seen.owed_area_m2,
        i.seen.keep_out_area_m2,
        i.seen.missed_regions.len(),
        i.seen.missed_regions
            .first()
            .map(|m| format!(
                " (the largest: {} cells, s {:.2} to {:.2} m, φ {:.1}° to {:.1}°)",
                m.cells, m.s[0], m.s[1], m.phi_deg[0], m.phi_deg[1]
            ))
            .unwrap_or_default()
    );
    if let Some(at) = &i.adhesion_margin_min_at {
        crate::say!(
            "  smallest adhesion margin in phase {}, the holder at s = {:.3} m, φ = {:.1}°; path {:.1} m, wall time {:.1} s",
            at.phase,
            at.s,
            at.phi_deg,
            i.path_m,
            i.wall_s
        );
    }
}

/// The exit of a walk: 0 when it completed, else the error its failure is.
fn outcome(failure: Option<GaitError>, what: &str) -> Result<(), CliError> {
    match failure {
        None => Ok(()),
        Some(e @ GaitError::Interrupted { .. }) => Err(CliError::Interrupted(format!(
            "{what}stopped by a signal: {e}; the log is complete up to there"
        ))),
        Some(
            e
            @ (GaitError::Fault { .. } | GaitError::Missed { .. } | GaitError::SkinContact { .. }),
        ) => Err(CliError::Faulted(format!(
            "{what}the walk ended early: {e}"
        ))),
        Some(e) => Err(CliError::Input(format!("{what}{e}"))),
    }
}

/// What `skinbot run` asks of a mission.
pub struct RunSpec<'a> {
    /// The JSON summary's file.
    pub summary: Option<&'a Path>,
    /// The log.
    pub log: Option<LogSpec<'a>>,
    /// The live view.
    pub live: Option<Box<dyn Sink>>,
}

/// Runs the mission of `s` with its controller.
pub fn run(s: &Scenario, m: &Mission, spec: RunSpec<'_>) -> Result<(), CliError> {
    let w = &m.walk;
    crate::say!(
        "mission {} · controller {} · fuselage R = {} m · {} path points · step {} m · {} phases planned",
        s.name(),
        s.kind().name(),
        w.fuselage.radius(),
        m.path.len(),
        m.step,
        m.phases.len()
    );
    let walked = walk(s, m, s.kind(), spec.log, spec.live, &mut keep_going)?;
    let sum = &walked.summary;
    match &sum.inspection {
        // an inspection's thousand phases are in the JSON summary; its stripes are the table
        Some(i) => print_inspection(i),
        None => print_table(sum),
    }
    crate::say!(
        "  walked {:.3} m in {} phases, {:.1} s{}",
        sum.distance_m,
        sum.steps,
        sum.elapsed_s,
        match &walked.failure {
            None => String::new(),
            Some(e) => format!("; stopped: {e}"),
        }
    );
    if let Some(p) = &walked.log {
        crate::say!(
            "  log: {} (open it in Foxglove with foxglove/skinbot-mission-layout.json)",
            p.display()
        );
    }
    if let Some(path) = spec.summary {
        let text = serde_json::to_string_pretty(sum).context("cannot encode the summary")?;
        skinbot_files::write_file(path, text.as_bytes())?;
        crate::say!("  summary: {}", path.display());
    }
    outcome(walked.failure, "")
}

/// The walks of `compare`: the mission of `s` walked with each controller, side by side (or
/// as JSON), their figures into `plot`, and the exit code.
pub fn compared(
    s: &Scenario,
    m: &Mission,
    parts: Vec<(ControllerKind, Part)>,
    json: bool,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let runs: Vec<Walked> = parts
        .into_iter()
        .filter_map(|(_, p)| match p {
            Part::Walk(w) => Some(*w),
            Part::Plane { .. } => None,
        })
        .collect();
    if json {
        let out = serde_json::json!({
            "scenario": s.name(),
            "mission": true,
            "runs": runs.iter().map(|r| &r.summary).collect::<Vec<_>>(),
        });
        crate::say!(
            "{}",
            serde_json::to_string_pretty(&out).context("cannot encode")?
        );
    } else {
        print_walks(s, m, &runs);
    }
    if let Some(dir) = plot {
        let rows: Vec<skinbot_plot::WalkRows> = runs
            .iter()
            .map(|r| rows_of(&r.summary, m.walk.fuselage.radius()))
            .collect();
        let files = skinbot_plot::walk_figures(dir, &rows, s.name())?;
        if !json {
            for f in files {
                crate::say!("  figure: {}", f.display());
            }
        }
    }
    walks_outcome(runs)
}

/// The walks side by side, a line each, and their logs.
fn print_walks(s: &Scenario, m: &Mission, runs: &[Walked]) {
    crate::say!(
        "mission {}: {} phases planned on a fuselage of R = {} m, walked with each controller",
        s.name(),
        m.phases.len(),
        m.walk.fuselage.radius()
    );
    crate::say!(
        "  {:<10} {:>7} {:>12} {:>9} {:>14} {:>19} {:>16} {:<7} {:>7}  outcome",
        "controller",
        "steps",
        "distance (m)",
        "time (s)",
        "|e1| max (mm)",
        "clearance min (mm)",
        "adhesion margin",
        "limit",
        "contacts"
    );
    for r in runs {
        let w = &r.summary;
        crate::say!(
            "  {:<10} {:>7} {:>12.3} {:>9.1} {:>14.2} {:>19.1} {:>16.3} {:<7} {:>7}  {}",
            w.controller,
            format!("{}/{}", w.steps, w.phases_planned),
            w.distance_m,
            w.elapsed_s,
            w.error_max_abs_m * 1e3,
            w.clearance_min * 1e3,
            w.adhesion_margin_min,
            w.adhesion_limit,
            w.skin_contact.len(),
            w.fault.as_deref().unwrap_or("completed")
        );
    }
    for r in runs {
        if let Some(l) = &r.log {
            crate::say!(
                "  log: {} (open it in Foxglove with foxglove/skinbot-mission-layout.json)",
                l.display()
            );
        }
    }
}

/// The exit code of a comparison's walks: the worst of theirs, every failure said.
fn walks_outcome(runs: Vec<Walked>) -> Result<(), CliError> {
    let mut failed = Vec::new();
    for r in runs {
        let who = format!("{}: ", r.summary.controller);
        if let Err(e) = outcome(r.failure, &who) {
            failed.push(e);
        }
    }
    let text = failed
        .iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>()
        .join("; ");
    let any = |f: fn(&CliError) -> bool| failed.iter().any(f);
    if failed.is_empty() {
        Ok(())
    } else if any(|e| matches!(e, CliError::Interrupted(_))) {
        Err(CliError::Interrupted(text))
    } else if any(|e| matches!(e, CliError::Input(_))) {
        Err(CliError::Input(text))
    } else {
        Err(CliError::Faulted(text))
    }
}
