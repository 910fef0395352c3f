//! `skinbot inspect` as a library: the model of MODEL.md sections 2-4 and the adhesion monitor
//! of section 9 evaluated at one joint state, with the command line's checks and one-line
//! messages (the command line prints it; the Python package's `skinbot.inspect` returns it).

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde_json::json;
use skinbot_core::{
    adhesion, Adhesion, CartesianDynamics, Gravity, Guards, Model, RobotParams, SuctionCups,
};

use crate::ScenarioError;

/// Why an inspection is refused.
#[derive(Debug)]
pub enum InspectError {
    /// The robot file (`--robot`): its own error.
    Robot(ScenarioError),
    /// An option or the state, with the one-line message naming it.
    Input(String),
}

/// What to inspect: the state, and the robot (the paper's unless a file names one).
#[derive(Clone, Copy, Debug, Default)]
pub struct InspectRequest<'a> {
    /// q = [θr, θs, θp].
    pub q: Vector3<f64>,
    /// q̇ (zero when none).
    pub qd: Option<Vector3<f64>>,
    /// q̈ for the adhesion monitor (zero when none).
    pub qdd: Option<Vector3<f64>>,
    /// The gravity potential (the robot's when none).
    pub gravity: Option<Gravity>,
    /// The inclination α, degrees (the robot's when none).
    pub alpha_deg: Option<f64>,
    /// A scenario whose `[robot]` and `[adhesion]` to use.
    pub robot: Option<&'a Path>,
}

/// The model at one state: every quantity `inspect` reports.
#[derive(Clone, Debug)]
pub struct Inspection {
    /// The model used.
    pub model: Model<f64>,
    /// The holder's cups.
    pub cups: SuctionCups<f64>,
    /// q.
    pub q: Vector3<f64>,
    /// q̇.
    pub qd: Vector3<f64>,
    /// q̈ of the adhesion monitor.
    pub qdd: Vector3<f64>,
    /// x, eq. 8.
    pub x: Vector3<f64>,
    /// ẋ = J q̇.
    pub xdot: Vector3<f64>,
    /// J, eq. 10.
    pub jacobian: Matrix3<f64>,
    /// J̇.
    pub jacobian_dot: Matrix3<f64>,
    /// det J = −k r² cos θp.
    pub det_jacobian: f64,
    /// M of the joint dynamics.
    pub mass: Matrix3<f64>,
    /// C (Christoffel).
    pub coriolis: Matrix3<f64>,
    /// C q̇.
    pub coriolis_qd: Vector3<f64>,
    /// G.
    pub gravity: Vector3<f64>,
    /// The Cartesian dynamics (Mx, Cx, Gx, J⁻¹).
    pub cartesian: CartesianDynamics<f64>,
    /// G under the exact potential (MODEL.md §8).
    pub gravity_exact: Vector3<f64>,
    /// The holder's wrench and margins at q̈ (MODEL.md §9).
    pub adhesion: Adhesion<f64>,
}

/// `p` with the potential `gravity`, refused as `--gravity` would be.
fn with_gravity(p: RobotParams<f64>, gravity: Gravity) -> Result<RobotParams<f64>, InspectError> {
    p.with_gravity(gravity)
        .map_err(|e| InspectError::Input(format!("--gravity {}: {e}", gravity.name())))
}

/// The robot of the request: the file's (or the paper's) with the request's gravity and α,
/// and its cups.
fn robot(r: &InspectRequest<'_>) -> Result<(RobotParams<f64>, SuctionCups<f64>), InspectError> {
    let (mut params, cups) = match r.robot {
        Some(p) => crate::load_robot(p).map_err(InspectError::Robot)?,
        None => (RobotParams::paper(), SuctionCups::paper()),
    };
    if let Some(g) = r.gravity {
        params = with_gravity(params, g)?;
    }
    if let Some(deg) = r.alpha_deg {
        params = params.with_alpha(deg.to_radians()).map_err(|e| {
            let mut msg = String::from("--alpha-deg ");
            // the core's words for the value and the limit, in degrees as the flag is
            let _ = e.write_value_and_limit(&mut msg, "");
            InspectError::Input(msg)
        })?;
    }
    Ok((params, cups))
}

/// Refuses a state at which a reported number is not one (JSON would say null, the text
/// inf); `state` names the state.
fn all_finite(
    vectors: &[Vector3<f64>],
    matrices: &[Matrix3<f64>],
    det: f64,
    state: &str,
) -> Result<(), InspectError> {
    let mut all = vectors
        .iter()
        .flat_map(|v| v.iter().copied())
        .chain(matrices.iter().flat_map(|v| v.iter().copied()))
        .chain([det]);
    match all.find(|v| !v.is_finite()) {
        Some(bad) => Err(InspectError::Input(format!(
            "{state}: the model overflows at this state ({bad} in the result); give smaller values"
        ))),
        None => Ok(()),
    }
}

/// The holder's wrench and margins at `qdd`, or why not; `state` names the state.
fn holder(
    model: &Model<f64>,
    cups: &SuctionCups<f64>,
    (q, qd, qdd): (&Vector3<f64>, &Vector3<f64>, &Vector3<f64>),
    state: &str,
) -> Result<Adhesion<f64>, InspectError> {
    adhesion(model, cups, q, qd, qdd, &Vector3::zeros()).map_err(|f| {
        let at = format!("{state} --qdd {:?},{:?},{:?}", qdd.x, qdd.y, qdd.z);
        match f {
            skinbot_core::Fault::NonFinite { .. } => InspectError::Input(format!(
                "{at}: the model overflows at this state (in the adhesion wrench); give smaller values"
            )),
            f => InspectError::Input(format!("{at}: {f}")),
        }
    })
}

/// The model at the request's state, or why not (the guards and overflows included: every
/// number of an inspection is finite).
pub fn inspect(r: &InspectRequest<'_>) -> Result<Inspection, InspectError> {
    let (params, cups) = robot(r)?;
    let model =
        Model::try_new(params, Guards::paper()).map_err(|e| InspectError::Input(e.to_string()))?;
    let q = r.q;
    let qd = r.qd.unwrap_or_else(Vector3::zeros);
    let state = format!(
        "--q {:?},{:?},{:?} --qd {:?},{:?},{:?}",
        q.x, q.y, q.z, qd.x, qd.y, qd.z
    );
    // the guards first: everything below needs J⁻¹
    let cd = model
        .cartesian(&q, &qd)
        .map_err(|f| InspectError::Input(format!("{state}: {f}")))?;
    let j = model.jacobian(&q);
    let exact = Model::try_new(with_gravity(params, Gravity::Exact)?, Guards::paper())
        .map_err(|e| InspectError::Input(e.to_string()))?;
    let (x, xdot, jd) = (model.forward(&q), j * qd, model.jacobian_dot(&q, &qd));
    let (det, m, c) = (
        model.det_jacobian(&q),
        model.mass(&q),
        model.coriolis(&q, &qd),
    );
    let (cq, g, g_exact) = (
        model.coriolis_qd(&q, &qd),
        model.gravity(&q),
        exact.gravity(&q),
    );
    all_finite(
        &[x, xdot, cq, g, cd.gravity, g_exact],
        &[j, jd, m, c, cd.jacobian_inv, cd.mass, cd.coriolis],
        det,
        &state,
    )?;
    let qdd = r.qdd.unwrap_or_else(Vector3::zeros);
    let adh = holder(&model, &cups, (&q, &qd, &qdd), &state)?;
    Ok(Inspection {
        model,
        cups,
        q,
        qd,
        qdd,
        x,
        xdot,
        jacobian: j,
        jacobian_dot: jd,
        det_jacobian: det,
        mass: m,
        coriolis: c,
        coriolis_qd: cq,
        gravity: g,
        cartesian: cd,
        gravity_exact: g_exact,
        adhesion: adh,
    })
}

/// A matrix as JSON rows.
fn rows(m: &Matrix3<f64>) -> serde_json::Value {
    json!([
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]]
    ])
}

/// A vector as a JSON array.
fn arr(v: &Vector3<f64>) -> serde_json::Value {
    json!([v.x, v.y, v.z])
}

impl Inspection {
    /// The JSON of `skinbot inspect --json`.
    pub fn to_json(&self) -> serde_json::Value {
        let (cd, adh) = (&self.cartesian, &self.adhesion);
        json!({
            "q": arr(&self.q), "qd": arr(&self.qd), "x": arr(&self.x), "xdot": arr(&self.xdot),
            "jacobian": rows(&self.jacobian), "jacobian_inv": rows(&cd.jacobian_inv),
            "jacobian_dot": rows(&self.jacobian_dot), "det_jacobian": self.det_jacobian,
            "mass": rows(&self.mass), "coriolis": rows(&self.coriolis),
            "coriolis_qd": arr(&self.coriolis_qd), "gravity": arr(&self.gravity),
            "mass_x": rows(&cd.mass), "coriolis_x": rows(&cd.coriolis),
            "gravity_x": arr(&cd.gravity), "gravity_exact": arr(&self.gravity_exact),
            "gravity_model": self.model.params().gravity().name(),
            "qdd": arr(&self.qdd),
            "adhesion": {
                "force": arr(&adh.force), "moment": arr(&adh.moment),
                "normal_force": adh.normal_force, "preload": self.cups.preload(),
                "detach": adh.detach, "slip": adh.slip, "tip": adh.tip, "twist": adh.twist,
                "shear": adh.shear, "margin": adh.margin, "limit": adh.limit.name(),
            },
        })
    }
}
