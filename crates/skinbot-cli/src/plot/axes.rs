//! The parts of a panel's layout: tick labels in plain decimals, the legend's corner, and
//! lines cut at the panel's edges.

use plotters::prelude::SeriesLabelPosition;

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
