//! Reference trajectories x_d(t) with analytic ẋ_d and ẍ_d (no numeric derivatives).

use nalgebra::Vector3;

use crate::fault::ParamError;
use crate::{c, to_f32, Real};

/// One sample of a reference: position (m), velocity (m/s), acceleration (m/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefSample<T> {
    /// x_d, m.
    pub pos: Vector3<T>,
    /// ẋ_d, m/s.
    pub vel: Vector3<T>,
    /// ẍ_d, m/s².
    pub acc: Vector3<T>,
}

/// A reference trajectory, sampled at time `t` in seconds.
pub trait Trajectory<T: Real> {
    /// x_d, ẋ_d, ẍ_d at time `t` (s).
    fn sample(&self, t: T) -> RefSample<T>;
}

/// Per-axis sinusoid x_i(t) = o_i + A_i sin(ω_i t + φ_i) (paper Section 5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoid<T> {
    /// Offset o, m.
    pub offset: Vector3<T>,
    /// Amplitude A, m.
    pub amplitude: Vector3<T>,
    /// Angular frequency ω, rad/s.
    pub omega: Vector3<T>,
    /// Phase φ, rad.
    pub phase: Vector3<T>,
}

impl<T: Real> Sinusoid<T> {
    /// The paper's reference: x_d = [1 + 0.5 sin(πt/3), 1 + 0.5 cos(πt/3), 1 + 0.5 sin(πt/3)] m
    /// (the cosine is a sine with phase π/2).
    pub fn paper() -> Self {
        let w = T::pi() / c(3.0);
        Self {
            offset: Vector3::repeat(T::one()),
            amplitude: Vector3::repeat(c(0.5)),
            omega: Vector3::repeat(w),
            phase: Vector3::new(T::zero(), T::frac_pi_2(), T::zero()),
        }
    }

    /// Validated construction: every value finite.
    pub fn try_new(
        offset: Vector3<T>,
        amplitude: Vector3<T>,
        omega: Vector3<T>,
        phase: Vector3<T>,
    ) -> Result<Self, ParamError> {
        for (name, v) in [
            ("offset", offset),
            ("amplitude", amplitude),
            ("omega", omega),
            ("phase", phase),
        ] {
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(ParamError {
                    field: name,
                    value: to_f32(*bad),
                    allowed: "finite",
                });
            }
        }
        Ok(Self {
            offset,
            amplitude,
            omega,
            phase,
        })
    }
}

impl<T: Real> Trajectory<T> for Sinusoid<T> {
    fn sample(&self, t: T) -> RefSample<T> {
        let arg = self.omega * t + self.phase;
        let sn = arg.map(|v| v.sin());
        let cs = arg.map(|v| v.cos());
        let aw = self.amplitude.component_mul(&self.omega);
        RefSample {
            pos: self.offset + self.amplitude.component_mul(&sn),
            vel: aw.component_mul(&cs),
            acc: -aw.component_mul(&self.omega).component_mul(&sn),
        }
    }
}

/// Hold one point: ẋ_d = ẍ_d = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold<T> {
    /// The point, m.
    pub pos: Vector3<T>,
}

impl<T: Real> Trajectory<T> for Hold<T> {
    fn sample(&self, _t: T) -> RefSample<T> {
        RefSample {
            pos: self.pos,
            vel: Vector3::zeros(),
            acc: Vector3::zeros(),
        }
    }
}

/// A rest-to-rest path through up to `N` waypoints, each segment a quintic
/// s(u) = 10u³ − 15u⁴ + 6u⁵ (zero velocity and acceleration at both ends): the shape of an
/// inspection path that stops at each point. Before the start it holds the first point,
/// after the end the last.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoints<T, const N: usize> {
    points: [Vector3<T>; N],
    /// durations[i] is the time from point i to point i + 1 (the last entry is unused).
    durations: [T; N],
    len: usize,
}

impl<T: Real, const N: usize> Waypoints<T, N> {
    /// Builds a path from `points` (at least 1, at most `N`) and one segment duration (s, > 0)
    /// per pair of consecutive points.
    pub fn try_new(points: &[Vector3<T>], durations: &[T]) -> Result<Self, ParamError> {
        if points.is_empty() || points.len() > N {
            return Err(ParamError {
                field: "points",
                value: points.len() as f32,
                allowed: "between 1 and the path capacity of points",
            });
        }
        if durations.len() + 1 != points.len() {
            return Err(ParamError {
                field: "durations",
                value: durations.len() as f32,
                allowed: "one fewer than the number of points",
            });
        }
        let mut p = [Vector3::zeros(); N];
        let mut d = [T::one(); N];
        for (slot, v) in p.iter_mut().zip(points) {
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(ParamError {
                    field: "points",
                    value: to_f32(*bad),
                    allowed: "finite",
                });
            }
            *slot = *v;
        }
        for (slot, v) in d.iter_mut().zip(durations) {
            if !(v.is_finite() && *v > T::zero()) {
                return Err(ParamError {
                    field: "durations",
                    value: to_f32(*v),
                    allowed: "finite and > 0",
                });
            }
            *slot = *v;
        }
        Ok(Self {
            points: p,
            durations: d,
            len: points.len(),
        })
    }

    /// Total duration of the path, s.
    pub fn duration(&self) -> T {
        self.durations
            .iter()
            .take(self.len.saturating_sub(1))
            .fold(T::zero(), |a, d| a + *d)
    }
}

impl<T: Real, const N: usize> Trajectory<T> for Waypoints<T, N> {
    fn sample(&self, t: T) -> RefSample<T> {
        let hold = |p: Vector3<T>| RefSample {
            pos: p,
            vel: Vector3::zeros(),
            acc: Vector3::zeros(),
        };
        let mut start = T::zero();
        let segs = self.len.saturating_sub(1);
        let mut prev = match self.points.first() {
            Some(p) => *p,
            None => return hold(Vector3::zeros()),
        };
        if t <= T::zero() {
            return hold(prev);
        }
        for (p, d) in self
            .points
            .iter()
            .skip(1)
            .zip(self.durations.iter())
            .take(segs)
        {
            let end = start + *d;
            if t < end {
                let u = (t - start) / *d;
                let (u2, u3) = (u * u, u * u * u);
                let s = u3 * (c::<T>(10.0) - c::<T>(15.0) * u + c::<T>(6.0) * u2);
                let sd = u2 * (c::<T>(30.0) - c::<T>(60.0) * u + c::<T>(30.0) * u2) / *d;
                let sdd = u * (c::<T>(60.0) - c::<T>(180.0) * u + c::<T>(120.0) * u2) / (*d * *d);
                let delta = p - prev;
                return RefSample {
                    pos: prev + delta * s,
                    vel: delta * sd,
                    acc: delta * sdd,
                };
            }
            start = end;
            prev = *p;
        }
        hold(prev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::*;

    /// ẋ_d and ẍ_d are the derivatives of x_d (central differences).
    fn derivatives_match<T: Real>(tol: f64) {
        let pts = [
            Vector3::new(c(1.0), c(1.0), c(1.0)),
            Vector3::new(c(1.2), c(0.9), c(1.1)),
            Vector3::new(c(1.2), c(1.3), c(1.0)),
        ];
        let w = Waypoints::<T, 4>::try_new(&pts, &[c(2.0), c(1.5)]).unwrap();
        let s = Sinusoid::<T>::paper();
        let h = step_for::<T>();
        for i in 1..35 {
            let t: T = c(i as f64 * 0.1 + 0.013);
            for traj in [&w as &dyn Trajectory<T>, &s] {
                let (a, b, m) = (traj.sample(t + h), traj.sample(t - h), traj.sample(t));
                for k in 0..3 {
                    assert_close((a.pos[k] - b.pos[k]) / (h + h), m.vel[k], tol, "ẋ_d");
                    assert_close((a.vel[k] - b.vel[k]) / (h + h), m.acc[k], tol, "ẍ_d");
                }
            }
        }
        // rest at every waypoint, through every point
        for (t, p) in [(0.0, 0), (2.0, 1), (3.5, 2), (10.0, 2)] {
            let r = w.sample(c(t));
            assert_close(
                (r.pos - pts[p]).norm(),
                T::zero(),
                tol,
                "passes the waypoint",
            );
            assert_close(r.vel.norm(), T::zero(), tol, "at rest at the waypoint");
        }
        assert_close(w.duration(), c(3.5), tol, "duration");
        // the paper's reference at t = 0: [1, 1.5, 1]
        let p0 = s.sample(T::zero()).pos;
        assert_close(p0.y, c(1.5), tol, "paper y_d(0)");
    }

    gen_tests!(derivatives_match, 2e-2, 1e-6);

    #[test]
    fn waypoints_refuse_bad_input() {
        let p = [Vector3::new(1.0, 1.0, 1.0), Vector3::new(1.0, 1.0, 1.2)];
        assert_eq!(
            Waypoints::<f64, 1>::try_new(&p, &[1.0]).unwrap_err().field,
            "points"
        );
        assert_eq!(
            Waypoints::<f64, 4>::try_new(&p, &[]).unwrap_err().field,
            "durations"
        );
        assert_eq!(
            Waypoints::<f64, 4>::try_new(&p, &[0.0]).unwrap_err().field,
            "durations"
        );
    }
}
