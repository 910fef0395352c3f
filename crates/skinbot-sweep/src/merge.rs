//! `sweep-merge`: the part files of a sharded sweep, checked to be one sweep's, merged in case
//! order, with the totals recomputed from the rows.

use std::path::{Path, PathBuf};

use serde_json::json;

use crate::{Error, MAX_SHARDS};
use skinbot_table::Table;

/// The part files of `dir` (`part-I-of-N.parquet`) as (I, N, path) in order: all N of one
/// sweep, each once, or an error that says which are missing, repeated or foreign.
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
    if let Some(w) = parts.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(Error::Input(format!(
            "{}: part {} of {count} twice ({} and {}): one file a part",
            dir.display(),
            w[0].0,
            w[0].2.display(),
            w[1].2.display()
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

/// What every part of one sweep shares in its `sweep.json`.
const SAME_SWEEP: [&str; 5] = [
    "sweep_sha256",
    "scenario_sha256",
    "skinbot_version",
    "cases",
    "seed",
];

/// A part file's table and its `sweep.json` (from the Parquet metadata), and the part's
/// name in messages.
fn read_part(p: &Path) -> Result<(Table, serde_json::Value, String), Error> {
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
    Ok((t, doc, shown))
}

/// Refuses the part `shown` (its `doc`) when it is of another sweep than the first part's
/// `first`.
fn same_sweep(
    first: &serde_json::Value,
    doc: &serde_json::Value,
    shown: &str,
) -> Result<(), Error> {
    for k in SAME_SWEEP {
        if first[k] != doc[k] {
            return Err(Error::Input(format!(
                "{shown}: another sweep than the first part ({k} {} against {})",
                doc[k], first[k]
            )));
        }
    }
    Ok(())
}

/// Refuses the part `shown` (its `doc`) when its `sweep.json` is not of the shard its name
/// says, `index` of `count`: another part's file renamed, whose rows would be merged twice.
fn named_right(doc: &serde_json::Value, index: u64, count: u64, shown: &str) -> Result<(), Error> {
    let shard = &doc["shard"];
    let of = match (shard["index"].as_u64(), shard["count"].as_u64()) {
        (Some(i), Some(n)) if (i, n) == (index, count) => return Ok(()),
        (Some(i), Some(n)) => format!("of shard {i}/{n}"),
        _ => "of no shard".to_string(),
    };
    Err(Error::Input(format!(
        "{shown}: its sweep.json is {of}, its name says {index}/{count}: a part renamed from another, whose rows would be merged twice"
    )))
}

/// The `sweep.json` of the whole: the first part's `first`, with the merged table's rows,
/// its totals recomputed, whether every part was `complete`, and how many were merged.
fn merged_doc(
    first: serde_json::Value,
    merged: &Table,
    complete: bool,
    parts: usize,
) -> serde_json::Value {
    let mut doc = first;
    doc["shard"] = serde_json::Value::Null;
    doc["rows"] = json!(merged.rows());
    doc["cases_run"] =
        json!(merged.rows() / doc["controllers"].as_array().map_or(1, |c| c.len().max(1)));
    doc["complete"] = json!(complete);
    doc["totals"] = crate::rows::totals(merged);
    doc["merged_from"] = json!(parts);
    doc
}

/// The Parquet key-value metadata of the merged `doc`, as an unsharded run writes it (its
/// `sweep_json` the doc without the merge's own fields).
fn metadata(doc: &serde_json::Value) -> Vec<(&'static str, String)> {
    let text = |k: &str| doc[k].as_str().unwrap_or("").to_string();
    let mut stored = doc.clone();
    if let Some(o) = stored.as_object_mut() {
        o.remove("merged_from");
    }
    vec![
        ("skinbot_version", text("skinbot_version")),
        ("sweep_sha256", text("sweep_sha256")),
        ("scenario_sha256", text("scenario_sha256")),
        ("cases", doc["cases"].to_string()),
        ("shard", String::new()),
        (
            "sweep_json",
            serde_json::to_string(&stored).unwrap_or_default(),
        ),
    ]
}

/// Merges `parts` (from [`parts`]) of the sweep in `dir`: they must be one sweep's (the same
/// files, hashes, version, cases and seed), each the shard its name says, and each complete
/// unless `allow_incomplete`.
pub fn merge(
    dir: &Path,
    parts: &[(u64, u64, PathBuf)],
    allow_incomplete: bool,
) -> Result<Merged, Error> {
    let mut tables = Vec::new();
    let mut first_doc: Option<serde_json::Value> = None;
    let mut incomplete = Vec::new();
    for (index, count, p) in parts {
        let (t, doc, shown) = read_part(p)?;
        named_right(&doc, *index, *count, &shown)?;
        if let Some(first) = &first_doc {
            same_sweep(first, &doc, &shown)?;
        }
        if doc["complete"] != true {
            incomplete.push(shown);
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
    let complete = incomplete.is_empty();
    let doc = merged_doc(
        first_doc.unwrap_or_default(),
        &merged,
        complete,
        parts.len(),
    );
    Ok(Merged {
        table: merged,
        meta: metadata(&doc),
        doc,
        complete,
        incomplete,
    })
}

#[cfg(test)]
mod tests;
