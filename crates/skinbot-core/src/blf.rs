//! The BLF backstepping controller with adaptive fuzzy approximation (paper eqs. 20-37,
//! MODEL.md section 5).
//!
//! Discretisation: the controller runs at a fixed sample period h with the measured state
//! held over the period. The adaptive law θ̇_i = γ ξ e2_i − 2a θ_i (eq. 37) is linear in θ
//! with ξ e2 held constant over the period, so it is advanced by its exact solution:
//! θ ← e^{−2ah} θ + γ (1 − e^{−2ah})/(2a) e2 ξᵀ (and θ ← θ + γ h e2 ξᵀ when a = 0). This is
//! stable for every h, unlike explicit Euler when 2ah > 2. Φ in the output of a sample uses
//! θ from before that sample's update. Entries of θ below 1e-15 in magnitude are set to 0
//! (and ξ drops weights below e^-40), so that f32 does not compute with subnormal numbers.
//!
//! At the barrier (|e1i| ≥ b_i) the barrier term is undefined: `step` returns
//! [`Fault::BarrierReached`], leaves θ untouched and produces no torque. The last finite
//! torque stays available as [`BlfState::last_tau`], so the caller can hold it for a few
//! samples while it brings the robot to a safe stop (skinbot-sim stops the run there).

use nalgebra::{SMatrix, Vector3};

use crate::controller::{finish, tracking, ControlInput, ControlOutput, Controller};
use crate::fault::{Axis, Fault, ParamError};
use crate::fuzzy::FuzzyBasis;
use crate::params::{all_above, non_negative, Model};
use crate::{c, to_f32, Real};

/// Validated configuration of the BLF-fuzzy controller with `R` fuzzy rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfConfig<T, const R: usize = 7> {
    model: Model<T>,
    k1: Vector3<T>,
    k2: Vector3<T>,
    b: Vector3<T>,
    l: T,
    gamma: T,
    a: T,
    fuzzy: FuzzyBasis<T, R>,
}

/// Gains of the BLF-fuzzy controller, before validation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfGains<T> {
    /// k_i of K1 = diag(k_i), 1/s (eq. 25), > 0.
    pub k1: Vector3<T>,
    /// Diagonal of K2, N·s/m (eq. 35), > 0.5 so that λmin(K2 − I/2) > 0 (after eq. 46).
    pub k2: Vector3<T>,
    /// Barrier half-widths b_i, m (eq. 23), > 0.
    pub b: Vector3<T>,
    /// Extra damping l, N·s/m (eq. 35), ≥ 0.
    pub l: T,
    /// Adaptation gain γ (eq. 37), ≥ 0.
    pub gamma: T,
    /// Leakage a, 1/s (eq. 37, σ-modification), ≥ 0.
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
}

/// Mutable state: the adaptive weights θ ∈ R^{3×R} and the last good torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlfState<T, const R: usize = 7> {
    /// θ, row i approximating axis i (eq. 33).
    pub theta: SMatrix<T, 3, R>,
    /// The torque of the last sample that succeeded (zero before the first).
    pub last_tau: Vector3<T>,
}

impl<T: Real, const R: usize> BlfConfig<T, R> {
    /// Validated construction.
    pub fn try_new(
        model: Model<T>,
        gains: BlfGains<T>,
        fuzzy: FuzzyBasis<T, R>,
    ) -> Result<Self, ParamError> {
        all_above("k1", &gains.k1, T::zero(), "finite and > 0")?;
        all_above(
            "k2",
            &gains.k2,
            c(0.5),
            "finite and > 0.5 (lambda_min(K2 - I/2) > 0)",
        )?;
        all_above("b", &gains.b, T::zero(), "finite and > 0")?;
        non_negative("l", gains.l)?;
        non_negative("gamma", gains.gamma)?;
        non_negative("a", gains.a)?;
        Ok(Self {
            model,
            k1: gains.k1,
            k2: gains.k2,
            b: gains.b,
            l: gains.l,
            gamma: gains.gamma,
            a: gains.a,
            fuzzy,
        })
    }

    /// The barrier half-widths b, m.
    pub fn bounds(&self) -> Vector3<T> {
        self.b
    }

    /// The model the controller uses for its kinematics.
    pub fn model(&self) -> &Model<T> {
        &self.model
    }

    /// The rule base.
    pub fn fuzzy(&self) -> &FuzzyBasis<T, R> {
        &self.fuzzy
    }
}

impl<T: Real> BlfConfig<T, 7> {
    /// The paper's controller (Section 5) on `model`.
    pub fn paper(model: Model<T>) -> Result<Self, ParamError> {
        Self::try_new(model, BlfGains::paper(), FuzzyBasis::paper())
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

    fn init_state(&self) -> BlfState<T, R> {
        BlfState {
            theta: SMatrix::zeros(),
            last_tau: Vector3::zeros(),
        }
    }

    fn step(
        &self,
        state: &mut BlfState<T, R>,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault> {
        let tr = tracking(&self.model, &self.k1, input)?;
        barrier_check(&tr.e1, &self.b)?;
        // Fuzzy input x_fls = [x, ẋ, α, α̇] ∈ R¹² (eq. 33).
        let mut x_fls = [T::zero(); 12];
        for (slot, v) in x_fls.iter_mut().zip(
            tr.x.iter()
                .chain(tr.xdot.iter())
                .chain(tr.alpha.iter())
                .chain(tr.alpha_dot.iter()),
        ) {
            *slot = *v;
        }
        let xi = self.fuzzy.basis(&x_fls);
        let phi = state.theta * xi;
        // Eq. (35): Fx = −K2 e2 − [e1i/(b_i² − e1i²)] − Φ − l e2.
        let mut barrier = Vector3::zeros();
        for ((slot, e), bi) in barrier.iter_mut().zip(tr.e1.iter()).zip(self.b.iter()) {
            *slot = -*e / (*bi * *bi - *e * *e);
        }
        let damping = -(self.k2.add_scalar(self.l)).component_mul(&tr.e2);
        let fx = damping + barrier - phi;
        let tau = tr.jacobian.tr_mul(&fx);
        let v1 = barrier_lyapunov(&tr.e1, &self.b).unwrap_or(T::zero());
        // Eq. (37), advanced exactly over one period (see the module docs).
        let h = input.dt;
        let two_a = self.a + self.a;
        let (decay, gain) = if two_a > T::zero() {
            let x = two_a * h;
            ((-x).exp(), -(-x).exp_m1() / two_a)
        } else {
            (T::one(), h)
        };
        let mut theta = state.theta * decay + tr.e2 * xi.transpose() * (self.gamma * gain);
        // Entries below 1e-15 (at most 1e-15 N each in Φ) are set to 0: left alone, the decay
        // drives them, and their products with ξ, into f32's subnormal range, where every
        // multiply costs ~100× on common CPUs (measured: the f32 step took twice the f64 one).
        let tiny: T = c(1e-15);
        theta.apply(|v| {
            if v.abs() < tiny {
                *v = T::zero()
            }
        });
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
            phi,
            damping,
            switching: Vector3::zeros(),
            v1,
            theta_norm: theta.norm(),
        })?;
        state.theta = theta;
        state.last_tau = out.tau;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{RefSample, Sinusoid, Trajectory};
    use crate::testutil::*;

    fn input_at<T: Real>(model: &Model<T>, offset: Vector3<T>) -> ControlInput<T> {
        let reference = Sinusoid::<T>::paper().sample(T::zero());
        let q = model.inverse(&(reference.pos + offset)).unwrap();
        let qd = model.jacobian_inv(&q).unwrap() * reference.vel;
        ControlInput {
            q,
            qd,
            reference,
            dt: c(1e-3),
        }
    }

    /// The barrier term opposes the error and grows without bound towards ±b; at the bound
    /// the step is a fault and the state is untouched.
    fn barrier_term_sign_and_growth<T: Real>(tol: f64) {
        let model = Model::<T>::paper();
        let ctl = BlfConfig::paper(model).unwrap();
        let b = 0.005;
        let mut prev = T::zero();
        for frac in [0.1, 0.5, 0.9, 0.99, 0.999] {
            let e = frac * b;
            let mut st = ctl.init_state();
            let out = ctl
                .step(
                    &mut st,
                    &input_at(&model, Vector3::new(c(e), T::zero(), T::zero())),
                )
                .unwrap();
            // sign: opposes e1; magnitude: e/(b² − e²) (the formula of eq. 35)
            assert!(out.barrier.x < T::zero(), "barrier term must oppose e1 > 0");
            // against the formula at the measured error (FK rounding moves e1 a little in f32)
            let em = to_f64(out.e1.x);
            assert_close64(em, e, 1e-6, "e1 as requested");
            let expected = -em / (b * b - em * em);
            assert_close(out.barrier.x, c(expected), tol * 10.0, "barrier term value");
            assert!(
                out.barrier.x.abs() > prev,
                "barrier term grows towards the bound"
            );
            prev = out.barrier.x.abs();
            // V1 matches eq. (23) on the one non-zero axis
            let v1 = 0.5 * (b * b / (b * b - em * em)).ln();
            assert_close(out.v1, c(v1), tol * 10.0, "V1");
            // negative side mirrors
            let out = ctl
                .step(
                    &mut st,
                    &input_at(&model, Vector3::new(c(-e), T::zero(), T::zero())),
                )
                .unwrap();
            assert!(out.barrier.x > T::zero());
        }
        assert!(
            prev > c(5e4),
            "the term must become very large near the bound: {prev:?}"
        );
        let mut st = ctl.init_state();
        st.theta[(1, 3)] = c(0.25);
        let before = st;
        for off in [
            Vector3::new(T::zero(), c(0.0052), T::zero()),
            Vector3::new(T::zero(), T::zero(), c(-0.006)),
        ] {
            let err = ctl.step(&mut st, &input_at(&model, off)).unwrap_err();
            assert!(matches!(err, Fault::BarrierReached { .. }), "{err:?}");
            assert_eq!(st, before, "a faulted step leaves the state untouched");
        }
    }

    /// With e2 held at 0, the leakage −2aθ drives θ to 0 like e^{−2at}.
    fn leakage_drives_theta_to_zero<T: Real>(tol: f64) {
        let model = Model::<T>::paper();
        let ctl = BlfConfig::paper(model).unwrap();
        let mut st = ctl.init_state();
        st.theta = SMatrix::repeat(T::one());
        let n0 = st.theta.norm();
        // e1 = 0 and ẋ = ẋ_d give α = ẋ_d, so e2 = ẋ − α = 0.
        let inp = input_at(&model, Vector3::zeros());
        let steps = 2000; // 2 s at 1 kHz
        for _ in 0..steps {
            let out = ctl.step(&mut st, &inp).unwrap();
            assert!(out.e2.norm() < c(1e-3));
        }
        let expected = n0 * c::<T>((-6.0f64).exp()); // e^{−2a·t}, 2a = 3 /s, t = 2 s
        assert_close(
            st.theta.norm(),
            expected,
            tol * 10.0,
            "θ decays as e^{-2at}",
        );
        for _ in 0..20000 {
            ctl.step(&mut st, &inp).unwrap();
        }
        assert!(st.theta.norm() < n0 * c::<T>(1e-4), "θ → 0");
    }

    /// The adaptive law moves Φ in the direction that reduces e2ᵀ(f − Φ) growth: with
    /// e2 > 0 on one axis, Φ on that axis grows (θ̇ = γ ξ e2).
    fn adaptation_direction<T: Real>() {
        let model = Model::<T>::paper();
        let ctl = BlfConfig::paper(model).unwrap();
        let mut st = ctl.init_state();
        let mut inp = input_at(&model, Vector3::zeros());
        // add velocity along +x: e2.x > 0
        let j_inv = model.jacobian_inv(&inp.q).unwrap();
        inp.qd += j_inv * Vector3::new(c(0.01), T::zero(), T::zero());
        let first = ctl.step(&mut st, &inp).unwrap();
        assert!(first.e2.x > T::zero());
        let second = ctl.step(&mut st, &inp).unwrap();
        assert!(second.phi.x > first.phi.x);
        assert_eq!(first.phi, Vector3::zeros(), "θ(0) = 0 gives Φ = 0");
    }

    /// The control law is eq. (35) term by term, and τ = Jᵀ Fx.
    fn law_is_eq35<T: Real>(tol: f64) {
        let model = Model::<T>::paper();
        let ctl = BlfConfig::paper(model).unwrap();
        let mut st = ctl.init_state();
        st.theta = SMatrix::from_fn(|i, j| c((i as f64 - 1.0) * 0.3 + j as f64 * 0.1));
        let inp = input_at(&model, Vector3::new(c(0.001), c(-0.002), c(0.0015)));
        let out = ctl.step(&mut st, &inp).unwrap();
        let fx = out.damping + out.barrier - out.phi;
        for i in 0..3 {
            assert_close(out.fx[i], fx[i], tol, "Fx = damping + barrier − Φ");
            assert_close(out.damping[i], -out.e2[i] * c(104.0), tol, "−(K2 + l) e2");
            assert_close(out.e2[i], out.xdot[i] - out.alpha[i], tol, "e2 = ẋ − α");
        }
        let tau = model.jacobian(&inp.q).transpose() * out.fx;
        for i in 0..3 {
            assert_close(out.tau[i], tau[i], tol, "τ = Jᵀ Fx");
        }
    }

    #[test]
    fn refuses_bad_gains() {
        let m = Model::<f64>::paper();
        let f = FuzzyBasis::paper();
        let mut g = BlfGains::paper();
        g.b.y = 0.0;
        assert_eq!(BlfConfig::try_new(m, g, f).unwrap_err().field, "b");
        let mut g = BlfGains::paper();
        g.k2.z = 0.4;
        assert_eq!(BlfConfig::try_new(m, g, f).unwrap_err().field, "k2");
        let mut g = BlfGains::paper();
        g.gamma = f64::NAN;
        assert_eq!(BlfConfig::try_new(m, g, f).unwrap_err().field, "gamma");
        let mut g = BlfGains::paper();
        g.k1.x = -1.0;
        assert_eq!(BlfConfig::try_new(m, g, f).unwrap_err().field, "k1");
    }

    #[test]
    fn bad_inputs_are_faults() {
        let m = Model::<f64>::paper();
        let ctl = BlfConfig::paper(m).unwrap();
        let good = input_at(&m, Vector3::zeros());
        let mut st = ctl.init_state();
        let mut i = good;
        i.dt = 0.0;
        assert_eq!(ctl.step(&mut st, &i), Err(Fault::InvalidPeriod));
        let mut i = good;
        i.qd.y = f64::NAN;
        assert_eq!(ctl.step(&mut st, &i), Err(Fault::NonFinite { input: "qd" }));
        let mut i = good;
        i.reference = RefSample {
            acc: Vector3::repeat(f64::INFINITY),
            ..i.reference
        };
        assert_eq!(
            ctl.step(&mut st, &i),
            Err(Fault::NonFinite { input: "reference" })
        );
        let mut i = good;
        i.q.z = 1.2;
        assert!(matches!(
            ctl.step(&mut st, &i),
            Err(Fault::PitchOutOfRange { .. })
        ));
    }

    gen_tests!(barrier_term_sign_and_growth, 1e-4, 1e-9);
    gen_tests!(leakage_drives_theta_to_zero, 1e-3, 1e-9);
    gen_tests!(adaptation_direction);
    gen_tests!(law_is_eq35, 1e-4, 1e-9);
}
