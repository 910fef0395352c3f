//! Scenario validation through the built binary: every file in `tests/bad_scenarios` is
//! refused with exit code 2 and the one-line message its `# expect:` header names; every
//! shipped scenario passes.

use skinbot_workspace::{assert_one_line_error, scratch, skinbot, skinbot_with, workspace_root};

#[test]
fn bad_scenarios_are_refused_with_their_message() {
    let dir = workspace_root().join("tests/bad_scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} has no '# expect:' first line", path.display()));
        let name = path.file_name().unwrap().to_str().unwrap();
        let o = skinbot(&dir, &["check", name]);
        assert_eq!(o.code, 2, "{name}: exit code, stderr {}", o.stderr);
        assert_one_line_error(&o);
        assert!(
            o.stderr.starts_with(&format!("skinbot: error: {name}: ")),
            "{name}: names the file: {}",
            o.stderr
        );
        assert!(
            o.stderr.contains(expect),
            "{name}: expected {expect:?} in {:?}",
            o.stderr
        );
        n += 1;
    }
    assert!(n >= 15, "only {n} bad scenarios");
}

#[test]
fn a_bad_scenario_is_not_run_and_writes_nothing() {
    let dir = scratch("bad_run");
    let bad = workspace_root().join("tests/bad_scenarios/negative_mass.toml");
    let o = skinbot_with(&dir, "run", &bad, &["--summary", "s.json"]);
    assert_eq!(o.code, 2);
    assert_one_line_error(&o);
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing may be written"
    );
    let o = skinbot(&dir, &["check", "no-such-file.toml"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("no-such-file.toml: cannot read"),
        "{}",
        o.stderr
    );
}

#[test]
fn shipped_scenarios_pass() {
    let dir = workspace_root().join("scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) == Some("toml") {
            let o = skinbot(&dir, &["check", path.to_str().unwrap()]);
            assert_eq!(o.code, 0, "{}: {}", path.display(), o.stderr);
            assert!(o.stdout.contains(": ok"));
            n += 1;
        }
    }
    assert!(n >= 3);
}
