//! The one helpers module of the workspace-level end-to-end tests in `tests/` (and of the
//! benchmarks that start the firmware): the built binary, scratch directories, the Python
//! reader, PIL images, JSON and MCAP files, figures as a reader sees them ([`figure`]), and a
//! client of QEMU's gdbstub ([`gdb`]).

pub mod figure;
pub mod gdb;

// The README's Rust blocks (the firmware loop) are compiled and run as doc tests of this
// package, so the README cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;

use std::path::PathBuf;

/// Path of the built `skinbot` binary of the profile these tests were built in, building it
/// first if needed.
///
/// Integration tests of the root package cannot use `CARGO_BIN_EXE_*` for a binary that lives
/// in another package, so this asks cargo to build it once (`cargo build --profile P -p
/// skinbot-cli`, the very build of `cargo run --release` when P is release: nothing is
/// compiled twice) and returns `target/<P's directory>/skinbot`. The profile is read from
/// where the test binary itself lives (`target/<dir>/deps/`).
pub fn skinbot_bin() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let exe = std::env::current_exe().expect("the test binary's path");
            let profile_dir = exe
                .parent()
                .and_then(|deps| deps.parent())
                .expect("the test binary lives in target/<profile>/deps")
                .to_path_buf();
            let name = profile_dir
                .file_name()
                .and_then(|n| n.to_str())
                .expect("a UTF-8 profile directory");
            // the dev and test profiles build into target/debug
            let profile = if name == "debug" { "dev" } else { name };
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = std::process::Command::new(cargo)
                .args(["build", "--quiet", "--locked", "--profile", profile])
                .args(["-p", "skinbot-cli", "--bin", "skinbot"])
                .current_dir(workspace_root())
                .status()
                .expect("cargo build could not start");
            assert!(status.success(), "building the skinbot binary failed");
            profile_dir.join(format!("skinbot{}", std::env::consts::EXE_SUFFIX))
        })
        .clone()
}

/// The workspace root (where the root `Cargo.toml` is).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The output of one run of the binary.
pub struct Output {
    /// Exit code.
    pub code: i32,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// Runs `skinbot ARGS` in `dir` with `RUST_BACKTRACE=full` (so that a backtrace, if the
/// binary ever printed one, would show).
pub fn skinbot(dir: &std::path::Path, args: &[&str]) -> Output {
    let out = std::process::Command::new(skinbot_bin())
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", "full")
        .output()
        .expect("the skinbot binary could not start");
    Output {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A fresh empty directory under the target directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = workspace_root().join("target").join("e2e").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

/// Asserts that an error output is one line, with no backtrace and no panic.
pub fn assert_one_line_error(o: &Output) {
    let lines: Vec<&str> = o.stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "expected one line on stderr, got: {:?}",
        o.stderr
    );
    assert!(
        !o.stderr.contains("backtrace") && !o.stderr.contains("panicked"),
        "{}",
        o.stderr
    );
}

/// The paper scenario shipped in `scenarios/`.
pub fn paper_scenario() -> PathBuf {
    workspace_root().join("scenarios/paper.toml")
}

/// Runs `skinbot CMD SCENARIO ARGS...` in `dir` (see [`skinbot`]).
pub fn skinbot_with(
    dir: &std::path::Path,
    cmd: &str,
    scenario: &std::path::Path,
    args: &[&str],
) -> Output {
    let scenario = scenario.to_str().expect("a UTF-8 path");
    let mut all = vec![cmd, scenario];
    all.extend_from_slice(args);
    skinbot(dir, &all)
}

/// Runs the independent Python reader (`tests/python/check_mcap.py`) on `log` with `args`
/// and asserts that every message passed; returns its output. Skipped (with a note, and
/// `None`) when `SKINBOT_PYTHON` is not set, which CI refuses.
pub fn python_reader(log: &std::path::Path, args: &[&std::ffi::OsStr]) -> Option<String> {
    let py = match std::env::var("SKINBOT_PYTHON") {
        Ok(p) if !p.is_empty() => p,
        _ => {
            assert!(
                std::env::var("CI").is_err(),
                "CI must set SKINBOT_PYTHON (see .ci/run)"
            );
            eprintln!("note: SKINBOT_PYTHON not set; the independent Python reader was not run (scripts/test.sh sets it)");
            return None;
        }
    };
    let script = workspace_root().join("tests/python/check_mcap.py");
    let out = std::process::Command::new(py)
        .arg(script)
        .arg(log)
        .args(args)
        .output()
        .expect("python could not start");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "python reader failed:\n{text}");
    assert!(text.contains(" passed, 0 failed"), "{text}");
    Some(text)
}

/// The PIL images' directory (`firmware/pil`: `skinbot-pil-musca-b1` and
/// `skinbot-pil-netduinoplus2`), built first if needed (`cargo build --release` in the firmware
/// workspace, for thumbv7em-none-eabihf: the build `firmware/run.sh` made, so nothing is
/// compiled twice). `qemu-system-arm` must be on the PATH: `firmware/run.sh` and
/// `scripts/test.sh` install it.
pub fn pil_images() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let fw = workspace_root().join("firmware");
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = std::process::Command::new(cargo)
                .args(["build", "--quiet", "--locked", "--release"])
                .args(["--target", "thumbv7em-none-eabihf", "-p", "skinbot-fw-pil"])
                .current_dir(&fw)
                .env_remove("CARGO_TARGET_DIR")
                .status()
                .expect("cargo build could not start");
            assert!(
                status.success(),
                "building the PIL image failed (rustup target add thumbv7em-none-eabihf)"
            );
            let qemu = std::process::Command::new("qemu-system-arm")
                .arg("--version")
                .output();
            assert!(
                qemu.is_ok_and(|o| o.status.success()),
                "qemu-system-arm is not installed: scripts/test.sh and firmware/run.sh install it"
            );
            fw.join("target/thumbv7em-none-eabihf/release")
        })
        .clone()
}

/// The JSON document in the file at `p` (a summary a test had written).
pub fn json(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Copies the MCAP log `src` to `dst` without its attachments (the scenario's TOML and the
/// URDF): every message on its channel and every metadata record, rewritten by the `mcap`
/// crate. Returns the names of the attachments left out.
pub fn without_attachments(src: &std::path::Path, dst: &std::path::Path) -> Vec<String> {
    use mcap::records::Record;
    let bytes = std::fs::read(src).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(dst).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let mut removed = Vec::new();
    for record in mcap::read::LinearReader::new(&bytes).unwrap() {
        match record.unwrap() {
            Record::Attachment { header, .. } => removed.push(header.name),
            Record::Metadata(m) => w.write_metadata(&m).unwrap(),
            _ => {}
        }
    }
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        w.write(&m.unwrap()).unwrap();
    }
    w.finish().unwrap();
    removed
}
