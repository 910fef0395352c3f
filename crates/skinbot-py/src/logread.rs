//! `skinbot.read_log`: a skinbot MCAP log (either encoding) read back by skinbot-log's reader,
//! its control samples as numpy columns, and every other channel's messages as JSON for
//! `python/skinbot/_log.py` to put in columns.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use skinbot_log::reader::{Item, Reader};
use skinbot_log::topics;

use crate::{guarded, LogError};

/// The vector columns, in order: a name and the message field it comes from.
const VECTORS: [&str; 16] = [
    "q",
    "qd",
    "tau",
    "x",
    "xdot",
    "x_d",
    "xdot_d",
    "e1",
    "e2",
    "fx",
    "barrier",
    "phi",
    "damping",
    "switching",
    "f",
    "alpha_virtual",
];
/// The scalar columns.
const SCALARS: [&str; 3] = ["v1", "theta_norm", "slope_deg"];

/// The samples of the log at `path`: `t` (s) and the columns above, float64 (the log's f32
/// values, exactly), with the controller's name; `LogError` for a file that is not a readable
/// skinbot log.
#[pyfunction]
pub(crate) fn read_log<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (t, vectors, scalars, controller, channels) = py.detach(|| {
        guarded(|| {
            let mut t = Vec::new();
            let mut vectors: [Vec<f64>; 16] = Default::default();
            let mut scalars: [Vec<f64>; 3] = Default::default();
            let mut controller = String::new();
            let reader = Reader::open(&path).map_err(|e| LogError::new_err(e.to_string()))?;
            for item in reader {
                let Item::Sample(s) = item.map_err(|e| LogError::new_err(e.to_string()))? else {
                    continue;
                };
                t.push(s.time_ns as f64 * 1e-9);
                let (j, c, k) = (&s.joint, &s.cartesian, &s.controller);
                let vs = [
                    j.q.f64s(),
                    j.qd.f64s(),
                    j.tau.f64s(),
                    c.x.f64s(),
                    c.xdot.f64s(),
                    c.x_d.f64s(),
                    c.xdot_d.f64s(),
                    c.e1.f64s(),
                    c.e2.f64s(),
                    k.fx.f64s(),
                    k.barrier.f64s(),
                    k.estimate.f64s(),
                    k.damping.f64s(),
                    k.switching.f64s(),
                    k.f_true.f64s(),
                    k.alpha_virtual.f64s(),
                ];
                for (col, v) in vectors.iter_mut().zip(vs) {
                    col.extend_from_slice(&v);
                }
                for (col, v) in scalars.iter_mut().zip([k.v1, k.theta_norm, k.slope_deg]) {
                    col.push(f64::from(v));
                }
                if controller.is_empty() {
                    controller.clone_from(&k.controller);
                }
            }
            let skip = [topics::JOINT_STATE, topics::CARTESIAN, topics::CONTROLLER];
            let channels = skinbot_log::channels::read(&path, &skip)
                .map_err(|e| LogError::new_err(e.to_string()))?
                .into_iter()
                .map(|c| {
                    let json = serde_json::Value::Array(c.messages).to_string();
                    (c.topic, c.schema, c.times_ns, json)
                })
                .collect::<Vec<_>>();
            Ok((t, vectors, scalars, controller, channels))
        })
    })?;
    let d = PyDict::new(py);
    let n = t.len();
    d.set_item("t", PyArray1::from_vec(py, t))?;
    for (name, col) in VECTORS.iter().zip(vectors) {
        d.set_item(*name, PyArray1::from_vec(py, col).reshape([n, 3])?)?;
    }
    for (name, col) in SCALARS.iter().zip(scalars) {
        d.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    d.set_item("controller", controller)?;
    // every other channel: (topic, schema, log times in ns, its messages as a JSON array)
    let others = PyList::empty(py);
    for (topic, schema, times, json) in channels {
        others.append((topic, schema, PyArray1::from_vec(py, times), json))?;
    }
    d.set_item("channels", others)?;
    Ok(d)
}
