//! The parts of a sharded sweep merged: the rows of the whole in case order, the whole's
//! `sweep.json` and metadata; a missing, repeated, renamed or foreign part refused by name,
//! and an incomplete one unless allowed. The parts are tables built here, written as the
//! shards of a run write them.

use super::*;
use skinbot_table::Column;

/// A fresh, empty directory for test `name`.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("skinbot-sweep-merge-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A part's rows: each of `cases` run by both controllers, `error_max_abs` = 10 × case, plus
/// 1 for smc (so that every row is known by its value).
fn part_table(cases: &[i64]) -> Table {
    let mut case = Vec::new();
    let mut controller = Vec::new();
    let mut error = Vec::new();
    for c in cases {
        for (k, name) in ["blf-fuzzy", "smc"].iter().enumerate() {
            case.push(*c);
            controller.push(name.to_string());
            error.push(10.0 * *c as f64 + k as f64);
        }
    }
    let n = case.len();
    let mut t = Table::default();
    t.push("case", Column::I64(case));
    t.push("controller", Column::Str(controller));
    t.push("error_max_abs", Column::F64(error));
    t.push("completed", Column::Bool(vec![true; n]));
    t.push("within_barrier", Column::Bool(vec![true; n]));
    t.push("attached", Column::Bool(vec![true; n]));
    t.push("fault", Column::Str(vec![String::new(); n]));
    t
}

/// The `sweep.json` of shard `index` of `count` of a 5-case sweep with seed `seed`.
fn part_doc(index: u64, count: u64, seed: u64, complete: bool) -> serde_json::Value {
    json!({
        "sweep_sha256": "5e5e",
        "scenario_sha256": "ba5e",
        "skinbot_version": "0.1.0",
        "cases": 5,
        "seed": seed,
        "shard": { "index": index, "count": count },
        "controllers": ["blf-fuzzy", "smc"],
        "complete": complete,
        "totals": {},
    })
}

/// Writes the part `name` of `dir`: `t` as Parquet with `doc` as its `sweep_json`.
fn write_part(dir: &Path, name: &str, t: &Table, doc: &serde_json::Value) -> PathBuf {
    let p = dir.join(name);
    let meta = [("sweep_json", doc.to_string())];
    std::fs::write(&p, t.to_parquet(&meta).unwrap()).unwrap();
    p
}

/// Shard 0 (cases 0, 2, 4) and shard 1 (cases 1, 3) of the 5-case sweep in `dir`; shard 1
/// complete or not.
fn two_parts(dir: &Path, second_complete: bool) -> (PathBuf, PathBuf) {
    let a = write_part(
        dir,
        "part-00000-of-00002.parquet",
        &part_table(&[0, 2, 4]),
        &part_doc(0, 2, 1, true),
    );
    let b = write_part(
        dir,
        "part-00001-of-00002.parquet",
        &part_table(&[1, 3]),
        &part_doc(1, 2, 1, second_complete),
    );
    (a, b)
}

/// The message of `r`'s refusal.
fn refusal<T>(r: Result<T, Error>) -> String {
    match r {
        Ok(_) => panic!("not refused"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_parts_merge_into_the_whole_in_case_order() {
    let dir = scratch("whole");
    let (a, b) = two_parts(&dir, true);
    std::fs::write(dir.join("part-00000-of-00002.csv"), "not a part").unwrap();
    let found = parts(&dir).unwrap();
    assert_eq!(found, [(0, 2, a), (1, 2, b)]);
    let m = merge(&dir, &found, false).unwrap();
    assert_eq!(
        m.table.column("case"),
        Some(&Column::I64(vec![0, 0, 1, 1, 2, 2, 3, 3, 4, 4]))
    );
    // within a case, the rows keep their order: blf-fuzzy, then smc
    assert_eq!(
        m.table.f64s("error_max_abs"),
        [0.0, 1.0, 10.0, 11.0, 20.0, 21.0, 30.0, 31.0, 40.0, 41.0]
    );
    assert!(m.complete && m.incomplete.is_empty());
    assert_eq!(m.doc["rows"], 10);
    assert_eq!(m.doc["cases_run"], 5, "10 rows of 2 controllers");
    assert_eq!(m.doc["complete"], true);
    assert_eq!(m.doc["merged_from"], 2);
    assert!(m.doc["shard"].is_null());
    assert_eq!(m.doc["seed"], 1);
    assert_eq!(m.doc["totals"]["blf-fuzzy"]["cases"], 5);
    assert_eq!(m.doc["totals"]["smc"]["error_max_abs_m"]["max"], 41.0);
    let keys: Vec<&str> = m.meta.iter().map(|(k, _)| *k).collect();
    assert_eq!(
        keys,
        [
            "skinbot_version",
            "sweep_sha256",
            "scenario_sha256",
            "cases",
            "shard",
            "sweep_json"
        ]
    );
    assert_eq!(m.meta[1].1, "5e5e");
    assert_eq!(m.meta[3].1, "5");
    assert_eq!(m.meta[4].1, "");
    // the stored sweep.json is the whole's, without the merge's own count
    let stored: serde_json::Value = serde_json::from_str(&m.meta[5].1).unwrap();
    assert_eq!(stored["rows"], 10);
    assert!(stored.get("merged_from").is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_or_repeated_part_is_refused_by_name() {
    let dir = scratch("missing");
    assert!(refusal(parts(&dir)).ends_with(": no part-*-of-*.parquet files"));
    let t = part_table(&[0]);
    write_part(
        &dir,
        "part-00000-of-00003.parquet",
        &t,
        &part_doc(0, 3, 1, true),
    );
    write_part(
        &dir,
        "part-00002-of-00003.parquet",
        &t,
        &part_doc(2, 3, 1, true),
    );
    assert_eq!(
        refusal(parts(&dir)),
        format!(
            "{}: 1 of 3 parts are missing: part-00001-of-00003.parquet",
            dir.display()
        )
    );
    write_part(
        &dir,
        "part-00001-of-00004.parquet",
        &t,
        &part_doc(1, 4, 1, true),
    );
    let e = refusal(parts(&dir));
    assert!(
        e.contains("parts of 3 shards and of 4") && e.contains("part-00001-of-00004.parquet"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();

    // the same part under two names
    let dir = scratch("twice");
    two_parts(&dir, true);
    write_part(&dir, "part-1-of-2.parquet", &t, &part_doc(1, 2, 1, true));
    let e = refusal(parts(&dir));
    assert!(e.contains("part 1 of 2 twice"), "{e}");
    assert!(
        e.contains("part-1-of-2.parquet") && e.contains("part-00001-of-00002.parquet"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();

    // a part copied under another part's name: its rows would be merged twice
    let dir = scratch("renamed");
    let (a, _) = two_parts(&dir, true);
    let b = dir.join("part-00001-of-00002.parquet");
    std::fs::copy(&a, &b).unwrap();
    let e = refusal(merge(&dir, &parts(&dir).unwrap(), false));
    assert_eq!(
        e,
        format!(
            "{}: its sweep.json is of shard 0/2, its name says 1/2: a part renamed from another, whose rows would be merged twice",
            b.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_part_of_another_sweep_is_refused_by_name() {
    let dir = scratch("foreign");
    two_parts(&dir, true);
    let b = write_part(
        &dir,
        "part-00001-of-00002.parquet",
        &part_table(&[1, 3]),
        &part_doc(1, 2, 2, true),
    );
    let e = refusal(merge(&dir, &parts(&dir).unwrap(), false));
    assert_eq!(
        e,
        format!(
            "{}: another sweep than the first part (seed 2 against 1)",
            b.display()
        )
    );
    // a Parquet table without a sweep's metadata
    let t = part_table(&[1, 3]);
    std::fs::write(&b, t.to_parquet(&[]).unwrap()).unwrap();
    let e = refusal(merge(&dir, &parts(&dir).unwrap(), false));
    assert_eq!(
        e,
        format!(
            "{}: not a skinbot sweep part (no sweep_json metadata)",
            b.display()
        )
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_incomplete_part_is_merged_only_when_allowed() {
    let dir = scratch("incomplete");
    let (_, b) = two_parts(&dir, false);
    let found = parts(&dir).unwrap();
    let e = refusal(merge(&dir, &found, false));
    assert_eq!(
        e,
        format!(
            "{}: {} was stopped before its end (its sweep.json says complete = false): rerun that shard, or merge with --allow-incomplete",
            dir.display(),
            b.display()
        )
    );
    let m = merge(&dir, &found, true).unwrap();
    assert!(!m.complete);
    assert_eq!(m.incomplete, [b.display().to_string()]);
    assert_eq!(m.doc["complete"], false);
    assert_eq!(m.table.rows(), 10);
    std::fs::remove_dir_all(&dir).unwrap();
}
