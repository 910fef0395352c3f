//! `skinbot plot` on a real log, and `skinbot compare --plot`: every figure passes
//! `skinbot_workspace::figure`'s checks (the SVG parsed: its title, nothing outside a chart, plain
//! ticks, a unit on every axis; the PNG decoded at 2×), in each controller's colour.

use std::path::Path;

use skinbot_workspace::{paper_scenario, scratch, skinbot, skinbot_with};

use skinbot_workspace::figure::{
    assert_legends_clear, check_figure, decode_png, tick_nearest, Kind,
};

/// Pixels of `colour` in rows `rows` of the PNG at `p`.
fn pixels_of(p: &Path, colour: [u8; 3], rows: std::ops::Range<usize>) -> usize {
    let ((w, _, px), buf) = decode_png(p);
    let line = w as usize * px;
    rows.flat_map(|r| {
        buf[r * line..(r + 1) * line]
            .chunks(px)
            .filter(|c| c[..3] == colour)
            .collect::<Vec<_>>()
    })
    .count()
}

#[test]
fn plot_renders_every_figure_from_a_log() {
    let dir = scratch("plot");
    let paper = paper_scenario();
    let o = skinbot_with(&dir, "run", &paper, &["-o", "p.mcap", "--log-rate", "200"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let o = skinbot(&dir, &["plot", "p.mcap", "-o", "figs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for (name, title, kind) in [
        ("fig4_trajectory", "Fig. 4", Kind::Charts),
        ("fig4_trajectory_3d", "Fig. 4", Kind::ThreeD),
        ("fig5_errors", "Fig. 5", Kind::Charts),
        ("fig6_torques", "Fig. 6", Kind::Charts),
        ("fig7_fuzzy", "Fig. 7", Kind::Charts),
    ] {
        let svg = check_figure(&dir.join("figs"), name, title, kind);
        // the title names the scenario the log ran
        assert!(
            svg.contains("scenario paper"),
            "{name}: no scenario in the title"
        );
    }
    let fig3d = std::fs::read_to_string(dir.join("figs/fig4_trajectory_3d.svg")).unwrap();
    for label in [
        "x (m)",
        "y (m)",
        "z (m)",
        "start",
        "the inclined plane z = 0",
    ] {
        assert!(fig3d.contains(label), "the 3-D figure lacks {label:?}");
    }
    // each 3-D axis name beside its own ticks: a path about x = 1, y = 5, z = 3 m
    let o = skinbot_with(
        &dir,
        "run",
        &paper,
        &[
            "-o",
            "off.mcap",
            "--set",
            "reference.offset=[1.0,5.0,3.0]",
            "--set",
            "simulation.duration_s=6",
            "--log-rate",
            "100",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let o = skinbot(&dir, &["plot", "off.mcap", "-o", "off"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let off = std::fs::read_to_string(dir.join("off/fig4_trajectory_3d.svg")).unwrap();
    for (name, lo, hi) in [
        ("x (m)", 0.4, 1.6),
        ("y (m)", 4.4, 5.6),
        ("z (m)", 0.0, 3.6),
    ] {
        let v = tick_nearest(&off, name);
        assert!(lo <= v && v <= hi, "the tick nearest {name:?} reads {v}");
    }
    let fig4 = std::fs::read_to_string(dir.join("figs/fig4_trajectory.svg")).unwrap();
    assert!(
        fig4.contains("x − x_d (mm)"),
        "Fig. 4 shows the tracking error"
    );
    let svg = std::fs::read_to_string(dir.join("figs/fig5_errors.svg")).unwrap();
    assert!(
        svg.contains("time t (s)") && svg.contains("e1 x (mm)") && svg.contains("±b = ±5 mm"),
        "axis labels with units"
    );
    // the same run logged as JSON draws the same figures, to the byte (the same f32 values)
    let o = skinbot_with(
        &dir,
        "run",
        &paper,
        &["-o", "j.mcap", "--log-rate", "200", "--encoding", "json"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let o = skinbot(&dir, &["plot", "j.mcap", "-o", "jfigs"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for name in [
        "fig5_errors.svg",
        "fig7_fuzzy.svg",
        "fig4_trajectory_3d.svg",
    ] {
        let (a, b) = (
            std::fs::read(dir.join("figs").join(name)).unwrap(),
            std::fs::read(dir.join("jfigs").join(name)).unwrap(),
        );
        assert!(a == b, "{name}: the JSON log draws another figure");
    }
    let o = skinbot(&dir, &["plot", "missing.mcap"]);
    assert_eq!(o.code, 2);
    std::fs::write(dir.join("junk.mcap"), b"not an mcap").unwrap();
    let o = skinbot(&dir, &["plot", "junk.mcap"]);
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("junk.mcap"), "{}", o.stderr);
}

#[test]
fn compare_prints_table_1_and_draws_both_controllers() {
    let dir = scratch("compare");
    let paper = paper_scenario();
    let o = skinbot_with(
        &dir,
        "compare",
        &paper,
        &["--plot", "figs", "--log-rate", "100"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    for part in [
        "Table 1",
        "(0, 0.06)",
        "(-0.002, 0.005)",
        "total variation",
        "MODEL.md section 6",
    ] {
        assert!(
            o.stdout.contains(part),
            "compare output lacks {part:?}:\n{}",
            o.stdout
        );
    }
    let figs = dir.join("figs");
    for (name, kind) in [
        ("fig5_errors_compare", Kind::Charts),
        ("fig6_torques_compare", Kind::Charts),
        ("fig4_trajectory_3d_compare", Kind::ThreeD),
        ("fig_adhesion_compare", Kind::Charts),
    ] {
        let svg = check_figure(&figs, name, "scenario paper", kind);
        // every legend off the data, but where the sliding mode's chatter fills a panel
        if kind == Kind::Charts && name != "fig6_torques_compare" {
            assert_legends_clear(&svg, name);
        }
        // one colour per controller in every figure: BLF orange, SMC green
        assert!(
            svg.contains("#DC5A14") && svg.contains("#1E963C"),
            "{name}: the controllers' colours"
        );
    }
    // the sliding mode's chattering torques stay in their panels: none of its green in the
    // title's band above the first panel (PNG rows, at 2×)
    let png = figs.join("fig6_torques_compare.png");
    let green = pixels_of(&png, [30, 150, 60], 0..60);
    assert_eq!(green, 0, "sliding-mode pixels above the first panel");
    assert!(
        pixels_of(&png, [30, 150, 60], 120..520) > 4000,
        "and plenty inside it"
    );
    assert!(o.stdout.contains("adhesion of the holder"), "{}", o.stdout);
    assert!(dir.join("paper-blf-fuzzy.mcap").exists() && dir.join("paper-smc.mcap").exists());
    let o = skinbot_with(&dir, "compare", &paper, &["--json", "--no-log"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let j: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(j["table_1"].as_array().unwrap().len(), 3);
    assert_eq!(j["table_1"][1]["paper_blf"][1], 0.005);
    let tv_blf = j["torque_total_variation"]["blf_fuzzy"][0]
        .as_f64()
        .unwrap();
    let tv_smc = j["torque_total_variation"]["smc"][0].as_f64().unwrap();
    assert!(tv_smc > 100.0 * tv_blf);
    // the paper's claim, measured: chattering shakes the contact force, Σ|ΔN|
    let n = |c: &str| {
        j["adhesion"][c]["normal_force_total_variation"]
            .as_f64()
            .unwrap()
    };
    assert!(
        n("smc") > 100.0 * n("blf_fuzzy"),
        "{} {}",
        n("smc"),
        n("blf_fuzzy")
    );
    for c in ["smc", "blf_fuzzy"] {
        let limit = j["adhesion"][c]["limit"].as_str().unwrap();
        assert!(
            ["detach", "slip", "tip", "twist"].contains(&limit),
            "{limit}"
        );
    }
}

/// A crafted protobuf log: a channel whose schema is not the one its topic has, a value
/// beyond f32 in a joint field, and a mission's fuselage of negative radius, are each refused
/// on one line naming the file, the topic and the field (exit 2).
#[test]
fn plot_refuses_crafted_protobuf_logs_naming_what_is_wrong() {
    use std::collections::BTreeMap;
    let dir = scratch("plot_crafted");
    // (topic, schema name, message bytes) for the three plot channels
    let write = |name: &str, schemas: [&str; 3], tau_p: f32, radius: Option<f64>| {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(dir.join(name)).unwrap(),
        ))
        .unwrap();
        let topics = ["/robot/cartesian", "/robot/joint_state", "/controller"];
        // JointState: timestamp (empty), q, qd (empty), tau with p = tau_p
        let mut tau = vec![0x22, 5, 0x1d];
        tau.extend_from_slice(&tau_p.to_le_bytes());
        let bodies: [Vec<u8>; 3] = [vec![], [vec![0x0a, 0], tau].concat(), vec![]];
        let mut records: Vec<(&str, &str, Vec<u8>)> = topics
            .into_iter()
            .zip(schemas)
            .zip(bodies)
            .map(|((t, s), b)| (t, s, b))
            .collect();
        // a mission's phase with only its fuselage_radius (field 23, a double) set
        if let Some(r) = radius {
            let body = [vec![0xb9, 0x01], r.to_le_bytes().to_vec()].concat();
            records.push(("/gait/phase", "skinbot.PhaseEnd", body));
        }
        for (topic, schema, body) in records {
            let sid = w.add_schema(schema, "protobuf", b"").unwrap();
            let ch = w
                .add_channel(sid, topic, "protobuf", &BTreeMap::new())
                .unwrap();
            let header = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: 0,
                log_time: 1_000,
                publish_time: 1_000,
            };
            w.write_to_known_channel(&header, &body).unwrap();
        }
        w.finish().unwrap();
    };
    let good = [
        "skinbot.Cartesian",
        "skinbot.JointState",
        "skinbot.Controller",
    ];
    write(
        "schema.mcap",
        [
            "skinbot.Cartesian",
            "skinbot.JointState",
            "skinbot.Cartesian",
        ],
        1.0,
        None,
    );
    write("nan.mcap", good, f32::NAN, None);
    write("ok.mcap", good, 1.0, None);
    write("radius.mcap", good, 1.0, Some(-1.0));
    // each refused on one line naming the file, the channel and the field (exit 2)
    let refused = |log: &str, out: &str, what: &str| {
        let o = skinbot(&dir, &["plot", log, "-o", out]);
        assert_eq!(o.code, 2, "{}", o.stderr);
        skinbot_workspace::assert_one_line_error(&o);
        assert!(o.stderr.contains(what), "{}", o.stderr);
    };
    refused(
        "schema.mcap",
        "f1",
        "schema.mcap: channel /controller has schema \"skinbot.Cartesian\", not skinbot.Controller",
    );
    refused(
        "nan.mcap",
        "f2",
        "/robot/joint_state field tau.p = NaN is not a finite f32",
    );
    let o = skinbot(&dir, &["plot", "ok.mcap", "-o", "f3"]);
    assert_eq!(o.code, 0, "one well-formed sample draws: {}", o.stderr);
    // a mission log's fuselage must be one the core accepts before it is drawn
    refused(
        "radius.mcap",
        "f4",
        "radius.mcap: /gait/phase fuselage_radius = -1",
    );
}

/// A scenario name that TOML accepts but XML does not (a non-character, a bidi override, a
/// zero width) is drawn without them, the SVG parses and the PNG renders; a one-sample run
/// draws its lone points as dots.
#[test]
fn odd_names_and_lone_samples_still_draw() {
    let dir = scratch("plot_odd");
    let paper = std::fs::read_to_string(paper_scenario()).unwrap();
    let odd: String = paper
        .lines()
        .map(|l| {
            if l.starts_with("name = ") {
                "name = \"odd\\ufffe<&>\\u202ename\\u200b\"".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("odd.toml"), odd).unwrap();
    let o = skinbot(
        &dir,
        &[
            "compare",
            "odd.toml",
            "--no-log",
            "--plot",
            "figs",
            "--set",
            "simulation.duration_s=0.2",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let svg = check_figure(
        &dir.join("figs"),
        "fig5_errors_compare",
        "scenario odd<&>name",
        Kind::Charts,
    );
    assert!(!svg.contains('\u{fffe}') && !svg.contains('\u{202e}'));
    let o = skinbot_with(
        &dir,
        "run",
        &paper_scenario(),
        &["-o", "one.mcap", "--set", "simulation.duration_s=0.001"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let o = skinbot(&dir, &["plot", "one.mcap", "-o", "one"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let svg = check_figure(&dir.join("one"), "fig5_errors", "Fig. 5", Kind::Charts);
    assert_eq!(svg.matches("<circle").count(), 3, "a dot in each panel");
}
