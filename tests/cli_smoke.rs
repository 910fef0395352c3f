//! The binary starts, documents its units and exit codes, and rejects unknown commands with
//! a usage error.

use std::process::Command;

use skinbot_workspace::skinbot_bin;

#[test]
fn help_documents_units_and_exit_codes() {
    let out = Command::new(skinbot_bin()).arg("--help").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for word in [
        "inspect",
        "check",
        "run",
        "compare",
        "plot",
        "Exit codes",
        "radians",
    ] {
        assert!(text.contains(word), "--help lacks {word:?}:\n{text}");
    }
    let out = Command::new(skinbot_bin())
        .args(["inspect", "--help"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("RADIANS") && text.contains("DEGREES"),
        "{text}"
    );
}

#[test]
fn unknown_subcommand_is_a_usage_error() {
    let out = Command::new(skinbot_bin()).arg("fly").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Usage"));
}

#[test]
fn a_closed_stdout_is_not_an_error() {
    use std::process::Stdio;
    let mut child = Command::new(skinbot_bin())
        .args(["inspect", "--q", "0.3,1.2,0.2"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the report is printed
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
