//! `skinbot.compare`: the scenario run by both built-in controllers through skinbot-run's
//! `compare` (the command line's), with the GIL released: each run's summary, its samples'
//! columns and its log.

use std::path::PathBuf;

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use skinbot_log::{Encoding, LogSpec};
use skinbot_run::compare::{compare as compare_runs, log_name, Part, Seen};
use skinbot_sim::ControllerKind;

use crate::walk::WalkColumns;
use crate::{guarded, Columns, InternalError, NativeScenario, ScenarioError, SIGNAL_CHECK_EVERY};

/// One run's columns: on the plane, or a walk's.
enum Cols {
    Plane(Columns),
    Walk(WalkColumns),
}

/// Each built-in controller's run of `scenario`: `{"blf-fuzzy": (summary JSON, columns, log),
/// "smc": ...}`; with `log_dir`, each run logged there as `compare` names it,
/// `<scenario>-<controller>.mcap`, at `log_rate` Hz (none: `run`'s default).
#[pyfunction]
#[pyo3(signature = (scenario, log_dir=None, log_rate=None))]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    scenario: &NativeScenario,
    log_dir: Option<PathBuf>,
    log_rate: Option<u32>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &scenario.inner;
    let every = skinbot_run::decimation(s, log_rate).map_err(ScenarioError::new_err)?;
    let mission = s
        .mission()
        .map(skinbot_run::plan::mission)
        .transpose()
        .map_err(|e| ScenarioError::new_err(e.to_string()))?;
    let paths = ControllerKind::ALL.map(|k| log_dir.as_ref().map(|d| d.join(log_name(s, k))));
    let log = |kind: ControllerKind| {
        let i = kind.index();
        paths[i].as_deref().map(|p| LogSpec {
            path: Some(p),
            every,
            encoding: Encoding::Protobuf,
        })
    };
    let period_ns = s.simulation().period_ns();
    let mut cols = ControllerKind::ALL.map(|_| match mission {
        Some(_) => Cols::Walk(WalkColumns::default()),
        None => Cols::Plane(Columns::default()),
    });
    let mut signal: Option<PyErr> = None;
    let mut seen = 0u64;
    let parts = py.detach(|| {
        guarded(|| {
            let mut observe = |kind: ControllerKind, smp: Seen<'_, '_>| {
                match (&mut cols[kind.index()], smp) {
                    (Cols::Plane(c), Seen::Plane(smp)) if smp.tick % every == 0 => c.push(smp),
                    (Cols::Walk(c), Seen::Walk(w))
                        if ((w.start_ns + w.sample.time_ns) / period_ns).is_multiple_of(every) =>
                    {
                        c.push(w)
                    }
                    _ => {}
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
            compare_runs(s, mission.as_ref(), &log, &mut observe)
                .map_err(|e| PyOSError::new_err(format!("{e:#}")))
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    let out = PyDict::new(py);
    for ((kind, part), c) in parts?.into_iter().zip(cols) {
        let (json, written) = match part {
            Part::Plane { summary, log } => (serde_json::to_string(&summary), log),
            Part::Walk(w) => (serde_json::to_string(&w.summary), w.log),
        };
        let json =
            json.map_err(|e| InternalError::new_err(format!("cannot encode the summary: {e}")))?;
        let samples = match c {
            Cols::Plane(c) => c.into_dict(py)?,
            Cols::Walk(c) => c.into_dict(py)?,
        };
        out.set_item(kind.name(), (json, samples, written))?;
    }
    Ok(out)
}
