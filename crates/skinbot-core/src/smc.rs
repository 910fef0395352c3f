//! The sliding-mode baseline (MODEL.md section 6). The paper compares against a
//! sliding-mode controller without printing its law; this is the law MODEL.md chose:
//!
//! s = (ẋ − ẋ_d) + Λ e1 with Λ = K1,  Fx = −K_s s − Γ sat(s/δ),  τ = Jᵀ Fx,
//!
//! with sat = sign when δ = 0. Section 5's δ_i = 0.002 and Γ = diag[150, 150, 150] are its
//! boundary layer and switching gain, with K_s = 0.

use nalgebra::Vector3;

use crate::blf::barrier_check;
use crate::controller::{finish, tracking, ControlInput, ControlOutput, Controller};
use crate::fault::{Fault, ParamError};
use crate::params::{all_above, all_non_negative, Model};
use crate::{c, Real};

/// Validated configuration of the sliding-mode controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcConfig<T> {
    model: Model<T>,
    lambda: Vector3<T>,
    ks: Vector3<T>,
    gamma: Vector3<T>,
    delta: Vector3<T>,
    stop_at: Option<Vector3<T>>,
}

/// Gains of the sliding-mode controller, before validation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcGains<T> {
    /// Λ = diag(λ_i), 1/s, > 0 (MODEL.md: Λ = K1).
    pub lambda: Vector3<T>,
    /// K_s, N·s/m, ≥ 0.
    pub ks: Vector3<T>,
    /// Γ, N, ≥ 0 (switching gain).
    pub gamma: Vector3<T>,
    /// δ, m/s, ≥ 0 (boundary layer; 0 gives the pure sign function).
    pub delta: Vector3<T>,
}

impl<T: Real> SmcGains<T> {
    /// MODEL.md section 6 with Section 5's values: Λ = 10, K_s = 0, Γ = 150, δ = 0.002.
    pub fn paper() -> Self {
        Self {
            lambda: Vector3::repeat(c(10.0)),
            ks: Vector3::zeros(),
            gamma: Vector3::repeat(c(150.0)),
            delta: Vector3::repeat(c(0.002)),
        }
    }
}

impl<T: Real> SmcConfig<T> {
    /// Validated construction.
    pub fn try_new(model: Model<T>, gains: SmcGains<T>) -> Result<Self, ParamError> {
        all_above("lambda", &gains.lambda, T::zero(), "finite and > 0")?;
        all_non_negative("ks", &gains.ks)?;
        all_non_negative("gamma", &gains.gamma)?;
        all_non_negative("delta", &gains.delta)?;
        Ok(Self {
            model,
            lambda: gains.lambda,
            ks: gains.ks,
            gamma: gains.gamma,
            delta: gains.delta,
            stop_at: None,
        })
    }

    /// Also report [`Fault::BarrierReached`] when |e1i| ≥ `bound_i` (m). Off by default: the
    /// sliding-mode law has no barrier, and the comparison of Table 1 lets it run past ±b.
    pub fn with_error_limit(mut self, bound: Vector3<T>) -> Result<Self, ParamError> {
        all_above("error_limit", &bound, T::zero(), "finite and > 0")?;
        self.stop_at = Some(bound);
        Ok(self)
    }
}

/// sat(u) = clamp(u, −1, 1); sign(s) when the layer δ is 0 (sign(0) = 0).
#[inline]
fn sat<T: Real>(s: T, delta: T) -> T {
    if delta > T::zero() {
        (s / delta).max(-T::one()).min(T::one())
    } else if s > T::zero() {
        T::one()
    } else if s < T::zero() {
        -T::one()
    } else {
        T::zero()
    }
}

impl<T: Real> Controller<T> for SmcConfig<T> {
    /// The sliding-mode law keeps no memory but the last torque.
    type State = Vector3<T>;

    fn init_state(&self) -> Vector3<T> {
        Vector3::zeros()
    }

    fn step(
        &self,
        state: &mut Vector3<T>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        let tr = tracking(&self.model, &self.lambda, input)?;
        if let Some(bound) = &self.stop_at {
            barrier_check(&tr.e1, bound)?;
        }
        let s = tr.e2; // ẋ − (ẋ_d − Λ e1) = (ẋ − ẋ_d) + Λ e1
        let damping = -self.ks.component_mul(&s);
        let mut switching = Vector3::zeros();
        for (((o, si), g), d) in switching
            .iter_mut()
            .zip(s.iter())
            .zip(self.gamma.iter())
            .zip(self.delta.iter())
        {
            *o = -*g * sat(*si, *d);
        }
        let fx = damping + switching;
        let out = finish(ControlOutput {
            tau: tr.jacobian.tr_mul(&fx),
            fx,
            x: tr.x,
            xdot: tr.xdot,
            e1: tr.e1,
            e2: s,
            alpha: tr.alpha,
            alpha_dot: tr.alpha_dot,
            barrier: Vector3::zeros(),
            phi: Vector3::zeros(),
            damping,
            switching,
            v1: T::zero(),
            theta_norm: T::zero(),
        })?;
        *state = out.tau;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{Sinusoid, Trajectory};
    use crate::testutil::*;

    fn law<T: Real>(tol: f64) {
        let model = Model::<T>::paper();
        let ctl = SmcConfig::try_new(model, SmcGains::paper()).unwrap();
        let reference = Sinusoid::<T>::paper().sample(c(0.7));
        let q = model
            .inverse(&(reference.pos + Vector3::new(c(1e-5), c(-0.01), c(0.0))))
            .unwrap();
        let qd = model.jacobian_inv(&q).unwrap() * reference.vel;
        let mut st = ctl.init_state();
        let out = ctl
            .step(
                &mut st,
                &ControlInput {
                    q,
                    qd,
                    reference,
                    dt: c(1e-3),
                },
            )
            .unwrap();
        // s = Λ e1 here (ẋ = ẋ_d): inside the layer on x, saturated on y, zero on z
        assert_close(out.e2.x, out.e1.x * c(10.0), tol, "s = ė1 + Λ e1");
        assert_close(
            out.fx.x,
            -out.e2.x / c(0.002) * c(150.0),
            tol,
            "inside the layer: −Γ s/δ",
        );
        assert_close(out.fx.y, c(150.0), tol, "saturated: −Γ sign(s)");
        assert_close(out.fx.z, T::zero(), 10.0 * tol, "s = 0: no force");
        let tau = model.jacobian(&q).transpose() * out.fx;
        assert_close((out.tau - tau).norm(), T::zero(), tol, "τ = Jᵀ Fx");
        assert_eq!(st, out.tau);
    }

    gen_tests!(law, 1e-3, 1e-9);

    #[test]
    fn sign_when_no_layer() {
        assert_eq!(sat(0.3f64, 0.0), 1.0);
        assert_eq!(sat(-1e-9f64, 0.0), -1.0);
        assert_eq!(sat(0.0f64, 0.0), 0.0);
        assert_eq!(sat(0.001f64, 0.002), 0.5);
    }

    #[test]
    fn refuses_bad_gains() {
        let m = Model::<f64>::paper();
        let mut g = SmcGains::paper();
        g.delta.x = -1.0;
        assert_eq!(SmcConfig::try_new(m, g).unwrap_err().field, "delta");
        let mut g = SmcGains::paper();
        g.lambda.x = 0.0;
        assert_eq!(SmcConfig::try_new(m, g).unwrap_err().field, "lambda");
    }
}
