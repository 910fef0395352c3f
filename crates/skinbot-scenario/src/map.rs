//! Raw TOML values onto the validated types. Nothing here checks a number: every value goes
//! into the constructor of the type that owns it, and a refusal comes back as that type's
//! [`ParamError`](skinbot_core::ParamError), given the TOML path of its table.

use nalgebra::Vector3;
use skinbot_core::{
    BlfConfig, BlfGains, FuzzyBasis, Guards, Hold, Model, Period, RobotParams, Sinusoid, SmcConfig,
    SmcGains, Time, Trajectory, Waypoints,
};

use super::Scenario;
use crate::error::{At, ScenarioError};
use crate::inspection::RawInspection;
use crate::raw::{
    Arr, Raw, RawController, RawGravity, RawGuards, RawKind, RawMission, RawReference, RawRobot,
    RawSurface, V3,
};
use crate::MissionSpec;
use skinbot_sim::controller::ControllerKind;
use skinbot_sim::initial::{Initial, InitialError};
use skinbot_sim::plant::{Disturbance, Friction, Plant, SineTerm, Slope};
use skinbot_sim::reference::Reference;
use skinbot_sim::timing::SimConfig;

fn v3(a: V3) -> Vector3<f64> {
    Vector3::from(a.0)
}

impl RawRobot {
    /// The robot parameters of this table; errors name `table`'s fields in `file`.
    pub fn to_params(&self, file: &str, table: &str) -> Result<RobotParams<f64>, ScenarioError> {
        let r = self;
        let gravity = match r.gravity {
            RawGravity::Paper => skinbot_core::Gravity::Paper,
            RawGravity::Exact => skinbot_core::Gravity::Exact,
        };
        RobotParams::try_new(r.m1, r.r1, r.length, r.k, r.g, r.alpha_deg.to_radians())
            .and_then(|p| p.with_gravity(gravity))
            .map_err(|e| At { file }.angle(table, e, |_| Some(r.alpha_deg)))
    }
}

fn guards(g: &RawGuards, at: &At<'_>) -> Result<Guards<f64>, ScenarioError> {
    Guards::try_new(
        g.pitch_max_deg.to_radians(),
        g.r_min,
        g.slide.map(|Arr([a, b])| (a, b)),
    )
    .map_err(at.in_table("guards"))
}

fn slope(
    surface: Option<RawSurface>,
    robot: &RobotParams<f64>,
    at: &At<'_>,
) -> Result<Slope, ScenarioError> {
    let s = at.in_table("surface");
    match surface {
        None => Slope::constant(robot.alpha()).map_err(at.in_table("robot")),
        Some(RawSurface {
            alpha_deg: Some(a),
            schedule: None,
        }) => Slope::constant(a.to_radians()).map_err(s),
        Some(RawSurface {
            alpha_deg: None,
            schedule: Some(knots),
        }) => Slope::schedule(
            knots
                .iter()
                .map(|Arr([t, a])| (*t, a.to_radians()))
                .collect(),
        )
        .map_err(s),
        Some(RawSurface {
            alpha_deg: Some(_),
            schedule: Some(_),
        }) => Err(at.invalid(
            "surface",
            "alpha_deg and schedule",
            "one of alpha_deg or schedule, not both",
        )),
        Some(RawSurface {
            alpha_deg: None,
            schedule: None,
        }) => Err(at.invalid("surface", "{}", "alpha_deg or schedule")),
    }
}

/// Seconds to a whole-nanosecond period; the error is element `i` of `field`.
fn period(field: &'static str, i: usize, s: f64) -> Result<Period, skinbot_core::ParamError> {
    Period::from_secs_f64(s).map_err(|mut e| {
        e.param = field;
        e.at(i)
    })
}

fn reference(raw: RawReference, at: &At<'_>) -> Result<Reference, ScenarioError> {
    let table = at.in_table("reference");
    Ok(match raw {
        RawReference::Sinusoid {
            offset,
            amplitude,
            period_s,
            phase_deg,
        } => {
            let mut periods = [Period::PAPER; 3];
            for (i, (slot, s)) in periods.iter_mut().zip(period_s.0).enumerate() {
                *slot = period("period", i, s).map_err(&table)?;
            }
            let phase = v3(phase_deg).map(f64::to_radians);
            Reference::Sinusoid(
                Sinusoid::try_new(v3(offset), v3(amplitude), periods, phase).map_err(table)?,
            )
        }
        RawReference::Hold { position } => {
            Reference::Hold(Hold::try_new(v3(position)).map_err(table)?)
        }
        RawReference::Waypoints { points, durations } => {
            let durations = durations
                .iter()
                .enumerate()
                .map(|(i, s)| period("durations", i, *s))
                .collect::<Result<Vec<_>, _>>()
                .map_err(&table)?;
            let pts: Vec<Vector3<f64>> = points.into_iter().map(v3).collect();
            Reference::Waypoints(Box::new(
                Waypoints::try_new(&pts, &durations).map_err(table)?,
            ))
        }
    })
}

fn disturbance(
    raw: &crate::raw::RawDisturbance,
    at: &At<'_>,
) -> Result<Disturbance, ScenarioError> {
    let mut terms = Vec::new();
    for (i, t) in raw.terms.iter().enumerate() {
        let phase = v3(t.phase_deg).map(f64::to_radians);
        let degrees =
            |e: &skinbot_core::ParamError| t.phase_deg.0.get(usize::from(e.index?)).copied();
        let term = SineTerm::try_new(v3(t.amplitude), v3(t.omega), phase)
            .map_err(|e| at.angle(format!("disturbance.terms[{i}]"), e, degrees))?;
        terms.push(term);
    }
    Disturbance::try_new(terms).map_err(at.in_table("disturbance"))
}

fn initial(
    raw: &crate::raw::RawInitial,
    model: &Model<f64>,
    reference: &Reference,
    bounds: &Vector3<f64>,
    at: &At<'_>,
) -> Result<Initial, ScenarioError> {
    let r0 = reference.sample(Time::ZERO);
    let explicit = raw.q.is_some() || raw.qd.is_some();
    let offsets = raw.position_offset.is_some() || raw.velocity_offset.is_some();
    if explicit && offsets {
        return Err(at.invalid(
            "initial",
            "q/qd and position_offset/velocity_offset",
            "either an explicit joint state (q, qd) or offsets from the reference, not both",
        ));
    }
    // a start past the barrier says so; past a guard, `guards` says what was wrong
    let refused = |field: &str, value: [f64; 3], f: skinbot_core::Fault, guards: String| {
        let allowed = match f {
            skinbot_core::Fault::BarrierReached { .. } => {
                format!("a start inside the barrier ({f})")
            }
            _ => guards,
        };
        at.invalid(field, format!("{value:?}"), allowed)
    };
    if explicit {
        let q = raw
            .q
            .ok_or_else(|| at.invalid("initial.q", "missing", "given together with initial.qd"))?;
        Initial::joint(model, &r0, v3(q), v3(raw.qd.unwrap_or_default()), bounds).map_err(|e| {
            match e {
                InitialError::Param(p) => at.param("initial", p),
                InitialError::Outside(f) => refused(
                    "initial.q",
                    q.0,
                    f,
                    format!("a joint state inside the guards ({f})"),
                ),
            }
        })
    } else {
        let dp = raw.position_offset.unwrap_or_default();
        let dv = raw.velocity_offset.unwrap_or_default();
        Initial::at_offset(model, &r0, v3(dp), v3(dv), bounds).map_err(|e| match e {
            InitialError::Param(p) => at.param("initial", p),
            InitialError::Outside(f) => {
                let x0 = <[f64; 3]>::from(r0.pos + v3(dp));
                refused(
                    "initial.position_offset",
                    dp.0,
                    f,
                    format!("a start inside the guards ({f} at x(0) = {x0:?} m)"),
                )
            }
        })
    }
}

/// Longest scenario name, bytes (it becomes a file name, with `-blf-fuzzy.mcap` added).
pub const MAX_NAME_BYTES: usize = 200;

/// The `[adhesion]` table's cups.
pub(crate) fn cups(
    a: &crate::raw::RawAdhesion,
    at: &At<'_>,
) -> Result<skinbot_core::SuctionCups<f64>, ScenarioError> {
    let count = skinbot_core::validate::check(
        "cups",
        a.cups,
        skinbot_core::Limit::Integer { lo: 3, hi: 64 },
    )
    .map_err(at.in_table("adhesion"))?;
    skinbot_core::SuctionCups::try_new(
        count as u32,
        a.cup_diameter,
        a.vacuum,
        a.friction,
        a.ring_radius,
        a.holder_mass,
    )
    .map_err(at.in_table("adhesion"))
}

/// The name and the description: text that goes into a file name and into the log.
fn texts(raw: &Raw, at: &At<'_>) -> Result<(), ScenarioError> {
    if raw.name.trim().is_empty()
        || raw.name.contains(['/', '\\'])
        || raw.name.chars().any(char::is_control)
        || raw.name.len() > MAX_NAME_BYTES
    {
        return Err(at.invalid(
            "name",
            format!("{:?}", raw.name),
            format!(
                "a non-empty name of at most {MAX_NAME_BYTES} bytes without path separators or \
                 control characters (it names the log file)"
            ),
        ));
    }
    if raw
        .description
        .chars()
        .any(|c| c.is_control() && c != '\n' && c != '\t')
    {
        return Err(at.invalid(
            "description",
            format!("{:?}", raw.description),
            "text without control characters other than newlines and tabs (it goes into the log)",
        ));
    }
    Ok(())
}

/// `[controller]`: the kind, both controllers validated at the simulation's period, and
/// the gains and fuzzy basis a mission's phases take up again.
struct Controllers {
    kind: ControllerKind,
    blf: BlfConfig<f64, 7>,
    smc: SmcConfig<f64>,
    blf_gains: BlfGains<f64>,
    fuzzy: FuzzyBasis<f64, 7>,
    smc_gains: SmcGains<f64>,
}

/// The controllers of `raw` for `model` at `period`.
fn controllers(
    raw: &RawController,
    model: Model<f64>,
    period: Period,
    at: &At<'_>,
) -> Result<Controllers, ScenarioError> {
    let b = &raw.blf;
    let fuzzy = FuzzyBasis::try_new(b.centres.0, b.width).map_err(at.in_table("controller.blf"))?;
    let blf_gains = BlfGains {
        k1: v3(b.k1),
        k2: v3(b.k2),
        b: v3(b.b),
        l: b.l,
        gamma: b.gamma,
        a: b.a,
    };
    let blf = BlfConfig::try_new(model, blf_gains, fuzzy, period)
        .map_err(at.in_table("controller.blf"))?;
    let s = &raw.smc;
    let smc_gains = SmcGains {
        lambda: v3(s.lambda),
        ks: v3(s.ks),
        gamma: v3(s.gamma),
        delta: v3(s.delta),
    };
    let smc =
        SmcConfig::try_new(model, smc_gains, period).map_err(at.in_table("controller.smc"))?;
    let kind = match raw.kind {
        RawKind::BlfFuzzy => ControllerKind::BlfFuzzy,
        RawKind::Smc => ControllerKind::Smc,
    };
    Ok(Controllers {
        kind,
        blf,
        smc,
        blf_gains,
        fuzzy,
        smc_gains,
    })
}

/// The validated scenario of `raw` (read from `text`, named `at.file` in errors).
pub(crate) fn scenario(raw: Raw, text: &str, at: &At<'_>) -> Result<Scenario, ScenarioError> {
    texts(&raw, at)?;
    let params = raw.robot.to_params(at.file, "robot")?;
    let guards = guards(&raw.guards, at)?;
    let model = Model::try_new(params, guards).map_err(at.in_table("guards"))?;
    let slope = slope(raw.surface, &params, at)?;
    let reference = reference(raw.reference, at)?;
    let sim = &raw.simulation;
    let simulation = SimConfig::try_new(sim.duration_s, sim.control_rate_hz, sim.substeps)
        .map_err(at.in_table("simulation"))?;
    let c = controllers(&raw.controller, model, simulation.period(), at)?;
    let f = &raw.friction;
    let friction =
        Friction::try_new(v3(f.coulomb), f.smoothing_velocity).map_err(at.in_table("friction"))?;
    let disturbance = disturbance(&raw.disturbance, at)?;
    let initial = initial(&raw.initial, &model, &reference, &c.blf.bounds(), at)?;
    let a = &raw.adhesion;
    let cups = cups(a, at)?;
    let shared = crate::mission::Shared {
        robot: &params,
        guards: &guards,
        gains: c.blf_gains,
        fuzzy: c.fuzzy,
        smc: c.smc_gains,
        friction,
        disturbance: disturbance.clone(),
        rate_hz: simulation.control_rate_hz(),
        substeps: simulation.substeps(),
        cups,
        stop_on_adhesion_loss: a.stop_on_loss,
    };
    let mission = mission(raw.mission.as_ref(), raw.inspection.as_ref(), shared, at)?;
    Ok(Scenario {
        name: raw.name,
        description: raw.description,
        source: text.to_string(),
        plant: Plant::new(model, friction, disturbance, slope),
        reference,
        kind: c.kind,
        blf: c.blf,
        smc: c.smc,
        initial,
        simulation,
        cups,
        stop_on_adhesion_loss: a.stop_on_loss,
        mission,
    })
}

/// The walk of `[mission]`, or of an `[inspection]`: a mission whose path is planned, which
/// takes its frames from `[mission]`, or its defaults when that is left out. None for a
/// scenario of neither.
fn mission(
    raw: Option<&RawMission>,
    inspection: Option<&RawInspection>,
    shared: crate::mission::Shared<'_>,
    at: &At<'_>,
) -> Result<Option<MissionSpec>, ScenarioError> {
    let default_mission = inspection.map(|_| RawMission::default());
    raw.or(default_mission.as_ref())
        .map(|m| crate::mission::mission(m, inspection, shared, at))
        .transpose()
}
