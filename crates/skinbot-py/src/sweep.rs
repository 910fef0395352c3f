//! `skinbot.sweep`: a sweep file run by skinbot-sweep (the code path of `skinbot sweep`) on
//! worker threads, its results table as columns; Ctrl-C stops it.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use skinbot_scenario::sweep::Sweep;
use skinbot_sweep::{Column, MAX_JOBS};

use crate::{guarded, ScenarioError};

/// The sweep at `path` on `jobs` threads (none: one a core): its table's columns in order, a
/// numpy array each (float64, int64, bool) or a list of str. `progress`, when given, is
/// called on this thread as `progress(done, total)` whenever cases have finished since its last
/// call (at most every 50 ms); an exception it raises stops the sweep, as Ctrl-C does.
#[pyfunction]
#[pyo3(signature = (path, jobs=None, progress=None))]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    path: PathBuf,
    jobs: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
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
    let state = Shared::default();
    // the sweep on a thread of its own; this one waits with the GIL released, taking it
    // back every 50 ms to see whether Ctrl-C was pressed and to report progress
    let (finished, stopped) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let r = guarded(|| {
                let seen = |done, total| state.seen(done, total);
                skinbot_sweep::run(&s, None, jobs, &seen, &|| {
                    state.stop.load(Ordering::Relaxed)
                })
                .map_err(|e| ScenarioError::new_err(e.to_string()))
            });
            state.finished.store(true, Ordering::Release);
            r
        });
        let stopped = watch(py, &state, progress.as_ref());
        let r = worker
            .join()
            .unwrap_or_else(|_| Err(crate::InternalError::new_err("the sweep's thread panicked")));
        (r, stopped)
    });
    if let Some(e) = stopped {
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

/// What the sweep's thread and the calling thread share: the cases done of how many, whether
/// the sweep has returned, and whether it was asked to stop.
#[derive(Default)]
struct Shared {
    done: AtomicU64,
    total: AtomicU64,
    finished: AtomicBool,
    stop: AtomicBool,
}

impl Shared {
    /// The sweep's progress callback: `done` of `total` cases finished.
    fn seen(&self, done: u64, total: u64) {
        self.total.store(total, Ordering::Relaxed);
        self.done.fetch_max(done, Ordering::Relaxed);
    }
}

/// Waits on the calling thread, the GIL released but every 50 ms, until the sweep's thread
/// has returned: a signal (Ctrl-C) or an exception of `progress` asks it to stop and is
/// returned; `progress(done, total)` is called when cases have finished since its last call.
fn watch(py: Python<'_>, state: &Shared, progress: Option<&Bound<'_, PyAny>>) -> Option<PyErr> {
    let mut stopped = None;
    let mut reported = 0;
    while !state.finished.load(Ordering::Acquire) {
        py.detach(|| std::thread::sleep(std::time::Duration::from_millis(50)));
        if stopped.is_some() {
            continue;
        }
        let done = state.done.load(Ordering::Relaxed);
        let told = match progress {
            Some(f) if done > reported => {
                reported = done;
                f.call1((done, state.total.load(Ordering::Relaxed))).err()
            }
            _ => None,
        };
        if let Some(e) = told.or_else(|| py.check_signals().err()) {
            state.stop.store(true, Ordering::Relaxed);
            stopped = Some(e);
        }
    }
    // the cases that finished after the last look: their call too
    let done = state.done.load(Ordering::Relaxed);
    match progress {
        Some(f) if stopped.is_none() && done > reported => {
            f.call1((done, state.total.load(Ordering::Relaxed))).err()
        }
        _ => stopped,
    }
}
