//! Integer time: a sample [`Period`] in whole nanoseconds and [`Time`] since the start as a
//! nanosecond count.
//!
//! Float seconds lose resolution as a run goes on: `k as f32 * 1e-3` is the same number for
//! k = 2²⁴ and 2²⁴ + 1, after 4.7 hours. Here time stays an integer (a `u64` of nanoseconds
//! lasts 584 years), and a reference converts to float only what it needs after reducing
//! the integer time, e.g. a sinusoid's phase modulo its whole-nanosecond period. An `f32`
//! controller therefore tracks as well after days as at t = 0.

use core::num::NonZeroU64;

use crate::validate::{check, Limit, ParamError};
use crate::{c, Real};

/// Nanoseconds per second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// Longest period accepted, s (about 11.6 days: far beyond any control or reference period,
/// and small enough that its nanoseconds convert to `f32` and `f64` without overflow).
pub const MAX_PERIOD_S: f64 = 1e6;

/// Fastest control rate accepted, Hz (a 1 µs period).
pub const MAX_RATE_HZ: u32 = 1_000_000;

/// A sample period or a reference's period: a whole number of nanoseconds, > 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Period {
    // non-zero in the type, so that `t % period` has no division-by-zero path to panic on
    ns: NonZeroU64,
}

impl Period {
    /// The paper's control period, 1 ms (1 kHz).
    pub const PAPER: Period = match NonZeroU64::new(1_000_000) {
        Some(ns) => Period { ns },
        None => Period {
            ns: NonZeroU64::MIN,
        },
    };

    /// A period of `ns` nanoseconds: at least 1 and at most [`MAX_PERIOD_S`].
    pub fn from_nanos(ns: u64) -> Result<Self, ParamError> {
        match NonZeroU64::new(ns) {
            Some(nz) if ns as f64 <= MAX_PERIOD_S * 1e9 => Ok(Self { ns: nz }),
            _ => Err(ParamError::new(
                "period",
                ns as f64 * 1e-9,
                Limit::WholeNanoseconds {
                    max_s: MAX_PERIOD_S,
                },
            )),
        }
    }

    /// The period of a rate in Hz, which must divide 10⁹ (so that the period is a whole
    /// number of nanoseconds) and be at most [`MAX_RATE_HZ`].
    pub fn from_hz(hz: u32) -> Result<Self, ParamError> {
        let limit = Limit::WholeNanosecondRate {
            max_hz: MAX_RATE_HZ,
        };
        check("rate", f64::from(hz), limit)?;
        let ns = NS_PER_S.checked_div(u64::from(hz)).unwrap_or(0);
        Self::from_nanos(ns).map_err(|_| ParamError::new("rate", f64::from(hz), limit))
    }

    /// A period given in seconds, which must be a whole number of nanoseconds (to within
    /// 10⁻³ ns, the rounding of the decimal value), at least 1 ns and at most
    /// [`MAX_PERIOD_S`].
    pub fn from_secs_f64(s: f64) -> Result<Self, ParamError> {
        check(
            "period",
            s,
            Limit::WholeNanoseconds {
                max_s: MAX_PERIOD_S,
            },
        )?;
        Self::from_nanos(crate::validate::round(s * 1e9) as u64)
    }

    /// The period, ns.
    #[inline]
    pub fn nanos(self) -> u64 {
        self.ns.get()
    }

    /// The period, ns, as a non-zero count (a divisor that cannot be zero).
    #[inline]
    pub fn nanos_nonzero(self) -> NonZeroU64 {
        self.ns
    }

    /// The period in seconds, as `T` (rounded once: ns / 10⁹).
    #[inline]
    pub fn secs<T: Real>(self) -> T {
        c::<T>(self.ns.get() as f64) / c::<T>(NS_PER_S as f64)
    }
}

/// A time since the start of a run, in whole nanoseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Time {
    ns: u64,
}

impl Time {
    /// t = 0.
    pub const ZERO: Time = Time { ns: 0 };

    /// The time of sample `tick` at `period`: tick × period, exact (saturating after 584
    /// years).
    #[inline]
    pub fn at_tick(tick: u64, period: Period) -> Self {
        Self {
            ns: tick.saturating_mul(period.ns.get()),
        }
    }

    /// A time of `ns` nanoseconds.
    #[inline]
    pub const fn from_nanos(ns: u64) -> Self {
        Self { ns }
    }

    /// The time, ns.
    #[inline]
    pub fn nanos(self) -> u64 {
        self.ns
    }

    /// The time in seconds as `f64` (exact to 1 ns for 104 days; for display and desktop
    /// use: references reduce the integer time before they convert it).
    #[inline]
    pub fn secs_f64(self) -> f64 {
        self.ns as f64 / NS_PER_S as f64
    }

    /// This time plus `ns` nanoseconds (saturating).
    #[inline]
    pub fn plus_nanos(self, ns: u64) -> Self {
        Self {
            ns: self.ns.saturating_add(ns),
        }
    }

    /// This time minus `ns` nanoseconds (saturating at 0).
    #[inline]
    pub fn minus_nanos(self, ns: u64) -> Self {
        Self {
            ns: self.ns.saturating_sub(ns),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periods() {
        assert_eq!(Period::from_hz(1000).unwrap().nanos(), 1_000_000);
        assert_eq!(Period::from_hz(1000).unwrap(), Period::PAPER);
        assert_eq!(Period::from_secs_f64(6.0).unwrap().nanos(), 6_000_000_000);
        assert_eq!(Period::from_secs_f64(0.1).unwrap().nanos(), 100_000_000);
        assert_eq!(Period::from_hz(3).unwrap_err().param, "rate");
        assert!(Period::from_hz(0).is_err() && Period::from_hz(2_000_000).is_err());
        for bad in [0.0, -1.0, 1.5e-9, f64::NAN, f64::INFINITY, 2e6] {
            assert_eq!(
                Period::from_secs_f64(bad).unwrap_err().param,
                "period",
                "{bad}"
            );
        }
        assert!(Period::from_nanos(0).is_err());
        assert_eq!(Period::PAPER.secs::<f64>(), 1e-3);
    }

    #[test]
    fn ticks_are_exact() {
        let p = Period::PAPER;
        let k = 1u64 << 24;
        assert_ne!(Time::at_tick(k, p), Time::at_tick(k + 1, p));
        assert_eq!(
            Time::at_tick(k + 1, p).nanos() - Time::at_tick(k, p).nanos(),
            1_000_000
        );
        assert_eq!(Time::at_tick(u64::MAX, p).nanos(), u64::MAX);
    }
}
