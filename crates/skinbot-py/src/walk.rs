//! `Scenario.run` of a mission: the walk on the fuselage by skinbot-run's `record::walk`, the
//! code path of `skinbot run`, with the GIL released; its samples in mission time.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skinbot_log::LogSpec;
use skinbot_scenario::Scenario;
use skinbot_sim::gait::WalkSample;
use skinbot_sim::{ControllerKind, Mission};

use crate::{guarded, Columns, InternalError, SIGNAL_CHECK_EVERY};

/// A walk's columns: the run's, at mission time, with the phase, the moving foot, its
/// clearance and the step's segment (lift, travel, lower or settle).
#[derive(Default)]
pub(crate) struct WalkColumns {
    run: Columns,
    phase: Vec<f64>,
    foot: Vec<f64>,
    clearance: Vec<f64>,
    segment: Vec<&'static str>,
}

impl WalkColumns {
    pub(crate) fn push(&mut self, ws: &WalkSample<'_>) {
        self.run.push(ws.sample);
        if let Some(t) = self.run.t.last_mut() {
            *t = (ws.start_ns + ws.sample.time_ns) as f64 * 1e-9;
        }
        self.phase.push(ws.index as f64);
        self.foot.extend_from_slice(ws.foot.as_slice());
        self.clearance.push(ws.clearance);
        self.segment.push(ws.segment.name());
    }

    pub(crate) fn into_dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.phase.len();
        let d = self.run.into_dict(py)?;
        d.set_item("phase", PyArray1::from_vec(py, self.phase))?;
        d.set_item("foot", PyArray1::from_vec(py, self.foot).reshape([n, 3])?)?;
        d.set_item("clearance", PyArray1::from_vec(py, self.clearance))?;
        d.set_item("segment", self.segment)?;
        Ok(d)
    }
}

/// Walks the mission `m` of `s` with `kind`: (the summary `run --summary` writes, in JSON;
/// the samples every `every` control periods of mission time; the log written, if any). A walk
/// that ends early (a fault, a missed foothold) is in its summary, as with `skinbot run`.
pub(crate) fn walk<'py>(
    py: Python<'py>,
    s: &Scenario,
    m: &Mission,
    kind: ControllerKind,
    log: Option<LogSpec<'_>>,
    every: u64,
) -> PyResult<(String, Bound<'py, PyDict>, Option<PathBuf>)> {
    let period_ns = s.simulation().period_ns();
    let mut signal: Option<PyErr> = None;
    let mut seen = 0u64;
    let outcome = py.detach(|| {
        guarded(|| {
            let mut cols = WalkColumns::default();
            let mut on_sample = |ws: &WalkSample<'_>| {
                if ((ws.start_ns + ws.sample.time_ns) / period_ns).is_multiple_of(every) {
                    cols.push(ws);
                }
                seen += 1;
                if seen.is_multiple_of(SIGNAL_CHECK_EVERY) {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        signal = Some(e);
                        return false;
                    }
                }
                true
            };
            let walked = skinbot_run::record::walk(s, m, kind, log, None, &mut on_sample)
                .map_err(|e| PyOSError::new_err(format!("{e:#}")))?;
            let json = serde_json::to_string(&walked.summary)
                .map_err(|e| InternalError::new_err(format!("cannot encode the summary: {e}")))?;
            Ok((json, cols, walked.log))
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    let (json, cols, written) = outcome?;
    Ok((json, cols.into_dict(py)?, written))
}
