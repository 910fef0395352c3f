//! The figures' text as glyph outlines, for the PNG: every `<text>` element plotters writes
//! becomes a `<path>` of the bundled DejaVu Sans glyphs, laid out as an SVG renderer lays out
//! one line of text (advances and the font's kerning, `text-anchor`, `dy` in `em` or `ex`,
//! the element's `transform`, `fill` and `opacity`). The rasteriser then draws paths only, so
//! it needs no font machinery of its own (no shaping engine, no font database), and the PNG
//! is the same on every machine.
//!
//! The SVG file keeps its `<text>` elements (selectable, searchable); only the PNG is drawn
//! from the outlines. Text is left to right in one font: what plotters writes for the
//! figures' titles, ticks, axis names and legends.

use std::fmt::Write as _;
use std::sync::LazyLock;

use ab_glyph::{Font, FontRef, GlyphId, Outline, OutlineCurve};

/// The bundled font, parsed once.
static FONT: LazyLock<Option<FontRef<'static>>> =
    LazyLock::new(|| FontRef::try_from_slice(dejavu::sans::regular()).ok());

/// `svg` with each `<text …>content</text>` replaced by a `<path>` of its glyphs.
pub(crate) fn outline_text(svg: &str) -> crate::Result<String> {
    let font = FONT
        .as_ref()
        .ok_or_else(|| crate::error::error!("the bundled DejaVu Sans does not parse"))?;
    let mut out = String::with_capacity(svg.len() * 2);
    let mut rest = svg;
    while let Some(start) = rest.find("<text") {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        let open_end = tail
            .find('>')
            .ok_or_else(|| crate::error::error!("a <text> element is not closed"))?;
        let close = tail
            .find("</text>")
            .ok_or_else(|| crate::error::error!("a <text> element has no </text>"))?;
        if close < open_end {
            crate::error::bail!("a <text> element is malformed");
        }
        let attrs = attributes(&tail["<text".len()..open_end])?;
        let content = collapse_whitespace(&unescape(&tail[open_end + 1..close])?);
        text_path(font, &attrs, &content, &mut out)?;
        rest = &tail[close + "</text>".len()..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The `name="value"` pairs of an opening tag (values unescaped).
fn attributes(tag: &str) -> crate::Result<Vec<(&str, String)>> {
    let mut out = Vec::new();
    let mut rest = tag.trim_start();
    while !rest.is_empty() {
        let eq = rest
            .find('=')
            .ok_or_else(|| crate::error::error!("an attribute without a value in <text{tag}>"))?;
        let name = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let quote = after
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or_else(|| crate::error::error!("attribute {name} is not quoted"))?;
        let end = after[1..]
            .find(quote)
            .ok_or_else(|| crate::error::error!("attribute {name} is not closed"))?;
        out.push((name, unescape(&after[1..1 + end])?));
        rest = after[end + 2..].trim_start();
    }
    Ok(out)
}

/// XML character data with its five named entities and numeric references resolved.
fn unescape(s: &str) -> crate::Result<String> {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        let semi = rest[amp..]
            .find(';')
            .ok_or_else(|| crate::error::error!("an unterminated entity in {s:?}"))?;
        let entity = &rest[amp + 1..amp + semi];
        let c = match entity {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = entity.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else {
                    entity.strip_prefix('#').and_then(|d| d.parse().ok())
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| crate::error::error!("an unknown entity &{entity}; in {s:?}"))?
            }
        };
        out.push(c);
        rest = &rest[amp + semi + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// XML's default whitespace handling, as an SVG renderer applies it to a text element:
/// line breaks and tabs become spaces, runs of spaces one, and the ends are trimmed.
fn collapse_whitespace(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for word in s.split([' ', '\n', '\r', '\t']).filter(|w| !w.is_empty()) {
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(word);
    }
    out
}

/// A length of `dy`: a number of px, or of `em` (the font size) or `ex` (half of it, as
/// resvg takes it).
fn length(v: &str, font_size: f32) -> crate::Result<f32> {
    let (num, unit) = if let Some(n) = v.strip_suffix("em") {
        (n, font_size)
    } else if let Some(n) = v.strip_suffix("ex") {
        (n, font_size / 2.0)
    } else {
        (v.strip_suffix("px").unwrap_or(v), 1.0)
    };
    let n: f32 = num
        .trim()
        .parse()
        .map_err(|e| crate::error::error!("the length {v:?} is not a number: {e}"))?;
    Ok(n * unit)
}

/// Appends the `<path>` of one text element to `out` (nothing for empty text).
fn text_path(
    font: &FontRef<'_>,
    attrs: &[(&str, String)],
    content: &str,
    out: &mut String,
) -> crate::Result<()> {
    let get = |name: &str| attrs.iter().find(|(n, _)| *n == name).map(|(_, v)| v);
    let num = |name: &str| -> crate::Result<f32> {
        get(name).map_or(Ok(0.0), |v| {
            v.trim()
                .parse()
                .map_err(|e| crate::error::error!("<text {name}={v:?}> is not a number: {e}"))
        })
    };
    let size = num("font-size")?;
    let (x, y) = (num("x")?, num("y")?);
    let dy = get("dy").map_or(Ok(0.0), |v| length(v, size))?;
    let upem = font.units_per_em().unwrap_or(2048.0);
    let k = size / upem;

    let (ids, pens, advance) = layout(font, content);
    let width = advance * k;
    let x0 = match get("text-anchor").map(String::as_str) {
        Some("middle") => x - width / 2.0,
        Some("end") => x - width,
        _ => x,
    };
    let baseline = y + dy;

    let mut d = String::new();
    for (id, pen) in ids.iter().zip(pens) {
        let Some(outline) = font.outline(*id) else {
            continue; // a space
        };
        glyph_path(&mut d, &outline, |p| {
            (x0 + (pen + p.x) * k, baseline - p.y * k)
        });
    }
    if d.is_empty() {
        return Ok(());
    }
    out.push_str("<path d=\"");
    out.push_str(&d);
    out.push('"');
    for name in ["fill", "opacity", "transform"] {
        if let Some(v) = get(name) {
            out.push_str(&format!(" {name}=\"{}\"", escape_attr(v)));
        }
    }
    out.push_str("/>");
    Ok(())
}

/// The glyphs of `content` in `font` and where each starts along the line, in font units
/// (the advances and the font's kerning between neighbours), and the line's advance.
fn layout(font: &FontRef<'_>, content: &str) -> (Vec<GlyphId>, Vec<f32>, f32) {
    let ids: Vec<GlyphId> = content.chars().map(|c| font.glyph_id(c)).collect();
    let mut pens = Vec::with_capacity(ids.len());
    let mut pen = 0.0f32;
    for (i, id) in ids.iter().enumerate() {
        if i > 0 {
            pen += font.kern_unscaled(ids[i - 1], *id);
        }
        pens.push(pen);
        pen += font.h_advance_unscaled(*id);
    }
    (ids, pens, pen)
}

/// Appends a glyph's `outline` to the path data `d`, its points placed on the figure by
/// `px`: a subpath per contour, each closed.
fn glyph_path(d: &mut String, outline: &Outline, px: impl Fn(ab_glyph::Point) -> (f32, f32)) {
    let mut last: Option<(f32, f32)> = None;
    for curve in &outline.curves {
        let (OutlineCurve::Line(a, _) | OutlineCurve::Quad(a, ..) | OutlineCurve::Cubic(a, ..)) =
            *curve;
        let start = px(a);
        if last != Some(start) {
            if last.is_some() {
                d.push('Z');
            }
            d.push('M');
            point(d, start);
        }
        let end = match *curve {
            OutlineCurve::Line(_, b) => {
                d.push('L');
                px(b)
            }
            OutlineCurve::Quad(_, b, c) => {
                d.push('Q');
                point(d, px(b));
                d.push(' ');
                px(c)
            }
            OutlineCurve::Cubic(_, b, c, e) => {
                d.push('C');
                point(d, px(b));
                d.push(' ');
                point(d, px(c));
                d.push(' ');
                px(e)
            }
        };
        point(d, end);
        last = Some(end);
    }
    if last.is_some() {
        d.push('Z');
    }
}

/// Appends `x y` with two decimals (a hundredth of a pixel).
fn point(d: &mut String, (x, y): (f32, f32)) {
    let _ = write!(d, "{x:.2} {y:.2}");
}

/// An attribute value as XML writes it.
fn escape_attr(v: &str) -> String {
    v.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use resvg::{tiny_skia, usvg};

    /// The ink (non-white pixels) of `svg` drawn on a 400 × 200 canvas: its bounding box
    /// (x0, y0, x1, y1) in px, or None when blank.
    fn ink(svg_body: &str) -> Option<(u32, u32, u32, u32)> {
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"400\" height=\"200\">{svg_body}</svg>"
        );
        let paths = outline_text(&svg).unwrap();
        assert!(!paths.contains("<text"), "{paths}");
        let tree = usvg::Tree::from_str(&paths, &usvg::Options::default()).unwrap();
        let mut pixmap = tiny_skia::Pixmap::new(400, 200).unwrap();
        pixmap.fill(tiny_skia::Color::WHITE);
        resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
        let mut bbox: Option<(u32, u32, u32, u32)> = None;
        for (i, p) in pixmap.pixels().iter().enumerate() {
            if p.red() < 128 {
                let (x, y) = (i as u32 % 400, i as u32 / 400);
                bbox = Some(match bbox {
                    None => (x, y, x, y),
                    Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
                });
            }
        }
        bbox
    }

    fn text(attrs: &str, content: &str) -> String {
        format!("<text font-size=\"40\" fill=\"#000000\" {attrs}>{content}\n</text>")
    }

    #[test]
    fn the_anchor_sets_where_the_ink_lies() {
        // DejaVu Sans "H": 1 505 units of advance of 2 048, its stems 201 units in
        let (a0, _, a1, _) = ink(&text("x=\"200\" y=\"100\" text-anchor=\"start\"", "H")).unwrap();
        let (m0, _, m1, _) = ink(&text("x=\"200\" y=\"100\" text-anchor=\"middle\"", "H")).unwrap();
        let (e0, _, e1, _) = ink(&text("x=\"200\" y=\"100\" text-anchor=\"end\"", "H")).unwrap();
        assert!((200..206).contains(&a0), "start: ink from {a0}");
        // H is symmetric: centred on x
        assert!(
            (i64::from(m0) + i64::from(m1) - 400).abs() <= 2,
            "middle: {m0}..{m1}"
        );
        assert!((190..200).contains(&e1), "end: ink to {e1}");
        assert_eq!(a1 - a0, e1 - e0, "the same glyph, moved");
    }

    #[test]
    fn the_baseline_is_y_plus_dy() {
        // "x" sits on the baseline, its top at the x-height (1 120 of 2 048 units)
        let (_, t0, _, b0) = ink(&text("x=\"50\" y=\"100\"", "x")).unwrap();
        assert!((99..=101).contains(&b0), "bottom of x at {b0}");
        assert!(
            (t0 as f32 - (100.0 - 40.0 * 1120.0 / 2048.0)).abs() <= 2.0,
            "{t0}"
        );
        // 0.5ex is a quarter of the size, 0.76em 0.76 of it
        let (_, _, _, b1) = ink(&text("x=\"50\" y=\"100\" dy=\"0.5ex\"", "x")).unwrap();
        let (_, _, _, b2) = ink(&text("x=\"50\" y=\"100\" dy=\"0.76em\"", "x")).unwrap();
        assert!((b1 as f32 - 110.0).abs() <= 1.0, "0.5ex: {b1}");
        assert!((b2 as f32 - 130.4).abs() <= 1.0, "0.76em: {b2}");
    }

    #[test]
    fn rotated_text_stands_up_and_entities_are_text() {
        let (x0, y0, x1, y1) = ink(&text(
            "x=\"100\" y=\"150\" transform=\"rotate(270, 100, 150)\"",
            "FORCE &amp; N",
        ))
        .unwrap();
        assert!(y1 - y0 > 3 * (x1 - x0), "{x0},{y0} {x1},{y1}");
        // the text reads upwards from (100, 150), its glyphs left of x = 100 (no descender)
        assert!(y1 <= 152 && x1 <= 101, "{x1},{y1}");
        // "&amp;" is one glyph, "&", not five: the width of "a&b" lies between "ab"'s
        // and "abab"'s
        let w = |s: &str| {
            let (a, _, b, _) = ink(&text("x=\"10\" y=\"100\"", s)).unwrap();
            b - a
        };
        assert!(w("a&amp;b") > w("ab") && w("a&amp;b") < w("abab"));
    }

    #[test]
    fn spaces_collapse_and_empty_text_draws_nothing() {
        assert_eq!(collapse_whitespace("  a \n b\t\tc \n"), "a b c");
        assert!(ink(&text("x=\"10\" y=\"100\"", "  \n")).is_none());
        assert!(outline_text("<text x=\"1\">a").is_err());
        assert!(unescape("&bogus;").is_err());
        assert_eq!(unescape("&#x3b1;&#946;&lt;").unwrap(), "αβ<");
    }
}
