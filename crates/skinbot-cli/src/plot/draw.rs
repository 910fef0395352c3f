//! Drawing: the font, figure panels with their traces, the 3-D path, SVG and PNG files.

use anyhow::{anyhow, Context};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

use super::Series;
use crate::output::render_to;

pub(super) const FONT: &str = "DejaVu Sans";
pub(super) const AXES: [&str; 3] = ["x", "y", "z"];
pub(super) const JOINTS: [&str; 3] = ["τr (rotation)", "τs (slide)", "τp (pitch)"];

pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid TTF; a failure would only lose text, so it is ignored.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// One line of a panel.
pub(super) struct Trace {
    pub(super) label: String,
    pub(super) points: Vec<(f64, f64)>,
    pub(super) color: RGBColor,
    pub(super) dashed: bool,
    /// A dot at every point.
    pub(super) marker: bool,
    /// The panel's range is the other traces' (this one dwarfs them), and this one is drawn
    /// cut at the panel's edges.
    pub(super) clipped: bool,
}

/// `points` cut to lo ≤ y ≤ hi: the runs inside, with the crossing points where a segment
/// leaves or enters the band.
pub(super) fn clip_y(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let inside = |y: f64| y >= lo && y <= hi;
    let cross = |a: (f64, f64), b: (f64, f64), y: f64| {
        let f = (y - a.1) / (b.1 - a.1);
        (a.0 + (b.0 - a.0) * f, y)
    };
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for (i, &p) in points.iter().enumerate() {
        let prev = i.checked_sub(1).and_then(|j| points.get(j)).copied();
        match (prev, inside(p.1)) {
            (None, true) => run.push(p),
            (None, false) => {}
            (Some(a), true) => {
                if !inside(a.1) {
                    // entering: from the edge it crossed
                    let edge = if a.1 > hi { hi } else { lo };
                    run.push(cross(a, p, edge));
                }
                run.push(p);
            }
            (Some(a), false) => {
                if inside(a.1) {
                    let edge = if p.1 > hi { hi } else { lo };
                    run.push(cross(a, p, edge));
                    runs.push(std::mem::take(&mut run));
                } else if (a.1 > hi && p.1 < lo) || (a.1 < lo && p.1 > hi) {
                    // across the whole band in one segment
                    let (e1, e2) = if a.1 > hi { (hi, lo) } else { (lo, hi) };
                    runs.push(vec![cross(a, p, e1), cross(a, p, e2)]);
                }
            }
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// The x axis of a figure over time.
pub(super) const TIME: &str = "time t (s)";

/// A figure: a title, the x axis's label and stacked panels (y label, traces).
pub(super) struct Figure {
    pub(super) title: String,
    pub(super) x_label: String,
    pub(super) panels: Vec<(String, Vec<Trace>)>,
}

/// [lo, hi] widened by `frac` of its span, and by enough to be a range f64 can resolve when
/// the data is flat (lo = hi) or far from 0; `None` when there is no finite data.
pub(super) fn padded(lo: f64, hi: f64, frac: f64) -> Option<std::ops::Range<f64>> {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return None;
    }
    let pad = ((hi - lo) * frac)
        .max(lo.abs().max(hi.abs()) * 1e-6)
        .max(1e-9);
    let (a, b) = (lo - pad, hi + pad);
    (a.is_finite() && b.is_finite() && a < b).then_some(a..b)
}

/// Decimals for the tick labels of an axis over `range` with about `ticks` ticks: enough to
/// tell neighbouring ticks apart, in plain decimals (no scientific notation).
pub(super) fn decimals(range: &std::ops::Range<f64>, ticks: usize) -> usize {
    let step = (range.end - range.start).abs() / ticks.max(1) as f64;
    if !(step.is_finite() && step > 0.0) {
        return 3;
    }
    (-step.log10().floor()).clamp(0.0, 9.0) as usize
}

/// A tick label in plain decimals (`-0.0` shown as `0`).
pub(super) fn tick(v: f64, decimals: usize) -> String {
    let t = format!("{v:.decimals$}");
    if t.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        t.trim_start_matches('-').to_string()
    } else {
        t
    }
}

/// The corner of a panel over `x` × `y` whose legend box (a third of the width, a quarter of
/// the height for up to 3 entries, more for more) covers the fewest of `points`: the legend
/// goes where it hides the least data.
pub(super) fn free_corner<'a>(
    points: impl Iterator<Item = &'a (f64, f64)>,
    x: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
    entries: usize,
) -> SeriesLabelPosition {
    let (w, h) = (0.36, (0.09 * entries as f64 + 0.04).min(0.9));
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    for (px, py) in points {
        let u = (px - x.start) / (x.end - x.start);
        let v = (py - y.start) / (y.end - y.start);
        let (right, left, top, bottom) = (u > 1.0 - w, u < w, v > 1.0 - h, v < h);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    let best = (0..4).min_by_key(|i| counts[*i]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

pub(super) fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Draws `fig`; `joinless` draws each line segment by segment (for the PNG rasteriser, whose
/// mitred joins at the sharp turns of a chattering signal spike far out of the panel; an SVG
/// viewer limits its miters, and one polyline keeps the file small).
pub(super) fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    joinless: bool,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&fig.title, (FONT, 22)).map_err(err)?;
    let areas = root.split_evenly((fig.panels.len(), 1));
    for (area, (ylabel, traces)) in areas.iter().zip(&fig.panels) {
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
            continue;
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let yr =
            padded(y0, y1, 0.08).ok_or_else(|| anyhow!("{ylabel}: no finite range to draw"))?;
        let (xd, yd) = (decimals(&(x0..x1), 10), decimals(&yr, 10));
        let (ylo, yhi) = (yr.start, yr.end);
        let entries = traces.iter().filter(|t| !t.label.is_empty()).count();
        let corner = free_corner(
            traces.iter().flat_map(|t| t.points.iter()),
            &(x0..x1),
            &yr,
            entries,
        );
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, yr)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(fig.x_label.as_str())
            .y_desc(ylabel.as_str())
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_label_formatter(&|v| tick(*v, xd))
            .y_label_formatter(&|v| tick(*v, yd))
            .draw()
            .map_err(err)?;
        for tr in traces {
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
                if joinless {
                    chart
                        .draw_series(runs.iter().flat_map(|r| {
                            r.windows(2).map(|w| PathElement::new(w.to_vec(), style))
                        }))
                        .map_err(err)?
                } else {
                    chart
                        .draw_series(runs.iter().map(|r| PathElement::new(r.clone(), style)))
                        .map_err(err)?
                }
            };
            if !tr.label.is_empty() {
                series.label(tr.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 18, y)],
                        ShapeStyle::from(&color).stroke_width(2),
                    )
                });
            }
            if tr.marker {
                chart
                    .draw_series(
                        tr.points
                            .iter()
                            .map(|p| Circle::new(*p, 3, ShapeStyle::from(&color).filled())),
                    )
                    .map_err(err)?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 12))
            .position(corner)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The path of the first run, if any.
fn first_path<'a>(runs: &[&'a Series]) -> Option<&'a [([f64; 3], [f64; 3])]> {
    runs.first().map(|s| s.path())
}

/// The 3-D projection of Fig. 4 (reference and actual path).
pub(super) fn draw_3d<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    runs: &[&Series],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, 22)).map_err(err)?;
    let all = runs
        .iter()
        .flat_map(|s| s.path().iter().flat_map(|(x, xd)| [x, xd]));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in all {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    // the plane z = 0 the robot walks on is in the picture
    lo[2] = lo[2].min(0.0);
    hi[2] = hi[2].max(0.0);
    let mut ranges = Vec::with_capacity(3);
    for i in 0..3 {
        let r = padded(lo[i], hi[i], 0.05).ok_or_else(|| anyhow!("no finite 3-D path to draw"))?;
        ranges.push(r);
    }
    let r = |i: usize| ranges.get(i).cloned().unwrap_or(0.0..1.0);
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_3d(r(0), r(2), r(1))
        .map_err(err)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FONT, 12))
        .max_light_lines(3)
        .draw()
        .map_err(err)?;
    // the inclined plane (the skin), z = 0 of the plane frame, under the path
    let (xr, yr, zr) = (r(0), r(1), r(2));
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![
                (xr.start, 0.0, yr.start),
                (xr.end, 0.0, yr.start),
                (xr.end, 0.0, yr.end),
                (xr.start, 0.0, yr.end),
            ],
            RGBColor(150, 160, 175).mix(0.35).filled(),
        )))
        .map_err(err)?
        .label("the inclined plane z = 0 (the skin)")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 18, y + 5)],
                RGBColor(150, 160, 175).mix(0.6).filled(),
            )
        });
    // where the reference starts
    if let Some((_, p)) = first_path(runs).and_then(|p| p.first()) {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((p[0], p[2], p[1]))
                    + Circle::new((0, 0), 5, BLACK.filled())
                    + Text::new("start", (8, -8), (FONT, 14)),
            ))
            .map_err(err)?;
    }
    // the axes' names, at their far ends
    let name = |t: &'static str| Text::new(t, (0, 0), (FONT, 15));
    for (t, at) in [
        ("x (m)", (xr.end, zr.start, yr.start)),
        ("y (m)", (xr.start, zr.start, yr.end)),
        ("z (m)", (xr.start, zr.end, yr.start)),
    ] {
        chart
            .draw_series(std::iter::once(EmptyElement::at(at) + name(t)))
            .map_err(err)?;
    }
    let colors = [RGBColor(220, 90, 20), RGBColor(30, 150, 60)];
    let first = runs.first().ok_or_else(|| anyhow!("no data"))?;
    chart
        .draw_series(LineSeries::new(
            first.path().iter().map(|(_, p)| (p[0], p[2], p[1])),
            ShapeStyle::from(&BLUE).stroke_width(2),
        ))
        .map_err(err)?
        .label("reference x_d")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE));
    for (s, c) in runs.iter().zip(colors) {
        chart
            .draw_series(LineSeries::new(
                s.path().iter().map(|(p, _)| (p[0], p[2], p[1])),
                ShapeStyle::from(&c).stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("actual x ({})", s.controller))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 13))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

pub(super) const W: u32 = 1000;
pub(super) const H: u32 = 900;

pub(super) fn write_figure(dir: &Path, name: &str, fig: &Figure) -> anyhow::Result<Vec<PathBuf>> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let svg = render_to(&svg, |p| {
        draw(SVGBackend::new(p, (W, H)).into_drawing_area(), fig, false)
            .with_context(|| format!("cannot draw {}", svg.display()))
    })?;
    let png = render_to(&png, |p| {
        draw(BitMapBackend::new(p, (W, H)).into_drawing_area(), fig, true)
            .with_context(|| format!("cannot draw {}", png.display()))
    })?;
    Ok(vec![svg, png])
}

pub(super) fn write_3d(
    dir: &Path,
    name: &str,
    title: &str,
    runs: &[&Series],
) -> anyhow::Result<Vec<PathBuf>> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    let svg = render_to(&svg, |p| {
        draw_3d(SVGBackend::new(p, (W, H)).into_drawing_area(), title, runs)
            .with_context(|| format!("cannot draw {}", svg.display()))
    })?;
    let png = render_to(&png, |p| {
        draw_3d(
            BitMapBackend::new(p, (W, H)).into_drawing_area(),
            title,
            runs,
        )
        .with_context(|| format!("cannot draw {}", png.display()))
    })?;
    Ok(vec![svg, png])
}

pub(super) const C_ACTUAL: RGBColor = RGBColor(220, 90, 20);
pub(super) const C_REF: RGBColor = RGBColor(30, 90, 220);
pub(super) const C_BOUND: RGBColor = RGBColor(200, 0, 0);
pub(super) const C_OTHER: RGBColor = RGBColor(30, 150, 60);

#[cfg(test)]
mod tests {
    use super::*;

    /// Clipping keeps the runs inside the band, adds the crossings, and drops what is out.
    #[test]
    fn clipping_cuts_at_the_edges() {
        let pts = [
            (0.0, 0.0),
            (1.0, 2.0),
            (2.0, 0.5),
            (3.0, -3.0),
            (4.0, 3.0),
            (5.0, 0.0),
        ];
        let runs = clip_y(&pts, -1.0, 1.0);
        assert_eq!(
            runs,
            // the crossings worked by hand: (1, 2)→(2, 0.5) meets y = 1 two thirds along,
            // (2, 0.5)→(3, −3) meets −1 at 1.5/3.5, (3, −3)→(4, 3) crosses the whole band
            // (−1 a third along, 1 two thirds), (4, 3)→(5, 0) enters two thirds along
            vec![
                vec![(0.0, 0.0), (0.5, 1.0)],
                vec![(1.0 + 2.0 / 3.0, 1.0), (2.0, 0.5), (2.0 + 1.5 / 3.5, -1.0)],
                vec![(3.0 + 1.0 / 3.0, -1.0), (3.0 + 2.0 / 3.0, 1.0)],
                vec![(4.0 + 2.0 / 3.0, 1.0), (5.0, 0.0)],
            ]
        );
        for r in &runs {
            assert!(r.iter().all(|p| (-1.0..=1.0).contains(&p.1)));
        }
        assert_eq!(
            clip_y(&[(0.0, 0.5), (1.0, 0.7)], 0.0, 1.0).len(),
            1,
            "all inside"
        );
        assert!(
            clip_y(&[(0.0, 5.0), (1.0, 6.0)], 0.0, 1.0).is_empty(),
            "all out"
        );
    }

    /// The legend goes to the corner with the least data under it.
    #[test]
    fn the_legend_takes_the_emptiest_corner() {
        let (x, y) = (0.0..10.0, 0.0..10.0);
        // a line rising to the upper right, and data at the upper left too: lower right free
        let pts: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 / 10.0, i as f64 / 10.0))
            .chain((0..50).map(|i| (i as f64 / 50.0, 9.5)))
            .collect();
        let c = free_corner(pts.iter(), &x, &y, 2);
        assert!(matches!(c, SeriesLabelPosition::LowerRight), "{c:?}");
        // a flat line at the top: a lower corner
        let top: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 / 10.0, 9.0)).collect();
        let c = free_corner(top.iter(), &x, &y, 3);
        assert!(
            matches!(
                c,
                SeriesLabelPosition::LowerRight | SeriesLabelPosition::LowerLeft
            ),
            "{c:?}"
        );
        // nothing anywhere: the usual upper right
        let c = free_corner([].iter(), &x, &y, 1);
        assert!(matches!(c, SeriesLabelPosition::UpperRight), "{c:?}");
    }
}
