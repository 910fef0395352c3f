//! The closed loop, one control period at a time (skinbot-run's `drive` is the loop): a
//! controller from `skinbot-core` at a fixed rate with zero-order hold, the plant integrated
//! by RK4 with an integer number of substeps per control period. Time is an integer tick
//! count; every time is `tick × period_ns`, so runs are bit-for-bit reproducible and log
//! times exact.

use nalgebra::Vector3;
use skinbot_core::{
    adhesion_at, BlfConfig, ControlInput, Fault, JointTrig, RefSample, SmcConfig, SuctionCups,
    Time, Trajectory,
};

use crate::controller::{AnyController, ControllerKind};
use crate::initial::Initial;
use crate::metrics::Metrics;
use crate::plant::{join, split, JointState, Plant, StageDisturbance};
use crate::reference::Reference;
use crate::rk4::Rk4;
use crate::sample::{Sample, TimedFault};
use crate::timing::SimConfig;

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The controller used.
    pub controller: ControllerKind,
    /// Control periods run.
    pub periods: u64,
    /// Whether the run reached its end without a fault (and was not stopped).
    pub completed: bool,
    /// Whether the run was stopped before its end (a signal, the caller).
    pub interrupted: bool,
    /// Faults with their times (a faulted run stops at its first).
    pub faults: Vec<TimedFault>,
    /// Metrics.
    pub metrics: Metrics,
    /// Final joint state [q, q̇].
    pub final_state: JointState,
}

/// What drives the plant over a control period of [`Simulation::step_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// The run's controller.
    Controller,
    /// A joint torque τ, N·m, in place of the controller's (which still runs: its tracking
    /// errors, and its faults such as a barrier breach, are the period's).
    Torque(Vector3<f64>),
    /// A Cartesian force, N, added to the controller's Fx: τ = Jᵀ (Fx + f).
    Residual(Vector3<f64>),
}

/// The state at the start of the current period, as a controller would measure it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Current {
    /// The period's tick.
    pub tick: u64,
    /// Its time, ns (the tick × the period).
    pub time_ns: u64,
    /// Its time, s.
    pub t: f64,
    /// q.
    pub q: Vector3<f64>,
    /// q̇.
    pub qd: Vector3<f64>,
    /// x, the forward kinematics of q.
    pub x: Vector3<f64>,
    /// ẋ = J q̇.
    pub xdot: Vector3<f64>,
    /// The reference sample.
    pub reference: RefSample<f64>,
}

/// A configured run, stepped one control period at a time.
pub struct Simulation {
    plant: Plant,
    reference: Reference,
    ctl: AnyController,
    kind: ControllerKind,
    rk: Rk4,
    timing: SimConfig,
    bounds: Vector3<f64>,
    cups: SuctionCups<f64>,
    stop_on_adhesion_loss: bool,
    tick: u64,
    y: JointState,
    /// f_dis at the period's stage times, and those times
    stages: StageDisturbance,
    stage_times: Vec<f64>,
}

/// What a [`Simulation`] is built from, when not from a scenario file (the gait's phases).
pub struct SimulationParts<'a> {
    /// The plant.
    pub plant: Plant,
    /// The reference the controller tracks.
    pub reference: Reference,
    /// The controller the run's own periods use.
    pub kind: ControllerKind,
    /// The BLF-fuzzy controller's configuration (the same model as `smc`'s).
    pub blf: &'a BlfConfig<f64, 7>,
    /// The sliding mode's configuration.
    pub smc: &'a SmcConfig<f64>,
    /// The initial state.
    pub initial: &'a Initial,
    /// The timing.
    pub timing: SimConfig,
    /// The holder's suction cups.
    pub cups: SuctionCups<f64>,
    /// Whether losing adhesion ends the run in a fault.
    pub stop_on_adhesion_loss: bool,
}

impl Simulation {
    /// A run built from its parts rather than a scenario file (the gait's phases): the plant,
    /// the reference, the controller `kind` with both configurations (the same model), the
    /// initial state, the timing and the holder's cups.
    pub fn from_parts(parts: SimulationParts<'_>) -> Self {
        let SimulationParts {
            plant,
            reference,
            kind,
            blf,
            smc,
            initial,
            timing,
            cups,
            stop_on_adhesion_loss,
        } = parts;
        let h = timing.period().secs::<f64>() / f64::from(timing.substeps());
        // each substep i evaluates f_dis at i h, (i + ½) h and (i + 1) h from the period's start
        let offsets: Vec<f64> = (0..timing.substeps())
            .flat_map(|i| {
                let start = f64::from(i) * h;
                [start, start + 0.5 * h, start + h]
            })
            .collect();
        let stages =
            StageDisturbance::new(plant.disturbance(), &offsets, timing.period().secs::<f64>());
        Self {
            stage_times: Vec::with_capacity(offsets.len()),
            stages,
            plant,
            reference,
            ctl: AnyController::new(kind, blf, smc),
            kind,
            rk: Rk4::new(h).expect("a validated timing has a finite step > 0"),
            timing,
            bounds: blf.bounds(),
            cups,
            stop_on_adhesion_loss,
            tick: 0,
            y: join(&initial.q(), &initial.qd()),
        }
    }

    /// The paper's Section 5 run with controller `kind`, from the validated types' `paper()`
    /// values: what `scenarios/paper.toml` describes (MODEL.md section 7's choices), for
    /// examples and tests that need no scenario file. The cups are MODEL.md's, and losing
    /// adhesion does not end the run.
    pub fn paper(kind: ControllerKind) -> Self {
        use skinbot_core::{Guards, Model, RobotParams, Sinusoid};
        // the angles from degrees, as a scenario file gives them (30° and 60° are not the
        // nearest f64s of π/6 and π/3 that `Model::paper` computes)
        let params = RobotParams::try_new(6.0, 0.05, 0.2, 1.0, 9.81, 30f64.to_radians())
            .expect("the paper's robot");
        let guards = Guards::try_new(60f64.to_radians(), 1e-3, None).expect("the paper's guards");
        let model = Model::try_new(params, guards).expect("the paper's model");
        let blf = BlfConfig::paper(model).expect("the paper's gains are valid");
        let smc = SmcConfig::paper(model).expect("the paper's gains are valid");
        let reference = Reference::Sinusoid(Sinusoid::paper());
        let r0 = reference.sample(Time::ZERO);
        let offset = Vector3::from(Initial::PAPER_POSITION_OFFSET);
        let initial = Initial::at_offset(&model, &r0, offset, Vector3::zeros(), &blf.bounds())
            .expect("the paper's start is inside the guards and the barrier");
        let alpha = model.params().alpha();
        let plant = Plant::new(
            model,
            crate::plant::Friction::paper(),
            crate::plant::Disturbance::paper(),
            crate::plant::Slope::constant(alpha).expect("the paper's 30°"),
        );
        Self::from_parts(SimulationParts {
            plant,
            reference,
            kind,
            blf: &blf,
            smc: &smc,
            initial: &initial,
            timing: SimConfig::paper(),
            cups: SuctionCups::paper(),
            stop_on_adhesion_loss: false,
        })
    }

    /// The same run with the BLF-fuzzy estimate starting at Φ(0) = `phi0` (see
    /// [`BlfConfig::init_state_with`]); the sliding mode has no estimate and is unchanged.
    #[must_use]
    pub fn with_initial_estimate(mut self, phi0: &nalgebra::Vector3<f64>) -> Self {
        if let AnyController::Blf(c, s) = &mut self.ctl {
            *s = c.init_state_with(phi0);
        }
        self
    }

    /// The current period's tick: the periods run so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Whether every period has run.
    pub fn at_end(&self) -> bool {
        self.tick >= self.timing.steps()
    }

    /// The controller the run's own periods use.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// The joint state [q, q̇] now.
    pub fn state(&self) -> JointState {
        self.y
    }

    /// The control period, ns.
    pub fn period_ns(&self) -> u64 {
        self.timing.period_ns()
    }

    /// Total control steps of the run.
    pub fn steps(&self) -> u64 {
        self.timing.steps()
    }

    /// The barrier bounds b of the run's controller, m.
    pub fn bounds(&self) -> Vector3<f64> {
        self.bounds
    }

    /// The state at the start of the current period.
    pub fn current(&self) -> Current {
        let now = Time::at_tick(self.tick, self.timing.period());
        let (q, qd) = split(&self.y);
        let (x, j) = self.plant.model().forward_and_jacobian(&q);
        Current {
            tick: self.tick,
            time_ns: now.nanos(),
            t: now.secs_f64(),
            q,
            qd,
            x,
            xdot: j * qd,
            reference: self.reference.sample(now),
        }
    }

    /// One control period driven by `act` (see [`Actuation`]), the sample recorded in
    /// `metrics` (made by [`Metrics::new`] with [`Simulation::bounds`]) and passed to `observe`:
    /// `Ok(false)` when the run has already reached its end, and the period's fault (a guard,
    /// the barrier, the cups when they must hold) when there is one. A non-finite torque or
    /// force is a fault. skinbot-run's loop is what calls it, period after period.
    pub fn step_with(
        &mut self,
        act: Actuation,
        metrics: &mut Metrics,
        observe: &mut dyn FnMut(&Sample<'_>),
    ) -> Result<bool, Fault> {
        if self.tick >= self.timing.steps() {
            return Ok(false);
        }
        self.step_once(metrics, observe, act)?;
        Ok(true)
    }

    /// [`Simulation::step_with`] its own controller: its own entry, so that the compiler
    /// makes the step with no other actuation to test (measured: 50 instructions a period).
    pub fn step_own(
        &mut self,
        metrics: &mut Metrics,
        observe: &mut dyn FnMut(&Sample<'_>),
    ) -> Result<bool, Fault> {
        if self.tick >= self.timing.steps() {
            return Ok(false);
        }
        self.step_once(metrics, observe, Actuation::Controller)?;
        Ok(true)
    }

    fn step_once(
        &mut self,
        metrics: &mut Metrics,
        observe: &mut dyn FnMut(&Sample<'_>),
        act: Actuation,
    ) -> Result<(), Fault> {
        let now = Time::at_tick(self.tick, self.timing.period());
        let time_ns = now.nanos();
        let t = now.secs_f64();
        let (q, qd) = split(&self.y);
        let reference = self.reference.sample(now);
        // the sines and cosines of q, for the controller, and the plant's dynamics, f and the
        // cups at q
        let at_q = JointTrig::of(&q);
        let mut out = self.ctl.step(&ControlInput { q, qd, reference }, &at_q)?;
        // (the controller's own torque is checked finite by its step)
        if act != Actuation::Controller {
            match act {
                Actuation::Torque(tau) => out.tau = tau,
                Actuation::Residual(f) => {
                    out.fx += f;
                    out.tau = self.plant.model().jacobian(&q).tr_mul(&out.fx);
                }
                Actuation::Controller => {}
            }
            if !out.tau.iter().all(|v| v.is_finite()) {
                return Err(Fault::NonFinite {
                    input: "the torque (an external torque or force)",
                });
            }
        }
        // the unknown dynamics of the true plant, for Fig. 7
        let truth = self.plant.model_at(t);
        let f_true = -truth.cartesian_force_at(&at_q, &qd, &out.alpha, &out.alpha_dot)?
            - self.plant.friction().force(&qd);
        self.start_stages(t);
        // will the cups hold? The plant's q̈ under τ at (t, q, q̇), and its disturbance: the
        // first RK4 stage of the step, which the integration below reuses
        let plant = self.plant.stepping_with(&self.stages, &at_q);
        let k1 = plant.eom_at(t, &at_q, &qd, &out.tau);
        let (_, qdd) = split(&k1);
        let f_dis = plant.disturbance_at(t);
        let adhesion = adhesion_at(&truth, &self.cups, &at_q, &qd, &qdd, &f_dis)?;
        let sample = Sample {
            tick: self.tick,
            time_ns,
            t,
            q,
            qd,
            reference,
            out: &out,
            f_true,
            slope: self.plant.slope().at(t),
            bounds: self.bounds,
            kind: self.kind,
            theta_norm: self.ctl.theta_norm(),
            adhesion,
        };
        loggable(&sample)?;
        metrics.record(&sample);
        observe(&sample);
        // the sample where the cups let go is recorded and logged, then the run stops
        if self.stop_on_adhesion_loss {
            adhesion.check()?;
        }
        // zero-order hold of τ over the period, `substeps` RK4 steps
        let h = self.rk.h();
        for i in 0..self.timing.substeps() {
            self.y = if i == 0 {
                self.rk.step_from(&plant, t, &self.y, &out.tau, &k1)
            } else {
                self.rk
                    .step(&plant, t + f64::from(i) * h, &self.y, &out.tau)
            };
        }
        self.tick += 1;
        Ok(())
    }

    /// f_dis at the stage times of the period's RK4 steps from `t`, as they compute them.
    // always: with the hint `#[inline]` alone, the split cost 3 instructions a period (callgrind)
    #[inline(always)]
    fn start_stages(&mut self, t: f64) {
        let h = self.rk.h();
        self.stage_times.clear();
        for i in 0..self.timing.substeps() {
            let ti = if i == 0 { t } else { t + f64::from(i) * h };
            self.stage_times.extend(self.rk.stage_times(ti));
        }
        self.stages
            .start(self.plant.disturbance(), self.tick, &self.stage_times);
    }
}

/// Every value an observer logs or summarises fits the log's `f32` (|v| ≤ 3.4e38): a value
/// that does not would be written as `null`, which the log's schemas refuse. The run then
/// ends in a fault that says so, instead of writing an invalid log.
fn loggable(s: &Sample<'_>) -> Result<(), Fault> {
    let o = s.out;
    let vectors = [
        &s.q,
        &s.qd,
        &s.reference.pos,
        &s.reference.vel,
        &s.reference.acc,
        &s.f_true,
        &s.bounds,
        &o.tau,
        &o.fx,
        &o.x,
        &o.xdot,
        &o.e1,
        &o.e2,
        &o.alpha,
        &o.alpha_dot,
        &o.barrier,
        &o.estimate,
        &o.damping,
        &o.switching,
        &s.adhesion.force,
        &s.adhesion.moment,
    ];
    let a = &s.adhesion;
    let scalars = [
        s.theta_norm,
        s.slope,
        a.normal_force,
        a.detach,
        a.slip,
        a.twist,
        a.shear,
        a.tip,
        a.margin,
    ];
    let limit = f64::from(f32::MAX);
    // The sum of the magnitudes bounds each of them (a sum of values ≥ 0, rounded, is never
    // below its largest term) and is NaN when one is: one addition a value when every value
    // fits, the common case; the test value by value only when the sum does not. The order
    // of the additions does not matter to that bound: the vectors' axes are summed apart (three
    // independent sums, two to a SIMD register).
    let mut axes = [0.0; 3];
    for v in &vectors {
        axes[0] += v.x.abs();
        axes[1] += v.y.abs();
        axes[2] += v.z.abs();
    }
    let sum = scalars.iter().map(|x| x.abs()).sum::<f64>() + axes[0] + axes[1] + axes[2];
    if sum <= limit {
        return Ok(());
    }
    let fits = |v: f64| v.abs() <= limit; // false for NaN
    let ok = scalars.iter().all(|x| fits(*x)) && vectors.iter().all(|v| v.iter().all(|x| fits(*x)));
    if ok {
        Ok(())
    } else {
        Err(Fault::NonFinite {
            input: "the logged values (one is beyond the log's f32 range, ±3.4e38)",
        })
    }
}
