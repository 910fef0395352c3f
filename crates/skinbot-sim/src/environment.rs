//! What the environment does to the robot: Coulomb friction, the disturbance f_dis(t) and
//! the slope α(t) of the plane (MODEL.md section 4, paper Section 5), each validated with
//! the core's rule book.

use nalgebra::Vector3;
use skinbot_core::params::{check_inclination, check_inclination_for};
use skinbot_core::validate::{check, check_count, check_each, Limit};
use skinbot_core::Gravity;
use skinbot_core::ParamError;

/// Coulomb friction F_f(q̇) = c ⊙ sign(q̇), N (paper: c = 0.3 on each axis), validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    coulomb: Vector3<f64>,
    smoothing_velocity: Option<f64>,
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

    /// Coefficients c ≥ 0 per axis (N) and a smoothing velocity v ≥ 0 (rad/s): 0 gives the
    /// exact sign (sign(0) = 0), v > 0 gives tanh(q̇/v), a smooth sign for integrators that
    /// dislike the discontinuity.
    pub fn try_new(coulomb: Vector3<f64>, smoothing_velocity: f64) -> Result<Self, ParamError> {
        check_each("coulomb", coulomb.iter(), Limit::NON_NEGATIVE)?;
        check(
            "smoothing_velocity",
            smoothing_velocity,
            Limit::NON_NEGATIVE,
        )?;
        Ok(Self {
            coulomb,
            smoothing_velocity: (smoothing_velocity > 0.0).then_some(smoothing_velocity),
        })
    }

    /// Coefficient c per axis, N.
    pub fn coulomb(&self) -> Vector3<f64> {
        self.coulomb
    }

    /// The smoothing velocity, rad/s (0: the exact sign).
    pub fn smoothing_velocity(&self) -> f64 {
        self.smoothing_velocity.unwrap_or(0.0)
    }

    /// F_f(q̇), N.
    pub fn force(&self, qd: &Vector3<f64>) -> Vector3<f64> {
        let sign = match self.smoothing_velocity {
            Some(v) => qd.map(|w| (w / v).tanh()),
            // sign(w): 1, −1, or 0 for 0 (and NaN); branches (well predicted) cost fewer
            // instructions here than a sign from the comparisons' bits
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

/// One term A ⊙ sin(ω ⊙ t + φ) of the disturbance, per axis, validated (all finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineTerm {
    amplitude: Vector3<f64>,
    omega: Vector3<f64>,
    phase: Vector3<f64>,
}

impl SineTerm {
    /// Amplitude A (N), angular frequency ω (rad/s) and phase φ (rad), every one finite.
    pub fn try_new(
        amplitude: Vector3<f64>,
        omega: Vector3<f64>,
        phase: Vector3<f64>,
    ) -> Result<Self, ParamError> {
        check_each("amplitude", amplitude.iter(), Limit::Finite)?;
        check_each("omega", omega.iter(), Limit::Finite)?;
        check_each("phase", phase.iter(), Limit::Finite).map_err(ParamError::in_radians)?;
        Ok(Self {
            amplitude,
            omega,
            phase,
        })
    }

    /// Amplitude, N.
    pub fn amplitude(&self) -> Vector3<f64> {
        self.amplitude
    }

    /// Angular frequency, rad/s.
    pub fn omega(&self) -> Vector3<f64> {
        self.omega
    }

    /// Phase, rad.
    pub fn phase(&self) -> Vector3<f64> {
        self.phase
    }
}

/// f_dis(t) = Σ terms, N.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Disturbance {
    terms: Vec<SineTerm>,
    /// The distinct (ω, φ) pairs of all terms and axes, and for each term and axis the index
    /// of its pair: each distinct sine is evaluated once per time (the paper's first term has
    /// the same ω = 1, φ = 0 on all three axes).
    pairs: Vec<(f64, f64)>,
    index: Vec<[usize; 3]>,
}

/// The disturbance at the stage times of the control periods of a run, without a sine per
/// stage. Each distinct sine of the disturbance is a phasor (sin, cos of ω t0 + φ) at the
/// period's start t0, turned by the angle sum to a stage offset δ (a multiple of the step's
/// half): sin(ω(t0 + δ) + φ) = sin(ω t0 + φ) cos ωδ + cos(ω t0 + φ) sin ωδ, with cos ωδ and
/// sin ωδ tabled once for the run. From one period to the next the phasor is turned by ωT the
/// same way, and evaluated afresh (sin and cos) every [`StageDisturbance::ANCHOR`]
/// periods and whenever a period does not follow the last. The paper's RK4 step at 1 kHz needs
/// the disturbance at t0, t0 + h/2 and t0 + h: 12 sines a period evaluated directly, 4 sines
/// and cosines every 64 periods here. Each turn rounds: after 63 of them a phasor is within
/// 1e-14 of its value (tested), below the rounding of the argument ω t0 + φ itself once t0
/// passes a few seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct StageDisturbance {
    /// The stage offsets δ, s (the first is 0).
    offsets: Vec<f64>,
    /// (sin ωδ, cos ωδ) for offset j and pair k at `j * pairs + k`.
    turns: Vec<(f64, f64)>,
    /// (sin ωT, cos ωT) of each pair for the control period T.
    period_turns: Vec<(f64, f64)>,
    /// The tick of the current period, once started.
    tick: Option<u64>,
    /// The stage times of the current period, as the integrator computes them.
    times: Vec<f64>,
    /// The force at each stage time.
    forces: Vec<Vector3<f64>>,
    /// The pairs' phasors at the period's start.
    phasors: Vec<(f64, f64)>,
    /// Each pair's weight on the axes: the sum of the amplitudes of the terms' axes whose
    /// sine it is (f_dis = Σ_k weight_k sin(ω_k t + φ_k)).
    weights: Vec<Vector3<f64>>,
}

impl StageDisturbance {
    /// Periods between two evaluations of the phasors by sin and cos.
    pub const ANCHOR: u64 = 64;

    /// The table of `d` for stage offsets `offsets` (s, from the period's start; the first
    /// must be 0) and control periods of `period` s.
    pub fn new(d: &Disturbance, offsets: &[f64], period: f64) -> Self {
        let mut turns = Vec::with_capacity(offsets.len() * d.pairs.len());
        for delta in offsets {
            turns.extend(d.pairs.iter().map(|(w, _)| (w * delta).sin_cos()));
        }
        Self {
            offsets: offsets.to_vec(),
            turns,
            period_turns: d
                .pairs
                .iter()
                .map(|(w, _)| (w * period).sin_cos())
                .collect(),
            tick: None,
            times: vec![f64::NAN; offsets.len()],
            forces: vec![Vector3::zeros(); offsets.len()],
            phasors: vec![(0.0, 1.0); d.pairs.len()],
            weights: d.weights(),
        }
    }

    /// The forces of `d` (the disturbance the table was made for) at the stage times `times`
    /// of the period of tick `tick`, which starts at `times[0]`: one time per offset, in order.
    pub fn start(&mut self, d: &Disturbance, tick: u64, times: &[f64]) {
        let follows = self.tick.and_then(|t| t.checked_add(1)) == Some(tick);
        if follows && !tick.is_multiple_of(Self::ANCHOR) {
            for (ph, (sd, cd)) in self.phasors.iter_mut().zip(&self.period_turns) {
                let (s, c) = *ph;
                *ph = (s * cd + c * sd, c * cd - s * sd);
            }
        } else {
            let t0 = times.first().copied().unwrap_or(0.0);
            for (ph, (w, p)) in self.phasors.iter_mut().zip(&d.pairs) {
                *ph = (w * t0 + p).sin_cos();
            }
        }
        self.tick = Some(tick);
        for (time, t) in self
            .times
            .iter_mut()
            .zip(times.iter().chain(core::iter::repeat(&f64::NAN)))
        {
            *time = *t;
        }
        let n = self.phasors.len();
        if n == 0 {
            self.forces.fill(Vector3::zeros());
            return;
        }
        for (j, (slot, turn)) in self
            .forces
            .iter_mut()
            .zip(self.turns.chunks_exact(n))
            .enumerate()
        {
            let mut acc = Vector3::zeros();
            let pairs = self.weights.iter().zip(&self.phasors).zip(turn);
            if j == 0 {
                for ((w, (s, _)), _) in pairs {
                    acc += w * *s;
                }
            } else {
                for ((w, (s, c)), (sd, cd)) in pairs {
                    acc += w * (s * cd + c * sd);
                }
            }
            *slot = acc;
        }
    }

    /// The force at `t` when `t` is one of the current period's stage times (bit for bit).
    #[inline]
    pub fn at(&self, t: f64) -> Option<Vector3<f64>> {
        for (s, f) in self.times.iter().zip(&self.forces) {
            if s.to_bits() == t.to_bits() {
                return Some(*f);
            }
        }
        None
    }

    /// The stage offsets, s.
    pub fn offsets(&self) -> &[f64] {
        &self.offsets
    }
}

/// Most sine terms in a disturbance (each adds up to 3 distinct sines, see
/// [`StageDisturbance`]).
pub const MAX_DISTURBANCE_TERMS: u32 = 32;

impl Disturbance {
    /// The sum of `terms` (none: no disturbance), at most [`MAX_DISTURBANCE_TERMS`].
    pub fn try_new(terms: Vec<SineTerm>) -> Result<Self, ParamError> {
        check_count("terms", terms.len(), 0, MAX_DISTURBANCE_TERMS)?;
        Ok(Self::indexed(terms))
    }

    fn indexed(terms: Vec<SineTerm>) -> Self {
        let mut pairs: Vec<(f64, f64)> = Vec::new();
        let mut index = Vec::with_capacity(terms.len());
        for t in &terms {
            let mut ix = [0; 3];
            for (slot, (w, p)) in ix.iter_mut().zip(t.omega.iter().zip(t.phase.iter())) {
                let key = (w.to_bits(), p.to_bits());
                *slot = match pairs
                    .iter()
                    .position(|(a, b)| (a.to_bits(), b.to_bits()) == key)
                {
                    Some(i) => i,
                    None => {
                        pairs.push((*w, *p));
                        pairs.len() - 1
                    }
                };
            }
            index.push(ix);
        }
        Self {
            terms,
            pairs,
            index,
        }
    }

    /// The paper's f_dis (Section 5, MODEL.md section 4).
    pub fn paper() -> Self {
        use std::f64::consts::PI;
        Self::indexed(vec![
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
        ])
    }

    /// The same disturbance `t0` seconds later: f'(t) = f(t + t0) (each phase φ + ω t0).
    pub fn delayed(&self, t0: f64) -> Result<Self, ParamError> {
        let terms: Result<Vec<SineTerm>, ParamError> = self
            .terms
            .iter()
            .map(|t| SineTerm::try_new(t.amplitude, t.omega, t.phase + t.omega * t0))
            .collect();
        Self::try_new(terms?)
    }

    /// Each distinct sine's weight on the axes (see [`StageDisturbance`]).
    fn weights(&self) -> Vec<Vector3<f64>> {
        let mut w = vec![Vector3::zeros(); self.pairs.len()];
        for (term, ix) in self.terms.iter().zip(&self.index) {
            for (axis, k) in ix.iter().enumerate() {
                if let Some(slot) = w.get_mut(*k) {
                    slot[axis] += term.amplitude[axis];
                }
            }
        }
        w
    }

    /// The sine terms.
    pub fn terms(&self) -> &[SineTerm] {
        &self.terms
    }

    /// f_dis(t), N: each distinct sin(ω t + φ) once.
    pub fn force(&self, t: f64) -> Vector3<f64> {
        // up to 8 distinct sines on the stack (the paper has 4); more are evaluated per use
        let mut sines = [0.0; 8];
        let cached = self.pairs.len() <= sines.len();
        if cached {
            for (s, (w, p)) in sines.iter_mut().zip(&self.pairs) {
                *s = (w * t + p).sin();
            }
        }
        let sine = |i: usize| match (cached, sines.get(i), self.pairs.get(i)) {
            (true, Some(s), _) => *s,
            (_, _, Some((w, p))) => (w * t + p).sin(),
            _ => 0.0,
        };
        let mut acc = Vector3::zeros();
        for (term, ix) in self.terms.iter().zip(&self.index) {
            let sn = Vector3::new(sine(ix[0]), sine(ix[1]), sine(ix[2]));
            acc += term.amplitude.component_mul(&sn);
        }
        acc
    }
}

/// The plane's inclination α(t): piecewise linear through (time s, α rad) knots with
/// strictly increasing times, held constant before the first and after the last; one knot
/// is a constant slope. Validated: every α is a valid inclination (|α| ≤ 90°), and so is
/// every interpolated value.
#[derive(Clone, Debug, PartialEq)]
pub struct Slope {
    knots: Vec<(f64, f64)>,
}

impl Slope {
    /// α constant, rad.
    pub fn constant(alpha: f64) -> Result<Self, ParamError> {
        Ok(Self {
            knots: vec![(0.0, check_inclination(alpha)?)],
        })
    }

    /// α constant on the skin of a fuselage, rad: |α| ≤ 180° (MODEL.md section 12), for a
    /// plant whose model has exact gravity (a model with the paper's potential refuses α
    /// beyond 90° itself, and the plant then keeps the model's own α).
    pub fn on_skin(alpha: f64) -> Result<Self, ParamError> {
        Ok(Self {
            knots: vec![(0.0, check_inclination_for(alpha, Gravity::Exact)?)],
        })
    }

    /// Knots (t s, α rad): at least one, times finite and strictly increasing. Errors name
    /// `schedule[i][0]` (a time) or `schedule[i][1]` (an angle).
    pub fn schedule(knots: Vec<(f64, f64)>) -> Result<Self, ParamError> {
        check_count("schedule", knots.len(), 1, u32::MAX)?;
        let mut prev = f64::NEG_INFINITY;
        for (i, &(t, a)) in knots.iter().enumerate() {
            check("schedule", t, Limit::Finite).map_err(|e| e.at2(i, 0))?;
            if t <= prev {
                return Err(ParamError::new("schedule", t, Limit::Increasing).at2(i, 0));
            }
            check_inclination(a).map_err(|e| {
                let mut e = ParamError::new("schedule", e.value, e.limit).at2(i, 1);
                e.angle = true;
                e
            })?;
            prev = t;
        }
        Ok(Self { knots })
    }

    /// The knots (t s, α rad).
    pub fn knots(&self) -> &[(f64, f64)] {
        &self.knots
    }

    /// α(t), rad; between two knots it stays within their range, so it is always a valid
    /// inclination.
    pub fn at(&self, t: f64) -> f64 {
        let Some(&(t0, a0)) = self.knots.first() else {
            return 0.0;
        };
        if t <= t0 {
            return a0;
        }
        for w in self.knots.windows(2) {
            let ((ta, aa), (tb, ab)) = (w[0], w[1]);
            if t < tb {
                // halves first: (tb − ta) of two finite times can overflow to ∞ (and ∞/∞ is NaN)
                let u = (t * 0.5 - ta * 0.5) / (tb * 0.5 - ta * 0.5);
                let a = aa + (ab - aa) * u;
                return if a.is_finite() {
                    a.clamp(aa.min(ab), aa.max(ab))
                } else {
                    aa
                };
            }
        }
        self.knots.last().map_or(a0, |k| k.1)
    }
}
