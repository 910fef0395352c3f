//! A figure checked as a reader sees it, for every test that draws figures: the SVG parsed
//! as XML (the title is there, nothing of a series is drawn outside its chart's frame, no
//! tick label is in scientific notation, every axis is labelled with a unit) and the PNG
//! decoded at the promised size (2× the SVG's, for print) and not blank.

use std::path::Path;

/// The SVG canvas, px.
pub const SVG_SIZE: (f64, f64) = (1000.0, 900.0);
/// The PNG's, px: twice as wide and high as the SVG.
pub const PNG_SIZE: (u32, u32) = (2000, 1800);

/// The units an axis label may give, in parentheses (docs/scenario.md's, and the words for
/// quantities without one).
const UNITS: &[&str] = &[
    "s",
    "Hz",
    "rad/s",
    "m/s²",
    "m",
    "mm",
    "N",
    "N·m",
    "kg",
    "1/s",
    "N·s/m",
    "°",
    "factor",
    "count",
    "index",
    "dimensionless",
];

/// What kind of figure: stacked or single 2-D charts, or one 3-D view.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    /// Stacked or single 2-D charts, each in a frame.
    Charts,
    /// One 3-D view.
    ThreeD,
}

/// A chart's frame (its plotting area), px.
#[derive(Clone, Copy, Debug)]
struct Frame {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Frame {
    /// The box of a `<rect>`.
    fn of_rect(n: roxmltree::Node<'_, '_>) -> Self {
        let (x, y) = (num(n, "x"), num(n, "y"));
        Frame {
            x0: x,
            y0: y,
            x1: x + num(n, "width"),
            y1: y + num(n, "height"),
        }
    }

    /// Whether (x, y) is inside, with `tol` px for the stroke.
    fn holds(&self, (x, y): (f64, f64), tol: f64) -> bool {
        x >= self.x0 - tol && x <= self.x1 + tol && y >= self.y0 - tol && y <= self.y1 + tol
    }
}

fn num(n: roxmltree::Node<'_, '_>, attr: &str) -> f64 {
    n.attribute(attr)
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("<{}> without a numeric {attr}", n.tag_name().name()))
}

fn points(s: &str) -> Vec<(f64, f64)> {
    s.split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// The colour an element is drawn in, when it is a series' (not black, white or none: the
/// axes, ticks, frame, grid and backgrounds are black or white; nor the legend's grey border).
fn series_colour(n: roxmltree::Node<'_, '_>) -> Option<String> {
    ["stroke", "fill"].into_iter().find_map(|a| {
        let c = n.attribute(a)?.to_ascii_uppercase();
        (c != "NONE" && c != "#000000" && c != "#FFFFFF" && c != "#787878").then_some(c)
    })
}

/// Whether `label` names a unit: one of its parenthesised groups starts with a known unit.
fn has_unit(label: &str) -> bool {
    label.split('(').skip(1).any(|g| {
        let inner = g.split(')').next().unwrap_or("");
        let first = inner.split([',', ';']).next().unwrap_or("").trim();
        UNITS.contains(&first)
    })
}

/// Whether `t` has a number with an exponent in it ("5.000e-3").
fn scientific(t: &str) -> bool {
    t.split(|c: char| c.is_whitespace() || c == '(' || c == ')')
        .any(|w| {
            let w = w.trim_start_matches(['-', '+', '−']);
            w.starts_with(|c: char| c.is_ascii_digit())
                && w.contains(['e', 'E'])
                && w.replace(['e', 'E', '.', '-', '+', '−'], "")
                    .chars()
                    .all(|c| c.is_ascii_digit())
        })
}

/// Every `<text>` of `doc` with its words, trimmed.
fn texts_of<'a, 'i>(doc: &'a roxmltree::Document<'i>) -> Vec<(roxmltree::Node<'a, 'i>, String)> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let t: String = n
                .descendants()
                .filter(|c| c.is_text())
                .filter_map(|c| c.text())
                .collect();
            (n, t.trim().to_string())
        })
        .collect()
}

/// Checks the SVG at `p` and returns its text.
pub fn check_svg(p: &Path, title: &str, kind: Kind) -> String {
    let shown = p.display();
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{shown}: {e}"));
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{shown}: not XML: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        (num(root, "width"), num(root, "height")),
        SVG_SIZE,
        "{shown}: the canvas"
    );
    let texts = texts_of(&doc);
    // the title is the largest text, and says `title`
    let size = |n: &roxmltree::Node<'_, '_>| {
        n.attribute("font-size")
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    let heading = texts
        .iter()
        .max_by(|a, b| size(&a.0).total_cmp(&size(&b.0)))
        .map(|(_, t)| t.as_str())
        .unwrap_or("");
    assert!(
        heading.contains(title),
        "{shown}: the title {heading:?} does not say {title:?}"
    );
    for (_, t) in &texts {
        assert!(
            !scientific(t),
            "{shown}: a label in scientific notation: {t:?}"
        );
    }
    if kind == Kind::ThreeD {
        // each axis named, with its unit, and the start marked
        for axis in ['x', 'y', 'z'] {
            assert!(
                texts.iter().any(|(_, t)| {
                    t.to_lowercase().starts_with(&format!("{axis} (")) && has_unit(t)
                }),
                "{shown}: the 3-D view does not name its {axis} axis with a unit"
            );
        }
        assert!(
            texts.iter().any(|(_, t)| t == "start"),
            "{shown}: the 3-D view does not mark the start"
        );
        return text;
    }
    let frames: Vec<Frame> = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("rect")
                && n.attribute("fill") == Some("none")
                && n.attribute("stroke") == Some("#000000")
        })
        .map(Frame::of_rect)
        .collect();
    assert!(!frames.is_empty(), "{shown}: no chart frame");
    // every drawn point of a series is inside the frame its first point is in
    let mut drawn = 0;
    for n in doc.descendants().filter(|n| n.is_element()) {
        let Some(colour) = series_colour(n) else {
            continue;
        };
        let pts = match n.tag_name().name() {
            "polyline" | "polygon" => points(n.attribute("points").unwrap_or("")),
            "line" => vec![(num(n, "x1"), num(n, "y1")), (num(n, "x2"), num(n, "y2"))],
            "circle" => vec![(num(n, "cx"), num(n, "cy"))],
            "rect" => {
                let (x, y) = (num(n, "x"), num(n, "y"));
                vec![(x, y), (x + num(n, "width"), y + num(n, "height"))]
            }
            _ => continue,
        };
        let Some(first) = pts.first() else { continue };
        let f = frames
            .iter()
            .find(|f| f.holds(*first, 1.5))
            .unwrap_or_else(|| {
                panic!("{shown}: a {colour} series starts at {first:?}, outside every chart")
            });
        if let Some(out) = pts.iter().find(|q| !f.holds(**q, 1.5)) {
            panic!("{shown}: a {colour} series leaves its chart {f:?} at {out:?}");
        }
        drawn += 1;
    }
    assert!(drawn > 0, "{shown}: no series drawn");
    // every chart: a y label to its left and an x label under it, each with a unit
    for f in &frames {
        let y_label = texts.iter().find(|(n, t)| {
            n.attribute("transform")
                .is_some_and(|r| r.starts_with("rotate(270"))
                && num(*n, "x") < f.x0
                && (f.y0..=f.y1).contains(&num(*n, "y"))
                && !t.is_empty()
        });
        let y_label = y_label.unwrap_or_else(|| panic!("{shown}: the chart {f:?} has no y label"));
        assert!(
            has_unit(&y_label.1),
            "{shown}: the y label {:?} names no unit (one of {UNITS:?})",
            y_label.1
        );
        let x_label = texts.iter().find(|(n, t)| {
            let (x, y) = (num(*n, "x"), num(*n, "y"));
            y > f.y1 && y < f.y1 + 60.0 && x > f.x0 && x < f.x1 && t.contains('(')
        });
        let x_label = x_label.unwrap_or_else(|| panic!("{shown}: the chart {f:?} has no x label"));
        assert!(
            has_unit(&x_label.1),
            "{shown}: the x label {:?} names no unit (one of {UNITS:?})",
            x_label.1
        );
    }
    text
}

/// Asserts that no legend of the SVG `text` (`shown` in messages) lies on the data: no vertex
/// of a series' line (three points or more: a limit line has two, as has each dash) is inside
/// a legend's box, but the legend's own sample lines.
pub fn assert_legends_clear(text: &str, shown: &str) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let legends: Vec<Frame> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("stroke") == Some("#787878"))
        .map(Frame::of_rect)
        .collect();
    assert!(!legends.is_empty(), "{shown}: no legend");
    for n in doc.descendants().filter(|n| n.has_tag_name("polyline")) {
        if series_colour(n).is_none() {
            continue;
        }
        let pts = points(n.attribute("points").unwrap_or(""));
        if pts.len() < 3 {
            continue;
        }
        for l in &legends {
            if pts.iter().all(|p| l.holds(*p, 0.0)) {
                continue; // the legend's own sample
            }
            if let Some(p) = pts.iter().find(|p| l.holds(**p, -1.0)) {
                panic!("{shown}: the legend {l:?} covers the data at {p:?}");
            }
        }
    }
}

/// The numeric text (a tick label) nearest to the text `label` in the SVG `svg`: what a
/// reader takes for that axis's values.
pub fn tick_nearest(svg: &str, label: &str) -> f64 {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let texts: Vec<(f64, f64, String)> = texts_of(&doc)
        .into_iter()
        .map(|(n, t)| (num(n, "x"), num(n, "y"), t))
        .collect();
    let (lx, ly, _) = texts
        .iter()
        .find(|(_, _, t)| t == label)
        .unwrap_or_else(|| panic!("no text {label:?}"));
    texts
        .iter()
        .filter_map(|(x, y, t)| {
            Some((
                t.replace('−', "-").parse::<f64>().ok()?,
                (x - lx).hypot(y - ly),
            ))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(v, _)| v)
        .unwrap_or_else(|| panic!("no tick near {label:?}"))
}

/// Checks the PNG at `p`: it decodes at [`PNG_SIZE`] and is not blank.
pub fn check_png(p: &Path) {
    let (info, buf) = decode_png(p);
    assert_eq!(
        (info.0, info.1),
        PNG_SIZE,
        "{}: the PNG's size",
        p.display()
    );
    // more than 20 colours (the search stops at the 21st: a figure has thousands)
    let mut distinct: Vec<&[u8]> = Vec::new();
    for px in buf.chunks(info.2) {
        if !distinct.contains(&px) {
            distinct.push(px);
            if distinct.len() > 20 {
                break;
            }
        }
    }
    assert!(
        distinct.len() > 20,
        "{}: looks blank ({} colours)",
        p.display(),
        distinct.len()
    );
}

/// The PNG at `p` decoded: (width, height, bytes per pixel) and its pixels.
pub fn decode_png(p: &Path) -> ((u32, u32, usize), Vec<u8>) {
    let file = std::fs::File::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut dec = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", p.display()));
    let mut buf = vec![0; dec.output_buffer_size().expect("a PNG of a sane size")];
    let info = dec
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: does not decode: {e}", p.display()));
    buf.truncate(info.buffer_size());
    let px = info.line_size / info.width as usize;
    ((info.width, info.height, px), buf)
}

/// Checks `dir/name.svg` and `dir/name.png`; returns the SVG's text.
pub fn check_figure(dir: &Path, name: &str, title: &str, kind: Kind) -> String {
    let svg = check_svg(&dir.join(format!("{name}.svg")), title, kind);
    check_png(&dir.join(format!("{name}.png")));
    svg
}

#[test]
fn units_and_exponents_are_recognised() {
    assert!(has_unit("time t (s)"));
    assert!(has_unit("τr (rotation) (N·m), SMC clipped"));
    assert!(has_unit(
        "adhesion margin (dimensionless; ≤ 0: the cups let go)"
    ));
    assert!(!has_unit("runs"));
    assert!(!has_unit("τr (rotation)"));
    assert!(scientific("5.000e-3") && scientific("-3e1") && scientific("5e−3"));
    assert!(!scientific("e1 x (mm)") && !scientific("0.005"));
}
