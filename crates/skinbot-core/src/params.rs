//! Robot parameters (MODEL.md section 1), range guards (section 2) and the [`Model`] that
//! joins them.

use crate::fault::Fault;
use crate::validate::{check, Limit, ParamError};
use crate::{c, to_f32, Real};

/// The limit on an inclination α: |α| ≤ 90°.
pub const INCLINATION: Limit = Limit::Within {
    lo: -core::f64::consts::FRAC_PI_2,
    hi: core::f64::consts::FRAC_PI_2,
    lo_open: false,
    hi_open: false,
};

/// The limit on the pitch guard: 0 < θp_max < 90° (cos θp > 0 keeps J invertible).
pub const PITCH_MAX: Limit = Limit::Within {
    lo: 0.0,
    hi: core::f64::consts::FRAC_PI_2,
    lo_open: true,
    hi_open: true,
};

/// The limit on an inclination α under exact gravity: |α| ≤ 180° (MODEL.md section 12: the
/// skin under a fuselage's belly, where gravity pulls the holder off the skin).
pub const INCLINATION_EXACT: Limit = Limit::Within {
    lo: -core::f64::consts::PI,
    hi: core::f64::consts::PI,
    lo_open: false,
    hi_open: false,
};

/// Checks an inclination α (rad) of the plane: finite, |α| ≤ 90°. The rule used by
/// [`RobotParams`] under the paper's potential and by every plane scenario's slope.
pub fn check_inclination<T: Real>(alpha: T) -> Result<T, ParamError> {
    check("alpha", alpha, INCLINATION).map_err(ParamError::in_radians)
}

/// Checks an inclination α (rad) for a model with `gravity`: |α| ≤ 90° for the paper's
/// potential (eq. 4 belongs to the plane of section 3), |α| ≤ 180° for the exact one.
pub fn check_inclination_for<T: Real>(alpha: T, gravity: Gravity) -> Result<T, ParamError> {
    let limit = match gravity {
        Gravity::Paper => INCLINATION,
        Gravity::Exact => INCLINATION_EXACT,
    };
    check("alpha", alpha, limit).map_err(ParamError::in_radians)
}

/// Which gravity potential the joint-space model uses (MODEL.md section 8, E12).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Gravity {
    /// The printed eq. (4), Ep = m1 g (r − r1) sin(α + θp) cosθr: exact only at θr = 0 or
    /// α = 90°, kept so that the paper's results are reproduced (the default).
    #[default]
    Paper,
    /// The potential of the centre of mass on the inclined plane,
    /// Ep = m1 g (r − r1) (cosθp cosθr sinα + sinθp cosα).
    Exact,
}

impl Gravity {
    /// `paper` or `exact`, as scenario files write it.
    pub fn name(self) -> &'static str {
        match self {
            Gravity::Paper => "paper",
            Gravity::Exact => "exact",
        }
    }
}

/// Physical parameters of the inner frame (MODEL.md section 1, paper Section 5), validated:
/// a value of this type always holds finite, physically meaningful numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotParams<T> {
    pub(crate) m1: T,
    pub(crate) r1: T,
    pub(crate) length: T,
    pub(crate) k: T,
    pub(crate) g: T,
    pub(crate) alpha: T,
    /// sin α and cos α, evaluated where α is set: the gravity terms and the adhesion
    /// monitor use them at every evaluation (sin(α + θp) by the angle sum).
    pub(crate) sin_alpha: T,
    pub(crate) cos_alpha: T,
    pub(crate) gravity: Gravity,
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
            sin_alpha: T::zero(),
            cos_alpha: T::zero(),
            gravity: Gravity::Paper,
        }
        .with_trig()
    }

    /// Sets sin α and cos α from α.
    #[inline]
    fn with_trig(mut self) -> Self {
        (self.sin_alpha, self.cos_alpha) = crate::fastmath::sin_cos(self.alpha);
        self
    }

    /// Validated construction: m1 > 0 kg, r1 ≥ 0 m, L > 0 m, k > 0 m/rad, g ≥ 0 m/s²,
    /// |α| ≤ 90°, all finite. The error names the first bad parameter.
    pub fn try_new(m1: T, r1: T, length: T, k: T, g: T, alpha: T) -> Result<Self, ParamError> {
        Ok(Self {
            m1: check("m1", m1, Limit::POSITIVE)?,
            r1: check("r1", r1, Limit::NON_NEGATIVE)?,
            length: check("length", length, Limit::POSITIVE)?,
            k: check("k", k, Limit::POSITIVE)?,
            g: check("g", g, Limit::NON_NEGATIVE)?,
            alpha: check_inclination(alpha)?,
            sin_alpha: T::zero(),
            cos_alpha: T::zero(),
            gravity: Gravity::Paper,
        }
        .with_trig())
    }

    /// The same parameters with the gravity potential `gravity`; refused when α is beyond
    /// what that potential allows (|α| > 90° for the paper's, see
    /// [`check_inclination_for`]).
    pub fn with_gravity(mut self, gravity: Gravity) -> Result<Self, ParamError> {
        check_inclination_for(self.alpha, gravity)?;
        self.gravity = gravity;
        Ok(self)
    }

    /// The gravity potential the model uses.
    #[inline]
    pub fn gravity(&self) -> Gravity {
        self.gravity
    }

    /// m1: mass of the sliding inner frame, kg.
    #[inline]
    pub fn m1(&self) -> T {
        self.m1
    }

    /// r1: distance from point A to the fixed end of the ball screw, m.
    #[inline]
    pub fn r1(&self) -> T {
        self.r1
    }

    /// L: total sliding distance, m.
    #[inline]
    pub fn length(&self) -> T {
        self.length
    }

    /// k: ball-screw lead, m/rad (r = k θs).
    #[inline]
    pub fn k(&self) -> T {
        self.k
    }

    /// g: gravitational acceleration, m/s².
    #[inline]
    pub fn g(&self) -> T {
        self.g
    }

    /// α: inclination of the equivalent plane, rad.
    #[inline]
    pub fn alpha(&self) -> T {
        self.alpha
    }

    /// λ = m1 / L, the equivalent mass density (eq. 2), kg/m.
    #[inline]
    pub fn lambda(&self) -> T {
        self.m1 / self.length
    }

    /// The same robot on a plane of inclination `alpha` (rad), checked for the potential in
    /// use ([`check_inclination_for`]: |α| ≤ 90°, or 180° with exact gravity); used for a
    /// changing slope and for the skin of a fuselage.
    #[inline]
    pub fn with_alpha(mut self, alpha: T) -> Result<Self, ParamError> {
        self.alpha = check_inclination_for(alpha, self.gravity)?;
        Ok(self.with_trig())
    }
}

/// Range guards of the kinematics (MODEL.md section 2), validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guards<T> {
    pub(crate) pitch_max: T,
    pub(crate) r_min: T,
    pub(crate) slide: Option<(T, T)>,
}

impl<T: Real> Default for Guards<T> {
    fn default() -> Self {
        Self::paper()
    }
}

impl<T: Real> Guards<T> {
    /// The paper's guards: |θp| ≤ 60° (after eq. 10), r ≥ 1 mm, no slide stroke limits.
    pub fn paper() -> Self {
        Self {
            pitch_max: T::frac_pi_3(),
            r_min: c(1e-3),
            slide: None,
        }
    }

    /// Validated construction: 0 < `pitch_max` < 90° (rad), `r_min` > 0 m, and the optional
    /// slide stroke (θs_min, θs_max) in rad finite with min < max.
    pub fn try_new(pitch_max: T, r_min: T, slide: Option<(T, T)>) -> Result<Self, ParamError> {
        let pitch_max = check("pitch_max", pitch_max, PITCH_MAX).map_err(ParamError::in_radians)?;
        let r_min = check("r_min", r_min, Limit::POSITIVE)?;
        if let Some((lo, hi)) = slide {
            check("slide", lo, Limit::Finite).map_err(|e| e.at(0))?;
            check("slide", hi, Limit::Finite).map_err(|e| e.at(1))?;
            if hi <= lo {
                return Err(ParamError::new("slide", crate::to_f64(hi), Limit::Increasing).at(1));
            }
        }
        Ok(Self {
            pitch_max,
            r_min,
            slide,
        })
    }

    /// Largest |θp| allowed, rad.
    #[inline]
    pub fn pitch_max(&self) -> T {
        self.pitch_max
    }

    /// Smallest radius r = k θs allowed, m.
    #[inline]
    pub fn r_min(&self) -> T {
        self.r_min
    }

    /// The slide-stroke limits (θs_min, θs_max), rad, when set. Off by default: the paper's
    /// own trajectory runs far past its L = 0.2 m.
    #[inline]
    pub fn slide(&self) -> Option<(T, T)> {
        self.slide
    }
}

/// The robot model: validated parameters and guards together. Every kinematic and dynamic
/// quantity of MODEL.md sections 2-4 is a method (see [`crate::kinematics`] and
/// [`crate::dynamics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<T> {
    pub(crate) params: RobotParams<T>,
    pub(crate) guards: Guards<T>,
}

impl<T: Real> Model<T> {
    /// Joins parameters and guards, refusing a slide stroke that allows no state at all
    /// (k θs_max < r_min, so every θs fails the radius guard).
    pub fn try_new(params: RobotParams<T>, guards: Guards<T>) -> Result<Self, ParamError> {
        if let Some((_, hi)) = guards.slide {
            let r_max = params.k * hi;
            if r_max < guards.r_min {
                return Err(ParamError::new(
                    "slide",
                    crate::to_f64(hi),
                    Limit::AtLeast(crate::to_f64(guards.r_min / params.k)),
                )
                .at(1)
                .because("k θs_max must reach r_min"));
            }
        }
        Ok(Self { params, guards })
    }

    /// The paper's robot with the paper's guards.
    pub fn paper() -> Self {
        Self {
            params: RobotParams::paper(),
            guards: Guards::paper(),
        }
    }

    /// The physical parameters.
    #[inline]
    pub fn params(&self) -> &RobotParams<T> {
        &self.params
    }

    /// The range guards.
    #[inline]
    pub fn guards(&self) -> &Guards<T> {
        &self.guards
    }

    /// The same model on a plane of inclination `alpha` (rad): see
    /// [`RobotParams::with_alpha`].
    #[inline]
    pub fn with_alpha(mut self, alpha: T) -> Result<Self, ParamError> {
        self.params = self.params.with_alpha(alpha)?;
        Ok(self)
    }

    /// Checks a joint position against the guards (finite, pitch, radius, slide stroke).
    /// Every function that needs J⁻¹ calls this first.
    pub fn check_q(&self, q: &nalgebra::Vector3<T>) -> Result<(), Fault> {
        if !crate::all_finite(q.as_slice()) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    fn refuses<T: Real>() {
        let p = RobotParams::<T>::paper();
        let (m1, r1, l, k, g, a) = (p.m1(), p.r1(), p.length(), p.k(), p.g(), p.alpha());
        let bad = [
            T::zero(),
            -T::one(),
            T::from_subset(&f64::NAN),
            T::from_subset(&f64::INFINITY),
        ];
        for v in bad {
            let e = RobotParams::try_new(v, r1, l, k, g, a).unwrap_err();
            assert_eq!(e.param, "m1");
            let e = RobotParams::try_new(m1, r1, v, k, g, a).unwrap_err();
            assert_eq!(e.param, "length");
            let e = RobotParams::try_new(m1, r1, l, v, g, a).unwrap_err();
            assert_eq!(e.param, "k");
        }
        let e = RobotParams::try_new(m1, -T::one(), l, k, g, a).unwrap_err();
        assert_eq!(e.param, "r1");
        let e = RobotParams::try_new(m1, r1, l, k, -T::one(), a).unwrap_err();
        assert_eq!(e.param, "g");
        // r1 = 0 and g = 0 are allowed (≥ 0), α = ±90° is the edge of the range
        assert!(RobotParams::try_new(m1, T::zero(), l, k, T::zero(), T::frac_pi_2()).is_ok());
        let e = RobotParams::try_new(m1, r1, l, k, g, c(1.58)).unwrap_err();
        assert!(e.param == "alpha" && e.angle);
        assert_eq!(p.with_alpha(c(-1.58)).unwrap_err().param, "alpha");
        assert_eq!(p.with_alpha(c(0.25)).unwrap().alpha(), c(0.25));
        // exact gravity widens the inclination to the whole ring (MODEL.md section 12), and
        // the paper's potential cannot be put back on a plane beyond 90°
        let exact = p.with_gravity(Gravity::Exact).unwrap();
        let under = exact.with_alpha(T::pi()).unwrap();
        assert_eq!(under.alpha(), T::pi());
        assert_eq!(exact.with_alpha(c(-3.0)).unwrap().alpha(), c(-3.0));
        assert_eq!(exact.with_alpha(c(3.15)).unwrap_err().param, "alpha");
        assert_eq!(p.with_alpha(c(2.0)).unwrap_err().param, "alpha");
        assert_eq!(
            under.with_gravity(Gravity::Paper).unwrap_err().param,
            "alpha"
        );
        assert!(exact
            .with_alpha(c(1.5))
            .unwrap()
            .with_gravity(Gravity::Paper)
            .is_ok());
        assert_eq!(RobotParams::try_new(m1, r1, l, k, g, a), Ok(p));
        let pitch = |v: f64| Guards::<T>::try_new(c(v), c(1e-3), None).map_err(|e| e.param);
        assert_eq!(pitch(1.6), Err("pitch_max"));
        assert_eq!(pitch(0.0), Err("pitch_max"));
        assert_eq!(pitch(core::f64::consts::FRAC_PI_2), Err("pitch_max"));
        assert!(pitch(1.5).is_ok());
        assert_eq!(
            Guards::<T>::try_new(c(1.0), T::zero(), None)
                .unwrap_err()
                .param,
            "r_min"
        );
        let e = Guards::<T>::try_new(c(1.0), c(1e-3), Some((c(1.0), c(0.5)))).unwrap_err();
        assert_eq!((e.param, e.index), ("slide", Some(1)));
        // a stroke that never reaches r_min leaves no valid state
        let g = Guards::<T>::try_new(c(1.0), c(1e-3), Some((c(1e-4), c(5e-4)))).unwrap();
        assert_eq!(Model::try_new(p, g).unwrap_err().param, "slide");
        let g = Guards::<T>::try_new(c(1.0), c(1e-3), Some((c(1e-4), c(0.5)))).unwrap();
        assert!(Model::try_new(p, g).is_ok());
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
        assert_eq!(e.to_string(), "m1 = -6: must be finite and > 0");
        let e = Guards::<f64>::try_new(3.0, 1e-3, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "pitch_max = 171.887338539°: must be finite, in (0°, 90°)"
        );
    }
}
