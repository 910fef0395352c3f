//! The TOML scenario format, its validation, and the validated [`Scenario`].
//!
//! Every section is optional and defaults to the paper's Section 5 values (MODEL.md
//! section 7), except `name`. Unknown fields are errors. Angles are in degrees and named
//! `*_deg`; everything else is SI. The format is documented field by field in
//! `docs/scenario.md` and shown whole in `scenarios/paper.toml`.

use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;
use skinbot_core::blf::{BlfConfig, BlfGains};
use skinbot_core::fuzzy::FuzzyBasis;
use skinbot_core::reference::{Hold, Sinusoid, Trajectory, Waypoints};
use skinbot_core::smc::{SmcConfig, SmcGains};
use skinbot_core::{Guards, Model, ParamError, RobotParams};

use crate::plant::{Disturbance, Friction, Plant, SineTerm, Slope};
use crate::run::ControllerKind;
use crate::NS_PER_S;

/// Most waypoints a path may have.
pub const MAX_WAYPOINTS: usize = 64;

/// A scenario could not be read or was refused. Every message is one line naming the file,
/// the field (its TOML path), the value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        message: String,
    },
    /// Not valid TOML, an unknown field, or a value of the wrong type.
    #[error("{file}: {path}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// TOML path of the field (`.` for the whole file).
        path: String,
        /// What is wrong (one line).
        message: String,
    },
    /// A value of the right type but outside what is allowed.
    #[error("{file}: {field} = {value}: must be {allowed}")]
    Invalid {
        /// The file.
        file: String,
        /// TOML path of the field, with an index for array elements.
        field: String,
        /// The refused value as written (in the user's units).
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

type V3 = [f64; 3];

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    robot: RawRobot,
    #[serde(default)]
    guards: RawGuards,
    surface: Option<RawSurface>,
    #[serde(default)]
    reference: RawReference,
    #[serde(default)]
    controller: RawController,
    #[serde(default)]
    friction: RawFriction,
    #[serde(default)]
    disturbance: RawDisturbance,
    #[serde(default)]
    initial: RawInitial,
    #[serde(default)]
    simulation: RawSimulation,
}

/// The `[robot]` table: the same field names as [`RobotParams`], `L` accepted for `length`;
/// a field left out takes the paper's value.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields, default)]
pub struct RawRobot {
    /// kg
    pub m1: f64,
    /// m
    pub r1: f64,
    /// m
    #[serde(alias = "L")]
    pub length: f64,
    /// m/rad
    pub k: f64,
    /// m/s²
    pub g: f64,
    /// degrees
    pub alpha_deg: f64,
}

impl Default for RawRobot {
    fn default() -> Self {
        let p = RobotParams::<f64>::paper();
        Self {
            m1: p.m1,
            r1: p.r1,
            length: p.length,
            k: p.k,
            g: p.g,
            alpha_deg: p.alpha.to_degrees(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawGuards {
    #[serde(default = "d_pitch")]
    pitch_max_deg: f64,
    #[serde(default = "d_rmin")]
    r_min: f64,
    slide: Option<[f64; 2]>,
}
fn d_pitch() -> f64 {
    60.0
}
fn d_rmin() -> f64 {
    1e-3
}
impl Default for RawGuards {
    fn default() -> Self {
        Self {
            pitch_max_deg: d_pitch(),
            r_min: d_rmin(),
            slide: None,
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawSurface {
    alpha_deg: Option<f64>,
    /// [[time_s, alpha_deg], ...]
    schedule: Option<Vec<[f64; 2]>>,
}

#[derive(Deserialize, Debug)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum RawReference {
    Sinusoid {
        offset: V3,
        amplitude: V3,
        period_s: V3,
        #[serde(default)]
        phase_deg: V3,
    },
    Hold {
        position: V3,
    },
    Waypoints {
        points: Vec<V3>,
        durations: Vec<f64>,
    },
}

impl Default for RawReference {
    fn default() -> Self {
        RawReference::Sinusoid {
            offset: [1.0; 3],
            amplitude: [0.5; 3],
            period_s: [6.0; 3],
            phase_deg: [0.0, 90.0, 0.0],
        }
    }
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawController {
    #[serde(default)]
    kind: RawKind,
    #[serde(default)]
    blf: RawBlf,
    #[serde(default)]
    smc: RawSmc,
}

#[derive(Deserialize, Debug, Default, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum RawKind {
    #[default]
    BlfFuzzy,
    Smc,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawBlf {
    k1: V3,
    k2: V3,
    b: V3,
    l: f64,
    gamma: f64,
    a: f64,
    centres: [f64; 7],
    width: f64,
}
impl Default for RawBlf {
    fn default() -> Self {
        let g = BlfGains::<f64>::paper();
        let f = FuzzyBasis::<f64, 7>::paper();
        Self {
            k1: g.k1.into(),
            k2: g.k2.into(),
            b: g.b.into(),
            l: g.l,
            gamma: g.gamma,
            a: g.a,
            centres: *f.centres(),
            width: f.width(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawSmc {
    lambda: V3,
    ks: V3,
    gamma: V3,
    delta: V3,
}
impl Default for RawSmc {
    fn default() -> Self {
        let g = SmcGains::<f64>::paper();
        Self {
            lambda: g.lambda.into(),
            ks: g.ks.into(),
            gamma: g.gamma.into(),
            delta: g.delta.into(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawFriction {
    coulomb: V3,
    #[serde(default)]
    smoothing_velocity: f64,
}
impl Default for RawFriction {
    fn default() -> Self {
        Self {
            coulomb: [0.3; 3],
            smoothing_velocity: 0.0,
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawDisturbance {
    terms: Vec<RawTerm>,
}
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawTerm {
    amplitude: V3,
    omega: V3,
    #[serde(default)]
    phase_deg: V3,
}
impl Default for RawDisturbance {
    fn default() -> Self {
        Self {
            terms: Disturbance::paper()
                .terms
                .iter()
                .map(|t| RawTerm {
                    amplitude: t.amplitude.into(),
                    omega: t.omega.into(),
                    phase_deg: t.phase.map(f64::to_degrees).into(),
                })
                .collect(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    position_offset: Option<V3>,
    velocity_offset: Option<V3>,
    q: Option<V3>,
    qd: Option<V3>,
}
impl Default for RawInitial {
    fn default() -> Self {
        Self {
            position_offset: Some([1e-3, -1e-3, 1e-3]),
            velocity_offset: None,
            q: None,
            qd: None,
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    #[serde(default = "d_duration")]
    duration_s: f64,
    #[serde(default = "d_rate")]
    control_rate_hz: u32,
    #[serde(default = "d_substeps")]
    substeps: u32,
}
fn d_duration() -> f64 {
    20.0
}
fn d_rate() -> u32 {
    1000
}
fn d_substeps() -> u32 {
    1
}
impl Default for RawSimulation {
    fn default() -> Self {
        Self {
            duration_s: d_duration(),
            control_rate_hz: d_rate(),
            substeps: d_substeps(),
        }
    }
}

/// The reference of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Per-axis sinusoid (the paper's).
    Sinusoid(Sinusoid<f64>),
    /// Hold a point.
    Hold(Hold<f64>),
    /// Rest-to-rest quintic path through waypoints.
    Waypoints(Box<Waypoints<f64, MAX_WAYPOINTS>>),
}

/// Initial joint state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Initial {
    /// q(0), rad.
    pub q: Vector3<f64>,
    /// q̇(0), rad/s.
    pub qd: Vector3<f64>,
}

/// Simulation timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Duration, s.
    pub duration_s: f64,
    /// Control rate, Hz (divides 10⁹ so that the period is a whole number of ns).
    pub control_rate_hz: u32,
    /// RK4 substeps per control period.
    pub substeps: u32,
}

impl SimConfig {
    /// Number of control steps, duration × rate.
    pub fn steps(&self) -> u64 {
        (self.duration_s * f64::from(self.control_rate_hz)).round() as u64
    }

    /// The control period, ns.
    pub fn period_ns(&self) -> u64 {
        NS_PER_S / u64::from(self.control_rate_hz)
    }
}

/// A validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name (used for the default log file name).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The TOML text the scenario was read from.
    pub source: String,
    /// The plant.
    pub plant: Plant,
    /// The reference.
    pub reference: Reference,
    /// The controller the scenario selects.
    pub kind: ControllerKind,
    /// BLF-fuzzy controller configuration (also the bounds b of the metrics).
    pub blf: BlfConfig<f64, 7>,
    /// Sliding-mode configuration.
    pub smc: SmcConfig<f64>,
    /// Initial state.
    pub initial: Initial,
    /// Timing.
    pub simulation: SimConfig,
}

struct Check<'a> {
    file: &'a str,
}

fn fmt_v(v: f64) -> String {
    format!("{v}")
}

impl Check<'_> {
    fn bad(
        &self,
        field: impl Into<String>,
        value: impl Into<String>,
        allowed: &str,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_string(),
            field: field.into(),
            value: value.into(),
            allowed: allowed.to_string(),
        }
    }
    fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.bad(field, fmt_v(v), "finite"))
        }
    }
    fn range(
        &self,
        field: &str,
        v: f64,
        lo: f64,
        hi: f64,
        lo_open: bool,
        allowed: &str,
    ) -> Result<f64, ScenarioError> {
        let ok = v.is_finite() && v <= hi && if lo_open { v > lo } else { v >= lo };
        if ok {
            Ok(v)
        } else {
            Err(self.bad(field, fmt_v(v), allowed))
        }
    }
    fn positive(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.range(field, v, 0.0, f64::MAX, true, "finite and > 0")
    }
    fn non_negative(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        self.range(field, v, 0.0, f64::MAX, false, "finite and >= 0")
    }
    fn each(
        &self,
        field: &str,
        v: &[f64],
        f: impl Fn(&Self, &str, f64) -> Result<f64, ScenarioError>,
    ) -> Result<(), ScenarioError> {
        for (i, x) in v.iter().enumerate() {
            f(self, &format!("{field}[{i}]"), *x)?;
        }
        Ok(())
    }
    /// Maps a core [`ParamError`] (second line of defence) to a TOML path.
    fn core(&self, prefix: &str, e: ParamError) -> ScenarioError {
        self.bad(
            format!("{prefix}.{}", e.field),
            fmt_v(f64::from(e.value)),
            e.allowed,
        )
    }
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let raw: Raw = parse(text, file)?;
        validate(raw, text, &Check { file })
    }
}

/// Keeps the first line of a parser message (toml adds a source excerpt below it).
fn one_line(s: &str) -> String {
    let first = s
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    first.trim_start_matches("TOML parse error at ").to_string()
}

fn v3(a: V3) -> Vector3<f64> {
    Vector3::from(a)
}

impl RawRobot {
    /// Validates the table into parameters; `file` and `prefix` (the table's TOML path) name
    /// the field in errors.
    pub fn validate(&self, file: &str, prefix: &str) -> Result<RobotParams<f64>, ScenarioError> {
        let ck = Check { file };
        let r = self;
        ck.positive(&format!("{prefix}.m1"), r.m1)?;
        ck.non_negative(&format!("{prefix}.r1"), r.r1)?;
        ck.positive(&format!("{prefix}.length"), r.length)?;
        ck.positive(&format!("{prefix}.k"), r.k)?;
        ck.non_negative(&format!("{prefix}.g"), r.g)?;
        ck.range(
            &format!("{prefix}.alpha_deg"),
            r.alpha_deg,
            -90.0,
            90.0,
            false,
            "finite, in [-90, 90] degrees",
        )?;
        RobotParams::try_new(r.m1, r.r1, r.length, r.k, r.g, r.alpha_deg.to_radians())
            .map_err(|e| ck.core(prefix, e))
    }
}

/// Reads the `[robot]` table of a TOML file (a robot file or a whole scenario; other tables
/// are not read). A file without one gives the paper's robot.
pub fn load_robot(path: &Path) -> Result<RobotParams<f64>, ScenarioError> {
    #[derive(Deserialize)]
    struct OnlyRobot {
        #[serde(default)]
        robot: RawRobot,
    }
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let raw: OnlyRobot = parse(&text, &file)?;
    raw.robot.validate(&file, "robot")
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T, ScenarioError> {
    let at = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or("");
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!(" (line {line}, column {col})")
        }
        None => String::new(),
    };
    let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Parse {
        file: file.to_string(),
        path: "(file)".to_string(),
        message: format!("not valid TOML: {}{}", one_line(e.message()), at(&e)),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        ScenarioError::Parse {
            file: file.to_string(),
            path: if path == "." {
                "(top level)".to_string()
            } else {
                path
            },
            message: format!("{}{}", one_line(inner.message()), at(&inner)),
        }
    })
}

fn validate(raw: Raw, text: &str, ck: &Check<'_>) -> Result<Scenario, ScenarioError> {
    if raw.name.trim().is_empty() || raw.name.contains(['/', '\\']) {
        return Err(ck.bad(
            "name",
            format!("{:?}", raw.name),
            "a non-empty name without path separators",
        ));
    }
    let params = raw.robot.validate(ck.file, "robot")?;
    // guards
    let g = &raw.guards;
    ck.range(
        "guards.pitch_max_deg",
        g.pitch_max_deg,
        0.0,
        89.9,
        true,
        "finite, in (0, 89.9] degrees",
    )?;
    ck.positive("guards.r_min", g.r_min)?;
    if let Some([lo, hi]) = g.slide {
        ck.finite("guards.slide[0]", lo)?;
        ck.finite("guards.slide[1]", hi)?;
        if lo >= hi {
            return Err(ck.bad(
                "guards.slide",
                format!("[{lo}, {hi}]"),
                "[min, max] with min < max (rad)",
            ));
        }
    }
    let guards = Guards::try_new(
        g.pitch_max_deg.to_radians(),
        g.r_min,
        g.slide.map(|[a, b]| (a, b)),
    )
    .map_err(|e| ck.core("guards", e))?;
    let model = Model::try_new(params, guards).map_err(|e| ck.core("robot", e))?;
    // surface
    let slope = match raw.surface {
        None => Slope::Constant(params.alpha),
        Some(RawSurface {
            alpha_deg: Some(_),
            schedule: Some(_),
        }) => {
            return Err(ck.bad(
                "surface",
                "alpha_deg and schedule",
                "one of alpha_deg or schedule, not both",
            ));
        }
        Some(RawSurface {
            alpha_deg: Some(a),
            schedule: None,
        }) => Slope::Constant(
            ck.range(
                "surface.alpha_deg",
                a,
                -90.0,
                90.0,
                false,
                "finite, in [-90, 90] degrees",
            )?
            .to_radians(),
        ),
        Some(RawSurface {
            alpha_deg: None,
            schedule: Some(knots),
        }) => {
            if knots.is_empty() {
                return Err(ck.bad(
                    "surface.schedule",
                    "[]",
                    "at least one [time_s, alpha_deg] knot",
                ));
            }
            let mut prev = f64::NEG_INFINITY;
            for (i, [t, a]) in knots.iter().enumerate() {
                ck.finite(&format!("surface.schedule[{i}][0]"), *t)?;
                ck.range(
                    &format!("surface.schedule[{i}][1]"),
                    *a,
                    -90.0,
                    90.0,
                    false,
                    "finite, in [-90, 90] degrees",
                )?;
                if *t <= prev {
                    return Err(ck.bad(
                        format!("surface.schedule[{i}][0]"),
                        fmt_v(*t),
                        "strictly increasing times",
                    ));
                }
                prev = *t;
            }
            Slope::Schedule(knots.iter().map(|[t, a]| (*t, a.to_radians())).collect())
        }
        Some(RawSurface {
            alpha_deg: None,
            schedule: None,
        }) => {
            return Err(ck.bad("surface", "{}", "alpha_deg or schedule"));
        }
    };
    // reference
    let reference = match raw.reference {
        RawReference::Sinusoid {
            offset,
            amplitude,
            period_s,
            phase_deg,
        } => {
            ck.each("reference.offset", &offset, Check::finite)?;
            ck.each("reference.amplitude", &amplitude, Check::finite)?;
            ck.each("reference.period_s", &period_s, Check::positive)?;
            ck.each("reference.phase_deg", &phase_deg, Check::finite)?;
            let omega = v3(period_s).map(|p| std::f64::consts::TAU / p);
            let s = Sinusoid::try_new(
                v3(offset),
                v3(amplitude),
                omega,
                v3(phase_deg).map(f64::to_radians),
            )
            .map_err(|e| ck.core("reference", e))?;
            Reference::Sinusoid(s)
        }
        RawReference::Hold { position } => {
            ck.each("reference.position", &position, Check::finite)?;
            Reference::Hold(Hold { pos: v3(position) })
        }
        RawReference::Waypoints { points, durations } => {
            if points.is_empty() || points.len() > MAX_WAYPOINTS {
                return Err(ck.bad(
                    "reference.points",
                    format!("{} points", points.len()),
                    &format!("between 1 and {MAX_WAYPOINTS} points"),
                ));
            }
            if durations.len() + 1 != points.len() {
                return Err(ck.bad(
                    "reference.durations",
                    format!("{} durations", durations.len()),
                    &format!(
                        "one duration per segment: {} for {} points",
                        points.len() - 1,
                        points.len()
                    ),
                ));
            }
            for (i, p) in points.iter().enumerate() {
                ck.each(&format!("reference.points[{i}]"), p, Check::finite)?;
            }
            ck.each("reference.durations", &durations, Check::positive)?;
            let pts: Vec<Vector3<f64>> = points.into_iter().map(v3).collect();
            let w = Waypoints::try_new(&pts, &durations).map_err(|e| ck.core("reference", e))?;
            Reference::Waypoints(Box::new(w))
        }
    };
    // the reference must stay inside the guards (sampled at the control rate)
    // controllers
    let b = &raw.controller.blf;
    ck.each("controller.blf.k1", &b.k1, Check::positive)?;
    ck.each("controller.blf.k2", &b.k2, |c, f, v| {
        c.range(
            f,
            v,
            0.5,
            f64::MAX,
            true,
            "finite and > 0.5 (lambda_min(K2 - I/2) > 0)",
        )
    })?;
    ck.each("controller.blf.b", &b.b, Check::positive)?;
    ck.non_negative("controller.blf.l", b.l)?;
    ck.non_negative("controller.blf.gamma", b.gamma)?;
    ck.non_negative("controller.blf.a", b.a)?;
    ck.each("controller.blf.centres", &b.centres, Check::finite)?;
    ck.positive("controller.blf.width", b.width)?;
    let fuzzy =
        FuzzyBasis::try_new(b.centres, b.width).map_err(|e| ck.core("controller.blf", e))?;
    let gains = BlfGains {
        k1: v3(b.k1),
        k2: v3(b.k2),
        b: v3(b.b),
        l: b.l,
        gamma: b.gamma,
        a: b.a,
    };
    let blf = BlfConfig::try_new(model, gains, fuzzy).map_err(|e| ck.core("controller.blf", e))?;
    let s = &raw.controller.smc;
    ck.each("controller.smc.lambda", &s.lambda, Check::positive)?;
    ck.each("controller.smc.ks", &s.ks, Check::non_negative)?;
    ck.each("controller.smc.gamma", &s.gamma, Check::non_negative)?;
    ck.each("controller.smc.delta", &s.delta, Check::non_negative)?;
    let smc = SmcConfig::try_new(
        model,
        SmcGains {
            lambda: v3(s.lambda),
            ks: v3(s.ks),
            gamma: v3(s.gamma),
            delta: v3(s.delta),
        },
    )
    .map_err(|e| ck.core("controller.smc", e))?;
    let kind = match raw.controller.kind {
        RawKind::BlfFuzzy => ControllerKind::BlfFuzzy,
        RawKind::Smc => ControllerKind::Smc,
    };
    // friction and disturbance
    let f = &raw.friction;
    ck.each("friction.coulomb", &f.coulomb, Check::non_negative)?;
    ck.non_negative("friction.smoothing_velocity", f.smoothing_velocity)?;
    let friction = Friction {
        coulomb: v3(f.coulomb),
        smoothing_velocity: (f.smoothing_velocity > 0.0).then_some(f.smoothing_velocity),
    };
    let mut terms = Vec::new();
    for (i, t) in raw.disturbance.terms.iter().enumerate() {
        ck.each(
            &format!("disturbance.terms[{i}].amplitude"),
            &t.amplitude,
            Check::finite,
        )?;
        ck.each(
            &format!("disturbance.terms[{i}].omega"),
            &t.omega,
            Check::finite,
        )?;
        ck.each(
            &format!("disturbance.terms[{i}].phase_deg"),
            &t.phase_deg,
            Check::finite,
        )?;
        terms.push(SineTerm {
            amplitude: v3(t.amplitude),
            omega: v3(t.omega),
            phase: v3(t.phase_deg).map(f64::to_radians),
        });
    }
    // simulation
    let sim = &raw.simulation;
    ck.range(
        "simulation.duration_s",
        sim.duration_s,
        0.0,
        86_400.0,
        true,
        "finite, in (0, 86400] s",
    )?;
    let rate = sim.control_rate_hz;
    if rate == 0 || rate > 1_000_000 || NS_PER_S % u64::from(rate) != 0 {
        return Err(ck.bad(
            "simulation.control_rate_hz",
            rate.to_string(),
            "a divisor of 1e9 in [1, 1e6] Hz (the period must be a whole number of ns)",
        ));
    }
    if sim.substeps == 0 || sim.substeps > 1000 {
        return Err(ck.bad(
            "simulation.substeps",
            sim.substeps.to_string(),
            "an integer in [1, 1000]",
        ));
    }
    let simulation = SimConfig {
        duration_s: sim.duration_s,
        control_rate_hz: rate,
        substeps: sim.substeps,
    };
    let n = sim.duration_s * f64::from(rate);
    if (n - n.round()).abs() > 1e-6 || n.round() < 1.0 {
        return Err(ck.bad(
            "simulation.duration_s",
            fmt_v(sim.duration_s),
            &format!(
                "a whole number (>= 1) of control periods of {} s",
                1.0 / f64::from(rate)
            ),
        ));
    }
    // initial state
    let r0 = Trajectory::sample(&reference, 0.0);
    let init = &raw.initial;
    let explicit = init.q.is_some() || init.qd.is_some();
    let offsets = init.position_offset.is_some() || init.velocity_offset.is_some();
    if explicit && offsets {
        return Err(ck.bad(
            "initial",
            "q/qd and position_offset/velocity_offset",
            "either an explicit joint state (q, qd) or offsets from the reference, not both",
        ));
    }
    let initial = if explicit {
        let q = init
            .q
            .ok_or_else(|| ck.bad("initial.q", "missing", "given together with initial.qd"))?;
        let qd = init.qd.unwrap_or([0.0; 3]);
        ck.each("initial.q", &q, Check::finite)?;
        ck.each("initial.qd", &qd, Check::finite)?;
        Initial {
            q: v3(q),
            qd: v3(qd),
        }
    } else {
        let dp = init.position_offset.unwrap_or([0.0; 3]);
        let dv = init.velocity_offset.unwrap_or([0.0; 3]);
        ck.each("initial.position_offset", &dp, Check::finite)?;
        ck.each("initial.velocity_offset", &dv, Check::finite)?;
        let x0 = r0.pos + v3(dp);
        let q = model.inverse(&x0).map_err(|f| {
            ck.bad(
                "initial.position_offset",
                format!("{dp:?}"),
                &format!(
                    "a start inside the guards ({f} at x(0) = {:?} m)",
                    <[f64; 3]>::from(x0)
                ),
            )
        })?;
        let ji = model
            .jacobian_inv(&q)
            .map_err(|f| ck.bad("initial.position_offset", format!("{dp:?}"), &f.to_string()))?;
        Initial {
            q,
            qd: ji * (r0.vel + v3(dv)),
        }
    };
    let (field, value) = if explicit {
        ("initial.q", format!("{:?}", <[f64; 3]>::from(initial.q)))
    } else {
        (
            "initial.position_offset",
            format!("{:?}", init.position_offset.unwrap_or([0.0; 3])),
        )
    };
    model.check_q(&initial.q).map_err(|f| {
        ck.bad(
            field,
            value.clone(),
            &format!("a joint state inside the guards ({f})"),
        )
    })?;
    let e1 = model.forward(&initial.q) - r0.pos;
    if let Some(i) = (0..3).find(|&i| e1[i].abs() >= blf.bounds()[i]) {
        return Err(ck.bad(
            field,
            value,
            &format!(
                "a start inside the barrier: |e1[{i}](0)| = {} m, b = {} m",
                e1[i].abs(),
                blf.bounds()[i]
            ),
        ));
    }
    Ok(Scenario {
        name: raw.name,
        description: raw.description,
        source: text.to_string(),
        plant: Plant {
            model,
            friction,
            disturbance: Disturbance { terms },
            slope,
        },
        reference,
        kind,
        blf,
        smc,
        initial,
        simulation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_paper() {
        let s = Scenario::from_toml("name = \"p\"\n", "p.toml").unwrap();
        let (got, paper) = (s.plant.model, Model::<f64>::paper());
        assert_eq!(
            (
                got.params.m1,
                got.params.r1,
                got.params.length,
                got.params.k,
                got.params.g
            ),
            (6.0, 0.05, 0.2, 1.0, 9.81)
        );
        assert!((got.params.alpha - paper.params.alpha).abs() < 1e-15);
        assert!((got.guards.pitch_max - paper.guards.pitch_max).abs() < 1e-15);
        assert_eq!(s.simulation.steps(), 20_000);
        assert_eq!(s.simulation.period_ns(), 1_000_000);
        assert_eq!(s.plant.disturbance, Disturbance::paper());
        assert_eq!(s.plant.friction, Friction::paper());
        let x0 = s.plant.model.forward(&s.initial.q);
        let r0 = Trajectory::sample(&s.reference, 0.0);
        assert!((x0 - r0.pos - Vector3::new(1e-3, -1e-3, 1e-3)).norm() < 1e-12);
        assert!((s.plant.model.jacobian(&s.initial.q) * s.initial.qd - r0.vel).norm() < 1e-12);
    }

    #[test]
    fn errors_name_file_field_value() {
        let e = Scenario::from_toml("name = \"p\"\n[robot]\nm1 = -2.0\n", "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("robot"), "{e}");
        let e = Scenario::from_toml("name = \"p\"\n[controller.blf]\nk1=[10,10,10]\nk2=[100,100,100]\nb=[0.005,-1,0.005]\nl=4\ngamma=3\na=1.5\ncentres=[-1.5,-1,-0.5,0,0.5,1,1.5]\nwidth=0.6\n", "b.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "b.toml: controller.blf.b[1] = -1: must be finite and > 0"
        );
        let e = Scenario::from_toml("name = \"p\"\n[simulation]\nbogus = 1\n", "u.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("u.toml: simulation"), "{e}");
        assert!(e.contains("bogus"), "{e}");
        assert!(!e.contains('\n'));
    }
}
