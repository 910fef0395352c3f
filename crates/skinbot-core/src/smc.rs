//! The sliding-mode baseline (MODEL.md section 6). The paper compares against a
//! sliding-mode controller without printing its law; this is the law MODEL.md chose:
//!
//! s = (ẋ − ẋ_d) + Λ e1 with Λ = K1,  Fx = −K_s s − Γ sat(s/δ),  τ = Jᵀ Fx,
//!
//! with sat = sign when δ = 0. Section 5's δ_i = 0.002 and Γ = diag[150, 150, 150] are its
//! boundary layer and switching gain, with K_s = 0.

use nalgebra::Vector3;

use crate::blf::barrier_check;
use crate::controller::{
    finish, tracking, ControlInput, ControlOutput, Controller, ControllerState,
};
use crate::fault::Fault;
use crate::kinematics::JointTrig;
use crate::params::Model;
use crate::time::Period;
use crate::validate::{check_each, Limit, ParamError};
use crate::{c, Real};

/// Validated configuration of the sliding-mode controller at a fixed sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcConfig<T> {
    model: Model<T>,
    gains: SmcGains<T>,
    period: Period,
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

    /// Checks every gain; the error names the first bad one (with its index).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_each("lambda", self.lambda.iter(), Limit::POSITIVE)?;
        check_each("ks", self.ks.iter(), Limit::NON_NEGATIVE)?;
        check_each("gamma", self.gamma.iter(), Limit::NON_NEGATIVE)?;
        check_each("delta", self.delta.iter(), Limit::NON_NEGATIVE)?;
        Ok(())
    }
}

/// The sliding-mode law keeps no memory but the last torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcState<T> {
    last_tau: Vector3<T>,
}

impl<T: Real> SmcState<T> {
    /// The torque of the last sample that succeeded (zero before the first), N·m.
    #[inline]
    pub fn last_tau(&self) -> Vector3<T> {
        self.last_tau
    }
}

impl<T: Real> ControllerState<T> for SmcState<T> {
    #[inline]
    fn last_tau(&self) -> Vector3<T> {
        self.last_tau
    }
}

impl<T: Real> SmcConfig<T> {
    /// Validated construction (see [`SmcGains`] for the limits) at sample period h.
    pub fn try_new(
        model: Model<T>,
        gains: SmcGains<T>,
        period: Period,
    ) -> Result<Self, ParamError> {
        gains.validate()?;
        Ok(Self {
            model,
            gains,
            period,
            stop_at: None,
        })
    }

    /// MODEL.md section 6's controller with Section 5's values on `model` at 1 kHz.
    pub fn paper(model: Model<T>) -> Result<Self, ParamError> {
        Self::try_new(model, SmcGains::paper(), Period::PAPER)
    }

    /// Also report [`Fault::BarrierReached`] when |e1i| ≥ `bound_i` (m). Off by default: the
    /// sliding-mode law has no barrier, and the comparison of Table 1 lets it run past ±b.
    pub fn with_error_limit(mut self, bound: Vector3<T>) -> Result<Self, ParamError> {
        check_each("error_limit", bound.iter(), Limit::POSITIVE)?;
        self.stop_at = Some(bound);
        Ok(self)
    }

    /// The error limit of [`Self::with_error_limit`], if set.
    #[inline]
    pub fn error_limit(&self) -> Option<Vector3<T>> {
        self.stop_at
    }

    /// The gains.
    #[inline]
    pub fn gains(&self) -> &SmcGains<T> {
        &self.gains
    }

    /// The model the controller uses for its kinematics.
    #[inline]
    pub fn model(&self) -> &Model<T> {
        &self.model
    }

    /// The sample period h.
    #[inline]
    pub fn period(&self) -> Period {
        self.period
    }

    /// A fresh state (no torque yet).
    pub fn init_state(&self) -> SmcState<T> {
        SmcState {
            last_tau: Vector3::zeros(),
        }
    }

    /// One sample of the sliding-mode law. On `Err` the state is unchanged.
    pub fn step(
        &self,
        state: &mut SmcState<T>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        self.step_with(state, input, None)
    }

    /// [`Self::step`] with the sines and cosines of the input's q already evaluated (a
    /// simulator shares them with its plant). The same numbers: `at_q` is used only when its
    /// q is the input's, bit for bit.
    pub fn step_at(
        &self,
        state: &mut SmcState<T>,
        input: &ControlInput<T>,
        at_q: &JointTrig<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        self.step_with(state, input, Some(at_q))
    }

    #[inline]
    fn step_with(
        &self,
        state: &mut SmcState<T>,
        input: &ControlInput<T>,
        at_q: Option<&JointTrig<T>>,
    ) -> Result<ControlOutput<T>, Fault> {
        let g = &self.gains;
        let tr = tracking(&self.model, &g.lambda, input, at_q)?;
        if let Some(bound) = &self.stop_at {
            barrier_check(&tr.e1, bound)?;
        }
        let s = tr.e2; // ẋ − (ẋ_d − Λ e1) = (ẋ − ẋ_d) + Λ e1
        let damping = -g.ks.component_mul(&s);
        let mut switching = Vector3::zeros();
        for (((o, si), gm), d) in switching
            .iter_mut()
            .zip(s.iter())
            .zip(g.gamma.iter())
            .zip(g.delta.iter())
        {
            *o = -*gm * sat(*si, *d);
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
            estimate: Vector3::zeros(),
            damping,
            switching,
        })?;
        state.last_tau = out.tau;
        Ok(out)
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
    type State = SmcState<T>;

    fn period(&self) -> Period {
        self.period
    }

    fn init_state(&self) -> SmcState<T> {
        SmcConfig::init_state(self)
    }

    fn step(
        &self,
        state: &mut SmcState<T>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        SmcConfig::step(self, state, input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{Sinusoid, Trajectory};
    use crate::testutil::*;
    use crate::time::Time;

    /// `step_at` is `step`, bit for bit, with the sines and cosines of the input's q, and with
    /// those of another q (which it must not use).
    fn step_at_is_step<T: Real>() {
        let model = Model::<T>::paper();
        let smc = SmcConfig::paper(model).unwrap();
        let reference = Sinusoid::<T>::paper().sample(Time::ZERO);
        let offset = Vector3::new(c::<T>(1e-3), c(-5e-4), c(2e-4));
        let q = model.inverse(&(reference.pos + offset)).unwrap();
        let qd = model.jacobian_inv(&q).unwrap() * reference.vel;
        let input = ControlInput { q, qd, reference };
        let other = JointTrig::of(&(q + Vector3::repeat(c::<T>(0.01))));
        for at_q in [JointTrig::of(&q), other] {
            let (mut a, mut b) = (smc.init_state(), smc.init_state());
            let want = smc.step(&mut a, &input).unwrap();
            assert_eq!(smc.step_at(&mut b, &input, &at_q).unwrap(), want);
            assert_eq!(a, b);
        }
    }

    #[test]
    fn step_at_is_step_f32() {
        step_at_is_step::<f32>();
    }

    #[test]
    fn step_at_is_step_f64() {
        step_at_is_step::<f64>();
    }

    fn law<T: Real>(tol: f64) {
        let model = Model::<T>::paper();
        let ctl = SmcConfig::paper(model).unwrap();
        let reference = Sinusoid::<T>::paper().sample(Time::from_nanos(700_000_000));
        let q = model
            .inverse(&(reference.pos + Vector3::new(c(1e-5), c(-0.01), c(0.0))))
            .unwrap();
        let qd = model.jacobian_inv(&q).unwrap() * reference.vel;
        let mut st = ctl.init_state();
        let out = ctl
            .step(&mut st, &ControlInput { q, qd, reference })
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
        assert_eq!(st.last_tau(), out.tau);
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
        let p = Period::PAPER;
        let mut g = SmcGains::paper();
        g.delta.x = -1.0;
        assert_eq!(SmcConfig::try_new(m, g, p).unwrap_err().param, "delta");
        let mut g = SmcGains::paper();
        g.lambda.y = 0.0;
        let e = SmcConfig::try_new(m, g, p).unwrap_err();
        assert_eq!((e.param, e.index), ("lambda", Some(1)));
        let mut g = SmcGains::paper();
        g.gamma.z = f64::NAN;
        assert_eq!(SmcConfig::try_new(m, g, p).unwrap_err().param, "gamma");
    }
}
