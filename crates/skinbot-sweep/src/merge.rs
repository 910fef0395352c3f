//! `sweep-merge`: the part files of a sharded sweep, checked to be one sweep's, merged in case
//! order, with the totals recomputed from the rows.

use std::path::{Path, PathBuf};

use serde_json::json;

use crate::{Error, MAX_SHARDS};
use skinbot_table::Table;

/// The part files of `dir` (`part-I-of-N.parquet`) as (I, N, path) in order: all N of one
/// sweep, or an error that says which are missing or foreign.
pub fn parts(dir: &Path) -> Result<Vec<(u64, u64, PathBuf)>, Error> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| Error::Io(format!("cannot read {}: {e}", dir.display())))?;
    let mut parts: Vec<(u64, u64, PathBuf)> = Vec::new();
    for e in entries {
        let p = e
            .map_err(|e| Error::Io(format!("cannot list the directory: {e}")))?
            .path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(rest) = name
            .strip_prefix("part-")
            .and_then(|r| r.strip_suffix(".parquet"))
        {
            if let Some((i, n)) = rest.split_once("-of-") {
                if let (Ok(i), Ok(n)) = (i.parse(), n.parse()) {
                    parts.push((i, n, p.clone()));
                }
            }
        }
    }
    parts.sort();
    let count = parts
        .first()
        .map(|p| p.1)
        .ok_or_else(|| Error::Input(format!("{}: no part-*-of-*.parquet files", dir.display())))?;
    if let Some(other) = parts.iter().find(|p| p.1 != count) {
        return Err(Error::Input(format!(
            "{}: parts of {count} shards and of {} ({}): one sweep's parts only",
            dir.display(),
            other.1,
            other.2.display()
        )));
    }
    if count > MAX_SHARDS {
        return Err(Error::Input(format!(
            "{}: parts of {count} shards: at most {}",
            dir.display(),
            MAX_SHARDS
        )));
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !parts.iter().any(|p| p.0 == *i))
        .take(5)
        .map(|i| format!("part-{i:05}-of-{count:05}.parquet"))
        .collect();
    if !missing.is_empty() {
        let n = count - parts.len() as u64;
        return Err(Error::Input(format!(
            "{}: {n} of {count} parts are missing: {}{}",
            dir.display(),
            missing.join(", "),
            if n > 5 { ", ..." } else { "" }
        )));
    }
    Ok(parts)
}

/// The merged sweep.
pub struct Merged {
    /// Every part's rows, in case order.
    pub table: Table,
    /// The `sweep.json` of the whole, the totals recomputed.
    pub doc: serde_json::Value,
    /// The Parquet file's key-value metadata, as an unsharded run writes it.
    pub meta: Vec<(&'static str, String)>,
    /// Every part ran to its end.
    pub complete: bool,
    /// The parts that did not (merged only with `allow_incomplete`).
    pub incomplete: Vec<String>,
}

/// Merges `parts` (from [`parts`]) of the sweep in `dir`: they must be one sweep's (the same
/// files, hashes, version, cases and seed), and each complete unless `allow_incomplete`.
pub fn merge(
    dir: &Path,
    parts: &[(u64, u64, PathBuf)],
    allow_incomplete: bool,
) -> Result<Merged, Error> {
    let mut tables = Vec::new();
    let mut first_doc: Option<serde_json::Value> = None;
    let mut complete = true;
    let mut incomplete = Vec::new();
    for (_, _, p) in parts {
        let shown = p.display().to_string();
        let f = skinbot_files::open_regular(p)
            .map_err(|e| Error::Input(format!("cannot read {}: {e}", p.display())))?;
        let (t, kv) = Table::from_parquet(f, &shown)?;
        let get = |k: &str| kv.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
        let doc: serde_json::Value = get("sweep_json")
            .and_then(|s| serde_json::from_str(&s).ok())
            .ok_or_else(|| {
                Error::Input(format!(
                    "{shown}: not a skinbot sweep part (no sweep_json metadata)"
                ))
            })?;
        if let Some(d) = &first_doc {
            for k in [
                "sweep_sha256",
                "scenario_sha256",
                "skinbot_version",
                "cases",
                "seed",
            ] {
                if d[k] != doc[k] {
                    return Err(Error::Input(format!(
                        "{shown}: another sweep than the first part ({k} {} against {})",
                        doc[k], d[k]
                    )));
                }
            }
        }
        if doc["complete"] != true {
            complete = false;
            incomplete.push(shown.clone());
        }
        first_doc.get_or_insert(doc);
        tables.push(t);
    }
    if !incomplete.is_empty() && !allow_incomplete {
        return Err(Error::Input(format!(
            "{}: {} was stopped before its end (its sweep.json says complete = false): rerun that shard, or merge with --allow-incomplete",
            dir.display(),
            incomplete.join(", ")
        )));
    }
    let merged = Table::concat_sorted(&tables)?;
    let mut doc = first_doc.unwrap_or_default();
    let totals = crate::rows::totals(&merged);
    doc["shard"] = serde_json::Value::Null;
    doc["rows"] = json!(merged.rows());
    doc["cases_run"] =
        json!(merged.rows() / doc["controllers"].as_array().map_or(1, |c| c.len().max(1)));
    doc["complete"] = json!(complete);
    doc["totals"] = totals;
    doc["merged_from"] = json!(parts.len());
    let meta = [
        (
            "skinbot_version",
            doc["skinbot_version"].as_str().unwrap_or("").to_string(),
        ),
        (
            "sweep_sha256",
            doc["sweep_sha256"].as_str().unwrap_or("").to_string(),
        ),
        (
            "scenario_sha256",
            doc["scenario_sha256"].as_str().unwrap_or("").to_string(),
        ),
        ("cases", doc["cases"].to_string()),
        ("shard", String::new()),
        ("sweep_json", String::new()),
    ];
    // the merged doc without the merge's own fields, as an unsharded run writes it
    let mut stored = doc.clone();
    if let Some(o) = stored.as_object_mut() {
        o.remove("merged_from");
    }
    let meta: Vec<(&str, String)> = meta
        .into_iter()
        .map(|(k, v)| {
            if k == "sweep_json" {
                (k, serde_json::to_string(&stored).unwrap_or_default())
            } else {
                (k, v)
            }
        })
        .collect();
    Ok(Merged {
        table: merged,
        doc,
        meta,
        complete,
        incomplete,
    })
}
