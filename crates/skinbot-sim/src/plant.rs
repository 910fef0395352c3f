//! The plant: the inner frame on an inclined plane with Coulomb friction and a sum-of-sines
//! disturbance (MODEL.md section 4), integrated in joint space:
//!
//! M q̈ = τ − C q̇ − G − Jᵀ (f_dis + F_f)
//!
//! with f_dis and F_f Cartesian forces as eq. (18) writes them (MODEL.md E11).

use nalgebra::{SVector, Vector3};
use skinbot_core::{JointTrig, Model};

pub use crate::environment::{
    Disturbance, Friction, SineTerm, Slope, StageDisturbance, MAX_DISTURBANCE_TERMS,
};

use crate::rk4::Dynamics;

/// The simulated robot: the true model, friction, disturbance and slope.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    model: Model<f64>,
    friction: Friction,
    disturbance: Disturbance,
    slope: Slope,
    /// The model on a constant slope, built once.
    constant: Option<Model<f64>>,
}

impl Plant {
    /// The plant from validated parts (the model's own α is replaced by the slope's at each
    /// instant).
    pub fn new(
        model: Model<f64>,
        friction: Friction,
        disturbance: Disturbance,
        slope: Slope,
    ) -> Self {
        let constant = match slope.knots() {
            [(_, alpha)] => model.with_alpha(*alpha).ok(),
            _ => None,
        };
        Self {
            model,
            friction,
            disturbance,
            slope,
            constant,
        }
    }

    /// The true model (its α is the slope's at t = 0 only through [`Plant::model_at`]).
    pub fn model(&self) -> &Model<f64> {
        &self.model
    }

    /// Coulomb friction.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// External disturbance.
    pub fn disturbance(&self) -> &Disturbance {
        &self.disturbance
    }

    /// Inclination of the plane.
    pub fn slope(&self) -> &Slope {
        &self.slope
    }

    /// The true model at time t (α from the slope).
    pub fn model_at(&self, t: f64) -> Model<f64> {
        if let Some(m) = self.constant {
            return m;
        }
        // `Slope` holds only valid inclinations and interpolates within them.
        self.model
            .with_alpha(self.slope.at(t))
            .unwrap_or(self.model)
    }

    /// q̈ for joint state (q, q̇) under torque τ at time t (the model on a constant slope is
    /// used in place, not copied).
    pub fn acceleration(
        &self,
        t: f64,
        q: &Vector3<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.acceleration_with(t, &JointTrig::of(q), qd, tau, &self.disturbance.force(t))
    }

    #[inline]
    fn acceleration_with(
        &self,
        t: f64,
        j: &JointTrig<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
        f_dis: &Vector3<f64>,
    ) -> Vector3<f64> {
        let ext = f_dis + self.friction.force(qd);
        match &self.constant {
            Some(m) => m.forward_dynamics_at(j, qd, tau, &ext),
            None => self.model_at(t).forward_dynamics_at(j, qd, tau, &ext),
        }
    }

    /// The plant for one integration step: the same equations, with f_dis computed once per
    /// distinct stage time (RK4's two middle stages share t + h/2). Short-lived and local, so
    /// the plant itself stays plain data (`Sync`, compared by its parameters).
    pub fn stepping(&self) -> Stepping<'_> {
        Stepping {
            plant: self,
            stages: None,
            base: None,
            last: std::cell::Cell::new(None),
        }
    }

    /// [`Plant::stepping`] for a period that starts at the joint position of `base`: f_dis at
    /// the period's stage times from `stages` (filled by [`StageDisturbance::start`] for this
    /// period; to rounding the f_dis(t) evaluated directly), and evaluated directly at any
    /// other time; the sines and cosines of a stage's q from those of `base`
    /// ([`JointTrig::near`]).
    pub fn stepping_with<'a>(
        &'a self,
        stages: &'a StageDisturbance,
        base: &JointTrig<f64>,
    ) -> Stepping<'a> {
        Stepping {
            plant: self,
            stages: Some(stages),
            base: Some(*base),
            last: std::cell::Cell::new(None),
        }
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
#[inline]
pub fn split(y: &JointState) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(y[0], y[1], y[2]),
        Vector3::new(y[3], y[4], y[5]),
    )
}

/// Joins (q, q̇) into y.
#[inline]
pub fn join(q: &Vector3<f64>, qd: &Vector3<f64>) -> JointState {
    JointState::new(q.x, q.y, q.z, qd.x, qd.y, qd.z)
}

impl Dynamics<6> for Plant {
    type Input = Vector3<f64>;
    fn eom(&self, t: f64, y: &JointState, tau: &Vector3<f64>) -> JointState {
        let (q, qd) = split(y);
        join(&qd, &self.acceleration(t, &q, &qd, tau))
    }
}

/// [`Plant::stepping`]: the plant with the disturbance of the last stage time kept.
pub struct Stepping<'a> {
    plant: &'a Plant,
    stages: Option<&'a StageDisturbance>,
    base: Option<JointTrig<f64>>,
    last: std::cell::Cell<Option<(f64, Vector3<f64>)>>,
}

impl Stepping<'_> {
    /// f_dis(t), computed once per distinct stage time.
    pub fn disturbance_at(&self, t: f64) -> Vector3<f64> {
        if let Some(f) = self.stages.and_then(|s| s.at(t)) {
            return f;
        }
        match self.last.get() {
            Some((t0, f)) if t0.to_bits() == t.to_bits() => f,
            _ => {
                let f = self.plant.disturbance.force(t);
                self.last.set(Some((t, f)));
                f
            }
        }
    }
}

impl Stepping<'_> {
    /// The equations of motion at (t, y) whose q's sines and cosines `j` already holds.
    #[inline]
    pub fn eom_at(
        &self,
        t: f64,
        j: &JointTrig<f64>,
        qd: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> JointState {
        let f_dis = self.disturbance_at(t);
        join(qd, &self.plant.acceleration_with(t, j, qd, tau, &f_dis))
    }
}

impl Dynamics<6> for Stepping<'_> {
    type Input = Vector3<f64>;
    fn eom(&self, t: f64, y: &JointState, tau: &Vector3<f64>) -> JointState {
        let (q, qd) = split(y);
        let j = match &self.base {
            Some(b) => b.near(&q),
            None => JointTrig::of(&q),
        };
        self.eom_at(t, &j, &qd, tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rk4::Rk4;

    fn unforced() -> Plant {
        Plant::new(
            Model::paper(),
            Friction::none(),
            Disturbance::default(),
            Slope::constant(std::f64::consts::FRAC_PI_6).unwrap(),
        )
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
        let scale = e0.abs().max(p.model().params().m1() * 9.81);
        assert!(
            drift < 1e-6 * scale,
            "energy drift {drift} J (scale {scale})"
        );
    }

    /// The plant's RK4 error falls by about 2⁴ when the step halves.
    /// The stepping plant integrates exactly as the plant does, and the plant stays plain
    /// data: equal after use, and shareable across threads.
    #[test]
    fn stepping_is_the_plant() {
        fn sync<T: Sync + Send>(_: &T) {}
        let p = Plant::new(
            Model::paper(),
            Friction::paper(),
            Disturbance::paper(),
            Slope::constant(0.5).unwrap(),
        );
        let q = p.clone();
        sync(&p);
        let rk = Rk4::new(1e-3).unwrap();
        let y0 = join(&Vector3::new(0.3, 1.5, 0.2), &Vector3::new(0.4, 0.0, -0.3));
        let tau = Vector3::new(1.0, -2.0, 0.5);
        let (mut a, mut b) = (y0, y0);
        for i in 0..100 {
            let t = f64::from(i) * 1e-3;
            a = rk.step(&p, t, &a, &tau);
            b = rk.step(&p.stepping(), t, &b, &tau);
        }
        assert_eq!(a, b, "bit for bit");
        assert_eq!(p, q);
    }

    /// The stage table's forces are the disturbance evaluated directly, to rounding, at every
    /// stage time of periods late in a long run (where ω t is large), for 1 and 3 substeps
    /// and for terms that share a pair; a time that is not a stage time is evaluated directly.
    #[test]
    fn stage_disturbance_is_the_disturbance() {
        let extra = SineTerm::try_new(
            Vector3::new(0.4, -0.2, 0.3),
            Vector3::new(7.0, 1.0, 0.3),
            Vector3::new(-1.0, 0.0, 2.5),
        )
        .unwrap();
        let mut terms = Disturbance::paper().terms().to_vec();
        terms.push(extra);
        let d = Disturbance::try_new(terms).unwrap();
        let p = Plant::new(
            Model::paper(),
            Friction::paper(),
            d.clone(),
            Slope::constant(0.5).unwrap(),
        );
        let rk = Rk4::new(1e-3 / 3.0).unwrap();
        for substeps in [1u32, 3] {
            let h = 1e-3 / f64::from(substeps);
            let offsets: Vec<f64> = (0..substeps)
                .flat_map(|i| {
                    let s = f64::from(i) * h;
                    [s, s + 0.5 * h, s + h]
                })
                .collect();
            let mut stages = StageDisturbance::new(&d, &offsets, 1e-3);
            // runs of consecutive periods across the re-evaluations every 64, and jumps
            let ticks = (0u64..300).chain(999_990..1_000_100).chain([17, 7_410_000]);
            for tick in ticks {
                let t0 = tick as f64 * 1e-3;
                let times: Vec<f64> = offsets.iter().map(|o| t0 + o).collect();
                stages.start(&d, tick, &times);
                for t in &times {
                    let (got, want) = (stages.at(*t).unwrap(), d.force(*t));
                    // the turns' rounding (1e-14), and the rounding of the argument ω t + φ of
                    // the direct evaluation: an ulp of ω t, times the amplitude
                    let tol = 1e-14 + 1e-15 * 7.0 * t.abs();
                    assert!((got - want).norm() < tol, "{substeps} {t}: {got} {want}");
                }
                assert!(stages.at(t0 + 0.25 * h).is_none());
                let stepping = p.stepping_with(&stages, &JointTrig::of(&Vector3::zeros()));
                let between = t0 + 0.25 * h;
                assert_eq!(stepping.disturbance_at(between), d.force(between));
            }
        }
        // one RK4 step with the table is the step with the direct evaluation, to rounding
        let y0 = join(&Vector3::new(0.3, 1.5, 0.2), &Vector3::new(0.4, 0.0, -0.3));
        let tau = Vector3::new(1.0, -2.0, 0.5);
        let mut stages = StageDisturbance::new(&d, &[0.0, 0.5 * rk.h(), rk.h()], rk.h());
        let t0 = 12.345;
        stages.start(&d, 0, &rk.stage_times(t0));
        let base = JointTrig::of(&split(&y0).0);
        let a = rk.step(&p.stepping_with(&stages, &base), t0, &y0, &tau);
        let b = rk.step(&p, t0, &y0, &tau);
        assert!((a - b).norm() < 1e-15, "{a} {b}");
    }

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
        let s = Slope::schedule(vec![(0.0, 0.1), (10.0, 0.3), (20.0, 0.2)]).unwrap();
        assert!((s.at(-1.0) - 0.1).abs() < 1e-15);
        assert!((s.at(5.0) - 0.2).abs() < 1e-15);
        assert!((s.at(15.0) - 0.25).abs() < 1e-15);
        assert!((s.at(99.0) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn refused_values_name_themselves() {
        let e = Slope::schedule(vec![(0.0, 0.1), (0.0, 0.3)]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "schedule[1][0] = 0: must be finite and greater than the value before it"
        );
        let e = Slope::schedule(vec![(0.0, 0.1), (1.0, 2.0)]).unwrap_err();
        assert_eq!((e.index, e.component, e.angle), (Some(1), Some(1), true));
        assert!(Slope::schedule(vec![]).is_err() && Slope::constant(-1.6).is_err());
        // knots at the ends of f64 do not overflow the interpolation into NaN
        let s = Slope::schedule(vec![(-1.7e308, -1.5), (1.7e308, 1.5)]).unwrap();
        assert!((s.at(0.0)).abs() < 1e-12 && (s.at(8.5e307) - 0.75).abs() < 1e-12);
        // interpolation between ±90° never leaves the valid range
        let s = Slope::schedule(vec![
            (0.0, -std::f64::consts::FRAC_PI_2),
            (3.0, std::f64::consts::FRAC_PI_2),
        ])
        .unwrap();
        for i in 0..3000 {
            assert!(s.at(f64::from(i) * 1e-3).abs() <= std::f64::consts::FRAC_PI_2);
        }
        let e = Friction::try_new(Vector3::new(0.3, -0.3, 0.3), 0.0).unwrap_err();
        assert_eq!(e.to_string(), "coulomb[1] = -0.3: must be finite and >= 0");
        let e = SineTerm::try_new(
            Vector3::zeros(),
            Vector3::new(1.0, f64::NAN, 1.0),
            Vector3::zeros(),
        )
        .unwrap_err();
        assert_eq!((e.param, e.index), ("omega", Some(1)));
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
        // delayed by t0, it is the same function of t + t0
        let later = Disturbance::paper().delayed(2.5).unwrap();
        for t in [0.0, 0.3, 7.0] {
            let (a, b) = (later.force(t), Disturbance::paper().force(t + 2.5));
            assert!((a - b).norm() < 1e-14, "{t}: {a} {b}");
        }
        let smooth = Friction::try_new(Vector3::repeat(0.3), 0.01).unwrap();
        assert!(
            (smooth.force(&Vector3::new(1.0, 0.005, 0.0))
                - Vector3::new(0.3, 0.3 * 0.5f64.tanh(), 0.0))
            .norm()
                < 1e-12
        );
    }
}
