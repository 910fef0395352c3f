//! The paper's closed loop (MODEL.md section 7) and the other shipped scenarios, against
//! the paper's Table 1 and the barrier invariant.

use skinbot_scenario::Scenario;
use skinbot_sim::ControllerKind;
use skinbot_workspace::workspace_root;

/// `sim` run with its own controller through skinbot-run's loop, every sample to `f`.
fn run(
    sim: skinbot_sim::Simulation,
    mut f: impl FnMut(&skinbot_sim::Sample<'_>),
) -> skinbot_sim::RunResult {
    skinbot_run::drive::run(sim, |s| {
        f(s);
        true
    })
}

fn load(name: &str) -> Scenario {
    Scenario::load(&workspace_root().join(name)).expect("valid scenario")
}

/// Table 1, backstepping with output constraint: (min, max) of e1 per axis, m.
const PAPER_BLF: [[f64; 2]; 3] = [[-0.002, 0.002], [-0.002, 0.005], [-0.003, 0.004]];

#[test]
fn paper_blf_stays_inside_the_barrier_with_table_1_sized_errors() {
    let s = load("scenarios/paper.toml");
    let b = s.blf().bounds();
    let mut samples = 0u64;
    let r = run(s.to_simulation(ControllerKind::BlfFuzzy), |smp| {
        samples += 1;
        for i in 0..3 {
            assert!(
                smp.out.e1[i].abs() < b[i],
                "|e1| ≥ b at t = {} on axis {i}",
                smp.t
            );
        }
    });
    assert!(r.completed, "{:?}", r.faults);
    assert_eq!(samples, 20_000);
    assert_eq!(r.metrics.barrier_violations, 0);
    for (i, paper) in PAPER_BLF.iter().enumerate() {
        let ours = r.metrics.error_min[i]
            .abs()
            .max(r.metrics.error_max[i].abs());
        let theirs = paper[0].abs().max(paper[1].abs());
        // "of the size the paper reports": within a factor 3 of the published envelope,
        // and well clear of both zero and the barrier
        assert!(
            ours > theirs / 3.0 && ours < theirs * 3.0,
            "axis {i}: max |e1| {ours} m vs paper {theirs} m"
        );
        assert!(ours < 0.8 * b[i]);
    }
    assert!(r.metrics.barrier_usage_max > 0.2 && r.metrics.barrier_usage_max < 0.8);
}

#[test]
fn smc_chatters_far_more_than_blf() {
    let s = load("scenarios/paper.toml");
    let blf = run(s.to_simulation(ControllerKind::BlfFuzzy), |_| {});
    let smc = run(s.to_simulation(ControllerKind::Smc), |_| {});
    assert!(blf.completed && smc.completed);
    for i in 0..3 {
        let (a, c) = (
            blf.metrics.torque_total_variation[i],
            smc.metrics.torque_total_variation[i],
        );
        assert!(
            c > 100.0 * a,
            "joint {i}: SMC total variation {c} vs BLF {a}"
        );
    }
    // the SMC scenario file selects the same law
    let smc_file = load("scenarios/paper-smc.toml");
    assert_eq!(smc_file.kind(), ControllerKind::Smc);
    let again = run(smc_file.to_simulation(smc_file.kind()), |_| {});
    assert_eq!(
        again.metrics, smc.metrics,
        "paper-smc.toml is the paper scenario under SMC"
    );
}

#[test]
fn changing_slope_is_followed_inside_the_barrier() {
    let s = load("scenarios/changing-slope.toml");
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let r = run(s.to_simulation(s.kind()), |smp| {
        lo = lo.min(smp.slope);
        hi = hi.max(smp.slope);
    });
    assert!(r.completed, "{:?}", r.faults);
    assert_eq!(r.metrics.barrier_violations, 0);
    assert!(
        (lo.to_degrees() - 15.0).abs() < 0.1 && (hi.to_degrees() - 45.0).abs() < 0.1,
        "{lo} {hi}"
    );
}

#[test]
fn inspection_path_ends_at_its_last_waypoint() {
    let s = load("scenarios/inspection-path.toml");
    let mut last = None;
    let r = run(s.to_simulation(s.kind()), |smp| last = Some(smp.out.x));
    assert!(r.completed && r.metrics.barrier_violations == 0);
    let x = last.unwrap();
    assert!(
        (x - nalgebra::Vector3::new(1.0, 1.0, 1.0)).norm() < 0.005,
        "{x:?}"
    );
}

#[test]
fn a_run_past_the_pitch_guard_ends_in_a_fault() {
    let s = load("tests/fixtures/faulting.toml");
    let r = run(s.to_simulation(s.kind()), |smp| {
        assert!(smp.q.z.abs() <= 60f64.to_radians())
    });
    assert!(!r.completed);
    assert_eq!(r.faults.len(), 1);
    assert_eq!(r.faults[0].fault.kind(), "pitch_out_of_range");
    assert!(r.periods > 100 && r.periods < 4000, "{}", r.periods);
}

/// `benches/c/paper_loop.c`, the benchmark's C loop, is an independent program of the same
/// closed loop: its printed numbers are skinbot's run to 1e-9 relative (the same arithmetic in
/// another language and compiler; one ulp anywhere would move them by far less). Needs a C
/// compiler (`cc`), which the machine's toolchain has; under CI a missing one fails.
#[test]
fn the_c_baseline_computes_the_same_run() {
    let dir = skinbot_workspace::scratch("c-baseline");
    let exe = dir.join("paper_loop");
    let src = workspace_root().join("benches/c/paper_loop.c");
    let built = std::process::Command::new("cc")
        .args(["-O2", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(&src)
        .arg("-lm")
        .status();
    match built {
        Ok(st) => assert!(st.success(), "cc failed on {}", src.display()),
        Err(e) if std::env::var("CI").as_deref() != Ok("true") => {
            eprintln!("note: no C compiler ({e}); the C baseline is not checked");
            return;
        }
        Err(e) => panic!("CI needs cc for the C baseline: {e}"),
    }
    let out = std::process::Command::new(&exe)
        .output()
        .expect("the C loop runs");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let r = run(
        load("scenarios/paper.toml").to_simulation(ControllerKind::BlfFuzzy),
        |_| {},
    );
    assert!(r.completed);
    let m = &r.metrics;
    let close = |what: &str, c: f64, ours: f64| {
        assert!(
            (c - ours).abs() <= 1e-9 * ours.abs().max(1e-3),
            "{what}: C {c} against skinbot {ours}"
        );
    };
    let mut axes = 0;
    for line in text.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if let ["axis", i, "e1", lo, hi, "rms", rms, "tau_max", tmax, "tau_tv", tv, "f-phi_rms", fr] =
            w[..]
        {
            let i: usize = i.trim_end_matches(':').parse().expect("axis");
            let v = |s: &str| s.parse::<f64>().expect("a number");
            close("e1 min", v(lo), m.error_min[i]);
            close("e1 max", v(hi), m.error_max[i]);
            close("e1 rms", v(rms), m.error_rms()[i]);
            close("max |τ|", v(tmax), m.torque_max_abs[i]);
            close("Σ|Δτ|", v(tv), m.torque_total_variation[i]);
            close("f − Φ rms", v(fr), m.approximation_rms()[i]);
            axes += 1;
        }
        if let ["barrier_usage_max", u] = w[..] {
            close(
                "barrier usage",
                u.parse().expect("a number"),
                m.barrier_usage_max,
            );
        }
    }
    assert_eq!(axes, 3, "the C loop printed: {text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `Simulation::step_with`, the stepping the Python package's environment and `controller=`
/// use: its controller, a zero residual force and the run's own torques replayed each give the
/// run of `Simulation::run`, bit for bit; a non-finite torque is a fault.
#[test]
fn stepping_by_actuation_is_the_run() {
    use skinbot_sim::{Actuation, Metrics};
    let s = load("scenarios/paper.toml");
    let mut taus = Vec::new();
    let want = run(s.to_simulation(ControllerKind::BlfFuzzy), |smp| {
        taus.push(smp.out.tau)
    });
    let stepped = |act: &dyn Fn(usize) -> Actuation| {
        let mut sim = s.to_simulation(ControllerKind::BlfFuzzy);
        let mut m = Metrics::new(sim.bounds());
        let mut k = 0;
        while sim
            .step_with(act(k), &mut m, &mut |_| {})
            .expect("no fault")
        {
            k += 1;
        }
        assert_eq!(k, 20_000);
        assert_eq!(
            sim.current().q,
            skinbot_sim::plant::split(&want.final_state).0
        );
        m
    };
    let zero = nalgebra::Vector3::zeros();
    for m in [
        stepped(&|_| Actuation::Controller),
        stepped(&|_| Actuation::Residual(zero)),
        stepped(&|k| Actuation::Torque(taus.get(k).copied().unwrap_or(zero))),
    ] {
        assert_eq!(m, want.metrics);
    }
    let mut sim = s.to_simulation(ControllerKind::BlfFuzzy);
    let mut m = Metrics::new(sim.bounds());
    let nan = nalgebra::Vector3::new(0.0, f64::NAN, 0.0);
    let r = sim.step_with(Actuation::Torque(nan), &mut m, &mut |_| {});
    assert!(
        matches!(r, Err(skinbot_core::Fault::NonFinite { .. })),
        "{r:?}"
    );
}
