//! The 3-D views: Fig. 4's path over the inclined plane (in the plane's frame, each axis to
//! the path's own range), and a walk over the fuselage (in world coordinates, to one scale on
//! every axis, so that the fuselage is round). Both name their axes with units beside the
//! edges that carry their ticks and mark where the motion starts.

use std::ops::Range;

use plotters::coord::cartesian::Cartesian3d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use std::path::{Path, PathBuf};

use crate::axes::padded;
use crate::font::{err, FONT};
use crate::rows::WalkRows;
use crate::series::Series;
use crate::style::write_svg_png;
use crate::style::{controller_colour, legend, printable, title_font, C_FRAMES, C_REF};
use skinbot_core::fuselage::{Fuselage, SkinPoint};

/// The usual view: from above and aside (yaw, pitch in rad).
pub(crate) const ASIDE: (f64, f64) = (-0.6, 0.35);

/// The coordinates of a 3-D chart (and its projection).
pub(crate) type Spec3 = Cartesian3d<RangedCoordf64, RangedCoordf64, RangedCoordf64>;

pub(crate) type Chart3<'a, DB> = ChartContext<'a, DB, Spec3>;

/// The skin's colour: the plane's fill, the fuselage's lines.
const C_SKIN: RGBColor = RGBColor(150, 160, 175);

/// The smallest box holding `points`, widened by 5 %, as plotters' (x, vertical, depth)
/// ranges; `cubic` gives every axis the largest span (a cylinder looks round).
fn ranges(points: impl Iterator<Item = [f64; 3]>, cubic: bool) -> crate::Result<[Range<f64>; 3]> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    if cubic {
        let span = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        for i in 0..3 {
            let mid = 0.5 * (lo[i] + hi[i]);
            (lo[i], hi[i]) = (mid - 0.5 * span, mid + 0.5 * span);
        }
    }
    let r = |i: usize| {
        padded(lo[i], hi[i], 0.05).ok_or_else(|| crate::error::error!("no finite 3-D path to draw"))
    };
    Ok([r(0)?, r(1)?, r(2)?])
}

/// A titled 3-D chart over `r` (plotters' x, vertical, depth), seen from above and aside
/// ([`ASIDE`]) or as `view` (yaw, pitch) says, its axes drawn and named `names` at their far
/// ends.
pub(crate) fn chart_3d<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    r: &[Range<f64>; 3],
    names: [&str; 3],
    view: (f64, f64),
) -> crate::Result<Chart3<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(root)
        .margin(20)
        .build_cartesian_3d(r[0].clone(), r[1].clone(), r[2].clone())
        .map_err(err)?;
    chart.with_projection(|mut p| {
        p.yaw = view.0;
        p.pitch = view.1;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FONT, 12))
        .max_light_lines(3)
        .draw()
        .map_err(err)?;
    // each name beside the edge that carries its axis's ticks, beyond the tick labels (seen
    // from this side, yaw −0.6: x along the front-right bottom edge, the depth along the
    // front-left one, the vertical up the right edge)
    let mid = |r: &Range<f64>| 0.5 * (r.start + r.end);
    let at = [
        ((mid(&r[0]), r[1].start, r[2].end), (30, 40)),
        ((r[0].end, r[1].end, r[2].end), (10, -30)),
        ((r[0].start, r[1].start, mid(&r[2])), (-90, 40)),
    ];
    for (t, (p, off)) in names.into_iter().zip(at) {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(p) + Text::new(t.to_string(), off, (FONT, 15)),
            ))
            .map_err(err)?;
    }
    Ok(chart)
}

/// A black dot labelled "start" at `at`.
pub(crate) fn mark_start<DB: DrawingBackend>(
    chart: &mut Chart3<'_, DB>,
    at: (f64, f64, f64),
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(at)
                + Circle::new((0, 0), 5, BLACK.filled())
                + Text::new("start", (8, -8), (FONT, 14)),
        ))
        .map_err(err)?;
    Ok(())
}

/// The 3-D projection of Fig. 4: the reference and each run's path over the inclined plane.
pub(crate) fn draw_3d<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    runs: &[&Series],
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, title_font(title))).map_err(err)?;
    // plotters' vertical axis is the plane's z; the plane z = 0 is in the picture
    let view = |p: &[f64; 3]| [p[0], p[2], p[1]];
    let all = runs
        .iter()
        .flat_map(|s| s.path().iter().flat_map(|(x, xd)| [view(x), view(xd)]))
        .chain(
            runs.first()
                .and_then(|s| s.path().first())
                .map(|(x, _)| [x[0], 0.0, x[1]]),
        );
    let r = ranges(all, false)?;
    let mut chart = chart_3d(&root, &r, ["x (m)", "z (m)", "y (m)"], ASIDE)?;
    // the inclined plane (the skin), z = 0 of the plane frame, under the path
    let (xr, zr) = (r[0].clone(), r[2].clone());
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![
                (xr.start, 0.0, zr.start),
                (xr.end, 0.0, zr.start),
                (xr.end, 0.0, zr.end),
                (xr.start, 0.0, zr.end),
            ],
            C_SKIN.mix(0.35).filled(),
        )))
        .map_err(err)?
        .label("the inclined plane z = 0 (the skin)")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], C_SKIN.mix(0.6).filled()));
    let first = runs
        .first()
        .ok_or_else(|| crate::error::error!("no data"))?;
    if let Some((_, p)) = first.path().first() {
        mark_start(&mut chart, (p[0], p[2], p[1]))?;
    }
    chart
        .draw_series(LineSeries::new(
            first.path().iter().map(|(_, p)| (p[0], p[2], p[1])),
            ShapeStyle::from(&C_REF).stroke_width(2),
        ))
        .map_err(err)?
        .label("reference x_d")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], C_REF));
    for s in runs {
        let c = controller_colour(&s.controller);
        chart
            .draw_series(LineSeries::new(
                s.path().iter().map(|(p, _)| (p[0], p[2], p[1])),
                ShapeStyle::from(&c).stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("actual x ({})", printable(&s.controller)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The world point of the skin point (s m, φ °) on `f` (skinbot-core's geometry, MODEL.md
/// section 10), in plotters' (x, vertical, depth) order: (X, Z, Y), crown up.
fn skin(f: &Fuselage<f64>, (s, phi_deg): (f64, f64)) -> (f64, f64, f64) {
    let p = f.point(&SkinPoint {
        s,
        phi: phi_deg.to_radians(),
    });
    (p.x, p.z, p.y)
}

/// A patch of skin: (s0, s1) m along the axis and (φ0, φ1) ° round it.
type Patch = ((f64, f64), (f64, f64));

/// The patch of skin the walk `runs` covers, and a margin round it.
fn walk_patch(runs: &[WalkRows]) -> crate::Result<Patch> {
    let feet = runs.iter().flat_map(|w| {
        w.rows.iter().flat_map(|r| {
            [Some(r.holder), Some(r.target), r.end]
                .into_iter()
                .flatten()
        })
    });
    let (mut s0, mut s1, mut p0, mut p1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (s, p) in feet {
        (s0, s1, p0, p1) = (s0.min(s), s1.max(s), p0.min(p), p1.max(p));
    }
    if !(s0.is_finite() && p0.is_finite()) {
        return Err(crate::error::error!("no finite foothold to draw"));
    }
    Ok((
        (s0 - 0.25, s1 + 0.25),
        ((p0 - 15.0).max(-179.0), (p1 + 15.0).min(179.0)),
    ))
}

/// The lines of `f`'s skin over a patch: arcs round it at six stations (the rings), and
/// lines along it every 10°.
fn skin_lines(f: &Fuselage<f64>, ((s0, s1), (p0, p1)): Patch) -> [Vec<Vec<(f64, f64, f64)>>; 2] {
    let arc = |s: f64| -> Vec<(f64, f64, f64)> {
        (0..=60)
            .map(|k| skin(f, (s, p0 + (p1 - p0) * f64::from(k) / 60.0)))
            .collect()
    };
    let rings = (0..6)
        .map(|k| arc(s0 + (s1 - s0) * f64::from(k) / 5.0))
        .collect();
    let lines = (((p0 / 10.0).ceil() as i32)..=((p1 / 10.0).floor() as i32))
        .map(|k| {
            vec![
                skin(f, (s0, f64::from(k) * 10.0)),
                skin(f, (s1, f64::from(k) * 10.0)),
            ]
        })
        .collect();
    [rings, lines]
}

/// A walk in 3-D: the fuselage's skin around the path (lines along it every 10°, rings at
/// six stations), the planned footholds, each frame's landed footholds, and the start.
pub(crate) fn draw_walk_3d<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    runs: &[WalkRows],
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, title_font(title))).map_err(err)?;
    let first = runs
        .first()
        .ok_or_else(|| crate::error::error!("no walk to draw"))?;
    let radius = first.radius;
    let fuselage =
        Fuselage::try_new(radius).map_err(|e| crate::error::error!("the walk's fuselage: {e}"))?;
    let skin = |q: (f64, f64)| skin(&fuselage, q);
    let [rings, lines] = skin_lines(&fuselage, walk_patch(runs)?);
    let r = ranges(rings.iter().flatten().map(|p| [p.0, p.1, p.2]), true)?;
    let mut chart = chart_3d(&root, &r, ["X (m)", "Z (m)", "Y (m)"], ASIDE)?;
    let skin_style = ShapeStyle::from(&C_SKIN).stroke_width(1);
    chart
        .draw_series(
            rings
                .into_iter()
                .chain(lines)
                .map(|l| PathElement::new(l, skin_style)),
        )
        .map_err(err)?
        .label(format!("the fuselage's skin, R = {radius} m"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], skin_style));
    if let Some(r0) = first.rows.first() {
        mark_start(&mut chart, skin(r0.holder))?;
    }
    let planned: Vec<(f64, f64, f64)> = first.rows.iter().map(|r| skin(r.target)).collect();
    chart
        .draw_series(LineSeries::new(
            planned.iter().copied(),
            ShapeStyle::from(&C_REF).stroke_width(1),
        ))
        .map_err(err)?
        .label("planned footholds")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], C_REF));
    draw_landed(&mut chart, runs, &fuselage)?;
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Each frame's landed footholds of every run in `runs` on `f`, as lines with a dot at each
/// (a second run's in lighter shades, and named by its controller).
fn draw_landed<DB: DrawingBackend>(
    chart: &mut Chart3<'_, DB>,
    runs: &[WalkRows],
    f: &Fuselage<f64>,
) -> crate::Result<()>
where
    DB::ErrorType: 'static,
{
    for (w, colours) in runs.iter().zip(C_FRAMES) {
        let who = if runs.len() > 1 {
            format!(" ({})", printable(&w.controller))
        } else {
            String::new()
        };
        for (frame, c) in ["inner", "outer"].into_iter().zip(colours) {
            let pts: Vec<(f64, f64, f64)> =
                w.footholds_deg(frame).iter().map(|q| skin(f, *q)).collect();
            let style = ShapeStyle::from(&c).stroke_width(2);
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), style).point_size(3))
                .map_err(err)?
                .label(format!("{frame} frame's footholds{who}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
    }
    Ok(())
}

/// Writes Fig. 4 in 3-D (`runs` over their reference) as `dir/name.svg` and `.png`.
pub(crate) fn write_3d(
    dir: &Path,
    name: &str,
    title: &str,
    runs: &[&Series],
) -> crate::Result<Vec<PathBuf>> {
    write_svg_png(dir, name, |area| draw_3d(area, title, runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Plotters' vertical axis is the world's Z (up): the crown is at the top, the side at
    /// mid-height, out along +Y.
    #[test]
    fn the_crown_is_up_and_the_side_is_out() {
        let f = Fuselage::try_new(2.0).unwrap();
        let near = |a: (f64, f64, f64), b: (f64, f64, f64)| {
            (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9 && (a.2 - b.2).abs() < 1e-9
        };
        assert!(near(skin(&f, (0.5, 0.0)), (0.5, 2.0, 0.0)));
        assert!(near(skin(&f, (1.5, 90.0)), (1.5, 0.0, 2.0)));
        assert!(near(skin(&f, (0.0, -90.0)), (0.0, 0.0, -2.0)));
    }

    /// A cubic box gives every axis the same span, centred on the data.
    #[test]
    fn a_cubic_box_is_centred_and_equal() {
        let r = ranges([[0.0, 0.0, 0.0], [4.0, 1.0, 2.0]].into_iter(), true).unwrap();
        let spans: Vec<f64> = r.iter().map(|r| r.end - r.start).collect();
        assert!((spans[0] - spans[1]).abs() < 1e-12 && (spans[1] - spans[2]).abs() < 1e-12);
        assert!(((r[1].start + r[1].end) / 2.0 - 0.5).abs() < 1e-12);
        assert!(spans[0] >= 4.0);
    }
}
