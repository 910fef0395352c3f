//! Spherical-type kinematics of point A (MODEL.md section 2, paper eqs. 8-10).
//!
//! q = [θr, θs, θp] (rotation rad, slide rad, pitch rad); x = [x, y, z] in metres.
//! Functions that only evaluate (forward kinematics, J, J̇, det J) are total; functions that
//! need an inverse check the [`Guards`](crate::Guards) first and return a [`Fault`] outside
//! them, never NaN, infinity or a panic. The total functions (here and in
//! [`crate::dynamics`]) are plain evaluations: they never panic, but NaN or overflowing input
//! propagates into their result, so code that must not see a non-finite number uses the
//! guarded entry points ([`Model::inverse`], [`Model::jacobian_inv`], [`Model::cartesian`],
//! and the controllers' `step`).

use nalgebra::{Matrix3, Vector3};

use crate::fault::Fault;
use crate::params::Model;
use crate::{c, Real};

impl<T: Real> Model<T> {
    /// Forward kinematics, eq. (8): x = r cosθp cosθr, y = r cosθp sinθr, z = r sinθp with
    /// r = k θs. (The paper writes z = hypot(x, y) tanθp, which equals r sinθp.)
    pub fn forward(&self, q: &Vector3<T>) -> Vector3<T> {
        Trig::of(self, q).forward()
    }

    /// x and J together, sharing one evaluation of the sines and cosines (what a controller
    /// needs each sample; on a Cortex-M4F the trigonometry is most of the cost).
    pub fn forward_and_jacobian(&self, q: &Vector3<T>) -> (Vector3<T>, Matrix3<T>) {
        let t = Trig::of(self, q);
        (t.forward(), t.jacobian())
    }

    /// Inverse kinematics, eq. (9), corrected by MODEL.md E6: r = |x|, θs = r / k,
    /// θr = atan2(y, x), θp = atan2(z, hypot(x, y)). The result is checked against the guards.
    pub fn inverse(&self, x: &Vector3<T>) -> Result<Vector3<T>, Fault> {
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Fault::NonFinite { input: "x" });
        }
        let rho = x.x.hypot(x.y);
        let r = rho.hypot(x.z);
        let q = Vector3::new(x.y.atan2(x.x), r / self.params.k, x.z.atan2(rho));
        self.check_q(&q)?;
        Ok(q)
    }

    /// Jacobian J = ∂x/∂q, eq. (10), corrected by MODEL.md E5 (the slide column carries k).
    pub fn jacobian(&self, q: &Vector3<T>) -> Matrix3<T> {
        Trig::of(self, q).jacobian()
    }

    /// det J = -k r² cosθp (MODEL.md section 2). Zero at r = 0 and θp = ±90°.
    pub fn det_jacobian(&self, q: &Vector3<T>) -> T {
        let r = self.params.k * q.y;
        -self.params.k * r * r * q.z.cos()
    }

    /// Closed-form J⁻¹ (MODEL.md section 2), after the guard check. No LU, no division by
    /// anything the guards have not bounded away from zero.
    pub fn jacobian_inv(&self, q: &Vector3<T>) -> Result<Matrix3<T>, Fault> {
        self.check_q(q)?;
        let ji = self.jacobian_inv_unchecked(q);
        // guards as small as valid parameters allow (r_min = 1e-308) can still overflow 1/r
        if ji.iter().all(|v| v.is_finite()) {
            Ok(ji)
        } else {
            Err(Fault::NonFinite {
                input: "J⁻¹ (overflow: r or cos θp too small)",
            })
        }
    }

    /// J⁻¹ without the guard check: only for a `q` that passed [`Model::check_q`].
    pub(crate) fn jacobian_inv_unchecked(&self, q: &Vector3<T>) -> Matrix3<T> {
        Trig::of(self, q).jacobian_inv()
    }

    /// J̇ = Σᵢ (∂J/∂qᵢ) q̇ᵢ (MODEL.md section 2, with ṙ = k θ̇s).
    pub fn jacobian_dot(&self, q: &Vector3<T>, qd: &Vector3<T>) -> Matrix3<T> {
        Trig::of(self, q).jacobian_dot(qd)
    }
}

/// A joint position q with the sines and cosines of θr and θp, evaluated once: the
/// kinematics, the dynamics and the adhesion monitor at one q share them (the `_at` methods,
/// [`Model::forward_dynamics_at`], [`Model::cartesian_force_at`],
/// [`crate::adhesion::adhesion_at`]) instead of each evaluating them again. It depends on q
/// alone, never on a model's parameters, so it is valid with any model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTrig<T> {
    q: Vector3<T>,
    sr: T,
    cr: T,
    sp: T,
    cp: T,
}

impl<T: Real> JointTrig<T> {
    /// sin and cos of θr = q.x and θp = q.z.
    #[inline]
    pub fn of(q: &Vector3<T>) -> Self {
        let (sr, cr) = crate::fastmath::sin_cos(q.x);
        let (sp, cp) = crate::fastmath::sin_cos(q.z);
        Self {
            q: *q,
            sr,
            cr,
            sp,
            cp,
        }
    }

    /// The same at a joint position `q` near this one (an integrator's stage within a step):
    /// by the angle sum, sin(θ + δ) = sin θ cos δ + cos θ sin δ, with the sine and cosine of
    /// the small difference δ from their series, when |δ| ≤ 1/64 rad on both angles (the terms
    /// left out are below 1e-19 of the result); evaluated directly otherwise. Within 2 ulp of
    /// [`JointTrig::of`] (tested), in some 40 instructions where two sines and cosines take
    /// 160.
    #[inline]
    pub fn near(&self, q: &Vector3<T>) -> Self {
        let (dr, dp) = (q.x - self.q.x, q.z - self.q.z);
        let small: T = c(1.0 / 64.0);
        if !(dr.abs() <= small && dp.abs() <= small) {
            return Self::of(q);
        }
        // sin δ and cos δ to δ⁷ and δ⁶ (Horner); the next terms are δ⁹/9! and δ⁸/8!
        let series = |d: T| {
            let z = d * d;
            let s = d + d
                * z
                * (c::<T>(-1.0 / 6.0) + z * (c::<T>(1.0 / 120.0) + z * c::<T>(-1.0 / 5040.0)));
            let cs =
                T::one() + z * (c::<T>(-0.5) + z * (c::<T>(1.0 / 24.0) + z * c::<T>(-1.0 / 720.0)));
            (s, cs)
        };
        let turn = |(s0, c0): (T, T), (sd, cd): (T, T)| (s0 * cd + c0 * sd, c0 * cd - s0 * sd);
        let (sr, cr) = turn((self.sr, self.cr), series(dr));
        let (sp, cp) = turn((self.sp, self.cp), series(dp));
        Self {
            q: *q,
            sr,
            cr,
            sp,
            cp,
        }
    }

    /// The joint position.
    #[inline]
    pub fn q(&self) -> &Vector3<T> {
        &self.q
    }

    /// (sin θr, cos θr).
    #[inline]
    pub fn rotation(&self) -> (T, T) {
        (self.sr, self.cr)
    }

    /// (sin θp, cos θp).
    #[inline]
    pub fn pitch(&self) -> (T, T) {
        (self.sp, self.cp)
    }
}

/// The sines and cosines of θr and θp with r = k θs, computed once.
pub(crate) struct Trig<T> {
    k: T,
    r: T,
    pub(crate) sr: T,
    pub(crate) cr: T,
    pub(crate) sp: T,
    pub(crate) cp: T,
}

impl<T: Real> Trig<T> {
    pub(crate) fn of(m: &Model<T>, q: &Vector3<T>) -> Self {
        Self::at(m, &JointTrig::of(q))
    }

    #[inline]
    pub(crate) fn at(m: &Model<T>, j: &JointTrig<T>) -> Self {
        Self {
            k: m.params.k,
            r: m.params.k * j.q.y,
            sr: j.sr,
            cr: j.cr,
            sp: j.sp,
            cp: j.cp,
        }
    }

    /// Eq. (8).
    pub(crate) fn forward(&self) -> Vector3<T> {
        let Self {
            r, sr, cr, sp, cp, ..
        } = *self;
        Vector3::new(r * cp * cr, r * cp * sr, r * sp)
    }

    /// Closed-form J⁻¹ (MODEL.md section 2); only for a state inside the guards.
    pub(crate) fn jacobian_inv(&self) -> Matrix3<T> {
        let Self {
            k,
            r,
            sr,
            cr,
            sp,
            cp,
        } = *self;
        let rc = r * cp;
        #[rustfmt::skip]
        let ji = Matrix3::new(
            -sr / rc,      cr / rc,      T::zero(),
             cp * cr / k,  cp * sr / k,  sp / k,
            -sp * cr / r, -sp * sr / r,  cp / r,
        );
        ji
    }

    /// J̇ = Σᵢ (∂J/∂qᵢ) q̇ᵢ (MODEL.md section 2, with ṙ = k θ̇s).
    pub(crate) fn jacobian_dot(&self, qd: &Vector3<T>) -> Matrix3<T> {
        let Self {
            k,
            r,
            sr,
            cr,
            sp,
            cp,
        } = *self;
        let rd = k * qd.y;
        let (wr, wp) = (qd.x, qd.z);
        #[rustfmt::skip]
        let jd = Matrix3::new(
            -rd * sr * cp - r * wr * cr * cp + r * wp * sr * sp,
            -k * (wr * sr * cp + wp * cr * sp),
            -rd * sp * cr - r * wp * cp * cr + r * wr * sp * sr,
             rd * cr * cp - r * wr * sr * cp - r * wp * cr * sp,
             k * (wr * cr * cp - wp * sr * sp),
            -rd * sp * sr - r * wp * cp * sr - r * wr * sp * cr,
             T::zero(),
             k * wp * cp,
             rd * cp - r * wp * sp,
        );
        jd
    }

    /// Eq. (10) with MODEL.md E5.
    pub(crate) fn jacobian(&self) -> Matrix3<T> {
        let Self {
            k,
            r,
            sr,
            cr,
            sp,
            cp,
        } = *self;
        #[rustfmt::skip]
        let j = Matrix3::new(
            -r * sr * cp, k * cr * cp, -r * sp * cr,
             r * cr * cp, k * sr * cp, -r * sp * sr,
             T::zero(),   k * sp,       r * cp,
        );
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::*;
    use crate::{c, Guards};

    fn jacobian_matches_finite_differences<T: Real>(tol: f64) {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let j = m.jacobian(&q);
                let h: T = step_for::<T>();
                for col in 0..3 {
                    let mut qp = q;
                    let mut qm = q;
                    qp[col] += h;
                    qm[col] -= h;
                    let d = (m.forward(&qp) - m.forward(&qm)) / (h + h);
                    for row in 0..3 {
                        assert_close(j[(row, col)], d[row], tol, "J vs central difference of FK");
                    }
                }
            }
        }
    }

    fn jacobian_dot_matches_finite_differences<T: Real>(tol: f64) {
        for m in models::<T>() {
            // Along the trajectory q(t) = q0 + qd t, J̇ = dJ/dt.
            for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
                let h: T = step_for::<T>();
                let d = (m.jacobian(&(q + qd * h)) - m.jacobian(&(q - qd * h))) / (h + h);
                let jd = m.jacobian_dot(&q, &qd);
                for (a, b) in jd.iter().zip(d.iter()) {
                    assert_close(*a, *b, tol, "J̇ vs finite difference of J");
                }
            }
        }
    }

    fn inverse_is_inverse<T: Real>(tol: f64) {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let ji = m.jacobian_inv(&q).unwrap();
                let p = m.jacobian(&q) * ji;
                for (a, b) in p.iter().zip(Matrix3::<T>::identity().iter()) {
                    assert_close(*a, *b, tol, "J J⁻¹ = I");
                }
                let det = m.jacobian(&q).determinant();
                assert_close(
                    m.det_jacobian(&q),
                    det,
                    tol,
                    "closed-form det J vs LU determinant",
                );
            }
        }
    }

    fn ik_fk_round_trip<T: Real>(tol: f64) {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let back = m.inverse(&m.forward(&q)).unwrap();
                for i in 0..3 {
                    assert_close(back[i], q[i], tol, "IK(FK(q)) = q");
                }
            }
        }
    }

    fn guards<T: Real>() {
        for m in models::<T>() {
            let lim = m.guards.pitch_max;
            let eps: T = c(1e-3);
            let inside = Vector3::new(c(0.3), c(1.0), lim - eps);
            assert!(m.jacobian_inv(&inside).is_ok());
            let inside_neg = Vector3::new(c(0.3), c(1.0), -lim + eps);
            assert!(m.jacobian_inv(&inside_neg).is_ok());
            for p in [lim + eps, -lim - eps] {
                let out = Vector3::new(c(0.3), c(1.0), p);
                assert!(matches!(
                    m.jacobian_inv(&out),
                    Err(Fault::PitchOutOfRange { .. })
                ));
                // and the inverse kinematics of a point that lies outside reports it too
                assert!(matches!(
                    m.inverse(&m.forward(&out)),
                    Err(Fault::PitchOutOfRange { .. })
                ));
            }
            let small = Vector3::new(c(0.3), c(5e-4), T::zero());
            assert!(matches!(
                m.jacobian_inv(&small),
                Err(Fault::RadiusTooSmall { .. })
            ));
            let negative = Vector3::new(c(0.3), c(-1.0), T::zero());
            assert!(matches!(
                m.jacobian_inv(&negative),
                Err(Fault::RadiusTooSmall { .. })
            ));
            let bad = [
                T::from_subset(&f64::NAN),
                T::from_subset(&f64::INFINITY),
                T::from_subset(&f64::NEG_INFINITY),
            ];
            for v in bad {
                for i in 0..3 {
                    let mut q = Vector3::new(c(0.3), c(1.0), c(0.2));
                    q[i] = v;
                    assert_eq!(m.jacobian_inv(&q), Err(Fault::NonFinite { input: "q" }));
                    let mut x = Vector3::new(c(1.0), c(1.0), c(1.0));
                    x[i] = v;
                    assert_eq!(m.inverse(&x), Err(Fault::NonFinite { input: "x" }));
                }
            }
            // The origin: r = 0 is refused, not divided by.
            assert!(matches!(
                m.inverse(&Vector3::zeros()),
                Err(Fault::RadiusTooSmall { .. })
            ));
            // Slide stroke limits when configured.
            let g = Guards::try_new(lim, c(1e-3), Some((c(0.1), c(0.3)))).unwrap();
            let ms = Model::try_new(m.params, g).unwrap();
            assert!(ms
                .jacobian_inv(&Vector3::new(c(0.0), c(0.2), c(0.0)))
                .is_ok());
            assert!(matches!(
                ms.jacobian_inv(&Vector3::new(c(0.0), c(0.5), c(0.0))),
                Err(Fault::SlideOutOfRange { .. })
            ));
        }
    }

    /// Valid but extreme guards (r_min = 1e-308) cannot make J⁻¹ return an infinity.
    #[test]
    fn jacobian_inverse_never_grants_an_infinity() {
        let g = Guards::try_new(1.5, 1e-308, None).unwrap();
        let m = Model::try_new(crate::RobotParams::paper(), g).unwrap();
        let r = m.jacobian_inv(&Vector3::new(0.0, 1e-308, 1.4));
        assert!(matches!(r, Err(Fault::NonFinite { .. })), "{r:?}");
        assert!(m.jacobian_inv(&Vector3::new(0.0, 1.0, 1.4)).is_ok());
    }

    #[test]
    fn pitch_fault_message() {
        let m = Model::<f64>::paper();
        let e = m
            .jacobian_inv(&Vector3::new(0.0, 1.0, 71.3f64.to_radians()))
            .unwrap_err();
        assert_eq!(std::format!("{e}"), "pitch 71.3° outside ±60°");
    }

    /// `near` is `of` to 2 ulp for differences up to 1/64 rad on either angle, from bases all
    /// round the circle, and `of` itself beyond.
    fn near_is_of<T: Real>(tol: f64) {
        let small = 1.0 / 64.0;
        for i in 0..64 {
            let base = Vector3::new(
                c::<T>(-3.1 + 0.1 * f64::from(i)),
                c(0.7),
                c::<T>(1.4 - 0.045 * f64::from(i)),
            );
            let b = JointTrig::of(&base);
            for (dr, dp) in [
                (0.0, 0.0),
                (small, -small),
                (-small, 3e-4),
                (1e-9, small),
                (-7e-3, -1e-12),
            ] {
                let q = base + Vector3::new(c(dr), c(0.01), c(dp));
                let (got, want) = (b.near(&q), JointTrig::of(&q));
                assert_eq!(got.q(), want.q());
                let pairs = [got.rotation(), want.rotation(), got.pitch(), want.pitch()];
                for (g, w) in [(pairs[0], pairs[1]), (pairs[2], pairs[3])] {
                    assert_close(g.0, w.0, tol, "sin by the angle sum");
                    assert_close(g.1, w.1, tol, "cos by the angle sum");
                }
            }
            for d in [
                Vector3::new(0.016, 0.0, 0.0),
                Vector3::new(0.0, 0.0, -0.016),
            ] {
                let q = base + d.map(c::<T>);
                assert_eq!(
                    b.near(&q),
                    JointTrig::of(&q),
                    "beyond 1/64: evaluated directly"
                );
            }
        }
    }

    gen_tests!(near_is_of, 5e-7, 4e-16);
    gen_tests!(jacobian_matches_finite_differences, 2e-2, 1e-7);
    gen_tests!(jacobian_dot_matches_finite_differences, 2e-2, 1e-7);
    gen_tests!(inverse_is_inverse, 1e-5, 1e-12);
    gen_tests!(ik_fk_round_trip, 1e-5, 1e-12);
    gen_tests!(guards);
}
