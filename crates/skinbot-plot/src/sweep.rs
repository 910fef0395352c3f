//! The figures of a sweep: the distributions of the largest tracking error and of the torque
//! total variation per controller (histograms), and a scatter of two swept parameters with
//! every run coloured by pass (completed, within ±b, attached) or fail.

use crate::error::Context;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axes::{decimals, legend_room, padded, tick, LegendSize};
use crate::draw::{frame, Chart2};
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

/// The [`BINS`] bins of a histogram over a range, each `width` wide from `start`.
struct Bins {
    start: f64,
    width: f64,
}

impl Bins {
    /// The bins over `xr`.
    fn over(xr: &std::ops::Range<f64>) -> Self {
        Bins {
            start: xr.start,
            width: (xr.end - xr.start) / BINS as f64,
        }
    }

    /// The number of values of `v` in each bin (the last one takes the range's end).
    fn counts(&self, v: &[f64]) -> Vec<usize> {
        let mut c = vec![0usize; BINS];
        for x in v {
            let b = (((x - self.start) / self.width) as usize).min(BINS - 1);
            c[b] += 1;
        }
        c
    }

    /// Bin `b`'s left edge.
    fn left(&self, b: usize) -> f64 {
        self.start + b as f64 * self.width
    }

    /// Points on the bars of `counts`, which the legend leaves free: a bar fills its bin
    /// from 0 to its count, so its centre at 0, half and all of its count.
    fn bar_points(&self, counts: &[Vec<usize>]) -> Vec<(f64, f64)> {
        counts
            .iter()
            .flat_map(|c| {
                c.iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .flat_map(|(b, n)| {
                        let x = self.start + (b as f64 + 0.5) * self.width;
                        [(x, 0.0), (x, *n as f64 / 2.0), (x, *n as f64)]
                    })
            })
            .collect()
    }
}

/// The smallest and largest of `values` (infinities when there are none).
fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// A sweep figure's axes: their names, and the width of the y axis's label area (px).
struct AxisNames<'l> {
    x_label: &'l str,
    y_label: &'l str,
    y_label_px: u32,
}

impl AxisNames<'_> {
    /// Builds the chart of `title` on `root` over `xr` and `yr`, draws its mesh with the
    /// tick labels `x_tick` and `y_tick`, and frames it.
    fn chart<'a, DB: DrawingBackend>(
        &self,
        root: &'a DrawingArea<DB, Shift>,
        title: &str,
        (xr, yr): (std::ops::Range<f64>, std::ops::Range<f64>),
        x_tick: &dyn Fn(&f64) -> String,
        y_tick: &dyn Fn(&f64) -> String,
    ) -> crate::Result<Chart2<'a, DB>>
    where
        DB::ErrorType: 'static,
    {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, title_font(title)))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(self.y_label_px)
            .build_cartesian_2d(xr, yr)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .x_label_formatter(x_tick)
            .y_label_formatter(y_tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .draw()
            .map_err(err)?;
        frame(&chart)?;
        Ok(chart)
    }
}

/// A histogram per group (a controller's values) over one x axis, each in its controller's
/// colour, with the number of runs in its legend.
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
    let (lo, hi) = min_max(groups.iter().flat_map(|(_, v)| v.iter().copied()));
    let xr =
        padded(lo, hi, 0.02).ok_or_else(|| crate::error::error!("{title}: no finite values"))?;
    let bins = Bins::over(&xr);
    let counts: Vec<Vec<usize>> = groups.iter().map(|(_, v)| bins.counts(v)).collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
    let xd = decimals(&xr, 10);
    let labels: Vec<String> = groups
        .iter()
        .map(|(name, v)| runs_label(name, v.len()))
        .collect();
    let size = LegendSize::of(labels.iter().map(String::as_str), PLOT_PX);
    let (corner, yr) = legend_room(&bins.bar_points(&counts), &xr, &(0.0..top * 1.1), size);
    let axes = AxisNames {
        x_label,
        y_label: "runs (count)",
        y_label_px: 60,
    };
    // counts are whole: a tick between two is left unlabelled
    let count_tick = |v: &f64| {
        if (v - v.round()).abs() < 1e-9 {
            tick(v.round(), 0)
        } else {
            String::new()
        }
    };
    let mut chart = axes.chart(&root, title, (xr, yr), &|v| tick(*v, xd), &count_tick)?;
    for ((name, v), c) in groups.iter().zip(&counts) {
        let colour = controller_colour(name);
        chart
            .draw_series(c.iter().enumerate().map(|(b, n)| {
                let x0 = bins.left(b);
                Rectangle::new(
                    [(x0, 0.0), (x0 + bins.width, *n as f64)],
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

/// The scatter of a sweep's runs (x, y, pass, the controller's index into `controllers`):
/// grey for a pass, red for a fail; the first controller's as dots, the others' triangles.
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
    let finite = |f: fn(&(f64, f64, bool, usize)) -> f64| {
        min_max(pts.iter().map(f).filter(|v| v.is_finite()))
    };
    let (x0, x1) = finite(|p| p.0);
    let (y0, y1) = finite(|p| p.1);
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
    let axes = AxisNames {
        x_label: xl,
        y_label: yl,
        y_label_px: 70,
    };
    let mut chart = axes.chart(&root, title, (xr, yr), &|v| tick(*v, xd), &|v| tick(*v, yd))?;
    for (ci, name) in controllers.iter().enumerate() {
        for (pass, colour, what) in [(true, C_PASS, "pass"), (false, C_BOUND, "fail")] {
            let mine: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.3 == ci && p.2 == pass)
                .map(|p| (p.0, p.1))
                .collect();
            draw_runs(
                &mut chart,
                &mine,
                ci == 0,
                colour,
                format!("{name}: {what} ({})", mine.len()),
            )?;
        }
    }
    legend(&mut chart, corner)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Draws the runs `points` on `chart` in `colour`, as dots when `round` and triangles
/// otherwise, with their legend entry `label`.
fn draw_runs<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart2<'a, DB>,
    points: &[(f64, f64)],
    round: bool,
    colour: RGBColor,
    label: String,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    let series = if round {
        chart
            .draw_series(points.iter().map(|p| Circle::new(*p, 4, colour.filled())))
            .map_err(err)?
    } else {
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| TriangleMarker::new(*p, 5, colour.filled())),
            )
            .map_err(err)?
    };
    series
        .label(label)
        .legend(move |(x, y)| -> DynElement<'static, _, _> {
            if round {
                Circle::new((x + 7, y), 4, colour.filled()).into_dyn()
            } else {
                TriangleMarker::new((x + 7, y), 5, colour.filled()).into_dyn()
            }
        });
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
