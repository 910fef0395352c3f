//! One phase of the walk: the mover's step as a closed-loop run of the plant and controller
//! in the holder's plane frame.

use nalgebra::Vector3;
use skinbot_core::{BlfConfig, Model, Period, PlaneFrame, SmcConfig, Time, Trajectory};
use skinbot_sim::gait::{
    phase_model, phase_timing, step_reference, GaitError, Phase, PhaseReport, Segment, Walk,
    WalkObserver, WalkSample, LIFT_OFF,
};
use skinbot_sim::plant::{split, Plant, Slope};
use skinbot_sim::{ControllerKind, Initial, Reference, RunResult, Simulation, SimulationParts};

/// Runs one phase (numbered `index` in errors) with `kind`, starting at mission time
/// `start_ns`, showing every sample to `obs` (its `phase_end` is the caller's to call).
/// A phase that ran has a report, up to where it stopped: its `failure` says why it did not
/// end on its foothold. The error is for a phase that could not start.
pub fn run_phase(
    w: &Walk,
    index: usize,
    p: &Phase,
    kind: ControllerKind,
    start_ns: u64,
    obs: &mut dyn WalkObserver,
) -> Result<PhaseReport, GaitError> {
    let (sim, setup) = prepare(w, index, p, kind, start_ns)?;
    let frame = &setup.frame;
    let mut watch = Watch::new();
    let result = crate::drive::run(sim, |s| {
        let segment = w.segment(s.t);
        let foot = frame.to_world(&s.out.x);
        let clearance = w.fuselage.clearance(&foot);
        let touch = watch.see(w, segment, clearance, s.t);
        let go = obs.sample(&WalkSample {
            index,
            phase: p,
            frame,
            start_ns,
            segment,
            foot,
            clearance,
            sample: s,
        });
        watch.stopped |= !go;
        go && !(touch && w.stop_on_skin_contact)
    });
    Ok(setup.report(w, index, p, &watch, &result))
}

/// A phase set up: the mover's model in the holder's plane `frame`, the foothold in world
/// coordinates and the control period, what the report measures the run against.
struct Setup {
    model: Model<f64>,
    frame: PlaneFrame<f64>,
    target_world: Vector3<f64>,
    period_ns: u64,
}

/// The run of phase `index` (`p`) with `kind` from mission time `start_ns`: the mover's step
/// in the holder's plane frame, its estimate pre-loaded; and its [`Setup`]. The error is for
/// a phase that cannot start (a start or a foothold out of reach).
fn prepare(
    w: &Walk,
    index: usize,
    p: &Phase,
    kind: ControllerKind,
    start_ns: u64,
) -> Result<(Simulation, Setup), GaitError> {
    let mover = w.frame(p.mover);
    let holder = w.frame(p.mover.other());
    let frame = w.fuselage.frame(&p.holder);
    let start = frame.to_local(&p.from);
    let target_world = w.fuselage.point(&p.to);
    let target = frame.to_local(&target_world);
    let model = phase_model(w, mover, frame.alpha)?;
    let waypoints = step_reference(w, start, target)?;
    let reference = Reference::Waypoints(Box::new(waypoints));
    let r0 = reference.sample(Time::ZERO);
    let period = Period::from_hz(w.rate_hz)?;
    let blf = BlfConfig::try_new(model, w.gains, w.fuzzy, period)?;
    let smc = SmcConfig::try_new(model, w.smc, period)?;
    let reach = |reason: String| GaitError::Reach {
        waypoint: index,
        reason,
    };
    let q0 = model
        .inverse(&start)
        .map_err(|f| reach(format!("the start is out of reach: {f}")))?;
    model
        .inverse(&target)
        .map_err(|f| reach(format!("the foothold is out of reach: {f}")))?;
    let initial = Initial::joint(&model, &r0, q0, Vector3::zeros(), &blf.bounds())
        .map_err(|e| reach(format!("cannot start there: {e:?}")))?;
    let timing = phase_timing(w)?;
    let plant = Plant::new(
        model,
        w.friction,
        w.disturbance.delayed(start_ns as f64 * 1e-9)?,
        Slope::on_skin(frame.alpha)?,
    );
    let cups = holder.cups.with_holder_mass(holder.m)?;
    // the mover pre-loads its actuators with its static load before its cups release
    // (MODEL.md section 12): the estimate starts at f = −Gx of the start, as at rest
    let preload = model
        .cartesian(&q0, &Vector3::zeros())
        .map(|cd| -cd.gravity)
        .map_err(|f| reach(format!("the start is out of reach: {f}")))?;
    let sim = Simulation::from_parts(SimulationParts {
        plant,
        reference,
        kind,
        blf: &blf,
        smc: &smc,
        initial: &initial,
        timing,
        cups,
        stop_on_adhesion_loss: w.stop_on_adhesion_loss,
    })
    .with_initial_estimate(&preload);
    let setup = Setup {
        model,
        frame,
        target_world,
        period_ns: timing.period_ns(),
    };
    Ok((sim, setup))
}

/// What a phase's samples showed of the foot and the skin, and whether the observer
/// stopped it.
struct Watch {
    /// The lowest clearance over the travel, m.
    clearance_min: f64,
    /// Over the lift since the lift-off (before the travel: for a phase that stops before
    /// it), m.
    clearance_early: f64,
    samples: u64,
    /// Whether the foot has lifted off.
    lifted: bool,
    /// The first touch of the skin, s, and the deepest, m.
    contact: Option<(f64, f64)>,
    stopped: bool,
}

impl Watch {
    /// Nothing seen yet.
    fn new() -> Self {
        Self {
            clearance_min: f64::INFINITY,
            clearance_early: f64::INFINITY,
            samples: 0,
            lifted: false,
            contact: None,
            stopped: false,
        }
    }

    /// Takes in a sample at phase time `t` in `segment` with the foot `clearance` m above the
    /// skin: whether the foot touches the skin there.
    fn see(&mut self, w: &Walk, segment: Segment, clearance: f64, t: f64) -> bool {
        let before_lowering = matches!(segment, Segment::Lift | Segment::Travel);
        self.lifted |= clearance > LIFT_OFF * w.clearance;
        self.samples += 1;
        if segment == Segment::Travel {
            self.clearance_min = self.clearance_min.min(clearance);
        } else if segment == Segment::Lift && self.lifted {
            self.clearance_early = self.clearance_early.min(clearance);
        }
        // a touch after the lift-off, or a foot still on the skin once the lift is over
        let touch =
            before_lowering && clearance < 0.0 && (self.lifted || segment == Segment::Travel);
        if touch {
            let (first, deepest) = self.contact.unwrap_or((t, 0.0));
            self.contact = Some((first, deepest.max(-clearance)));
        }
        touch
    }

    /// Why phase `index` (`p`) did not end on its foothold, its run's `result` ending
    /// `end_error` m from it: a fault, a stop, a touch of the skin that ends the walk, or a
    /// miss; none when it did.
    fn failure(
        &self,
        w: &Walk,
        index: usize,
        p: &Phase,
        result: &RunResult,
        end_error: f64,
    ) -> Option<GaitError> {
        if let Some(fault) = result.faults.first() {
            Some(GaitError::Fault {
                phase: index,
                mover: p.mover.name(),
                fault: *fault,
            })
        } else if self.stopped {
            Some(GaitError::Interrupted { phase: index })
        } else if let (Some((t, _)), true) = (self.contact, w.stop_on_skin_contact) {
            Some(GaitError::SkinContact {
                phase: index,
                mover: p.mover.name(),
                time_s: t,
            })
        } else if end_error > w.tolerance {
            Some(GaitError::Missed {
                phase: index,
                error: end_error,
                tolerance: w.tolerance,
            })
        } else {
            None
        }
    }
}

impl Setup {
    /// The report of phase `index` (`p`): where its run's `result` left the foot, what
    /// `watch` saw, and the metrics.
    fn report(
        &self,
        w: &Walk,
        index: usize,
        p: &Phase,
        watch: &Watch,
        result: &RunResult,
    ) -> PhaseReport {
        let (q, _) = split(&result.final_state);
        let end = self.frame.to_world(&self.model.forward(&q));
        let end_error = (end - self.target_world).norm();
        let failure = watch.failure(w, index, p, result, end_error);
        let n_holder = w.fuselage.normal(&p.holder);
        let n_target = w.fuselage.normal(&p.to);
        let m = &result.metrics;
        let any = m.samples > 0;
        PhaseReport {
            phase: *p,
            alpha: self.frame.alpha,
            step_length: (self.target_world - p.from).norm(),
            // the samples it ran, each a control period (a phase that ran to its end: its
            // durations and settling time)
            elapsed_s: watch.samples as f64 * self.period_ns as f64 * 1e-9,
            error_min: if any { m.error_min } else { Vector3::zeros() },
            error_max: if any { m.error_max } else { Vector3::zeros() },
            // over the travel; for a phase that stopped before it, over its lift since the
            // lift-off; 0 (on the skin) before
            clearance_min: [watch.clearance_min, watch.clearance_early, 0.0]
                .into_iter()
                .find(|c| c.is_finite())
                .unwrap_or(0.0),
            skin_contact: watch.contact,
            landing_tilt: n_holder.dot(&n_target).clamp(-1.0, 1.0).acos(),
            // (0 without a sample, as a run's summary says)
            adhesion_margin_min: m.adhesion_min.map_or(0.0, |(v, _, _)| v),
            adhesion_limit: m.adhesion_min.map(|(_, l, t)| (l, t)),
            end,
            end_error,
            failure,
        }
    }
}
