//! One style for every figure: the colours of each controller and quantity, the canvas, and
//! the files (the SVG, and the PNG rasterised from it at [`PNG_SCALE`]× by resvg).
//!
//! A colour means one thing in every figure: the BLF-fuzzy controller is always orange and
//! the sliding mode always green (in Figs. 4-7 of one run, the actual trajectory takes its
//! controller's colour), the reference always blue, a limit (±b, a margin of 0) always a red
//! dashed line, and each frame of the robot keeps its colour in the walk's figures.

use crate::error::Context;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use resvg::{tiny_skia, usvg};

use skinbot_files::write_file;

/// The SVG canvas, px (the PNG is [`PNG_SCALE`] times as wide and high).
pub(crate) const W: u32 = 1000;
pub(crate) const H: u32 = 900;
/// The PNG's resolution relative to the SVG's pixel size: 2× for print.
pub(crate) const PNG_SCALE: u32 = 2;

/// The BLF-fuzzy backstepping controller.
pub(crate) const C_BLF: RGBColor = RGBColor(220, 90, 20);
/// The sliding-mode baseline.
pub(crate) const C_SMC: RGBColor = RGBColor(30, 150, 60);
/// A reference (x_d) or a true value (f) that an estimate follows.
pub(crate) const C_REF: RGBColor = RGBColor(30, 90, 220);
/// A limit: the barrier ±b, a margin or clearance of 0, a failed run.
pub(crate) const C_BOUND: RGBColor = RGBColor(200, 0, 0);
/// The x, y and z components when one panel shows all three.
pub(crate) const C_AXES: [RGBColor; 3] = [
    RGBColor(120, 50, 170),
    RGBColor(0, 140, 140),
    RGBColor(140, 90, 40),
];
/// The inner and outer frame of the robot (a second walk: lighter shades).
pub(crate) const C_FRAMES: [[RGBColor; 2]; 2] = [
    [RGBColor(170, 30, 120), RGBColor(60, 60, 60)],
    [RGBColor(230, 130, 190), RGBColor(160, 160, 160)],
];
/// A run that passed (completed, within ±b, attached).
pub(crate) const C_PASS: RGBColor = RGBColor(60, 60, 60);

/// The colour of the controller named `name` (as logs and tables name it).
pub(crate) fn controller_colour(name: &str) -> RGBColor {
    if name.starts_with("smc") || name.starts_with("sliding") {
        C_SMC
    } else {
        C_BLF
    }
}

/// The rasteriser's options: its defaults, since the figures reach it as paths only (their
/// text is outlined in the bundled DejaVu Sans first, so no font is looked up and a PNG is
/// the same on every machine).
static OPTIONS: LazyLock<usvg::Options<'static>> = LazyLock::new(usvg::Options::default);

/// `svg` (a figure of [`W`] × [`H`]) as a PNG [`PNG_SCALE`] times as large.
pub(crate) fn png_of_svg(svg: &str) -> crate::Result<Vec<u8>> {
    let paths = crate::glyphs::outline_text(svg)?;
    let tree = usvg::Tree::from_str(&paths, &OPTIONS)
        .map_err(|e| crate::error::error!("the figure's SVG does not parse: {e}"))?;
    let (w, h) = (W * PNG_SCALE, H * PNG_SCALE);
    let mut pixmap =
        tiny_skia::Pixmap::new(w, h).ok_or_else(|| crate::error::error!("no {w}×{h} canvas"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let k = PNG_SCALE as f32;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(k, k),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| crate::error::error!("cannot encode the PNG: {e}"))
}

/// Draws a figure with `draw` and writes it as `dir/name.svg` and `dir/name.png`, each
/// through a temporary file (nothing half-written is left).
pub(crate) fn write_svg_png(
    dir: &Path,
    name: &str,
    draw: impl FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> crate::Result<()>,
) -> crate::Result<Vec<PathBuf>> {
    let (svg_path, png_path) = (
        dir.join(format!("{name}.svg")),
        dir.join(format!("{name}.png")),
    );
    let mut svg = String::new();
    draw(SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area())
        .with_context(|| format!("cannot draw {}", svg_path.display()))?;
    let png = png_of_svg(&svg).with_context(|| format!("cannot draw {}", png_path.display()))?;
    Ok(vec![
        write_file(&svg_path, svg.as_bytes())?,
        write_file(&png_path, &png)?,
    ])
}

/// The legend's border: grey, so that the one black unfilled rectangle of a chart is its
/// frame.
const C_LEGEND: RGBColor = RGBColor(120, 120, 120);

/// Draws `chart`'s legend at `at`: on a nearly opaque white box, in the figures' font.
pub(crate) fn legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
) -> crate::Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(C_LEGEND)
        .label_font((crate::font::FONT, 13))
        .position(at)
        .draw()
        .map_err(crate::font::err)
}

/// Most characters of a name (a scenario's, a controller's) in a title.
const MAX_NAME: usize = 64;

/// `name` as a title may show it: no control, format (bidi overrides, zero widths) or
/// non-XML characters, at most [`MAX_NAME`] characters ("…" where cut).
pub(crate) fn printable(name: &str) -> String {
    let shown = |c: &char| {
        let u = u32::from(*c);
        !(c.is_control()
            || (0x200b..=0x200f).contains(&u)
            || (0x202a..=0x202e).contains(&u)
            || (0x2060..=0x206f).contains(&u)
            || u == 0xfeff
            || (0xfdd0..=0xfdef).contains(&u)
            || (u & 0xfffe) == 0xfffe)
    };
    let kept: Vec<char> = name.chars().filter(shown).collect();
    if kept.len() > MAX_NAME {
        kept[..MAX_NAME - 1].iter().chain(['…'].iter()).collect()
    } else {
        kept.into_iter().collect()
    }
}

/// The title's font size: 22 (plotters' units), smaller for a long title so that it fits
/// the canvas (DejaVu Sans averages 0.55 em a character; plotters draws at 0.8 of the size).
pub(crate) fn title_font(title: &str) -> u32 {
    let chars = title.chars().count().max(1) as f64;
    let fits = f64::from(W) * 0.94 / (0.55 * 0.8 * chars);
    fits.floor().clamp(10.0, 22.0) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_printable_and_bounded() {
        assert_eq!(printable("paper"), "paper");
        assert_eq!(printable("a\u{202e}b\u{200b}c\u{fffe}d\ne"), "abcde");
        let long = "x".repeat(100);
        let p = printable(&long);
        assert_eq!(p.chars().count(), MAX_NAME);
        assert!(p.ends_with('…'));
    }

    #[test]
    fn a_long_title_gets_a_smaller_font() {
        assert_eq!(title_font("Fig. 5"), 22);
        let long = "y".repeat(200);
        assert!(title_font(&long) < 22);
        // what it gives fits: 200 characters at 0.55 em of 0.8 × size
        assert!(200.0 * 0.55 * 0.8 * f64::from(title_font(&long)) <= f64::from(W));
    }
}
