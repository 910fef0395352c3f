//! The shipped fuselage walk end to end: it completes, with at least
//! 8 phases alternating inner and outer, at least 1.5 m walked, every phase's plane inclined
//! by its foothold's |φ|, the foot clear of the skin while travelling and the cups holding;
//! the terminal table says the same as the JSON summary, and so does the log, read back by
//! the `mcap` crate with prost-reflect and by the independent Python reader. `compare` walks
//! it with both controllers; a lift too low for the skin is a `skin_contact`.

use std::collections::BTreeSet;
use std::path::Path;

use serde_json::Value;
use skinbot_workspace::{python_reader, scratch, skinbot, workspace_root};

use skinbot_workspace::figure::{assert_legends_clear, check_figure, Kind};

fn walk_scenario() -> String {
    workspace_root()
        .join("scenarios/fuselage-walk.toml")
        .to_str()
        .unwrap()
        .to_string()
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Every message of `topic` in the log at `path`, decoded from the file's own descriptors.
fn messages(path: &Path, topic: &str) -> Vec<(u64, prost_reflect::DynamicMessage)> {
    let bytes = std::fs::read(path).unwrap();
    let mut out = Vec::new();
    let mut desc = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != topic {
            continue;
        }
        let d = desc.get_or_insert_with(|| {
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.encoding, "protobuf");
            let pool = prost_reflect::DescriptorPool::decode(&*schema.data).unwrap();
            pool.get_message_by_name(&schema.name).unwrap()
        });
        out.push((
            m.log_time,
            prost_reflect::DynamicMessage::decode(d.clone(), &*m.data).unwrap(),
        ));
    }
    out
}

fn f64_of(m: &prost_reflect::DynamicMessage, field: &str) -> f64 {
    let v = m.get_field_by_name(field).unwrap();
    v.as_f64()
        .or_else(|| v.as_f32().map(f64::from))
        .unwrap_or_else(|| panic!("{field}: {v:?}"))
}

fn str_of(m: &prost_reflect::DynamicMessage, field: &str) -> String {
    m.get_field_by_name(field)
        .unwrap()
        .as_str()
        .unwrap()
        .to_string()
}

#[test]
fn the_fuselage_walk_completes_and_holds() {
    let dir = scratch("mission_walk");
    let scenario = walk_scenario();
    let o = skinbot(&dir, &["check", &scenario]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        o.stdout
            .contains("phases planned, every foothold within reach"),
        "{}",
        o.stdout
    );
    let o = skinbot(&dir, &["run", &scenario, "--summary", "walk.json"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let s = read_json(&dir.join("walk.json"));
    assert_eq!(s["completed"], true);
    assert_eq!(s["mission"], true);
    let phases = s["phases"].as_array().unwrap();
    assert!(phases.len() >= 8, "{}", phases.len());
    assert_eq!(phases.len() as u64, s["phases_planned"].as_u64().unwrap());
    assert_eq!(phases.len() as u64, s["steps"].as_u64().unwrap());
    for (a, b) in phases.iter().zip(phases.iter().skip(1)) {
        assert_ne!(a["mover"], b["mover"], "inner and outer alternate");
        assert_ne!(a["holder"], b["holder"], "inner and outer alternate");
    }
    let distance = s["distance_m"].as_f64().unwrap();
    assert!(distance >= 1.5, "{distance}");
    let mut climbed = false;
    let (mut clearance, mut margin, mut time) = (f64::INFINITY, f64::INFINITY, 0.0);
    for p in phases {
        let f = |k: &str| p[k].as_f64().unwrap();
        assert_ne!(p["holder"], p["mover"]);
        assert!(
            (f("alpha_deg") - f("holder_phi_deg").abs()).abs() < 1.0,
            "{p}"
        );
        assert!(f("clearance_min") > 0.0, "{p}");
        assert!(p["skin_contact_s"].is_null(), "{p}");
        assert!(f("adhesion_margin_min") > 0.0, "{p}");
        assert!(f("end_error_m") <= 0.005, "{p}");
        for (lo, hi) in p["e1_min_m"]
            .as_array()
            .unwrap()
            .iter()
            .zip(p["e1_max_m"].as_array().unwrap())
        {
            assert!(lo.as_f64().unwrap() <= hi.as_f64().unwrap(), "{p}");
        }
        climbed |= f("holder_phi_deg") > 89.0;
        clearance = clearance.min(f("clearance_min"));
        margin = margin.min(f("adhesion_margin_min"));
        time += f("elapsed_s");
    }
    assert!(climbed, "the walk reaches the vertical side");
    // the totals are the phases' extremes and sums
    assert_eq!(s["clearance_min"].as_f64().unwrap(), clearance);
    assert_eq!(s["adhesion_margin_min"].as_f64().unwrap(), margin);
    assert!(s["adhesion_phase"].as_u64().is_some());
    assert!((s["elapsed_s"].as_f64().unwrap() - time).abs() < 1e-9);
    assert!(s["skin_contact"].as_array().unwrap().is_empty());
    // the terminal shows the same walk, row by row
    let line = format!("walked {distance:.3} m in {} phases", phases.len());
    assert!(o.stdout.contains(&line), "{line:?} not in\n{}", o.stdout);
    let rows: Vec<&str> = o
        .stdout
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(rows.len(), phases.len(), "one row per phase");
    for (row, p) in rows.iter().zip(phases) {
        let cells: Vec<&str> = row.split_whitespace().collect();
        let f = |k: &str| p[k].as_f64().unwrap();
        assert_eq!(cells[0], p["index"].to_string());
        assert_eq!(cells[1], p["holder"].as_str().unwrap());
        assert_eq!(cells[5], format!("{:.1}", f("alpha_deg")), "{row}");
        assert_eq!(cells[6], format!("{:.3}", f("step_length_m")), "{row}");
        assert_eq!(
            cells[8],
            format!("{:.1}", f("clearance_min") * 1e3),
            "{row}"
        );
        assert_eq!(
            cells[10],
            format!("{:.3}", f("adhesion_margin_min")),
            "{row}"
        );
        assert_eq!(cells[11], p["adhesion_limit"].as_str().unwrap(), "{row}");
    }
    // the full-rate log beside it is a finished, indexed MCAP file (read in the next test)
    let bytes = std::fs::read(dir.join("fuselage-walk.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.expect("statistics");
    assert!(
        stats.message_count > 34 * 5000 * 5,
        "{}",
        stats.message_count
    );
}

/// A mission's log in world coordinates holds the phases of its summary, and `plot` draws
/// the walk from it alone. The Python reader checks every message against its
/// schema and the walk's geometry from the messages alone (the clearance against the
/// fuselage's radius, /tf against /gait); the mission layout's frames are frames of its /tf.
#[test]
fn a_mission_log_is_in_world_coordinates() {
    let dir = scratch("mission_log");
    let o = skinbot(
        &dir,
        &[
            "run",
            &walk_scenario(),
            "-o",
            "walk.mcap",
            "--log-rate",
            "20",
            "--summary",
            "walk.json",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let log = dir.join("walk.mcap");
    let o = skinbot(
        &dir,
        &[
            "run",
            &walk_scenario(),
            "-o",
            "walk-json.mcap",
            "--log-rate",
            "20",
            "--encoding",
            "json",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let s = read_json(&dir.join("walk.json"));
    let phases = s["phases"].as_array().unwrap();
    // the log beside it holds the same phases, read back by another reader
    let ends = messages(&log, "/gait/phase");
    assert_eq!(ends.len(), phases.len());
    for ((t, m), p) in ends.iter().zip(phases) {
        assert_eq!(str_of(m, "mover"), p["mover"].as_str().unwrap());
        assert_eq!(
            m.get_field_by_name("completed").unwrap().as_bool(),
            Some(true)
        );
        for (field, key) in [
            ("clearance_min", "clearance_min"),
            ("adhesion_margin_min", "adhesion_margin_min"),
            ("alpha_deg", "alpha_deg"),
            ("step_length", "step_length_m"),
            ("end_s", "end_s_m"),
            ("end_phi_deg", "end_phi_deg"),
        ] {
            let (a, b) = (f64_of(m, field), p[key].as_f64().unwrap());
            // (JSON's decimal round trip may move the last bit)
            assert!(
                (a - b).abs() <= 1e-14 * a.abs().max(1.0),
                "{field}: {a} {b}"
            );
        }
        let index = p["index"].as_u64().unwrap();
        let end = (index + 1) as f64 * p["elapsed_s"].as_f64().unwrap();
        assert!(
            (*t as f64 * 1e-9 - end).abs() < 2e-3,
            "phase {index} ends at {t} ns"
        );
    }
    // and `plot` draws its footholds and phases from the log alone: its scenario, attached,
    // taken out first
    let removed =
        skinbot_workspace::without_attachments(&dir.join("walk.mcap"), &dir.join("bare.mcap"));
    assert!(removed.iter().any(|n| n.ends_with(".toml")), "{removed:?}");
    let o = skinbot(&dir, &["plot", "bare.mcap", "-o", "figs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for name in ["fig_walk_footholds", "fig_walk_phases"] {
        let svg = check_figure(&dir.join("figs"), name, "fuselage-walk", Kind::Charts);
        assert_legends_clear(&svg, name);
    }
    // the walk in 3-D: the fuselage at its radius, and a dot at every landed foothold
    let svg = check_figure(
        &dir.join("figs"),
        "fig_walk_3d",
        "fuselage-walk",
        Kind::ThreeD,
    );
    assert!(svg.contains("skin, R = 1.98 m"), "the scenario's radius");
    // the static margin map, from the log's /gait/margin
    let svg = check_figure(
        &dir.join("figs"),
        "fig_static_margin",
        "fuselage-walk",
        Kind::Charts,
    );
    assert!(svg.contains("angle from the crown |φ| (°)"));
    assert!(
        !svg.contains("margin_min"),
        "a drawn path has no margin_min"
    );
    let svg = std::fs::read_to_string(dir.join("figs/fig_walk_footholds.svg")).unwrap();
    assert!(svg.contains("axial station s (m)") && svg.contains("R φ (m)"));
    // one dot per foothold of each frame: every landing, and the first holder's foothold
    let dots = svg.matches("<circle").count();
    assert!(
        dots > phases.len(),
        "{dots} dots for {} phases",
        phases.len()
    );

    let json_log = dir.join("walk-json.mcap");
    if let Some(text) = python_reader(
        &log,
        &[
            "--mission".as_ref(),
            "--every".as_ref(),
            "20".as_ref(),
            "--same-as".as_ref(),
            json_log.as_os_str(),
        ],
    ) {
        assert!(text.contains("walk: 34 phases"), "{text}");
    }
    let mut frames = BTreeSet::new();
    for (_, m) in messages(&log, "/tf") {
        let list = m.get_field_by_name("transforms").unwrap();
        for t in list.as_list().unwrap() {
            let t = t.as_message().unwrap();
            frames.insert(str_of(t, "parent_frame_id"));
            frames.insert(str_of(t, "child_frame_id"));
        }
    }
    for f in ["world", "fuselage", "inner", "outer", "surface", "holder"] {
        assert!(frames.contains(f), "{f} not in /tf: {frames:?}");
    }
    let layout = read_json(&workspace_root().join("foxglove/skinbot-mission-layout.json"));
    let three = &layout["configById"]["3D!walk"];
    assert!(frames.contains(three["followTf"].as_str().unwrap()));
    for key in three["transforms"].as_object().unwrap().keys() {
        let f = key.strip_prefix("frame:").unwrap();
        assert!(frames.contains(f), "the layout names {f}, not in /tf");
    }
    // the fuselage is a cylinder of the scenario's radius about the world X axis
    let stat = messages(&log, "/scene/static");
    assert_eq!(stat.len(), 1);
    let ents = stat[0].1.get_field_by_name("entities").unwrap();
    let fus = ents
        .as_list()
        .unwrap()
        .iter()
        .map(|e| e.as_message().unwrap().clone())
        .find(|e| str_of(e, "id") == "fuselage")
        .expect("a fuselage entity");
    let cyl = fus.get_field_by_name("cylinders").unwrap();
    let cyl = cyl.as_list().unwrap()[0].as_message().unwrap().clone();
    let size = cyl.get_field_by_name("size").unwrap();
    let size = size.as_message().unwrap();
    assert_eq!(f64_of(size, "x"), 2.0 * 1.98);
    assert_eq!(f64_of(size, "y"), 2.0 * 1.98);
    // /gait says which frame holds, and it alternates with the phase
    let gait = messages(&log, "/gait");
    assert_eq!(gait.len(), 34 * 100, "34 phases of 5 s at 20 Hz");
    for (t, g) in gait.iter().step_by(19) {
        let phase = g.get_field_by_name("phase").unwrap().as_u32().unwrap();
        assert_eq!(u64::from(phase), t / 5_000_000_000, "at {t} ns");
        let mover = str_of(g, "mover");
        assert_eq!(mover, if phase % 2 == 0 { "inner" } else { "outer" });
        let inner_holds = g.get_field_by_name("inner_attached").unwrap().as_bool();
        assert_eq!(inner_holds, Some(mover == "outer"));
    }
}

/// `compare` walks the mission with each controller: the BLF-fuzzy walk completes, the
/// sliding-mode one chatters its holder loose (exit 3), and the JSON says so for each.
#[test]
fn compare_walks_a_mission_with_both_controllers() {
    let dir = scratch("mission_compare");
    let o = skinbot(
        &dir,
        &[
            "compare",
            &walk_scenario(),
            "--no-log",
            "--json",
            "--plot",
            "figs",
        ],
    );
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(
        o.stderr.contains("smc: the walk ended early"),
        "{}",
        o.stderr
    );
    let v: Value = serde_json::from_str(&o.stdout).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["controller"], "blf-fuzzy");
    assert_eq!(runs[0]["completed"], true);
    assert_eq!(runs[1]["controller"], "smc");
    assert_eq!(runs[1]["completed"], false);
    let smc = &runs[1];
    assert!(smc["adhesion_margin_min"].as_f64().unwrap() <= 0.0, "{smc}");
    assert!(
        smc["fault"].as_str().unwrap().contains("adhesion lost"),
        "{smc}"
    );
    // the phase it failed in is reported, up to where it stopped
    let last = smc["phases"].as_array().unwrap().last().unwrap().clone();
    assert_eq!(last["completed"], false);
    assert_eq!(
        last["adhesion_margin_min"].as_f64(),
        smc["adhesion_margin_min"].as_f64()
    );
    assert!(last["elapsed_s"].as_f64().unwrap() < 5.0);
    for name in ["fig_walk_footholds", "fig_walk_phases", "fig_walk_3d"] {
        assert!(dir.join(format!("figs/{name}.png")).is_file());
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no logs");
    // with MODEL.md's 40 kPa the sliding-mode walk slips before its first travel (a fault,
    // exit 3, and the figures still drawn); the BLF-fuzzy one, whose estimate starts at the
    // static load of each start (Φ(0) = −Gx: the frame pre-loads its actuators before its
    // cups release), holds all the way down the side
    let o = skinbot(
        &dir,
        &[
            "compare",
            &walk_scenario(),
            "--no-log",
            "--json",
            "--plot",
            "figs40",
            "--set",
            "adhesion.vacuum=40000",
        ],
    );
    assert_eq!(o.code, 3, "{}", o.stderr);
    let v: Value = serde_json::from_str(&o.stdout).unwrap();
    for r in v["runs"].as_array().unwrap() {
        let blf = r["controller"] == "blf-fuzzy";
        assert_eq!(r["completed"], blf, "{r}");
        if blf {
            assert!(r["adhesion_margin_min"].as_f64().unwrap() > 0.0, "{r}");
        }
        for p in r["phases"].as_array().unwrap() {
            for k in ["clearance_min", "adhesion_margin_min", "elapsed_s"] {
                assert!(p[k].as_f64().is_some_and(f64::is_finite), "{k}: {p}");
            }
        }
    }
    let smc = &v["runs"][1];
    assert_eq!(smc["steps"], 0);
    assert!(
        smc["phases"][0]["elapsed_s"].as_f64().unwrap() < 1.0,
        "before its travel"
    );
    for name in ["fig_walk_footholds", "fig_walk_phases"] {
        assert!(dir.join(format!("figs40/{name}.svg")).is_file(), "{name}");
    }
}

/// A lift too low for the skin: the outer frame's travel line runs into it. With
/// `stop_on_skin_contact` the walk stops there (exit 3, the phase named); without, every
/// touch is reported with its phase and mission time, each in an outer-frame phase.
#[test]
fn a_foot_touching_the_skin_is_a_skin_contact() {
    let dir = scratch("mission_skin_contact");
    let fixture = workspace_root().join("tests/fixtures/skin-contact.toml");
    let o = skinbot(
        &dir,
        &[
            "run",
            fixture.to_str().unwrap(),
            "--no-log",
            "--summary",
            "s.json",
        ],
    );
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(
        o.stderr
            .contains("phase 1 (outer frame moving): skin contact"),
        "{}",
        o.stderr
    );
    let s = read_json(&dir.join("s.json"));
    assert_eq!(s["completed"], false);
    assert_eq!(s["steps"], 1);
    let c = s["skin_contact"].as_array().unwrap();
    assert_eq!(c.len(), 1);
    assert_eq!(c[0]["phase"], 1);
    // in the travel segment of phase 1: 5 s for phase 0, then 1 s of lift
    let t = c[0]["time_s"].as_f64().unwrap();
    assert!(t > 6.0 && t < 8.0, "{t}");

    let text = std::fs::read_to_string(&fixture).unwrap().replace(
        "stop_on_skin_contact = true",
        "stop_on_skin_contact = false",
    );
    std::fs::write(dir.join("report.toml"), text).unwrap();
    let o = skinbot(
        &dir,
        &["run", "report.toml", "--no-log", "--summary", "r.json"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let s = read_json(&dir.join("r.json"));
    assert_eq!(s["completed"], true);
    let c = s["skin_contact"].as_array().unwrap();
    assert!(c.len() >= 3, "{c:?}");
    let phases = s["phases"].as_array().unwrap();
    for contact in c {
        let i = contact["phase"].as_u64().unwrap() as usize;
        assert_eq!(phases[i]["mover"], "outer", "{contact}");
        let depth = contact["depth_m"].as_f64().unwrap();
        assert!(
            (depth + phases[i]["clearance_min"].as_f64().unwrap()).abs() < 1e-12,
            "the deepest touch is minus the clearance min"
        );
        assert!(o.stdout.contains(&format!("skin_contact: phase {i},")));
    }
    assert!(s["clearance_min"].as_f64().unwrap() < 0.0);

    // the log of the walk that stopped: its last /gait/phase is the contact phase, not
    // completed, with its fault, and `plot` draws it among the phases
    let o = skinbot(
        &dir,
        &[
            "run",
            fixture.to_str().unwrap(),
            "-o",
            "stop.mcap",
            "--log-rate",
            "100",
            "--encoding",
            "json",
        ],
    );
    assert_eq!(o.code, 3, "{}", o.stderr);
    let bytes = std::fs::read(dir.join("stop.mcap")).unwrap();
    let ends: Vec<Value> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/gait/phase")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect();
    assert_eq!(ends.len(), 2);
    assert_eq!(ends[1]["completed"], false);
    assert!(ends[1]["fault"].as_str().unwrap().contains("skin contact"));
    assert!(ends[1]["skin_contact_s"].as_f64().unwrap() > 1.0);
    assert_eq!(ends[1]["scenario"], "skin-contact");
    let o = skinbot(&dir, &["plot", "stop.mcap", "-o", "figs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let svg = std::fs::read_to_string(dir.join("figs/fig_walk_phases.svg")).unwrap();
    assert!(svg.contains("walk skin-contact"), "titled by the scenario");
    // two phases in each of the three panels: a dot per phase and panel
    assert_eq!(svg.matches("<circle").count(), 2 * 3, "both phases drawn");
}
