//! `skinbot check`: a scenario read, validated and, for a mission, planned; what a run of it
//! would hold, its margin map and its inspection's plan. Nothing runs.

use std::path::PathBuf;

use skinbot_scenario::{Override, Scenario};
use skinbot_sim::inspection::InspectionPlan;
use skinbot_sim::Mission;

use crate::logging::log_bytes;
use crate::CliError;

/// Arguments of `skinbot check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scenario file (TOML; see docs/scenario.md).
    scenario: PathBuf,
    /// Override a value of the scenario: KEY=VALUE with KEY a TOML path (robot.m1=7.5,
    /// controller.blf.k1=[8,8,8], controller.kind=smc); repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::parse_override)]
    set: Vec<Override>,
}

/// Runs `skinbot check`.
pub fn main(a: CheckArgs) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    // planned here: reading a scenario plans nothing
    match s.mission().map(skinbot_run::plan::mission).transpose()? {
        Some(m) => mission(&a, &s, &m),
        None => {
            plane(&a, &s);
            Ok(())
        }
    }
}

/// A mission's: the plan's size, its log's, the margin map and the inspection's plan.
fn mission(a: &CheckArgs, s: &Scenario, m: &Mission) -> Result<(), CliError> {
    let every = skinbot_run::decimation(s, None).map_err(CliError::Input)?;
    let samples = m.log_samples(every);
    let rate = u64::from(m.walk.rate_hz) / every;
    crate::say!(
        "{}: ok (mission {:?}: {} path points, {} phases planned, every foothold within reach; \
         {} control steps at {} Hz; the default log at {rate} Hz holds {samples} samples, about {:.1} MB)",
        a.scenario.display(),
        s.name(),
        m.path.len(),
        m.phases.len(),
        m.log_samples(1),
        m.walk.rate_hz,
        log_bytes(samples, Some(m)) as f64 / 1e6
    );
    print_margin_map(m);
    if let Some(plan) = &m.inspection {
        print_inspection_plan(plan, m.phases.len(), m.phase_ns());
    }
    Ok(())
}

/// A run on the plane's: its steps and its log's size.
fn plane(a: &CheckArgs, s: &Scenario) {
    let sim = &s.simulation();
    crate::say!(
        "{}: ok (scenario {:?}, controller {}, {} s at {} Hz: {} control steps, {} RK4 steps; \
         a full-rate log holds {} samples, about {:.1} MB)",
        a.scenario.display(),
        s.name(),
        s.kind().name(),
        sim.duration_s(),
        sim.control_rate_hz(),
        sim.steps(),
        sim.steps() * u64::from(sim.substeps()),
        sim.steps(),
        log_bytes(sim.steps(), None) as f64 / 1e6
    );
}

/// An inspection's plan: its stripes and phases, the target's areas by kind, and the
/// coverage the route would give with the foot exactly on it.
fn print_inspection_plan(plan: &InspectionPlan, phases: usize, phase_ns: u64) {
    let r = &plan.route;
    let p = plan.planned();
    let hours = phases as f64 * phase_ns as f64 * 1e-9 / 3600.0;
    crate::say!(
        "inspection plan: {} stripes planned ({:.4} m apart), {} intervals walked, a path of {:.1} m in {phases} phases (about {hours:.2} h of robot time)",
        r.stripes_planned,
        r.spacing,
        r.stripes.len(),
        r.length
    );
    let reachable = p.target_area_m2 - p.unreachable_area_m2 - p.owed_area_m2;
    crate::say!(
        "  target {:.3} m² (keep-outs {:.3} m² excluded): reachable {reachable:.3} m², unreachable {:.3} m², owed to a person {:.3} m² (too near a keep-out for any foothold to see)",
        p.target_area_m2,
        p.keep_out_area_m2,
        p.unreachable_area_m2,
        p.owed_area_m2
    );
    crate::say!(
        "  planned coverage {:.2} % of the target, {:.2} % of the reachable skin, overlap {:.1} %",
        100.0 * p.coverage,
        100.0 * p.reachable_coverage,
        100.0 * p.overlap
    );
}

/// The mission's static margin map (MODEL.md section 12) every 15°, and its minimum.
fn print_margin_map(m: &Mission) {
    let rows = skinbot_run::margin::static_margin(&m.walk, 15.0);
    if rows.is_empty() {
        return;
    }
    crate::say!(
        "static margin m_s(φ) at rest, the worst stance of either frame holding (±φ alike):"
    );
    crate::say!("  {:>6}  {:>9}  limit", "φ (°)", "m_s");
    for r in &rows {
        crate::say!("  {:>6.0}  {:>9.6}  {}", r.phi_deg, r.margin, r.limit);
    }
    if let Some(min) = skinbot_run::margin::static_margin_min(&m.walk) {
        crate::say!(
            "  minimum {:.6} ({}) at φ = {:.1}°",
            min.margin,
            min.limit,
            min.phi_deg
        );
    }
}
