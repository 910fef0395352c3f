//! Drawing: figure panels with their traces, and their SVG and PNG files.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use crate::axes::{clip_y, decimals, legend_room, padded, tick, LegendSize};
pub(crate) use crate::font::{err, register_font, FONT};
pub(crate) use crate::style::*;

pub(crate) const AXES: [&str; 3] = ["x", "y", "z"];
pub(crate) const JOINTS: [&str; 3] = ["τr, rotation", "τs, slide", "τp, pitch"];

/// One line of a panel.
pub(crate) struct Trace {
    pub(crate) label: String,
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) color: RGBColor,
    pub(crate) dashed: bool,
    /// A dot at every point.
    pub(crate) marker: bool,
    /// The panel's range is the other traces' (this one dwarfs them), and this one is drawn
    /// cut at the panel's edges.
    pub(crate) clipped: bool,
}

/// The x axis of a figure over time.
pub(crate) const TIME: &str = "time t (s)";

/// A figure: a title, the x axis's label and stacked panels (y label, traces).
pub(crate) struct Figure {
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) panels: Vec<(String, Vec<Trace>)>,
}

/// A 2-D chart over f64 axes, as every panel and sweep figure draws on.
pub(crate) type Chart2<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

impl Trace {
    /// A solid line of `points` in `color` (an empty `label` has no legend entry).
    pub(crate) fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Trace {
            label: label.into(),
            points,
            color,
            dashed: false,
            marker: false,
            clipped: false,
        }
    }

    /// A limit (±b, a margin of 0): a dashed line of `points` in [`C_BOUND`].
    pub(crate) fn limit(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Trace {
            dashed: true,
            ..Trace::line(label, points, C_BOUND)
        }
    }
}

/// Draws `fig`: its panels stacked, each in a frame (the chart area, which nothing drawn
/// leaves), with a legend in the corner its data leaves free.
pub(crate) fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(&fig.title, (FONT, title_font(&fig.title)))
        .map_err(err)?;
    let areas = root.split_evenly((fig.panels.len(), 1));
    for (area, (ylabel, traces)) in areas.iter().zip(&fig.panels) {
        draw_panel(area, &fig.x_label, ylabel, traces)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The x range of `traces` (one wide when they are all at one x), and the y extent of those
/// that set the panel's range (every trace but a clipped one, unless all are clipped); none
/// when no point is finite.
fn extent(traces: &[Trace]) -> Option<(std::ops::Range<f64>, (f64, f64))> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let ranging = traces.iter().any(|t| !t.clipped);
    for tr in traces {
        for (x, y) in &tr.points {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            if !(ranging && tr.clipped) {
                y0 = y0.min(*y);
                y1 = y1.max(*y);
            }
        }
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    // dots at the panel's edges are drawn whole: a panel of markers gets a margin
    if traces.iter().any(|t| t.marker) {
        let pad = 0.03 * (x1 - x0);
        (x0, x1) = (x0 - pad, x1 + pad);
    }
    Some((x0..x1, (y0, y1)))
}

/// Draws one panel of a figure in `area`: `traces` over the x axis `x_label` and the y axis
/// `ylabel`, framed, with its legend (nothing for a panel with no finite point).
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_label: &str,
    ylabel: &str,
    traces: &[Trace],
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    let Some((xr, (y0, y1))) = extent(traces) else {
        return Ok(());
    };
    let yr = padded(y0, y1, 0.08)
        .ok_or_else(|| crate::error::error!("{ylabel}: no finite range to draw"))?;
    // the legend over none of the data: the dashed limits (lines across the whole panel)
    // and a trace cut at the edges do not count, the rest does
    let (aw, ah) = area.dim_in_pixel();
    // the plotting area: the panel less its margins (8 px each side) and label areas
    let plot_px = (aw.saturating_sub(16 + 78), ah.saturating_sub(16 + 38));
    let legend_size = LegendSize::of(traces.iter().map(|t| t.label.as_str()), plot_px);
    let data: Vec<(f64, f64)> = traces
        .iter()
        .filter(|t| !t.dashed && !t.clipped)
        .flat_map(|t| t.points.iter().copied())
        .collect();
    let (corner, yr) = legend_room(&data, &xr, &yr, legend_size);
    let (xd, yd) = (decimals(&xr, 10), decimals(&yr, 10));
    let ys = (yr.start, yr.end);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(78)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(ylabel)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .x_label_formatter(&|v| tick(*v, xd))
        .y_label_formatter(&|v| tick(*v, yd))
        .draw()
        .map_err(err)?;
    frame(&chart)?;
    for tr in traces {
        draw_trace(&mut chart, tr, ys)?;
    }
    legend(&mut chart, corner)?;
    Ok(())
}

/// Draws `tr` on `chart`, whose y axis runs from `ylo` to `yhi`: dashed, or solid and cut at
/// the panel's edges; its legend entry when it has a label, and its dots.
fn draw_trace<DB: DrawingBackend>(
    chart: &mut Chart2<'_, DB>,
    tr: &Trace,
    (ylo, yhi): (f64, f64),
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    let color = tr.color;
    let style = ShapeStyle::from(&color).stroke_width(if tr.dashed { 1 } else { 2 });
    let series = if tr.dashed {
        chart
            .draw_series(DashedLineSeries::new(
                tr.points.iter().copied(),
                6,
                4,
                style,
            ))
            .map_err(err)?
    } else {
        // cut at the panel's edges (a no-op for a trace that set the range)
        let runs = clip_y(&tr.points, ylo, yhi);
        chart
            .draw_series(runs.iter().map(|r| PathElement::new(r.clone(), style)))
            .map_err(err)?
    };
    if !tr.label.is_empty() {
        series.label(tr.label.as_str()).legend(move |(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 18, y)],
                ShapeStyle::from(&color).stroke_width(2),
            )
        });
    }
    // a lone point draws no line: it gets its dot
    if tr.marker || tr.points.len() == 1 {
        chart
            .draw_series(
                tr.points
                    .iter()
                    .map(|p| Circle::new(*p, 3, ShapeStyle::from(&color).filled())),
            )
            .map_err(err)?;
    }
    Ok(())
}

/// Draws `fig` and writes it as `dir/name.svg` and `dir/name.png`.
pub(crate) fn write_figure(dir: &Path, name: &str, fig: &Figure) -> crate::Result<Vec<PathBuf>> {
    write_svg_png(dir, name, |area| draw(area, fig))
}

/// The frame of `chart`'s plotting area: a box around the data, as in print, and the mark
/// by which a test finds the chart area (an unfilled black rectangle).
pub(crate) fn frame<DB: DrawingBackend>(chart: &Chart2<'_, DB>) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    let area = chart.plotting_area();
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (
        i32::try_from(w).unwrap_or(i32::MAX),
        i32::try_from(h).unwrap_or(i32::MAX),
    );
    area.strip_coord_spec()
        .draw(&Rectangle::new(
            [(0, 0), (w - 1, h - 1)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)
}
