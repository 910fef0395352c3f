//! Inspecting a barrel (MODEL.md section 12) through the built binary: the margin map and the
//! plan `check` prints, and a run of a small inspection under the belly, its summary against
//! its own definitions and against the worked values of MODEL.md.

use serde_json::Value;
use skinbot_workspace::{python_reader, scratch, skinbot, workspace_root};

use skinbot_workspace::figure::{assert_legends_clear, check_figure, Kind};

/// MODEL.md section 12's worked values at 60 kPa.
const WORKED: [(f64, f64, &str); 4] = [
    (0.0, 0.758061, "tip"),
    (90.0, 0.398801, "slip"),
    (120.0, 0.416030, "slip"),
    (180.0, 0.624079, "tip"),
];

#[test]
fn check_prints_the_margin_map_and_the_plan() {
    let o = skinbot(
        &workspace_root(),
        &["check", "scenarios/barrel-inspection.toml"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    for (deg, m, limit) in WORKED.iter().filter(|w| w.0 != 120.0) {
        let row = format!("{deg:>6.0}  {m:>9.6}  {limit}");
        assert!(o.stdout.contains(&row), "{row:?} in {}", o.stdout);
    }
    assert!(
        o.stdout.contains("minimum 0.384147 (slip) at φ = 102.5°"),
        "{}",
        o.stdout
    );
    // the plan: the stripes' spacing is at most w(1 − o) = 0.108 m, or with one stripe fewer
    // (where that would bring them nearer than the frames can pass at a stripe's end: the
    // stroke's near end 0.10 m + 5 mm + 2 mm) at most w = 0.12 m; the areas add up to the
    // barrel's
    let plan = o
        .stdout
        .lines()
        .find(|l| l.starts_with("inspection plan:"))
        .expect("the plan line");
    let spacing: f64 = between(plan, "(", " m apart)").parse().unwrap();
    assert!((0.107..=0.12).contains(&spacing), "{plan}");
    let target = o.stdout.lines().find(|l| l.contains("target ")).unwrap();
    let nums: Vec<f64> = target
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|t| t.parse().ok())
        .collect();
    // target, keep-outs, reachable, unreachable, owed
    let (t, k, r, u, w) = (nums[0], nums[1], nums[2], nums[3], nums[4]);
    assert!((r + u + w - t).abs() < 2e-3, "{target}");
    // the keep-outs: four windows of 0.25 m by 10° on R = 1.98 m
    let windows = 4.0 * 0.25 * 1.98 * 10f64.to_radians();
    assert!((k - windows).abs() < 0.02, "{k} vs {windows}");
    // the barrel: 1 m by 2πR, less the windows
    let barrel = std::f64::consts::TAU * 1.98;
    assert!((t + k - barrel).abs() < 0.01, "{t} + {k} vs {barrel}");
    assert_eq!(u, 0.0, "all reachable at 60 kPa");
}

fn between<'a>(s: &'a str, a: &str, b: &str) -> &'a str {
    let i = s.find(a).unwrap() + a.len();
    let j = s[i..].find(b).unwrap() + i;
    &s[i..j]
}

/// A strip under the belly, φ from 160° over the bottom to -160°, s from 0 to 1 m, with a
/// keep-out under the belly: the walk completes, the stripes at |φ| ≥ 170° are walked, and
/// the summary's numbers agree with each other and with MODEL.md.
#[test]
fn an_inspection_under_the_belly() {
    let dir = scratch("inspection-belly");
    let scenario = dir.join("belly.toml");
    std::fs::write(
        &scenario,
        r#"name = "belly"
[robot]
gravity = "exact"
[adhesion]
vacuum = 60000
[inspection]
s = [0.0, 1.0]
phi_deg = [160.0, 200.0]
keep_out = [[0.45, 0.55, 178.0, 182.0]]
"#,
    )
    .unwrap();
    let o = skinbot(
        &dir,
        &[
            "run",
            "belly.toml",
            "-o",
            "belly.mcap",
            "--summary",
            "belly.json",
        ],
    );
    assert_eq!(o.code, 0, "{}\n{}", o.stdout, o.stderr);
    // its log at an inspection's default 20 Hz, and the margin map drawn from it with the
    // inspection's margin_min
    assert!(o.stdout.contains("belly.mcap"), "{}", o.stdout);
    let o = skinbot(&dir, &["plot", "belly.mcap", "-o", "figs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let svg = std::fs::read_to_string(dir.join("figs/fig_static_margin.svg")).unwrap();
    assert!(
        svg.contains("margin_min = 0.2"),
        "the inspection's margin_min"
    );
    assert!(dir.join("figs/fig_static_margin.png").is_file());
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("belly.json")).unwrap()).unwrap();
    for key in [
        "coverage",
        "reachable_coverage",
        "overlap",
        "target_area_m2",
        "covered_area_m2",
        "unreachable_area_m2",
        "keep_out_area_m2",
        "owed_area_m2",
        "missed_regions",
        "stripes",
        "phases",
        "distance_m",
        "elapsed_s",
        "wall_s",
        "adhesion_margin_min",
        "adhesion_margin_min_at",
        "clearance_min",
        "completed",
        "static_margin",
    ] {
        assert!(v.get(key).is_some(), "{key} missing");
    }
    let f = |k: &str| v[k].as_f64().unwrap();
    assert_eq!(v["completed"], true);
    assert!(f("adhesion_margin_min") > 0.0);
    let target = f("target_area_m2");
    // 1 m by 40° on R = 1.98 m, less the keep-out (0.1 m by 4°), to a cell's rounding
    let want = 1.98 * 40f64.to_radians() - 0.1 * 1.98 * 4f64.to_radians();
    assert!((target - want).abs() < 0.01, "{target} vs {want}");
    assert!((f("covered_area_m2") - f("coverage") * target).abs() < 1e-9);
    // a small target: the corners the stripes' end caps leave, and the overlap where the
    // keep-out cuts the stripes, weigh more than on a barrel (the shipped one is below)
    assert!(
        f("reachable_coverage") >= 0.98,
        "{}",
        f("reachable_coverage")
    );
    assert!(f("overlap") <= 0.2, "{}", f("overlap"));
    let stripes = v["stripes"].as_array().unwrap();
    let under: Vec<&Value> = stripes
        .iter()
        .filter(|s| s["phi_deg"].as_f64().unwrap().abs() >= 170.0)
        .collect();
    assert!(under.len() >= 4, "{stripes:?}");
    for s in &under {
        assert!(s["phases"].as_u64().unwrap() > 0, "{s}");
        assert!(s["adhesion_margin_min"].as_f64().unwrap() > 0.0, "{s}");
    }
    // the keep-out cuts the stripes over it in two: some stripe is walked in two intervals
    let mut phis: Vec<f64> = stripes
        .iter()
        .map(|s| s["phi_deg"].as_f64().unwrap())
        .collect();
    phis.dedup();
    assert!(phis.len() < stripes.len(), "{phis:?}");
    // the static margin map, every 5° from 0 to 180, at MODEL.md's worked values
    let map = v["static_margin"].as_array().unwrap();
    assert_eq!(map.len(), 37);
    for (deg, m, limit) in WORKED {
        let row = &map[(deg / 5.0) as usize];
        assert_eq!(row["phi_deg"].as_f64().unwrap(), deg);
        assert!((row["margin"].as_f64().unwrap() - m).abs() < 1e-6, "{row}");
        assert_eq!(row["limit"], limit);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The shipped barrel, as promised: the whole ring, stripes at |φ| ≥ 170°
/// included, no adhesion lost, reachable coverage ≥ 99 %, overlap ≤ 15 %, and the areas
/// consistent.
#[test]
fn the_shipped_barrel_is_inspected() {
    let dir = scratch("inspection-barrel");
    let scenario = workspace_root().join("scenarios/barrel-inspection.toml");
    let o = skinbot(
        &dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--no-log",
            "--summary",
            "barrel.json",
        ],
    );
    assert_eq!(o.code, 0, "{}\n{}", o.stdout, o.stderr);
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("barrel.json")).unwrap()).unwrap();
    let f = |k: &str| v[k].as_f64().unwrap();
    assert_eq!(v["completed"], true);
    assert!(f("adhesion_margin_min") > 0.0);
    assert!(
        f("reachable_coverage") >= 0.99,
        "{}",
        f("reachable_coverage")
    );
    assert!(f("overlap") <= 0.15, "{}", f("overlap"));
    assert!((f("covered_area_m2") - f("coverage") * f("target_area_m2")).abs() < 1e-9);
    let stripes = v["stripes"].as_array().unwrap();
    let belly = stripes
        .iter()
        .filter(|s| s["phi_deg"].as_f64().unwrap().abs() >= 170.0)
        .count();
    assert!(belly >= 6, "{belly} stripes at |φ| ≥ 170°");
    assert!(stripes.iter().all(|s| s["phases"].as_u64().unwrap() > 0));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A strip of the side, s from 0 to 0.4 m and φ from 30° to 70°, with the shipped walk's
/// frames: all of it reachable at 60 kPa, the part beyond the static margin's belt not at
/// 20 kPa.
const SIDE: &str = r#"name = "side"
[robot]
gravity = "exact"
[mission.inner]
m = 6.0
r1 = 0.05
length = 0.2
[mission.outer]
m = 9.0
r1 = 0.05
length = 0.2
[adhesion]
vacuum = 60000
[inspection]
s = [0.0, 0.4]
phi_deg = [30.0, 70.0]
"#;

/// A sweep of an inspection is a table of walks: more vacuum reaches more of the strip,
/// heavier frames leave the cups less margin, and a case's row is what `skinbot run` of the
/// same overrides reports. `--plot` (a run sweep's figures) is refused by name.
#[test]
fn an_inspection_sweep_is_a_table_of_walks() {
    let dir = scratch("inspection-sweep");
    std::fs::write(dir.join("side.toml"), SIDE).unwrap();
    std::fs::write(
        dir.join("vac.toml"),
        r#"scenario = "side.toml"
controllers = ["blf-fuzzy"]
[[parameter]]
key = "adhesion.vacuum"
values = [60000.0, 20000.0]
[[parameter]]
name = "frame_mass_scale"
keys = ["mission.inner.m", "mission.outer.m"]
values = [0.8, 1.2]
scale = true
"#,
    )
    .unwrap();
    let o = skinbot(&dir, &["sweep", "vac.toml", "-o", "out", "--csv"]);
    assert_eq!(o.code, 0, "{}\n{}", o.stdout, o.stderr);
    assert!(o.stdout.contains("reachable"), "{}", o.stdout);
    let csv = std::fs::read_to_string(dir.join("out/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(
        !header.contains(&"within_barrier"),
        "a walk has no barrier column"
    );
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name} in {header:?}"))
    };
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    let get = |vac: f64, scale: f64, name: &str| -> f64 {
        let r = rows
            .iter()
            .find(|r| {
                r[col("adhesion.vacuum")].parse::<f64>().unwrap() == vac
                    && r[col("frame_mass_scale")].parse::<f64>().unwrap() == scale
            })
            .unwrap();
        r[col(name)].parse().unwrap()
    };
    for scale in [0.8, 1.2] {
        assert!(get(60e3, scale, "coverage") > get(20e3, scale, "coverage") + 0.2);
        assert_eq!(get(60e3, scale, "unreachable_area_m2"), 0.0);
        assert!(get(20e3, scale, "unreachable_area_m2") > 0.05);
        assert!(get(20e3, scale, "reachable_coverage") >= 0.9);
    }
    // heavier frames load the cups more: the static map is lower at any vacuum, and so is the
    // walk's smallest margin where both walk the same route (all of the strip, at 60 kPa; at
    // 20 kPa the lighter frames reach farther down the side, to margins near margin_min)
    for vac in [60e3, 20e3] {
        let m = "static_margin_min";
        assert!(get(vac, 0.8, m) > get(vac, 1.2, m), "{m} at {vac} Pa");
    }
    assert_eq!(get(60e3, 0.8, "path_m"), get(60e3, 1.2, "path_m"));
    assert!(get(60e3, 0.8, "adhesion_margin_min") > get(60e3, 1.2, "adhesion_margin_min"));
    // case 60 kPa, frames × 1.2, run on its own
    let o = skinbot(
        &dir,
        &[
            "run",
            "side.toml",
            "--no-log",
            "--summary",
            "one.json",
            "--set",
            &format!("mission.inner.m={:?}", 6.0 * 1.2),
            "--set",
            &format!("mission.outer.m={:?}", 9.0 * 1.2),
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("one.json")).unwrap()).unwrap();
    for key in [
        "coverage",
        "reachable_coverage",
        "overlap",
        "adhesion_margin_min",
        "clearance_min",
        "distance_m",
    ] {
        // the CSV's shortest round-trip digits, the JSON's: the same f64 to an ulp or two
        let (a, b) = (get(60e3, 1.2, key), v[key].as_f64().unwrap());
        assert!((a - b).abs() <= 4e-16 * b.abs(), "{key}: {a} vs {b}");
    }
    assert_eq!(get(60e3, 1.2, "steps"), v["steps"].as_f64().unwrap());
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/sweep.json")).unwrap())
            .unwrap();
    let t = &doc["totals"]["blf-fuzzy"];
    assert_eq!(t["completed"], 1.0);
    let (min, row) = (
        t["coverage"]["min"].as_f64().unwrap(),
        get(20e3, 1.2, "coverage"),
    );
    assert!((min - row).abs() <= 4e-16 * row, "{min} vs {row}");
    let o = skinbot(&dir, &["sweep", "vac.toml", "-o", "out2", "--plot", "f"]);
    assert_ne!(o.code, 0);
    assert!(
        o.stderr.contains("--plot f") && o.stderr.contains("vac.toml"),
        "{}",
        o.stderr
    );
    assert!(!dir.join("out2").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An inspection's log, read back: the independent Python reader recounts the coverage, the
/// areas and the overlap from `/inspection/coverage` cell by cell and finds the summary's,
/// checks the mesh of `/scene/coverage` on the skin and sent only where it changed, and the
/// paths sent once each; `plot` draws the coverage figures from the log.
#[test]
fn an_inspection_log_read_back() {
    let dir = scratch("inspection-log");
    std::fs::write(dir.join("side.toml"), SIDE).unwrap();
    let o = skinbot(
        &dir,
        &[
            "run",
            "side.toml",
            "-o",
            "side.mcap",
            "--summary",
            "side.json",
        ],
    );
    assert_eq!(o.code, 0, "{}\n{}", o.stdout, o.stderr);
    if let Some(text) = python_reader(
        &dir.join("side.mcap"),
        &[
            "--every".as_ref(),
            "50".as_ref(),
            "--inspection".as_ref(),
            dir.join("side.json").as_os_str(),
        ],
    ) {
        assert!(text.contains("inspection: 40 x "), "{text}");
    }
    // drawn from the log alone, its attached scenario taken out
    let removed =
        skinbot_workspace::without_attachments(&dir.join("side.mcap"), &dir.join("bare.mcap"));
    assert!(removed.iter().any(|n| n.ends_with(".toml")), "{removed:?}");
    let o = skinbot(&dir, &["plot", "bare.mcap", "-o", "figs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for name in skinbot_plot_names() {
        assert!(dir.join(format!("figs/{name}.svg")).is_file(), "{name}");
    }
    let svg = check_figure(
        &dir.join("figs"),
        "fig_inspection_coverage",
        "side",
        Kind::Charts,
    );
    for label in ["seen in 1 pass", "kept out", "footholds ("] {
        assert!(svg.contains(label), "{label}");
    }
    assert_legends_clear(&svg, "fig_inspection_coverage");
    check_figure(&dir.join("figs"), "fig_inspection_3d", "side", Kind::ThreeD);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every figure of an inspection's log.
fn skinbot_plot_names() -> [&'static str; 6] {
    [
        "fig_walk_footholds",
        "fig_walk_phases",
        "fig_walk_3d",
        "fig_static_margin",
        "fig_inspection_coverage",
        "fig_inspection_3d",
    ]
}
