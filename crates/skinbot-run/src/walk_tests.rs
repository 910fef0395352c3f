//! The gait against the geometry it is planned on: a phase ends on its foothold, on the
//! holder's plane, with the foot clear of the skin while it travels.

use crate::phase::run_phase;
use crate::walk::run_walk;
use nalgebra::Vector3;
use skinbot_core::{Period, SkinPoint, SuctionCups, Time, Trajectory, Waypoints};
use skinbot_sim::gait::*;
use skinbot_sim::ControllerKind;

const BLF: ControllerKind = ControllerKind::BlfFuzzy;

fn on(s: f64, phi_deg: f64) -> SkinPoint<f64> {
    SkinPoint {
        s,
        phi: phi_deg.to_radians(),
    }
}

/// One axial step along a rivet line at φ = 45°: the inner frame's foot goes from 0.11 m to
/// 0.29 m ahead of the holder and ends on its foothold, at rest, with the cups holding.
#[test]
fn one_axial_step_ends_on_its_foothold() {
    let w = Walk::paper();
    let p = Phase {
        mover: Which::Inner,
        holder: on(0.0, 45.0),
        from: w.fuselage.point(&on(0.11, 45.0)),
        to: on(0.29, 45.0),
    };
    let r = run_phase(&w, 0, &p, BLF, 0, &mut ()).expect("the step");
    assert_eq!(r.failure, None);
    assert!((r.alpha - 45f64.to_radians()).abs() < 1e-12);
    assert!(r.end_error <= w.tolerance, "{}", r.end_error);
    assert!(
        (w.fuselage.clearance(&r.end)).abs() < w.tolerance,
        "the foot ends on the skin"
    );
    assert!(
        r.clearance_min > 0.5 * w.clearance,
        "clear of the skin: {}",
        r.clearance_min
    );
    assert!((r.step_length - 0.18).abs() < 1e-9);
    assert!(r.landing_tilt.abs() < 1e-12, "an axial step lands flat");
    assert!(
        r.adhesion_margin_min > 0.0,
        "the cups hold: {}",
        r.adhesion_margin_min
    );
    assert!(
        r.error_max.amax().max(r.error_min.amax()) < 5e-3,
        "inside the barrier"
    );
}

/// A circumferential step down the side (φ from 60° to about 69°, the outer frame moving): the
/// target lies below the holder's plane as the cylinder says, and the foot still clears
/// the skin while it travels; it lands tilted by the angle between the two normals.
#[test]
fn a_circumferential_step_reaches_below_the_plane() {
    let w = Walk::paper();
    let r_fus = w.fuselage.radius();
    let at = |arc: f64| on(0.0, 60.0 + (arc / r_fus).to_degrees());
    let p = Phase {
        mover: Which::Outer,
        holder: at(0.0),
        from: w.fuselage.point(&at(0.11)),
        to: at(0.29),
    };
    let frame = w.fuselage.frame(&p.holder);
    let target = frame.to_local(&w.fuselage.point(&p.to));
    assert!(target.z < -0.02, "the skin falls away: {target}");
    let r = run_phase(&w, 3, &p, BLF, 0, &mut ()).expect("the step");
    assert_eq!(r.failure, None);
    assert_eq!(r.elapsed_s, 5.0);
    assert!(r.end_error <= w.tolerance);
    assert!(r.clearance_min > 0.0, "{}", r.clearance_min);
    assert!(
        (r.landing_tilt - 0.29 / r_fus).abs() < 1e-9,
        "{}",
        r.landing_tilt
    );
}

/// A foothold beyond the stroke is refused, naming the waypoint.
#[test]
fn a_foothold_out_of_reach_is_named() {
    let w = Walk::paper();
    let p = Phase {
        mover: Which::Inner,
        holder: on(0.0, 45.0),
        from: w.fuselage.point(&on(0.10, 45.0)),
        to: on(0.50, 45.0),
    };
    let e = run_phase(&w, 7, &p, BLF, 0, &mut ()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("waypoint 7: the foothold is out of reach"),
        "{e}"
    );
}

/// A walk along a rivet line at φ = 45°, then down to the vertical side: planned footholds
/// alternate between the frames, every phase ends on its foothold with its plane inclined
/// by its holder's |φ|, the foot clear of the skin while travelling, and the cups holding.
#[test]
fn a_walk_along_a_rivet_line_and_down_the_side() {
    let w = Walk::paper();
    let r = w.fuselage.radius();
    let path = [
        on(0.0, 45.0),
        on(0.5, 45.0),
        on(0.5, 45.0 + (0.4 / r).to_degrees()),
    ];
    let phases = plan(&w, &path, max_step(&w)).unwrap();
    assert!(phases.len() >= 8, "{}", phases.len());
    for (a, b) in phases.iter().zip(phases.iter().skip(1)) {
        assert_ne!(a.mover, b.mover, "the frames alternate");
    }
    let walk = run_walk(&w, &phases, BLF, &mut ())
        .map_err(|(_, e)| e)
        .expect("the walk");
    assert_eq!(walk.phases.len(), phases.len());
    for p in &walk.phases {
        assert!((p.alpha - p.phase.holder.phi.abs()).abs() < 1f64.to_radians());
        assert!(p.clearance_min > 0.0, "{p:?}");
        assert!(p.adhesion_margin_min > 0.0, "{p:?}");
        assert!(p.end_error <= w.tolerance);
    }
    assert!(walk.distance() > 0.7, "{}", walk.distance());
    let last = walk.phases.last().unwrap();
    let end = w.fuselage.skin_point_of(&last.end);
    assert!(
        (end.s - 0.5).abs() < 0.01 && end.phi > 50f64.to_radians(),
        "{end:?}"
    );
}

#[test]
fn paths_out_of_reach_are_refused_naming_the_waypoint() {
    let w = Walk::paper();
    let e = plan(&w, &[on(0.0, 45.0), on(1.0, f64::NAN)], 0.1).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("waypoint 1: φ = NaN: must be finite"),
        "{e}"
    );
    let e = plan(&w, &[on(0.0, 45.0), on(1.0, 45.0)], 0.5).unwrap_err();
    assert!(e.to_string().contains("at most 0.18"), "{e}");
    let e = plan(&w, &[on(0.0, 45.0), on(0.0, 45.0)], 0.1).unwrap_err();
    assert!(e.to_string().starts_with("waypoint 1: repeats"), "{e}");
}

/// The outer frame closing up behind its holder down the side, with a lift of only 5 mm:
/// the travel line, 5 mm above a start that lies 21 mm below the holder's plane, runs into
/// the skin nearer the holder. The touch is reported when the reference line itself (built
/// here from MODEL.md section 10's definition) enters the skin, give or take the tracking
/// error; with `stop_on_skin_contact` the phase ends in a `SkinContact` fault.
#[test]
fn a_travel_line_through_the_skin_is_a_skin_contact() {
    let mut w = Walk::paper();
    w.clearance = 0.005;
    let r_fus = w.fuselage.radius();
    let at = |arc: f64| on(0.0, 60.0 + (arc / r_fus).to_degrees());
    let p = Phase {
        mover: Which::Outer,
        holder: at(0.0),
        from: w.fuselage.point(&at(0.29)),
        to: at(0.11),
    };
    // where the reference line enters the skin
    let frame = w.fuselage.frame(&p.holder);
    let start = frame.to_local(&p.from);
    let target = frame.to_local(&w.fuselage.point(&p.to));
    let h = Vector3::new(0.0, 0.0, w.clearance);
    let high = Vector3::new(target.x, target.y, start.z + w.clearance);
    let d: Vec<Period> = w
        .durations
        .iter()
        .map(|s| Period::from_secs_f64(*s).unwrap())
        .collect();
    let line = Waypoints::<f64, 8>::try_new(&[start, start + h, high, target], &d).unwrap();
    let t_ref = (1..3000u64)
        .find(|ms| {
            let x = line.sample(Time::from_nanos(ms * 1_000_000)).pos;
            w.fuselage.clearance(&frame.to_world(&x)) < 0.0
        })
        .expect("the reference line enters the skin") as f64
        * 1e-3;
    assert!(t_ref > w.durations[0], "in the travel: {t_ref}");

    w.stop_on_skin_contact = false;
    let r = run_phase(&w, 4, &p, BLF, 0, &mut ()).expect("reported only");
    let (t, depth) = r.skin_contact.expect("a touch");
    assert!(
        (t - t_ref).abs() < 0.1,
        "touch at {t} s, the line at {t_ref} s"
    );
    // the deepest point of the travel line is about 13 mm into the skin (its end, 16 mm
    // below the holder's plane, over skin 3 mm below it), and clearance_min is minus that
    assert!(depth > 0.008 && depth < 0.02, "{depth}");
    assert!(
        (r.clearance_min + depth).abs() < 1e-12,
        "{} {depth}",
        r.clearance_min
    );

    w.stop_on_skin_contact = true;
    let stopped = run_phase(&w, 4, &p, BLF, 0, &mut ()).expect("it ran");
    assert!(
        (stopped.elapsed_s - t).abs() < 2e-3,
        "it stopped at the touch: {}",
        stopped.elapsed_s
    );
    match stopped.failure {
        Some(GaitError::SkinContact {
            phase: 4,
            mover: "outer",
            time_s,
        }) => {
            assert_eq!(time_s, t);
        }
        other => panic!("{other:?}"),
    }
    // with the default lift the same step clears the skin
    w.clearance = Walk::paper().clearance;
    let r = run_phase(&w, 4, &p, BLF, 0, &mut ()).expect("the step");
    assert_eq!(r.skin_contact, None);
    assert!(r.clearance_min > 0.0);
}

/// The observer of a walk sees every sample of every phase once, in mission time without
/// gaps or overlaps, with the segment of the step it falls in, and one `phase_end` per
/// phase; returning false stops the walk as interrupted.
#[test]
fn a_walks_observer_sees_mission_time() {
    #[derive(Default)]
    struct Seen {
        times: Vec<u64>,
        ends: Vec<(usize, u64)>,
        segments: Vec<(f64, Segment)>,
        stop_after: Option<usize>,
    }
    impl WalkObserver for Seen {
        fn sample(&mut self, s: &WalkSample<'_>) -> bool {
            self.times.push(s.start_ns + s.sample.time_ns);
            self.segments.push((s.sample.t, s.segment));
            assert!(
                (s.foot - s.frame.to_world(&s.sample.out.x)).norm() < 1e-12,
                "the foot is x in world coordinates"
            );
            self.stop_after.is_none_or(|n| self.times.len() < n)
        }
        fn phase_end(&mut self, i: usize, start_ns: u64, r: Result<&PhaseReport, &GaitError>) {
            assert!(r.is_ok() || self.stop_after.is_some());
            self.ends.push((i, start_ns));
        }
    }
    let w = Walk::paper();
    let path = [on(0.0, 30.0), on(0.3, 30.0)];
    let phases = plan(&w, &path, max_step(&w)).unwrap();
    let n = phases.len() as u64;
    assert!(n >= 3, "{phases:?}");
    let mut seen = Seen::default();
    run_walk(&w, &phases, BLF, &mut seen)
        .map_err(|(_, e)| e)
        .unwrap();
    let period = 1_000_000_000 / u64::from(w.rate_hz);
    let per_phase = ((w.durations.iter().sum::<f64>() + w.settle_s) * w.rate_hz as f64) as u64;
    assert_eq!(seen.times.len() as u64, n * per_phase);
    for (i, t) in seen.times.iter().enumerate() {
        assert_eq!(*t, i as u64 * period, "sample {i}");
    }
    assert_eq!(
        seen.ends,
        (0..n)
            .map(|i| (i as usize, i * per_phase * period))
            .collect::<Vec<_>>()
    );
    for (t, seg) in &seen.segments {
        let want = match *t {
            t if t < 1.0 => Segment::Lift,
            t if t < 3.0 => Segment::Travel,
            t if t < 4.0 => Segment::Lower,
            _ => Segment::Settle,
        };
        assert_eq!(*seg, want, "t = {t}");
    }
    let mut seen = Seen {
        stop_after: Some(per_phase as usize + 10),
        ..Seen::default()
    };
    let (done, e) = run_walk(&w, &phases, BLF, &mut seen).unwrap_err();
    assert!(matches!(e, GaitError::Interrupted { phase: 1 }), "{e}");
    assert_eq!(done.phases.len(), 1);
    let partial = done.failed.expect("the interrupted phase's report");
    assert_eq!(partial.failure, Some(e));
    assert_eq!(partial.phase.mover, phases[1].mover);
    assert_eq!(seen.ends.len(), 2, "the interrupted phase ends too");
}

/// MODEL.md section 12: the whole ring is walkable. Down the lower side, across the belly at
/// φ = ±180° (the shorter way round, not back over the crown), one step along the axis and
/// back up: every phase ends on its foothold with the cups holding and the foot clear of the
/// skin, and the walk's feet really pass under the belly (world z near −R).
#[test]
fn a_walk_under_the_belly_and_back() {
    let mut w = Walk::paper();
    for f in [&mut w.inner, &mut w.outer] {
        f.cups = SuctionCups::try_new(4, 0.06, 60e3, 0.5, 0.15, f.m).unwrap();
    }
    let path = [
        on(0.0, 160.0),
        on(0.0, -170.0),
        on(0.2, -170.0),
        on(0.2, 160.0),
    ];
    let phases = plan(&w, &path, 0.18).expect("the plan");
    // 30° each way round the belly (about 1.04 m each) and 0.2 m along: about 2.3 m, so at
    // least 2.3 / 0.18 inner steps and as many outer ones
    assert!(phases.len() >= 26, "{}", phases.len());
    assert!(
        phases
            .iter()
            .all(|p| p.holder.phi.abs() >= 155f64.to_radians()),
        "never back over the crown"
    );
    let walk = run_walk(&w, &phases, BLF, &mut ()).expect("the walk");
    assert_eq!(walk.phases.len(), phases.len());
    let mut lowest = f64::INFINITY;
    for p in &walk.phases {
        assert_eq!(p.failure, None);
        assert!(p.alpha > 150f64.to_radians(), "{}", p.alpha.to_degrees());
        assert!(p.adhesion_margin_min > 0.0, "{p:?}");
        assert!(p.clearance_min > 0.0, "{p:?}");
        assert!(p.end_error <= w.tolerance, "{p:?}");
        lowest = lowest.min(p.end.z);
    }
    assert!(lowest < -0.999 * w.fuselage.radius(), "{lowest}");
    let inner = walk
        .phases
        .iter()
        .rev()
        .find(|p| p.phase.mover == Which::Inner);
    let end = w.fuselage.skin_point_of(&inner.unwrap().end);
    assert!(
        (end.s - 0.2).abs() < 0.01 && (end.phi.to_degrees() - 160.0).abs() < 0.5,
        "{end:?}"
    );
}

/// A U-turn 1.5° (5 cm) wide at the end of 0.7 m: the frames cannot pass each other at the
/// turn (the travel would bring the arm nearer than the stroke's near end). Refused, naming
/// where (the planner used to stop placing footholds 0.62 m along the way back, and walk part
/// of the path without an error).
#[test]
fn a_path_the_gait_cannot_follow_is_refused_where_it_sticks() {
    let w = Walk::paper();
    let path = [on(0.0, 45.0), on(0.7, 45.0), on(0.7, 46.5), on(0.0, 46.5)];
    let e = plan(&w, &path, 0.18).unwrap_err().to_string();
    assert!(e.starts_with("waypoint 3: the walk gets stuck"), "{e}");
    let total = 1.4 + 1.98 * 1.5f64.to_radians();
    assert!(e.contains(&format!("of {total:.3} m")), "{e}");
}
