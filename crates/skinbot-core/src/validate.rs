//! The one rule book for parameters: [`ParamError`], the [`Limit`] a value broke, and the
//! checks that produce them.
//!
//! Every validated type of skinbot (here and in skinbot-sim) checks its values with these
//! functions, so a value is refused by the same rule, with the same words, whether it comes
//! from firmware, a TOML scenario or the command line. A front end that knows where a value
//! came from (a TOML path, a command-line flag) adds that from the error's parameter name and
//! element index; it never re-checks the value itself.

use core::fmt;

use crate::{to_f64, Real};

/// What a parameter must satisfy, for messages and for programs that react to the kind.
///
/// Bounds are in the parameter's SI unit (radians for angles: see [`ParamError::angle`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Limit {
    /// Finite (not NaN, not ±∞).
    Finite,
    /// Finite and strictly greater than the bound.
    Above(f64),
    /// Finite and at least the bound.
    AtLeast(f64),
    /// Finite and at most the bound.
    AtMost(f64),
    /// Finite and inside an interval; `*_open` excludes that end.
    Within {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Whether `lo` itself is refused.
        lo_open: bool,
        /// Whether `hi` itself is refused.
        hi_open: bool,
    },
    /// Finite and strictly greater than the value before it (times, a lower then an upper
    /// end).
    Increasing,
    /// An integer in [lo, hi].
    Integer {
        /// Smallest allowed.
        lo: u64,
        /// Largest allowed.
        hi: u64,
    },
    /// A count of values (the error's value is the count given) in [min, max].
    Count {
        /// Fewest allowed.
        min: u32,
        /// Most allowed.
        max: u32,
    },
    /// A rate in Hz that divides 10⁹, so that the period is a whole number of nanoseconds,
    /// and is at most `max_hz`.
    WholeNanosecondRate {
        /// Largest rate allowed, Hz.
        max_hz: u32,
    },
    /// A duration that is a whole number (≥ 1) of periods of `period_s` seconds.
    WholePeriods {
        /// The period, s.
        period_s: f64,
    },
    /// A duration in seconds that is a whole number of nanoseconds, at least 1 ns and at
    /// most `max_s`.
    WholeNanoseconds {
        /// Longest allowed, s.
        max_s: f64,
    },
}

impl Limit {
    /// `finite and > 0`.
    pub const POSITIVE: Limit = Limit::Above(0.0);
    /// `finite and >= 0`.
    pub const NON_NEGATIVE: Limit = Limit::AtLeast(0.0);

    /// The same limit with its real bounds rounded to `T` and back.
    pub fn rounded_to<T: Real>(self) -> Limit {
        let r = |b: f64| to_f64(crate::c::<T>(b));
        match self {
            Limit::Above(b) => Limit::Above(r(b)),
            Limit::AtLeast(b) => Limit::AtLeast(r(b)),
            Limit::AtMost(b) => Limit::AtMost(r(b)),
            Limit::Within {
                lo,
                hi,
                lo_open,
                hi_open,
            } => Limit::Within {
                lo: r(lo),
                hi: r(hi),
                lo_open,
                hi_open,
            },
            other => other,
        }
    }

    /// Whether `v` satisfies the limit. `Increasing` and `Count` need context and are
    /// checked by their callers; here they only require a finite value.
    pub fn admits(&self, v: f64) -> bool {
        if !v.is_finite() {
            return false;
        }
        match *self {
            Limit::Finite | Limit::Increasing | Limit::Count { .. } => true,
            Limit::Above(b) => v > b,
            Limit::AtLeast(b) => v >= b,
            Limit::AtMost(b) => v <= b,
            Limit::Within {
                lo,
                hi,
                lo_open,
                hi_open,
            } => {
                (if lo_open { v > lo } else { v >= lo }) && (if hi_open { v < hi } else { v <= hi })
            }
            Limit::Integer { lo, hi } => is_integer(v) && v >= lo as f64 && v <= hi as f64,
            Limit::WholeNanosecondRate { max_hz } => {
                is_integer(v)
                    && v >= 1.0
                    && v <= f64::from(max_hz)
                    && 1_000_000_000u64.checked_rem(v as u64) == Some(0)
            }
            Limit::WholePeriods { period_s } => {
                // in integer nanoseconds, so that long runs at high rates are judged exactly
                let (ns, period_ns) = (v * 1e9, round(period_s * 1e9));
                let tol = 1e-3f64.max(ns * 4.0 * f64::EPSILON);
                whole(ns, tol)
                    && period_ns >= 1.0
                    && round(ns) >= period_ns
                    && (round(ns) as u64).checked_rem(period_ns as u64) == Some(0)
            }
            Limit::WholeNanoseconds { max_s } => {
                let ns = v * 1e9;
                v <= max_s && whole(ns, 1e-3f64.max(ns * 4.0 * f64::EPSILON))
            }
        }
    }

    /// Writes the limit with every bound multiplied by `scale` and followed by `unit`
    /// (`scale` = 180/π and `unit` = `"°"` shows an angle limit in degrees).
    pub fn write_scaled(&self, f: &mut dyn fmt::Write, scale: f64, unit: &str) -> fmt::Result {
        let s = |v: f64| Num(v * scale);
        match *self {
            Limit::Finite => write!(f, "finite"),
            Limit::Above(b) => write!(f, "finite and > {}{unit}", s(b)),
            Limit::AtLeast(b) => write!(f, "finite and >= {}{unit}", s(b)),
            Limit::AtMost(b) => write!(f, "finite and <= {}{unit}", s(b)),
            Limit::Within {
                lo,
                hi,
                lo_open,
                hi_open,
            } => write!(
                f,
                "finite, in {}{}{unit}, {}{unit}{}",
                if lo_open { '(' } else { '[' },
                s(lo),
                s(hi),
                if hi_open { ')' } else { ']' }
            ),
            Limit::Increasing => write!(f, "finite and greater than the value before it"),
            Limit::Integer { lo, hi } => write!(f, "an integer in [{lo}, {hi}]"),
            Limit::Count { min, max } if min == max => {
                write!(f, "exactly {min} value{}", if min == 1 { "" } else { "s" })
            }
            Limit::Count { min, max } if max == u32::MAX => {
                write!(f, "at least {min} value{}", if min == 1 { "" } else { "s" })
            }
            Limit::Count { min, max } => write!(f, "between {min} and {max} values"),
            Limit::WholeNanosecondRate { max_hz } => write!(
                f,
                "a divisor of 1e9 in [1, {max_hz}] Hz (the period must be a whole number of ns)"
            ),
            Limit::WholePeriods { period_s } => {
                write!(f, "a whole number (>= 1) of periods of {} s", Num(period_s))
            }
            Limit::WholeNanoseconds { max_s } => write!(
                f,
                "a whole number of nanoseconds, from 1e-9 to {} s",
                Num(max_s)
            ),
        }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.write_scaled(f, 1.0, "")
    }
}

/// `v` rounded to 12 significant digits (for values that went through a unit conversion).
fn round_to_12_digits(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let mut scale: f64 = 1.0;
    let mut a = abs(v);
    // bring |v| into [1e11, 1e12) with powers of ten, round, and scale back
    let mut steps = 0;
    while a < 1e11 && steps < 400 {
        a *= 10.0;
        scale *= 10.0;
        steps += 1;
    }
    while a >= 1e12 && steps < 400 {
        a /= 10.0;
        scale /= 10.0;
        steps += 1;
    }
    if !(scale.is_finite() && scale > 0.0) {
        return v;
    }
    let r = round(v * scale) / scale;
    if r.is_finite() {
        r
    } else {
        v
    }
}

/// |v| without std (NaN stays NaN).
fn abs(v: f64) -> f64 {
    if v < 0.0 {
        -v
    } else {
        v
    }
}

/// Whether `v` is an integer (|v| < 2⁶³, which every caller's bound implies).
fn is_integer(v: f64) -> bool {
    abs(v) < 9.2e18 && (v as i64) as f64 == v
}

/// Whether `n` is within `tol` of a whole number ≥ 1 (`n` finite).
pub(crate) fn whole(n: f64, tol: f64) -> bool {
    let r = round(n);
    r >= 1.0 && abs(n - r) <= tol
}

/// Rounds half away from zero; values past 2⁶² are returned as they are (they are whole).
pub(crate) fn round(v: f64) -> f64 {
    if abs(v) >= 4.6e18 || v.is_nan() {
        return v;
    }
    let t = (v as i64) as f64;
    if v - t >= 0.5 {
        t + 1.0
    } else if t - v >= 0.5 {
        t - 1.0
    } else {
        t
    }
}

/// A number as people read it: f64's shortest form that reads back as the same value (0.1
/// prints as `0.1`, and a refused 90.00000000000001 is not shown as 90), in scientific
/// notation below 1e-4 and from 1e15 on (`1.5e-10`).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = abs(v);
        if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// A parameter or configuration value was refused at construction.
///
/// It carries the parameter's name (as in the TOML scenario format: `m1`, `b`, `pitch_max`),
/// the element's index for vectors (`b[1]`) and, for vectors of vectors such as waypoints, the
/// component (`points[3][2]`), the value and the [`Limit`] it broke. `Display` gives the
/// whole message on one line, e.g. `b[1] = 0: must be finite and > 0`; angles are shown in
/// degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct ParamError {
    /// The parameter's name.
    pub param: &'static str,
    /// The element's index in a vector parameter.
    pub index: Option<u16>,
    /// The component of that element, for a vector of vectors.
    pub component: Option<u8>,
    /// The refused value in SI units (radians for angles); for a [`Limit::Count`], the count.
    pub value: f64,
    /// What is allowed.
    pub limit: Limit,
    /// Whether the value and the limit are angles in radians (shown in degrees).
    pub angle: bool,
    /// Why the limit exists, when it is a condition of the paper's proof or of the model
    /// (shown in parentheses).
    pub reason: Option<&'static str>,
}

impl ParamError {
    /// An error for `param` = `value` against `limit` (no index, not an angle).
    pub fn new(param: &'static str, value: f64, limit: Limit) -> Self {
        Self {
            param,
            index: None,
            component: None,
            value,
            limit,
            angle: false,
            reason: None,
        }
    }

    /// The same error for element `i` of a vector parameter.
    pub fn at(mut self, i: usize) -> Self {
        self.index = Some(u16::try_from(i).unwrap_or(u16::MAX));
        self
    }

    /// The same error for component `j` of element `i`.
    pub fn at2(self, i: usize, j: usize) -> Self {
        let mut e = self.at(i);
        e.component = Some(u8::try_from(j).unwrap_or(u8::MAX));
        e
    }

    /// Marks the value and the limit as angles in radians.
    pub fn in_radians(mut self) -> Self {
        self.angle = true;
        self
    }

    /// Adds the reason for the limit.
    pub fn because(mut self, reason: &'static str) -> Self {
        self.reason = Some(reason);
        self
    }

    /// Writes `value: must be limit (reason)` (everything after the parameter's name and
    /// index), with angles in degrees followed by `angle_unit` (`"°"` in the core's own
    /// messages, `""` with a `_deg` field name, as the scenario format has).
    pub fn write_value_and_limit(&self, f: &mut dyn fmt::Write, angle_unit: &str) -> fmt::Result {
        let (scale, unit) = if self.angle {
            (180.0 / core::f64::consts::PI, angle_unit)
        } else {
            (1.0, "")
        };
        match self.limit {
            Limit::Count { .. } => write!(f, "{} values", self.value)?,
            // radians to degrees adds noise in the last digits (120° shows as 119.99999999999999)
            _ if self.angle => write!(f, "{}{unit}", Num(round_to_12_digits(self.value * scale)))?,
            _ => write!(f, "{}{unit}", Num(self.value))?,
        }
        self.write_limit(f, angle_unit)
    }

    /// Writes `: must be limit (reason)`, with angles in degrees followed by `angle_unit`.
    pub fn write_limit(&self, f: &mut dyn fmt::Write, angle_unit: &str) -> fmt::Result {
        let (scale, unit) = if self.angle {
            (180.0 / core::f64::consts::PI, angle_unit)
        } else {
            (1.0, "")
        };
        write!(f, ": must be ")?;
        self.limit.write_scaled(f, scale, unit)?;
        if self.angle && unit.is_empty() && self.limit != Limit::Finite {
            write!(f, " degrees")?;
        }
        if let Some(r) = self.reason {
            write!(f, " ({r})")?;
        }
        Ok(())
    }

    /// Writes the index suffix: `[i]`, `[i][j]` or nothing.
    pub fn write_index(&self, f: &mut dyn fmt::Write) -> fmt::Result {
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        if let Some(j) = self.component {
            write!(f, "[{j}]")?;
        }
        Ok(())
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.param)?;
        self.write_index(f)?;
        f.write_str(" = ")?;
        self.write_value_and_limit(f, "°")
    }
}

impl core::error::Error for ParamError {}

/// Checks one scalar against `limit`; returns it unchanged when it passes. The limit's
/// bounds are first rounded to `T`, so that `T`'s own rounding of a bound (π/2 in `f32` is
/// above π/2 in `f64`) is allowed.
pub fn check<T: Real>(param: &'static str, v: T, limit: Limit) -> Result<T, ParamError> {
    let x = to_f64(v);
    if limit.rounded_to::<T>().admits(x) {
        Ok(v)
    } else {
        Err(ParamError::new(param, x, limit))
    }
}

/// Checks every element of a vector (any iterable) against `limit`; the error carries the
/// first bad element's index.
pub fn check_each<'a, T: Real + 'a>(
    param: &'static str,
    v: impl IntoIterator<Item = &'a T>,
    limit: Limit,
) -> Result<(), ParamError> {
    for (i, x) in v.into_iter().enumerate() {
        check(param, *x, limit).map_err(|e| e.at(i))?;
    }
    Ok(())
}

/// Checks that a count lies in [min, max].
pub fn check_count(param: &'static str, n: usize, min: u32, max: u32) -> Result<(), ParamError> {
    let ok = u32::try_from(n).is_ok_and(|n| n >= min && n <= max);
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(param, n as f64, Limit::Count { min, max }))
    }
}

#[cfg(test)]
mod tests;
