//! The covering path (MODEL.md section 12): boustrophedon stripes along the axis, cut where a
//! foothold may not stand, joined by the cheapest transits on the cell grid, each move's
//! length weighted by 1 + κ max(0, m_ref − m_s)/m_ref of the cell it enters (m_ref = 1).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use skinbot_core::SkinPoint;

use super::{Grid, Inspection};
use crate::gait::wrap;

/// m_ref of the transit weight.
pub const MARGIN_REF: f64 = 1.0;

/// One walked interval of a stripe, as walked (from `s.0` to `s.1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stripe {
    /// The stripe's number, in the order walked (intervals of one stripe share it).
    pub number: usize,
    /// Its angle from the crown, rad.
    pub phi: f64,
    /// Where it starts and ends, m.
    pub s: (f64, f64),
}

/// The planned route: section 10's path, and what each of its segments is.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    /// The waypoints.
    pub path: Vec<SkinPoint<f64>>,
    /// For segment i (`path[i]` to `path[i + 1]`): the index in `stripes` of the interval it
    /// walks, or None for a transit.
    pub segments: Vec<Option<usize>>,
    /// The intervals walked, in order.
    pub stripes: Vec<Stripe>,
    /// Stripes planned (before the cuts).
    pub stripes_planned: usize,
    /// Their spacing d, m.
    pub spacing: f64,
    /// The path's length on the unrolled skin, m.
    pub length: f64,
}

/// The route over `grid` for `insp`, with intervals of at least `step` m and stripes at
/// least `gap` m apart where the sensor allows (the gait's frames pass each other at a
/// stripe's end no nearer than that). None when no stripe has an interval that long.
pub fn plan_route(grid: &Grid, insp: &Inspection, step: f64, gap: f64) -> Option<Route> {
    let w = insp.sensor_width;
    let r = grid.radius;
    let layout = layout(grid, insp, step, gap);
    let n = layout.len();
    let d = layout.iter().map(|x| x.1).fold(0.0, f64::max);
    let e = (0.25 * w * w - 0.25 * d.min(w).powi(2)).max(0.0).sqrt();
    let c_of = |k: usize| layout[k].0;
    // the order: from the stripe nearest the crown, round the ring (or across the range)
    let order: Vec<usize> = if grid.ring {
        let k0 = (0..n)
            .min_by(|a, b| {
                wrap(c_of(*a) / r)
                    .abs()
                    .total_cmp(&wrap(c_of(*b) / r).abs())
            })
            .unwrap_or(0);
        (0..n).map(|i| (k0 + i) % n).collect()
    } else if n > 0 && wrap(c_of(n - 1) / r).abs() < wrap(c_of(0) / r).abs() {
        (0..n).rev().collect()
    } else {
        (0..n).collect()
    };
    let (lo, hi) = (insp.s.0 + e, insp.s.1 - e);
    let mut route = Route {
        path: Vec::new(),
        segments: Vec::new(),
        stripes: Vec::new(),
        stripes_planned: n,
        spacing: d,
        length: 0.0,
    };
    for (number, k) in order.into_iter().enumerate() {
        let c = c_of(k);
        let mut runs = shifted_intervals(grid, c, 0.5 * layout[k].1, lo, hi, step);
        // boustrophedon: each stripe from the end nearer where the last one ended (they
        // alternate, and a stripe skipped for a keep-out does not turn the walk back on itself)
        let back = route
            .path
            .last()
            .is_some_and(|p| (p.s - hi).abs() < (p.s - lo).abs());
        runs.sort_by(|x, y| x.0.total_cmp(&y.0));
        if back {
            runs.reverse();
            for x in &mut runs {
                *x = (x.1, x.0, x.2);
            }
        }
        for (a, b, phi) in runs {
            let start = SkinPoint { s: a, phi };
            if let Some(last) = route.path.last().copied() {
                let transit = transit(grid, insp, &last, &start)?;
                for p in transit.into_iter().chain([start]) {
                    push(&mut route, p, None, r);
                }
            } else {
                route.path.push(start);
            }
            route.stripes.push(Stripe {
                number,
                phi,
                s: (a, b),
            });
            let index = route.stripes.len() - 1;
            push(&mut route, SkinPoint { s: b, phi }, Some(index), r);
        }
    }
    (!route.stripes.is_empty()).then_some(route)
}

/// The stripes' arc lengths c (increasing, from the range's start) and each one's spacing to
/// its neighbours. Evenly over the range (MODEL.md section 12) when every column has a
/// walkable interval; else over each run of columns that has one (the skin between keep-outs
/// that span the axis), the first and last stripe of a run on its edges, so that the skin
/// beside an impassable belt is seen from its edge. Where MODEL.md's count puts them nearer
/// than `gap` (the frames could not pass at a stripe's end): the most stripes at least `gap`
/// and at most the sensor's width w apart over the same range (the footprints still meet;
/// the overlap is then below the one asked for), or when no count fits, stripes exactly
/// `gap` apart centred on it, the edge ones a little beyond its ends.
fn layout(grid: &Grid, insp: &Inspection, step: f64, gap: f64) -> Vec<(f64, f64)> {
    let w = insp.sensor_width;
    let spacing = Spacing {
        pitch: w * (1.0 - insp.overlap),
        gap,
        w,
    };
    let pitch = spacing.pitch;
    let span = grid.nc as f64 * grid.dc;
    let e0 = (0.25 * w * w - 0.25 * pitch * pitch).max(0.0).sqrt();
    let (lo, hi) = (insp.s.0 + e0, insp.s.1 - e0);
    // walkable columns: those with an interval; a column all along which a foothold may stand
    // is full
    let (walkable, full): (Vec<bool>, Vec<bool>) = (0..grid.nc)
        .map(|j| {
            let runs = intervals(grid, grid.phi(j), lo, hi, step);
            let full = runs.len() == 1 && runs[0].0 <= lo + grid.ds && runs[0].1 >= hi - grid.ds;
            (!runs.is_empty(), full)
        })
        .unzip();
    if walkable.iter().all(|x| *x) || walkable.iter().all(|x| !*x) {
        return if grid.ring {
            spacing.even(grid.c0, span, true, true)
        } else if span <= w {
            vec![(grid.c0 + 0.5 * span, 0.0)]
        } else {
            spacing.even(grid.c0 + 0.5 * w, span - w, false, true)
        };
    }
    let mut out = spacing.over_runs(grid, &walkable, &full);
    out.sort_by(|x, y| {
        let key = |c: f64| (c - grid.c0).rem_euclid(if grid.ring { span } else { f64::INFINITY });
        key(x.0).total_cmp(&key(y.0))
    });
    out
}

/// How stripes are spaced: MODEL.md's pitch w (1 − o), the gap the gait needs between them,
/// and the sensor's width w, m.
struct Spacing {
    pitch: f64,
    gap: f64,
    w: f64,
}

impl Spacing {
    /// The stripes over `len` from `c0`, each with its spacing: over the whole target
    /// (`ring`, or its margin of w/2 walkable beyond the range: `beyond`), or over a run of
    /// walkable skin whose edges are its last walkable columns.
    fn even(&self, c0: f64, len: f64, ring: bool, beyond: bool) -> Vec<(f64, f64)> {
        let (pitch, gap, w) = (self.pitch, self.gap, self.w);
        // MODEL.md's count of spacings over `len`
        let n = ((len / pitch).ceil() as usize).max(1);
        if ring {
            // round the ring the spacing is len / n, and no nearer than the gait needs
            let n = if len / n as f64 >= gap {
                n
            } else {
                ((len / gap).floor() as usize).max(1)
            };
            let d = len / n as f64;
            return (0..n).map(|k| (c0 + (k as f64 + 0.5) * d, d)).collect();
        }
        if len <= 0.5 * pitch {
            return vec![(c0 + 0.5 * len, pitch)];
        }
        let d = len / n as f64;
        if d >= gap {
            return (0..=n).map(|k| (c0 + k as f64 * d, d)).collect();
        }
        // nearer than the frames can pass: the most spacings at least `gap` that still span
        // the range with footprints that meet (at most w apart) ...
        let m = (len / gap).floor() as usize;
        if m >= 1 && len / m as f64 <= w {
            let d = len / m as f64;
            return (0..=m).map(|k| (c0 + k as f64 * d, d)).collect();
        }
        // ... or, when none does, one more of exactly `gap`, centred: the edge stripes stand
        // less than gap / 2 beyond the range's ends (within the target, w / 2 beyond); in a
        // run, whose edges are the last walkable columns, the fewer, more than w apart
        if beyond || m == 0 {
            let m = m + 1;
            let start = c0 + 0.5 * (len - m as f64 * gap);
            (0..=m).map(|k| (start + k as f64 * gap, gap)).collect()
        } else {
            let d = len / m as f64;
            (0..=m).map(|k| (c0 + k as f64 * d, d)).collect()
        }
    }

    /// The stripes over each run of `walkable` columns (some, not all, are), unsorted; on the
    /// ring, the runs are taken from a blocked column so that none wraps.
    fn over_runs(&self, grid: &Grid, walkable: &[bool], full: &[bool]) -> Vec<(f64, f64)> {
        let nc = grid.nc;
        let first = if grid.ring {
            walkable.iter().position(|x| !*x).unwrap_or(0)
        } else {
            0
        };
        let mut out = Vec::new();
        let mut run: Option<(usize, usize)> = None;
        for k in 0..=nc {
            let j = first + k;
            let ok = k < nc && walkable[j % nc];
            match (ok, run) {
                (true, None) => run = Some((j, j)),
                (true, Some((a, _))) => run = Some((a, j)),
                (false, Some((a, b))) => {
                    // a run's edges are its outermost full columns (a stripe on a partly
                    // walkable one would lie nearer its neighbour than the gait can turn in); a
                    // run with no full column narrower than a stripe's pitch is no run: the
                    // neighbouring stripes' shifted intervals see what can be seen of it
                    let fulls: Vec<usize> = (a..=b).filter(|x| full[x % nc]).collect();
                    let (a, b) = match (fulls.first(), fulls.last()) {
                        (Some(x), Some(y)) => (*x, *y),
                        _ => (a, b),
                    };
                    let (ca, cb) = (grid.c(a % nc), grid.c(a % nc) + (b - a) as f64 * grid.dc);
                    if !fulls.is_empty() || cb - ca >= self.pitch {
                        out.extend(self.even(ca, cb - ca, false, false));
                    }
                    run = None;
                }
                (false, None) => {}
            }
        }
        out
    }
}

/// Adds a waypoint and its segment's label, skipping a repeat of the last point.
fn push(route: &mut Route, p: SkinPoint<f64>, label: Option<usize>, radius: f64) {
    if let Some(last) = route.path.last() {
        let d = (p.s - last.s).hypot(wrap(p.phi - last.phi) * radius);
        if d < 1e-6 {
            return;
        }
        route.length += d;
    }
    route.path.push(p);
    route.segments.push(label);
}

/// The intervals (a, b, φ) of the stripe at arc length `c`: where a foothold may stand on it,
/// and where it may not, the same stripe moved sideways by the fewest cells (at most `shift`
/// m) to where one may (beside a keep-out's clearance, the skin next to it is still seen).
/// Each at least `step` long.
fn shifted_intervals(
    grid: &Grid,
    c: f64,
    shift: f64,
    lo: f64,
    hi: f64,
    step: f64,
) -> Vec<(f64, f64, f64)> {
    let r = grid.radius;
    let mut out: Vec<(f64, f64, f64)> = Vec::new();
    let mut missing = vec![(lo, hi)];
    let n = (shift / grid.dc).floor() as i64;
    for m in (0..=n).flat_map(|m| if m == 0 { vec![0] } else { vec![-m, m] }) {
        if missing.is_empty() {
            break;
        }
        let phi = wrap((c + m as f64 * grid.dc) / r);
        let mut still = Vec::new();
        for (a, b) in missing {
            let runs = intervals(grid, phi, a, b, step);
            let mut at = a;
            for (x, y) in &runs {
                if *x > at {
                    still.push((at, *x));
                }
                at = *y;
                out.push((*x, *y, phi));
            }
            if b > at && !runs.is_empty() {
                still.push((at, b));
            } else if runs.is_empty() {
                still.push((a, b));
            }
        }
        missing = still.into_iter().filter(|(a, b)| b - a >= step).collect();
    }
    out
}

/// The intervals [a, b] of [lo, hi] at angle `phi` where a foothold may stand, at least
/// `step` long.
fn intervals(grid: &Grid, phi: f64, lo: f64, hi: f64, step: f64) -> Vec<(f64, f64)> {
    let Some((_, j)) = grid.cell_of(grid.s0, phi) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut run: Option<(f64, f64)> = None;
    for i in 0..grid.rows() {
        let s = grid.s(i);
        let (top, bottom) = (s + 0.5 * grid.ds, s - 0.5 * grid.ds);
        if top <= lo || bottom > hi {
            continue;
        }
        let (a, b) = (s.max(lo), s.min(hi));
        if grid.foothold(i, j) {
            run = Some(run.map_or((a, b), |(a0, _)| (a0, b)));
        } else if let Some(x) = run.take() {
            out.push(x);
        }
    }
    out.extend(run);
    out.retain(|(a, b)| b - a >= step);
    out
}

/// A* over the foothold cells from `from` to `to`: the waypoints between them (the cells
/// where the way turns), or None when `to` cannot be reached.
fn transit(
    grid: &Grid,
    insp: &Inspection,
    from: &SkinPoint<f64>,
    to: &SkinPoint<f64>,
) -> Option<Vec<SkinPoint<f64>>> {
    if straight(grid, from, to) {
        return Some(Vec::new());
    }
    let (a, b) = (grid.cell_of(from.s, from.phi)?, grid.cell_of(to.s, to.phi)?);
    let nc = grid.nc;
    let (start, goal) = (a.0 * nc + a.1, b.0 * nc + b.1);
    let cells = cheapest(grid, insp, start, goal)?;
    if start == goal {
        return Some(Vec::new());
    }
    Some(pulled_straight(grid, from, to, &cells))
}

/// The cheapest way over foothold cells from cell `start` to cell `goal` (numbered i nc +
/// j), both included, each move's length weighted by the margin of the cell it enters; None
/// when `goal` cannot be reached.
fn cheapest(grid: &Grid, insp: &Inspection, start: usize, goal: usize) -> Option<Vec<usize>> {
    let nc = grid.nc;
    let weight =
        |x: usize| 1.0 + insp.kappa * (MARGIN_REF - grid.margin(x % nc)).max(0.0) / MARGIN_REF;
    let h = |x: usize| {
        let (i, j) = (x / nc, x % nc);
        let dc = grid.dc_between(grid.c(j), grid.c(goal % nc));
        (grid.s(i) - grid.s(goal / nc)).hypot(dc)
    };
    let mut cost = vec![f64::INFINITY; grid.rows() * nc];
    let mut came = vec![usize::MAX; grid.rows() * nc];
    let mut open = BinaryHeap::new();
    cost[start] = 0.0;
    open.push(Node(h(start), start));
    while let Some(Node(_, x)) = open.pop() {
        if x == goal {
            break;
        }
        for y in grid.neighbours(x) {
            if !grid.foothold(y / nc, y % nc) {
                continue;
            }
            let di = (y / nc).abs_diff(x / nc);
            let dj = (y % nc).abs_diff(x % nc).min(1);
            let len = if di + dj == 2 {
                grid.ds.hypot(grid.dc)
            } else if di == 1 {
                grid.ds
            } else {
                grid.dc
            };
            let c = cost[x] + len * weight(y);
            if c < cost[y] {
                cost[y] = c;
                came[y] = x;
                open.push(Node(c + h(y), y));
            }
        }
    }
    if cost[goal].is_infinite() {
        return None;
    }
    let mut cells = vec![goal];
    while let Some(&x) = cells.last() {
        if x == start {
            break;
        }
        cells.push(came[x]);
    }
    cells.reverse();
    Some(cells)
}

/// The way over `cells` (from `from`'s to `to`'s, at least two) pulled straight: from each
/// corner, on to the farthest cell centre in sight over foothold cells (the ends are the
/// exact points); the corners between `from` and `to`.
fn pulled_straight(
    grid: &Grid,
    from: &SkinPoint<f64>,
    to: &SkinPoint<f64>,
    cells: &[usize],
) -> Vec<SkinPoint<f64>> {
    let nc = grid.nc;
    let centre = |x: usize| SkinPoint {
        s: grid.s(x / nc),
        phi: grid.phi(x % nc),
    };
    let pts: Vec<SkinPoint<f64>> = cells[1..cells.len().saturating_sub(1)]
        .iter()
        .map(|x| centre(*x))
        .chain([*to])
        .collect();
    let mut out = Vec::new();
    let (mut anchor, mut i) = (*from, 0);
    while i < pts.len() {
        let mut j = i;
        while j + 1 < pts.len() && straight(grid, &anchor, &pts[j + 1]) {
            j += 1;
        }
        if j + 1 == pts.len() {
            break;
        }
        out.push(pts[j]);
        anchor = pts[j];
        i = j + 1;
    }
    out
}

/// The straight way from `a` to `b` stays on foothold cells (checked every half cell).
fn straight(grid: &Grid, a: &SkinPoint<f64>, b: &SkinPoint<f64>) -> bool {
    let dphi = wrap(b.phi - a.phi);
    let len = (b.s - a.s).hypot(dphi * grid.radius);
    let n = (2.0 * len / grid.ds.min(grid.dc)).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let f = k as f64 / n as f64;
        grid.cell_of(a.s + f * (b.s - a.s), wrap(a.phi + f * dphi))
            .is_some_and(|(i, j)| grid.foothold(i, j))
    })
}

/// An open node of A*: (estimated total cost, cell), smallest first.
struct Node(f64, usize);

impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
