//! `skinbot inspect`: the model at one state.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use serde_json::json;
use skinbot_core::{adhesion, Gravity, Guards, Model, RobotParams, SuctionCups};

use crate::CliError;

/// Arguments of `skinbot inspect`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example: skinbot inspect --q 0.785,1.7,0.6 --qd 0.1,0,-0.2 --json")]
pub struct Args {
    /// Joint position θr,θs,θp in RADIANS (rotation, ball-screw angle, pitch); r = k·θs.
    #[arg(long, value_name = "θr,θs,θp", allow_hyphen_values = true, value_parser = parse_vec3)]
    q: Vector3<f64>,
    /// Joint velocity θ̇r,θ̇s,θ̇p in RADIANS PER SECOND [default: 0,0,0].
    #[arg(long, value_name = "θ̇r,θ̇s,θ̇p", allow_hyphen_values = true, value_parser = parse_vec3)]
    qd: Option<Vector3<f64>>,
    /// Joint acceleration for the adhesion wrench, rad/s² [default: 0].
    #[arg(long, value_name = "θ̈r,θ̈s,θ̈p", allow_hyphen_values = true, value_parser = parse_vec3)]
    qdd: Option<Vector3<f64>>,
    /// The gravity potential of the joint model (overrides the robot file's `gravity`).
    #[arg(long, value_enum)]
    gravity: Option<GravityArg>,
    /// Inclination α of the equivalent plane in DEGREES (overrides the robot file).
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    alpha_deg: Option<f64>,
    /// TOML file with a [robot] table (m1 kg, r1 m, L or length m, k m/rad, g m/s²,
    /// alpha_deg °, gravity) and optionally an [adhesion] table (the cups); fields left out
    /// keep the paper's values; a scenario file works too. Default: the paper's Section 5
    /// robot and MODEL.md section 9's cups.
    #[arg(long, value_name = "FILE")]
    robot: Option<PathBuf>,
    /// Print one JSON object (full f64 precision) instead of the report.
    #[arg(long)]
    json: bool,
}

/// `--gravity paper|exact`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum GravityArg {
    /// eq. (4) as printed
    Paper,
    /// MODEL.md section 8
    Exact,
}

fn parse_vec3(s: &str) -> Result<Vector3<f64>, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers, got {} in {s:?}",
            parts.len()
        ));
    }
    let mut v = Vector3::zeros();
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f64>()
            .map_err(|_| format!("{p:?} is not a number"))?;
        if !v[i].is_finite() {
            return Err(format!("{p:?} is not finite"));
        }
    }
    Ok(v)
}

fn rows(m: &Matrix3<f64>) -> serde_json::Value {
    json!([
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]]
    ])
}

fn arr(v: &Vector3<f64>) -> serde_json::Value {
    json!([v.x, v.y, v.z])
}

/// The parameters under `gravity` (refused only for a slope beyond the paper potential's 90°).
fn with_gravity(p: RobotParams<f64>, gravity: Gravity) -> Result<RobotParams<f64>, CliError> {
    p.with_gravity(gravity)
        .map_err(|e| CliError::Input(format!("--gravity {}: {e}", gravity.name())))
}

/// Runs `skinbot inspect`.
pub fn main(a: Args) -> Result<(), CliError> {
    let (mut params, cups) = match &a.robot {
        Some(p) => skinbot_scenario::load_robot(p)?,
        None => (RobotParams::paper(), SuctionCups::paper()),
    };
    match a.gravity {
        Some(GravityArg::Paper) => params = with_gravity(params, Gravity::Paper)?,
        Some(GravityArg::Exact) => params = with_gravity(params, Gravity::Exact)?,
        None => {}
    }
    if let Some(deg) = a.alpha_deg {
        params = params.with_alpha(deg.to_radians()).map_err(|e| {
            let mut msg = String::from("--alpha-deg ");
            // the core's words for the value and the limit, in degrees as the flag is
            let _ = e.write_value_and_limit(&mut msg, "");
            CliError::Input(msg)
        })?;
    }
    let model =
        Model::try_new(params, Guards::paper()).map_err(|e| CliError::Input(e.to_string()))?;
    let q = a.q;
    let qd = a.qd.unwrap_or_else(Vector3::zeros);
    // The guards first: everything below needs J⁻¹.
    let state = || {
        format!(
            "--q {:?},{:?},{:?} --qd {:?},{:?},{:?}",
            q.x, q.y, q.z, qd.x, qd.y, qd.z
        )
    };
    let cd = model
        .cartesian(&q, &qd)
        .map_err(|f| CliError::Input(format!("{}: {f}", state())))?;
    let j = model.jacobian(&q);
    let x = model.forward(&q);
    let xdot = j * qd;
    let jd = model.jacobian_dot(&q, &qd);
    let det = model.det_jacobian(&q);
    let m = model.mass(&q);
    let c = model.coriolis(&q, &qd);
    let cq = model.coriolis_qd(&q, &qd);
    let g = model.gravity(&q);
    let exact = Model::try_new(with_gravity(params, Gravity::Exact)?, Guards::paper())
        .map_err(|e| CliError::Input(e.to_string()))?;
    let g_exact = exact.gravity(&q);
    // every number reported must be a number: JSON would say null, the text inf
    let vectors = [x, xdot, cq, g, cd.gravity, g_exact];
    let matrices = [j, jd, m, c, cd.jacobian_inv, cd.mass, cd.coriolis];
    let mut all = vectors
        .iter()
        .flat_map(|v| v.iter().copied())
        .chain(matrices.iter().flat_map(|v| v.iter().copied()))
        .chain([det]);
    if let Some(bad) = all.find(|v| !v.is_finite()) {
        return Err(CliError::Input(format!(
            "{}: the model overflows at this state ({bad} in the result); give smaller values",
            state()
        )));
    }
    let qdd = a.qdd.unwrap_or_else(Vector3::zeros);
    let adh = adhesion(&model, &cups, &q, &qd, &qdd, &Vector3::zeros()).map_err(|f| {
        let at = format!("{} --qdd {:?},{:?},{:?}", state(), qdd.x, qdd.y, qdd.z);
        match f {
            skinbot_core::Fault::NonFinite { .. } => CliError::Input(format!(
                "{at}: the model overflows at this state (in the adhesion wrench); give smaller values"
            )),
            f => CliError::Input(format!("{at}: {f}")),
        }
    })?;
    if a.json {
        let out = json!({
            "q": arr(&q), "qd": arr(&qd), "x": arr(&x), "xdot": arr(&xdot),
            "jacobian": rows(&j), "jacobian_inv": rows(&cd.jacobian_inv), "jacobian_dot": rows(&jd),
            "det_jacobian": det, "mass": rows(&m), "coriolis": rows(&c), "coriolis_qd": arr(&cq),
            "gravity": arr(&g), "mass_x": rows(&cd.mass), "coriolis_x": rows(&cd.coriolis),
            "gravity_x": arr(&cd.gravity), "gravity_exact": arr(&g_exact),
            "gravity_model": params.gravity().name(),
            "qdd": arr(&qdd),
            "adhesion": {
                "force": arr(&adh.force), "moment": arr(&adh.moment),
                "normal_force": adh.normal_force, "preload": cups.preload(),
                "detach": adh.detach, "slip": adh.slip, "tip": adh.tip, "twist": adh.twist,
                "shear": adh.shear, "margin": adh.margin, "limit": adh.limit.name(),
            },
        });
        crate::say!("{out}");
        return Ok(());
    }
    let p = model.params();
    crate::say!("skinbot inspect: the model of MODEL.md sections 2-4 at one state (SI units)");
    crate::say!(
        "robot: m1 = {} kg, r1 = {} m, L = {} m, k = {} m/rad, g = {} m/s², α = {:.3}°",
        p.m1(),
        p.r1(),
        p.length(),
        p.k(),
        p.g(),
        p.alpha().to_degrees()
    );
    crate::say!(
        "guards: |θp| = {:.3}° ≤ {:.0}°, r = {:.6} m ≥ {} m: OK",
        q.z.to_degrees().abs(),
        model.guards().pitch_max().to_degrees(),
        p.k() * q.y,
        model.guards().r_min()
    );
    crate::say!();
    vec_line("q (rad)", &q);
    vec_line("q̇ (rad/s)", &qd);
    vec_line("x (m), eq. 8", &x);
    vec_line("ẋ = J q̇ (m/s)", &xdot);
    mat_block("J, eq. 10 (E5)", &j);
    crate::say!("det J = {det:.9e}   (-k r² cos θp)");
    mat_block("J⁻¹", &cd.jacobian_inv);
    mat_block("J̇", &jd);
    mat_block("M (kg·m², kg), eq. 7 (E1, E4)", &m);
    mat_block("C (Christoffel, E2)", &c);
    vec_line("C q̇", &cq);
    vec_line("G, eq. 7 (E3, E4)", &g);
    mat_block("Mx = J⁻ᵀ M J⁻¹ (kg), eq. 18", &cd.mass);
    mat_block("Cx = J⁻ᵀ (C − M J⁻¹ J̇) J⁻¹ (kg/s), E7", &cd.coriolis);
    vec_line("Gx = J⁻ᵀ G (N)", &cd.gravity);
    vec_line("G_exact (MODEL.md §8)", &g_exact);
    crate::say!(
        "gravity model: {} · adhesion at q̈ = [{}, {}, {}] rad/s² (MODEL.md §9):",
        params.gravity().name(),
        qdd.x,
        qdd.y,
        qdd.z
    );
    vec_line("  F on the holder (N)", &adh.force);
    vec_line("  M on the holder (N·m)", &adh.moment);
    crate::say!(
        "  N = {:.3} N (preload {:.3} N) · detach {:.4} · slip {:.4} · tip {:.4} · twist {:.4} · margin {:.4} ({})",
        adh.normal_force,
        cups.preload(),
        adh.detach,
        adh.slip,
        adh.tip,
        adh.twist,
        adh.margin,
        adh.limit
    );
    Ok(())
}

fn vec_line(name: &str, v: &Vector3<f64>) {
    crate::say!("{name:<22} [{:>14.6e} {:>14.6e} {:>14.6e}]", v.x, v.y, v.z);
}

fn mat_block(name: &str, m: &Matrix3<f64>) {
    crate::say!("{name}");
    for r in 0..3 {
        crate::say!(
            "    [{:>14.6e} {:>14.6e} {:>14.6e}]",
            m[(r, 0)],
            m[(r, 1)],
            m[(r, 2)]
        );
    }
}
