//! `skinbot sweep` end to end: the same sweep with one job, with
//! eight, and as shards merged (by `--shard`, by Slurm's and by Kubernetes' index) gives the
//! same rows to the last bit; a case's row is what `skinbot run` of its overrides gives; the
//! table reads with pyarrow and DuckDB, typed; a bad sweep file or `--set` is refused by name
//! with exit 2; Ctrl-C keeps the finished cases.

use std::path::Path;

use skinbot_workspace::{
    assert_one_line_error, paper_scenario, scratch, skinbot, skinbot_bin, workspace_root, Output,
};

use skinbot_workspace::figure::{assert_legends_clear, check_figure, Kind};
use skinbot_workspace::json;

fn fixture() -> String {
    workspace_root()
        .join("tests/fixtures/sweep-small.toml")
        .display()
        .to_string()
}

fn skinbot_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = std::process::Command::new(skinbot_bin());
    cmd.args(args).current_dir(dir);
    for k in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        cmd.env_remove(k);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    Output {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

#[test]
fn jobs_and_shards_give_identical_rows() {
    let dir = scratch("sweep_shards");
    let sweep = fixture();
    let run = |args: &[&str], env: &[(&str, &str)]| {
        let mut all = vec!["sweep", sweep.as_str()];
        all.extend_from_slice(args);
        let o = skinbot_env(&dir, &all, env);
        assert_eq!(o.code, 0, "{args:?} {env:?}: {}", o.stderr);
        o
    };
    let one = run(&["--jobs", "1", "-o", "j1", "--plot", "figs"], &[]);
    assert!(one.stdout.contains("12 of 12 cases"), "{}", one.stdout);
    // the sweep's figures in the style of every other: units, frames, 2× PNG, colours
    for name in [
        "fig_sweep_error_hist",
        "fig_sweep_torque_tv_hist",
        "fig_sweep_scatter",
    ] {
        let svg = check_figure(&dir.join("figs"), name, "sweep", Kind::Charts);
        assert_legends_clear(&svg, name);
        if name != "fig_sweep_scatter" {
            assert!(
                svg.contains("#DC5A14") && svg.contains("#1E963C"),
                "{name}: BLF orange and SMC green, as in every figure"
            );
        }
    }
    run(&["--jobs", "8", "-o", "j8"], &[]);
    for i in 0..4 {
        let shard = format!("{i}/4");
        run(&["--shard", &shard, "-o", "parts"], &[]);
    }
    // Slurm: an array 10-12 (task ids from SLURM_ARRAY_TASK_MIN); Kubernetes: an Indexed Job
    for id in ["10", "11", "12"] {
        run(
            &["-o", "slurm"],
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "10"),
            ],
        );
    }
    for i in ["0", "1"] {
        run(
            &["-o", "k8s", "--shards", "2"],
            &[("JOB_COMPLETION_INDEX", i)],
        );
    }
    assert!(dir.join("parts/part-00003-of-00004.parquet").is_file());
    assert!(dir.join("slurm/part-00002-of-00003.parquet").is_file());
    for d in ["parts", "slurm", "k8s"] {
        let o = skinbot(&dir, &["sweep-merge", d]);
        assert_eq!(o.code, 0, "{d}: {}", o.stderr);
    }
    let reference = std::fs::read(dir.join("j1/results.parquet")).unwrap();
    let totals = json(&dir.join("j1/sweep.json"))["totals"].clone();
    assert_eq!(json(&dir.join("j1/sweep.json"))["rows"], 24);
    for d in ["j8", "parts", "slurm", "k8s"] {
        let bytes = std::fs::read(dir.join(d).join("results.parquet")).unwrap();
        assert!(bytes == reference, "{d}/results.parquet differs from j1's");
        assert_eq!(
            json(&dir.join(d).join("sweep.json"))["totals"],
            totals,
            "{d}"
        );
    }
    // a shard's own part holds only its cases: i, i + 4, i + 8
    let part = json(&dir.join("parts/part-00001-of-00004.json"));
    assert_eq!(part["rows"], 6, "3 cases × 2 controllers");
    if let Some(text) = python(&dir.join("j1"), 24) {
        assert!(text.contains(" passed, 0 failed"), "{text}");
    }
}

/// The independent reader: pyarrow and DuckDB (`tests/python/check_sweep.py`).
fn python(dir: &Path, rows: usize) -> Option<String> {
    let py = match std::env::var("SKINBOT_PYTHON") {
        Ok(p) if !p.is_empty() => p,
        _ => {
            assert!(std::env::var("CI").is_err(), "CI must set SKINBOT_PYTHON");
            return None;
        }
    };
    let out = std::process::Command::new(py)
        .arg(workspace_root().join("tests/python/check_sweep.py"))
        .arg(dir)
        .arg(rows.to_string())
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    Some(text)
}

/// A case's row is exactly what `skinbot run` gives with the case's parameters as `--set`
/// overrides, read back from the CSV (a case with SMC, so the controller is set too).
#[test]
fn a_case_is_the_run_of_its_overrides() {
    let dir = scratch("sweep_case");
    let o = skinbot(&dir, &["sweep", &fixture(), "-o", "c", "--csv"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let csv = std::fs::read_to_string(dir.join("c/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|r| r[col("case")] == "9" && r[col("controller")] == "smc")
        .expect("case 9 with smc");
    let f = |name: &str| row[col(name)].parse::<f64>().unwrap();
    let k1 = format!(
        "controller.blf.k1=[{:?}, {:?}, {:?}]",
        f("controller.blf.k1[0]"),
        f("controller.blf.k1[1]"),
        f("controller.blf.k1[2]")
    );
    let m1 = format!("robot.m1={:?}", 6.0 * f("robot.m1_scale"));
    let fr = format!(
        "friction.coulomb=[{:?}, {:?}, {:?}]",
        f("friction.coulomb[0]"),
        f("friction.coulomb[1]"),
        f("friction.coulomb[2]")
    );
    assert_eq!(
        f("controller.blf.k1[0]"),
        12.0,
        "case 9 is on the second grid point"
    );
    let paper = paper_scenario().display().to_string();
    let o = skinbot(
        &dir,
        &[
            "run",
            &paper,
            "--no-log",
            "--summary",
            "one.json",
            "--set",
            "simulation.duration_s=2",
            "--set",
            &k1,
            "--set",
            &m1,
            "--set",
            &fr,
            "--set",
            "controller.kind=smc",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let s = json(&dir.join("one.json"));
    assert_eq!(s["controller"], "smc");
    let same = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-15 * a.abs().max(1e-300),
            "{what}: {a} vs {b}"
        );
    };
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        same(
            f(&format!("error_max_{axis}")),
            s["error_max"][i].as_f64().unwrap(),
            "error_max",
        );
        same(
            f(&format!("error_rms_{axis}")),
            s["error_rms"][i].as_f64().unwrap(),
            "error_rms",
        );
    }
    same(
        f("torque_tv_r"),
        s["torque_total_variation"][0].as_f64().unwrap(),
        "τ TV",
    );
    same(
        f("adhesion_margin_min"),
        s["adhesion_margin_min"].as_f64().unwrap(),
        "margin",
    );
    assert_eq!(row[col("periods")], s["periods"].to_string());
}

#[test]
fn bad_sweeps_and_overrides_are_refused_by_name() {
    let dir = scratch("sweep_bad");
    let paper = paper_scenario().display().to_string();
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("scenario = {paper:?}\n{body}")).unwrap();
        p.display().to_string()
    };
    for (file, body, says) in [
        ("unknown.toml", "seeds = 3\n", "seeds: unknown field"),
        (
            "range.toml",
            "[[parameter]]\nkey = \"robot.m1\"\nrange = { start = 1.0, stop = 2.0, steps = 0 }\n",
            "parameter[0].range.steps: 0: must be an integer in [1, 10000000]",
        ),
        (
            "std.toml",
            "samples = 2\n[[parameter]]\nkey = \"robot.m1\"\nnormal = { mean = 6.0, std = -0.5 }\n",
            "parameter[0].normal.std: -0.5: must be finite and > 0",
        ),
        (
            "samples.toml",
            "samples = 0\n[[parameter]]\nkey = \"robot.m1\"\nuniform = { low = 5.0, high = 7.0 }\n",
            "samples: 0: must be an integer in [1, 10000000]",
        ),
    ] {
        let p = write(file, body);
        let o = skinbot(&dir, &["sweep", &p, "-o", "out"]);
        assert_eq!(o.code, 2, "{file}: {}", o.stderr);
        assert_one_line_error(&o);
        assert!(o.stderr.contains(says), "{file}: {}", o.stderr);
    }
    assert!(!dir.join("out").exists(), "nothing written");
    // --set: the file's rules and messages, naming the file and the override
    let o = skinbot(&dir, &["run", &paper, "--no-log", "--set", "robot.m1=-1"]);
    assert_eq!(o.code, 2);
    assert_one_line_error(&o);
    assert!(
        o.stderr
            .contains("with --set robot.m1=-1: robot.m1 = -1: must be finite and > 0"),
        "{}",
        o.stderr
    );
    let o = skinbot(&dir, &["check", &paper, "--set", "robot.mass=6"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("robot.mass: unknown field `mass`"),
        "{}",
        o.stderr
    );
    let o = skinbot(
        &dir,
        &[
            "compare",
            &paper,
            "--no-log",
            "--set",
            "controller.blf.k1=[8,8]",
        ],
    );
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("controller.blf.k1: invalid length 2"),
        "{}",
        o.stderr
    );
    let o = skinbot(&dir, &["check", &paper, "--set", "controller.kind=smc"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains("controller smc"), "{}", o.stdout);
    // a run's log attaches the scenario that ran: with the override in it
    let o = skinbot(
        &dir,
        &[
            "run",
            &paper,
            "-o",
            "m.mcap",
            "--log-rate",
            "10",
            "--set",
            "robot.m1=7.5",
        ],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let bytes = std::fs::read(dir.join("m.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let att = summary
        .attachment_indexes
        .iter()
        .find(|a| a.name.ends_with(".toml"))
        .unwrap();
    let a = mcap::read::attachment(&bytes, att).unwrap();
    let text = String::from_utf8(a.data.into_owned()).unwrap();
    let t: toml::Table = text.parse().unwrap();
    assert_eq!(t["robot"]["m1"].as_float(), Some(7.5));
    assert!(text.starts_with("# "), "says it is the effective scenario");
}

/// Sends SIGINT to the sweep `child` once it has said, on its piped stderr, that a tenth of its
/// cases are done (`sweep: N/M cases, ...`), an event rather than a time; returns how it ended
/// and all it wrote to stderr.
fn interrupt_after_progress(mut child: std::process::Child) -> (std::process::ExitStatus, String) {
    use std::io::BufRead;
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        let n = err.read_line(&mut line).unwrap();
        seen.push_str(&line);
        assert!(n > 0, "the sweep ended before any progress: {seen}");
        if line.starts_with("sweep: ") {
            break;
        }
    }
    let k = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    std::io::Read::read_to_string(&mut err, &mut seen).unwrap();
    (child.wait().unwrap(), seen)
}

/// SIGINT stops a sweep: the finished cases are written, whole (both controllers), and the
/// exit code is 130.
#[cfg(unix)]
#[test]
fn a_signal_keeps_the_finished_cases() {
    let dir = scratch("sweep_signal");
    let sweep = workspace_root().join("sweeps/mass-friction-mc.toml");
    let child = std::process::Command::new(skinbot_bin())
        .args(["sweep", sweep.to_str().unwrap(), "-o", "out", "--jobs", "2"])
        .current_dir(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let (status, stderr) = interrupt_after_progress(child);
    assert_eq!(status.code(), Some(130), "{stderr}");
    let doc = json(&dir.join("out/sweep.json"));
    assert_eq!(doc["complete"], false);
    let rows = doc["rows"].as_u64().unwrap();
    // past the tenth of the cases it said were done, short of all
    assert!((100..1000).contains(&rows), "{rows}");
    assert_eq!(rows % 2, 0, "whole cases: both controllers");
    assert_eq!(doc["cases_run"].as_u64().unwrap() * 2, rows);
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "results.parquet" && n != "sweep.json")
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

/// A case whose draw is not a valid scenario is a row: its metrics NULL in Parquet (empty in
/// CSV), its reason in `fault`, counted as `invalid` in the totals; the sweep goes on.
#[test]
fn an_invalid_case_is_a_row_with_its_reason() {
    let dir = scratch("sweep_invalid");
    let paper = paper_scenario().display().to_string();
    // m1 = 6 kg × U(-0.5, 1.5): a quarter of the draws are not a mass; a seed whose case 0
    // (which the sweep checks before it runs) is one
    let body = |seed: u64| {
        format!(
            "scenario = {paper:?}\nsamples = 16\nseed = {seed}\nset = [\"simulation.duration_s=0.5\"]\n\
             [[parameter]]\nkey = \"robot.m1\"\nuniform = {{ low = -0.5, high = 1.5 }}\nscale = true\n"
        )
    };
    let path = dir.join("inv.toml");
    let seed = (0..100)
        .find(|s| {
            std::fs::write(&path, body(*s)).unwrap();
            skinbot_scenario::sweep::Sweep::load(&path).is_ok()
        })
        .expect("a seed with a valid case 0");
    std::fs::write(&path, body(seed)).unwrap();
    let o = skinbot(&dir, &["sweep", "inv.toml", "-o", "out", "--csv"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let csv = std::fs::read_to_string(dir.join("out/results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let mut invalid = 0;
    for l in lines {
        let r: Vec<&str> = l.split(',').collect();
        let scale: f64 = r[col("robot.m1_scale")].parse().unwrap();
        let bad = r[col("fault")].starts_with("invalid scenario");
        assert_eq!(bad, scale <= 0.0, "m1 = 6 × {scale}: {l}");
        if bad {
            invalid += 1;
            assert!(r[col("fault")].contains("robot.m1"), "names the field: {l}");
            assert_eq!(
                r[col("error_max_abs")],
                "",
                "no metric for a case that did not run"
            );
            assert_eq!(r[col("completed")], "false");
        }
    }
    assert!(invalid > 0 && invalid < 16, "{invalid}");
    let doc = json(&dir.join("out/sweep.json"));
    assert_eq!(doc["totals"]["blf-fuzzy"]["invalid"], invalid);
    assert!(o
        .stdout
        .contains(&format!("{invalid} cases were not valid scenarios")));
    if let Some(py) = std::env::var("SKINBOT_PYTHON")
        .ok()
        .filter(|p| !p.is_empty())
    {
        let q = format!(
            "import duckdb; print(duckdb.sql(\"SELECT count(*) FROM '{}' WHERE error_max_abs IS NULL\").fetchall()[0][0])",
            dir.join("out/results.parquet").display()
        );
        let out = std::process::Command::new(py)
            .args(["-c", &q])
            .output()
            .unwrap();
        let n = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            n.trim(),
            invalid.to_string(),
            "NULL in Parquet: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// Slurm's range arrays with a step map onto shards; a list array (an id off the range) and
/// a parameter named like a result column are refused; `--shard 0/1` is the whole sweep.
#[test]
fn cluster_indexes_and_names_are_checked() {
    let dir = scratch("sweep_indexes");
    let sweep = fixture();
    let slurm = |id: &str| {
        skinbot_env(
            &dir,
            &["sweep", &sweep, "-o", "s"],
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ],
        )
    };
    let o = slurm("4");
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        dir.join("s/part-00002-of-00003.parquet").is_file(),
        "--array=0-4:2, id 4"
    );
    let o = slurm("3");
    assert_eq!(o.code, 2);
    assert_one_line_error(&o);
    assert!(o.stderr.contains("SLURM_ARRAY_TASK_ID=3"), "{}", o.stderr);
    let o = skinbot(&dir, &["sweep", &sweep, "-o", "one", "--shard", "0/1"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(dir.join("one/results.parquet").is_file());
    let paper = paper_scenario().display().to_string();
    std::fs::write(
        dir.join("named.toml"),
        format!("scenario = {paper:?}\n[[parameter]]\nkey = \"robot.m1\"\nname = \"completed\"\nvalues = [6.0]\n"),
    )
    .unwrap();
    let o = skinbot(&dir, &["sweep", "named.toml", "-o", "n"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr
            .contains("parameter[0].name: \"completed\" is a column"),
        "{}",
        o.stderr
    );
}

/// A part stopped by a signal is refused by `sweep-merge` unless `--allow-incomplete`, which
/// merges what finished. (Its cases are 100 s runs, some 0.2 s each in the release build, so
/// that the signal 0.8 s in falls in the middle of the part's 30.)
#[cfg(unix)]
#[test]
fn an_incomplete_part_is_merged_only_when_asked() {
    let dir = scratch("sweep_incomplete");
    let paper = paper_scenario().display().to_string();
    std::fs::write(
        dir.join("long.toml"),
        format!(
            "scenario = {paper:?}\nsamples = 60\nseed = 3\nset = [\"simulation.duration_s=100\"]\n\
             [[parameter]]\nkey = \"robot.m1\"\nuniform = {{ low = 5.0, high = 7.0 }}\n"
        ),
    )
    .unwrap();
    for shard in ["0/2", "1/2"] {
        let child = std::process::Command::new(skinbot_bin())
            .args([
                "sweep",
                "long.toml",
                "-o",
                "parts",
                "--jobs",
                "1",
                "--shard",
                shard,
            ])
            .current_dir(&dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let (status, stderr) = interrupt_after_progress(child);
        assert_eq!(status.code(), Some(130), "{stderr}");
    }
    let o = skinbot(&dir, &["sweep-merge", "parts"]);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr.contains("was stopped before its end"),
        "{}",
        o.stderr
    );
    assert!(!dir.join("parts/results.parquet").exists());
    let o = skinbot(&dir, &["sweep-merge", "parts", "--allow-incomplete"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let doc = json(&dir.join("parts/sweep.json"));
    assert_eq!(doc["complete"], false);
    let rows = doc["rows"].as_u64().unwrap();
    // each shard past the tenth of its 30 cases it said were done (a row a case), short of all
    assert!((6..60).contains(&rows), "{rows}");
}
