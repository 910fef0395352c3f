//! Joint-space (eq. 7) and Cartesian (eq. 18) dynamics of the inner frame, MODEL.md
//! sections 3-4.

use nalgebra::{Matrix3, Vector3};

use crate::fault::Fault;
use crate::params::{Gravity, Model};
use crate::{c, Real};

/// The Cartesian dynamics at one state (eq. 18, Cx corrected by MODEL.md E7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianDynamics<T> {
    /// Mx = J⁻ᵀ M J⁻¹, kg.
    pub mass: Matrix3<T>,
    /// Cx = J⁻ᵀ (C − M J⁻¹ J̇) J⁻¹, kg/s.
    pub coriolis: Matrix3<T>,
    /// Gx = J⁻ᵀ G, N.
    pub gravity: Vector3<T>,
    /// J at the state (kept so that τ = Jᵀ Fx needs no second evaluation).
    pub jacobian: Matrix3<T>,
    /// J⁻¹ at the state.
    pub jacobian_inv: Matrix3<T>,
}

impl<T: Real> Model<T> {
    /// c = L − r + 2 r1 (MODEL.md section 3).
    #[inline]
    fn far_end(&self, r: T) -> T {
        self.params.length - r + self.params.r1 + self.params.r1
    }

    /// Inertia of the inner frame about the rotation axis, I = (λ/3)(r³ + c³), kg·m²
    /// (eq. 1, corrected by MODEL.md E10). Always > 0, since r + c = L + 2 r1 > 0.
    pub fn inertia(&self, theta_s: T) -> T {
        let r = self.params.k * theta_s;
        let cc = self.far_end(r);
        self.params.lambda() / c(3.0) * (r * r * r + cc * cc * cc)
    }

    /// I′ = dI/dθs = λ k (r² − c²), kg·m²/rad (MODEL.md section 3).
    pub fn inertia_prime(&self, theta_s: T) -> T {
        let r = self.params.k * theta_s;
        let cc = self.far_end(r);
        self.params.lambda() * self.params.k * (r * r - cc * cc)
    }

    /// M(q) = diag(I, m1 k², I), eq. (7) corrected by MODEL.md E1 and E4.
    pub fn mass(&self, q: &Vector3<T>) -> Matrix3<T> {
        let i = self.inertia(q.y);
        let k = self.params.k;
        Matrix3::from_diagonal(&Vector3::new(i, self.params.m1 * k * k, i))
    }

    /// C(q, q̇) in Christoffel form, MODEL.md E2 (the printed C breaks property 2).
    pub fn coriolis(&self, q: &Vector3<T>, qd: &Vector3<T>) -> Matrix3<T> {
        let h = self.inertia_prime(q.y) * c(0.5);
        let (wr, ws, wp) = (qd.x, qd.y, qd.z);
        let z = T::zero();
        #[rustfmt::skip]
        let m = Matrix3::new(
            h * ws,  h * wr,  z,
            -h * wr, z,       -h * wp,
            z,       h * wp,  h * ws,
        );
        m
    }

    /// C(q, q̇) q̇ = [I′ θ̇s θ̇r, −½ I′ (θ̇r² + θ̇p²), I′ θ̇s θ̇p] (MODEL.md section 3).
    pub fn coriolis_qd(&self, q: &Vector3<T>, qd: &Vector3<T>) -> Vector3<T> {
        let ip = self.inertia_prime(q.y);
        let (wr, ws, wp) = (qd.x, qd.y, qd.z);
        Vector3::new(
            ip * ws * wr,
            -ip * c::<T>(0.5) * (wr * wr + wp * wp),
            ip * ws * wp,
        )
    }

    /// G(q) = ∂Ep/∂q: eq. (7) corrected by MODEL.md E3 (sign of G3) and E4 (k in G2), or
    /// with [`Gravity::Exact`](crate::params::Gravity::Exact) MODEL.md section 8's G_exact.
    pub fn gravity(&self, q: &Vector3<T>) -> Vector3<T> {
        let (sr, cr) = crate::fastmath::sin_cos(q.x);
        self.gravity_with(q, sr, cr)
    }

    /// G(q) from sin θr and cos θr already computed.
    #[inline]
    fn gravity_with(&self, q: &Vector3<T>, sr: T, cr: T) -> Vector3<T> {
        let p = &self.params;
        let r = p.k * q.y;
        let mg = p.m1 * p.g;
        match p.gravity {
            Gravity::Paper => {
                let (sa, ca) = crate::fastmath::sin_cos(p.alpha + q.z);
                Vector3::new(
                    mg * (p.r1 - r) * sa * sr,
                    mg * p.k * sa * cr,
                    mg * (r - p.r1) * ca * cr,
                )
            }
            Gravity::Exact => {
                let (sa, ca) = crate::fastmath::sin_cos(p.alpha);
                let (sp, cp) = crate::fastmath::sin_cos(q.z);
                Vector3::new(
                    mg * (p.r1 - r) * sa * sr * cp,
                    mg * p.k * (sa * cp * cr + ca * sp),
                    mg * (r - p.r1) * (ca * cp - sa * sp * cr),
                )
            }
        }
    }

    /// Potential energy, J: eq. (4)'s Ep = m1 g (r − r1) sin(α + θp) cosθr, or with
    /// [`Gravity::Exact`] m1 g (r − r1) (cosθp cosθr sinα + sinθp cosα) (MODEL.md section 8).
    pub fn potential_energy(&self, q: &Vector3<T>) -> T {
        let p = &self.params;
        let arm = p.m1 * p.g * (p.k * q.y - p.r1);
        match p.gravity {
            Gravity::Paper => arm * (p.alpha + q.z).sin() * q.x.cos(),
            Gravity::Exact => {
                arm * (q.z.cos() * q.x.cos() * p.alpha.sin() + q.z.sin() * p.alpha.cos())
            }
        }
    }

    /// Kinetic energy Ek = ½ q̇ᵀ M q̇ = ½ (m1 k² θ̇s² + I θ̇r² + I θ̇p²), eq. (3) with
    /// MODEL.md E1, J.
    pub fn kinetic_energy(&self, q: &Vector3<T>, qd: &Vector3<T>) -> T {
        let m = self.mass(q);
        qd.dot(&(m * qd)) * c(0.5)
    }

    /// Joint acceleration q̈ = M⁻¹ (τ − C q̇ − G) for the net joint torque `tau` (eq. 7
    /// solved for q̈). M is diagonal with entries bounded away from zero for valid
    /// parameters, so this needs no guard.
    pub fn joint_acceleration(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
        tau: &Vector3<T>,
    ) -> Vector3<T> {
        let m = self.mass(q).diagonal();
        (tau - self.coriolis_qd(q, qd) - self.gravity(q)).component_div(&m)
    }

    /// q̈ = M⁻¹ (τ − Jᵀ f_ext − C q̇ − G) for a joint torque τ and a Cartesian force `f_ext`
    /// on point A (the plant of MODEL.md section 4 with f_ext = f_dis + F_f): the same
    /// numbers as [`Model::jacobian`] and [`Model::joint_acceleration`] give, from one
    /// evaluation of the sines and cosines of θr and θp.
    pub fn forward_dynamics(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
        tau: &Vector3<T>,
        f_ext: &Vector3<T>,
    ) -> Vector3<T> {
        let trig = crate::kinematics::Trig::of(self, q);
        let net = tau - trig.jacobian().tr_mul(f_ext);
        let m = self.mass(q).diagonal();
        let g = self.gravity_with(q, trig.sr, trig.cr);
        (net - self.coriolis_qd(q, qd) - g).component_div(&m)
    }

    /// Mx a + Cx v + Gx at (q, q̇), by matrix-vector products only: with u = J⁻¹ v and
    /// w = J⁻¹ a, Cx v = J⁻ᵀ (C u − M J⁻¹ J̇ u), Mx a = J⁻ᵀ M w and Gx = J⁻ᵀ G (eq. 18 with
    /// MODEL.md E7). After the guard check; a fault, never a non-finite vector.
    pub fn cartesian_force(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
        v: &Vector3<T>,
        a: &Vector3<T>,
    ) -> Result<Vector3<T>, Fault> {
        self.check_q(q)?;
        if !qd
            .iter()
            .chain(v.iter())
            .chain(a.iter())
            .all(|x| x.is_finite())
        {
            return Err(Fault::NonFinite {
                input: "qd, v or a",
            });
        }
        // one evaluation of the trigonometry for J⁻¹, J̇ and G (an overflow of J⁻¹ at
        // extreme guards shows in f, which is checked below)
        let trig = crate::kinematics::Trig::of(self, q);
        let ji = trig.jacobian_inv();
        let m = self.mass(q).diagonal();
        let u = ji * v;
        let w = ji * a;
        let jd_u = trig.jacobian_dot(qd) * u;
        let joint = self.coriolis(q, qd) * u - m.component_mul(&(ji * jd_u))
            + self.gravity_with(q, trig.sr, trig.cr)
            + m.component_mul(&w);
        let f = ji.tr_mul(&joint);
        if f.iter().all(|x| x.is_finite()) {
            Ok(f)
        } else {
            Err(Fault::NonFinite {
                input: "dynamics (overflow)",
            })
        }
    }

    /// Cartesian dynamics Mx, Cx, Gx of eq. (18), after the guard check. Returns a fault,
    /// never a non-finite matrix, also when finite but huge inputs overflow.
    pub fn cartesian(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
    ) -> Result<CartesianDynamics<T>, Fault> {
        let ji = self.jacobian_inv(q)?;
        if !qd.iter().all(|v| v.is_finite()) {
            return Err(Fault::NonFinite { input: "qd" });
        }
        let jit = ji.transpose();
        let m = self.mass(q);
        let cm = self.coriolis(q, qd);
        let jd = self.jacobian_dot(q, qd);
        let out = CartesianDynamics {
            mass: jit * m * ji,
            coriolis: jit * (cm - m * ji * jd) * ji,
            gravity: jit * self.gravity(q),
            jacobian: self.jacobian(q),
            jacobian_inv: ji,
        };
        let finite = out
            .mass
            .iter()
            .chain(out.coriolis.iter())
            .chain(out.gravity.iter())
            .all(|v| v.is_finite());
        if finite {
            Ok(out)
        } else {
            Err(Fault::NonFinite {
                input: "dynamics (overflow)",
            })
        }
    }
}

impl<T: Real> CartesianDynamics<T> {
    /// τ = Jᵀ Fx (eq. 11 solved for τ).
    #[inline]
    pub fn torque(&self, fx: &Vector3<T>) -> Vector3<T> {
        self.jacobian.tr_mul(fx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::*;

    mod belly;

    fn mass_is_spd<T: Real>() {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let mm = m.mass(&q);
                assert!(mm.cholesky().is_some(), "M not positive definite at {q:?}");
            }
        }
    }

    fn skew_property<T: Real>(tol: f64) {
        for m in models::<T>() {
            for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
                let h = step_for::<T>();
                let mdot = (m.mass(&(q + qd * h)) - m.mass(&(q - qd * h))) / (h + h);
                let n = mdot - m.coriolis(&q, &qd) * c::<T>(2.0);
                let s = n + n.transpose();
                let scale = mdot.norm() + m.coriolis(&q, &qd).norm();
                for v in s.iter() {
                    assert_close(
                        *v,
                        T::zero(),
                        tol * (1.0 + crate::to_f32(scale) as f64),
                        "Ṁ − 2C skew",
                    );
                }
                // And C q̇ matches the closed form of C times q̇.
                let cq = m.coriolis(&q, &qd) * qd;
                for (a, b) in cq.iter().zip(m.coriolis_qd(&q, &qd).iter()) {
                    assert_close(*a, *b, tol, "C q̇ closed form");
                }
            }
        }
    }

    fn gravity_is_gradient<T: Real>(tol: f64) {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let g = m.gravity(&q);
                let h = step_for::<T>();
                for i in 0..3 {
                    let (mut qp, mut qm) = (q, q);
                    qp[i] += h;
                    qm[i] -= h;
                    let d = (m.potential_energy(&qp) - m.potential_energy(&qm)) / (h + h);
                    assert_close(g[i], d, tol, "G = ∂Ep/∂q");
                }
            }
        }
    }

    /// −J_cᵀ m1 g⃗ at q for the plane-frame gravity `g_vec`, with J_c = ∂p/∂q the Jacobian of
    /// the centre of mass p = (r − r1) û: J with its rotation and pitch columns scaled by
    /// (r − r1)/r.
    fn weight_of_the_centre_of_mass<T: Real>(
        m: &Model<T>,
        q: &Vector3<T>,
        g_vec: &Vector3<T>,
    ) -> Vector3<T> {
        let p = m.params();
        let r = p.k() * q.y;
        let mut jc = m.jacobian(q);
        let s = (r - p.r1()) / r;
        for row in 0..3 {
            jc[(row, 0)] *= s;
            jc[(row, 2)] *= s;
        }
        -(jc.transpose() * g_vec) * p.m1()
    }

    /// MODEL.md section 8: G_exact = −J_cᵀ m1 g⃗, with J_c = ∂p/∂q the Jacobian of the centre
    /// of mass p = (r − r1) û (J with its rotation and pitch columns scaled by (r − r1)/r)
    /// and g⃗ = −g (sinα, 0, cosα) in the plane frame; and the printed G equals it at θr = 0.
    fn exact_gravity_is_the_weight_of_the_centre_of_mass<T: Real>(tol: f64) {
        for m in models::<T>() {
            let p = *m.params();
            let exact =
                Model::try_new(p.with_gravity(Gravity::Exact).unwrap(), *m.guards()).unwrap();
            let paper =
                Model::try_new(p.with_gravity(Gravity::Paper).unwrap(), *m.guards()).unwrap();
            let g_vec = Vector3::new(p.alpha().sin(), T::zero(), p.alpha().cos()) * -p.g();
            for q in sample_q::<T>() {
                let want = weight_of_the_centre_of_mass(&m, &q, &g_vec);
                let got = exact.gravity(&q);
                for i in 0..3 {
                    assert_close(
                        got[i],
                        want[i],
                        tol * (1.0 + crate::to_f32(want.norm()) as f64),
                        "G_exact",
                    );
                }
                let q0 = Vector3::new(T::zero(), q.y, q.z);
                for i in 0..3 {
                    assert_close(
                        exact.gravity(&q0)[i],
                        paper.gravity(&q0)[i],
                        tol * 100.0,
                        "θr = 0",
                    );
                }
            }
        }
    }

    fn inertia_prime_is_derivative<T: Real>(tol: f64) {
        for m in models::<T>() {
            for q in sample_q::<T>() {
                let h = step_for::<T>();
                let d = (m.inertia(q.y + h) - m.inertia(q.y - h)) / (h + h);
                assert_close(m.inertia_prime(q.y), d, tol, "I′ = dI/dθs");
            }
        }
    }

    fn cartesian_spd_and_skew<T: Real>(tol: f64) {
        for m in models::<T>() {
            for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
                let cd = m.cartesian(&q, &qd).unwrap();
                let sym = cd.mass - cd.mass.transpose();
                assert!(sym.norm() <= c::<T>(tol) * cd.mass.norm(), "Mx symmetric");
                assert!(cd.mass.cholesky().is_some(), "Mx positive definite");
                let h = step_for::<T>();
                let mp = m.cartesian(&(q + qd * h), &qd).unwrap().mass;
                let mm = m.cartesian(&(q - qd * h), &qd).unwrap().mass;
                let mdot = (mp - mm) / (h + h);
                let n = mdot - cd.coriolis * c::<T>(2.0);
                let s = n + n.transpose();
                let scale = mdot.norm() + cd.coriolis.norm() + T::one();
                assert!(
                    s.norm() <= c::<T>(tol) * scale,
                    "Ṁx − 2Cx skew: {}",
                    s.norm()
                );
            }
        }
    }

    fn joint_and_cartesian_agree<T: Real>(tol: f64) {
        for m in models::<T>() {
            let qdd_set = sample_qd::<T>();
            for ((q, qd), qdd) in sample_q::<T>()
                .into_iter()
                .zip(sample_qd::<T>())
                .zip(qdd_set.iter().rev())
            {
                let cd = m.cartesian(&q, &qd).unwrap();
                let j = m.jacobian(&q);
                let xd = j * qd;
                let xdd = j * qdd + m.jacobian_dot(&q, &qd) * qd;
                let lhs = j.transpose() * (cd.mass * xdd + cd.coriolis * xd + cd.gravity);
                let rhs = m.mass(&q) * qdd + m.coriolis_qd(&q, &qd) + m.gravity(&q);
                for (a, b) in lhs.iter().zip(rhs.iter()) {
                    assert_close(*a, *b, tol, "Jᵀ(Mx ẍ + Cx ẋ + Gx) = M q̈ + C q̇ + G");
                }
                // and the forward dynamics inverts the inverse dynamics
                let back = m.joint_acceleration(&q, &qd, &rhs);
                for (a, b) in back.iter().zip(qdd.iter()) {
                    assert_close(*a, *b, tol, "q̈ from τ");
                }
            }
        }
    }

    /// Symbolic values at one state, worked by hand from MODEL.md (paper parameters,
    /// θr = 0, θs = 1, θp = 0): r = 1, c = 0.2 − 1 + 0.1 = −0.7, λ = 30,
    /// I = 10 (1 − 0.343) = 6.57, I′ = 30 (1 − 0.49) = 15.3,
    /// G = [0, 6·9.81·sin(π/6), 6·9.81·0.95·cos(π/6)].
    fn symbolic_values<T: Real>(tol: f64) {
        let m = Model::<T>::paper();
        let q = Vector3::new(T::zero(), T::one(), T::zero());
        assert_close(m.inertia(q.y), c(6.57), tol, "I");
        assert_close(m.inertia_prime(q.y), c(15.3), tol, "I′");
        let g = m.gravity(&q);
        assert_close(g.x, T::zero(), tol, "G1");
        assert_close(g.y, c(6.0 * 9.81 * 0.5), tol, "G2");
        assert_close(g.z, c(6.0 * 9.81 * 0.95 * 0.75f64.sqrt()), tol, "G3");
        assert_close(m.det_jacobian(&q), -T::one(), tol, "det J");
    }

    /// The shared-trigonometry forms give the numbers of the separate functions: the plant's
    /// q̈ bit for bit, Mx a + Cx v + Gx to rounding.
    fn shared_forms_agree<T: Real>(tol: f64) {
        for m in models::<T>() {
            for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
                let tau = Vector3::new(c(1.5), c(-2.0), c(0.7));
                let ext = Vector3::new(c(0.3), c(-0.1), c(0.25));
                let net = tau - m.jacobian(&q).tr_mul(&ext);
                assert_eq!(
                    m.forward_dynamics(&q, &qd, &tau, &ext),
                    m.joint_acceleration(&q, &qd, &net)
                );
                let (v, a) = (qd * c::<T>(0.3), qd.yzx());
                let cd = m.cartesian(&q, &qd).unwrap();
                let want = cd.mass * a + cd.coriolis * v + cd.gravity;
                let got = m.cartesian_force(&q, &qd, &v, &a).unwrap();
                for (g, w) in got.iter().zip(want.iter()) {
                    assert_close(*g, *w, tol, "Mx a + Cx v + Gx by vectors");
                }
            }
        }
    }

    gen_tests!(shared_forms_agree, 1e-3, 1e-9);
    gen_tests!(mass_is_spd);
    gen_tests!(skew_property, 2e-2, 1e-6);
    gen_tests!(gravity_is_gradient, 2e-2, 1e-6);
    gen_tests!(
        exact_gravity_is_the_weight_of_the_centre_of_mass,
        1e-5,
        1e-12
    );
    gen_tests!(inertia_prime_is_derivative, 2e-2, 1e-6);
    gen_tests!(cartesian_spd_and_skew, 5e-2, 1e-5);
    gen_tests!(joint_and_cartesian_agree, 1e-3, 1e-9);
    gen_tests!(symbolic_values, 1e-5, 1e-12);
}
