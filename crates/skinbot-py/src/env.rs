//! The stepping side of `skinbot.gym.TrackingEnv` (whose docstring documents the
//! observation, the reward and the episode's end): a scenario's simulation advanced one control
//! period at a time by an action, the observation and the reward computed here, so that a step
//! costs one call and one array.

use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skinbot_run::drive::Stepper;
use skinbot_scenario::Scenario;
use skinbot_sim::{Actuation, Current};

use crate::{guarded, overrides_of, NativeScenario, ScenarioError};

/// The layout of [`NativeEnv::state`]'s array: each name and its width, in order.
pub(crate) const STATE: [(&str, usize); 12] = [
    ("t", 1),
    ("q", 3),
    ("qd", 3),
    ("x", 3),
    ("xdot", 3),
    ("x_d", 3),
    ("xdot_d", 3),
    ("e1", 3),
    ("tau", 3),
    ("adhesion_margin", 1),
    ("normal_force", 1),
    ("barrier", 3),
];

/// The observation's bounds: e1/b, ė1, x_d, ẋ_d, q, q̇ (3 each), the adhesion margin.
pub(crate) const OBS_HIGH: [f32; 19] = [
    2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 50.0, 50.0,
    50.0, 1.0,
];
/// The lower bounds: −[`OBS_HIGH`], but the margin's −100.
pub(crate) const OBS_LOW: [f32; 19] = [
    -2.0, -2.0, -2.0, -1.0, -1.0, -1.0, -10.0, -10.0, -10.0, -10.0, -10.0, -10.0, -10.0, -10.0,
    -10.0, -50.0, -50.0, -50.0, -100.0,
];

/// How an action drives the plant.
#[derive(Clone, Copy)]
enum Mode {
    Residual,
    Torque,
}

/// A scenario's simulation stepped by actions.
#[pyclass(module = "skinbot._skinbot", name = "NativeEnv", unsendable)]
pub(crate) struct NativeEnv {
    source: String,
    name: String,
    mode: Mode,
    force_limit: Vector3<f64>,
    torque_limit: Vector3<f64>,
    /// The episode's simulation, stepped through skinbot-run's loop.
    stepper: Option<Stepper>,
    /// The torque and the cups' margin and normal force of the last period.
    tau: Vector3<f64>,
    margin: f64,
    normal: f64,
}

fn obs_of(c: &Current, b: &Vector3<f64>, margin: f64) -> Vec<f32> {
    let e1 = (c.x - c.reference.pos).component_div(b);
    let de = c.xdot - c.reference.vel;
    let mut v: Vec<f64> = Vec::with_capacity(19);
    for w in [e1, de, c.reference.pos, c.reference.vel, c.q, c.qd] {
        v.extend_from_slice(w.as_slice());
    }
    v.push(if margin.is_nan() { 1.0 } else { margin });
    v.iter()
        .zip(OBS_LOW.iter().zip(OBS_HIGH.iter()))
        .map(|(x, (lo, hi))| {
            // NaN to the low bound; the bounds are f32 values, so the cast stays inside them
            let x = x.max(f64::from(*lo)).min(f64::from(*hi));
            x as f32
        })
        .collect()
}

impl NativeEnv {
    fn obs(&self) -> Vec<f32> {
        self.stepper
            .as_ref()
            .map(Stepper::sim)
            .map_or_else(Vec::new, |s| obs_of(&s.current(), &s.bounds(), self.margin))
    }
}

#[pymethods]
impl NativeEnv {
    /// The environment of `scenario` (its effective TOML, with its overrides), driven in `mode`
    /// "residual" (an action times `force_limit`, N, added to the controller's Fx) or "torque"
    /// (an action times `torque_limit`, N·m, as the joint torque).
    #[new]
    fn new(
        scenario: &NativeScenario,
        mode: &str,
        force_limit: [f64; 3],
        torque_limit: [f64; 3],
    ) -> PyResult<Self> {
        let mode = match mode {
            "residual" => Mode::Residual,
            "torque" => Mode::Torque,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "action_mode {other:?}: must be \"residual\" or \"torque\""
                )))
            }
        };
        let positive = |v: &[f64; 3]| v.iter().all(|x| x.is_finite() && *x > 0.0);
        if !positive(&force_limit) || !positive(&torque_limit) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "force_limit {force_limit:?} and torque_limit {torque_limit:?}: must be finite and > 0"
            )));
        }
        Ok(Self {
            source: scenario.inner.source().to_string(),
            name: scenario.inner.name().to_string(),
            mode,
            force_limit: Vector3::from(force_limit),
            torque_limit: Vector3::from(torque_limit),
            stepper: None,
            tau: Vector3::zeros(),
            margin: f64::NAN,
            normal: f64::NAN,
        })
    }

    /// Starts an episode: the scenario with `overrides` (the initial offset and the
    /// disturbance's phases an episode draws), at t = 0; the observation.
    #[pyo3(signature = (overrides=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        overrides: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let o = overrides_of(overrides)?;
        let s = guarded(|| {
            Scenario::from_toml_with(&self.source, &self.name, &o)
                .map_err(|e| ScenarioError::new_err(e.to_string()))
        })?;
        if s.mission().is_some() {
            return Err(ScenarioError::new_err(format!(
                "{}: a mission (a walk on a fuselage): the environment tracks a reference on the plane",
                self.name
            )));
        }
        let sim = s.to_simulation(s.kind());
        self.stepper = Some(Stepper::new(sim));
        (self.tau, self.margin, self.normal) = (Vector3::zeros(), f64::NAN, f64::NAN);
        Ok(PyArray1::from_vec(py, self.obs()))
    }

    /// One control period under `action` (each in [-1, 1], clipped): (the observation, the
    /// reward, terminated, truncated, the time after the step, the fault that ended the
    /// episode if one did).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: [f64; 3],
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        f64,
        Option<String>,
    )> {
        // NaN stays NaN (and is a fault of the step): clamp would keep it too
        let a = Vector3::from(action).map(|v| if v.is_nan() { v } else { v.clamp(-1.0, 1.0) });
        let act = match self.mode {
            Mode::Residual => Actuation::Residual(a.component_mul(&self.force_limit)),
            Mode::Torque => Actuation::Torque(a.component_mul(&self.torque_limit)),
        };
        let Some(stepper) = self.stepper.as_mut() else {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "step before reset: call reset() first",
            ));
        };
        let mut last = (self.tau, self.margin, self.normal);
        let stepped = guarded(|| {
            Ok(stepper.step(act, &mut |smp| {
                last = (smp.out.tau, smp.adhesion.margin, smp.adhesion.normal_force);
            }))
        })?;
        let dtau = (last.0 - self.tau).component_div(&self.torque_limit);
        (self.tau, self.margin, self.normal) = last;
        let (terminated, fault) = match stepped {
            Ok(_) => (false, None),
            Err(f) => (true, Some(f.to_string())),
        };
        let sim = stepper.sim();
        let c = sim.current();
        let truncated = !terminated && sim.at_end();
        let e = (c.x - c.reference.pos).component_div(&sim.bounds());
        let mut reward = -e.norm_squared() - 0.01 * dtau.norm_squared();
        if self.margin.is_finite() {
            reward += 0.01 * self.margin.clamp(-10.0, 1.0);
        }
        let obs = obs_of(&c, &sim.bounds(), self.margin);
        Ok((
            PyArray1::from_vec(py, obs),
            reward,
            terminated,
            truncated,
            c.t,
            fault,
        ))
    }

    /// The state after the last step, in the layout of `ENV_STATE` (float64).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut v = Vec::with_capacity(34);
        if let Some(sim) = self.stepper.as_ref().map(Stepper::sim) {
            let c = sim.current();
            v.push(c.t);
            let e1 = c.x - c.reference.pos;
            for w in [
                c.q,
                c.qd,
                c.x,
                c.xdot,
                c.reference.pos,
                c.reference.vel,
                e1,
                self.tau,
            ] {
                v.extend_from_slice(w.as_slice());
            }
            v.push(self.margin);
            v.push(self.normal);
            v.extend_from_slice(sim.bounds().as_slice());
        }
        PyArray1::from_vec(py, v)
    }
}
