//! The sweep file's format (what serde reads) and the validation of its parameters.

use serde::Deserialize;
use std::path::PathBuf;
use toml::{Table, Value};

use rand_distr::{LogNormal, Normal, Uniform};

use super::{get, number, Parameter, Source, MAX_CASES};
use crate::Override;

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

/// A parameter of the sweep file, validated; errors are (field, message).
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

pub(super) fn parameter(
    p: &RawParameter,
    base: &Table,
    at: &dyn Fn(&str) -> String,
) -> Result<Parameter, (String, String)> {
    let keys = match (&p.key, &p.keys) {
        (Some(k), None) => vec![k.clone()],
        (None, Some(ks)) if !ks.is_empty() => ks.clone(),
        (None, Some(_)) => return Err((at(".keys"), "[]: name at least one key".into())),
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
    let finite = |f: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err((at(f), format!("{v}: must be finite")))
        }
    };
    let source = if let Some(v) = &p.values {
        if v.is_empty() {
            return Err((at(".values"), "[]: give at least one value".into()));
        }
        Source::Grid(v.clone())
    } else if let Some(r) = p.range {
        let (a, b) = (
            finite(".range.start", r.start)?,
            finite(".range.stop", r.stop)?,
        );
        if r.steps < 1 {
            return Err((
                at(".range.steps"),
                format!("{}: an empty range; must be at least 1", r.steps),
            ));
        }
        if r.steps as u64 > MAX_CASES {
            return Err((
                at(".range.steps"),
                format!("{}: at most {MAX_CASES}", r.steps),
            ));
        }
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
        Source::Grid(values)
    } else if let Some(u) = p.uniform {
        let (lo, hi) = (
            finite(".uniform.low", u.low)?,
            finite(".uniform.high", u.high)?,
        );
        let d = Uniform::new(lo, hi).map_err(|_| {
            (
                at(".uniform"),
                format!("low = {lo}, high = {hi}: must have low < high"),
            )
        })?;
        Source::Uniform(d, lo, hi)
    } else if let Some(n) = p.normal {
        let mean = finite(".normal.mean", n.mean)?;
        let std = finite(".normal.std", n.std)?;
        if std <= 0.0 {
            return Err((at(".normal.std"), format!("{std}: must be > 0")));
        }
        let lo = n.low.unwrap_or(f64::NEG_INFINITY);
        let hi = n.high.unwrap_or(f64::INFINITY);
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err((
                at(".normal"),
                format!("low = {lo}, high = {hi}: the truncation must have low < high"),
            ));
        }
        // a window the redrawing finds in reasonable time: 0.1% of the probability at least
        // (100 000 draws then miss it with probability e^-100)
        let mass = normal_cdf((hi - mean) / std) - normal_cdf((lo - mean) / std);
        if mass < 1e-3 {
            return Err((
                at(".normal"),
                format!(
                    "low = {lo}, high = {hi}: the window holds {mass:.1e} of N({mean}, {std}), at least 0.001 is needed (it is redrawn until inside)"
                ),
            ));
        }
        let d = Normal::new(mean, std).map_err(|e| (at(".normal"), e.to_string()))?;
        Source::Normal(d, lo, hi)
    } else if let Some(l) = p.lognormal {
        let mu = finite(".lognormal.mu", l.mu)?;
        let sigma = finite(".lognormal.sigma", l.sigma)?;
        if sigma <= 0.0 {
            return Err((at(".lognormal.sigma"), format!("{sigma}: must be > 0")));
        }
        let d = LogNormal::new(mu, sigma).map_err(|e| (at(".lognormal"), e.to_string()))?;
        Source::LogNormal(d)
    } else {
        return Err((at(""), "no values".into()));
    };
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
    if p.scale {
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
        if let Source::Grid(v) = &source {
            if let Some(bad) = v.iter().find(|v| number(v).is_none()) {
                return Err((at(".values"), format!("{bad}: scale = true needs numbers")));
            }
        }
    }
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
