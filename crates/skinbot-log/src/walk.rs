//! The log of a walk on a fuselage (a mission): the same per-sample channels as a run, each
//! phase's in its holder's plane frame and at mission time, and a 3D view in world
//! coordinates.
//!
//! - `/scene/static`, once at t = 0: the fuselage (a `CylinderPrimitive`), the inspection
//!   path on the skin, and the planned footholds of both frames;
//! - `/scene/path`, at 1 Hz: both feet's travelled paths and the footholds landed so far;
//! - `/scene`, at 10 Hz: the arm, the moving foot's recent path, and each frame's cup ring,
//!   green while it holds, orange while it moves;
//! - `/tf`: world → fuselage → inner, outer (each frame's foot) and fuselage → surface (the
//!   holder's tangent-plane frame at its foothold), under which the URDF stands as on the
//!   plane;
//! - `/gait` at the log rate: the phase, the mover, the segment, the attached state of each
//!   frame, the foot and its clearance; `/gait/phase` once per phase: its row of the table.

use skinbot_core::Fuselage;
use skinbot_sim::gait::{GaitError, Phase, PhaseReport, WalkSample};
use skinbot_sim::inspection::{Coverage, Grid};
use skinbot_sim::Mission;

use crate::error::Result;
use crate::messages::{time, PhaseEnd};
use crate::sink::Sink;
use crate::spec::{About, LogSpec, Subject};
use crate::walk_scene::{slot, Now};
use crate::writer::Logger;
use crate::Level;

impl Logger {
    /// Opens `spec.path` for the log of `mission`'s walk with `controller`, as
    /// [`Logger::create`] does for a run.
    pub fn create_walk(
        spec: LogSpec<'_>,
        about: &About<'_>,
        mission: &Mission,
        controller: &'static str,
        live: Option<Box<dyn Sink>>,
    ) -> Result<Self> {
        Self::open(spec, about, Subject::Walk(mission), controller, live)
    }

    /// Logs a sample of a walk (every `every`-th control tick of the mission's clock).
    pub fn walk_sample(&mut self, ws: &WalkSample<'_>) {
        let Some(walk) = self.walk.as_mut() else {
            return;
        };
        let ns = ws.start_ns + ws.sample.time_ns;
        walk.last_ns = ns;
        let tick = ns / walk.period_ns;
        walk.feet[slot(ws.phase.mover)] = ws.foot;
        // the holder stands on its foothold, O of the plane frame
        walk.feet[1 - slot(ws.phase.mover)] = ws.frame.origin;
        walk.now = Some(Now {
            mover: ws.phase.mover,
            holder: ws.phase.holder,
            target: ws.phase.to,
            frame: *ws.frame,
            index: ws.index as u32,
            segment: ws.segment.name(),
            foot: ws.foot,
            clearance: ws.clearance,
        });
        if self.failed() || !tick.is_multiple_of(self.every()) {
            return;
        }
        self.offset_ns = ws.start_ns;
        self.sample_logged(ws.sample);
    }

    /// A phase of the walk ended: its row on `/gait/phase`, a line on `/log` and its time
    /// range on `/events`; an inspection's `coverage` so far updates `/scene/coverage`.
    pub fn walk_phase_end(
        &mut self,
        index: usize,
        start_ns: u64,
        r: std::result::Result<&PhaseReport, &GaitError>,
        coverage: Option<(&Grid, &Coverage)>,
    ) {
        let r = self.walk_phase_end_inner(index, start_ns, r);
        self.keep(r);
        if let Some((grid, cov)) = coverage {
            let r = self.coverage_update(grid, Some(cov));
            self.keep(r);
        }
    }

    /// The walk's end: `/scene/path` with what is new since its last update (the last path
    /// piece and the last footholds, which its rate would otherwise leave out).
    pub fn walk_end(&mut self) -> Result<()> {
        let Some(walk) = self.walk.as_mut() else {
            return Ok(());
        };
        let Some(now) = walk.now.as_ref() else {
            return Ok(());
        };
        let (ns, mover, foot) = (walk.last_ns, now.mover, now.foot);
        walk.path_update(&mut self.out, ns, mover, foot)
    }

    /// An inspection's end at `ns`: the last `/scene/coverage` update and every target cell
    /// on `/inspection/coverage`.
    pub fn walk_coverage_end(&mut self, ns: u64, grid: &Grid, cov: &Coverage) -> Result<()> {
        self.coverage_update(grid, Some(cov))?;
        if let Some((_, grid_ch)) = self.out.ch.coverage {
            let msg = crate::coverage_scene::coverage_grid(ns, grid, cov);
            self.write(grid_ch, ns, &msg)?;
        }
        Ok(())
    }

    fn coverage_update(&mut self, grid: &Grid, cov: Option<&Coverage>) -> Result<()> {
        let (Some(walk), Some((ch, _))) = (self.walk.as_mut(), self.out.ch.coverage) else {
            return Ok(());
        };
        let Some(scene) = walk.coverage.as_mut() else {
            return Ok(());
        };
        scene.update(&mut self.out, ch, walk.last_ns, grid, cov)
    }

    /// A phase's end (see [`Logger::walk_phase_end`]), without the coverage.
    fn walk_phase_end_inner(
        &mut self,
        index: usize,
        start_ns: u64,
        r: std::result::Result<&PhaseReport, &GaitError>,
    ) -> Result<()> {
        let (Some(walk), Some((_, phase_ch))) = (self.walk.as_mut(), self.out.ch.gait) else {
            return Ok(());
        };
        let end_ns = walk.last_ns.max(start_ns);
        let fuselage = walk.fuselage;
        let mut m = PhaseEnd {
            timestamp: time(end_ns),
            phase: index as u32,
            skin_contact_s: -1.0,
            fuselage_radius: fuselage.radius(),
            scenario: walk.scenario.clone(),
            ..Default::default()
        };
        // the phase as it ran, or as planned when it could not start
        let ran = match r {
            Ok(p) => Some(p.phase),
            Err(_) => walk.planned.get(index).copied(),
        };
        if let Some(p) = ran {
            planned_row(&mut m, &p, &fuselage);
        }
        let text = match r {
            Ok(p) => {
                if p.failure.is_none() {
                    walk.landed.push((p.phase.mover, p.end));
                }
                report_row(&mut m, index, p, &fuselage)
            }
            Err(e) => {
                m.fault = e.to_string();
                format!("the walk stopped: {e}")
            }
        };
        self.write(phase_ch, end_ns, &m)?;
        let (level, kind) = if m.completed {
            (Level::Info, "phase")
        } else {
            (Level::Error, "fault")
        };
        self.log(end_ns, level, &text)?;
        let index = index.to_string();
        self.event(
            start_ns,
            end_ns,
            &[
                ("kind", kind),
                ("phase", &index),
                ("mover", &m.mover),
                ("message", &text),
            ],
        )
    }
}

/// The phase `p` in its `/gait/phase` row: the mover, its holder and its target.
fn planned_row(m: &mut PhaseEnd, p: &Phase, fuselage: &Fuselage<f64>) {
    let deg = f64::to_degrees;
    let frame = fuselage.frame(&p.holder);
    m.mover = p.mover.name().to_string();
    m.holder_s = p.holder.s;
    m.holder_phi_deg = deg(p.holder.phi);
    m.alpha_deg = deg(frame.alpha);
    m.target_s = p.to.s;
    m.target_phi_deg = deg(p.to.phi);
}

/// The report `p` of phase `index` in its `/gait/phase` row: how it ended and what it
/// measured; the line for `/log`.
fn report_row(m: &mut PhaseEnd, index: usize, p: &PhaseReport, fuselage: &Fuselage<f64>) -> String {
    let deg = f64::to_degrees;
    let end = fuselage.skin_point_of(&p.end);
    m.completed = p.failure.is_none();
    if let Some(e) = &p.failure {
        m.fault = e.to_string();
    }
    m.end_s = end.s;
    m.end_phi_deg = deg(end.phi);
    m.step_length = p.step_length;
    m.duration_s = p.elapsed_s;
    m.e1_min = p.error_min.into();
    m.e1_max = p.error_max.into();
    m.clearance_min = p.clearance_min;
    m.skin_contact_s = p.skin_contact.map_or(-1.0, |(t, _)| t);
    m.adhesion_margin_min = p.adhesion_margin_min;
    m.adhesion_limit = p
        .adhesion_limit
        .map_or(String::new(), |(l, _)| l.name().to_string());
    m.landing_tilt_deg = deg(p.landing_tilt);
    m.end_error = p.end_error;
    match &p.failure {
        Some(e) => format!("the walk stopped: {e}"),
        None => format!(
            "phase {index} ({} frame moving) ended on its foothold (s = {:.3} m, φ = {:.1}°), {:.1} mm off; clearance min {:.1} mm, adhesion margin min {:.3}",
            p.phase.mover.name(),
            end.s,
            deg(end.phi),
            p.end_error * 1e3,
            p.clearance_min * 1e3,
            p.adhesion_margin_min
        ),
    }
}
