//! The BLF backstepping controller with adaptive fuzzy approximation (paper eqs. 20-37,
//! MODEL.md section 5).
//!
//! Discretisation: the controller runs at the fixed sample period h of its configuration,
//! with the measured state held over the period. The adaptive law θ̇_i = γ ξ e2_i − 2a θ_i
//! (eq. 37) is linear in θ with ξ e2 held constant over the period, so it is advanced by its
//! exact solution θ ← e^{−2ah} θ + γ (1 − e^{−2ah})/(2a) e2 ξᵀ, whose two constants depend
//! only on h, γ and a and are computed once, in [`BlfConfig::try_new`]. This is stable for
//! every h, unlike explicit Euler when 2ah > 2. Φ in the output of a sample uses θ from
//! before that sample's update. Entries of θ below 1e-15 in magnitude are set to 0 (and ξ
//! drops weights below e^-40), so that f32 does not compute with subnormal numbers.
//!
//! At the barrier (|e1i| ≥ b_i) the barrier term is undefined: `step` returns
//! [`Fault::BarrierReached`], leaves θ untouched and produces no torque. The last finite
//! torque stays available as [`BlfState::last_tau`], so the caller can hold it for a few
//! samples while it brings the robot to a safe stop (skinbot-sim stops the run there).

use nalgebra::{SMatrix, Vector3};

use crate::controller::{
    finish, tracking, ControlInput, ControlOutput, Controller, ControllerState,
};
use crate::fault::{Axis, Fault};
use crate::fuzzy::FuzzyBasis;
use crate::kinematics::JointTrig;
use crate::params::Model;
use crate::time::Period;
use crate::validate::{check, check_each, Limit, ParamError};
use crate::{c, to_f32, to_f64, Real};

/// Validated configuration of the BLF-fuzzy controller with `R` fuzzy rules at a fixed
/// sample period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfConfig<T, const R: usize = 7> {
    model: Model<T>,
    gains: BlfGains<T>,
    fuzzy: FuzzyBasis<T, R>,
    period: Period,
    /// e^{−2ah}: the decay of θ over one period.
    decay: T,
    /// γ (1 − e^{−2ah}) / (2a): the gain of e2 ξᵀ over one period.
    gain: T,
}

/// Gains of the BLF-fuzzy controller, before validation. The limits are the conditions of
/// the paper's stability proof (eqs. 38-46).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfGains<T> {
    /// k_i of K1 = diag(k_i), 1/s (eq. 25), > 0.
    pub k1: Vector3<T>,
    /// Diagonal of K2, N·s/m (eq. 35), > 0.5 so that λmin(K2 − I/2) > 0 (after eq. 46).
    pub k2: Vector3<T>,
    /// Barrier half-widths b_i, m (eq. 23), > 0.
    pub b: Vector3<T>,
    /// Extra damping l, N·s/m (eq. 35), > 0 (the proof's Young inequality needs l > 0).
    pub l: T,
    /// Adaptation gain γ (eq. 37), > 0.
    pub gamma: T,
    /// Leakage a, 1/s (eq. 37, σ-modification), > 0 (it bounds θ in the proof).
    pub a: T,
}

impl<T: Real> BlfGains<T> {
    /// Section 5: k_i = 10, K2 = diag[100, 100, 100], b_i = 0.005 m, l = 4, γ = 3, a = 1.5.
    pub fn paper() -> Self {
        Self {
            k1: Vector3::repeat(c(10.0)),
            k2: Vector3::repeat(c(100.0)),
            b: Vector3::repeat(c(0.005)),
            l: c(4.0),
            gamma: c(3.0),
            a: c(1.5),
        }
    }

    /// Checks every gain; the error names the first bad one (with its index).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_each("k1", self.k1.iter(), Limit::POSITIVE)?;
        check_each("k2", self.k2.iter(), Limit::Above(0.5))
            .map_err(|e| e.because("lambda_min(K2 - I/2) > 0"))?;
        check_each("b", self.b.iter(), Limit::POSITIVE)?;
        check("l", self.l, Limit::POSITIVE)?;
        check("gamma", self.gamma, Limit::POSITIVE)?;
        check("a", self.a, Limit::POSITIVE)?;
        Ok(())
    }
}

/// Mutable state: the adaptive weights θ ∈ R^{3×R} and the last good torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfState<T, const R: usize = 7> {
    theta: SMatrix<T, 3, R>,
    last_tau: Vector3<T>,
}

impl<T: Real, const R: usize> BlfState<T, R> {
    /// θ, row i approximating axis i (eq. 33).
    #[inline]
    pub fn theta(&self) -> &SMatrix<T, 3, R> {
        &self.theta
    }

    /// The torque of the last sample that succeeded (zero before the first), N·m.
    #[inline]
    pub fn last_tau(&self) -> Vector3<T> {
        self.last_tau
    }
}

impl<T: Real, const R: usize> ControllerState<T> for BlfState<T, R> {
    #[inline]
    fn last_tau(&self) -> Vector3<T> {
        self.last_tau
    }
}

impl<T: Real, const R: usize> BlfConfig<T, R> {
    /// Validated construction: the gains (see [`BlfGains`]), a validated rule base and model,
    /// and the sample period h.
    pub fn try_new(
        model: Model<T>,
        gains: BlfGains<T>,
        fuzzy: FuzzyBasis<T, R>,
        period: Period,
    ) -> Result<Self, ParamError> {
        gains.validate()?;
        let (decay, gain) = zoh_constants(gains.gamma, gains.a, period.secs::<T>())?;
        Ok(Self {
            model,
            gains,
            fuzzy,
            period,
            decay,
            gain,
        })
    }

    /// The barrier half-widths b, m.
    #[inline]
    pub fn bounds(&self) -> Vector3<T> {
        self.gains.b
    }

    /// The gains.
    #[inline]
    pub fn gains(&self) -> &BlfGains<T> {
        &self.gains
    }

    /// The model the controller uses for its kinematics.
    #[inline]
    pub fn model(&self) -> &Model<T> {
        &self.model
    }

    /// The rule base.
    #[inline]
    pub fn fuzzy(&self) -> &FuzzyBasis<T, R> {
        &self.fuzzy
    }

    /// The sample period h.
    #[inline]
    pub fn period(&self) -> Period {
        self.period
    }

    /// A fresh state: θ(0) = 0, no torque yet.
    pub fn init_state(&self) -> BlfState<T, R> {
        BlfState {
            theta: SMatrix::zeros(),
            last_tau: Vector3::zeros(),
        }
    }

    /// A state whose estimate starts at `phi0`, Φ(0) = φ0 (θ's row i all φ0_i: ξ sums to 1):
    /// the known load at the start, as a frame about to release its cups pre-loads its
    /// actuators with it (at rest, f = −Gx). Non-finite entries start at 0.
    pub fn init_state_with(&self, phi0: &Vector3<T>) -> BlfState<T, R> {
        let mut theta = SMatrix::<T, 3, R>::zeros();
        for (i, v) in phi0.iter().enumerate() {
            if v.is_finite() {
                theta.row_mut(i).fill(*v);
            }
        }
        BlfState {
            theta,
            last_tau: Vector3::zeros(),
        }
    }

    /// One sample of eq. (35) and the adaptive law (37). On `Err` the state is unchanged.
    pub fn step(
        &self,
        state: &mut BlfState<T, R>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        self.step_with(state, input, None)
    }

    /// [`Self::step`] with the sines and cosines of the input's q already evaluated (a
    /// simulator shares them with its plant). The same numbers: `at_q` is used only when its
    /// q is the input's, bit for bit.
    pub fn step_at(
        &self,
        state: &mut BlfState<T, R>,
        input: &ControlInput<T>,
        at_q: &JointTrig<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        self.step_with(state, input, Some(at_q))
    }

    #[inline]
    fn step_with(
        &self,
        state: &mut BlfState<T, R>,
        input: &ControlInput<T>,
        at_q: Option<&JointTrig<T>>,
    ) -> Result<ControlOutput<T>, Fault> {
        let g = &self.gains;
        let tr = tracking(&self.model, &g.k1, input, at_q)?;
        barrier_check(&tr.e1, &g.b)?;
        // Fuzzy input x_fls = [x, ẋ, α, α̇] ∈ R¹² (eq. 33).
        let (x, xd, a, ad) = (&tr.x, &tr.xdot, &tr.alpha, &tr.alpha_dot);
        #[rustfmt::skip]
        let x_fls = [x.x, x.y, x.z, xd.x, xd.y, xd.z, a.x, a.y, a.z, ad.x, ad.y, ad.z];
        let xi = self.fuzzy.basis(&x_fls);
        let estimate = state.theta * xi;
        // Eq. (35): Fx = −K2 e2 − [e1i/(b_i² − e1i²)] − Φ − l e2.
        let mut barrier = Vector3::zeros();
        for ((slot, e), bi) in barrier.iter_mut().zip(tr.e1.iter()).zip(g.b.iter()) {
            *slot = -*e / (*bi * *bi - *e * *e);
        }
        let damping = -(g.k2.add_scalar(g.l)).component_mul(&tr.e2);
        let fx = damping + barrier - estimate;
        let tau = tr.jacobian.tr_mul(&fx);
        // Eq. (37), advanced exactly over one period (see the module docs).
        let mut theta = state.theta * self.decay + tr.e2 * xi.transpose() * self.gain;
        // Entries below 1e-15 (at most 1e-15 N each in Φ) are set to 0: left alone, the decay
        // drives them, and their products with ξ, into f32's subnormal range, where every
        // multiply costs ~100× on common CPUs (measured: the f32 step took twice the f64 one).
        // A finite output with an overflowed θ would fault every later step: it is refused now
        // (tested in the same pass).
        let tiny: T = c(1e-15);
        let mut finite = true;
        for v in theta.as_mut_slice() {
            if v.abs() < tiny {
                *v = T::zero()
            }
            finite &= v.is_finite();
        }
        if !finite {
            return Err(Fault::NonFinite {
                input: "adaptive weights θ (overflow)",
            });
        }
        let out = finish(ControlOutput {
            tau,
            fx,
            x: tr.x,
            xdot: tr.xdot,
            e1: tr.e1,
            e2: tr.e2,
            alpha: tr.alpha,
            alpha_dot: tr.alpha_dot,
            barrier,
            estimate,
            damping,
            switching: Vector3::zeros(),
        })?;
        state.theta = theta;
        state.last_tau = out.tau;
        Ok(out)
    }
}

/// e^{−2ah} and γ (1 − e^{−2ah})/(2a) for the exact step of eq. (37), refused when they
/// are not usable numbers (2a overflows, or the gain overflows or underflows to 0).
fn zoh_constants<T: Real>(gamma: T, a: T, h: T) -> Result<(T, T), ParamError> {
    let two_a = a + a;
    if !two_a.is_finite() {
        return Err(ParamError::new(
            "a",
            to_f64(a),
            Limit::AtMost(f64::MAX / 2.0),
        ));
    }
    let x = two_a * h;
    let decay = (-x).exp();
    // the same association as γ · ((1 − e^{−2ah}) / 2a), so that results are unchanged; for
    // 2ah below 1e-8 (where it may underflow) the series γ h (1 − ah) of the same quantity
    let gain = if x > c(1e-8) {
        gamma * (-(-x).exp_m1() / two_a)
    } else {
        gamma * h * (T::one() - a * h)
    };
    if gain.is_finite() && gain > T::zero() {
        Ok((decay, gain))
    } else {
        Err(ParamError::new("gamma", to_f64(gamma), Limit::POSITIVE).because(
            "the gain of one period, gamma (1 - exp(-2 a h)) / (2 a), must be a finite number > 0",
        ))
    }
}

impl<T: Real> BlfConfig<T, 7> {
    /// The paper's controller (Section 5) on `model` at 1 kHz.
    pub fn paper(model: Model<T>) -> Result<Self, ParamError> {
        Self::try_new(model, BlfGains::paper(), FuzzyBasis::paper(), Period::PAPER)
    }
}

/// V1 = ½ Σ ln(b_i²/(b_i² − e1i²)) (eq. 23, corrected by MODEL.md E9), computed as
/// −½ Σ ln(1 − e1i²/b_i²) for accuracy near zero. `None` at or past the barrier.
pub fn barrier_lyapunov<T: Real>(e1: &Vector3<T>, b: &Vector3<T>) -> Option<T> {
    let mut v = T::zero();
    for (e, bi) in e1.iter().zip(b.iter()) {
        let u = (*e / *bi) * (*e / *bi);
        if !u.is_finite() || u >= T::one() {
            return None;
        }
        v -= (-u).ln_1p();
    }
    Some(v * c(0.5))
}

/// The first axis with |e1i| ≥ b_i (or non-comparable), as a fault.
pub fn barrier_check<T: Real>(e1: &Vector3<T>, b: &Vector3<T>) -> Result<(), Fault> {
    for ((e, bi), axis) in e1.iter().zip(b.iter()).zip(Axis::ALL) {
        if !e.is_finite() || e.abs() >= *bi {
            return Err(Fault::BarrierReached {
                axis,
                error: to_f32(*e),
                bound: to_f32(*bi),
            });
        }
    }
    Ok(())
}

impl<T: Real, const R: usize> Controller<T> for BlfConfig<T, R> {
    type State = BlfState<T, R>;

    fn period(&self) -> Period {
        self.period
    }

    fn init_state(&self) -> BlfState<T, R> {
        BlfConfig::init_state(self)
    }

    fn step(
        &self,
        state: &mut BlfState<T, R>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        BlfConfig::step(self, state, input)
    }
}

#[cfg(test)]
mod tests;
