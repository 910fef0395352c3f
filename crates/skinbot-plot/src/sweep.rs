//! The figures of a sweep: the distributions of the largest tracking error and of the torque
//! total variation per controller (histograms), and a scatter of two swept parameters with
//! every run coloured by pass (completed, within ±b, attached) or fail.

use crate::error::Context;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axes::{decimals, legend_room, padded, tick, LegendSize};
use crate::draw::frame;
use crate::font::{err, register_font, FONT};
use crate::style::{
    controller_colour, legend, printable, title_font, write_svg_png, C_BOUND, C_PASS,
};
use skinbot_table::{Column, Table};

/// The figures of `skinbot sweep --plot` (each as `.svg` and `.png`).
pub const SWEEP_FIGURES: [&str; 3] = [
    "fig_sweep_error_hist",
    "fig_sweep_torque_tv_hist",
    "fig_sweep_scatter",
];

const BINS: usize = 30;
/// The plotting area of a sweep's figure, px: the canvas less the caption, the margins and
/// the label areas.
const PLOT_PX: (u32, u32) = (900, 790);

/// Each controller's rows of `t`.
fn by_controller(t: &Table) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    if let Some(Column::Str(who)) = t.column("controller") {
        for (r, c) in who.iter().enumerate() {
            match out.iter_mut().find(|(n, _)| n == c) {
                Some((_, rows)) => rows.push(r),
                None => out.push((c.clone(), vec![r])),
            }
        }
    }
    out
}

fn histogram<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    groups: &[(String, Vec<f64>)],
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let all: Vec<f64> = groups.iter().flat_map(|(_, v)| v.iter().copied()).collect();
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    let xr =
        padded(lo, hi, 0.02).ok_or_else(|| crate::error::error!("{title}: no finite values"))?;
    let width = (xr.end - xr.start) / BINS as f64;
    let counts: Vec<Vec<usize>> = groups
        .iter()
        .map(|(_, v)| {
            let mut c = vec![0usize; BINS];
            for x in v {
                let b = (((x - xr.start) / width) as usize).min(BINS - 1);
                c[b] += 1;
            }
            c
        })
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
    let xd = decimals(&xr, 10);
    let tops: Vec<(f64, f64)> = counts
        .iter()
        .flat_map(|c| {
            c.iter()
                .enumerate()
                .filter(|(_, n)| **n > 0)
                .flat_map(|(b, n)| {
                    // a bar fills its bin from 0 to its count
                    let x = xr.start + (b as f64 + 0.5) * width;
                    [(x, 0.0), (x, *n as f64 / 2.0), (x, *n as f64)]
                })
        })
        .collect();
    let labels: Vec<String> = groups
        .iter()
        .map(|(name, v)| runs_label(name, v.len()))
        .collect();
    let size = LegendSize::of(labels.iter().map(String::as_str), PLOT_PX);
    let (corner, yr) = legend_room(&tops, &xr, &(0.0..top * 1.1), size);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, title_font(title)))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc("runs (count)")
        .x_label_formatter(&|v| tick(*v, xd))
        // counts are whole: a tick between two is left unlabelled
        .y_label_formatter(&|v| {
            if (v - v.round()).abs() < 1e-9 {
                tick(v.round(), 0)
            } else {
                String::new()
            }
        })
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(err)?;
    frame(&chart)?;
    for ((name, v), c) in groups.iter().zip(&counts) {
        let colour = controller_colour(name);
        chart
            .draw_series(c.iter().enumerate().map(|(b, n)| {
                let x0 = xr.start + b as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width, *n as f64)],
                    colour.mix(0.45).filled(),
                )
            }))
            .map_err(err)?
            .label(runs_label(name, v.len()))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.mix(0.6).filled())
            });
    }
    legend(&mut chart, corner)?;
    root.present().map_err(err)?;
    Ok(())
}

/// (x label, y label, points, pass) of the scatter.
type Scatter = (String, String, Vec<(f64, f64, bool, usize)>);

fn scatter<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    (xl, yl, pts): &Scatter,
    controllers: &[String],
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let fold = |f: fn(&(f64, f64, bool, usize)) -> f64| {
        pts.iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    };
    let (x0, x1) = fold(|p| p.0);
    let (y0, y1) = fold(|p| p.1);
    let xr =
        padded(x0, x1, 0.05).ok_or_else(|| crate::error::error!("{title}: no finite points"))?;
    let yr =
        padded(y0, y1, 0.05).ok_or_else(|| crate::error::error!("{title}: no finite points"))?;
    let xd = decimals(&xr, 10);
    let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
    // "NAME: pass (N)" and "NAME: fail (N)" for each controller
    let size = LegendSize {
        entries: 2 * controllers.len(),
        chars: controllers
            .iter()
            .map(|c| c.chars().count())
            .max()
            .unwrap_or(0)
            + 16,
        plot_px: PLOT_PX,
    };
    let (corner, yr) = legend_room(&xy, &xr, &yr, size);
    let yd = decimals(&yr, 10);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, title_font(title)))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(xl.as_str())
        .y_desc(yl.as_str())
        .x_label_formatter(&|v| tick(*v, xd))
        .y_label_formatter(&|v| tick(*v, yd))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(err)?;
    frame(&chart)?;
    for (ci, name) in controllers.iter().enumerate() {
        for (pass, colour, what) in [(true, C_PASS, "pass"), (false, C_BOUND, "fail")] {
            let mine: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.3 == ci && p.2 == pass)
                .map(|p| (p.0, p.1))
                .collect();
            let label = format!("{name}: {what} ({})", mine.len());
            let series = if ci == 0 {
                chart
                    .draw_series(mine.iter().map(|p| Circle::new(*p, 4, colour.filled())))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(
                        mine.iter()
                            .map(|p| TriangleMarker::new(*p, 5, colour.filled())),
                    )
                    .map_err(err)?
            };
            let round = ci == 0;
            series
                .label(label)
                .legend(move |(x, y)| -> DynElement<'static, _, _> {
                    if round {
                        Circle::new((x + 7, y), 4, colour.filled()).into_dyn()
                    } else {
                        TriangleMarker::new((x + 7, y), 5, colour.filled()).into_dyn()
                    }
                });
        }
    }
    legend(&mut chart, corner)?;
    root.present().map_err(err)?;
    Ok(())
}

/// "NAME (N runs)", or "(1 run)".
fn runs_label(name: &str, n: usize) -> String {
    let name = printable(name);
    if n == 1 {
        format!("{name} (1 run)")
    } else {
        format!("{name} ({n} runs)")
    }
}

/// A parameter column's axis label: its name and its unit (the scenario's, docs/scenario.md),
/// or "factor" for a scaled parameter.
fn with_unit(name: &str) -> String {
    if name.ends_with(')') {
        return name.to_string();
    }
    if name.ends_with("_scale") {
        return format!("{name} (factor)");
    }
    // the last field of the key path, without a component's index ("k1[1]", "terms.0")
    let field = name
        .split('.')
        .rfind(|s| s.parse::<usize>().is_err())
        .unwrap_or(name);
    let field = field.split('[').next().unwrap_or(field);
    let unit = match (name.split('.').next().unwrap_or(""), field) {
        (_, f) if f.ends_with("_deg") => "°",
        (_, f) if f.ends_with("_s") => "s",
        (_, f) if f.ends_with("_hz") => "Hz",
        ("reference", "offset" | "amplitude") => "m",
        ("disturbance", "amplitude") => "N",
        ("disturbance", "omega") => "rad/s",
        ("friction", "coulomb") => "N",
        ("friction", "viscous") => "N·s/m",
        ("robot", "m1" | "m2") => "kg",
        ("robot", "r1" | "length" | "L") => "m",
        ("robot", "g") => "m/s²",
        ("controller", "k1" | "k2") => "1/s",
        ("controller", "b") => "m",
        ("controller", "gamma") if name.starts_with("controller.blf") => "dimensionless",
        ("controller", "gamma") => "N",
        ("controller", "a") => "1/s",
        ("controller", "l") => "N·s/m",
        (_, "radius") => "m",
        (_, "case") => "index",
        _ => "as in the scenario",
    };
    format!("{name} ({unit})")
}

/// The parameter columns of a sweep table: the numeric ones between `controller` and the
/// first metric.
fn parameters(t: &Table) -> Vec<String> {
    let start = t
        .names
        .iter()
        .position(|n| n == "controller")
        .map_or(0, |i| i + 1);
    let end = t
        .names
        .iter()
        .position(|n| n == "error_min_x")
        .unwrap_or(t.names.len());
    t.names
        .get(start..end)
        .unwrap_or_default()
        .iter()
        .filter(|n| matches!(t.column(n), Some(Column::F64(_))))
        // one column per parameter: a vector's first component stands for it (its others are
        // drawn with it, or are the same draw)
        .filter(|n| !n.contains('[') || n.ends_with("[0]"))
        .cloned()
        .collect()
}

/// Draws the sweep figures of `t` into `dir`.
pub fn sweep_figures(dir: &Path, t: &Table, sweep: &str) -> crate::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    // the sweep by its name (the file's stem), not the path it was given by
    let sweep = printable(
        &Path::new(sweep)
            .file_stem()
            .map_or_else(|| sweep.to_string(), |s| s.to_string_lossy().into_owned()),
    );
    let groups = by_controller(t);
    let values = |name: &str, scale: f64| -> Vec<(String, Vec<f64>)> {
        let col = t.f64s(name);
        groups
            .iter()
            .map(|(c, rows)| {
                let v = rows
                    .iter()
                    .filter_map(|r| col.get(*r))
                    .filter(|x| x.is_finite())
                    .map(|x| x * scale)
                    .collect();
                (c.clone(), v)
            })
            .collect()
    };
    let mut files = Vec::new();
    let e = values("error_max_abs", 1e3);
    let title = format!("Largest tracking error |e1| of each run, sweep {sweep}");
    files.extend(write_svg_png(dir, "fig_sweep_error_hist", |a| {
        histogram(a, &title, "max |e1| over the run and the axes (mm)", &e)
    })?);
    let tv = values("torque_tv", 1.0);
    let title = format!("Torque total variation Σ|Δτ| of each run, sweep {sweep}");
    files.extend(write_svg_png(dir, "fig_sweep_torque_tv_hist", |a| {
        histogram(a, &title, "Σ|Δτ| over the three joints (N·m)", &tv)
    })?);
    let params = parameters(t);
    let (xn, yn, ys) = match params.as_slice() {
        [a, b, ..] => (a.clone(), b.clone(), 1.0),
        [a] => (a.clone(), "error_max_abs".to_string(), 1e3),
        [] => ("case".to_string(), "error_max_abs".to_string(), 1e3),
    };
    let flag = |n: &str| match t.column(n) {
        Some(Column::Bool(v)) => v.clone(),
        _ => Vec::new(),
    };
    let (done, within, attached) = (flag("completed"), flag("within_barrier"), flag("attached"));
    let xcol: Vec<f64> = match t.column(&xn) {
        Some(Column::F64(v)) => v.clone(),
        Some(Column::I64(v)) => v.iter().map(|x| *x as f64).collect(),
        _ => Vec::new(),
    };
    let ycol = t.f64s(&yn);
    let mut pts = Vec::new();
    for (ci, (_, rows)) in groups.iter().enumerate() {
        for r in rows {
            let ok = [&done, &within, &attached]
                .iter()
                .all(|f| f.get(*r) == Some(&true));
            if let (Some(x), Some(y)) = (xcol.get(*r), ycol.get(*r)) {
                pts.push((*x, *y * ys, ok, ci));
            }
        }
    }
    let ylabel = if ys == 1.0 {
        yn.clone()
    } else {
        "max |e1| (mm)".to_string()
    };
    let names: Vec<String> = groups.iter().map(|(c, _)| c.clone()).collect();
    let title = format!("Pass (completed, within ±b, attached) or fail, sweep {sweep}");
    let sc: Scatter = (with_unit(&xn), with_unit(&ylabel), pts);
    files.extend(write_svg_png(dir, "fig_sweep_scatter", |a| {
        scatter(a, &title, &sc, &names)
    })?);
    Ok(files)
}
