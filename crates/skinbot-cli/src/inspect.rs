//! `skinbot inspect`: the model at one state.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use skinbot_core::Gravity;
use skinbot_scenario::inspect::{inspect, InspectError, InspectRequest, Inspection};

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

/// Runs `skinbot inspect`.
pub fn main(a: Args) -> Result<(), CliError> {
    let request = InspectRequest {
        q: a.q,
        qd: a.qd,
        qdd: a.qdd,
        gravity: a.gravity.map(|g| match g {
            GravityArg::Paper => Gravity::Paper,
            GravityArg::Exact => Gravity::Exact,
        }),
        alpha_deg: a.alpha_deg,
        robot: a.robot.as_deref(),
    };
    let out = inspect(&request).map_err(|e| match e {
        InspectError::Robot(e) => CliError::from(e),
        InspectError::Input(msg) => CliError::Input(msg),
    })?;
    if a.json {
        crate::say!("{}", out.to_json());
    } else {
        print_model(&out);
        print_adhesion(&out);
    }
    Ok(())
}

/// The robot, the guards, the state and the model's terms at it.
fn print_model(out: &Inspection) {
    let (model, q, cd) = (&out.model, &out.q, &out.cartesian);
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
    vec_line("q (rad)", q);
    vec_line("q̇ (rad/s)", &out.qd);
    vec_line("x (m), eq. 8", &out.x);
    vec_line("ẋ = J q̇ (m/s)", &out.xdot);
    mat_block("J, eq. 10 (E5)", &out.jacobian);
    crate::say!("det J = {:.9e}   (-k r² cos θp)", out.det_jacobian);
    mat_block("J⁻¹", &cd.jacobian_inv);
    mat_block("J̇", &out.jacobian_dot);
    mat_block("M (kg·m², kg), eq. 7 (E1, E4)", &out.mass);
    mat_block("C (Christoffel, E2)", &out.coriolis);
    vec_line("C q̇", &out.coriolis_qd);
    vec_line("G, eq. 7 (E3, E4)", &out.gravity);
    mat_block("Mx = J⁻ᵀ M J⁻¹ (kg), eq. 18", &cd.mass);
    mat_block("Cx = J⁻ᵀ (C − M J⁻¹ J̇) J⁻¹ (kg/s), E7", &cd.coriolis);
    vec_line("Gx = J⁻ᵀ G (N)", &cd.gravity);
    vec_line("G_exact (MODEL.md §8)", &out.gravity_exact);
}

/// The gravity model and the holder's adhesion at q̈.
fn print_adhesion(out: &Inspection) {
    let (qdd, adh) = (&out.qdd, &out.adhesion);
    crate::say!(
        "gravity model: {} · adhesion at q̈ = [{}, {}, {}] rad/s² (MODEL.md §9):",
        out.model.params().gravity().name(),
        qdd.x,
        qdd.y,
        qdd.z
    );
    vec_line("  F on the holder (N)", &adh.force);
    vec_line("  M on the holder (N·m)", &adh.moment);
    crate::say!(
        "  N = {:.3} N (preload {:.3} N) · detach {:.4} · slip {:.4} · tip {:.4} · twist {:.4} · margin {:.4} ({})",
        adh.normal_force,
        out.cups.preload(),
        adh.detach,
        adh.slip,
        adh.tip,
        adh.twist,
        adh.margin,
        adh.limit
    );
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
