//! `skinbot compare`: the paper's Table 1, reproduced beside its published numbers.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;
use skinbot_scenario::Scenario;
use skinbot_sim::ControllerKind;

use crate::logging::LogArgs;
use crate::CliError;
use skinbot_files::Plan;
use skinbot_plot::Series;
use skinbot_run::compare::{self, Part, Seen};
use skinbot_run::Summary;

/// Arguments of `skinbot compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scenario file; it is run once with each controller (same robot, reference,
    /// disturbance and initial state).
    scenario: PathBuf,
    /// Override a value of the scenario: KEY=VALUE with KEY a TOML path (robot.m1=7.5);
    /// repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::parse_override)]
    set: Vec<skinbot_scenario::Override>,
    /// Print the comparison as JSON.
    #[arg(long)]
    json: bool,
    /// Also draw both runs on shared axes (Figs. 5 and 6) into DIR.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Directory for the two MCAP logs, `<scenario>-blf-fuzzy.mcap` and `<scenario>-smc.mcap`.
    #[arg(
        long,
        value_name = "DIR",
        default_value = ".",
        conflicts_with = "no_log"
    )]
    log_dir: PathBuf,
    /// The logs' rate and encoding, or none.
    #[command(flatten)]
    log: LogArgs,
}

/// The paper's Table 1 (error ranges, m): sliding mode, then backstepping with output
/// constraint, per axis.
pub const PAPER_TABLE_1: [(&str, [f64; 2], [f64; 2]); 3] = [
    ("x1", [0.0, 0.06], [-0.002, 0.002]),
    ("y1", [-0.03, 0.0], [-0.002, 0.005]),
    ("z1", [0.0, 0.04], [-0.003, 0.004]),
];

const SMC_NOTE: &str = "The sliding-mode law is MODEL.md section 6's (s = ė1 + Λe1, Fx = −Γ sat(s/δ)): the paper does not give one.";

/// Runs `skinbot compare`.
pub fn main(a: Args) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    let every = a.log.every(&s)?;
    // planned once, walked with each controller
    let mission = s.mission().map(skinbot_run::plan::mission).transpose()?;
    let targets = ControllerKind::ALL.map(|k| a.log_dir.join(compare::log_name(&s, k)));
    plan_outputs(&a, &s, mission.as_ref(), every, &targets)?;
    let log = |kind: ControllerKind| a.log.spec(&targets[kind.index()], every);
    let mut series = ControllerKind::ALL.map(|k| {
        let mut one = Series::default();
        one.scenario = s.name().to_string();
        one.controller = k.name().to_string();
        one
    });
    let parts = compare::compare(&s, mission.as_ref(), &log, &mut |kind, seen| {
        if let (Some(_), Seen::Plane(smp)) = (&a.plot, seen) {
            series[kind.index()].push(smp);
        }
        !skinbot_files::signals::stop_requested()
    })?;
    match &mission {
        Some(m) => crate::mission::compared(&s, m, parts, a.json, a.plot.as_deref()),
        None => plane(&a, &s, parts, &series),
    }
}

/// Every output (both logs, every figure) checked against the input and each other before
/// anything runs, and the logs' directory made.
fn plan_outputs(
    a: &Args,
    s: &Scenario,
    mission: Option<&skinbot_sim::Mission>,
    every: u64,
    targets: &[PathBuf],
) -> Result<(), CliError> {
    let mut plan = Plan::reading(&[&a.scenario]);
    if !a.log.no_log {
        a.log.check_size(&a.scenario, s, mission, every)?;
        plan.directory("--log-dir", &a.log_dir)?;
        for t in targets {
            plan.output("--log-dir", t)?;
        }
    }
    if let Some(dir) = &a.plot {
        let names: &[&str] = match mission {
            Some(_) => &skinbot_plot::WALK_FIGURES,
            None => &skinbot_plot::COMPARE_FIGURES,
        };
        skinbot_plot::plan_figures(&mut plan, "--plot", dir, names)?;
    }
    if !a.log.no_log {
        std::fs::create_dir_all(&a.log_dir)
            .with_context(|| format!("cannot create {}", a.log_dir.display()))?;
    }
    Ok(())
}

/// The runs on the plane: Table 1 (or its JSON), the figures, and the exit code.
fn plane(
    a: &Args,
    s: &Scenario,
    parts: Vec<(ControllerKind, Part)>,
    series: &[Series],
) -> Result<(), CliError> {
    let mut summaries = Vec::new();
    let mut logs = Vec::new();
    for (_, part) in parts {
        if let Part::Plane { summary, log } = part {
            summaries.push(*summary);
            logs.extend(log);
        }
    }
    let [blf, smc] = summaries.as_slice() else {
        return Err(CliError::Other(anyhow::anyhow!(
            "compare ran {} controllers",
            summaries.len()
        )));
    };
    if a.json {
        print_json(s, blf, smc)?;
    } else {
        print_table(s, blf, smc);
        print_adhesion(blf, smc);
        crate::say!("  note: {SMC_NOTE}");
        for l in &logs {
            crate::say!(
                "  log: {} (open it in Foxglove with foxglove/skinbot-layout.json)",
                l.display()
            );
        }
    }
    if let Some(dir) = &a.plot {
        figures(dir, series, a.json)?;
    }
    faulted(&[blf, smc])
}

/// `compare --json` of runs on the plane.
fn print_json(s: &Scenario, blf: &Summary, smc: &Summary) -> Result<(), CliError> {
    let table: Vec<_> = PAPER_TABLE_1
        .iter()
        .enumerate()
        .map(|(i, (axis, p_smc, p_blf))| {
            json!({
                "axis": axis,
                "smc": {"min": smc.error_min[i], "max": smc.error_max[i]},
                "blf_fuzzy": {"min": blf.error_min[i], "max": blf.error_max[i]},
                "paper_smc": p_smc,
                "paper_blf": p_blf,
            })
        })
        .collect();
    let adhesion = |r: &Summary| json!({"margin_min": r.adhesion_margin_min, "limit": r.adhesion_limit, "time_s": r.adhesion_time_s, "normal_force_total_variation": r.normal_force_total_variation});
    let out = json!({
        "scenario": s.name(),
        "table_1": table,
        "torque_total_variation": {"blf_fuzzy": blf.torque_total_variation, "smc": smc.torque_total_variation},
        "adhesion": {"blf_fuzzy": adhesion(blf), "smc": adhesion(smc)},
        "runs": [blf, smc],
        "note": SMC_NOTE,
    });
    crate::say!(
        "{}",
        serde_json::to_string_pretty(&out).context("cannot encode")?
    );
    Ok(())
}

/// Table 1 beside the paper's, the torques' total variation and the barrier.
fn print_table(s: &Scenario, blf: &Summary, smc: &Summary) {
    crate::say!(
        "Table 1: position tracking errors, scenario {} ({} s)",
        s.name(),
        s.simulation().duration_s()
    );
    let range = |a: f64, b: f64| format!("({a:.5}, {b:.5})");
    let paper = |r: &[f64; 2]| format!("({}, {})", r[0], r[1]);
    crate::say!(
        "  {:<6} {:<24} {:<16} {:<24} paper",
        "error",
        "sliding mode, this run",
        "paper",
        "BLF-fuzzy, this run"
    );
    for (i, (axis, p_smc, p_blf)) in PAPER_TABLE_1.iter().enumerate() {
        crate::say!(
            "  {:<6} {:<24} {:<16} {:<24} {}",
            axis,
            range(smc.error_min[i], smc.error_max[i]),
            paper(p_smc),
            range(blf.error_min[i], blf.error_max[i]),
            paper(p_blf)
        );
    }
    crate::say!("  (error ranges in m)");
    crate::say!("  torque total variation Σ|Δτ| (N·m), τr τs τp:");
    for r in [blf, smc] {
        crate::say!(
            "    {:<10} {:>14.1} {:>14.1} {:>14.1}",
            r.controller,
            r.torque_total_variation[0],
            r.torque_total_variation[1],
            r.torque_total_variation[2]
        );
    }
    for r in [blf, smc] {
        let end = match r.faults.first() {
            None if r.completed => "completed".to_string(),
            f => format!(
                "ended early: {}",
                f.map(|f| f.message.clone()).unwrap_or_default()
            ),
        };
        crate::say!(
            "  {:<10} barrier usage max {:.3}, samples past ±b: {}, {}",
            r.controller,
            r.barrier_usage_max,
            r.barrier_violations,
            end
        );
    }
}

/// The holder's adhesion under each controller.
fn print_adhesion(blf: &Summary, smc: &Summary) {
    crate::say!(
        "  adhesion of the holder (docs/MODEL.md §9; the paper's question: does chattering shake the cups loose?):"
    );
    crate::say!(
        "    {:<10} {:>10} {:>8} {:>10} {:>12} {:>12} {:>16}",
        "",
        "min margin",
        "limit",
        "at t (s)",
        "N min (N)",
        "N max (N)",
        "Σ|ΔN| (N)"
    );
    for r in [blf, smc] {
        crate::say!(
            "    {:<10} {:>10.3} {:>8} {:>10.3} {:>12.1} {:>12.1} {:>16.1}",
            r.controller,
            r.adhesion_margin_min,
            r.adhesion_limit,
            r.adhesion_time_s,
            r.normal_force_min,
            r.normal_force_max,
            r.normal_force_total_variation
        );
    }
    if blf.adhesion_margin_min <= 0.0 || smc.adhesion_margin_min <= 0.0 {
        crate::say!("    (a margin ≤ 0: the cups let go; with the paper's trajectory, 1-2 m from the joint axis, no 0.2 m robot is held: see the README)");
    }
    crate::say!("    (the monitor uses the paper's model as the plant does: eq. 1's inertia and eq. 4's centre of mass are not one rigid body, docs/MODEL.md §9)");
}

/// Figs. 5 and 6 of both runs on shared axes, unless a run has no sample to draw.
fn figures(dir: &std::path::Path, series: &[Series], json: bool) -> Result<(), CliError> {
    let empty: Vec<&str> = series
        .iter()
        .filter(|s| s.samples == 0)
        .map(|s| s.controller.as_str())
        .collect();
    if !empty.is_empty() {
        if !json {
            crate::say!(
                "  no figures: {} ended at t = 0 with no samples",
                empty.join(" and ")
            );
        }
        return Ok(());
    }
    let files = skinbot_plot::compare_figures(dir, &series[0], &series[1])?;
    if !json {
        for f in files {
            crate::say!("  figure: {}", f.display());
        }
    }
    Ok(())
}

/// The table is printed either way; the exit code says whether both runs completed.
fn faulted(runs: &[&Summary]) -> Result<(), CliError> {
    let faulted: Vec<String> = runs
        .iter()
        .filter(|r| !r.completed)
        .map(|r| {
            let f = r.faults.first();
            format!(
                "{} ended in a fault: {} at t = {:.3} s",
                r.controller,
                f.map(|f| f.message.as_str()).unwrap_or(""),
                f.map_or(0.0, |f| f.time_s)
            )
        })
        .collect();
    if faulted.is_empty() {
        Ok(())
    } else {
        Err(CliError::Faulted(faulted.join("; ")))
    }
}
