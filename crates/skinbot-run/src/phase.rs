//! One phase of the walk: the mover's step as a closed-loop run of the plant and controller
//! in the holder's plane frame.

use nalgebra::Vector3;
use skinbot_core::{BlfConfig, Period, SmcConfig, Time, Trajectory};
use skinbot_sim::gait::{
    phase_model, phase_timing, step_reference, GaitError, Phase, PhaseReport, Segment, Walk,
    WalkObserver, WalkSample, LIFT_OFF,
};
use skinbot_sim::plant::{split, Plant, Slope};
use skinbot_sim::{ControllerKind, Initial, Reference, Simulation};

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
    let sim = Simulation::from_parts(
        plant,
        reference,
        kind,
        &blf,
        &smc,
        &initial,
        timing,
        cups,
        w.stop_on_adhesion_loss,
    )
    .with_initial_estimate(&preload);
    let mut clearance_min = f64::INFINITY;
    // (before the travel: for a phase that stops before it)
    let mut clearance_early = f64::INFINITY;
    let mut samples = 0u64;
    let mut lifted = false;
    let mut contact: Option<(f64, f64)> = None;
    let mut stopped = false;
    let result = crate::drive::run(sim, |s| {
        let segment = w.segment(s.t);
        let foot = frame.to_world(&s.out.x);
        let clearance = w.fuselage.clearance(&foot);
        let before_lowering = matches!(segment, Segment::Lift | Segment::Travel);
        lifted |= clearance > LIFT_OFF * w.clearance;
        samples += 1;
        if segment == Segment::Travel {
            clearance_min = clearance_min.min(clearance);
        } else if segment == Segment::Lift && lifted {
            clearance_early = clearance_early.min(clearance);
        }
        // a touch after the lift-off, or a foot still on the skin once the lift is over
        let touch = before_lowering && clearance < 0.0 && (lifted || segment == Segment::Travel);
        if touch {
            let (first, deepest) = contact.unwrap_or((s.t, 0.0));
            contact = Some((first, deepest.max(-clearance)));
        }
        let go = obs.sample(&WalkSample {
            index,
            phase: p,
            frame: &frame,
            start_ns,
            segment,
            foot,
            clearance,
            sample: s,
        });
        stopped |= !go;
        go && !(touch && w.stop_on_skin_contact)
    });
    let (q, _) = split(&result.final_state);
    let end = frame.to_world(&model.forward(&q));
    let end_error = (end - target_world).norm();
    let failure = if let Some(fault) = result.faults.first() {
        Some(GaitError::Fault {
            phase: index,
            mover: p.mover.name(),
            fault: *fault,
        })
    } else if stopped {
        Some(GaitError::Interrupted { phase: index })
    } else if let (Some((t, _)), true) = (contact, w.stop_on_skin_contact) {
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
    };
    let n_holder = w.fuselage.normal(&p.holder);
    let n_target = w.fuselage.normal(&p.to);
    let m = &result.metrics;
    let any = m.samples > 0;
    Ok(PhaseReport {
        phase: *p,
        alpha: frame.alpha,
        step_length: (target_world - p.from).norm(),
        // the samples it ran, each a control period (a phase that ran to its end: its
        // durations and settling time)
        elapsed_s: samples as f64 * timing.period_ns() as f64 * 1e-9,
        error_min: if any { m.error_min } else { Vector3::zeros() },
        error_max: if any { m.error_max } else { Vector3::zeros() },
        // over the travel; for a phase that stopped before it, over its lift since the
        // lift-off; 0 (on the skin) before
        clearance_min: [clearance_min, clearance_early, 0.0]
            .into_iter()
            .find(|c| c.is_finite())
            .unwrap_or(0.0),
        skin_contact: contact,
        landing_tilt: n_holder.dot(&n_target).clamp(-1.0, 1.0).acos(),
        // (0 without a sample, as a run's summary says)
        adhesion_margin_min: m.adhesion_min.map_or(0.0, |(v, _, _)| v),
        adhesion_limit: m.adhesion_min.map(|(_, l, t)| (l, t)),
        end,
        end_error,
        failure,
    })
}
