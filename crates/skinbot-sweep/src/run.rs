//! Running a sweep: which cases this process runs ([`Shard`]), every case with every
//! controller in parallel ([`run`]), and its outputs ([`write_outputs`]).

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde_json::json;
use sha2::Digest;
use skinbot_run::Summary;
use skinbot_scenario::sweep::Sweep;

use crate::rows::{self, Ran, Row};
use crate::Error;
use skinbot_table::Table;

/// Most shards a sweep may be split into.
pub const MAX_SHARDS: u64 = 100_000;

/// Most parallel runs.
pub const MAX_JOBS: usize = 1024;

/// Which cases this process runs: `index`, `index + count`, `index + 2 count`, ...
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// From 0.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

impl Shard {
    /// Reads `I/N` (0 ≤ I < N ≤ [`MAX_SHARDS`]); `what` names the text in errors.
    pub fn parse(text: &str, what: &str) -> Result<Shard, Error> {
        let bad = || {
            Error::Input(format!(
                "{what} {text:?}: must be I/N with 0 <= I < N, e.g. 3/16"
            ))
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        if count > MAX_SHARDS {
            return Err(Error::Input(format!(
                "{what} {text:?}: at most {MAX_SHARDS} shards"
            )));
        }
        Ok(Shard { index, count })
    }

    /// The shard a cluster's scheduler gives through the environment (`env` reads a
    /// variable): Slurm's array task (`SLURM_ARRAY_TASK_ID` and `_COUNT`, with `_MIN` and
    /// `_STEP`), or Kubernetes' Indexed Job (`JOB_COMPLETION_INDEX`, with `shards`, the
    /// Job's completions); `None` outside both.
    pub fn from_environment(
        shards: Option<u64>,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Option<Shard>, Error> {
        if let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
        {
            if let Some(n) = shards {
                return Err(Error::Input(format!(
                    "--shards {n}: Slurm's SLURM_ARRAY_TASK_ID is set, which gives the shard; --shards is for Kubernetes' JOB_COMPLETION_INDEX"
                )));
            }
            let num = |name: &str, v: &str| {
                v.trim()
                    .parse::<u64>()
                    .map_err(|_| Error::Input(format!("{name}={v:?}: must be a whole number")))
            };
            let (id, count) = (
                num("SLURM_ARRAY_TASK_ID", &id)?,
                num("SLURM_ARRAY_TASK_COUNT", &count)?,
            );
            let min = match env("SLURM_ARRAY_TASK_MIN") {
                Some(m) => num("SLURM_ARRAY_TASK_MIN", &m)?,
                None => 0,
            };
            let step = match env("SLURM_ARRAY_TASK_STEP") {
                Some(m) => num("SLURM_ARRAY_TASK_STEP", &m)?.max(1),
                None => 1,
            };
            let index = id
                .checked_sub(min)
                .filter(|d| d % step == 0)
                .map(|d| d / step)
                .filter(|i| *i < count)
                .ok_or_else(|| {
                    Error::Input(format!(
                        "SLURM_ARRAY_TASK_ID={id} is not MIN + k × STEP with k < COUNT ({min} + k × {step}, k < {count}): skinbot takes a range array (--array=A-B or A-B:S), not a list; or use --shard I/N"
                    ))
                })?;
            return Shard::parse(
                &format!("{index}/{count}"),
                "the Slurm array task ((ID - MIN) / STEP of COUNT)",
            )
            .map(Some);
        }
        match (env("JOB_COMPLETION_INDEX"), shards) {
            (Some(i), Some(n)) => {
                Shard::parse(&format!("{}/{n}", i.trim()), "JOB_COMPLETION_INDEX/--shards").map(Some)
            }
            (Some(i), None) => Err(Error::Input(format!(
                "JOB_COMPLETION_INDEX={i} is set (a Kubernetes Indexed Job): give --shards N, the Job's completions"
            ))),
            (None, Some(n)) => Err(Error::Input(format!(
                "--shards {n}: needs JOB_COMPLETION_INDEX (a Kubernetes Indexed Job); elsewhere use --shard I/N"
            ))),
            (None, None) => Ok(None),
        }
    }
}

/// The file names of a run's outputs in `dir`: the table, the CSV and the JSON
/// (`results.parquet`, `results.csv`, `sweep.json`; a shard's `part-I-of-N.*`).
pub fn output_names(dir: &Path, shard: Option<Shard>) -> (PathBuf, PathBuf, PathBuf) {
    let stem = match shard {
        Some(s) => format!("part-{:05}-of-{:05}", s.index, s.count),
        None => "results".to_string(),
    };
    let json = match shard {
        Some(_) => format!("{stem}.json"),
        None => "sweep.json".to_string(),
    };
    (
        dir.join(format!("{stem}.parquet")),
        dir.join(format!("{stem}.csv")),
        dir.join(json),
    )
}

fn sha256(text: &str) -> String {
    let d = sha2::Sha256::digest(text.as_bytes());
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Stops a walk when the sweep is asked to stop.
struct Stop<'a>(&'a (dyn Fn() -> bool + Sync));

impl skinbot_run::MissionObserver for Stop<'_> {
    fn sample(&mut self, _: &skinbot_run::WalkSample<'_>) -> bool {
        !(self.0)()
    }
}

/// Runs case `index` with every controller of the sweep; `None` when `stop` stopped it.
fn run_case(sweep: &Sweep, index: u64, stop: &(dyn Fn() -> bool + Sync)) -> Option<Vec<Row>> {
    let case = sweep.case(index);
    // the case's scenario, its mission planned once for every controller
    let ready = sweep
        .scenario(&case)
        .map_err(|e| e.to_string())
        .and_then(|s| {
            let m = s.mission().map(skinbot_run::plan::mission).transpose();
            m.map(|m| (s, m)).map_err(|e| e.to_string())
        });
    let mut out = Vec::with_capacity(sweep.controllers.len());
    for &kind in &sweep.controllers {
        let outcome = match &ready {
            Ok((s, Some(m))) => {
                let w = skinbot_run::walk(s, m, kind, &mut Stop(stop));
                if w.summary.interrupted {
                    return None;
                }
                Ok(Ran::Walk(Box::new(w.summary)))
            }
            Ok((s, None)) => {
                let r = skinbot_run::drive::run(s.to_simulation(kind), |_| !stop());
                if r.interrupted {
                    return None;
                }
                Ok(Ran::Run(Box::new(Summary::new(s, &r))))
            }
            Err(e) => Err(e.clone()),
        };
        out.push(Row {
            case: index,
            controller: kind.name(),
            values: case.values.clone(),
            outcome,
        });
    }
    Some(out)
}

/// A sweep (or one shard of it) that ran.
pub struct Finished {
    /// Its rows.
    pub table: Table,
    /// Its `sweep.json`: the files and their hashes, the seed, the cases run, the totals.
    pub doc: serde_json::Value,
    /// The Parquet file's key-value metadata.
    pub meta: Vec<(&'static str, String)>,
    /// Cases finished (all but those a stop cut short).
    pub finished: usize,
    /// Cases this process was to run.
    pub cases: usize,
    /// Wall time, s.
    pub seconds: f64,
}

/// Runs the cases of `sweep` that `shard` selects (all without one) on `jobs` threads.
/// `progress(done, total)` is called after each finished case; when `stop()` turns true,
/// the runs under way end at their next control period and no case starts, and the table
/// holds the finished cases.
pub fn run(
    sweep: &Sweep,
    shard: Option<Shard>,
    jobs: usize,
    progress: &(dyn Fn(u64, u64) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Finished, Error> {
    let n = sweep.cases();
    let (first, step) = shard.map_or((0, 1), |s| (s.index, s.count));
    let cases: Vec<u64> = (first..n).step_by(step as usize).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Io(format!("cannot start the worker threads: {e}")))?;
    let total = cases.len() as u64;
    let done_count = std::sync::atomic::AtomicU64::new(0);
    let start = Instant::now();
    let done: Vec<Option<Vec<Row>>> = pool.install(|| {
        cases
            .par_iter()
            .map(|&i| {
                if stop() {
                    return None;
                }
                let r = run_case(sweep, i, stop);
                if r.is_some() {
                    let d = done_count.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress(d, total);
                }
                r
            })
            .collect()
    });
    let seconds = start.elapsed().as_secs_f64();
    let finished = done.iter().filter(|r| r.is_some()).count();
    let rows: Vec<Row> = done.into_iter().flatten().flatten().collect();
    let t = rows::table(sweep, &rows);
    let totals = rows::totals(&t);
    let scenario_hash = sha256(&sweep.scenario_text);
    let doc = json!({
        "sweep": sweep.file,
        "sweep_toml": sweep.source,
        "sweep_sha256": sha256(&sweep.source),
        "scenario": sweep.scenario_path.display().to_string(),
        "scenario_sha256": scenario_hash,
        "skinbot_version": env!("CARGO_PKG_VERSION"),
        "seed": sweep.seed,
        "cases": n,
        "cases_run": finished,
        "shard": shard.map(|s| json!({"index": s.index, "count": s.count})),
        "controllers": sweep.controllers.iter().map(|k| k.name()).collect::<Vec<_>>(),
        "rows": t.rows(),
        "complete": finished == cases.len(),
        "totals": totals,
    });
    let meta = vec![
        ("skinbot_version", env!("CARGO_PKG_VERSION").to_string()),
        ("sweep_sha256", sha256(&sweep.source)),
        ("scenario_sha256", scenario_hash),
        ("cases", n.to_string()),
        (
            "shard",
            shard.map_or(String::new(), |s| format!("{}/{}", s.index, s.count)),
        ),
        (
            "sweep_json",
            serde_json::to_string(&doc).unwrap_or_default(),
        ),
    ];
    Ok(Finished {
        table: t,
        doc,
        meta,
        finished,
        cases: cases.len(),
        seconds,
    })
}

/// Writes `t` as Parquet with `meta` (and as CSV when `csv` is given) and `doc` as JSON,
/// each through a temporary file renamed when complete.
pub fn write_outputs(
    t: &Table,
    meta: &[(&str, String)],
    (parquet, csv, json_path): (&Path, Option<&Path>, &Path),
    doc: &serde_json::Value,
) -> Result<(), Error> {
    skinbot_files::write_file(parquet, &t.to_parquet(meta)?)?;
    if let Some(c) = csv {
        skinbot_files::write_file(c, t.to_csv().as_bytes())?;
    }
    let text = serde_json::to_string_pretty(doc)
        .map_err(|e| Error::Io(format!("cannot encode sweep.json: {e}")))?;
    skinbot_files::write_file(json_path, text.as_bytes())?;
    Ok(())
}
