//! Hostile input, through the built binary: outputs that must not be replaced, concurrent
//! writers, signals, broken standard streams, arrays of the wrong length, values that pass
//! validation but overflow downstream, unbounded inputs, exit codes of faulted runs. Each
//! case checks the exit code, the one-line message (file, field, value), and that no file
//! was left behind or clobbered.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use skinbot_workspace::{
    assert_one_line_error, paper_scenario, scratch, skinbot, skinbot_bin, skinbot_with, Output,
};

/// The paper scenario with `duration_s` replaced, written to `dir/name`.
fn paper_with_duration(dir: &Path, name: &str, duration_s: f64) -> PathBuf {
    let text = std::fs::read_to_string(paper_scenario()).unwrap();
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("duration_s") {
                format!("duration_s = {duration_s:?}")
            } else {
                l.to_string()
            }
        })
        .collect();
    let p = dir.join(name);
    std::fs::write(&p, out.join("\n")).unwrap();
    p
}

/// Names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn no_temporaries(dir: &Path) {
    let left: Vec<String> = listing(dir)
        .into_iter()
        .filter(|n| n.contains(".partial"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// A refusal: exit 2, one line naming `what`.
fn refused(o: &Output, what: &str) {
    assert_eq!(o.code, 2, "exit code; stderr {}", o.stderr);
    assert_one_line_error(o);
    assert!(
        o.stderr.contains(what),
        "expected {what:?} in {:?}",
        o.stderr
    );
}

/// The number of /controller messages in an MCAP file, read by the `mcap` crate (a reader
/// other than the writer): a corrupt or truncated file fails here.
fn controller_messages(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.expect("a valid MCAP file"))
        .filter(|m| m.channel.topic == "/controller")
        .count()
}

#[test]
fn targets_that_must_not_be_replaced_are_refused() {
    let dir = scratch("hostile_targets");
    let scen = paper_with_duration(&dir, "s.toml", 0.1);
    let before = std::fs::read(&scen).unwrap();
    // the scenario itself, directly and through a hard link
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "s.toml"]),
        "is the input",
    );
    std::fs::hard_link(&scen, dir.join("same.toml")).unwrap();
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "same.toml"]),
        "is the input",
    );
    refused(
        &skinbot_with(&dir, "run", &scen, &["--no-log", "--summary", "s.toml"]),
        "is the input",
    );
    // log and summary on one file
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "x", "--summary", "./x"]),
        "also the -o output",
    );
    // a directory, a trailing slash, a device, a FIFO
    std::fs::create_dir(dir.join("d")).unwrap();
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "d"]),
        "-o d: exists and is a directory",
    );
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "d/"]),
        "must name a file",
    );
    refused(
        &skinbot_with(&dir, "run", &scen, &["--no-log", "--summary", "d"]),
        "--summary d",
    );
    refused(
        &skinbot_with(&dir, "run", &scen, &["-o", "/dev/null"]),
        "not a regular file",
    );
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        refused(
            &skinbot_with(&dir, "run", &scen, &["-o", "fifo"]),
            "not a regular file",
        );
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::metadata(&fifo).unwrap().file_type().is_fifo(),
            "the FIFO is still one"
        );
    }
    {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device());
    }
    assert_eq!(
        std::fs::read(&scen).unwrap(),
        before,
        "the scenario is untouched"
    );
    no_temporaries(&dir);
    assert!(listing(&dir.join("d")).is_empty());
}

#[test]
fn a_planted_symlink_is_not_followed_and_concurrent_writers_leave_one_valid_file() {
    let dir = scratch("hostile_concurrent");
    paper_with_duration(&dir, "s.toml", 1.0);
    // the old fixed temporary name, pointing at a file that must survive
    std::fs::write(dir.join("victim"), b"precious").unwrap();
    std::os::unix::fs::symlink(dir.join("victim"), dir.join("same.mcap.partial")).unwrap();
    let spawn = || {
        Command::new(skinbot_bin())
            .args(["run", "s.toml", "-o", "same.mcap"])
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    for child in [a, b] {
        let out = child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert_eq!(
        controller_messages(&dir.join("same.mcap")),
        1000,
        "one complete log"
    );
    assert_eq!(std::fs::read(dir.join("victim")).unwrap(), b"precious");
    assert!(std::fs::symlink_metadata(dir.join("same.mcap.partial"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(
        listing(&dir),
        ["s.toml", "same.mcap", "same.mcap.partial", "victim"]
    );
}

/// SIGINT, SIGTERM and SIGHUP during a run: the exit code shells expect, no temporary file,
/// and the log that was there before is intact.
#[test]
fn signals_leave_no_partial_file_and_keep_the_old_log() {
    let dir = scratch("hostile_signals");
    let short = paper_with_duration(&dir, "short.toml", 0.2);
    paper_with_duration(&dir, "long.toml", 600.0);
    let o = skinbot_with(&dir, "run", &short, &["-o", "out.mcap"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let old = std::fs::read(dir.join("out.mcap")).unwrap();
    for (sig, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let mut child = Command::new(skinbot_bin())
            .args(["run", "long.toml", "-o", "out.mcap", "--summary", "s.json"])
            .current_dir(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // wait until the log is being written
        let start = Instant::now();
        while !listing(&dir).iter().any(|n| n.contains(".partial")) {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the run never started its log"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        // and has grown: the run is past its start, writing samples
        let grown = |dir: &Path| {
            std::fs::read_dir(dir).unwrap().any(|e| {
                let e = e.unwrap();
                e.file_name().to_string_lossy().contains(".partial")
                    && e.metadata().is_ok_and(|m| m.len() > 64 * 1024)
            })
        };
        while !grown(&dir) {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "the run's log never grew"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        let killed = Command::new("kill")
            .args([format!("-{sig}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{sig}");
        no_temporaries(&dir);
        assert_eq!(
            std::fs::read(dir.join("out.mcap")).unwrap(),
            old,
            "SIG{sig}: old log intact"
        );
        assert!(
            !dir.join("s.json").exists(),
            "SIG{sig}: no summary of an interrupted run"
        );
    }
}

#[test]
fn broken_standard_streams_never_panic_and_the_summary_is_written() {
    let dir = scratch("hostile_streams");
    paper_with_duration(&dir, "s.toml", 0.1);
    // a full stdout: exit 1, the summary still written
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(skinbot_bin())
        .args(["run", "s.toml", "--no-log", "--summary", "s.json"])
        .current_dir(&dir)
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot write to standard output"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("s.json")).unwrap()).unwrap();
    assert_eq!(summary["completed"], true);
    // a full stderr on bad input: still exit 2, not an abort
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let bad = skinbot_workspace::workspace_root().join("tests/bad_scenarios/negative_mass.toml");
    let st = Command::new(skinbot_bin())
        .args(["check".as_ref(), bad.as_os_str()])
        .stderr(full)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(2));
    // a closed pipe: quietly 0
    let mut child = Command::new(skinbot_bin())
        .args(["run", "s.toml", "--no-log"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    no_temporaries(&dir);
}

/// Scenario snippets that must be refused, with the text their message must contain.
const REFUSED: &[(&str, &str)] = &[
    ("[friction]\ncoulomb = [0.3, 0.3, 0.3, \"junk\", {a = 1}]", "friction.coulomb: invalid length 5, expected an array of 3 numbers"),
    ("[controller.blf]\nk1 = [10, 10, 10, -5]", "controller.blf.k1: invalid length 4"),
    ("[controller.blf]\ncentres = [-1.5, -1, -0.5, 0, 0.5, 1, 1.5, 2]", "controller.blf.centres: invalid length 8, expected an array of 7 numbers"),
    ("[surface]\nschedule = [[0, 30], [1, 40, 5]]", "surface.schedule[1]: invalid length 3"),
    ("[[disturbance.terms]]\namplitude = [1, 1, 1, 1]\nomega = [1, 1, 1]", "disturbance.terms[0].amplitude: invalid length 4"),
    ("[simulation]\nduration_s = 86400\ncontrol_rate_hz = 1000000\nsubsteps = 1000", "simulation.duration_s = 86400: must be finite and <= 1"),
    ("[reference]\nkind = \"sinusoid\"\noffset = [1, 1, 1]\namplitude = [0.5, 0.5, 0.5]\nperiod_s = [5e-324, 6, 6]", "reference.period_s[0] = 5e-324: must be a whole number of nanoseconds"),
    ("[controller.blf]\ngamma = 0", "controller.blf.gamma = 0: must be finite and > 0"),
    ("description = \"bell \\u0007\"", "description"),
];

#[test]
fn wrong_shapes_and_unbounded_values_are_refused_by_name() {
    let dir = scratch("hostile_shapes");
    for (i, (snippet, want)) in REFUSED.iter().enumerate() {
        let name = format!("case{i}.toml");
        std::fs::write(dir.join(&name), format!("name = \"x\"\n{snippet}\n")).unwrap();
        let o = skinbot(&dir, &["check", &name]);
        refused(&o, &format!("{name}: {want}"));
    }
    // a NUL in the name (it becomes a file name)
    std::fs::write(dir.join("nul.toml"), "name = \"a\\u0000b\"\n").unwrap();
    refused(&skinbot(&dir, &["check", "nul.toml"]), "nul.toml: name = ");
    // 100 disturbance terms
    let mut many = String::from("name = \"x\"\n");
    for _ in 0..100 {
        many.push_str("[[disturbance.terms]]\namplitude = [0.1, 0.1, 0.1]\nomega = [1, 1, 1]\n");
    }
    std::fs::write(dir.join("many.toml"), many).unwrap();
    refused(
        &skinbot(&dir, &["check", "many.toml"]),
        "disturbance.terms = 100 values: must be between 0 and 32 values",
    );
    // files that are not small regular files
    refused(
        &skinbot(&dir, &["check", "/dev/zero"]),
        "/dev/zero: cannot read: not a regular file",
    );
    std::fs::write(dir.join("big.toml"), vec![b'#'; 2 << 20]).unwrap();
    refused(
        &skinbot(&dir, &["check", "big.toml"]),
        "big.toml: cannot read: larger than 1024 KiB",
    );
    // a typo'd table in a robot file
    std::fs::write(dir.join("robot.toml"), "[robbot]\nm1 = 7\n").unwrap();
    refused(
        &skinbot(&dir, &["inspect", "--q", "0,1,0", "--robot", "robot.toml"]),
        "robot.toml: robbot: unknown field `robbot`, expected `robot`",
    );
    no_temporaries(&dir);
}

#[test]
fn values_that_overflow_downstream_end_in_a_named_fault_not_null() {
    let dir = scratch("hostile_overflow");
    std::fs::write(
        dir.join("b.toml"),
        "name = \"bigb\"\n[controller.blf]\nb = [1e39, 0.005, 0.005]\n[adhesion]\nstop_on_loss = false\n",
    )
    .unwrap();
    let o = skinbot(&dir, &["run", "b.toml", "--summary", "s.json"]);
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(
        o.stderr.contains("beyond the log's f32 range"),
        "{}",
        o.stderr
    );
    let summary = std::fs::read_to_string(dir.join("s.json")).unwrap();
    assert!(!summary.contains("null"), "{summary}");
    // its log is valid and says it has no samples
    assert_eq!(controller_messages(&dir.join("bigb.mcap")), 0);
    let o = skinbot(&dir, &["plot", "bigb.mcap", "-o", "figs"]);
    refused(&o, "bigb.mcap: the log has no samples");
    let o = skinbot(
        &dir,
        &["inspect", "--q", "0,1,0", "--qd", "1e200,0,0", "--json"],
    );
    refused(&o, "--qd 1e200,0.0,0.0: the model overflows");
    assert!(o.stdout.is_empty());
    let o = skinbot(&dir, &["inspect", "--q", "1e308,1e308,0.1"]);
    refused(&o, "--q 1e308,1e308,0.1");
    no_temporaries(&dir);
}

#[test]
fn compare_exits_3_when_a_run_faults_and_plot_names_the_file() {
    let dir = scratch("hostile_compare");
    // the paper's reference climbs to 41.4° of pitch near t = 1.9 s: a 41° guard faults both
    std::fs::write(
        dir.join("f.toml"),
        "name = \"f\"\n[guards]\npitch_max_deg = 41\n[simulation]\nduration_s = 6\n",
    )
    .unwrap();
    let o = skinbot(&dir, &["compare", "f.toml", "--no-log"]);
    assert_eq!(o.code, 3, "{}\n{}", o.stdout, o.stderr);
    assert!(
        o.stderr.contains("blf-fuzzy ended in a fault"),
        "{}",
        o.stderr
    );
    assert!(o.stdout.contains("Table 1"), "the table is still printed");
    // both runs fault at t = 0: compare --plot says there is nothing to draw, never hangs
    std::fs::write(
        dir.join("z.toml"),
        "name = \"z\"\n[controller.blf]\nb = [1e39, 0.005, 0.005]\n[simulation]\nduration_s = 1\n",
    )
    .unwrap();
    let o = skinbot(&dir, &["compare", "z.toml", "--no-log", "--plot", "figs"]);
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(o.stdout.contains("no figures"), "{}", o.stdout);
    assert!(!dir.join("figs").exists());
    // plot of something that is not a log names it
    std::fs::write(dir.join("junk.mcap"), b"not an mcap file").unwrap();
    refused(
        &skinbot(&dir, &["plot", "junk.mcap"]),
        "junk.mcap: not a valid MCAP file",
    );
    refused(
        &skinbot(&dir, &["plot", "absent.mcap"]),
        "cannot read absent.mcap",
    );
    no_temporaries(&dir);
}

#[test]
fn figures_are_planned_before_anything_is_drawn() {
    let dir = scratch("hostile_figures");
    let scen = paper_with_duration(&dir, "s.toml", 0.1);
    let o = skinbot_with(&dir, "run", &scen, &["-o", "p.mcap"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    // the log itself named like a figure in the output directory
    std::fs::create_dir(dir.join("figs")).unwrap();
    std::fs::copy(dir.join("p.mcap"), dir.join("figs/fig4_trajectory.svg")).unwrap();
    let log = std::fs::read(dir.join("p.mcap")).unwrap();
    refused(
        &skinbot(&dir, &["plot", "figs/fig4_trajectory.svg", "-o", "figs"]),
        "is the input",
    );
    assert_eq!(
        std::fs::read(dir.join("figs/fig4_trajectory.svg")).unwrap(),
        log
    );
    // a FIFO or a directory where a figure goes, a file where the directory goes
    let made = Command::new("mkfifo")
        .arg(dir.join("figs/fig6_torques.png"))
        .status();
    if made.is_ok_and(|s| s.success()) {
        refused(
            &skinbot(&dir, &["plot", "p.mcap", "-o", "figs"]),
            "not a regular file",
        );
    }
    std::fs::create_dir_all(dir.join("d2/fig5_errors.svg")).unwrap();
    refused(
        &skinbot(&dir, &["plot", "p.mcap", "-o", "d2"]),
        "exists and is a directory",
    );
    assert!(
        listing(&dir.join("d2")) == ["fig5_errors.svg"],
        "nothing drawn: {:?}",
        listing(&dir.join("d2"))
    );
    refused(
        &skinbot(&dir, &["plot", "p.mcap", "-o", "s.toml"]),
        "-o s.toml: exists and is not a directory",
    );
    // compare: the scenario named like a figure, and a log directory that is a file
    std::fs::copy(&scen, dir.join("figs/fig5_errors_compare.svg")).unwrap();
    refused(
        &skinbot(
            &dir,
            &[
                "compare",
                "figs/fig5_errors_compare.svg",
                "--no-log",
                "--plot",
                "figs",
            ],
        ),
        "is the input",
    );
    refused(
        &skinbot(&dir, &["compare", "s.toml", "--log-dir", "s.toml"]),
        "--log-dir s.toml: exists and is not a directory",
    );
    assert_eq!(
        listing(&dir),
        ["d2", "figs", "p.mcap", "s.toml"],
        "no log written by a refused compare"
    );
    no_temporaries(&dir);
    no_temporaries(&dir.join("figs"));
}

#[test]
fn fifo_inputs_and_crafted_logs_are_refused_at_once() {
    let dir = scratch("hostile_inputs");
    for name in ["f.toml", "f.mcap"] {
        let made = Command::new("mkfifo").arg(dir.join(name)).status();
        if !made.is_ok_and(|s| s.success()) {
            return;
        }
    }
    let start = Instant::now();
    refused(
        &skinbot(&dir, &["check", "f.toml"]),
        "f.toml: cannot read: not a regular file",
    );
    refused(
        &skinbot(&dir, &["inspect", "--q", "0,1,0", "--robot", "f.toml"]),
        "not a regular file",
    );
    refused(
        &skinbot(&dir, &["plot", "f.mcap"]),
        "cannot read f.mcap: not a regular file",
    );
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "a FIFO input blocked"
    );
    // a record that claims 2^62 bytes: an error, not an allocation
    let mut bytes = b"\x89MCAP0\r\n".to_vec();
    bytes.push(0x01); // Header: profile "", library ""
    bytes.extend(8u64.to_le_bytes());
    bytes.extend([0u8; 8]);
    bytes.push(0x05); // Message
    bytes.extend((1u64 << 62).to_le_bytes());
    bytes.extend([0u8; 16]);
    std::fs::write(dir.join("huge.mcap"), &bytes).unwrap();
    let o = skinbot(&dir, &["plot", "huge.mcap", "-o", "figs"]);
    refused(&o, "huge.mcap: not a valid MCAP file");
    assert!(!dir.join("figs").exists());
}

#[test]
fn limits_signals_and_names_at_the_edges() {
    let dir = scratch("hostile_edges");
    let scen = paper_with_duration(&dir, "s.toml", 0.5);
    // a file-size limit (SIGXFSZ) is a write error: exit 1, no temporary, old file intact
    std::fs::write(dir.join("out.mcap"), b"OLD").unwrap();
    let st = Command::new("sh")
        .args([
            "-c",
            &format!(
                "ulimit -f 100; exec '{}' run s.toml -o out.mcap",
                skinbot_bin().display()
            ),
        ])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(1), "{err}");
    assert!(err.contains("out.mcap"), "{err}");
    assert_eq!(std::fs::read(dir.join("out.mcap")).unwrap(), b"OLD");
    no_temporaries(&dir);
    // a long, legal file name
    let long = format!("{}.mcap", "n".repeat(245));
    let o = skinbot_with(&dir, "run", &scen, &["-o", &long, "--log-rate", "100"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(dir.join(&long).exists());
    // a TOML key with a terminal escape is echoed escaped, on one line
    std::fs::write(
        dir.join("esc.toml"),
        "name = \"x\"\n\"a\\u001b[2K\\rb\" = 1\n",
    )
    .unwrap();
    let o = skinbot(&dir, &["check", "esc.toml"]);
    refused(&o, "esc.toml");
    assert!(
        !o.stderr.contains('\u{1b}') && !o.stderr.contains('\r'),
        "{:?}",
        o.stderr
    );
    // SIGTERM at any moment, even as files are being created: no temporary file is left. The
    // moments are events, not times: at once, and after each line the run prints (the
    // summary's file is written between its last two)
    for i in 0..40usize {
        let mut child = Command::new(skinbot_bin())
            .args(["run", "s.toml", "--no-log", "--summary", "o.json"])
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
        for _ in 0..i % 11 {
            let mut line = String::new();
            if std::io::BufRead::read_line(&mut out, &mut line).unwrap_or(0) == 0 {
                break;
            }
        }
        let _ = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status();
        drop(out);
        let _ = child.wait();
        no_temporaries(&dir);
    }
}
