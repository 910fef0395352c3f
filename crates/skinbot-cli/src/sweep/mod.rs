//! `skinbot sweep` and `skinbot sweep-merge`: parameter sweeps and Monte Carlo runs of a
//! scenario (docs/sweep.md). Each case is a function of (sweep file, seed, index) alone, run
//! in parallel over the cores (rayon) or over a cluster's array jobs (`--shard`, Slurm's or
//! Kubernetes' index); its rows go into a Parquet table (and optionally CSV) with a
//! `sweep.json` of the totals beside it.

use std::io::IsTerminal;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use serde_json::json;
use sha2::Digest;
use skinbot_scenario::sweep::Sweep;

use crate::CliError;
use skinbot_files::Plan;
use skinbot_scenario::Summary;

mod merge;
mod rows;
pub mod table;
pub use merge::merge;
use rows::Row;
use table::Table;

/// Arguments of `skinbot sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep file (TOML; see docs/sweep.md).
    sweep: PathBuf,
    /// Directory for the results [default: sweep-<sweep file name>].
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    output: Option<PathBuf>,
    /// Runs in parallel [default: one per core].
    #[arg(long, value_name = "N")]
    jobs: Option<NonZeroUsize>,
    /// Also write the rows as CSV.
    #[arg(long)]
    csv: bool,
    /// Run shard I of N only: cases I, I+N, I+2N, ... (I from 0), into its own part file
    /// [default: from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, or from Kubernetes'
    /// JOB_COMPLETION_INDEX with --shards].
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// The number of shards, with Kubernetes' JOB_COMPLETION_INDEX (an Indexed Job).
    #[arg(long, value_name = "N", conflicts_with = "shard")]
    shards: Option<u64>,
    /// Also draw the distributions (histograms, a scatter of two parameters) into DIR.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
}

/// Arguments of `skinbot sweep-merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The directory of the part files (`part-00000-of-00004.parquet`, ...).
    dir: PathBuf,
    /// Also write the merged rows as CSV.
    #[arg(long)]
    csv: bool,
    /// Also draw the distributions into DIR.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Merge even when a part was stopped by a signal before its end (its unfinished cases
    /// are then missing from the table).
    #[arg(long)]
    allow_incomplete: bool,
}

/// Most shards a sweep may be split into.
pub const MAX_SHARDS: u64 = 100_000;

/// Most parallel runs (`--jobs`).
const MAX_JOBS: usize = 1024;

/// Which cases this process runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// From 0.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

fn shard_of(text: &str, what: &str) -> Result<Shard, CliError> {
    let bad = || {
        CliError::Input(format!(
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
        return Err(CliError::Input(format!(
            "{what} {text:?}: at most {MAX_SHARDS} shards"
        )));
    }
    Ok(Shard { index, count })
}

/// The shard from `--shard`, or the scheduler's environment, or none.
fn resolve_shard(
    a: &Args,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<Shard>, CliError> {
    if let Some(s) = &a.shard {
        return shard_of(s, "--shard").map(Some);
    }
    if let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT")) {
        if let Some(n) = a.shards {
            return Err(CliError::Input(format!(
                "--shards {n}: Slurm's SLURM_ARRAY_TASK_ID is set, which gives the shard; --shards is for Kubernetes' JOB_COMPLETION_INDEX"
            )));
        }
        let num = |name: &str, v: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|_| CliError::Input(format!("{name}={v:?}: must be a whole number")))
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
                CliError::Input(format!(
                    "SLURM_ARRAY_TASK_ID={id} is not MIN + k × STEP with k < COUNT ({min} + k × {step}, k < {count}): skinbot takes a range array (--array=A-B or A-B:S), not a list; or use --shard I/N"
                ))
            })?;
        return shard_of(
            &format!("{index}/{count}"),
            "the Slurm array task ((ID - MIN) / STEP of COUNT)",
        )
        .map(Some);
    }
    match (env("JOB_COMPLETION_INDEX"), a.shards) {
        (Some(i), Some(n)) => shard_of(&format!("{}/{n}", i.trim()), "JOB_COMPLETION_INDEX/--shards").map(Some),
        (Some(i), None) => Err(CliError::Input(format!(
            "JOB_COMPLETION_INDEX={i} is set (a Kubernetes Indexed Job): give --shards N, the Job's completions"
        ))),
        (None, Some(n)) => Err(CliError::Input(format!(
            "--shards {n}: needs JOB_COMPLETION_INDEX (a Kubernetes Indexed Job); elsewhere use --shard I/N"
        ))),
        (None, None) => Ok(None),
    }
}

/// The file names of a run's outputs in `dir`: the table, the CSV and the JSON.
pub(super) fn names(dir: &Path, shard: Option<Shard>) -> (PathBuf, PathBuf, PathBuf) {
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

/// Counts finished cases and shows them: a bar on a terminal, a line every 10% otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    done: AtomicU64,
    total: u64,
    start: Instant,
}

impl Progress {
    fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} cases · {per_sec} · ETA {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Progress {
            bar,
            done: AtomicU64::new(0),
            total,
            start: Instant::now(),
        }
    }

    fn tick(&self) {
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(b) => b.inc(1),
            None => {
                let step = (self.total / 10).max(1);
                if (self.total >= 10 && n.is_multiple_of(step)) || n == self.total {
                    let s = self.start.elapsed().as_secs_f64().max(1e-9);
                    let rate = n as f64 / s;
                    crate::console::error_line(&format!(
                        "sweep: {n}/{} cases, {rate:.0} cases/s, ETA {:.0} s",
                        self.total,
                        (self.total - n) as f64 / rate.max(1e-9)
                    ));
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Runs case `index` with every controller of the sweep; `None` when a signal stopped it.
fn run_case(sweep: &Sweep, index: u64) -> Option<Vec<Row>> {
    let case = sweep.case(index);
    let scenario = sweep.scenario(&case);
    let mut out = Vec::with_capacity(sweep.controllers.len());
    for &kind in &sweep.controllers {
        let outcome = match &scenario {
            Ok(s) => {
                let r = s
                    .to_simulation(kind)
                    .run_while(|_| !skinbot_files::signals::stop_requested());
                if r.interrupted {
                    return None;
                }
                Ok(Summary::new(s, &r))
            }
            Err(e) => Err(e.to_string()),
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

/// Writes `t` as Parquet (and CSV) and `doc` as JSON, each atomically.
pub(super) fn write_outputs(
    t: &Table,
    meta: &[(&str, String)],
    (parquet, csv, json_path): (&Path, Option<&Path>, &Path),
    doc: &serde_json::Value,
) -> Result<(), CliError> {
    skinbot_files::write_file(parquet, &t.to_parquet(meta)?)?;
    if let Some(c) = csv {
        skinbot_files::write_file(c, t.to_csv().as_bytes())?;
    }
    let text = serde_json::to_string_pretty(doc).context("cannot encode sweep.json")?;
    skinbot_files::write_file(json_path, text.as_bytes())?;
    Ok(())
}

/// Runs `skinbot sweep`.
pub fn main(a: Args) -> Result<(), CliError> {
    let sweep = Sweep::load(&a.sweep).map_err(|e| CliError::Input(e.to_string()))?;
    // one shard of one is the whole sweep
    let shard = resolve_shard(&a, &|k| std::env::var(k).ok())?.filter(|s| s.count > 1);
    let reserved = rows::reserved();
    for (i, p) in sweep.parameters.iter().enumerate() {
        if reserved.contains(&p.name.as_str()) {
            return Err(CliError::Input(format!(
                "{}: parameter[{i}].name: {:?} is a column of the results already (give the parameter its own name = \"...\")",
                sweep.file, p.name
            )));
        }
    }
    let dir = a.output.clone().unwrap_or_else(|| {
        let stem = a
            .sweep
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("sweep-{stem}"))
    });
    let (parquet, csv, json_path) = names(&dir, shard);
    let mut plan = Plan::reading(&[&a.sweep, &sweep.scenario_path]);
    plan.directory("-o", &dir)?;
    plan.output("-o", &parquet)?;
    if a.csv {
        plan.output("--csv", &csv)?;
    }
    plan.output("-o", &json_path)?;
    if let Some(p) = &a.plot {
        crate::plot::plan_figures(&mut plan, "--plot", p, &crate::plot::SWEEP_FIGURES)?;
    }
    let n = sweep.cases();
    let (first, step) = shard.map_or((0, 1), |s| (s.index, s.count));
    let cases: Vec<u64> = (first..n).step_by(step as usize).collect();
    let jobs = a
        .jobs
        .map(NonZeroUsize::get)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, NonZeroUsize::get));
    if jobs > MAX_JOBS {
        return Err(CliError::Input(format!(
            "--jobs {jobs}: at most {MAX_JOBS} (this machine has {} cores)",
            std::thread::available_parallelism().map_or(1, NonZeroUsize::get)
        )));
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    skinbot_files::signals::stop_gracefully();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("cannot start the worker threads")?;
    let progress = Progress::new(cases.len() as u64);
    let start = Instant::now();
    let done: Vec<Option<Vec<Row>>> = pool.install(|| {
        cases
            .par_iter()
            .map(|&i| {
                if skinbot_files::signals::stop_requested() {
                    return None;
                }
                let r = run_case(&sweep, i);
                if r.is_some() {
                    progress.tick();
                }
                r
            })
            .collect()
    });
    progress.finish();
    let seconds = start.elapsed().as_secs_f64();
    let finished = done.iter().filter(|r| r.is_some()).count();
    let rows: Vec<Row> = done.into_iter().flatten().flatten().collect();
    let t = rows::table(&sweep, &rows);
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
    let meta = [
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
    write_outputs(
        &t,
        &meta,
        (&parquet, a.csv.then_some(csv.as_path()), &json_path),
        &doc,
    )?;
    crate::say!(
        "sweep {}: {} of {} cases{} × {} controller(s) in {seconds:.1} s on {jobs} thread(s) (scenario {}, seed {})",
        sweep.file,
        finished,
        cases.len(),
        shard.map_or(String::new(), |s| format!(" (shard {}/{} of {n})", s.index, s.count)),
        sweep.controllers.len(),
        sweep.scenario_path.display(),
        sweep.seed
    );
    rows::print_totals(&doc["totals"]);
    crate::say!(
        "  results: {} ({} rows), {}",
        parquet.display(),
        t.rows(),
        json_path.display()
    );
    if a.csv {
        crate::say!("  csv: {}", csv.display());
    }
    if let Some(p) = &a.plot {
        if t.rows() == 0 {
            crate::say!("  no figures: no case finished");
        } else {
            for f in crate::plot::sweep_figures(p, &t, &sweep.file)? {
                crate::say!("  figure: {}", f.display());
            }
        }
    }
    if finished < cases.len() {
        return Err(CliError::Interrupted(format!(
            "stopped by a signal after {finished} of {} cases; the finished ones are written",
            cases.len()
        )));
    }
    Ok(())
}
