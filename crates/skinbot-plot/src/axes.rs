//! The parts of a panel's layout: tick labels in plain decimals, the legend's corner, and
//! lines cut at the panel's edges.

use plotters::prelude::SeriesLabelPosition;

/// Decimals for the tick labels of an axis over `range` with about `ticks` ticks: enough to
/// tell neighbouring ticks apart, in plain decimals (no scientific notation).
pub(crate) fn decimals(range: &std::ops::Range<f64>, ticks: usize) -> usize {
    let step = (range.end - range.start).abs() / ticks.max(1) as f64;
    if !(step.is_finite() && step > 0.0) {
        return 3;
    }
    (-step.log10().floor()).clamp(0.0, 9.0) as usize
}

/// A tick label in plain decimals (`-0.0` shown as `0`).
pub(crate) fn tick(v: f64, decimals: usize) -> String {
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

/// A legend's size: its entries, the longest label's characters, and the chart's plotting
/// area in px.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LegendSize {
    pub(crate) entries: usize,
    pub(crate) chars: usize,
    pub(crate) plot_px: (u32, u32),
}

impl LegendSize {
    /// The legend of `labels` (the empty ones have no entry) over a plotting area of
    /// `plot_px`.
    pub(crate) fn of<'a>(labels: impl Iterator<Item = &'a str>, plot_px: (u32, u32)) -> Self {
        let (mut entries, mut chars) = (0, 0);
        for l in labels.filter(|l| !l.is_empty()) {
            entries += 1;
            chars = chars.max(l.chars().count());
        }
        Self {
            entries,
            chars,
            plot_px,
        }
    }
}

/// The legend box's share of the plotting area, with the gap to its edge: in the figures'
/// 13 px font (as plotters draws it), 17 px an entry and 12 px more, and 7 px a character
/// and 45 px for the sample line and the padding (a little over what it measures).
fn legend_box(l: LegendSize) -> (f64, f64) {
    let (w, h) = (f64::from(l.plot_px.0.max(1)), f64::from(l.plot_px.1.max(1)));
    let bw = 7.0 * l.chars as f64 + 45.0 + 6.0;
    let bh = 17.0 * l.entries as f64 + 12.0 + 6.0;
    ((bw / w).min(0.9), (bh / h).min(0.9))
}

const CORNERS: [SeriesLabelPosition; 4] = [
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::LowerLeft,
];

/// How many of `points` each corner's legend box covers (upper right, upper left, lower
/// right, lower left).
fn corner_counts<'a>(
    points: impl Iterator<Item = &'a (f64, f64)>,
    x: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
    legend: LegendSize,
) -> [usize; 4] {
    let (w, h) = legend_box(legend);
    let mut counts = [0usize; 4];
    for (px, py) in points {
        let u = (px - x.start) / (x.end - x.start);
        let v = (py - y.start) / (y.end - y.start);
        let (right, left, top, bottom) = (u > 1.0 - w, u < w, v > 1.0 - h, v < h);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    counts
}

/// Where the legend goes and the y range that makes room for it: the free corner when one
/// covers none of `points`; when every corner covers some, the range grows upward until the
/// band under the upper corners is empty, so the legend sits above the data, never on it.
pub(crate) fn legend_room(
    points: &[(f64, f64)],
    x: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
    legend: LegendSize,
) -> (SeriesLabelPosition, std::ops::Range<f64>) {
    let counts = corner_counts(points.iter(), x, y, legend);
    if let Some(i) = (0..4).find(|i| counts[*i] == 0) {
        return (CORNERS[i].clone(), y.clone());
    }
    let (_, h) = legend_box(legend);
    let grown = y.start..y.start + (y.end - y.start) / (1.0 - h);
    (SeriesLabelPosition::UpperRight, grown)
}

/// `points` cut to lo ≤ y ≤ hi: the runs inside, with the crossing points where a segment
/// leaves or enters the band.
pub(crate) fn clip_y(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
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

/// [lo, hi] widened by `frac` of its span, and by enough to be a range f64 can resolve when
/// the data is flat (lo = hi) or far from 0; `None` when there is no finite data.
pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> Option<std::ops::Range<f64>> {
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return None;
    }
    // flat data (a constant) gets 5 % of its value either side, so that it reads as flat
    // rather than as variation in the sixth digit
    let flat = hi - lo <= lo.abs().max(hi.abs()) * 1e-9;
    let pad = if flat {
        (lo.abs().max(hi.abs()) * 0.05).max(1e-3)
    } else {
        ((hi - lo) * frac)
            .max(lo.abs().max(hi.abs()) * 1e-6)
            .max(1e-9)
    };
    let (a, b) = (lo - pad, hi + pad);
    (a.is_finite() && b.is_finite() && a < b).then_some(a..b)
}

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

    /// A legend of `n` entries of 20 characters over a 900 × 300 px plotting area: 0.2 of
    /// its width, and (17 n + 18) / 300 of its height.
    fn size(n: usize) -> LegendSize {
        LegendSize {
            entries: n,
            chars: 20,
            plot_px: (900, 300),
        }
    }

    /// The box is measured in px: a short panel gives it more of its height.
    #[test]
    fn the_legend_box_is_its_size_in_pixels() {
        let (w, h) = legend_box(size(3));
        assert!((w - (7.0 * 20.0 + 51.0) / 900.0).abs() < 1e-12);
        assert!((h - 69.0 / 300.0).abs() < 1e-12);
        let short = LegendSize {
            plot_px: (900, 150),
            ..size(3)
        };
        assert!((legend_box(short).1 - 2.0 * h).abs() < 1e-12);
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
        let (c, _) = legend_room(&pts, &x, &y, size(2));
        assert!(matches!(c, SeriesLabelPosition::LowerRight), "{c:?}");
        // a flat line at the top: a lower corner
        let top: Vec<(f64, f64)> = (0..100).map(|i| (i as f64 / 10.0, 9.0)).collect();
        let (c, _) = legend_room(&top, &x, &y, size(3));
        assert!(
            matches!(
                c,
                SeriesLabelPosition::LowerRight | SeriesLabelPosition::LowerLeft
            ),
            "{c:?}"
        );
        // nothing anywhere: the usual upper right
        let (c, _) = legend_room(&[], &x, &y, size(1));
        assert!(matches!(c, SeriesLabelPosition::UpperRight), "{c:?}");
    }

    /// Data in every corner: the range grows so that the upper band is empty, and the
    /// legend goes there; with a corner free, the range is left alone.
    #[test]
    fn a_full_panel_grows_room_for_its_legend() {
        let (x, y) = (0.0..10.0, 0.0..10.0);
        let grid: Vec<(f64, f64)> = (0..100)
            .map(|i| ((i % 10) as f64 + 0.5, (i / 10) as f64 + 0.5))
            .collect();
        let (c, grown) = legend_room(&grid, &x, &y, size(3));
        assert!(matches!(c, SeriesLabelPosition::UpperRight), "{c:?}");
        assert!(grown.start == 0.0 && grown.end > 10.0);
        assert_eq!(
            corner_counts(grid.iter(), &x, &grown, size(3))[0],
            0,
            "{grown:?}"
        );
        let some: Vec<(f64, f64)> = grid.iter().filter(|p| p.0 < 5.0).copied().collect();
        let (c, same) = legend_room(&some, &x, &y, size(3));
        assert!(matches!(c, SeriesLabelPosition::UpperRight), "{c:?}");
        assert_eq!(same, y);
    }
}
