//! Reference trajectories x_d(t) with analytic ẋ_d and ẍ_d (no numeric derivatives),
//! sampled at an integer [`Time`].
//!
//! Each reference reduces the integer time before it converts anything to float (a
//! sinusoid takes the time modulo its whole-nanosecond period; a path finds its segment in
//! integer nanoseconds), so an `f32` reference is as precise after days as at t = 0.

use nalgebra::Vector3;

use crate::time::{Period, Time, NS_PER_S};
use crate::validate::{check_count, check_each, Limit, ParamError};
use crate::{c, Real};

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

/// A reference trajectory, sampled at an integer time (use [`Time::at_tick`] in a control
/// loop).
pub trait Trajectory<T: Real> {
    /// x_d, ẋ_d, ẍ_d at time `t`.
    fn sample(&self, t: Time) -> RefSample<T>;
}

/// Nanoseconds as `T` seconds, for a count already reduced to a short span.
#[inline]
fn secs<T: Real>(ns: u64) -> T {
    c::<T>(ns as f64) / c::<T>(NS_PER_S as f64)
}

/// Per-axis sinusoid x_i(t) = o_i + A_i sin(2π t / P_i + φ_i) (paper Section 5), with a
/// whole-nanosecond period P_i per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoid<T> {
    offset: Vector3<T>,
    amplitude: Vector3<T>,
    period: [Period; 3],
    phase: Vector3<T>,
    omega: Vector3<T>,
}

impl<T: Real> Sinusoid<T> {
    /// The paper's reference: x_d = [1 + 0.5 sin(πt/3), 1 + 0.5 cos(πt/3), 1 + 0.5 sin(πt/3)] m
    /// (period 6 s; the cosine is a sine with phase π/2).
    pub fn paper() -> Self {
        let p = Period::from_nanos(6 * NS_PER_S).unwrap_or(Period::PAPER);
        Self::build(
            Vector3::repeat(T::one()),
            Vector3::repeat(c(0.5)),
            [p; 3],
            Vector3::new(T::zero(), T::frac_pi_2(), T::zero()),
        )
    }

    /// Validated construction: offset (m), amplitude (m) and phase (rad) finite; the periods
    /// are validated [`Period`]s.
    pub fn try_new(
        offset: Vector3<T>,
        amplitude: Vector3<T>,
        period: [Period; 3],
        phase: Vector3<T>,
    ) -> Result<Self, ParamError> {
        check_each("offset", offset.iter(), Limit::Finite)?;
        check_each("amplitude", amplitude.iter(), Limit::Finite)?;
        check_each("phase", phase.iter(), Limit::Finite).map_err(ParamError::in_radians)?;
        Ok(Self::build(offset, amplitude, period, phase))
    }

    fn build(
        offset: Vector3<T>,
        amplitude: Vector3<T>,
        period: [Period; 3],
        phase: Vector3<T>,
    ) -> Self {
        let omega = Vector3::new(
            T::two_pi() / period[0].secs::<T>(),
            T::two_pi() / period[1].secs::<T>(),
            T::two_pi() / period[2].secs::<T>(),
        );
        Self {
            offset,
            amplitude,
            period,
            phase,
            omega,
        }
    }

    /// Offset o, m.
    pub fn offset(&self) -> Vector3<T> {
        self.offset
    }

    /// Amplitude A, m.
    pub fn amplitude(&self) -> Vector3<T> {
        self.amplitude
    }

    /// Period P per axis.
    pub fn period(&self) -> [Period; 3] {
        self.period
    }

    /// Phase φ, rad.
    pub fn phase(&self) -> Vector3<T> {
        self.phase
    }

    /// Angular frequency ω = 2π / P, rad/s.
    pub fn omega(&self) -> Vector3<T> {
        self.omega
    }
}

impl<T: Real> Trajectory<T> for Sinusoid<T> {
    fn sample(&self, t: Time) -> RefSample<T> {
        // the time within each axis's period, in integers, then ω · that + φ
        let mut arg = self.phase;
        for ((a, p), w) in arg
            .iter_mut()
            .zip(self.period.iter())
            .zip(self.omega.iter())
        {
            *a += *w * secs::<T>(t.nanos() % p.nanos_nonzero());
        }
        // one sine and cosine per distinct argument (the paper's x and z axes share theirs)
        let sc = crate::fastmath::sin_cos::<T>;
        let t0 = sc(arg.x);
        let t1 = if arg.y == arg.x { t0 } else { sc(arg.y) };
        let t2 = if arg.z == arg.x {
            t0
        } else if arg.z == arg.y {
            t1
        } else {
            sc(arg.z)
        };
        let sn = Vector3::new(t0.0, t1.0, t2.0);
        let cs = Vector3::new(t0.1, t1.1, t2.1);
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
    pos: Vector3<T>,
}

impl<T: Real> Hold<T> {
    /// Holds `position` (m, finite).
    pub fn try_new(position: Vector3<T>) -> Result<Self, ParamError> {
        check_each("position", position.iter(), Limit::Finite)?;
        Ok(Self { pos: position })
    }

    /// The point, m.
    pub fn position(&self) -> Vector3<T> {
        self.pos
    }
}

impl<T: Real> Trajectory<T> for Hold<T> {
    fn sample(&self, _t: Time) -> RefSample<T> {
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
/// after the end the last. Segment durations are whole nanoseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoints<T, const N: usize> {
    points: [Vector3<T>; N],
    /// durations[i] is the time from point i to point i + 1 (the last entry is unused).
    durations: [Period; N],
    len: usize,
}

impl<T: Real, const N: usize> Waypoints<T, N> {
    /// Builds a path from `points` (at least 1, at most `N`, finite, m) and one segment
    /// duration per pair of consecutive points.
    pub fn try_new(points: &[Vector3<T>], durations: &[Period]) -> Result<Self, ParamError> {
        check_count(
            "points",
            points.len(),
            1,
            u32::try_from(N).unwrap_or(u32::MAX),
        )?;
        let segments = u32::try_from(points.len() - 1).unwrap_or(u32::MAX);
        check_count("durations", durations.len(), segments, segments)
            .map_err(|e| e.because("one duration per segment"))?;
        let mut p = [Vector3::zeros(); N];
        let mut d = [Period::PAPER; N];
        for (i, (slot, v)) in p.iter_mut().zip(points).enumerate() {
            check_each("points", v.iter(), Limit::Finite).map_err(|e| {
                let j = usize::from(e.index.unwrap_or(0));
                e.at2(i, j)
            })?;
            *slot = *v;
        }
        for (slot, v) in d.iter_mut().zip(durations) {
            *slot = *v;
        }
        Ok(Self {
            points: p,
            durations: d,
            len: points.len(),
        })
    }

    /// The waypoints, m.
    pub fn points(&self) -> &[Vector3<T>] {
        self.points.get(..self.len).unwrap_or(&[])
    }

    /// Total duration of the path.
    pub fn duration(&self) -> Time {
        let ns = self
            .durations
            .iter()
            .take(self.len.saturating_sub(1))
            .fold(0u64, |a, d| a.saturating_add(d.nanos()));
        Time::from_nanos(ns)
    }
}

impl<T: Real, const N: usize> Trajectory<T> for Waypoints<T, N> {
    fn sample(&self, t: Time) -> RefSample<T> {
        let hold = |p: Vector3<T>| RefSample {
            pos: p,
            vel: Vector3::zeros(),
            acc: Vector3::zeros(),
        };
        let segs = self.len.saturating_sub(1);
        let mut prev = match self.points.first() {
            Some(p) => *p,
            None => return hold(Vector3::zeros()),
        };
        let mut start = 0u64;
        for (p, d) in self
            .points
            .iter()
            .skip(1)
            .zip(self.durations.iter())
            .take(segs)
        {
            let end = start.saturating_add(d.nanos());
            if t.nanos() < end {
                let dn = d.nanos();
                let u = c::<T>((t.nanos() - start) as f64) / c::<T>(dn as f64);
                let ds = secs::<T>(dn);
                let (u2, u3) = (u * u, u * u * u);
                let s = u3 * (c::<T>(10.0) - c::<T>(15.0) * u + c::<T>(6.0) * u2);
                let sd = u2 * (c::<T>(30.0) - c::<T>(60.0) * u + c::<T>(30.0) * u2) / ds;
                let sdd = u * (c::<T>(60.0) - c::<T>(180.0) * u + c::<T>(120.0) * u2) / (ds * ds);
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

    fn ms(v: u64) -> Period {
        Period::from_nanos(v * 1_000_000).unwrap()
    }

    /// ẋ_d and ẍ_d are the derivatives of x_d (central differences).
    fn derivatives_match<T: Real>(tol: f64) {
        let pts = [
            Vector3::new(c(1.0), c(1.0), c(1.0)),
            Vector3::new(c(1.2), c(0.9), c(1.1)),
            Vector3::new(c(1.2), c(1.3), c(1.0)),
        ];
        let w = Waypoints::<T, 4>::try_new(&pts, &[ms(2000), ms(1500)]).unwrap();
        let s = Sinusoid::<T>::paper();
        let h_ns: u64 = if core::mem::size_of::<T>() == 4 {
            3_000_000
        } else {
            1_000
        };
        let h: T = c(h_ns as f64 * 1e-9);
        for i in 1..35u64 {
            let t = Time::from_nanos(i * 100_000_000 + 13_000_000);
            for traj in [&w as &dyn Trajectory<T>, &s] {
                let (a, b, m) = (
                    traj.sample(t.plus_nanos(h_ns)),
                    traj.sample(t.minus_nanos(h_ns)),
                    traj.sample(t),
                );
                for k in 0..3 {
                    assert_close((a.pos[k] - b.pos[k]) / (h + h), m.vel[k], tol, "ẋ_d");
                    assert_close((a.vel[k] - b.vel[k]) / (h + h), m.acc[k], tol, "ẍ_d");
                }
            }
        }
        // rest at every waypoint, through every point
        for (t_ms, p) in [(0, 0), (2000, 1), (3500, 2), (10_000, 2)] {
            let r = w.sample(Time::from_nanos(t_ms * 1_000_000));
            assert_close(
                (r.pos - pts[p]).norm(),
                T::zero(),
                tol,
                "passes the waypoint",
            );
            assert_close(r.vel.norm(), T::zero(), tol, "at rest at the waypoint");
        }
        assert_eq!(w.duration(), Time::from_nanos(3_500_000_000), "duration");
        // the paper's reference at t = 0: [1, 1.5, 1]
        let p0 = s.sample(Time::ZERO).pos;
        assert_close(p0.y, c(1.5), tol, "paper y_d(0)");
    }

    gen_tests!(derivatives_match, 2e-2, 1e-6);

    /// In f32 the paper's sinusoid is as precise after hours or days as at t = 0: against
    /// x_d computed in f64 from the exact time, at ticks where float seconds in f32 would be
    /// off by milliseconds (2²⁴ ms and later).
    #[test]
    fn f32_reference_keeps_its_resolution() {
        let s32 = Sinusoid::<f32>::paper();
        let p = Period::PAPER;
        let k = 1u64 << 24;
        assert_ne!(
            s32.sample(Time::at_tick(k, p)).pos,
            s32.sample(Time::at_tick(k + 1, p)).pos
        );
        let w = core::f64::consts::PI / 3.0;
        for tick in [k, k + 1, 36_000_123, 36_000_000_007, 1_000_000_000_001] {
            let t = Time::at_tick(tick, p);
            // exact in f64: t mod 6 s in integers, then the formula
            let tm = (t.nanos() % 6_000_000_000) as f64 * 1e-9;
            let want = [
                1.0 + 0.5 * (w * tm).sin(),
                1.0 + 0.5 * (w * tm).cos(),
                1.0 + 0.5 * (w * tm).sin(),
            ];
            let want_v = [
                0.5 * w * (w * tm).cos(),
                -0.5 * w * (w * tm).sin(),
                0.5 * w * (w * tm).cos(),
            ];
            let got = s32.sample(t);
            for i in 0..3 {
                assert_close64(
                    f64::from(got.pos[i]),
                    want[i],
                    1e-6,
                    "x_d in f32 at a late tick",
                );
                assert_close64(
                    f64::from(got.vel[i]),
                    want_v[i],
                    1e-6,
                    "ẋ_d in f32 at a late tick",
                );
            }
        }
    }

    #[test]
    fn references_refuse_bad_input() {
        use std::string::ToString;
        let p = [Vector3::new(1.0, 1.0, 1.0), Vector3::new(1.0, 1.0, 1.2)];
        assert_eq!(
            Waypoints::<f64, 1>::try_new(&p, &[ms(1)])
                .unwrap_err()
                .param,
            "points"
        );
        assert_eq!(
            Waypoints::<f64, 4>::try_new(&p, &[])
                .unwrap_err()
                .to_string(),
            "durations = 0 values: must be exactly 1 value (one duration per segment)"
        );
        let nan = [
            Vector3::new(1.0, 1.0, 1.0),
            Vector3::new(1.0, f64::NAN, 1.2),
        ];
        assert_eq!(
            Waypoints::<f64, 4>::try_new(&nan, &[ms(1)])
                .unwrap_err()
                .to_string(),
            "points[1][1] = NaN: must be finite"
        );
        let one = Vector3::repeat(1.0);
        let e = Sinusoid::try_new(
            one,
            Vector3::new(1.0, f64::INFINITY, 0.0),
            [Period::PAPER; 3],
            one,
        )
        .unwrap_err();
        assert_eq!((e.param, e.index), ("amplitude", Some(1)));
        assert_eq!(
            Hold::try_new(Vector3::new(f64::NAN, 0.0, 0.0))
                .unwrap_err()
                .param,
            "position"
        );
    }
}
