//! `skinbot.sweep`: a sweep file run by skinbot-sweep (the code path of `skinbot sweep`) on
//! worker threads, its results table as columns; Ctrl-C stops it.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use skinbot_scenario::sweep::Sweep;
use skinbot_sweep::{Column, MAX_JOBS};

use crate::{guarded, ScenarioError};

/// The sweep at `path` on `jobs` threads (none: one a core): its table's columns in order, a
/// numpy array each (float64, int64, bool) or a list of str.
#[pyfunction]
#[pyo3(signature = (path, jobs=None))]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    path: PathBuf,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let jobs = jobs.unwrap_or(cores);
    if jobs == 0 || jobs > MAX_JOBS {
        return Err(ScenarioError::new_err(format!(
            "jobs {jobs}: must be 1 to {MAX_JOBS} (this machine has {cores} cores)"
        )));
    }
    let s = Sweep::load(&path).map_err(|e| ScenarioError::new_err(e.to_string()))?;
    skinbot_sweep::check_names(&s).map_err(|e| ScenarioError::new_err(e.to_string()))?;
    let stop = AtomicBool::new(false);
    let done = AtomicBool::new(false);
    // the sweep on a thread of its own; this one waits with the GIL released, taking it
    // back every 50 ms to see whether Ctrl-C was pressed
    let (finished, signal) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let r = guarded(|| {
                skinbot_sweep::run(&s, None, jobs, &|_, _| {}, &|| stop.load(Ordering::Relaxed))
                    .map_err(|e| ScenarioError::new_err(e.to_string()))
            });
            done.store(true, Ordering::Release);
            r
        });
        let mut signal = None;
        while !done.load(Ordering::Acquire) {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
            if signal.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
        }
        let r = worker
            .join()
            .unwrap_or_else(|_| Err(crate::InternalError::new_err("the sweep's thread panicked")));
        (r, signal)
    });
    if let Some(e) = signal {
        return Err(e);
    }
    let table = finished?.table;
    let d = PyDict::new(py);
    for (name, col) in table.names.iter().zip(table.columns) {
        match col {
            Column::F64(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::I64(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Bool(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Str(v) => d.set_item(name, PyList::new(py, v)?)?,
        }
    }
    Ok(d)
}
