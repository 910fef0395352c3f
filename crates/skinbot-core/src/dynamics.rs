//! Joint-space (eq. 7) and Cartesian (eq. 18) dynamics of the inner frame, MODEL.md
//! sections 3-4.

use nalgebra::{Matrix3, Vector3};

use crate::fault::Fault;
use crate::kinematics::JointTrig;
use crate::params::{Gravity, Model};
use crate::{all_finite, c, Real};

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
    /// with [`Gravity::Exact`] MODEL.md section 8's G_exact.
    pub fn gravity(&self, q: &Vector3<T>) -> Vector3<T> {
        self.gravity_at(&JointTrig::of(q))
    }

    /// G(q) from the sines and cosines of q already computed (and sin α, cos α kept with α).
    #[inline]
    fn gravity_at(&self, j: &JointTrig<T>) -> Vector3<T> {
        let p = &self.params;
        let ((sr, cr), (sp, cp)) = (j.rotation(), j.pitch());
        let r = p.k * j.q().y;
        let mg = p.m1 * p.g;
        let (sa, ca) = (p.sin_alpha, p.cos_alpha);
        match p.gravity {
            Gravity::Paper => {
                // sin and cos of α + θp, by the angle sum
                let (sa, ca) = (sa * cp + ca * sp, ca * cp - sa * sp);
                Vector3::new(
                    mg * (p.r1 - r) * sa * sr,
                    mg * p.k * sa * cr,
                    mg * (r - p.r1) * ca * cr,
                )
            }
            Gravity::Exact => Vector3::new(
                mg * (p.r1 - r) * sa * sr * cp,
                mg * p.k * (sa * cp * cr + ca * sp),
                mg * (r - p.r1) * (ca * cp - sa * sp * cr),
            ),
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
        self.forward_dynamics_at(&JointTrig::of(q), qd, tau, f_ext)
    }

    /// [`Model::forward_dynamics`] at the q of `j`, with its sines and cosines.
    #[inline]
    pub fn forward_dynamics_at(
        &self,
        j: &JointTrig<T>,
        qd: &Vector3<T>,
        tau: &Vector3<T>,
        f_ext: &Vector3<T>,
    ) -> Vector3<T> {
        let q = j.q();
        let ((sr, cr), (sp, cp)) = (j.rotation(), j.pitch());
        let (k, r) = (self.params.k, self.params.k * q.y);
        // Jᵀ f of eq. (10), factored by a = cos θr fx + sin θr fy (f along the arm's azimuth)
        let f = f_ext;
        let a = cr * f.x + sr * f.y;
        let jt_f = Vector3::new(
            r * cp * (cr * f.y - sr * f.x),
            k * (cp * a + sp * f.z),
            r * (cp * f.z - sp * a),
        );
        let m = self.mass(q).diagonal();
        let g = self.gravity_at(j);
        (tau - jt_f - self.coriolis_qd(q, qd) - g).component_div(&m)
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
        self.cartesian_force_at(&JointTrig::of(q), qd, v, a)
    }

    /// [`Model::cartesian_force`] at the q of `j`, with its sines and cosines.
    pub fn cartesian_force_at(
        &self,
        j: &JointTrig<T>,
        qd: &Vector3<T>,
        v: &Vector3<T>,
        a: &Vector3<T>,
    ) -> Result<Vector3<T>, Fault> {
        let q = j.q();
        self.check_q(q)?;
        if !(all_finite(qd.as_slice()) & all_finite(v.as_slice()) & all_finite(a.as_slice())) {
            return Err(Fault::NonFinite {
                input: "qd, v or a",
            });
        }
        // one evaluation of the trigonometry for J⁻¹, J̇ and G (an overflow of J⁻¹ at
        // extreme guards shows in f, which is checked below)
        let trig = crate::kinematics::Trig::at(self, j);
        let ji = trig.jacobian_inv();
        let m = self.mass(q).diagonal();
        let u = ji * v;
        let w = ji * a;
        let jd_u = trig.jacobian_dot(qd) * u;
        let joint = self.coriolis(q, qd) * u - m.component_mul(&(ji * jd_u))
            + self.gravity_at(j)
            + m.component_mul(&w);
        let f = ji.tr_mul(&joint);
        if all_finite(f.as_slice()) {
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
mod tests;
