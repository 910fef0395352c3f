//! The sweep file's format (what serde reads) and the validation of its parameters, its
//! controllers and its samples: their values by the core's rule book
//! (`skinbot_core::validate`), their form here.

use serde::Deserialize;
use std::path::PathBuf;
use toml::{Table, Value};

use rand_distr::{LogNormal, Normal, Uniform};
use skinbot_core::validate::{check, check_count, Limit};
use skinbot_core::ParamError;

use super::{get, number, Parameter, Source, SweepError, MAX_CASES};
use crate::Override;
use skinbot_sim::controller::ControllerKind;

/// A sweep file, as read.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweep {
    pub(super) scenario: PathBuf,
    #[serde(default)]
    pub(super) description: String,
    #[serde(default)]
    pub(super) controllers: Option<Vec<String>>,
    #[serde(default)]
    pub(super) samples: Option<i64>,
    #[serde(default)]
    pub(super) seed: u64,
    #[serde(default)]
    pub(super) set: Vec<String>,
    #[serde(default)]
    pub(super) parameter: Vec<RawParameter>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(super) struct RawParameter {
    name: Option<String>,
    key: Option<String>,
    keys: Option<Vec<String>>,
    values: Option<Vec<Value>>,
    range: Option<RawRange>,
    uniform: Option<RawUniform>,
    normal: Option<RawNormal>,
    lognormal: Option<RawLogNormal>,
    #[serde(default)]
    scale: bool,
    #[serde(default = "yes")]
    per_component: bool,
}

/// `per_component`'s default.
fn yes() -> bool {
    true
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct RawRange {
    start: f64,
    stop: f64,
    steps: i64,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct RawUniform {
    low: f64,
    high: f64,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct RawNormal {
    mean: f64,
    std: f64,
    low: Option<f64>,
    high: Option<f64>,
}

#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct RawLogNormal {
    mu: f64,
    sigma: f64,
}

/// Φ(z), the standard normal's CDF, to 1.5e-7 (Abramowitz & Stegun 7.1.26 for erfc).
fn normal_cdf(z: f64) -> f64 {
    if z.is_infinite() {
        return if z > 0.0 { 1.0 } else { 0.0 };
    }
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-x * x).exp();
    if z >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// A refusal of the sweep file: the field (its TOML path) and what is wrong.
pub(super) type Refusal = (String, String);

/// A value of `table` refused by the rule book: its field (the table, "" for the file's top
/// level, then the error's parameter and index: `parameter[2].normal` gives
/// `parameter[2].normal.std`) and the rule book's words for the value and the limit.
pub(super) fn refused(table: &str, e: ParamError) -> Refusal {
    let mut path = match table {
        "" => e.param.to_string(),
        _ => format!("{table}.{}", e.param),
    };
    let mut message = String::new();
    // writing to a String cannot fail
    let _ = e.write_index(&mut path);
    let _ = e.write_value_and_limit(&mut message, "");
    (path, message)
}

/// The values of a `range`: `steps` of them from `start` to `stop`, both included.
fn range(r: RawRange) -> Result<Source, ParamError> {
    let a = check("start", r.start, Limit::Finite)?;
    let b = check("stop", r.stop, Limit::Finite)?;
    let steps = Limit::Integer {
        lo: 1,
        hi: MAX_CASES,
    };
    check("steps", r.steps as f64, steps)?;
    let n = r.steps as usize;
    let values = (0..n)
        .map(|i| {
            let f = if n == 1 {
                0.0
            } else {
                i as f64 / (n - 1) as f64
            };
            Value::Float(a + (b - a) * f)
        })
        .collect();
    Ok(Source::Grid(values))
}

/// U[low, high) of `table`: both finite, low < high (and high − low finite: a wider span
/// the distribution refuses itself, in its own words).
fn uniform(u: RawUniform, table: &str) -> Result<Source, Refusal> {
    let lo = check("low", u.low, Limit::Finite).map_err(|e| refused(table, e))?;
    let hi = check("high", u.high, Limit::Above(lo)).map_err(|e| refused(table, e))?;
    let d = Uniform::new(lo, hi)
        .map_err(|e| (table.to_string(), format!("low = {lo}, high = {hi}: {e}")))?;
    Ok(Source::Uniform(d, lo, hi))
}

/// N(mean, std) of `table` truncated to [low, high]: mean finite, std > 0, the bounds finite
/// when given and low < high, and a window that holds at least 0.1% of the probability.
fn normal(n: RawNormal, table: &str) -> Result<Source, Refusal> {
    let value = |e| refused(table, e);
    let mean = check("mean", n.mean, Limit::Finite).map_err(value)?;
    let std = check("std", n.std, Limit::POSITIVE).map_err(value)?;
    // -inf below and +inf above are no truncation on that side, as when left out
    let low = n.low.filter(|v| *v != f64::NEG_INFINITY);
    let high = n.high.filter(|v| *v != f64::INFINITY);
    let lo = match low {
        Some(v) => check("low", v, Limit::Finite).map_err(value)?,
        None => f64::NEG_INFINITY,
    };
    let hi = match high {
        Some(v) if low.is_some() => check("high", v, Limit::Above(lo)).map_err(value)?,
        Some(v) => check("high", v, Limit::Finite).map_err(value)?,
        None => f64::INFINITY,
    };
    // a window the redrawing finds in reasonable time: 0.1% of the probability at least
    // (100 000 draws then miss it with probability e^-100)
    let mass = normal_cdf((hi - mean) / std) - normal_cdf((lo - mean) / std);
    if mass < 1e-3 {
        return Err((
            table.to_string(),
            format!(
                "low = {lo}, high = {hi}: the window holds {mass:.1e} of N({mean}, {std}), at least 0.001 is needed (it is redrawn until inside)"
            ),
        ));
    }
    let d = Normal::new(mean, std).map_err(|e| (table.to_string(), e.to_string()))?;
    Ok(Source::Normal(d, lo, hi))
}

/// exp of N(mu, sigma) of `table`: mu finite, sigma > 0.
fn lognormal(l: RawLogNormal, table: &str) -> Result<Source, Refusal> {
    let mu = check("mu", l.mu, Limit::Finite).map_err(|e| refused(table, e))?;
    let sigma = check("sigma", l.sigma, Limit::POSITIVE).map_err(|e| refused(table, e))?;
    let d = LogNormal::new(mu, sigma).map_err(|e| (table.to_string(), e.to_string()))?;
    Ok(Source::LogNormal(d))
}

/// The keys a parameter sets: `key`, or the non-empty `keys`, each a key path.
fn keys(p: &RawParameter, at: &dyn Fn(&str) -> String) -> Result<Vec<String>, Refusal> {
    let keys = match (&p.key, &p.keys) {
        (Some(k), None) => vec![k.clone()],
        (None, Some(ks)) => {
            check_count("keys", ks.len(), 1, u32::MAX).map_err(|e| refused(&at(""), e))?;
            ks.clone()
        }
        (Some(_), Some(_)) => return Err((at(""), "give key or keys, not both".into())),
        (None, None) => {
            return Err((
                at(""),
                "needs key = \"table.field\" (or keys = [...])".into(),
            ))
        }
    };
    for (i, k) in keys.iter().enumerate() {
        Override::key(k).map_err(|m| (at(&format!(".keys[{i}]")), m))?;
    }
    Ok(keys)
}

/// Where a parameter's values come from: exactly one of values, range, uniform, normal,
/// lognormal.
fn source(p: &RawParameter, at: &dyn Fn(&str) -> String) -> Result<Source, Refusal> {
    let given = [
        p.values.is_some(),
        p.range.is_some(),
        p.uniform.is_some(),
        p.normal.is_some(),
        p.lognormal.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err((
            at(""),
            "give exactly one of values, range, uniform, normal, lognormal".into(),
        ));
    }
    if let Some(v) = &p.values {
        check_count("values", v.len(), 1, u32::MAX).map_err(|e| refused(&at(""), e))?;
        Ok(Source::Grid(v.clone()))
    } else if let Some(r) = p.range {
        range(r).map_err(|e| refused(&at(".range"), e))
    } else if let Some(u) = p.uniform {
        uniform(u, &at(".uniform"))
    } else if let Some(n) = p.normal {
        normal(n, &at(".normal"))
    } else if let Some(l) = p.lognormal {
        lognormal(l, &at(".lognormal"))
    } else {
        Err((at(""), "no values".into()))
    }
}

/// Every key has the same shape in the base scenario (one value sets them all), and with
/// `scale` a number (or an array of numbers) there, and the grid's values numbers.
fn check_keys(
    p: &RawParameter,
    keys: &[String],
    source: &Source,
    base: &Table,
    at: &dyn Fn(&str) -> String,
) -> Result<(), Refusal> {
    let shape = |k: &str| match get(base, k) {
        Some(Value::Array(a)) => Some(a.len()),
        _ => None,
    };
    if let Some(i) = keys.iter().position(|k| shape(k) != shape(&keys[0])) {
        return Err((
            at(&format!(".keys[{i}]")),
            format!(
                "{} has another shape than {} in the base scenario: one value cannot set both",
                keys[i], keys[0]
            ),
        ));
    }
    if !p.scale {
        return Ok(());
    }
    for (i, k) in keys.iter().enumerate() {
        let ok = match get(base, k) {
            Some(Value::Array(items)) => items.iter().all(|v| number(v).is_some()),
            Some(v) => number(v).is_some(),
            None => false,
        };
        if !ok {
            return Err((
                at(&format!(".keys[{i}]")),
                format!("scale = true needs a number (or an array of numbers) at {k} in the base scenario; write it there"),
            ));
        }
    }
    if let Source::Grid(v) = source {
        if let Some(bad) = v.iter().find(|v| number(v).is_none()) {
            return Err((at(".values"), format!("{bad}: scale = true needs numbers")));
        }
    }
    Ok(())
}

/// A parameter of the sweep file, validated; errors are (field, message).
fn parameter(
    p: &RawParameter,
    base: &Table,
    at: &dyn Fn(&str) -> String,
) -> Result<Parameter, Refusal> {
    let keys = keys(p, at)?;
    let source = source(p, at)?;
    check_keys(p, &keys, &source, base, at)?;
    let name = match &p.name {
        Some(n) if n.trim().is_empty() => {
            return Err((at(".name"), "\"\": must not be empty".into()))
        }
        Some(n) => n.clone(),
        None if p.scale => format!("{}_scale", keys[0]),
        None => keys[0].clone(),
    };
    Ok(Parameter {
        name,
        keys,
        source,
        scale: p.scale,
        per_component: p.per_component,
    })
}

/// The controllers of `names`, each once (the base scenario's `kind` without a list).
pub(super) fn controllers(
    names: Option<&[String]>,
    kind: ControllerKind,
    file: &str,
) -> Result<Vec<ControllerKind>, SweepError> {
    let Some(list) = names else {
        return Ok(vec![kind]);
    };
    if list.is_empty() {
        return Err(SweepError::new(
            file,
            "controllers",
            "[]: name at least one of blf-fuzzy, smc".into(),
        ));
    }
    let mut out = Vec::new();
    for (i, name) in list.iter().enumerate() {
        let field = format!("controllers[{i}]");
        let k = ControllerKind::from_name(name).ok_or_else(|| {
            SweepError::new(file, &field, format!("{name:?}: must be blf-fuzzy or smc"))
        })?;
        if out.contains(&k) {
            return Err(SweepError::new(
                file,
                &field,
                format!("{name:?} is named twice"),
            ));
        }
        out.push(k);
    }
    Ok(out)
}

/// The parameters of `raw` on the base tree `base`: each well formed, each key set by one
/// parameter only and never `controller.kind`, each name its own.
pub(super) fn parameters(
    raw: &[RawParameter],
    base: &Table,
    file: &str,
) -> Result<Vec<Parameter>, SweepError> {
    let bad = |field: &str, message: String| SweepError::new(file, field, message);
    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, p) in raw.iter().enumerate() {
        let at = |f: &str| format!("parameter[{i}]{f}");
        let p = parameter(p, base, &at).map_err(|(f, m)| bad(&f, m))?;
        for (k, key) in p.keys.iter().enumerate() {
            if key == "controller.kind" {
                return Err(bad(
                    &at(&format!(".keys[{k}]")),
                    "controller.kind: a sweep runs each case with each of its `controllers` (name them there)".into(),
                ));
            }
            let overlaps = |a: &str, b: &str| {
                a == b || a.starts_with(&format!("{b}.")) || b.starts_with(&format!("{a}."))
            };
            if let Some(j) = parameters
                .iter()
                .position(|q| q.keys.iter().any(|o| overlaps(o, key)))
            {
                return Err(bad(
                    &at(&format!(".keys[{k}]")),
                    format!("{key} is set by parameter[{j}] too: one key, one parameter"),
                ));
            }
        }
        if let Some(j) = parameters.iter().position(|q| q.name == p.name) {
            return Err(bad(
                &at(".name"),
                format!(
                    "{:?} is parameter[{j}]'s name too: each column needs its own",
                    p.name
                ),
            ));
        }
        parameters.push(p);
    }
    Ok(parameters)
}

/// The Monte Carlo draws per grid point: 1 unless given, and more than 1 only with a random
/// parameter to draw.
pub(super) fn samples(
    given: Option<i64>,
    parameters: &[Parameter],
    file: &str,
) -> Result<u64, SweepError> {
    let Some(n) = given else {
        return Ok(1);
    };
    let allowed = Limit::Integer {
        lo: 1,
        hi: MAX_CASES,
    };
    check("samples", n as f64, allowed).map_err(|e| {
        let (field, message) = refused("", e);
        SweepError::new(file, &field, message)
    })?;
    let any_random = parameters
        .iter()
        .any(|p| !matches!(p.source, Source::Grid(_)));
    if n > 1 && !any_random {
        return Err(SweepError::new(
            file,
            "samples",
            format!("{n}: more than 1 needs a random parameter (uniform, normal, lognormal): the draws would be identical"),
        ));
    }
    Ok(n as u64)
}
