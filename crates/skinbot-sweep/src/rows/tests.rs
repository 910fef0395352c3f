//! The table a sweep's rows become: its columns for runs and for walks, and a case that did
//! not run (NULL metrics, its reason in `fault`); the totals of a table in [`totals`].

use super::*;
use skinbot_run::{CoverageReport, FaultEntry, InspectionSummary, MarginRow};

/// The sweep of a base scenario `base.toml` of `scenario` and a sweep file `sweep.toml` of
/// `sweep` (after `scenario = "base.toml"`), written to a directory of its own for `name`.
fn sweep_in(name: &str, scenario: &str, sweep: &str) -> Sweep {
    // tests run in parallel and load the same sweeps: one directory a load
    static LOADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = LOADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "skinbot-sweep-rows-{}-{name}-{n}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), scenario).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        format!("scenario = \"base.toml\"\n{sweep}"),
    )
    .unwrap();
    let s = Sweep::load(&dir.join("sweep.toml")).expect("the test sweep");
    std::fs::remove_dir_all(&dir).unwrap();
    s
}

/// A sweep of runs: a number (`k1`), a vector (`friction.coulomb`) and a text
/// (`robot.gravity`), with both controllers, seed 7.
fn run_sweep() -> Sweep {
    sweep_in(
        "runs",
        "name = \"t\"\n[controller.blf]\nk1 = [10.0, 10.0, 10.0]\n",
        "seed = 7\ncontrollers = [\"blf-fuzzy\", \"smc\"]\n\
         [[parameter]]\nkey = \"controller.blf.k1\"\nname = \"k1\"\nvalues = [8.0, 12.0]\n\
         [[parameter]]\nkey = \"friction.coulomb\"\nvalues = [[0.2, 0.25, 0.3]]\n\
         [[parameter]]\nkey = \"robot.gravity\"\nvalues = [\"paper\", \"exact\"]\n",
    )
}

/// A sweep of walks along a drawn path, over the clearance.
fn mission_sweep() -> Sweep {
    sweep_in(
        "walks",
        "name = \"w\"\n[mission]\npath = [[0.0, 45.0], [1.0, 45.0]]\n",
        "[[parameter]]\nkey = \"mission.clearance\"\nvalues = [0.02, 0.03]\n",
    )
}

/// The values of case `k1`, `coulomb`, `gravity` of [`run_sweep`].
fn run_values(k1: f64, gravity: &str) -> Vec<Value> {
    vec![
        Value::Float(k1),
        Value::Array(vec![
            Value::Float(0.2),
            Value::Float(0.25),
            Value::Float(0.3),
        ]),
        Value::String(gravity.into()),
    ]
}

/// A run's summary: errors within ±4 mm, torque total variation 1 + 2 + 0.5 N·m, no fault.
fn summary() -> Summary {
    Summary {
        scenario: "t".into(),
        controller: "blf-fuzzy",
        duration_s: 20.0,
        periods: 20_000,
        completed: true,
        interrupted: false,
        error_min: [-0.001, -0.004, 0.0],
        error_max: [0.002, 0.003, 0.001],
        error_rms: [0.001, 0.002, 0.0005],
        barrier: [0.005; 3],
        barrier_usage_max: 0.8,
        barrier_violations: 0,
        torque_max_abs: [4.0, 5.0, 6.0],
        torque_total_variation: [1.0, 2.0, 0.5],
        approximation_error_rms: [0.1, 0.2, 0.3],
        adhesion_margin_min: 0.25,
        adhesion_limit: "slip",
        adhesion_time_s: 1.5,
        normal_force_min: 100.0,
        normal_force_max: 200.0,
        normal_force_total_variation: 30.0,
        faults: Vec::new(),
    }
}

/// A walk's summary along a drawn path: static margins 0.5, 0.2, 0.7 (0.2 the least).
fn walk_summary() -> WalkSummary {
    let margin = |phi_deg: f64, margin: f64| MarginRow {
        phi_deg,
        margin,
        limit: "detach",
    };
    WalkSummary {
        scenario: "w".into(),
        controller: "blf-fuzzy",
        mission: true,
        completed: true,
        interrupted: false,
        phases_planned: 12,
        steps: 12,
        distance_m: 1.0,
        elapsed_s: 60.0,
        clearance_min: 0.015,
        adhesion_margin_min: 0.4,
        adhesion_limit: "tip",
        adhesion_phase: Some(3),
        error_max_abs_m: 0.003,
        skin_contact: Vec::new(),
        static_margin: vec![margin(0.0, 0.5), margin(5.0, 0.2), margin(10.0, 0.7)],
        phases: Vec::new(),
        fault: None,
        inspection: None,
    }
}

/// An inspection's part of a summary: 90% covered of 2 m², along 3 m.
fn inspection() -> InspectionSummary {
    InspectionSummary {
        seen: CoverageReport {
            coverage: 0.9,
            reachable_coverage: 0.95,
            overlap: 0.1,
            target_area_m2: 2.0,
            covered_area_m2: 1.8,
            unreachable_area_m2: 0.05,
            owed_area_m2: 0.01,
            keep_out_area_m2: 0.2,
            missed_regions: Vec::new(),
        },
        stripes: Vec::new(),
        path_m: 3.0,
        wall_s: 0.0,
        adhesion_margin_min_at: None,
    }
}

/// The f64 column `name` of `t`, NaN written as `None` so that columns compare.
fn col(t: &Table, name: &str) -> Vec<Option<f64>> {
    assert!(t.column(name).is_some(), "no column {name}: {:?}", t.names);
    t.f64s(name)
        .iter()
        .map(|x| (!x.is_nan()).then_some(*x))
        .collect()
}

/// The text column `name` of `t`.
fn strs(t: &Table, name: &str) -> Vec<String> {
    match t.column(name) {
        Some(Column::Str(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}

/// The flag column `name` of `t`.
fn bools(t: &Table, name: &str) -> Vec<bool> {
    match t.column(name) {
        Some(Column::Bool(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}

/// The integer column `name` of `t`.
fn ints(t: &Table, name: &str) -> Vec<i64> {
    match t.column(name) {
        Some(Column::I64(v)) => v.clone(),
        other => panic!("{name}: {other:?}"),
    }
}

#[test]
fn a_run_sweep_has_the_case_the_parameter_and_the_run_columns() {
    let s = run_sweep();
    let mut faulted = summary();
    faulted.completed = false;
    faulted.barrier_violations = 2;
    faulted.adhesion_margin_min = -0.5;
    faulted.adhesion_limit = "detach";
    faulted.faults = vec![FaultEntry {
        time_s: 3.0,
        kind: "barrier_reached",
        message: "barrier reached on x".into(),
    }];
    let rows = [
        Row {
            case: 0,
            controller: "blf-fuzzy",
            values: run_values(8.0, "paper"),
            outcome: Ok(Ran::Run(Box::new(summary()))),
        },
        Row {
            case: 0,
            controller: "smc",
            values: run_values(8.0, "paper"),
            outcome: Err("robot.m1 = -1: must be finite and > 0".into()),
        },
        Row {
            case: 3,
            controller: "blf-fuzzy",
            values: run_values(12.0, "exact"),
            outcome: Ok(Ran::Run(Box::new(faulted))),
        },
    ];
    let t = table(&s, &rows);
    let names = [
        "case",
        "seed",
        "controller",
        "k1",
        "friction.coulomb[0]",
        "friction.coulomb[1]",
        "friction.coulomb[2]",
        "robot.gravity",
        "error_min_x",
        "error_min_y",
        "error_min_z",
        "error_max_x",
        "error_max_y",
        "error_max_z",
        "error_rms_x",
        "error_rms_y",
        "error_rms_z",
        "error_max_abs",
        "barrier_usage_max",
        "torque_max_abs_r",
        "torque_max_abs_s",
        "torque_max_abs_p",
        "torque_tv_r",
        "torque_tv_s",
        "torque_tv_p",
        "torque_tv",
        "approximation_error_rms_x",
        "approximation_error_rms_y",
        "approximation_error_rms_z",
        "adhesion_margin_min",
        "normal_force_min",
        "normal_force_max",
        "normal_force_tv",
        "adhesion_limit",
        "periods",
        "completed",
        "within_barrier",
        "attached",
        "fault",
    ];
    assert_eq!(t.names, names);
    assert_eq!(t.rows(), 3);
    assert_eq!(ints(&t, "case"), [0, 0, 3]);
    assert_eq!(ints(&t, "seed"), [7, 7, 7]);
    assert_eq!(strs(&t, "controller"), ["blf-fuzzy", "smc", "blf-fuzzy"]);
    assert_eq!(col(&t, "k1"), [Some(8.0), Some(8.0), Some(12.0)]);
    assert_eq!(col(&t, "friction.coulomb[1]"), [Some(0.25); 3]);
    assert_eq!(strs(&t, "robot.gravity"), ["paper", "paper", "exact"]);
    // the largest |e1| of either end of any axis, and the three joints' variations added
    assert_eq!(col(&t, "error_max_abs"), [Some(0.004), None, Some(0.004)]);
    assert_eq!(col(&t, "error_min_y"), [Some(-0.004), None, Some(-0.004)]);
    assert_eq!(col(&t, "torque_tv"), [Some(3.5), None, Some(3.5)]);
    assert_eq!(col(&t, "torque_max_abs_s"), [Some(5.0), None, Some(5.0)]);
    assert_eq!(col(&t, "normal_force_tv"), [Some(30.0), None, Some(30.0)]);
    assert_eq!(
        col(&t, "adhesion_margin_min"),
        [Some(0.25), None, Some(-0.5)]
    );
    assert_eq!(strs(&t, "adhesion_limit"), ["slip", "", "detach"]);
    assert_eq!(ints(&t, "periods"), [20_000, 0, 20_000]);
    assert_eq!(bools(&t, "completed"), [true, false, false]);
    assert_eq!(bools(&t, "within_barrier"), [true, false, false]);
    assert_eq!(bools(&t, "attached"), [true, false, false]);
    assert_eq!(
        strs(&t, "fault"),
        [
            "",
            "invalid scenario: robot.m1 = -1: must be finite and > 0",
            "barrier reached on x"
        ]
    );
    // every metric of the case that did not run is NaN (NULL in Parquet)
    for name in &names[8..33] {
        assert_eq!(col(&t, name)[1], None, "{name}");
    }
}

#[test]
fn a_walk_sweep_has_the_walk_columns() {
    let s = mission_sweep();
    let mut inspected = walk_summary();
    inspected.inspection = Some(inspection());
    inspected.completed = false;
    inspected.steps = 5;
    inspected.adhesion_margin_min = -0.1;
    inspected.fault = Some("phase 5: adhesion lost".into());
    let row = |case: u64, outcome: Result<Ran, String>| Row {
        case,
        controller: "blf-fuzzy",
        values: vec![Value::Float(0.02 + 0.01 * case as f64)],
        outcome,
    };
    let rows = [
        row(0, Ok(Ran::Walk(Box::new(walk_summary())))),
        row(1, Ok(Ran::Walk(Box::new(inspected)))),
        // a run among walks has no walk's metrics
        row(1, Ok(Ran::Run(Box::new(summary())))),
        row(
            1,
            Err("mission.clearance = 0: must be finite, in (0, 1000)".into()),
        ),
    ];
    let t = table(&s, &rows);
    let names = [
        "case",
        "seed",
        "controller",
        "mission.clearance",
        "coverage",
        "reachable_coverage",
        "overlap",
        "target_area_m2",
        "covered_area_m2",
        "unreachable_area_m2",
        "owed_area_m2",
        "path_m",
        "adhesion_margin_min",
        "static_margin_min",
        "clearance_min",
        "error_max_abs",
        "distance_m",
        "elapsed_s",
        "adhesion_limit",
        "steps",
        "phases_planned",
        "completed",
        "attached",
        "fault",
    ];
    assert_eq!(t.names, names);
    assert_eq!(col(&t, "mission.clearance")[1], Some(0.03));
    // a drawn path has no coverage; an inspection's is its own
    assert_eq!(col(&t, "coverage"), [None, Some(0.9), None, None]);
    assert_eq!(col(&t, "path_m"), [None, Some(3.0), None, None]);
    assert_eq!(
        col(&t, "static_margin_min"),
        [Some(0.2), Some(0.2), None, None]
    );
    assert_eq!(col(&t, "error_max_abs")[0], Some(0.003));
    assert_eq!(ints(&t, "steps"), [12, 5, 0, 0]);
    assert_eq!(ints(&t, "phases_planned"), [12, 12, 0, 0]);
    assert_eq!(bools(&t, "completed"), [true, false, false, false]);
    assert_eq!(bools(&t, "attached"), [true, false, false, false]);
    assert_eq!(strs(&t, "adhesion_limit"), ["tip", "tip", "", ""]);
    assert_eq!(
        strs(&t, "fault"),
        [
            "",
            "phase 5: adhesion lost",
            "invalid scenario: its case is not of the sweep's kind (a run among walks or a walk among runs)",
            "invalid scenario: mission.clearance = 0: must be finite, in (0, 1000)",
        ]
    );
}

/// With no case that ran, the base scenario says which table it is.
#[test]
fn a_sweep_of_which_nothing_ran_is_of_its_base_scenario_kind() {
    let failed = |values: Vec<Value>| Row {
        case: 0,
        controller: "blf-fuzzy",
        values,
        outcome: Err("no".into()),
    };
    let walks = table(&mission_sweep(), &[failed(vec![Value::Float(0.02)])]);
    assert!(walks.column("coverage").is_some() && walks.column("within_barrier").is_none());
    let runs = table(&run_sweep(), &[failed(run_values(8.0, "paper"))]);
    assert!(runs.column("within_barrier").is_some() && runs.column("coverage").is_none());
    assert_eq!(col(&runs, "torque_tv"), [None]);
}

mod totals;
