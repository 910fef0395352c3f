//! The target's cells on the unrolled skin (MODEL.md section 12): which are target, keep-out,
//! unreachable (the static margin below `margin_min`, or cut off from the start by such
//! cells), where a foothold may stand (a margin high enough, clear of every keep-out, joined
//! to the start), and which target cells a foothold can see at all.
//!
//! The planning grid is the target's, extended along the axis by [`Grid::ext`] cells at each
//! end: the fuselage goes on beyond the barrel section, and a transit may pass there.

use std::collections::VecDeque;

use skinbot_core::validate::Limit;
use skinbot_core::{MarginMap, ParamError};

use super::{Inspection, InspectionError, KeepOut, MAX_CELLS};
use crate::gait::wrap;

/// How far the planning grid extends beyond the target's axial ends, m.
pub const EXTENSION: f64 = 0.3;

/// What a target-grid cell is, for the report and the figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellKind {
    /// Inside a keep-out: no coverage owed.
    KeepOut,
    /// Its static margin is below `margin_min`, or it is cut off from the start by such
    /// cells: no coverage owed.
    Unreachable,
    /// No foothold on a walkable run of them can see it (too near a keep-out): owed to a
    /// person.
    Owed,
    /// A foothold can see it: the robot owes its coverage.
    Reachable,
}

/// The cells of an inspection, classified.
#[derive(Clone, Debug)]
pub struct Grid {
    /// The target's first station, m.
    pub s0: f64,
    /// Cell pitch along the axis, m.
    pub ds: f64,
    /// Target cells along the axis.
    pub ns: usize,
    /// The target's first arc length c0 = R φ0, m.
    pub c0: f64,
    /// Cell pitch round the ring, m.
    pub dc: f64,
    /// Cells round the ring (of the target's range).
    pub nc: usize,
    /// The target is the whole ring (c is periodic).
    pub ring: bool,
    /// R, m.
    pub radius: f64,
    /// Planning cells beyond each axial end of the target.
    pub ext: usize,
    kind: Vec<CellKind>,
    foothold: Vec<bool>,
    margin: Vec<f64>,
    /// The start: the foothold cell nearest the crown at the target's first station.
    pub start: (usize, usize),
}

impl Grid {
    /// The grid of `insp` on a fuselage of radius `radius`, with `map`'s margins. Refused:
    /// more than [`MAX_CELLS`] target cells (naming the number), a target all keep-out, no
    /// cell where a foothold may stand.
    pub fn new(
        insp: &Inspection,
        radius: f64,
        map: &MarginMap<f64>,
        step: f64,
    ) -> Result<Self, InspectionError> {
        let ring = insp.full_ring();
        let span_c = if ring {
            std::f64::consts::TAU * radius
        } else {
            (insp.phi.1 - insp.phi.0) * radius
        };
        let ns_f = ((insp.s.1 - insp.s.0) / insp.cell).round().max(1.0);
        let nc_f = (span_c / insp.cell).round().max(1.0);
        if ns_f * nc_f > MAX_CELLS as f64 {
            return Err(InspectionError::TooManyCells {
                cells: ns_f * nc_f,
                ns: ns_f,
                nc: nc_f,
            });
        }
        let (ns, nc) = (ns_f as usize, nc_f as usize);
        let ds = (insp.s.1 - insp.s.0) / ns as f64;
        let dc = span_c / nc as f64;
        let ext = (EXTENSION / ds).ceil() as usize;
        let c0 = if ring {
            wrap(insp.phi.0) * radius
        } else {
            insp.phi.0 * radius
        };
        let mut g = Grid {
            s0: insp.s.0,
            ds,
            ns,
            c0,
            dc,
            nc,
            ring,
            radius,
            ext,
            kind: vec![CellKind::Reachable; ns * nc],
            foothold: vec![false; (ns + 2 * ext) * nc],
            margin: Vec::with_capacity(nc),
            start: (0, 0),
        };
        for j in 0..nc {
            let m = map.at(g.phi(j)).map_or(f64::NEG_INFINITY, |m| m.margin);
            g.margin.push(m);
        }
        let mut any_target = false;
        for i in 0..ns {
            for j in 0..nc {
                let inside = insp.keep_outs.iter().any(|k| g.inside(k, i + ext, j));
                if inside {
                    g.kind[i * nc + j] = CellKind::KeepOut;
                } else {
                    any_target = true;
                }
            }
        }
        if !any_target {
            return Err(InspectionError::AllKeptOut {
                keep_outs: insp.keep_outs.len(),
            });
        }
        g.classify(insp, step)?;
        Ok(g)
    }

    /// Planning rows (the target's and the extension).
    pub fn rows(&self) -> usize {
        self.ns + 2 * self.ext
    }

    /// The station of planning row `i`'s centre, m.
    pub fn s(&self, i: usize) -> f64 {
        self.s0 + (i as f64 - self.ext as f64 + 0.5) * self.ds
    }

    /// The arc length of column `j`'s centre, m (not wrapped).
    pub fn c(&self, j: usize) -> f64 {
        self.c0 + (j as f64 + 0.5) * self.dc
    }

    /// The angle of column `j`'s centre, wrapped, rad.
    pub fn phi(&self, j: usize) -> f64 {
        wrap(self.c(j) / self.radius)
    }

    /// m_s of column `j`.
    pub fn margin(&self, j: usize) -> f64 {
        self.margin[j]
    }

    /// The kind of target cell (i, j) (i from 0 at the target's first station).
    pub fn kind(&self, i: usize, j: usize) -> CellKind {
        self.kind[i * self.nc + j]
    }

    /// A foothold may stand at planning cell (i, j).
    pub fn foothold(&self, i: usize, j: usize) -> bool {
        self.foothold[i * self.nc + j]
    }

    /// Target cells of each kind: [keep-out, unreachable, owed, reachable].
    pub fn counts(&self) -> [usize; 4] {
        let mut n = [0; 4];
        for k in &self.kind {
            n[*k as usize] += 1;
        }
        n
    }

    /// The arc-length difference c_a − c_b on the unrolled skin, m, the shorter way round:
    /// wrapped to (−πR, πR] (a range may cross ±180°, and a foot's c comes from its φ).
    pub fn dc_between(&self, ca: f64, cb: f64) -> f64 {
        wrap((ca - cb) / self.radius) * self.radius
    }

    /// The planning cell under the skin point (s, φ), if on the grid.
    pub fn cell_of(&self, s: f64, phi: f64) -> Option<(usize, usize)> {
        let i = ((s - self.s0) / self.ds + self.ext as f64).floor();
        // from the range's start, the way round it goes (a range may cross ±180°)
        let c = (phi * self.radius - self.c0).rem_euclid(std::f64::consts::TAU * self.radius);
        let j = (c / self.dc).floor();
        let ok = i >= 0.0 && j >= 0.0 && (i as usize) < self.rows() && (j as usize) < self.nc;
        ok.then_some((i as usize, j as usize))
    }

    /// Planning cell (i, j)'s centre lies in keep-out `k`'s half-open rectangle.
    fn inside(&self, k: &KeepOut, i: usize, j: usize) -> bool {
        let s = self.s(i);
        let u = (self.phi(j) - k.phi.0).rem_euclid(std::f64::consts::TAU);
        s >= k.s.0 && s < k.s.1 && u < k.phi.1 - k.phi.0
    }

    /// The distance from planning cell (i, j)'s centre to keep-out `k`, m (0 inside).
    fn distance(&self, k: &KeepOut, i: usize, j: usize) -> f64 {
        let s = self.s(i);
        let along = (k.s.0 - s).max(s - k.s.1).max(0.0);
        let tau = std::f64::consts::TAU;
        let u = (self.phi(j) - k.phi.0).rem_euclid(tau);
        let width = k.phi.1 - k.phi.0;
        let round = if u < width {
            0.0
        } else {
            (u - width).min(tau - u) * self.radius
        };
        along.hypot(round)
    }

    /// Cells a foothold may stand on, the start, and the kinds of the target cells.
    fn classify(&mut self, insp: &Inspection, step: f64) -> Result<(), ParamError> {
        let (rows, nc) = (self.rows(), self.nc);
        let margin_ok: Vec<bool> = self.margin.iter().map(|m| *m >= insp.margin_min).collect();
        let mut free = vec![false; rows * nc];
        for i in 0..rows {
            for j in 0..nc {
                free[i * nc + j] = margin_ok[j]
                    && insp
                        .keep_outs
                        .iter()
                        .all(|k| self.distance(k, i, j) >= insp.clear);
            }
        }
        // the start: the free cell nearest the crown (φ = 0, or the range's end nearest it)
        // at the target's first station
        let start = (0..rows * nc)
            .filter(|x| free[*x])
            .min_by(|a, b| {
                let key = |x: usize| {
                    let (i, j) = (x / nc, x % nc);
                    let phi = self.phi(j).abs();
                    phi * self.radius + (self.s(i) - self.s0).abs()
                };
                key(*a).total_cmp(&key(*b))
            })
            .ok_or_else(|| {
                ParamError::new(
                    "margin_min",
                    insp.margin_min,
                    Limit::AtMost(max(&self.margin)),
                )
                .because("no foothold anywhere on the target")
            })?;
        self.start = (start / nc, start % nc);
        // unreachable: below margin_min, or cut off from the start by such cells
        let joined_by_margin = self.flood(start, |x| margin_ok[x % nc]);
        self.foothold = self.flood(start, |x| free[x]);
        // what a foothold sees: within w/2 of a foothold cell on an axial run of them at least
        // a step long (where a stripe can be walked: a shorter one the planner drops)
        let mut walkable = vec![false; rows * nc];
        let need = (step / self.ds).ceil() as usize;
        for j in 0..nc {
            let mut i = 0;
            while i < rows {
                if !self.foothold[i * nc + j] {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < rows && self.foothold[i * nc + j] {
                    i += 1;
                }
                if i - start >= need {
                    for k in start..i {
                        walkable[k * nc + j] = true;
                    }
                }
            }
        }
        let seen = self.dilate(&walkable, 0.5 * insp.sensor_width);
        for i in 0..self.ns {
            for j in 0..nc {
                let x = i * nc + j;
                if self.kind[x] == CellKind::KeepOut {
                    continue;
                }
                let p = (i + self.ext) * nc + j;
                self.kind[x] = if !joined_by_margin[p] {
                    CellKind::Unreachable
                } else if !seen[p] {
                    CellKind::Owed
                } else {
                    CellKind::Reachable
                };
            }
        }
        Ok(())
    }

    /// The planning cells joined to `from` through cells where `ok` holds (8-connected,
    /// periodic round the ring).
    fn flood(&self, from: usize, ok: impl Fn(usize) -> bool) -> Vec<bool> {
        let (rows, nc) = (self.rows(), self.nc);
        let mut seen = vec![false; rows * nc];
        let mut queue = VecDeque::from([from]);
        seen[from] = true;
        while let Some(x) = queue.pop_front() {
            for y in self.neighbours(x) {
                if !seen[y] && ok(y) {
                    seen[y] = true;
                    queue.push_back(y);
                }
            }
        }
        seen
    }

    /// The 8 neighbours of planning cell `x` (periodic round the ring).
    pub fn neighbours(&self, x: usize) -> impl Iterator<Item = usize> + '_ {
        let (rows, nc) = (self.rows() as isize, self.nc as isize);
        let (i, j) = ((x / self.nc) as isize, (x % self.nc) as isize);
        let ring = self.ring;
        (-1..=1isize)
            .flat_map(|di| (-1..=1isize).map(move |dj| (di, dj)))
            .filter(|d| *d != (0, 0))
            .filter_map(move |(di, dj)| {
                let (a, mut b) = (i + di, j + dj);
                if ring {
                    b = b.rem_euclid(nc);
                }
                (a >= 0 && a < rows && b >= 0 && b < nc).then(|| (a * nc + b) as usize)
            })
    }

    /// The planning cells within `radius` m of a cell set in `set`.
    fn dilate(&self, set: &[bool], radius: f64) -> Vec<bool> {
        let (rows, nc) = (self.rows(), self.nc);
        let (ri, rj) = (
            (radius / self.ds).ceil() as isize,
            (radius / self.dc).ceil() as isize,
        );
        let mut out = vec![false; rows * nc];
        for x in (0..rows * nc).filter(|x| set[*x]) {
            let (i, j) = ((x / nc) as isize, (x % nc) as isize);
            for di in -ri..=ri {
                for dj in -rj..=rj {
                    let d = (di as f64 * self.ds).hypot(dj as f64 * self.dc);
                    let (a, mut b) = (i + di, j + dj);
                    if self.ring {
                        b = b.rem_euclid(nc as isize);
                    }
                    if d <= radius && a >= 0 && (a as usize) < rows && b >= 0 && (b as usize) < nc {
                        out[a as usize * nc + b as usize] = true;
                    }
                }
            }
        }
        out
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}
