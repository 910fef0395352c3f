//! A sweep's rows: one per case and controller, with the case's parameters and the run's
//! metrics, as a typed [`Table`]; and the totals of a table (pass rates, percentiles), the
//! same whether computed from the runs or from merged Parquet parts.

use serde_json::{json, Value as Json};
use skinbot_scenario::sweep::Sweep;
use toml::Value;

use skinbot_run::{Summary, WalkSummary};

use crate::Error;
use skinbot_table::{Column, Table};

/// One run of a case.
pub struct Row {
    /// The case.
    pub case: u64,
    /// The controller.
    pub controller: &'static str,
    /// The parameters' values, in parameter order.
    pub values: Vec<Value>,
    /// The run's summary, or why the case is not a valid scenario.
    pub outcome: Result<Ran, String>,
}

/// What a case ran: a run on the plane, or a mission's walk (an inspection's coverage in it).
pub enum Ran {
    /// `[reference]` scenarios.
    Run(Box<Summary>),
    /// `[mission]` and `[inspection]` scenarios.
    Walk(Box<WalkSummary>),
}

/// A metric column: its name and how to read it off a summary.
type Metric = (&'static str, fn(&Summary) -> f64);
/// A walk's metric column.
type WalkMetric = (&'static str, fn(&WalkSummary) -> f64);

/// An inspection's value, NaN for a drawn path.
fn insp(s: &WalkSummary, f: fn(&skinbot_run::InspectionSummary) -> f64) -> f64 {
    s.inspection.as_ref().map_or(f64::NAN, f)
}

/// A walk's metric columns, after the case's.
const WALK_METRICS: &[WalkMetric] = &[
    ("coverage", |s| insp(s, |i| i.seen.coverage)),
    ("reachable_coverage", |s| {
        insp(s, |i| i.seen.reachable_coverage)
    }),
    ("overlap", |s| insp(s, |i| i.seen.overlap)),
    ("target_area_m2", |s| insp(s, |i| i.seen.target_area_m2)),
    ("covered_area_m2", |s| insp(s, |i| i.seen.covered_area_m2)),
    ("unreachable_area_m2", |s| {
        insp(s, |i| i.seen.unreachable_area_m2)
    }),
    ("owed_area_m2", |s| insp(s, |i| i.seen.owed_area_m2)),
    ("path_m", |s| insp(s, |i| i.path_m)),
    ("adhesion_margin_min", |s| s.adhesion_margin_min),
    ("static_margin_min", |s| {
        s.static_margin
            .iter()
            .map(|r| r.margin)
            .fold(f64::NAN, f64::min)
    }),
    ("clearance_min", |s| s.clearance_min),
    ("error_max_abs", |s| s.error_max_abs_m),
    ("distance_m", |s| s.distance_m),
    ("elapsed_s", |s| s.elapsed_s),
];

/// The metric columns, after the case's.
const F64_METRICS: &[Metric] = &[
    ("error_min_x", |s| s.error_min[0]),
    ("error_min_y", |s| s.error_min[1]),
    ("error_min_z", |s| s.error_min[2]),
    ("error_max_x", |s| s.error_max[0]),
    ("error_max_y", |s| s.error_max[1]),
    ("error_max_z", |s| s.error_max[2]),
    ("error_rms_x", |s| s.error_rms[0]),
    ("error_rms_y", |s| s.error_rms[1]),
    ("error_rms_z", |s| s.error_rms[2]),
    ("error_max_abs", |s| {
        s.error_min
            .iter()
            .chain(&s.error_max)
            .fold(0.0, |m, v| m.max(v.abs()))
    }),
    ("barrier_usage_max", |s| s.barrier_usage_max),
    ("torque_max_abs_r", |s| s.torque_max_abs[0]),
    ("torque_max_abs_s", |s| s.torque_max_abs[1]),
    ("torque_max_abs_p", |s| s.torque_max_abs[2]),
    ("torque_tv_r", |s| s.torque_total_variation[0]),
    ("torque_tv_s", |s| s.torque_total_variation[1]),
    ("torque_tv_p", |s| s.torque_total_variation[2]),
    ("torque_tv", |s| s.torque_total_variation.iter().sum()),
    ("approximation_error_rms_x", |s| {
        s.approximation_error_rms[0]
    }),
    ("approximation_error_rms_y", |s| {
        s.approximation_error_rms[1]
    }),
    ("approximation_error_rms_z", |s| {
        s.approximation_error_rms[2]
    }),
    ("adhesion_margin_min", |s| s.adhesion_margin_min),
    ("normal_force_min", |s| s.normal_force_min),
    ("normal_force_max", |s| s.normal_force_max),
    ("normal_force_tv", |s| s.normal_force_total_variation),
];

/// A TOML number as an f64 (NaN for anything else).
fn number(v: &Value) -> f64 {
    match v {
        Value::Float(f) => *f,
        Value::Integer(i) => *i as f64,
        _ => f64::NAN,
    }
}

/// The names of the columns besides the parameters'.
pub fn reserved() -> Vec<&'static str> {
    let mut r = vec!["case", "seed", "controller"];
    r.extend(F64_METRICS.iter().map(|(n, _)| *n));
    r.extend(WALK_METRICS.iter().map(|(n, _)| *n));
    r.extend([
        "adhesion_limit",
        "steps",
        "periods",
        "phases_planned",
        "completed",
        "within_barrier",
        "attached",
        "fault",
    ]);
    r
}

/// The sweep's cases are walks: its rows say so, or (none ran) its base scenario has a
/// `[mission]` or an `[inspection]`.
fn walks(sweep: &Sweep, rows: &[Row]) -> bool {
    match rows.iter().find_map(|r| r.outcome.as_ref().ok()) {
        Some(Ran::Walk(_)) => true,
        Some(Ran::Run(_)) => false,
        None => walk_sweep(sweep),
    }
}

/// Refuses a parameter whose name is a column of the results already ([`reserved`]), with the
/// sweep file's one-line message.
pub fn check_names(sweep: &Sweep) -> Result<(), Error> {
    let reserved = reserved();
    for (i, p) in sweep.parameters.iter().enumerate() {
        if reserved.contains(&p.name.as_str()) {
            return Err(Error::Input(format!(
                "{}: parameter[{i}].name: {:?} is a column of the results already (give the parameter its own name = \"...\")",
                sweep.file, p.name
            )));
        }
    }
    Ok(())
}

/// The sweep's base scenario is a mission's (it has a `[mission]` or an `[inspection]`):
/// its cases are walks, and its table a walk's.
pub fn walk_sweep(sweep: &Sweep) -> bool {
    toml::from_str::<toml::Table>(&sweep.scenario_text)
        .is_ok_and(|t| t.contains_key("mission") || t.contains_key("inspection"))
}

/// The shape of a value, for its columns: a number, an array of n numbers, or anything else.
fn shape(v: &Value) -> Option<usize> {
    match v {
        Value::Array(a)
            if a.iter()
                .all(|x| matches!(x, Value::Float(_) | Value::Integer(_))) =>
        {
            Some(a.len())
        }
        Value::Float(_) | Value::Integer(_) => Some(usize::MAX),
        _ => None,
    }
}

/// The parameter columns of `sweep`: name and the index of its parameter, and for an array
/// its component. From case 0's values, unless a grid's values differ in shape (a number and
/// a vector) or are not numbers, text or flags (tables, arrays of tables): then one text
/// column of each value as TOML writes it.
fn parameter_columns(
    sweep: &Sweep,
    first: &[Value],
) -> Vec<(String, usize, Option<usize>, Column)> {
    use skinbot_scenario::sweep::Source;
    let mut out = Vec::new();
    for (p, (param, v)) in sweep.parameters.iter().zip(first).enumerate() {
        let key = param.name.clone();
        let plain = matches!(v, Value::String(_) | Value::Boolean(_)) || shape(v).is_some();
        let same = match &param.source {
            Source::Grid(values) => {
                let s0 = values.first().map(shape);
                values.iter().all(|x| Some(shape(x)) == s0)
            }
            _ => true,
        };
        if !(plain && same) {
            out.push((key, p, None, Column::Str(Vec::new())));
            continue;
        }
        match v {
            Value::Array(items) => {
                for k in 0..items.len() {
                    out.push((format!("{key}[{k}]"), p, Some(k), Column::F64(Vec::new())));
                }
            }
            Value::String(_) => out.push((key, p, None, Column::Str(Vec::new()))),
            Value::Boolean(_) => out.push((key, p, None, Column::Bool(Vec::new()))),
            _ => out.push((key, p, None, Column::F64(Vec::new()))),
        }
    }
    out
}

/// The leading columns of every table: `case`, `seed`, `controller` and the parameters.
fn case_columns(sweep: &Sweep, rows: &[Row]) -> Table {
    let first = sweep.case(0).values;
    let mut params = parameter_columns(sweep, &first);
    let (mut case, mut seed, mut controller) = (Vec::new(), Vec::new(), Vec::new());
    for r in rows {
        case.push(r.case as i64);
        seed.push(sweep.seed as i64);
        controller.push(r.controller.to_string());
        for (_, p, k, col) in params.iter_mut() {
            let v = r.values.get(*p);
            let item = match (v, k) {
                (Some(Value::Array(items)), Some(k)) => items.get(*k),
                (v, _) => v,
            };
            match col {
                Column::F64(c) => c.push(item.map_or(f64::NAN, number)),
                Column::Str(c) => c.push(match item {
                    Some(Value::String(t)) => t.clone(),
                    Some(other) => other.to_string(),
                    None => String::new(),
                }),
                Column::Bool(c) => c.push(item.and_then(Value::as_bool).unwrap_or(false)),
                Column::I64(c) => c.push(0),
            }
        }
    }
    let mut t = Table::default();
    t.push("case", Column::I64(case));
    t.push("seed", Column::I64(seed));
    t.push("controller", Column::Str(controller));
    for (name, _, _, col) in params {
        t.push(&name, col);
    }
    t
}

/// Why a row has no metrics: its error, or a walk in a sweep of runs (or the other way).
fn no_metrics(outcome: &Result<Ran, String>) -> String {
    match outcome {
        Err(e) => format!("invalid scenario: {e}"),
        Ok(_) => "invalid scenario: its case is not of the sweep's kind (a run among walks or a walk among runs)".to_string(),
    }
}

/// The rows as a table: `case`, `seed`, `controller`, the parameters, then a run's columns
/// (`run_columns`) or a mission sweep's (`walk_columns`).
pub fn table(sweep: &Sweep, rows: &[Row]) -> Table {
    let mut t = case_columns(sweep, rows);
    if walks(sweep, rows) {
        walk_columns(&mut t, rows);
    } else {
        run_columns(&mut t, rows);
    }
    t
}

/// A mission sweep's columns: the walk's metrics, `adhesion_limit`, `steps` (the phases
/// walked), `phases_planned`, `completed`, `attached`, `fault`.
fn walk_columns(t: &mut Table, rows: &[Row]) {
    let mut metrics: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); WALK_METRICS.len()];
    let (mut limit, mut steps, mut planned) = (Vec::new(), Vec::new(), Vec::new());
    let (mut completed, mut attached, mut fault) = (Vec::new(), Vec::new(), Vec::new());
    for r in rows {
        let Ok(Ran::Walk(s)) = &r.outcome else {
            metrics.iter_mut().for_each(|m| m.push(f64::NAN));
            limit.push(String::new());
            steps.push(0);
            planned.push(0);
            completed.push(false);
            attached.push(false);
            fault.push(no_metrics(&r.outcome));
            continue;
        };
        for (m, (_, f)) in metrics.iter_mut().zip(WALK_METRICS) {
            m.push(f(s));
        }
        limit.push(s.adhesion_limit.to_string());
        steps.push(s.steps as i64);
        planned.push(s.phases_planned as i64);
        completed.push(s.completed);
        attached.push(s.adhesion_margin_min > 0.0);
        fault.push(s.fault.clone().unwrap_or_default());
    }
    for ((name, _), m) in WALK_METRICS.iter().zip(metrics) {
        t.push(name, Column::F64(m));
    }
    t.push("adhesion_limit", Column::Str(limit));
    t.push("steps", Column::I64(steps));
    t.push("phases_planned", Column::I64(planned));
    t.push("completed", Column::Bool(completed));
    t.push("attached", Column::Bool(attached));
    t.push("fault", Column::Str(fault));
}

/// A run sweep's columns: the metrics, `adhesion_limit`, `periods` (the control periods
/// run), `completed`, `within_barrier`, `attached`, `fault`.
fn run_columns(t: &mut Table, rows: &[Row]) {
    let mut metrics: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len()); F64_METRICS.len()];
    let (mut limit, mut periods, mut completed) = (Vec::new(), Vec::new(), Vec::new());
    let (mut within, mut attached, mut fault) = (Vec::new(), Vec::new(), Vec::new());
    for r in rows {
        let Ok(Ran::Run(s)) = &r.outcome else {
            metrics.iter_mut().for_each(|m| m.push(f64::NAN));
            limit.push(String::new());
            periods.push(0);
            completed.push(false);
            within.push(false);
            attached.push(false);
            fault.push(no_metrics(&r.outcome));
            continue;
        };
        for (m, (_, f)) in metrics.iter_mut().zip(F64_METRICS) {
            m.push(f(s));
        }
        limit.push(s.adhesion_limit.to_string());
        periods.push(s.periods as i64);
        completed.push(s.completed);
        within.push(s.barrier_violations == 0);
        attached.push(s.adhesion_margin_min > 0.0);
        fault.push(
            s.faults
                .first()
                .map_or(String::new(), |f| f.message.clone()),
        );
    }
    for ((name, _), m) in F64_METRICS.iter().zip(metrics) {
        t.push(name, Column::F64(m));
    }
    t.push("adhesion_limit", Column::Str(limit));
    t.push("periods", Column::I64(periods));
    t.push("completed", Column::Bool(completed));
    t.push("within_barrier", Column::Bool(within));
    t.push("attached", Column::Bool(attached));
    t.push("fault", Column::Str(fault));
}

/// The value at fraction `q` of the sorted `v` (nearest rank); NaN for none.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (q * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[rank.min(sorted.len()) - 1]
}

/// The text column `name` of `t` (empty when there is none).
fn texts<'t>(t: &'t Table, name: &str) -> &'t [String] {
    match t.column(name) {
        Some(Column::Str(v)) => v,
        _ => &[],
    }
}

/// The flag column `name` of `t` (empty when there is none).
fn flags<'t>(t: &'t Table, name: &str) -> &'t [bool] {
    match t.column(name) {
        Some(Column::Bool(v)) => v,
        _ => &[],
    }
}

/// p5, p50, p95 and the extreme (the min when `low_is_bad`, else the max) of the finite
/// values of the metric `name` over `rows`.
fn stats(t: &Table, rows: &[usize], name: &str, low_is_bad: bool) -> Json {
    let col = t.f64s(name);
    let mut v: Vec<f64> = rows
        .iter()
        .filter_map(|r| col.get(*r).copied())
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    let extreme = if low_is_bad {
        v.first().copied().unwrap_or(f64::NAN)
    } else {
        v.last().copied().unwrap_or(f64::NAN)
    };
    json!({
        "p5": percentile(&v, 0.05),
        "p50": percentile(&v, 0.50),
        "p95": percentile(&v, 0.95),
        if low_is_bad { "min" } else { "max" }: extreme,
    })
}

/// The totals of the rows `rows` of `t` (one controller's): cases, invalid cases, the pass
/// rates and the key metrics', a run's or a walk's.
fn entry(t: &Table, rows: &[usize]) -> Json {
    let (done, within, attached) = (
        flags(t, "completed"),
        flags(t, "within_barrier"),
        flags(t, "attached"),
    );
    let faults = texts(t, "fault");
    let n = rows.len();
    let count = |f: &[bool]| rows.iter().filter(|r| f.get(**r) == Some(&true)).count();
    // a walk's table has no barrier column: its pass is completed and attached
    let passes: Vec<&[bool]> = [done, within, attached]
        .into_iter()
        .filter(|f| !f.is_empty())
        .collect();
    let pass = rows
        .iter()
        .filter(|r| passes.iter().all(|f| f.get(**r) == Some(&true)))
        .count();
    let invalid = rows
        .iter()
        .filter(|r| {
            faults
                .get(**r)
                .is_some_and(|f| f.starts_with("invalid scenario"))
        })
        .count();
    let rate = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let stats = |name: &str, low_is_bad: bool| stats(t, rows, name, low_is_bad);
    let mut entry = json!({
        "cases": n,
        "invalid": invalid,
        "completed": rate(count(done)),
        "attached": rate(count(attached)),
        "pass": rate(pass),
        "error_max_abs_m": stats("error_max_abs", false),
        "adhesion_margin_min": stats("adhesion_margin_min", true),
    });
    if t.column("within_barrier").is_some() {
        entry["within_barrier"] = json!(rate(count(within)));
        entry["torque_tv_nm"] = stats("torque_tv", false);
        entry["barrier_usage_max"] = stats("barrier_usage_max", false);
    } else {
        entry["coverage"] = stats("coverage", true);
        entry["reachable_coverage"] = stats("reachable_coverage", true);
        entry["static_margin_min"] = stats("static_margin_min", true);
    }
    entry
}

/// The totals of `t`, per controller: cases, the pass rates (completed, within ±b, attached,
/// all three), and p5 / p50 / p95 and the extreme of the key metrics.
pub fn totals(t: &Table) -> Json {
    let who = texts(t, "controller");
    let mut controllers: Vec<&String> = Vec::new();
    for c in who {
        if !controllers.contains(&c) {
            controllers.push(c);
        }
    }
    let mut out = serde_json::Map::new();
    for c in controllers {
        let rows: Vec<usize> = (0..t.rows()).filter(|r| who.get(*r) == Some(c)).collect();
        out.insert(c.clone(), entry(t, &rows));
    }
    Json::Object(out)
}

#[cfg(test)]
mod tests;
