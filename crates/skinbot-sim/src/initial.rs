//! The initial joint state of a run: given explicitly, or as offsets from the reference at
//! t = 0 (the paper's start). Either way it must lie inside the guards and strictly inside
//! the barrier.

use nalgebra::Vector3;
use skinbot_core::blf::barrier_check;
use skinbot_core::validate::{check_each, Limit};
use skinbot_core::{Fault, Model, ParamError, RefSample};

/// Initial joint state, validated against a model, a reference and the barrier.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Initial {
    q: Vector3<f64>,
    qd: Vector3<f64>,
}

/// Why an initial state was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InitialError {
    /// A value that is not allowed at all (not finite).
    Param(ParamError),
    /// The state lies outside the guards or on or past the barrier.
    Outside(Fault),
}

impl From<ParamError> for InitialError {
    fn from(e: ParamError) -> Self {
        InitialError::Param(e)
    }
}

impl Initial {
    /// q(0), rad.
    pub fn q(&self) -> Vector3<f64> {
        self.q
    }

    /// q̇(0), rad/s.
    pub fn qd(&self) -> Vector3<f64> {
        self.qd
    }

    /// The paper's start offsets: x(0) = x_d(0) + [1, −1, 1] mm, ẋ(0) = ẋ_d(0).
    pub const PAPER_POSITION_OFFSET: [f64; 3] = [1e-3, -1e-3, 1e-3];

    /// x(0) = x_d(0) + `dp` (m) by inverse kinematics, ẋ(0) = ẋ_d(0) + `dv` (m/s).
    pub fn at_offset(
        model: &Model<f64>,
        r0: &RefSample<f64>,
        dp: Vector3<f64>,
        dv: Vector3<f64>,
        bounds: &Vector3<f64>,
    ) -> Result<Self, InitialError> {
        check_each("position_offset", dp.iter(), Limit::Finite)?;
        check_each("velocity_offset", dv.iter(), Limit::Finite)?;
        let q = model
            .inverse(&(r0.pos + dp))
            .map_err(InitialError::Outside)?;
        let ji = model.jacobian_inv(&q).map_err(InitialError::Outside)?;
        Self::checked(model, r0, q, ji * (r0.vel + dv), bounds)
    }

    /// An explicit joint state (rad, rad/s).
    pub fn joint(
        model: &Model<f64>,
        r0: &RefSample<f64>,
        q: Vector3<f64>,
        qd: Vector3<f64>,
        bounds: &Vector3<f64>,
    ) -> Result<Self, InitialError> {
        check_each("q", q.iter(), Limit::Finite)?;
        check_each("qd", qd.iter(), Limit::Finite)?;
        Self::checked(model, r0, q, qd, bounds)
    }

    fn checked(
        model: &Model<f64>,
        r0: &RefSample<f64>,
        q: Vector3<f64>,
        qd: Vector3<f64>,
        bounds: &Vector3<f64>,
    ) -> Result<Self, InitialError> {
        model.check_q(&q).map_err(InitialError::Outside)?;
        barrier_check(&(model.forward(&q) - r0.pos), bounds).map_err(InitialError::Outside)?;
        Ok(Self { q, qd })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skinbot_core::{Sinusoid, Time, Trajectory};

    #[test]
    fn starts_are_checked() {
        let m = Model::paper();
        let r0 = Sinusoid::paper().sample(Time::ZERO);
        let b = Vector3::repeat(0.005);
        let dp = Vector3::from(Initial::PAPER_POSITION_OFFSET);
        let ok = Initial::at_offset(&m, &r0, dp, Vector3::zeros(), &b).unwrap();
        assert!((m.forward(&ok.q) - r0.pos - dp).norm() < 1e-12);
        assert!((m.jacobian(&ok.q) * ok.qd - r0.vel).norm() < 1e-12);
        let far = Initial::at_offset(&m, &r0, Vector3::new(0.006, 0.0, 0.0), Vector3::zeros(), &b);
        assert!(
            matches!(
                far,
                Err(InitialError::Outside(Fault::BarrierReached { .. }))
            ),
            "{far:?}"
        );
        let pitch = Initial::joint(&m, &r0, Vector3::new(0.0, 1.0, 1.2), Vector3::zeros(), &b);
        assert!(matches!(
            pitch,
            Err(InitialError::Outside(Fault::PitchOutOfRange { .. }))
        ));
        let nan = Initial::joint(&m, &r0, ok.q, Vector3::new(0.0, f64::NAN, 0.0), &b);
        assert!(
            matches!(nan, Err(InitialError::Param(e)) if e.param == "qd" && e.index == Some(1))
        );
    }
}
