//! `skinbot sweep` and `skinbot sweep-merge` (docs/sweep.md): the arguments, the shard from
//! the command line or the scheduler's environment, the progress on the terminal and the
//! totals' table; skinbot-sweep runs and merges.

use std::io::IsTerminal;
use std::num::NonZeroUsize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::Context;
use serde_json::Value as Json;
use skinbot_files::Plan;
use skinbot_scenario::sweep::Sweep;
use skinbot_sweep::{Finished, Shard, MAX_JOBS};

use crate::CliError;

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

/// The shard from `--shard`, or the scheduler's environment, or none.
fn resolve_shard(
    a: &Args,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<Option<Shard>, CliError> {
    if let Some(s) = &a.shard {
        return Ok(Some(Shard::parse(s, "--shard")?));
    }
    Ok(Shard::from_environment(a.shards, env)?)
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
                    // a mission's cases take seconds each: their time, not a rate of 0
                    let pace = if rate >= 1.0 {
                        format!("{rate:.0} cases/s")
                    } else {
                        format!("{:.1} s/case", 1.0 / rate.max(1e-9))
                    };
                    crate::console::error_line(&format!(
                        "sweep: {n}/{} cases, {pace}, ETA {:.0} s",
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

/// Prints `totals` as a table.
fn print_totals(totals: &Json) {
    crate::say!(
        "  {:<10} {:>6} {:>10} {:>10} {:>9} {:>7}   {:>28}   {:>22}   {:>20}",
        "controller",
        "cases",
        "completed",
        "within ±b",
        "attached",
        "pass",
        "|e1| max (mm) p50/p95/max",
        "τ TV (N·m) p50/p95",
        "margin min p5/p50"
    );
    let Some(map) = totals.as_object() else {
        return;
    };
    for (c, t) in map {
        let f = |a: &str, b: &str| t[a][b].as_f64().unwrap_or(f64::NAN);
        let pc = |a: &str| format!("{:.1}%", 100.0 * t[a].as_f64().unwrap_or(0.0));
        crate::say!(
            "  {:<10} {:>6} {:>10} {:>10} {:>9} {:>7}   {:>28}   {:>22}   {:>20}",
            c,
            t["cases"],
            pc("completed"),
            pc("within_barrier"),
            pc("attached"),
            pc("pass"),
            format!(
                "{:.3} / {:.3} / {:.3}",
                f("error_max_abs_m", "p50") * 1e3,
                f("error_max_abs_m", "p95") * 1e3,
                f("error_max_abs_m", "max") * 1e3
            ),
            format!(
                "{:.0} / {:.0}",
                f("torque_tv_nm", "p50"),
                f("torque_tv_nm", "p95")
            ),
            format!(
                "{:.3} / {:.3}",
                f("adhesion_margin_min", "p5"),
                f("adhesion_margin_min", "p50")
            ),
        );
        let invalid = t["invalid"].as_u64().unwrap_or(0);
        if invalid > 0 {
            crate::say!(
                "  {c}: {invalid} cases were not valid scenarios (their fault column says why)"
            );
        }
    }
}

/// Most cases a walk sweep's table lists on the terminal, one line each.
const MAX_LISTED: usize = 60;

/// A mission sweep's totals per controller, and each case (up to [`MAX_LISTED`]): its
/// parameters, whether it completed, its coverage, reachable coverage and smallest margins.
fn print_walks(t: &skinbot_sweep::Table, totals: &serde_json::Value) {
    use skinbot_sweep::Column;
    if let Some(map) = totals.as_object() {
        for (c, v) in map {
            let f = |a: &str, b: &str| v[a][b].as_f64().unwrap_or(f64::NAN);
            let pc = |a: &str| 100.0 * v[a].as_f64().unwrap_or(0.0);
            crate::say!(
                "  {c}: {} cases, completed {:.1}%, attached {:.1}%; coverage min {:.4}, reachable coverage min {:.4}, adhesion margin min {:.3}",
                v["cases"],
                pc("completed"),
                pc("attached"),
                f("coverage", "min"),
                f("reachable_coverage", "min"),
                f("adhesion_margin_min", "min")
            );
        }
    }
    let names = &t.names;
    let start = names
        .iter()
        .position(|n| n == "controller")
        .map_or(0, |i| i + 1);
    let end = names.iter().position(|n| n == "coverage").unwrap_or(start);
    let params = names.get(start..end).unwrap_or_default();
    let cell = |name: &str, r: usize| match t.column(name) {
        Some(Column::F64(v)) => v.get(r).map_or(String::new(), |x| format!("{x}")),
        Some(Column::I64(v)) => v.get(r).map_or(String::new(), |x| x.to_string()),
        Some(Column::Bool(v)) => v.get(r).map_or(String::new(), |x| x.to_string()),
        Some(Column::Str(v)) => v.get(r).cloned().unwrap_or_default(),
        None => String::new(),
    };
    let num = |name: &str, r: usize| t.f64s(name).get(r).copied().unwrap_or(f64::NAN);
    let mut head = format!("  {:>5} {:<10}", "case", "controller");
    for p in params {
        head += &format!(" {p:>22}");
    }
    crate::say!(
        "{head} {:>9} {:>9} {:>10} {:>12} {:>11}",
        "completed",
        "coverage",
        "reachable",
        "margin min",
        "static min"
    );
    for r in 0..t.rows().min(MAX_LISTED) {
        let mut line = format!("  {:>5} {:<10}", cell("case", r), cell("controller", r));
        for p in params {
            line += &format!(" {:>22}", cell(p, r));
        }
        crate::say!(
            "{line} {:>9} {:>9.4} {:>10.4} {:>12.3} {:>11.3}",
            cell("completed", r),
            num("coverage", r),
            num("reachable_coverage", r),
            num("adhesion_margin_min", r),
            num("static_margin_min", r)
        );
    }
    if t.rows() > MAX_LISTED {
        crate::say!("  ... {} more rows in the table", t.rows() - MAX_LISTED);
    }
}

/// Where a sweep's outputs go: the table, the CSV and the JSON of its totals.
struct Outputs {
    dir: PathBuf,
    parquet: PathBuf,
    csv: PathBuf,
    json: PathBuf,
}

/// Every output of the sweep checked against its inputs and each other before anything runs.
fn plan_outputs(a: &Args, sweep: &Sweep, shard: Option<Shard>) -> Result<Outputs, CliError> {
    let dir = a.output.clone().unwrap_or_else(|| {
        let stem = a
            .sweep
            .file_stem()
            .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("sweep-{stem}"))
    });
    let (parquet, csv, json) = skinbot_sweep::output_names(&dir, shard);
    let mut plan = Plan::reading(&[&a.sweep, &sweep.scenario_path]);
    plan.directory("-o", &dir)?;
    plan.output("-o", &parquet)?;
    if a.csv {
        plan.output("--csv", &csv)?;
    }
    plan.output("-o", &json)?;
    if let Some(p) = &a.plot {
        if skinbot_sweep::walk_sweep(sweep) {
            return Err(CliError::Input(format!(
                "--plot {}: the figures are a run sweep's (tracking error, torque); {} sweeps a mission, whose table (coverage, margins) is in results.parquet and --csv",
                p.display(),
                sweep.file
            )));
        }
        skinbot_plot::plan_figures(&mut plan, "--plot", p, &skinbot_plot::SWEEP_FIGURES)?;
    }
    Ok(Outputs {
        dir,
        parquet,
        csv,
        json,
    })
}

/// The threads to run on: `--jobs`, or one a core.
fn jobs(a: &Args) -> Result<usize, CliError> {
    let cores = std::thread::available_parallelism().map_or(1, NonZeroUsize::get);
    let jobs = a.jobs.map_or(cores, NonZeroUsize::get);
    if jobs > MAX_JOBS {
        return Err(CliError::Input(format!(
            "--jobs {jobs}: at most {MAX_JOBS} (this machine has {cores} cores)"
        )));
    }
    Ok(jobs)
}

/// Runs `skinbot sweep`.
pub fn main(a: Args) -> Result<(), CliError> {
    let sweep = Sweep::load(&a.sweep).map_err(|e| CliError::Input(e.to_string()))?;
    // one shard of one is the whole sweep
    let shard = resolve_shard(&a, &|k| std::env::var(k).ok())?.filter(|s| s.count > 1);
    skinbot_sweep::check_names(&sweep)?;
    let out = plan_outputs(&a, &sweep, shard)?;
    let jobs = jobs(&a)?;
    let dir = &out.dir;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    skinbot_files::signals::stop_gracefully();
    let n = sweep.cases();
    let (first, step) = shard.map_or((0, 1), |s| (s.index, s.count));
    let progress = Progress::new((first..n).step_by(step as usize).count() as u64);
    let done = skinbot_sweep::run(
        &sweep,
        shard,
        jobs,
        &|_, _| progress.tick(),
        &skinbot_files::signals::stop_requested,
    )?;
    progress.finish();
    let csv = a.csv.then_some(out.csv.as_path());
    skinbot_sweep::write_outputs(
        &done.table,
        &done.meta,
        (&out.parquet, csv, &out.json),
        &done.doc,
    )?;
    report(&a, &sweep, shard, jobs, &done, &out)?;
    if done.finished < done.cases {
        return Err(CliError::Interrupted(format!(
            "stopped by a signal after {} of {} cases; the finished ones are written",
            done.finished, done.cases
        )));
    }
    Ok(())
}

/// What a finished sweep says: its cases, its totals, its files and its figures.
fn report(
    a: &Args,
    sweep: &Sweep,
    shard: Option<Shard>,
    jobs: usize,
    done: &Finished,
    out: &Outputs,
) -> Result<(), CliError> {
    let t = &done.table;
    crate::say!(
        "sweep {}: {} of {} cases{} × {} controller(s) in {:.1} s on {jobs} thread(s) (scenario {}, seed {})",
        sweep.file,
        done.finished,
        done.cases,
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{} of {})",
            s.index,
            s.count,
            sweep.cases()
        )),
        sweep.controllers.len(),
        done.seconds,
        sweep.scenario_path.display(),
        sweep.seed
    );
    if skinbot_sweep::walk_sweep(sweep) {
        print_walks(t, &done.doc["totals"]);
    } else {
        print_totals(&done.doc["totals"]);
    }
    crate::say!(
        "  results: {} ({} rows), {}",
        out.parquet.display(),
        t.rows(),
        out.json.display()
    );
    if a.csv {
        crate::say!("  csv: {}", out.csv.display());
    }
    if let Some(p) = &a.plot {
        if t.rows() == 0 {
            crate::say!("  no figures: no case finished");
        } else {
            for f in skinbot_plot::sweep_figures(p, t, &sweep.file)? {
                crate::say!("  figure: {}", f.display());
            }
        }
    }
    Ok(())
}

/// Runs `skinbot sweep-merge`: every part of one sweep, merged in case order, with the
/// totals recomputed.
pub fn merge(a: MergeArgs) -> Result<(), CliError> {
    let parts = skinbot_sweep::parts(&a.dir)?;
    let (parquet, csv, json_path) = skinbot_sweep::output_names(&a.dir, None);
    let mut plan = Plan::reading(&[]);
    plan.output("sweep-merge", &parquet)?;
    plan.output("sweep-merge", &json_path)?;
    if a.csv {
        plan.output("--csv", &csv)?;
    }
    let m = skinbot_sweep::merge(&a.dir, &parts, a.allow_incomplete)?;
    skinbot_sweep::write_outputs(
        &m.table,
        &m.meta,
        (&parquet, a.csv.then_some(csv.as_path()), &json_path),
        &m.doc,
    )?;
    crate::say!(
        "sweep-merge: {} parts, {} rows",
        parts.len(),
        m.table.rows()
    );
    if m.table.column("reachable_coverage").is_some() {
        print_walks(&m.table, &m.doc["totals"]);
    } else {
        print_totals(&m.doc["totals"]);
    }
    crate::say!("  results: {}, {}", parquet.display(), json_path.display());
    if let Some(p) = &a.plot {
        let name = m.doc["sweep"].as_str().unwrap_or("").to_string();
        if m.table.rows() == 0 {
            crate::say!("  no figures: no case finished");
        } else {
            for f in skinbot_plot::sweep_figures(p, &m.table, &name)? {
                crate::say!("  figure: {}", f.display());
            }
        }
    }
    if !m.complete {
        crate::say!(
            "  note (--allow-incomplete): {} stopped before its end: the table lacks its unfinished cases",
            m.incomplete.join(", ")
        );
    }
    Ok(())
}
