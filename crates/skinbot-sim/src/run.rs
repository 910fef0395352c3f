//! The closed loop: a controller from `skinbot-core` at a fixed rate with zero-order hold,
//! the plant integrated by RK4 with an integer number of substeps per control period. Time
//! is an integer tick count; every time is `tick × period_ns`, so runs are bit-for-bit
//! reproducible and log times exact.

use nalgebra::Vector3;
use skinbot_core::blf::{BlfConfig, BlfState};
use skinbot_core::reference::{RefSample, Trajectory};
use skinbot_core::smc::SmcConfig;
use skinbot_core::{ControlInput, ControlOutput, Controller, Fault};

use crate::metrics::Metrics;
use crate::plant::{join, split, JointState, Plant};
use crate::rk4::Rk4;
use crate::scenario::{Reference, Scenario};
use crate::NS_PER_S;

/// Which controller a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// The BLF backstepping controller with fuzzy approximation (`blf-fuzzy`).
    BlfFuzzy,
    /// The sliding-mode baseline of MODEL.md section 6 (`smc`).
    Smc,
}

impl ControllerKind {
    /// The name used in scenarios and output (`blf-fuzzy`, `smc`).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::BlfFuzzy => "blf-fuzzy",
            ControllerKind::Smc => "smc",
        }
    }

    /// Both kinds, BLF first.
    pub const ALL: [ControllerKind; 2] = [ControllerKind::BlfFuzzy, ControllerKind::Smc];
}

/// One control sample, as the observers see it.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Control tick k (t = k · period).
    pub tick: u64,
    /// Simulation time, ns (exact).
    pub time_ns: u64,
    /// Simulation time, s.
    pub t: f64,
    /// Joint position, rad.
    pub q: Vector3<f64>,
    /// Joint velocity, rad/s.
    pub qd: Vector3<f64>,
    /// Reference at t.
    pub reference: RefSample<f64>,
    /// What the controller did.
    pub out: &'a ControlOutput<f64>,
    /// The true unknown dynamics f = −Cx α − Gx − Mx α̇ − F_f (MODEL.md section 5), N,
    /// from the plant's true model: what Φ approximates (Fig. 7).
    pub f_true: Vector3<f64>,
    /// Slope α at t, rad.
    pub slope: f64,
    /// Barrier half-widths b, m.
    pub bounds: Vector3<f64>,
}

/// A fault with its time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedFault {
    /// When, ns.
    pub time_ns: u64,
    /// What.
    pub fault: Fault,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The controller used.
    pub controller: ControllerKind,
    /// Control steps executed.
    pub steps: u64,
    /// Whether the run reached its end without a fault.
    pub completed: bool,
    /// Faults with their times (a faulted run stops at its first).
    pub faults: Vec<TimedFault>,
    /// Metrics.
    pub metrics: Metrics,
    /// Final joint state [q, q̇].
    pub final_state: JointState,
}

// One value per run, stepped in the hot loop: no box, so no indirection per sample.
#[allow(clippy::large_enum_variant)]
enum Ctl {
    Blf(BlfConfig<f64, 7>, BlfState<f64, 7>),
    Smc(SmcConfig<f64>, Vector3<f64>),
}

impl Ctl {
    fn step(&mut self, input: &ControlInput<f64>) -> Result<ControlOutput<f64>, Fault> {
        match self {
            Ctl::Blf(c, s) => c.step(s, input),
            Ctl::Smc(c, s) => c.step(s, input),
        }
    }
}

/// A configured run, stepped one control period at a time.
pub struct Simulation {
    plant: Plant,
    reference: Reference,
    ctl: Ctl,
    kind: ControllerKind,
    rk: Rk4,
    substeps: u32,
    period_ns: u64,
    steps: u64,
    bounds: Vector3<f64>,
    tick: u64,
    y: JointState,
}

impl Simulation {
    /// Builds the run of `scenario` with controller `kind` (validated scenarios only).
    pub fn new(scenario: &Scenario, kind: ControllerKind) -> Self {
        let ctl = match kind {
            ControllerKind::BlfFuzzy => {
                let c = scenario.blf;
                let s = c.init_state();
                Ctl::Blf(c, s)
            }
            ControllerKind::Smc => Ctl::Smc(scenario.smc, scenario.smc.init_state()),
        };
        let sim = &scenario.simulation;
        let period_ns = sim.period_ns();
        let h = period_ns as f64 / NS_PER_S as f64 / f64::from(sim.substeps);
        Self {
            plant: scenario.plant.clone(),
            reference: scenario.reference.clone(),
            ctl,
            kind,
            rk: Rk4::new(h).expect("a validated scenario has a finite positive step"),
            substeps: sim.substeps,
            period_ns,
            steps: sim.steps(),
            bounds: scenario.blf.bounds(),
            tick: 0,
            y: join(&scenario.initial.q, &scenario.initial.qd),
        }
    }

    /// The control period, ns.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Total control steps of the run.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Runs to the end (or the first fault), calling `observe` with every control sample.
    pub fn run(mut self, mut observe: impl FnMut(&Sample<'_>)) -> RunResult {
        let mut metrics = Metrics::new(self.bounds);
        let mut faults = Vec::new();
        while self.tick < self.steps {
            match self.step_once(&mut metrics, &mut observe) {
                Ok(()) => {}
                Err(fault) => {
                    faults.push(TimedFault {
                        time_ns: self.tick * self.period_ns,
                        fault,
                    });
                    break;
                }
            }
        }
        RunResult {
            controller: self.kind,
            steps: self.tick,
            completed: faults.is_empty(),
            faults,
            metrics,
            final_state: self.y,
        }
    }

    fn step_once(
        &mut self,
        metrics: &mut Metrics,
        observe: &mut impl FnMut(&Sample<'_>),
    ) -> Result<(), Fault> {
        let time_ns = self.tick * self.period_ns;
        let t = time_ns as f64 / NS_PER_S as f64;
        let dt = self.period_ns as f64 / NS_PER_S as f64;
        let (q, qd) = split(&self.y);
        let reference = self.reference.sample(t);
        let out = self.ctl.step(&ControlInput {
            q,
            qd,
            reference,
            dt,
        })?;
        // the unknown dynamics of the true plant, for Fig. 7
        let truth = self.plant.model_at(t);
        let cd = truth.cartesian(&q, &qd)?;
        let f_true = -cd.coriolis * out.alpha
            - cd.gravity
            - cd.mass * out.alpha_dot
            - self.plant.friction.force(&qd);
        let sample = Sample {
            tick: self.tick,
            time_ns,
            t,
            q,
            qd,
            reference,
            out: &out,
            f_true,
            slope: self.plant.slope.at(t),
            bounds: self.bounds,
        };
        metrics.record(&sample);
        observe(&sample);
        // zero-order hold of τ over the period, `substeps` RK4 steps
        let h = self.rk.h();
        for i in 0..self.substeps {
            self.y = self
                .rk
                .step(&self.plant, t + f64::from(i) * h, &self.y, &out.tau);
        }
        self.tick += 1;
        Ok(())
    }
}

impl Trajectory<f64> for Reference {
    fn sample(&self, t: f64) -> RefSample<f64> {
        match self {
            Reference::Sinusoid(s) => s.sample(t),
            Reference::Hold(h) => h.sample(t),
            Reference::Waypoints(w) => w.sample(t),
        }
    }
}
