//! The adhesion monitor end to end: the summary's adhesion figures against the `/adhesion`
//! channel read back from the log (a reader other than the metrics), a run that loses
//! adhesion under the default `[adhesion]` ending in a named fault, and `gravity = "exact"`
//! reaching `inspect` (checked against MODEL.md section 8's G_exact written out here).

use prost_reflect::{DescriptorPool, DynamicMessage};
use serde_json::Value;
use skinbot_workspace::{paper_scenario, scratch, skinbot, skinbot_with};

/// (time ns, N, margin, limit) of every `/adhesion` message.
fn adhesion_channel(path: &std::path::Path) -> Vec<(u64, f64, f64, String)> {
    let bytes = std::fs::read(path).unwrap();
    let mut out = Vec::new();
    // the file's own descriptors, read once
    let mut desc = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/adhesion" {
            continue;
        }
        let d = desc.get_or_insert_with(|| {
            let schema = m.channel.schema.as_ref().unwrap();
            let pool = DescriptorPool::decode(&*schema.data).unwrap();
            pool.get_message_by_name("skinbot.Adhesion").unwrap()
        });
        let msg = DynamicMessage::decode(d.clone(), &*m.data).unwrap();
        let f = |k: &str| f64::from(msg.get_field_by_name(k).unwrap().as_f32().unwrap());
        let limit = msg
            .get_field_by_name("limit")
            .unwrap()
            .as_str()
            .unwrap()
            .to_string();
        out.push((m.log_time, f("normal_force"), f("margin"), limit));
    }
    out
}

#[test]
fn the_summary_agrees_with_the_logged_adhesion_channel() {
    let dir = scratch("adh_summary");
    let o = skinbot_with(
        &dir,
        "run",
        &paper_scenario(),
        &["-o", "p.mcap", "--summary", "s.json"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains("adhesion: min margin"), "{}", o.stdout);
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    let log = adhesion_channel(&dir.join("p.mcap"));
    assert_eq!(log.len(), 20_000, "one per control sample");
    let (t, _, min, limit) = log.iter().min_by(|a, b| a.2.total_cmp(&b.2)).unwrap();
    let f32_tol = |v: f64| 1e-6 * v.abs().max(1.0);
    assert!((s["adhesion_margin_min"].as_f64().unwrap() - min).abs() < f32_tol(*min));
    assert_eq!(s["adhesion_limit"], limit.as_str());
    assert!((s["adhesion_time_s"].as_f64().unwrap() - *t as f64 * 1e-9).abs() < 1e-9);
    let n: Vec<f64> = log.iter().map(|r| r.1).collect();
    let tv: f64 = n.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let got = s["normal_force_total_variation"].as_f64().unwrap();
    assert!((got - tv).abs() < 1e-3 * tv, "{got} vs {tv} from the log");
    let lo = n.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((s["normal_force_min"].as_f64().unwrap() - lo).abs() < f32_tol(lo));
    // the paper's trajectory is out of reach for these cups (MODEL.md section 9)
    assert!(*min < 0.0);
}

#[test]
fn losing_adhesion_ends_the_run_in_a_named_fault_by_default() {
    let dir = scratch("adh_fault");
    // the paper's trajectory, and the default [adhesion] (stop_on_loss = true)
    std::fs::write(dir.join("a.toml"), "name = \"a\"\n").unwrap();
    let o = skinbot(&dir, &["run", "a.toml", "--summary", "s.json", "--no-log"]);
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(o.stderr.contains("adhesion lost ("), "{}", o.stderr);
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    assert_eq!(s["faults"][0]["kind"], "adhesion_lost");
    assert_eq!(s["completed"], false);
    // the sample where the cups let go is in the summary: its margin is the fault's
    let margin = s["adhesion_margin_min"].as_f64().unwrap();
    assert!(margin <= 0.0, "{margin}");
    let text = s["faults"][0]["message"].as_str().unwrap();
    assert!(
        text.contains(&format!("margin {margin:.3}")),
        "{text} vs {margin}"
    );
    assert_eq!(s["adhesion_limit"], text.split(['(', ')']).nth(1).unwrap());
    // with stop_on_loss = false the same run completes and reports it
    std::fs::write(
        dir.join("b.toml"),
        "name = \"b\"\n[adhesion]\nstop_on_loss = false\n",
    )
    .unwrap();
    let o = skinbot(&dir, &["run", "b.toml", "--no-log"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains("the cups let go"), "{}", o.stdout);
}

#[test]
fn gravity_exact_reaches_inspect_and_the_plant() {
    let dir = scratch("adh_gravity");
    std::fs::write(dir.join("r.toml"), "[robot]\ngravity = \"exact\"\n").unwrap();
    let (tr, ts, tp) = (0.5f64, 1.2f64, 0.3f64);
    let o = skinbot(
        &dir,
        &[
            "inspect",
            "--q",
            "0.5,1.2,0.3",
            "--robot",
            "r.toml",
            "--json",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let j: Value = serde_json::from_str(o.stdout.trim()).unwrap();
    // MODEL.md section 8, with the paper's m1 = 6, r1 = 0.05, k = 1, g = 9.81, α = 30°
    let (mg, r, a) = (6.0 * 9.81, ts, std::f64::consts::FRAC_PI_6);
    let want = [
        mg * (0.05 - r) * a.sin() * tr.sin() * tp.cos(),
        mg * (a.sin() * tp.cos() * tr.cos() + a.cos() * tp.sin()),
        mg * (r - 0.05) * (a.cos() * tp.cos() - a.sin() * tp.sin() * tr.cos()),
    ];
    for (i, w) in want.iter().enumerate() {
        let g = j["gravity"][i].as_f64().unwrap();
        assert!(
            (g - w).abs() < 1e-9 * w.abs().max(1.0),
            "G[{i}] = {g}, MODEL.md {w}"
        );
    }
    // the plant uses it: the paper scenario with exact gravity tracks differently
    let text = std::fs::read_to_string(paper_scenario()).unwrap();
    let exact = text.replacen("[robot]", "[robot]\ngravity = \"exact\"", 1);
    assert_ne!(exact, text, "paper.toml has a [robot] table");
    std::fs::write(dir.join("e.toml"), exact).unwrap();
    let run = |f: &str| {
        let o = skinbot(
            &dir,
            &["run", f, "--no-log", "--summary", &format!("{f}.json")],
        );
        assert_eq!(o.code, 0, "{}", o.stderr);
        let s: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{f}.json"))).unwrap())
                .unwrap();
        s["error_rms"].clone()
    };
    std::fs::copy(paper_scenario(), dir.join("p.toml")).unwrap();
    assert_ne!(run("e.toml"), run("p.toml"));
}

/// MODEL.md section 9 written out here, independently of skinbot-core: the wrench and the
/// margins at (q, q̇, q̈) with no disturbance, for the paper's robot and cups.
fn model_md_section_9(q: [f64; 3], qd: [f64; 3], qdd: [f64; 3], alpha: f64) -> [f64; 12] {
    let (m, r1, l, k, g, mh) = (6.0, 0.05, 0.2, 1.0, 9.81, 9.0);
    let (n, ac, dp, mu, rc) = (4.0, std::f64::consts::PI * 0.03 * 0.03, 40_000.0, 0.5, 0.15);
    let (tr, ts, tp) = (q[0], q[1], q[2]);
    let (wr, ws, wp) = (qd[0], qd[1], qd[2]);
    let (ar, asl, ap) = (qdd[0], qdd[1], qdd[2]);
    let (r, rd, rdd) = (k * ts, k * ws, k * asl);
    let lam = m / l;
    let cc = l - r + 2.0 * r1;
    let inertia = lam / 3.0 * (r.powi(3) + cc.powi(3));
    let inertia_dot = lam * (r * r - cc * cc) * rd;
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let u = [tp.cos() * tr.cos(), tp.cos() * tr.sin(), tp.sin()];
    // u̇ and ü by the chain rule, term by term
    let ud = [
        -tp.sin() * tr.cos() * wp - tp.cos() * tr.sin() * wr,
        -tp.sin() * tr.sin() * wp + tp.cos() * tr.cos() * wr,
        tp.cos() * wp,
    ];
    let udd = [
        -tp.cos() * tr.cos() * (wp * wp + wr * wr) + 2.0 * tp.sin() * tr.sin() * wp * wr
            - tp.sin() * tr.cos() * ap
            - tp.cos() * tr.sin() * ar,
        -tp.cos() * tr.sin() * (wp * wp + wr * wr)
            - 2.0 * tp.sin() * tr.cos() * wp * wr
            - tp.sin() * tr.sin() * ap
            + tp.cos() * tr.cos() * ar,
        -tp.sin() * wp * wp + tp.cos() * ap,
    ];
    let pdd: Vec<f64> = (0..3)
        .map(|i| rdd * u[i] + 2.0 * rd * ud[i] + (r - r1) * udd[i])
        .collect();
    let gv = [-g * alpha.sin(), 0.0, -g * alpha.cos()];
    let p = u.map(|c| c * (r - r1));
    let (uxud, uxudd, pxg) = (cross(u, ud), cross(u, udd), cross(p, gv));
    let f: Vec<f64> = (0..3).map(|i| m * (gv[i] - pdd[i]) + mh * gv[i]).collect();
    let mo: Vec<f64> = (0..3)
        .map(|i| m * pxg[i] - inertia_dot * uxud[i] - inertia * uxudd[i])
        .collect();
    let pre = n * dp * ac;
    let nn = pre - f[2];
    let ft = f[0].hypot(f[1]);
    let slip = 1.0 - ft / (mu * nn);
    let twist = 1.0 - mo[2].abs() / (mu * nn * rc);
    let tip = 1.0 - mo[0].hypot(mo[1]) / (nn * rc * (std::f64::consts::PI / n).cos());
    [
        f[0],
        f[1],
        f[2],
        mo[0],
        mo[1],
        mo[2],
        nn,
        pre,
        nn / pre,
        slip,
        tip,
        twist,
    ]
}

#[test]
fn inspect_gives_model_md_adhesion_at_random_states() {
    let dir = scratch("adh_inspect");
    let mut seed = 12345u64;
    let mut next = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for _ in 0..12 {
        let q = [next(-3.0, 3.0), next(0.1, 2.5), next(-1.0, 1.0)];
        let qd = [next(-1.0, 1.0), next(-1.0, 1.0), next(-1.0, 1.0)];
        let qdd = [next(-3.0, 3.0), next(-3.0, 3.0), next(-3.0, 3.0)];
        let alpha_deg = next(-80.0, 80.0);
        let v = |x: [f64; 3]| format!("{:?},{:?},{:?}", x[0], x[1], x[2]);
        let o = skinbot(
            &dir,
            &[
                "inspect",
                "--q",
                &v(q),
                "--qd",
                &v(qd),
                "--qdd",
                &v(qdd),
                "--alpha-deg",
                &format!("{alpha_deg:?}"),
                "--json",
            ],
        );
        assert_eq!(o.code, 0, "{}", o.stderr);
        let j: Value = serde_json::from_str(o.stdout.trim()).unwrap();
        let a = &j["adhesion"];
        let got = [
            a["force"][0].as_f64().unwrap(),
            a["force"][1].as_f64().unwrap(),
            a["force"][2].as_f64().unwrap(),
            a["moment"][0].as_f64().unwrap(),
            a["moment"][1].as_f64().unwrap(),
            a["moment"][2].as_f64().unwrap(),
            a["normal_force"].as_f64().unwrap(),
            a["preload"].as_f64().unwrap(),
            a["detach"].as_f64().unwrap(),
            a["slip"].as_f64().unwrap(),
            a["tip"].as_f64().unwrap(),
            a["twist"].as_f64().unwrap(),
        ];
        let want = model_md_section_9(q, qd, qdd, alpha_deg.to_radians());
        let scale = want.iter().fold(1.0f64, |s, w| s.max(w.abs()));
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-9 * scale,
                "item {i}: {g} vs MODEL.md {w} at q {q:?}"
            );
        }
    }
}
