//! Metrics of a run: per-axis error range and RMS, barrier usage, torque maxima and total
//! variation (the chattering of the paper's Fig. 6), and how well Φ tracked f (Fig. 7).

use nalgebra::Vector3;

use skinbot_core::AdhesionLimit;

use crate::sample::Sample;

/// Accumulated metrics; feed it every control sample with [`Metrics::record`].
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// The barrier half-widths b the usage is measured against, m.
    pub bounds: Vector3<f64>,
    /// Control samples recorded.
    pub samples: u64,
    /// min e1 per axis, m.
    pub error_min: Vector3<f64>,
    /// max e1 per axis, m.
    pub error_max: Vector3<f64>,
    sum_sq: Vector3<f64>,
    /// max |e1i| / b_i over the run (over all axes).
    pub barrier_usage_max: f64,
    /// Samples with |e1i| ≥ b_i on some axis.
    pub barrier_violations: u64,
    /// max |τ| per joint, N·m.
    pub torque_max_abs: Vector3<f64>,
    /// Σ |τ_{k+1} − τ_k| per joint, N·m.
    pub torque_total_variation: Vector3<f64>,
    last_tau: Option<Vector3<f64>>,
    approx_sq: Vector3<f64>,
    /// The smallest adhesion margin, its limit and its time (s); none before any sample.
    pub adhesion_min: Option<(f64, AdhesionLimit, f64)>,
    /// Smallest and largest contact normal force N, N.
    pub normal_force_range: (f64, f64),
    /// Σ |N_{k+1} − N_k| over the control samples, N: the paper's "violent change".
    pub normal_force_total_variation: f64,
    last_normal: Option<f64>,
}

impl Metrics {
    /// Empty metrics against bounds b.
    pub fn new(bounds: Vector3<f64>) -> Self {
        Self {
            bounds,
            samples: 0,
            error_min: Vector3::repeat(f64::INFINITY),
            error_max: Vector3::repeat(f64::NEG_INFINITY),
            sum_sq: Vector3::zeros(),
            barrier_usage_max: 0.0,
            barrier_violations: 0,
            torque_max_abs: Vector3::zeros(),
            torque_total_variation: Vector3::zeros(),
            last_tau: None,
            approx_sq: Vector3::zeros(),
            adhesion_min: None,
            normal_force_range: (f64::INFINITY, f64::NEG_INFINITY),
            normal_force_total_variation: 0.0,
            last_normal: None,
        }
    }

    /// Adds one control sample.
    pub fn record(&mut self, s: &Sample<'_>) {
        let e = s.out.e1;
        self.samples += 1;
        self.error_min = self.error_min.inf(&e);
        self.error_max = self.error_max.sup(&e);
        self.sum_sq += e.component_mul(&e);
        let usage = e.abs().component_div(&self.bounds);
        let u = usage.max();
        self.barrier_usage_max = self.barrier_usage_max.max(u);
        if u >= 1.0 {
            self.barrier_violations += 1;
        }
        let tau = s.out.tau;
        self.torque_max_abs = self.torque_max_abs.sup(&tau.abs());
        if let Some(prev) = self.last_tau {
            self.torque_total_variation += (tau - prev).abs();
        }
        self.last_tau = Some(tau);
        let d = s.f_true - s.out.estimate;
        self.approx_sq += d.component_mul(&d);
        let a = &s.adhesion;
        if self.adhesion_min.is_none_or(|(m, _, _)| a.margin < m) {
            self.adhesion_min = Some((a.margin, a.limit, s.t));
        }
        let n = a.normal_force;
        self.normal_force_range = (
            self.normal_force_range.0.min(n),
            self.normal_force_range.1.max(n),
        );
        if let Some(prev) = self.last_normal {
            self.normal_force_total_variation += (n - prev).abs();
        }
        self.last_normal = Some(n);
    }

    /// RMS of e1 per axis, m (zeros before any sample).
    pub fn error_rms(&self) -> Vector3<f64> {
        if self.samples == 0 {
            return Vector3::zeros();
        }
        (self.sum_sq / self.samples as f64).map(f64::sqrt)
    }

    /// RMS of f − Φ per axis, N: how far the fuzzy estimate is from the true unknown
    /// dynamics (for SMC, Φ = 0 and this is the RMS of f).
    pub fn approximation_rms(&self) -> Vector3<f64> {
        if self.samples == 0 {
            return Vector3::zeros();
        }
        (self.approx_sq / self.samples as f64).map(f64::sqrt)
    }
}
