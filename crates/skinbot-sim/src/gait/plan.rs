//! The planner: footholds along an inspection path (skinbot-run walks them).
//!
//! The gait is an inchworm along the path: the outer frame starts holding at the path's first
//! point and the inner frame's foot just ahead of it (the stroke's near end, 1 cm inside). In
//! each phase the mover's foot travels along its arm from one end of the usable stroke to the
//! other, so each phase advances one step and θr stays nearly constant (away from the
//! singular r = 0); the frames alternate. Distances along the path are measured on the skin
//! unrolled, (s, R φ).

use nalgebra::Vector2;
use skinbot_core::{Model, SkinPoint};

use super::{phase_model, GaitError, Phase, Walk, Which};

/// How far inside each end of the stroke a foothold is planned, m: room for the lift (the
/// foot rises h above the plane) and for the tracking error.
pub const STROKE_MARGIN: f64 = 0.01;

/// Most phases a walk may plan (at 0.18 m a step, about 9 km).
pub const MAX_PHASES: usize = 100_000;

/// How near the moving foot's travel may pass the holder's foothold: the stroke's near end
/// less half [`STROKE_MARGIN`].
pub fn passing_gap(w: &Walk) -> f64 {
    w.stroke.0 + 0.5 * STROKE_MARGIN
}

/// The longest step the stroke allows: its length less [`STROKE_MARGIN`] at each end.
pub fn max_step(w: &Walk) -> f64 {
    w.stroke.1 - w.stroke.0 - 2.0 * STROKE_MARGIN
}

/// The path unrolled: cumulative lengths and points (s, R φ).
struct Unrolled {
    pts: Vec<Vector2<f64>>,
    at: Vec<f64>,
    radius: f64,
}

impl Unrolled {
    /// `path` on the skin of `radius` unrolled continuously: each waypoint's angle from the
    /// last, the shorter way round. Refused, naming the waypoint: a path of fewer than two
    /// points, a non-finite point, a point that repeats the one before it.
    fn new(path: &[SkinPoint<f64>], radius: f64) -> Result<Self, GaitError> {
        if path.len() < 2 {
            return Err(GaitError::Reach {
                waypoint: path.len(),
                reason: "a path needs at least two points".into(),
            });
        }
        let mut pts: Vec<Vector2<f64>> = Vec::with_capacity(path.len());
        let mut at: Vec<f64> = Vec::with_capacity(path.len());
        for (i, p) in path.iter().enumerate() {
            if !p.s.is_finite() {
                return Err(GaitError::Reach {
                    waypoint: i,
                    reason: format!("s = {}: must be finite (m along the fuselage)", p.s),
                });
            }
            if !p.phi.is_finite() {
                return Err(GaitError::Reach {
                    waypoint: i,
                    reason: format!("φ = {}: must be finite (degrees from the crown)", p.phi),
                });
            }
            // unrolled continuously: each waypoint's angle from the last, the shorter way round
            let c = match pts.last() {
                Some(prev) => prev.y + radius * wrap(p.phi - prev.y / radius),
                None => radius * wrap(p.phi),
            };
            let u = Vector2::new(p.s, c);
            let a = match (pts.last(), at.last()) {
                (Some(prev), Some(a)) => {
                    let d = (u - *prev).norm();
                    if d < 1e-9 {
                        return Err(GaitError::Reach {
                            waypoint: i,
                            reason: "repeats the point before it".into(),
                        });
                    }
                    a + d
                }
                _ => 0.0,
            };
            pts.push(u);
            at.push(a);
        }
        Ok(Self { pts, at, radius })
    }

    fn total(&self) -> f64 {
        self.at.last().copied().unwrap_or(0.0)
    }

    /// The skin point at arc length `a` and the index of the waypoint ending its segment.
    fn point(&self, a: f64) -> (SkinPoint<f64>, usize) {
        let i = self
            .at
            .partition_point(|x| *x < a)
            .clamp(1, self.pts.len() - 1);
        let (a0, a1) = (self.at[i - 1], self.at[i]);
        let f = if a1 > a0 {
            ((a - a0) / (a1 - a0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let u = self.pts[i - 1] + (self.pts[i] - self.pts[i - 1]) * f;
        (
            SkinPoint {
                s: u.x,
                phi: wrap(u.y / self.radius),
            },
            i,
        )
    }
}

/// Plans the phases of a walk along `path` with steps of at most `step` m. φ may lie anywhere
/// on the ring (MODEL.md section 12: under the belly too); between two waypoints the path
/// takes the shorter way round, so a path may cross φ = ±180°. Refused, naming the waypoint:
/// a non-finite point, a repeated point, a path of fewer than two points, a path the feet
/// cannot follow to its end (where they got stuck); and naming the value: a step longer than
/// the stroke allows. Every planned foothold is checked reachable (inverse kinematics and the
/// guards) from its holder.
pub fn plan(w: &Walk, path: &[SkinPoint<f64>], step: f64) -> Result<Vec<Phase>, GaitError> {
    plan_segments(w, path, step).map(|(phases, _)| phases)
}

/// [`plan`], and for each phase the path segment (i: from waypoint i to i + 1) of the inner
/// frame's next foothold: its own for a phase the inner frame moves in, the next inner
/// phase's for one the outer frame moves in. The inner frame lands on every waypoint: no
/// corner of the path is cut.
pub fn plan_segments(
    w: &Walk,
    path: &[SkinPoint<f64>],
    step: f64,
) -> Result<(Vec<Phase>, Vec<usize>), GaitError> {
    let usable = max_step(w);
    if !(step.is_finite() && step > 0.0 && step <= usable + 1e-12) {
        return Err(GaitError::Step { step, max: usable });
    }
    let planner = Planner {
        w,
        path: Unrolled::new(path, w.fuselage.radius())?,
        step,
        near: w.stroke.0 + STROKE_MARGIN,
        far: w.stroke.1 - STROKE_MARGIN,
        pass: passing_gap(w),
    };
    let (phases, mut segments) = planner.phases()?;
    next_inner_segments(&phases, &mut segments);
    Ok((phases, segments))
}

/// The walk along an unrolled path and the stroke's limits on each foothold.
struct Planner<'a> {
    w: &'a Walk,
    path: Unrolled,
    /// The longest step, m.
    step: f64,
    /// The stroke's near end plus [`STROKE_MARGIN`]: the shortest arm to a foothold, m.
    near: f64,
    /// Its far end less [`STROKE_MARGIN`]: the longest, m.
    far: f64,
    /// How near the moving foot may pass the holder's foothold ([`passing_gap`]), m.
    pass: f64,
}

impl Planner<'_> {
    /// The phases, the frames taking turns from the inner one, until the inner frame reaches
    /// the path's end; and for each phase the path segment of its foothold.
    fn phases(&self) -> Result<(Vec<Phase>, Vec<usize>), GaitError> {
        let (w, path) = (self.w, &self.path);
        let total = path.total();
        // (inner, outer) positions along the path
        let (mut a_inner, mut a_outer) = (self.near, 0.0);
        let mut mover = Which::Inner;
        let mut phases = Vec::new();
        let mut segments: Vec<usize> = Vec::new();
        loop {
            let (from, holder) = match mover {
                Which::Inner => (a_inner, a_outer),
                Which::Outer => (a_outer, a_inner),
            };
            let (h, _) = path.point(holder);
            let to = self.foothold(mover, from, holder, &h);
            if to <= from + 1e-9 {
                if a_inner >= total - 1e-9 {
                    break;
                }
                // neither frame can move on before the inner one reaches the path's end:
                // refused, never a walk that stops short
                return Err(self.stuck(a_inner));
            }
            let (f, _) = path.point(from);
            let (t, waypoint) = path.point(to);
            let phase = Phase {
                mover,
                holder: h,
                from: w.fuselage.point(&f),
                to: t,
            };
            reachable(w, &phase, waypoint)?;
            phases.push(phase);
            segments.push(waypoint - 1);
            match mover {
                Which::Inner => a_inner = to,
                Which::Outer => a_outer = to,
            }
            mover = match mover {
                Which::Inner => Which::Outer,
                Which::Outer => Which::Inner,
            };
            if phases.len() > MAX_PHASES {
                // refused rather than cut short: a walk that silently stops is worse than none
                return Err(self.too_long());
            }
        }
        if phases.is_empty() {
            return Err(GaitError::Reach {
                waypoint: path.pts.len() - 1,
                reason: format!(
                    "the path is {total:.4} m long on the skin: a walk needs more than {} m (the inner frame starts that far along it)",
                    self.near
                ),
            });
        }
        Ok((phases, segments))
    }

    /// Where along the path the `mover`'s foot, at `from`, lands with its holder at `holder`
    /// (the skin point `h`): a step on, no farther than the stroke reaches from the holder,
    /// or `from` itself when it cannot move.
    fn foothold(&self, mover: Which, from: f64, holder: f64, h: &SkinPoint<f64>) -> f64 {
        let (w, path) = (self.w, &self.path);
        let total = path.total();
        let frame = w.fuselage.frame(h);
        // the arm's length to a point of the path: at a corner of the path it is shorter than
        // the distance along it
        let r_to = |a: f64| frame.to_local(&w.fuselage.point(&path.point(a).0)).norm();
        // the arm's shortest length on the travel from `from` to a point of the path: the
        // travel is a straight line in the holder's plane, and may pass the holder nearer
        // than either end (where the path turns back past it)
        let start = frame.to_local(&w.fuselage.point(&path.point(from).0)).xy();
        let passes = |a: f64| {
            let end = frame.to_local(&w.fuselage.point(&path.point(a).0)).xy();
            let d = end - start;
            let t = if d.norm_squared() > 0.0 {
                (-start.dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (start + d * t).norm()
        };
        let mut to = match mover {
            // never past the next waypoint: the inner frame lands on every corner
            Which::Inner => {
                let corner = path.at[path.at.partition_point(|x| *x <= from + 1e-9)..]
                    .first()
                    .copied()
                    .unwrap_or(total);
                (from + self.step).min(corner).min(total)
            }
            Which::Outer => (from + self.step).min(holder - self.near),
        };
        // passing the holder, the arm may come within half the margin of the stroke's end
        if mover == Which::Outer {
            // close up behind the holder, but no nearer than the stroke's near end allows
            while to > from && (r_to(to) < self.near || passes(to) < self.pass) {
                to -= 1e-3;
            }
        } else {
            // ahead of the holder, no farther than its far end (the skin falling away from
            // the plane lengthens the arm)
            while to > from && (r_to(to) > self.far || passes(to) < self.pass) {
                to -= 1e-3;
            }
        }
        to
    }

    /// The walk stuck with the inner frame `a_inner` m along the path, where it is.
    fn stuck(&self, a_inner: f64) -> GaitError {
        let total = self.path.total();
        let (at_point, waypoint) = self.path.point(a_inner);
        GaitError::Reach {
            waypoint,
            reason: format!(
                "the walk gets stuck {a_inner:.3} m along the path of {total:.3} m, at s = {:.3} m, φ = {:.1}° (no foothold within the stroke for the frame whose turn it is): the path turns too sharply there for the gait",
                at_point.s,
                at_point.phi.to_degrees()
            ),
        }
    }

    /// A path that needs more than [`MAX_PHASES`] phases.
    fn too_long(&self) -> GaitError {
        let (total, step) = (self.path.total(), self.step);
        GaitError::Reach {
            waypoint: self.path.pts.len() - 1,
            reason: format!(
                "the path of {total:.1} m needs more than {MAX_PHASES} phases (about {} at two a step of {step} m): at most {MAX_PHASES}",
                2.0 * (total / step).ceil()
            ),
        }
    }
}

/// Each phase's inner next foothold: an outer phase takes the next inner phase's segment.
fn next_inner_segments(phases: &[Phase], segments: &mut [usize]) {
    let mut next = phases
        .iter()
        .zip(segments.iter())
        .rev()
        .find(|(p, _)| p.mover == Which::Inner)
        .map_or(0, |(_, seg)| *seg);
    for (p, seg) in phases.iter().zip(segments.iter_mut()).rev() {
        if p.mover == Which::Inner {
            next = *seg;
        } else {
            *seg = next;
        }
    }
}

/// An angle wrapped to (-π, π], rad.
pub fn wrap(phi: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = phi - tau * (phi / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// The phase's start and foothold are inside the mover's reach from its holder.
fn reachable(w: &Walk, p: &Phase, waypoint: usize) -> Result<(), GaitError> {
    let frame = w.fuselage.frame(&p.holder);
    let mover = match p.mover {
        Which::Inner => &w.inner,
        Which::Outer => &w.outer,
    };
    let model: Model<f64> = phase_model(w, mover, frame.alpha)?;
    for (what, world) in [("start", p.from), ("foothold", w.fuselage.point(&p.to))] {
        let local = frame.to_local(&world);
        model.inverse(&local).map_err(|f| GaitError::Reach {
            waypoint,
            reason: format!(
                "the {} frame's {what} is out of reach of its holder: {f}",
                p.mover.name()
            ),
        })?;
    }
    Ok(())
}
