//! Robot parameters (MODEL.md section 1), range guards (section 2) and the [`Model`] that
//! joins them.

use crate::fault::{Fault, ParamError};
use crate::{c, to_f32, Real};

/// Physical parameters of the inner frame (MODEL.md section 1, paper Section 5).
///
/// Build with [`RobotParams::try_new`]; the fields are public for reading, and a value built
/// by hand should be passed through [`RobotParams::validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotParams<T> {
    /// m1: mass of the sliding inner frame, kg (> 0).
    pub m1: T,
    /// r1: distance from point A to the fixed end of the ball screw, m (≥ 0).
    pub r1: T,
    /// L: total sliding distance, m (> 0). λ = m1 / L (eq. 2).
    pub length: T,
    /// k: ball-screw lead, m/rad (> 0): r = k θs.
    pub k: T,
    /// g: gravitational acceleration, m/s² (≥ 0).
    pub g: T,
    /// α: inclination of the equivalent plane, rad (|α| ≤ π/2).
    pub alpha: T,
}

impl<T: Real> RobotParams<T> {
    /// The paper's Section 5 values: m1 = 6 kg, r1 = 0.05 m, L = 0.2 m, k = 1 m/rad,
    /// g = 9.81 m/s², α = π/6.
    pub fn paper() -> Self {
        Self {
            m1: c(6.0),
            r1: c(0.05),
            length: c(0.2),
            k: c(1.0),
            g: c(9.81),
            alpha: T::frac_pi_6(),
        }
    }

    /// Validated construction: refuses non-finite or non-positive masses, lengths and leads.
    pub fn try_new(m1: T, r1: T, length: T, k: T, g: T, alpha: T) -> Result<Self, ParamError> {
        let p = Self {
            m1,
            r1,
            length,
            k,
            g,
            alpha,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks every field; the error names the first bad field.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("m1", self.m1)?;
        non_negative("r1", self.r1)?;
        positive("length", self.length)?;
        positive("k", self.k)?;
        non_negative("g", self.g)?;
        if !(self.alpha.is_finite() && self.alpha.abs() <= T::frac_pi_2()) {
            return Err(ParamError {
                field: "alpha",
                value: to_f32(self.alpha),
                allowed: "finite with |alpha| <= 90°",
            });
        }
        Ok(())
    }

    /// λ = m1 / L, the equivalent mass density (eq. 2), kg/m.
    #[inline]
    pub fn lambda(&self) -> T {
        self.m1 / self.length
    }

    /// The same robot on a plane of inclination `alpha` (rad); used for a changing slope.
    #[inline]
    pub fn with_alpha(mut self, alpha: T) -> Self {
        self.alpha = alpha;
        self
    }
}

/// Range guards of the kinematics (MODEL.md section 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guards<T> {
    /// Largest |θp| allowed, rad, in (0, π/2). Default 60° (paper, after eq. 10).
    pub pitch_max: T,
    /// Smallest radius r = k θs allowed, m, > 0. Default 1 mm.
    pub r_min: T,
    /// Optional slide-stroke limits (θs_min, θs_max), rad. Off by default: the paper's own
    /// trajectory runs far past its L = 0.2 m.
    pub slide: Option<(T, T)>,
}

impl<T: Real> Default for Guards<T> {
    fn default() -> Self {
        Self {
            pitch_max: T::frac_pi_3(),
            r_min: c(1e-3),
            slide: None,
        }
    }
}

impl<T: Real> Guards<T> {
    /// Validated construction.
    pub fn try_new(pitch_max: T, r_min: T, slide: Option<(T, T)>) -> Result<Self, ParamError> {
        let g = Self {
            pitch_max,
            r_min,
            slide,
        };
        g.validate()?;
        Ok(g)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.pitch_max.is_finite()
            && self.pitch_max > T::zero()
            && self.pitch_max < T::frac_pi_2())
        {
            return Err(ParamError {
                field: "pitch_max",
                value: to_f32(self.pitch_max),
                allowed: "finite, > 0 and < 90°",
            });
        }
        positive("r_min", self.r_min)?;
        if let Some((lo, hi)) = self.slide {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ParamError {
                    field: "slide",
                    value: to_f32(lo),
                    allowed: "finite with min < max",
                });
            }
        }
        Ok(())
    }
}

/// The robot model: parameters and guards together. Every kinematic and dynamic quantity of
/// MODEL.md sections 2-4 is a method (see [`crate::kinematics`] and [`crate::dynamics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<T> {
    /// Physical parameters.
    pub params: RobotParams<T>,
    /// Range guards.
    pub guards: Guards<T>,
}

impl<T: Real> Model<T> {
    /// Validated construction.
    pub fn try_new(params: RobotParams<T>, guards: Guards<T>) -> Result<Self, ParamError> {
        params.validate()?;
        guards.validate()?;
        Ok(Self { params, guards })
    }

    /// The paper's robot with the default guards.
    pub fn paper() -> Self {
        Self {
            params: RobotParams::paper(),
            guards: Guards::default(),
        }
    }

    /// Checks a joint position against the guards (finite, pitch, radius, slide stroke).
    /// Every function that needs J⁻¹ calls this first.
    pub fn check_q(&self, q: &nalgebra::Vector3<T>) -> Result<(), Fault> {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(Fault::NonFinite { input: "q" });
        }
        let (theta_s, theta_p) = (q.y, q.z);
        if theta_p.abs() > self.guards.pitch_max {
            return Err(Fault::PitchOutOfRange {
                pitch: to_f32(theta_p),
                limit: to_f32(self.guards.pitch_max),
            });
        }
        let r = self.params.k * theta_s;
        if r < self.guards.r_min {
            return Err(Fault::RadiusTooSmall {
                r: to_f32(r),
                r_min: to_f32(self.guards.r_min),
            });
        }
        if let Some((lo, hi)) = self.guards.slide {
            if theta_s < lo || theta_s > hi {
                return Err(Fault::SlideOutOfRange {
                    theta_s: to_f32(theta_s),
                    min: to_f32(lo),
                    max: to_f32(hi),
                });
            }
        }
        Ok(())
    }
}

pub(crate) fn positive<T: Real>(field: &'static str, v: T) -> Result<(), ParamError> {
    if v.is_finite() && v > T::zero() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value: to_f32(v),
            allowed: "finite and > 0",
        })
    }
}

pub(crate) fn non_negative<T: Real>(field: &'static str, v: T) -> Result<(), ParamError> {
    if v.is_finite() && v >= T::zero() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value: to_f32(v),
            allowed: "finite and >= 0",
        })
    }
}

/// Every component finite and strictly above `min`; the error carries the first bad one.
pub(crate) fn all_above<T: Real>(
    field: &'static str,
    v: &nalgebra::Vector3<T>,
    min: T,
    allowed: &'static str,
) -> Result<(), ParamError> {
    match v.iter().find(|x| !(x.is_finite() && **x > min)) {
        Some(bad) => Err(ParamError {
            field,
            value: to_f32(*bad),
            allowed,
        }),
        None => Ok(()),
    }
}

/// Every component finite and ≥ 0.
pub(crate) fn all_non_negative<T: Real>(
    field: &'static str,
    v: &nalgebra::Vector3<T>,
) -> Result<(), ParamError> {
    v.iter().try_for_each(|x| non_negative(field, *x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refuses<T: Real>() {
        let p = RobotParams::<T>::paper();
        let bad = [
            T::zero(),
            -T::one(),
            T::from_subset(&f64::NAN),
            T::from_subset(&f64::INFINITY),
        ];
        for v in bad {
            let e = RobotParams::try_new(v, p.r1, p.length, p.k, p.g, p.alpha).unwrap_err();
            assert_eq!(e.field, "m1");
            let e = RobotParams::try_new(p.m1, p.r1, v, p.k, p.g, p.alpha).unwrap_err();
            assert_eq!(e.field, "length");
            let e = RobotParams::try_new(p.m1, p.r1, p.length, v, p.g, p.alpha).unwrap_err();
            assert_eq!(e.field, "k");
        }
        let e = RobotParams::try_new(p.m1, -T::one(), p.length, p.k, p.g, p.alpha).unwrap_err();
        assert_eq!(e.field, "r1");
        let e = RobotParams::try_new(p.m1, p.r1, p.length, p.k, p.g, c(2.0)).unwrap_err();
        assert_eq!(e.field, "alpha");
        assert!(RobotParams::try_new(p.m1, p.r1, p.length, p.k, p.g, p.alpha).is_ok());
        assert_eq!(
            Guards::<T>::try_new(c(1.6), c(1e-3), None)
                .unwrap_err()
                .field,
            "pitch_max"
        );
        assert_eq!(
            Guards::<T>::try_new(c(1.0), T::zero(), None)
                .unwrap_err()
                .field,
            "r_min"
        );
        assert_eq!(
            Guards::<T>::try_new(c(1.0), c(1e-3), Some((c(1.0), c(0.5))))
                .unwrap_err()
                .field,
            "slide"
        );
    }

    #[test]
    fn invalid_params_are_refused_f32() {
        refuses::<f32>();
    }

    #[test]
    fn invalid_params_are_refused_f64() {
        refuses::<f64>();
    }

    #[test]
    fn param_error_names_field() {
        let e = RobotParams::<f64>::try_new(-6.0, 0.05, 0.2, 1.0, 9.81, 0.5).unwrap_err();
        let s = std::format!("{e}");
        assert!(s.starts_with("m1 = -6"), "{s}");
    }
}
