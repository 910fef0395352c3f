//! `skinbot._skinbot`, the native module of the `skinbot` Python package (`python/skinbot`
//! wraps it): scenarios read by skinbot-scenario with the command line's rules and messages,
//! and runs by skinbot-run (`record::run`, `record::walk`, `compare`: the code paths of
//! `skinbot run` and `compare`; a Python controller is a `drive::Source`, the Gymnasium
//! environment a `drive::Stepper`), with the GIL released. A refused scenario, override or option raises `skinbot.ScenarioError` (a
//! `ValueError`) with the command line's one-line message; Ctrl-C stops a run at its next
//! check (every 1 024 control periods) with `KeyboardInterrupt`; a panic raises
//! `skinbot.InternalError`, never a Rust panic.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use skinbot_log::{Encoding, LogSpec};
use skinbot_scenario::{value_of, Override, Scenario};
use skinbot_sim::Sample;

mod compare;
mod env;
mod logread;
mod sweep;
mod walk;

create_exception!(
    skinbot,
    ScenarioError,
    PyValueError,
    "A scenario, an override or an option that skinbot refuses; the message is the command line's one line."
);
create_exception!(
    skinbot,
    InternalError,
    PyRuntimeError,
    "A bug in skinbot (a panic inside the native module), reported instead of crashing Python."
);

/// The paper's scenario, as shipped.
const PAPER_TOML: &str = include_str!("../../../scenarios/paper.toml");

create_exception!(
    skinbot,
    LogError,
    PyValueError,
    "A file that is not a readable skinbot MCAP log; the message names the file and what is wrong."
);

/// Control periods between two checks for a signal (Ctrl-C) during a run: 1 ms of robot time
/// a period, about 1 ms of wall time for 1 024 of them.
pub(crate) const SIGNAL_CHECK_EVERY: u64 = 1024;

/// A Python value as the TOML value an override puts in the scenario's tree: booleans, integers,
/// floats and lists as they are, a string as `--set` reads its text (TOML when it is TOML, such
/// as "[1, 2, 3]", else the string itself).
fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v.extract().map_err(|_| {
            ScenarioError::new_err(format!(
                "overrides[{key:?}]: the integer {v} does not fit 64 bits"
            ))
        })?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(value_of(v.extract::<String>()?.trim()));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> =
            v.try_iter()?.map(|x| toml_value(key, &x?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    // a numpy scalar or array: as its Python value
    if v.hasattr("tolist")? {
        return toml_value(key, &v.call_method0("tolist")?);
    }
    Err(PyTypeError::new_err(format!(
        "overrides[{key:?}]: a {} is not a scenario value (a bool, int, float, str or list of them)",
        v.get_type().name()?
    )))
}

pub(crate) fn overrides_of(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let Some(d) = overrides else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "overrides: the key {k} is not a str such as \"robot.m1\""
            ))
        })?;
        if key.contains('=') {
            return Err(ScenarioError::new_err(format!(
                "overrides: the key {key:?} must be a dotted TOML path such as robot.m1 (no '=')"
            )));
        }
        // the key by the rules of `--set KEY=VALUE`
        let path =
            Override::key(&key).map_err(|m| ScenarioError::new_err(format!("overrides: {m}")))?;
        out.push(Override {
            key: path.to_string(),
            value: toml_value(&key, &v)?,
        });
    }
    Ok(out)
}

/// The message of a panic's payload.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// `f` with a panic turned into `skinbot.InternalError`.
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        Err(InternalError::new_err(format!(
            "skinbot panicked (a bug; please report it): {}",
            panic_message(p.as_ref())
        )))
    })
}

/// A scenario, validated: a `skinbot run` TOML file with its overrides.
#[pyclass(module = "skinbot._skinbot", name = "NativeScenario", frozen)]
pub(crate) struct NativeScenario {
    pub(crate) inner: Scenario,
}

/// The columns of a run's samples, one row a logged control period.
#[derive(Default)]
pub(crate) struct Columns {
    t: Vec<f64>,
    vectors: [Vec<f64>; 9],
    margin: Vec<f64>,
    normal: Vec<f64>,
}

/// The names of [`Columns::vectors`], in order.
const VECTORS: [&str; 9] = ["q", "qd", "x", "x_d", "e1", "tau", "phi", "f", "xdot_d"];

impl Columns {
    pub(crate) fn push(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        let o = s.out;
        let vs = [
            &s.q,
            &s.qd,
            &o.x,
            &s.reference.pos,
            &o.e1,
            &o.tau,
            &o.estimate,
            &s.f_true,
            &s.reference.vel,
        ];
        for (col, v) in self.vectors.iter_mut().zip(vs) {
            col.extend_from_slice(v.as_slice());
        }
        self.margin.push(s.adhesion.margin);
        self.normal.push(s.adhesion.normal_force);
    }

    pub(crate) fn into_dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let n = self.t.len();
        d.set_item("t", PyArray1::from_vec(py, self.t))?;
        for (name, col) in VECTORS.iter().zip(self.vectors) {
            d.set_item(*name, PyArray1::from_vec(py, col).reshape([n, 3])?)?;
        }
        d.set_item("adhesion_margin", PyArray1::from_vec(py, self.margin))?;
        d.set_item("normal_force", PyArray1::from_vec(py, self.normal))?;
        Ok(d)
    }
}

#[pymethods]
impl NativeScenario {
    /// Reads the scenario file at `path` with `overrides` ({"robot.m1": 7.5}: `--set`'s keys
    /// and values).
    #[staticmethod]
    #[pyo3(signature = (path, overrides=None))]
    fn load(path: PathBuf, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let o = overrides_of(overrides)?;
        guarded(|| {
            Scenario::load_with(&path, &o)
                .map(|inner| Self { inner })
                .map_err(|e| ScenarioError::new_err(e.to_string()))
        })
    }

    /// Reads a scenario from its TOML text (`name` stands for the file in messages).
    #[staticmethod]
    #[pyo3(signature = (text, overrides=None, name="<string>"))]
    fn from_toml(text: &str, overrides: Option<&Bound<'_, PyDict>>, name: &str) -> PyResult<Self> {
        let o = overrides_of(overrides)?;
        guarded(|| {
            Scenario::from_toml_with(text, name, &o)
                .map(|inner| Self { inner })
                .map_err(|e| ScenarioError::new_err(e.to_string()))
        })
    }

    /// The paper's scenario, `scenarios/paper.toml` of the repository (built in).
    #[staticmethod]
    #[pyo3(signature = (overrides=None))]
    fn paper(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::from_toml(PAPER_TOML, overrides, "paper.toml")
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The controller the scenario runs ("blf-fuzzy" or "smc").
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// The number of sine terms of the scenario's disturbance.
    #[getter]
    fn disturbance_terms(&self) -> usize {
        self.inner.plant().disturbance().terms().len()
    }

    /// The control rate, Hz.
    #[getter]
    fn control_rate_hz(&self) -> u32 {
        self.inner.simulation().control_rate_hz()
    }

    /// The scenario's duration, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.simulation().duration_s()
    }

    /// Runs the scenario as `skinbot run` does: (the summary as `run --summary` writes it, in
    /// JSON; the samples' columns; the log written, if any). `log` is an MCAP file to write
    /// (none: no log), at `log_rate` Hz (none: `run`'s default). `controller`, a callable
    /// `(t, q, qd, (x_d, xdot_d, xddot_d)) -> tau`, gives the joint torque of every control
    /// period in place of the scenario's controller (which still computes the tracking errors,
    /// and whose faults, such as the BLF-fuzzy barrier, still end the run).
    /// `kind` runs the scenario with the other built-in controller ("blf-fuzzy" or "smc", as
    /// `compare` does; none: the scenario's own).
    #[pyo3(signature = (log=None, log_rate=None, controller=None, kind=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        log: Option<PathBuf>,
        log_rate: Option<u32>,
        controller: Option<Bound<'py, PyAny>>,
        kind: Option<&str>,
    ) -> PyResult<(String, Bound<'py, PyDict>, Option<PathBuf>)> {
        let s = &self.inner;
        let kind = match kind {
            None => s.kind(),
            Some(k) => skinbot_sim::ControllerKind::from_name(k).ok_or_else(|| {
                ScenarioError::new_err(format!("kind {k:?}: must be \"blf-fuzzy\" or \"smc\""))
            })?,
        };
        let every = skinbot_run::decimation(s, log_rate).map_err(ScenarioError::new_err)?;
        let spec = log.as_deref().map(|path| LogSpec {
            path: Some(path),
            every,
            encoding: Encoding::Protobuf,
        });
        if let Some(m) = s.mission() {
            if controller.is_some() {
                return Err(ScenarioError::new_err(format!(
                    "{}: controller= drives a run on the plane; a mission's walk runs its scenario's controller on each phase",
                    s.name()
                )));
            }
            let m =
                skinbot_run::plan::mission(m).map_err(|e| ScenarioError::new_err(e.to_string()))?;
            return walk::walk(py, s, &m, kind, spec, every);
        }
        if let Some(ctl) = controller {
            return py_controlled(py, s, kind, &ctl, spec, every);
        }
        let mut signal: Option<PyErr> = None;
        let outcome = py.detach(|| {
            guarded(|| {
                let mut cols = Columns::default();
                let r = skinbot_run::record::run(s, kind, spec, None, |smp| {
                    if smp.tick % every == 0 {
                        cols.push(smp);
                    }
                    if smp.tick % SIGNAL_CHECK_EVERY == SIGNAL_CHECK_EVERY - 1 {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            signal = Some(e);
                            return false;
                        }
                    }
                    true
                });
                match r {
                    Ok((_, summary, written)) => {
                        let json = serde_json::to_string(&summary).map_err(|e| {
                            InternalError::new_err(format!("cannot encode the summary: {e}"))
                        })?;
                        Ok((json, cols, written))
                    }
                    Err(e) => Err(PyOSError::new_err(format!("{e:#}"))),
                }
            })
        });
        if let Some(e) = signal {
            return Err(e);
        }
        let (json, cols, written) = outcome?;
        Ok((json, cols.into_dict(py)?, written))
    }
}

/// The Python callable `ctl` as the run's controller: `ctl(t, q, qd, (x_d, xdot_d, xddot_d))`
/// each control period gives the joint torque; its exception (or Ctrl-C) ends the run, and is
/// raised once the log is finished.
struct PySource<'py, 'c> {
    py: Python<'py>,
    ctl: &'c Bound<'py, PyAny>,
    raised: Option<PyErr>,
}

impl PySource<'_, '_> {
    /// The torque for the period of `c`.
    fn torque(&self, c: &skinbot_sim::Current) -> PyResult<[f64; 3]> {
        if c.tick % SIGNAL_CHECK_EVERY == SIGNAL_CHECK_EVERY - 1 {
            self.py.check_signals()?;
        }
        let arr = |v: &nalgebra::Vector3<f64>| PyArray1::from_slice(self.py, v.as_slice());
        let r = &c.reference;
        let reference = (arr(&r.pos), arr(&r.vel), arr(&r.acc));
        let tau = self.ctl.call1((c.t, arr(&c.q), arr(&c.qd), reference))?;
        // a list, a tuple or a numpy array of three numbers
        tau.extract::<Vec<f64>>()
            .ok()
            .and_then(|v| <[f64; 3]>::try_from(v).ok())
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "controller returned {}: must be three numbers, the joint torque (N·m)",
                    tau.repr()
                        .map_or_else(|_| "?".to_string(), |r| r.to_string())
                ))
            })
    }
}

impl skinbot_run::drive::Source for PySource<'_, '_> {
    fn next(
        &mut self,
        sim: &skinbot_sim::Simulation,
        _: &mut skinbot_run::record::Recorder<'_>,
    ) -> skinbot_run::drive::Next {
        use skinbot_run::drive::Next;
        match self.torque(&sim.current()) {
            Ok(tau) => Next::Drive(skinbot_sim::Actuation::Torque(nalgebra::Vector3::from(tau))),
            Err(e) => {
                self.raised = Some(e);
                Next::Interrupt
            }
        }
    }
}

/// A run whose torque comes from the Python callable `ctl` every control period, logged to
/// `log` when given (its controller named "python").
fn py_controlled<'py>(
    py: Python<'py>,
    s: &Scenario,
    kind: skinbot_sim::ControllerKind,
    ctl: &Bound<'py, PyAny>,
    log: Option<LogSpec<'_>>,
    every: u64,
) -> PyResult<(String, Bound<'py, PyDict>, Option<PathBuf>)> {
    if !ctl.is_callable() {
        return Err(PyTypeError::new_err(
            "controller: must be a callable (t, q, qd, reference) -> tau",
        ));
    }
    let mut cols = Columns::default();
    let mut source = PySource {
        py,
        ctl,
        raised: None,
    };
    let how = skinbot_run::record::Run {
        scenario: s,
        kind,
        name: "python",
        log,
        live: None,
        pil: false,
    };
    let outcome = guarded(|| {
        skinbot_run::record::run_source(how, &mut source, &mut |smp| {
            if smp.tick % every == 0 {
                cols.push(smp);
            }
            true
        })
        .map_err(|e| PyOSError::new_err(format!("{e:#}")))
    });
    if let Some(e) = source.raised {
        return Err(e);
    }
    let (_, summary, written) = outcome?;
    let json = serde_json::to_string(&summary)
        .map_err(|e| InternalError::new_err(format!("cannot encode the summary: {e}")))?;
    Ok((json, cols.into_dict(py)?, written))
}

/// `skinbot inspect --json` at (q, q̇, q̈): the model at one state, as its JSON text.
#[pyfunction]
#[pyo3(signature = (q, qd=None, qdd=None, alpha_deg=None, gravity=None, robot=None))]
fn inspect(
    q: [f64; 3],
    qd: Option<[f64; 3]>,
    qdd: Option<[f64; 3]>,
    alpha_deg: Option<f64>,
    gravity: Option<&str>,
    robot: Option<PathBuf>,
) -> PyResult<String> {
    use skinbot_scenario::inspect::{inspect, InspectError, InspectRequest};
    let gravity = match gravity {
        None => None,
        Some("paper") => Some(skinbot_core::Gravity::Paper),
        Some("exact") => Some(skinbot_core::Gravity::Exact),
        Some(other) => {
            return Err(ScenarioError::new_err(format!(
                "gravity {other:?}: must be \"paper\" or \"exact\""
            )))
        }
    };
    let v = nalgebra::Vector3::from;
    let request = InspectRequest {
        q: v(q),
        qd: qd.map(v),
        qdd: qdd.map(v),
        gravity,
        alpha_deg,
        robot: robot.as_deref(),
    };
    guarded(|| match inspect(&request) {
        Ok(out) => Ok(out.to_json().to_string()),
        Err(InspectError::Robot(e)) => Err(ScenarioError::new_err(e.to_string())),
        Err(InspectError::Input(msg)) => Err(ScenarioError::new_err(msg)),
    })
}

/// The module: the native scenario and the exceptions.
#[pymodule]
fn _skinbot(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeScenario>()?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("LogError", m.py().get_type::<LogError>())?;
    m.add_function(wrap_pyfunction!(logread::read_log, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add("VECTOR_COLUMNS", VECTORS.to_vec())?;
    m.add_class::<env::NativeEnv>()?;
    m.add("ENV_STATE", env::STATE.to_vec())?;
    m.add("OBS_LOW", env::OBS_LOW.to_vec())?;
    m.add("OBS_HIGH", env::OBS_HIGH.to_vec())?;
    Ok(())
}
