//! A fixed-step classical Runge-Kutta integrator (RK4) for a [`Dynamics`] system.

use nalgebra::SVector;

/// A system ẏ = f(t, y, u) with N states and an input `U` held over the step.
pub trait Dynamics<const N: usize> {
    /// The input held constant over a step (the zero-order-hold torque).
    type Input;
    /// The equations of motion.
    fn eom(&self, t: f64, y: &SVector<f64, N>, u: &Self::Input) -> SVector<f64, N>;
}

/// The classical fourth-order Runge-Kutta method with a fixed step, configured once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rk4 {
    h: f64,
}

impl Rk4 {
    /// Butcher nodes c of the classical RK4 tableau.
    pub const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
    /// Butcher weights b.
    pub const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];

    /// A stepper with step `h` seconds; `None` unless `h` is finite and > 0.
    pub fn new(h: f64) -> Option<Self> {
        (h.is_finite() && h > 0.0).then_some(Self { h })
    }

    /// The step, s.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The times at which a step from t evaluates the system: t, t + h/2 (the two middle
    /// stages) and t + h, computed as [`Rk4::step_from`] computes them.
    #[inline]
    pub fn stage_times(&self, t: f64) -> [f64; 3] {
        [t, t + Self::C[1] * self.h, t + self.h]
    }

    /// One step from (t, y) with input u held.
    pub fn step<const N: usize, D: Dynamics<N>>(
        &self,
        sys: &D,
        t: f64,
        y: &SVector<f64, N>,
        u: &D::Input,
    ) -> SVector<f64, N> {
        self.step_from(sys, t, y, u, &sys.eom(t, y, u))
    }

    /// [`Rk4::step`] with its first stage k1 = f(t, y, u) already evaluated by the caller
    /// (the same numbers, one evaluation fewer).
    pub fn step_from<const N: usize, D: Dynamics<N>>(
        &self,
        sys: &D,
        t: f64,
        y: &SVector<f64, N>,
        u: &D::Input,
        k1: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let h = self.h;
        let k1 = *k1;
        let [_, mid, end] = self.stage_times(t);
        let k2 = sys.eom(mid, &(y + k1 * (0.5 * h)), u);
        let k3 = sys.eom(mid, &(y + k2 * (0.5 * h)), u);
        let k4 = sys.eom(end, &(y + k3 * h), u);
        y + (k1 * Self::B[0] + k2 * Self::B[1] + k3 * Self::B[2] + k4 * Self::B[3]) * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// ẏ = [y1, −y0]: a harmonic oscillator with exact solution [sin t, cos t].
    struct Osc;
    impl Dynamics<2> for Osc {
        type Input = ();
        fn eom(&self, _t: f64, y: &SVector<f64, 2>, _u: &()) -> SVector<f64, 2> {
            Vector2::new(y[1], -y[0])
        }
    }

    #[test]
    fn fourth_order_on_oscillator() {
        let err = |h: f64| {
            let rk = Rk4::new(h).unwrap();
            let n = (2.0 / h).round() as usize;
            let mut y = Vector2::new(0.0, 1.0);
            for i in 0..n {
                y = rk.step(&Osc, i as f64 * h, &y, &());
            }
            (y - Vector2::new(2f64.sin(), 2f64.cos())).norm()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.5, "error ratio {ratio}");
        assert!(Rk4::new(0.0).is_none() && Rk4::new(f64::NAN).is_none());
    }
}
