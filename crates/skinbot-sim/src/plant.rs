//! The plant: the inner frame on an inclined plane with Coulomb friction and a sum-of-sines
//! disturbance (MODEL.md section 4), integrated in joint space:
//!
//! M q̈ = τ − C q̇ − G − Jᵀ (f_dis + F_f)
//!
//! with f_dis and F_f Cartesian forces as eq. (18) writes them (MODEL.md E11).

use nalgebra::{SVector, Vector3};
use skinbot_core::{Model, RobotParams};

use crate::rk4::Dynamics;

/// Coulomb friction F_f(q̇) = c ⊙ sign(q̇), N (paper: c = 0.3 on each axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Coefficient c per axis, N (≥ 0).
    pub coulomb: Vector3<f64>,
    /// `None`: the exact sign (sign(0) = 0). `Some(v)`: tanh(q̇/v), a smooth sign with
    /// velocity scale v rad/s, for integrators that dislike the discontinuity.
    pub smoothing_velocity: Option<f64>,
}

impl Friction {
    /// No friction.
    pub fn none() -> Self {
        Self {
            coulomb: Vector3::zeros(),
            smoothing_velocity: None,
        }
    }

    /// The paper's F_f = 0.3 sign(q̇) N.
    pub fn paper() -> Self {
        Self {
            coulomb: Vector3::repeat(0.3),
            smoothing_velocity: None,
        }
    }

    /// F_f(q̇), N.
    pub fn force(&self, qd: &Vector3<f64>) -> Vector3<f64> {
        let sign = match self.smoothing_velocity {
            Some(v) => qd.map(|w| (w / v).tanh()),
            None => qd.map(|w| {
                if w > 0.0 {
                    1.0
                } else if w < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }),
        };
        self.coulomb.component_mul(&sign)
    }
}

/// One term A ⊙ sin(ω ⊙ t + φ) of the disturbance, per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineTerm {
    /// Amplitude, N.
    pub amplitude: Vector3<f64>,
    /// Angular frequency, rad/s.
    pub omega: Vector3<f64>,
    /// Phase, rad.
    pub phase: Vector3<f64>,
}

/// f_dis(t) = Σ terms, N.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Disturbance {
    /// The sine terms.
    pub terms: Vec<SineTerm>,
}

impl Disturbance {
    /// The paper's f_dis (Section 5, MODEL.md section 4).
    pub fn paper() -> Self {
        use std::f64::consts::PI;
        Self {
            terms: vec![
                SineTerm {
                    amplitude: Vector3::new(0.15, 0.20, 0.12),
                    omega: Vector3::repeat(1.0),
                    phase: Vector3::zeros(),
                },
                SineTerm {
                    amplitude: Vector3::new(0.12, 0.14, 0.13),
                    omega: Vector3::new(1.15, 1.5, 1.5),
                    phase: Vector3::new(PI / 3.0, PI / 6.0, PI / 4.0),
                },
            ],
        }
    }

    /// f_dis(t), N.
    pub fn force(&self, t: f64) -> Vector3<f64> {
        self.terms.iter().fold(Vector3::zeros(), |acc, s| {
            acc + s
                .amplitude
                .component_mul(&(s.omega * t + s.phase).map(f64::sin))
        })
    }
}

/// The plane's inclination α(t): constant, or piecewise linear through (time s, α rad)
/// knots, held constant before the first and after the last.
#[derive(Clone, Debug, PartialEq)]
pub enum Slope {
    /// α constant, rad.
    Constant(f64),
    /// Knots (t, α) with strictly increasing t, at least one.
    Schedule(Vec<(f64, f64)>),
}

impl Slope {
    /// α(t), rad.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Slope::Constant(a) => *a,
            Slope::Schedule(knots) => {
                let Some(&(t0, a0)) = knots.first() else {
                    return 0.0;
                };
                if t <= t0 {
                    return a0;
                }
                for w in knots.windows(2) {
                    let ((ta, aa), (tb, ab)) = (w[0], w[1]);
                    if t < tb {
                        return aa + (ab - aa) * (t - ta) / (tb - ta);
                    }
                }
                knots.last().map_or(a0, |k| k.1)
            }
        }
    }
}

/// The simulated robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    /// The true model (its `alpha` is replaced by the slope schedule at each instant).
    pub model: Model<f64>,
    /// Coulomb friction.
    pub friction: Friction,
    /// External disturbance.
    pub disturbance: Disturbance,
    /// Inclination of the plane.
    pub slope: Slope,
}

impl Plant {
    /// The true model at time t (α from the schedule).
    pub fn model_at(&self, t: f64) -> Model<f64> {
        Model {
            params: RobotParams {
                alpha: self.slope.at(t),
                ..self.model.params
            },
            guards: self.model.guards,
        }
    }

    /// q̈ for joint state (q, q̇) under torque τ at time t.
    pub fn acceleration(
        &self,
        t: f64,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Vector3<f64> {
        let m = self.model_at(t);
        let ext = self.disturbance.force(t) + self.friction.force(qd);
        let net = tau - m.jacobian(q).tr_mul(&ext);
        m.joint_acceleration(q, qd, &net)
    }

    /// Total mechanical energy Ek + Ep at time t, J (eqs. 3-4 with MODEL.md E1).
    pub fn energy(&self, t: f64, q: &Vector3<f64>, qd: &Vector3<f64>) -> f64 {
        let m = self.model_at(t);
        m.kinetic_energy(q, qd) + m.potential_energy(q)
    }
}

/// Joint state y = [q, q̇] ∈ R⁶.
pub type JointState = SVector<f64, 6>;

/// Splits y into (q, q̇).
pub fn split(y: &JointState) -> (Vector3<f64>, Vector3<f64>) {
    (
        y.fixed_rows::<3>(0).into_owned(),
        y.fixed_rows::<3>(3).into_owned(),
    )
}

/// Joins (q, q̇) into y.
pub fn join(q: &Vector3<f64>, qd: &Vector3<f64>) -> JointState {
    let mut y = JointState::zeros();
    y.fixed_rows_mut::<3>(0).copy_from(q);
    y.fixed_rows_mut::<3>(3).copy_from(qd);
    y
}

impl Dynamics<6> for Plant {
    type Input = Vector3<f64>;
    fn eom(&self, t: f64, y: &JointState, tau: &Vector3<f64>) -> JointState {
        let (q, qd) = split(y);
        join(&qd, &self.acceleration(t, &q, &qd, tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rk4::Rk4;

    fn unforced() -> Plant {
        Plant {
            model: Model::paper(),
            friction: Friction::none(),
            disturbance: Disturbance::default(),
            slope: Slope::Constant(std::f64::consts::FRAC_PI_6),
        }
    }

    fn simulate(p: &Plant, h: f64, t_end: f64, y0: JointState) -> (JointState, f64) {
        let rk = Rk4::new(h).unwrap();
        let n = (t_end / h).round() as u64;
        let mut y = y0;
        let e0 = p.energy(0.0, &split(&y).0, &split(&y).1);
        let mut drift: f64 = 0.0;
        for i in 0..n {
            y = rk.step(p, i as f64 * h, &y, &Vector3::zeros());
            let (q, qd) = split(&y);
            drift = drift.max((p.energy(0.0, &q, &qd) - e0).abs());
        }
        (y, drift)
    }

    /// τ = 0, no friction, no disturbance: Ek + Ep is conserved (checked at every step).
    #[test]
    fn unforced_plant_conserves_energy() {
        let p = unforced();
        let y0 = join(&Vector3::new(0.3, 1.5, 0.2), &Vector3::new(0.4, 0.0, -0.3));
        let (q0, qd0) = split(&y0);
        let e0 = p.energy(0.0, &q0, &qd0);
        let (y, drift) = simulate(&p, 1e-3, 10.0, y0);
        // the motion is not trivial: the state moved a lot ...
        assert!((split(&y).0 - q0).norm() > 0.5, "{y:?}");
        // ... and the energy stayed put to 1e-6 of its size
        let scale = e0.abs().max(p.model.params.m1 * 9.81);
        assert!(
            drift < 1e-6 * scale,
            "energy drift {drift} J (scale {scale})"
        );
    }

    /// The plant's RK4 error falls by about 2⁴ when the step halves.
    #[test]
    fn rk4_is_fourth_order_on_plant() {
        let p = unforced();
        let y0 = join(&Vector3::new(0.3, 1.5, 0.2), &Vector3::new(0.4, 0.0, -0.3));
        let reference = simulate(&p, 1.0 / 1600.0, 2.0, y0).0;
        let e1 = (simulate(&p, 1.0 / 50.0, 2.0, y0).0 - reference).norm();
        let e2 = (simulate(&p, 1.0 / 100.0, 2.0, y0).0 - reference).norm();
        let ratio = e1 / e2;
        assert!(
            (12.0..20.0).contains(&ratio),
            "error ratio {ratio} ({e1} / {e2})"
        );
    }

    #[test]
    fn slope_schedule_interpolates_and_holds() {
        let s = Slope::Schedule(vec![(0.0, 0.1), (10.0, 0.3), (20.0, 0.2)]);
        assert!((s.at(-1.0) - 0.1).abs() < 1e-15);
        assert!((s.at(5.0) - 0.2).abs() < 1e-15);
        assert!((s.at(15.0) - 0.25).abs() < 1e-15);
        assert!((s.at(99.0) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn friction_and_disturbance_match_section_5() {
        let f = Friction::paper().force(&Vector3::new(2.0, -0.1, 0.0));
        assert_eq!(f, Vector3::new(0.3, -0.3, 0.0));
        let d = Disturbance::paper().force(1.0);
        let pi = std::f64::consts::PI;
        let expect = Vector3::new(
            0.15 * 1f64.sin() + 0.12 * (1.15 + pi / 3.0).sin(),
            0.20 * 1f64.sin() + 0.14 * (1.5 + pi / 6.0).sin(),
            0.12 * 1f64.sin() + 0.13 * (1.5 + pi / 4.0).sin(),
        );
        assert!((d - expect).norm() < 1e-15);
        let smooth = Friction {
            smoothing_velocity: Some(0.01),
            ..Friction::paper()
        };
        assert!(
            (smooth.force(&Vector3::new(1.0, 0.005, 0.0))
                - Vector3::new(0.3, 0.3 * 0.5f64.tanh(), 0.0))
            .norm()
                < 1e-12
        );
    }
}
