//! What every controller takes and returns, and the tracking quantities they share.

use nalgebra::{Matrix3, Vector3};

use crate::fault::Fault;
use crate::kinematics::{JointTrig, Trig};
use crate::params::Model;
use crate::reference::RefSample;
use crate::time::Period;
use crate::Real;

/// One sample of controller input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlInput<T> {
    /// Measured joint position q = [θr, θs, θp], rad.
    pub q: Vector3<T>,
    /// Measured joint velocity q̇, rad/s.
    pub qd: Vector3<T>,
    /// Reference x_d, ẋ_d, ẍ_d (m, m/s, m/s²).
    pub reference: RefSample<T>,
}

/// What a controller did in one sample, term by term, so that a simulator or firmware can
/// log it without recomputing anything. (Diagnostics that the law does not need are left to
/// whoever reads them, so that the step does not pay for them: V1 is
/// [`crate::blf::barrier_lyapunov`] of `e1` and the bounds, ‖θ‖ is `state.theta().norm()`.) Forces in N, torques in N·m (N for the slide axis
/// per rad of screw: τs is a torque on the screw).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput<T> {
    /// Joint torques τ = Jᵀ Fx.
    pub tau: Vector3<T>,
    /// Cartesian force Fx.
    pub fx: Vector3<T>,
    /// Position x of point A, m (eq. 8).
    pub x: Vector3<T>,
    /// Velocity ẋ = J q̇, m/s.
    pub xdot: Vector3<T>,
    /// e1 = x − x_d, m (eq. 20).
    pub e1: Vector3<T>,
    /// e2 = ẋ − α, m/s (eq. 21); for sliding mode this is the surface s.
    pub e2: Vector3<T>,
    /// Virtual control α = −K1 e1 + ẋ_d, m/s (eq. 25, E8).
    pub alpha: Vector3<T>,
    /// α̇ = −K1 (ẋ − ẋ_d) + ẍ_d, m/s².
    pub alpha_dot: Vector3<T>,
    /// Barrier term −e1i/(b_i² − e1i²) as applied in Fx, N (eq. 35); zero for sliding mode.
    pub barrier: Vector3<T>,
    /// Fuzzy estimate Φ of the unknown dynamics, N (eq. 33), applied as −Φ; zero for SMC.
    /// (`estimate`, not `phi`: φ is the skin's angle round the fuselage; the log's field keeps
    /// its name, `Controller.phi`.)
    pub estimate: Vector3<T>,
    /// Linear feedback: −(K2 + l) e2 for BLF, −K_s s for sliding mode, N.
    pub damping: Vector3<T>,
    /// Switching term −Γ sat(s/δ), N; zero for BLF.
    pub switching: Vector3<T>,
}

/// What every controller's state offers, whatever else it holds: the torque to hold after a
/// fault.
pub trait ControllerState<T: Real>: Copy {
    /// The torque of the last sample that succeeded (zero before the first), N·m. After a
    /// [`Fault`] a loop holds this for at most a few samples while it brings the robot to a
    /// safe stop.
    fn last_tau(&self) -> Vector3<T>;
}

/// A position controller: validated configuration (`self`, including the sample period)
/// kept apart from mutable state. The controllers also have inherent `init_state` and
/// `step` methods, so code for one controller needs no trait import; this trait is for
/// loops written once over every controller.
pub trait Controller<T: Real> {
    /// The mutable state (adaptive weights, last torque).
    type State: ControllerState<T>;
    /// The sample period the configuration was built for.
    fn period(&self) -> Period;
    /// A fresh state (θ(0) = 0 for the BLF-fuzzy controller).
    fn init_state(&self) -> Self::State;
    /// One sample. On `Err` the state is left as it was and no torque is produced: see
    /// [`Fault`] for what the caller should do, and [`ControllerState::last_tau`] for the
    /// torque to hold.
    fn step(
        &self,
        state: &mut Self::State,
        input: &ControlInput<T>,
    ) -> Result<ControlOutput<T>, Fault>;
}

/// Tracking quantities shared by the controllers (eqs. 20, 21, 25).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tracking<T> {
    pub jacobian: Matrix3<T>,
    pub x: Vector3<T>,
    pub xdot: Vector3<T>,
    pub e1: Vector3<T>,
    pub e2: Vector3<T>,
    pub alpha: Vector3<T>,
    pub alpha_dot: Vector3<T>,
}

fn finite<T: Real>(v: &Vector3<T>) -> bool {
    crate::all_finite(v.as_slice())
}

/// Validates the input and computes x, ẋ, e1, α, α̇, e2 for gain K1 (the guards of the
/// model apply: J must be invertible for τ = Jᵀ Fx to realise Fx).
pub(crate) fn tracking<T: Real>(
    model: &Model<T>,
    k1: &Vector3<T>,
    input: &ControlInput<T>,
    at_q: Option<&JointTrig<T>>,
) -> Result<Tracking<T>, Fault> {
    if !finite(&input.qd) {
        return Err(Fault::NonFinite { input: "qd" });
    }
    let r = &input.reference;
    if !(finite(&r.pos) & finite(&r.vel) & finite(&r.acc)) {
        return Err(Fault::NonFinite { input: "reference" });
    }
    model.check_q(&input.q)?;
    let same = |a: T, b: T| a == b && a.is_sign_negative() == b.is_sign_negative();
    let trig = match at_q {
        Some(j) if j.q().iter().zip(input.q.iter()).all(|(a, b)| same(*a, *b)) => {
            Trig::at(model, j)
        }
        _ => Trig::of(model, &input.q),
    };
    let (x, jacobian) = (trig.forward(), trig.jacobian());
    let xdot = jacobian * input.qd;
    let e1 = x - r.pos;
    let alpha = r.vel - k1.component_mul(&e1);
    let alpha_dot = r.acc - k1.component_mul(&(xdot - r.vel));
    let e2 = xdot - alpha;
    if !(finite(&xdot) & finite(&e1) & finite(&e2) & finite(&alpha_dot)) {
        return Err(Fault::NonFinite {
            input: "state (overflow)",
        });
    }
    Ok(Tracking {
        jacobian,
        x,
        xdot,
        e1,
        e2,
        alpha,
        alpha_dot,
    })
}

/// Final check shared by the controllers: a torque that overflowed is a fault, not output.
pub(crate) fn finish<T: Real>(out: ControlOutput<T>) -> Result<ControlOutput<T>, Fault> {
    if finite(&out.tau) & finite(&out.fx) {
        Ok(out)
    } else {
        Err(Fault::NonFinite {
            input: "output (overflow)",
        })
    }
}
