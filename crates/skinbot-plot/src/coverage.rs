//! An inspection's coverage figures, from its log's `/inspection/coverage` (every target
//! cell) and the scenario it attaches (the planned path, the keep-outs): the barrel unrolled
//! (s across, φ up) with the cells shaded by their passes, and the barrel in 3-D coloured the
//! same way, seen from above and from below. The colours are the log's 3D view's
//! (`skinbot_log::coverage_colour::colour`).

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use skinbot_core::{Fuselage, SkinPoint};
use skinbot_log::coverage_colour::{colour, shade, Shade, DISPLAY_CELL};
use skinbot_log::reader::LoggedCoverage;
use skinbot_sim::inspection::CellKind;

use crate::draw::{frame, Chart2};
use crate::font::{err, FONT};
use crate::rows::WalkRows;
use crate::style::{legend, printable, title_font, write_svg_png, C_FRAMES};
use crate::view3d::{chart_3d, mark_start, Spec3};

/// The figures' file names (without extension).
pub const COVERAGE_FIGURES: [&str; 2] = ["fig_inspection_coverage", "fig_inspection_3d"];

/// Most blocks of cells drawn along each axis of the unrolled figure (about its pixels).
const MAX_BLOCKS: usize = 800;

/// The shades of the legend, in order, with their labels.
const SHADES: [(Shade, &str); 7] = [
    (Shade::Passes(1), "seen in 1 pass"),
    (Shade::Passes(2), "seen in 2 passes"),
    (Shade::Passes(3), "seen in 3 or more"),
    (Shade::Unseen, "reachable, missed"),
    (Shade::Owed, "owed to a person (no foothold sees it)"),
    (Shade::Unreachable, "unreachable (m_s below margin_min)"),
    (Shade::KeepOut, "kept out"),
];

fn rgb(s: Shade) -> RGBAColor {
    let (r, g, b, a) = colour(s);
    let byte = |v: f64| (v * 255.0).round() as u8;
    RGBAColor(byte(r), byte(g), byte(b), a.max(0.75))
}

fn kind(k: u8) -> CellKind {
    match k {
        0 => CellKind::KeepOut,
        1 => CellKind::Unreachable,
        2 => CellKind::Owed,
        _ => CellKind::Reachable,
    }
}

/// The shade of the cells in rows `is` (along s) and columns `js` (round the ring), as the
/// log's mesh shades a display cell.
fn block_shade(c: &LoggedCoverage, is: Range<usize>, js: Range<usize>) -> Shade {
    shade(is.flat_map(|i| {
        js.clone().map(move |j| {
            let x = j * c.size.0 + i;
            (kind(c.kind[x]), c.passes[x])
        })
    }))
}

/// `points` (s, φ °) cut where consecutive ones are more than half the ring apart (the seam
/// at ±180°): each piece a line of its own.
pub(crate) fn cut_at_seam(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    for (k, p) in points.iter().enumerate() {
        if k == 0 || (p.1 - points[k - 1].1).abs() > 180.0 {
            runs.push(Vec::new());
        }
        if let Some(r) = runs.last_mut() {
            r.push(*p);
        }
    }
    runs
}

/// The two figures of the inspection whose log held `c` and the phases `walk`, on the
/// fuselage of `walk.radius`.
pub fn coverage_figures(
    dir: &Path,
    c: &LoggedCoverage,
    walk: &WalkRows,
    scenario: &str,
) -> crate::Result<Vec<PathBuf>> {
    let fuselage = Fuselage::try_new(walk.radius)
        .map_err(|e| crate::Error::Input(format!("fuselage radius {}: {e}", walk.radius)))?;
    let name = printable(scenario);
    let mut files = write_svg_png(dir, COVERAGE_FIGURES[0], |a| {
        draw_unrolled(a, &name, c, walk, walk.radius)
    })?;
    files.extend(write_svg_png(dir, COVERAGE_FIGURES[1], |a| {
        draw_barrel(a, &name, c, &fuselage, walk.rows.first().map(|r| r.holder))
    })?);
    Ok(files)
}

/// The unrolled figure: the target's cells (s across, φ up) shaded by their passes, the
/// planned path and each frame's footholds, on the fuselage of `radius`.
fn draw_unrolled<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    name: &str,
    c: &LoggedCoverage,
    walk: &WalkRows,
    radius: f64,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let title = format!("What the sensor saw: {name} unrolled, cells shaded by their passes");
    let root = root
        .titled(&title, (FONT, title_font(&title)))
        .map_err(err)?;
    // the planned path as the log has it (not as today's planner would lay it): the inner
    // frame's planned footholds, which land on every stripe end and corner
    let planned: Vec<(f64, f64)> = walk
        .rows
        .iter()
        .filter(|r| r.mover == "inner")
        .map(|r| r.target)
        .collect();
    // the target, and the transits beyond its ends
    let (s0, s1) = planned
        .iter()
        .chain(walk.rows.iter().map(|r| &r.holder))
        .fold(
            (c.origin.0, c.origin.0 + c.size.0 as f64 * c.cell.0),
            |(a, b), p| (a.min(p.0), b.max(p.0)),
        );
    let pad = 0.03 * (s1 - s0);
    let (p_lo, p_hi) = phi_range(c, radius);
    // a cell's φ, or a point's, in that range (the ring's wrapped to it)
    let lo = p_lo - 1e-9;
    let p_pad = 0.02 * (p_hi - p_lo);
    let mut chart = ChartBuilder::on(&root)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (s0 - pad)..(s1 + 0.75 * (s1 - s0)),
            (p_lo - p_pad)..(p_hi + p_pad),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("axial station s (m)")
        .y_desc(if p_hi > 180.0 + 1e-9 {
            "angle from the crown φ, on past 180° round the belly (°)"
        } else {
            "angle from the crown φ (°)"
        })
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()
        .map_err(err)?;
    frame(&chart)?;
    chart.draw_series(cell_rects(c, radius, lo)).map_err(err)?;
    shade_legend(&mut chart)?;
    draw_planned_path(&mut chart, &planned, lo)?;
    draw_footholds(&mut chart, walk, lo)?;
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The target's cells as rectangles of (s m, φ °), φ wrapped into the axis's range from
/// `lo`: each row of cells (one φ) as runs of one shade along s, a grid finer than the
/// chart's pixels in blocks of cells (shaded as the log's mesh shades them), so that the
/// figure's size does not grow with the grid's.
fn cell_rects(c: &LoggedCoverage, radius: f64, lo: f64) -> Vec<Rectangle<(f64, f64)>> {
    let (bx, by) = (
        c.size.0.div_ceil(MAX_BLOCKS).max(1),
        c.size.1.div_ceil(MAX_BLOCKS).max(1),
    );
    let block = |a: usize, b: usize| {
        let (i1, j1) = (((a + 1) * bx).min(c.size.0), ((b + 1) * by).min(c.size.1));
        block_shade(c, a * bx..i1, b * by..j1)
    };
    let (na, nb) = (c.size.0.div_ceil(bx), c.size.1.div_ceil(by));
    let mut rects = Vec::new();
    for b in 0..nb {
        let (j0, j1) = (b * by, ((b + 1) * by).min(c.size.1));
        let edge = |j: usize| ((c.origin.1 + j as f64 * c.cell.1) / radius).to_degrees();
        // the block's φ range, wrapped into the axis's range by its centre
        let shift = unwrapped(0.5 * (edge(j0) + edge(j1)), lo) - 0.5 * (edge(j0) + edge(j1));
        let (plo, phi) = (edge(j0) + shift, edge(j1) + shift);
        let mut a = 0;
        while a < na {
            let sh = block(a, b);
            let mut k = a + 1;
            while k < na && block(k, b) == sh {
                k += 1;
            }
            let x = |a: usize| c.origin.0 + ((a * bx).min(c.size.0)) as f64 * c.cell.0;
            rects.push(Rectangle::new([(x(a), plo), (x(k), phi)], rgb(sh).filled()));
            a = k;
        }
    }
    rects
}

/// The legend's entries of the [`SHADES`] (a swatch each) on `chart`, which draws nothing.
fn shade_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> crate::Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    for (sh, label) in SHADES {
        let col = rgb(sh);
        chart
            .draw_series(std::iter::empty::<Circle<CT::From, i32>>())
            .map_err(err)?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], col.filled()));
    }
    Ok(())
}

/// The planned path `planned` (s m, φ °) on the unrolled `chart`, φ wrapped into its range
/// from `lo`: stripes and transits, cut at the seam.
fn draw_planned_path<DB: DrawingBackend>(
    chart: &mut Chart2<'_, DB>,
    planned: &[(f64, f64)],
    lo: f64,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    let path: Vec<(f64, f64)> = planned.iter().map(|p| (p.0, unwrapped(p.1, lo))).collect();
    let style = ShapeStyle::from(&BLACK.mix(0.55)).stroke_width(1);
    let mut first = true;
    for run in cut_at_seam(&path) {
        let s = chart
            .draw_series(std::iter::once(PathElement::new(run, style)))
            .map_err(err)?;
        if std::mem::take(&mut first) {
            s.label("planned path (the inner frame's planned footholds)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    Ok(())
}

/// Each frame's footholds of `walk` on the unrolled `chart`, a dot each, φ wrapped into its
/// range from `lo`.
fn draw_footholds<DB: DrawingBackend>(
    chart: &mut Chart2<'_, DB>,
    walk: &WalkRows,
    lo: f64,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    for (frame, col) in ["inner", "outer"].into_iter().zip(C_FRAMES[0]) {
        let pts: Vec<(f64, f64)> = walk
            .footholds_deg(frame)
            .into_iter()
            .map(|(s, phi)| (s, unwrapped(phi, lo)))
            .collect();
        chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new(*p, 2, ShapeStyle::from(&col).filled())),
            )
            .map_err(err)?
            .label(format!("{frame} frame's footholds ({})", pts.len()))
            .legend(move |(x, y)| Circle::new((x + 9, y), 3, col.filled()));
    }
    Ok(())
}

/// The target's φ range, °, unwrapped from its first cell (a range across ±180°, as
/// 160° to 200°, stays in one piece).
fn phi_range(c: &LoggedCoverage, radius: f64) -> (f64, f64) {
    let span = (c.size.1 as f64 * c.cell.1 / radius).to_degrees();
    if span >= 359.9 {
        return (-180.0, 180.0);
    }
    // the first cell's edge in (−180°, 180°]
    let lo = 180.0 - (180.0 - (c.origin.1 / radius).to_degrees()).rem_euclid(360.0);
    (lo, lo + span)
}

/// φ (°, wrapped) in the target's unwrapped range from `lo`.
fn unwrapped(phi: f64, lo: f64) -> f64 {
    lo + (phi - lo).rem_euclid(360.0)
}

/// The barrel in 3-D: display cells of about [`DISPLAY_CELL`] as quads on the skin, shaded
/// as the log's mesh, drawn back to front; two views from opposite sides.
fn draw_barrel<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    name: &str,
    c: &LoggedCoverage,
    fuselage: &Fuselage<f64>,
    start: Option<(f64, f64)>,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let title = format!("{name} in 3-D, coloured by coverage (world X along the axis, Z up)");
    let root = root
        .titled(&title, (FONT, title_font(&title)))
        .map_err(err)?;
    let views = root.split_evenly((1, 2));
    let block = (
        ((DISPLAY_CELL / c.cell.0).ceil() as usize).clamp(1, c.size.0),
        ((DISPLAY_CELL / c.cell.1).ceil() as usize).clamp(1, c.size.1),
    );
    let barrel = Barrel {
        fuselage,
        quads: display_quads(c, block, fuselage),
        s: (c.origin.0, c.origin.0 + c.size.0 as f64 * c.cell.0),
        start,
    };
    for (k, (area, view)) in views.iter().zip([(-0.6, 0.35), (2.5, -0.35)]).enumerate() {
        barrel.draw_view(area, view, k == 0)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// What each view of the barrel draws: the fuselage, the target's display cells, its ends
/// along the axis (m), and where the walk starts (s m, φ °).
struct Barrel<'f> {
    fuselage: &'f Fuselage<f64>,
    quads: Vec<Quad>,
    s: (f64, f64),
    start: Option<(f64, f64)>,
}

impl Barrel<'_> {
    /// Draws the barrel in `area` seen from `view` (yaw, pitch), with the shades' legend
    /// when `with_legend`.
    fn draw_view<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        view: (f64, f64),
        with_legend: bool,
    ) -> crate::Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (s0, s1) = self.s;
        let span = (s1 - s0).max(2.0 * self.fuselage.radius()) * 0.55;
        let mid = 0.5 * (s0 + s1);
        let r = [(mid - span)..(mid + span), -span..span, -span..span];
        let mut chart = chart_3d(area, &r, ["X (m)", "Z (m)", "Y (m)"], view)?;
        area.draw(&Text::new(
            self.side(chart.as_coord_spec(), mid),
            (30, 20),
            (FONT, 16),
        ))
        .map_err(err)?;
        let front = self.back_to_front(chart.as_coord_spec());
        let faint = ShapeStyle::from(&RGBColor(150, 160, 175).mix(0.6)).stroke_width(1);
        chart
            .draw_series(
                self.outline()
                    .into_iter()
                    .map(|l| PathElement::new(l, faint)),
            )
            .map_err(err)?;
        chart.draw_series(front).map_err(err)?;
        if let Some((s, phi_deg)) = self.start {
            mark_start(&mut chart, skin(self.fuselage, s, phi_deg.to_radians()))?;
        }
        if with_legend {
            shade_legend(&mut chart)?;
            legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
        }
        Ok(())
    }

    /// Which side a view with the projection `spec` shows: the nearer of the crown and the
    /// belly at the station `mid`.
    fn side(&self, spec: &Spec3, mid: f64) -> &'static str {
        let d = |phi: f64| {
            let p = skin(self.fuselage, mid, phi);
            spec.projected_depth(&p.0, &p.1, &p.2)
        };
        if d(0.0) < d(std::f64::consts::PI) {
            "seen from the crown's side"
        } else {
            "seen from the belly's side"
        }
    }

    /// The display cells as polygons back to front for the projection `spec` (plotters'
    /// depth grows away from the viewer), opaque: the near half of the skin covers the far
    /// one.
    fn back_to_front(&self, spec: &Spec3) -> Vec<Polygon<(f64, f64, f64)>> {
        let depth = |q: &Quad| {
            q.corners
                .iter()
                .map(|v| i64::from(spec.projected_depth(&v.0, &v.1, &v.2)))
                .sum::<i64>()
        };
        let mut order: Vec<(i64, &Quad)> = self.quads.iter().map(|q| (depth(q), q)).collect();
        order.sort_by_key(|(d, _)| std::cmp::Reverse(*d));
        let opaque = |c: RGBAColor| RGBAColor(c.0, c.1, c.2, 1.0);
        order
            .iter()
            .map(|(_, q)| Polygon::new(q.corners.to_vec(), opaque(rgb(q.shade)).filled()))
            .collect()
    }

    /// The fuselage round the target, to draw faint: rings at its ends, lines every 30°.
    fn outline(&self) -> Vec<Vec<(f64, f64, f64)>> {
        let (f, (s0, s1)) = (self.fuselage, self.s);
        let ring = |s: f64| -> Vec<(f64, f64, f64)> {
            (0..=72)
                .map(|d| skin(f, s, f64::from(d * 5).to_radians()))
                .collect()
        };
        let lines = (0..12).map(|d| {
            let phi = f64::from(d * 30).to_radians();
            vec![skin(f, s0, phi), skin(f, s1, phi)]
        });
        [ring(s0), ring(s1)].into_iter().chain(lines).collect()
    }
}

/// A display cell on the skin: its corners in plotters' (X, Z, Y) order, and its shade.
struct Quad {
    corners: [(f64, f64, f64); 4],
    shade: Shade,
}

/// The world point of (s, φ) on `f`, in plotters' (X, Z, Y) order.
fn skin(f: &Fuselage<f64>, s: f64, phi: f64) -> (f64, f64, f64) {
    let p = f.point(&SkinPoint { s, phi });
    (p.x, p.z, p.y)
}

fn display_quads(c: &LoggedCoverage, block: (usize, usize), f: &Fuselage<f64>) -> Vec<Quad> {
    let at = |i: usize, j: usize| {
        skin(
            f,
            c.origin.0 + i as f64 * c.cell.0,
            (c.origin.1 + j as f64 * c.cell.1) / f.radius(),
        )
    };
    let mut out = Vec::new();
    for a in (0..c.size.0).step_by(block.0) {
        for b in (0..c.size.1).step_by(block.1) {
            let (a1, b1) = ((a + block.0).min(c.size.0), (b + block.1).min(c.size.1));
            let shade = block_shade(c, a..a1, b..b1);
            let corners = [at(a, b), at(a1, b), at(a1, b1), at(a, b1)];
            out.push(Quad { corners, shade });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path across the seam is cut there, and one that is not stays whole.
    #[test]
    fn paths_are_cut_at_the_seam() {
        let runs = cut_at_seam(&[(0.0, 170.0), (0.1, 179.0), (0.2, -179.0), (0.3, -170.0)]);
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[0], vec![(0.0, 170.0), (0.1, 179.0)]);
        assert_eq!(cut_at_seam(&[(0.0, -10.0), (0.1, 10.0)]).len(), 1);
    }

    /// The φ axis: the whole ring from −180° to 180° wherever its grid starts; a range
    /// across the seam in one piece from its start; a point in it from the range's start.
    #[test]
    fn the_phi_axis() {
        let r = 2.0;
        let grid = |c0: f64, rows: usize, dc: f64| LoggedCoverage {
            time_ns: 0,
            origin: (0.0, c0),
            cell: (0.01, dc),
            size: (10, rows),
            kind: vec![3; 10 * rows],
            passes: vec![0; 10 * rows],
            overlap: vec![false; 10 * rows],
        };
        let pi = std::f64::consts::PI;
        let ring = grid(pi * r, 1000, std::f64::consts::TAU * r / 1000.0);
        assert_eq!(phi_range(&ring, r), (-180.0, 180.0));
        let belly = grid(160f64.to_radians() * r, 40, 1f64.to_radians() * r);
        let (lo, hi) = phi_range(&belly, r);
        assert!((lo - 160.0).abs() < 1e-9 && (hi - 200.0).abs() < 1e-9);
        assert!((unwrapped(-170.0, lo) - 190.0).abs() < 1e-9);
        assert!((unwrapped(170.0, lo) - 170.0).abs() < 1e-9);
    }
}
