//! `skinbot sweep-merge`: the part files of a sharded sweep, checked to be one sweep's,
//! merged in case order, with the totals recomputed from the rows.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

use super::table::Table;
use super::{names, rows, write_outputs, MergeArgs};
use crate::CliError;
use skinbot_files::Plan;

/// Runs `skinbot sweep-merge`: every part of one sweep, merged in case order, with the
/// totals recomputed.
pub fn merge(a: MergeArgs) -> Result<(), CliError> {
    let entries =
        std::fs::read_dir(&a.dir).with_context(|| format!("cannot read {}", a.dir.display()))?;
    let mut parts: Vec<(u64, u64, PathBuf)> = Vec::new();
    for e in entries {
        let p = e.context("cannot list the directory")?.path();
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
    let count = parts.first().map(|p| p.1).ok_or_else(|| {
        CliError::Input(format!("{}: no part-*-of-*.parquet files", a.dir.display()))
    })?;
    if let Some(other) = parts.iter().find(|p| p.1 != count) {
        return Err(CliError::Input(format!(
            "{}: parts of {count} shards and of {} ({}): one sweep's parts only",
            a.dir.display(),
            other.1,
            other.2.display()
        )));
    }
    if count > super::MAX_SHARDS {
        return Err(CliError::Input(format!(
            "{}: parts of {count} shards: at most {}",
            a.dir.display(),
            super::MAX_SHARDS
        )));
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !parts.iter().any(|p| p.0 == *i))
        .take(5)
        .map(|i| format!("part-{i:05}-of-{count:05}.parquet"))
        .collect();
    if !missing.is_empty() {
        let n = count - parts.len() as u64;
        return Err(CliError::Input(format!(
            "{}: {n} of {count} parts are missing: {}{}",
            a.dir.display(),
            missing.join(", "),
            if n > 5 { ", ..." } else { "" }
        )));
    }
    let (parquet, csv, json_path) = names(&a.dir, None);
    let mut plan = Plan::reading(&[]);
    plan.output("sweep-merge", &parquet)?;
    plan.output("sweep-merge", &json_path)?;
    if a.csv {
        plan.output("--csv", &csv)?;
    }
    let mut tables = Vec::new();
    let mut first_doc: Option<serde_json::Value> = None;
    let mut complete = true;
    let mut incomplete = Vec::new();
    for (_, _, p) in &parts {
        let shown = p.display().to_string();
        let f = skinbot_files::open_regular(p)
            .map_err(|e| CliError::Input(format!("cannot read {}: {e}", p.display())))?;
        let (t, kv) =
            Table::from_parquet(f, &shown).map_err(|e| CliError::Input(format!("{e:#}")))?;
        let get = |k: &str| kv.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
        let doc: serde_json::Value = get("sweep_json")
            .and_then(|s| serde_json::from_str(&s).ok())
            .ok_or_else(|| {
                CliError::Input(format!(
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
                    return Err(CliError::Input(format!(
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
    if !incomplete.is_empty() && !a.allow_incomplete {
        return Err(CliError::Input(format!(
            "{}: {} was stopped before its end (its sweep.json says complete = false): rerun that shard, or merge with --allow-incomplete",
            a.dir.display(),
            incomplete.join(", ")
        )));
    }
    let merged = Table::concat_sorted(&tables).map_err(|e| CliError::Input(format!("{e:#}")))?;
    let mut doc = first_doc.unwrap_or_default();
    let totals = rows::totals(&merged);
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
    write_outputs(
        &merged,
        &meta,
        (&parquet, a.csv.then_some(csv.as_path()), &json_path),
        &doc,
    )?;
    crate::say!("sweep-merge: {} parts, {} rows", parts.len(), merged.rows());
    rows::print_totals(&doc["totals"]);
    crate::say!("  results: {}, {}", parquet.display(), json_path.display());
    if let Some(p) = &a.plot {
        let name = doc["sweep"].as_str().unwrap_or("").to_string();
        if merged.rows() == 0 {
            crate::say!("  no figures: no case finished");
        } else {
            for f in crate::plot::sweep_figures(p, &merged, &name)? {
                crate::say!("  figure: {}", f.display());
            }
        }
    }
    if !complete {
        crate::say!(
            "  note (--allow-incomplete): {} stopped before its end: the table lacks its unfinished cases",
            incomplete.join(", ")
        );
    }
    Ok(())
}
