//! Sweeps: a base scenario and, per parameter (any scenario key path), a grid or a
//! distribution; the cases enumerated deterministically, each one's parameters a function of
//! (seed, case index) alone (a ChaCha8 stream per case), so a case is the same whichever
//! thread, process or cluster node runs it.
//!
//! Cases: every combination of the grid parameters (the first varies slowest) times
//! `samples` Monte Carlo draws of the random ones. A parameter's value replaces the base
//! scenario's at its key, or with `scale = true` multiplies it (element by element for a
//! vector); a random parameter on a vector draws each component (`per_component = true`, the
//! default) or one value for all.

use std::path::{Path, PathBuf};

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, LogNormal, Normal, Uniform};
use toml::{Table, Value};

use crate::{Override, Scenario, ScenarioError};
use skinbot_sim::controller::ControllerKind;

/// Most cases a sweep may have (each is one run per controller).
pub const MAX_CASES: u64 = 10_000_000;
/// Most draws of a truncated normal before it gives up (the truncation is then too tight).
const MAX_REJECTIONS: u32 = 100_000;

/// How a parameter's values come.
#[derive(Clone, Debug)]
pub enum Source {
    /// A grid axis: these values, in order.
    Grid(Vec<Value>),
    /// Uniform on [low, high).
    Uniform(Uniform<f64>, f64, f64),
    /// Normal (mean, std), redrawn until within [low, high].
    Normal(Normal<f64>, f64, f64),
    /// exp of a normal (μ, σ).
    LogNormal(LogNormal<f64>),
}

/// One swept parameter.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Its name in the results: `name`, or its first key (with `_scale` after it when the
    /// value is a factor).
    pub name: String,
    /// The scenario keys it sets (each to the same value, or each scaled by the same factor).
    pub keys: Vec<String>,
    /// Its values.
    pub source: Source,
    /// The value multiplies the base scenario's.
    pub scale: bool,
    /// A random value on a vector is drawn per component.
    pub per_component: bool,
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file as given.
    pub file: String,
    /// The sweep file's text.
    pub source: String,
    /// Its description.
    pub description: String,
    /// The base scenario's path and text.
    pub scenario_path: PathBuf,
    /// The base scenario's text.
    pub scenario_text: String,
    /// The overrides applied to every case first (`set`).
    pub fixed: Vec<Override>,
    /// The controllers each case runs with.
    pub controllers: Vec<ControllerKind>,
    /// Monte Carlo draws per grid point.
    pub samples: u64,
    /// The seed.
    pub seed: u64,
    /// The parameters.
    pub parameters: Vec<Parameter>,
    /// The base tree (the scenario with `set` applied): the base values of `scale`.
    base: Table,
}

/// A sweep file refused, one line naming the file, the field and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct SweepError {
    /// The sweep file.
    pub file: String,
    /// The field (`parameter[2].normal.std`).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// One case: its index and the overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// Index, from 0.
    pub index: u64,
    /// The parameters' values, in parameter order (one per parameter: a number, a string or
    /// an array; for `scale`, the factor).
    pub values: Vec<Value>,
    /// The overrides: the sweep's `set`, then each parameter's keys.
    pub overrides: Vec<Override>,
}

/// The value at the dotted key path `key` of `tree` (a number indexes an array).
fn get<'a>(tree: &'a Table, key: &str) -> Option<&'a Value> {
    let mut segs = key.split('.');
    let mut node = tree.get(segs.next()?)?;
    for s in segs {
        node = match node {
            Value::Table(t) => t.get(s)?,
            Value::Array(a) => a.get(s.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(node)
}

/// A TOML number as an f64.
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl SweepError {
    /// The refusal of `field` of the sweep file `file`.
    fn new(file: &str, field: &str, message: String) -> Self {
        SweepError {
            file: file.to_string(),
            field: field.to_string(),
            message,
        }
    }
}

impl Sweep {
    /// Reads and validates a sweep file: its base scenario (a path relative to the sweep
    /// file) must load with `set` applied, every parameter must be well formed, and case 0
    /// and every grid value must make a valid scenario.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let file = path.display().to_string();
        let bad = |field: &str, message: String| SweepError::new(&file, field, message);
        let (_, text) = crate::read_file(path).map_err(|e| bad("(file)", e.to_string()))?;
        let raw: RawSweep = crate::parse_text(&text, &file).map_err(|e| match e {
            ScenarioError::Parse { path, message, .. } => bad(&path, message),
            other => bad("(file)", other.to_string()),
        })?;
        let base_dir = path.parent().unwrap_or(Path::new("."));
        let scenario_path = base_dir.join(&raw.scenario);
        let (_, scenario_text) =
            crate::read_file(&scenario_path).map_err(|e| bad("scenario", e.to_string()))?;
        let mut fixed = Vec::new();
        for (i, s) in raw.set.iter().enumerate() {
            fixed.push(Override::parse(s).map_err(|m| bad(&format!("set[{i}]"), m))?);
        }
        let scen_file = scenario_path.display().to_string();
        let scenario = Scenario::from_toml_with(&scenario_text, &scen_file, &fixed)
            .map_err(|e| bad("scenario", e.to_string()))?;
        let controllers = controllers(raw.controllers.as_deref(), scenario.kind(), &file)?;
        let mut base: Table = scenario_text
            .parse()
            .map_err(|e: toml::de::Error| bad("scenario", e.message().to_string()))?;
        crate::apply_overrides(&mut base, &fixed, &scen_file)
            .map_err(|e| bad("set", e.to_string()))?;
        let parameters = parameters(&raw.parameter, &base, &file)?;
        let samples = samples(raw.samples, &parameters, &file)?;
        let sweep = Sweep {
            file: file.clone(),
            source: text,
            description: raw.description,
            scenario_path,
            scenario_text,
            fixed,
            controllers,
            samples,
            seed: raw.seed,
            parameters,
            base,
        };
        sweep.check_size()?;
        sweep.check_probes()?;
        Ok(sweep)
    }

    /// At most [`MAX_CASES`] cases: the grid's points, and those times the samples.
    fn check_size(&self) -> Result<(), SweepError> {
        let grid = self
            .parameters
            .iter()
            .try_fold(1u64, |n, p| match &p.source {
                Source::Grid(v) => n.checked_mul(v.len() as u64).filter(|n| *n <= MAX_CASES),
                _ => Some(n),
            })
            .ok_or_else(|| {
                SweepError::new(
                    &self.file,
                    "parameter",
                    format!("the grid axes make more than {MAX_CASES} points, the most cases a sweep may have"),
                )
            })?;
        let samples = self.samples;
        if grid.checked_mul(samples).is_none_or(|n| n > MAX_CASES) {
            return Err(SweepError::new(
                &self.file,
                "samples",
                format!("{samples}: {grid} grid point(s) × {samples} samples make more than {MAX_CASES} cases"),
            ));
        }
        Ok(())
    }

    /// Case 0, and every value of every grid axis, make valid scenarios (with sample 0's
    /// draws, which every grid point shares).
    fn check_probes(&self) -> Result<(), SweepError> {
        let mut probes = vec![0u64];
        let mut stride = self.samples;
        for p in self.parameters.iter().rev() {
            if let Source::Grid(v) = &p.source {
                for j in 1..v.len() as u64 {
                    probes.push(j * stride);
                }
                stride *= v.len() as u64;
            }
        }
        for i in probes {
            let case = self.case(i);
            self.scenario(&case).map_err(|e| {
                SweepError::new(
                    &self.file,
                    "parameter",
                    format!("case {i} ({}) is not a valid scenario: {e}", case.shown()),
                )
            })?;
        }
        Ok(())
    }

    /// The number of grid points (1 without a grid parameter).
    pub fn grid_points(&self) -> u64 {
        self.parameters
            .iter()
            .map(|p| match &p.source {
                Source::Grid(v) => v.len() as u64,
                _ => 1,
            })
            .product()
    }

    /// The number of cases: grid points × samples.
    pub fn cases(&self) -> u64 {
        self.grid_points() * self.samples
    }

    /// Case `index` (< [`Sweep::cases`]): a function of the seed and the index alone. Its
    /// draws are those of sample `index mod samples`, the same at every grid point (common
    /// random numbers: the grid's points are compared on the same plants).
    pub fn case(&self, index: u64) -> Case {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index % self.samples);
        // the grid point: the first grid parameter varies slowest
        let mut rest = index / self.samples;
        let sizes: Vec<u64> = self
            .parameters
            .iter()
            .map(|p| match &p.source {
                Source::Grid(v) => v.len() as u64,
                _ => 1,
            })
            .collect();
        let mut at = vec![0u64; sizes.len()];
        for (slot, size) in at.iter_mut().zip(&sizes).rev() {
            *slot = rest % size;
            rest /= size;
        }
        let mut values = Vec::with_capacity(self.parameters.len());
        let mut overrides = self.fixed.clone();
        for (p, j) in self.parameters.iter().zip(at) {
            let shape = p.keys.first().and_then(|k| get(&self.base, k));
            let v = p.draw(shape, j, &mut rng);
            for k in &p.keys {
                let base = get(&self.base, k);
                let value = if p.scale {
                    scaled(base, &v)
                } else {
                    broadcast(base, &v)
                };
                overrides.push(Override {
                    key: k.clone(),
                    value,
                });
            }
            values.push(v);
        }
        Case {
            index,
            values,
            overrides,
        }
    }

    /// The scenario of `case`.
    pub fn scenario(&self, case: &Case) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_with(
            &self.scenario_text,
            &self.scenario_path.display().to_string(),
            &case.overrides,
        )
    }
}

impl Case {
    /// `key=value ...` of its parameters.
    pub fn shown(&self) -> String {
        self.overrides
            .iter()
            .map(Override::shown)
            .collect::<Vec<_>>()
            .join(" ")
    }
}

impl Parameter {
    /// Its value at grid index `j` (grid) or drawn from `rng` (random; per component of the
    /// base value `shape` when it is an array): the value, or for `scale` the factor.
    fn draw(&self, shape: Option<&Value>, j: u64, rng: &mut ChaCha8Rng) -> Value {
        let mut draw = || match &self.source {
            Source::Grid(_) => 0.0,
            Source::Uniform(u, _, _) => u.sample(rng),
            Source::Normal(n, lo, hi) => {
                let mut x = n.sample(rng);
                let mut tries = 0;
                while !(x >= *lo && x <= *hi) && tries < MAX_REJECTIONS {
                    x = n.sample(rng);
                    tries += 1;
                }
                x.clamp(*lo, *hi)
            }
            Source::LogNormal(l) => l.sample(rng),
        };
        match &self.source {
            Source::Grid(v) => v.get(j as usize).cloned().unwrap_or(Value::Float(0.0)),
            _ => match shape {
                Some(Value::Array(items)) if self.per_component => {
                    Value::Array(items.iter().map(|_| Value::Float(draw())).collect())
                }
                _ => Value::Float(draw()),
            },
        }
    }
}

/// `value` in the shape of `base`: a number where the base has an array of numbers fills it
/// (`controller.blf.k1 = 8` is k1 = [8, 8, 8]); anything else as it is.
fn broadcast(base: Option<&Value>, value: &Value) -> Value {
    match (base, number(value)) {
        (Some(Value::Array(b)), Some(x)) if b.iter().all(|v| number(v).is_some()) => {
            Value::Array(b.iter().map(|b| like(b, x)).collect())
        }
        (Some(b), Some(x)) => like(b, x),
        _ => value.clone(),
    }
}

/// `x` as a value of `base`'s kind: an integer where the base is one and `x` is whole (a
/// `range` over `simulation.control_rate_hz`), a float otherwise.
fn like(base: &Value, x: f64) -> Value {
    match base {
        Value::Integer(_) if x.fract() == 0.0 && x.abs() < 9.0e15 => Value::Integer(x as i64),
        _ => Value::Float(x),
    }
}

/// `base` × `factor`, element by element (a scalar factor scales every element).
fn scaled(base: Option<&Value>, factor: &Value) -> Value {
    let f = |i: usize| match factor {
        Value::Array(a) => a.get(i).and_then(number).unwrap_or(f64::NAN),
        v => number(v).unwrap_or(f64::NAN),
    };
    match base {
        Some(Value::Array(b)) => Value::Array(
            b.iter()
                .enumerate()
                .map(|(i, b)| like(b, number(b).unwrap_or(f64::NAN) * f(i)))
                .collect(),
        ),
        Some(b) => like(b, number(b).unwrap_or(f64::NAN) * f(0)),
        None => factor.clone(),
    }
}

mod file;
use file::{controllers, parameters, samples, RawSweep};

#[cfg(test)]
mod tests;
