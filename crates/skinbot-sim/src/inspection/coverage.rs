//! Coverage measured from the simulated sensor (MODEL.md section 12): at every control sample
//! where the inner frame's foot is within the standoffs, the target cells whose centres lie
//! within w/2 of the foot's projection onto the skin are seen (the samples joined into
//! segments of 2 mm, each marking what the footprint sweeps along it). A sample belongs to the stripe
//! of the inner foot's next foothold (transits to none); a cell seen during two stripes or
//! more counts towards the overlap.

use std::collections::VecDeque;

use skinbot_core::Fuselage;

use super::{CellKind, Grid, Inspection, Route};
use crate::gait::{wrap, PhaseReport};

/// The foot's samples are joined into segments at least this long, m, and each segment marks
/// what the footprint sweeps along it (at 1 kHz the foot moves about 0.1 mm a sample, so this
/// is the samples' union to a fraction of that).
const SWEEP: f64 = 2e-3;

/// Marks what the sensor sees.
#[derive(Clone, Debug)]
pub struct Coverage {
    /// Times each target cell was marked (saturating): a pass marks a cell once for each
    /// 2 mm the footprint sweeps over it.
    pub seen: Vec<u16>,
    /// Passes of the footprint over each target cell (saturating): its visits, a visit
    /// ending only when the footprint has left the cell for more than `reentry` marks (w/2
    /// of travel: the foot's millimetre of tracking error moves a cell at the footprint's
    /// edge in and out, which is no new pass; a foot that stops, or lifts out of the
    /// standoffs and lands where it left off, is on the same pass).
    pub passes: Vec<u16>,
    /// The mark that last saw each cell (from 1; 0: none).
    last_mark: Vec<u32>,
    /// Marks made so far.
    marks: u32,
    /// Marks a cell may miss and stay on its pass.
    reentry: u32,
    /// The first stripe that saw each cell (u32::MAX: none yet).
    first_stripe: Vec<u32>,
    /// Seen during two stripes or more.
    multi: Vec<bool>,
    /// For each phase, the interval (index in the route's stripes) of the inner foot's next
    /// foothold, or None on a transit.
    phase_stripe: Vec<Option<usize>>,
    radius: f64,
    standoff: (f64, f64),
    /// Where the foot was last marked: (s, c, stripe), and in the world.
    anchor: Option<(f64, f64, Option<u32>)>,
    anchor_world: Option<nalgebra::Vector3<f64>>,
    /// The last sample since, not marked yet (world).
    pending_world: Option<nalgebra::Vector3<f64>>,
}

impl Coverage {
    /// Nothing seen yet, for a walk whose phase `i` belongs to `phase_stripe[i]`.
    pub fn new(grid: &Grid, insp: &Inspection, phase_stripe: Vec<Option<usize>>) -> Self {
        let n = grid.ns * grid.nc;
        Self {
            seen: vec![0; n],
            passes: vec![0; n],
            last_mark: vec![0; n],
            marks: 0,
            reentry: (0.5 * insp.sensor_width / SWEEP).ceil() as u32,
            first_stripe: vec![u32::MAX; n],
            multi: vec![false; n],
            phase_stripe,
            radius: 0.5 * insp.sensor_width,
            standoff: insp.standoff,
            anchor: None,
            anchor_world: None,
            pending_world: None,
        }
    }

    /// Target cell `x` (row-major, `i × nc + j`) was seen during two stripes or more.
    pub fn multi(&self, x: usize) -> bool {
        self.multi[x]
    }

    /// A control sample of phase `index`: `inner` is the inner foot's world position (its
    /// foothold while it holds); its standoff is its clearance.
    pub fn sample(
        &mut self,
        grid: &Grid,
        fuselage: &Fuselage<f64>,
        index: usize,
        inner: nalgebra::Vector3<f64>,
    ) {
        let standoff = fuselage.clearance(&inner);
        let stripe = self
            .phase_stripe
            .get(index)
            .copied()
            .flatten()
            .map(|x| x as u32);
        if standoff < self.standoff.0 || standoff > self.standoff.1 {
            self.finish(grid, fuselage);
            return;
        }
        // the world position first: a foot that moved less than a sweep segment needs no
        // angle yet
        if let Some((a, world)) = self.anchor.zip(self.anchor_world) {
            if a.2 == stripe && (inner - world).norm_squared() < SWEEP * SWEEP {
                self.pending_world = Some(inner);
                return;
            }
        }
        let p = fuselage.skin_point_of(&inner);
        let here = (p.s, p.phi * grid.radius, stripe);
        match self.anchor {
            Some(a) if a.2 == stripe => {
                self.mark(grid, (a.0, a.1), (here.0, here.1), stripe);
            }
            _ => {
                self.finish(grid, fuselage);
                self.mark(grid, (here.0, here.1), (here.0, here.1), stripe);
            }
        }
        self.anchor = Some(here);
        self.anchor_world = Some(inner);
        self.pending_world = None;
    }

    /// Marks what the foot swept since it was last marked; the next sample starts afresh
    /// (call it at the end of the walk).
    pub fn finish(&mut self, grid: &Grid, fuselage: &Fuselage<f64>) {
        if let (Some(a), Some(w)) = (self.anchor, self.pending_world) {
            let p = fuselage.skin_point_of(&w);
            self.mark(grid, (a.0, a.1), (p.s, p.phi * grid.radius), a.2);
        }
        self.anchor = None;
        self.anchor_world = None;
        self.pending_world = None;
    }

    /// Marks the target cells whose centres lie within w/2 of the segment from `a` to `b`
    /// ((s, c) on the unrolled skin, m): the footprint swept from one to the other.
    pub(super) fn mark(&mut self, grid: &Grid, a: (f64, f64), b: (f64, f64), stripe: Option<u32>) {
        let r = self.radius;
        let (bs, bc) = (b.0 - a.0, grid.dc_between(b.1, a.1));
        let len2 = bs * bs + bc * bc;
        let (ri, rj) = (
            ((r + bs.abs()) / grid.ds).ceil() as isize + 1,
            ((r + bc.abs()) / grid.dc).ceil() as isize + 1,
        );
        let Some((ci, cj)) = grid.cell_of(a.0, crate::gait::wrap(a.1 / grid.radius)) else {
            return;
        };
        self.marks = self.marks.saturating_add(1);
        let mark = self.marks;
        for di in -ri..=ri {
            let i = ci as isize + di - grid.ext as isize;
            if i < 0 || i as usize >= grid.ns {
                continue;
            }
            let i = i as usize;
            let ps = grid.s(i + grid.ext) - a.0;
            for dj in -rj..=rj {
                let mut j = cj as isize + dj;
                if grid.ring {
                    j = j.rem_euclid(grid.nc as isize);
                }
                if j < 0 || j as usize >= grid.nc {
                    continue;
                }
                let j = j as usize;
                let pc = grid.dc_between(grid.c(j), a.1);
                // the nearest point of the segment to the cell's centre
                let t = if len2 > 0.0 {
                    ((ps * bs + pc * bc) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (ds, dc) = (ps - t * bs, pc - t * bc);
                if ds * ds + dc * dc > r * r {
                    continue;
                }
                let x = i * grid.nc + j;
                self.seen[x] = self.seen[x].saturating_add(1);
                if self.last_mark[x] == 0 || mark - self.last_mark[x] > self.reentry {
                    self.passes[x] = self.passes[x].saturating_add(1);
                }
                self.last_mark[x] = mark;
                if let Some(k) = stripe {
                    match self.first_stripe[x] {
                        u32::MAX => self.first_stripe[x] = k,
                        f if f != k => self.multi[x] = true,
                        _ => {}
                    }
                }
            }
        }
    }

    /// The report: coverage, overlap, areas and the missed regions.
    pub fn report(&self, grid: &Grid) -> CoverageReport {
        let area = grid.ds * grid.dc;
        let [keep_out, unreachable, owed, reachable] = grid.counts();
        let target = unreachable + owed + reachable;
        let (mut covered, mut covered_reachable, mut multi) = (0usize, 0usize, 0usize);
        for i in 0..grid.ns {
            for j in 0..grid.nc {
                let x = i * grid.nc + j;
                let kind = grid.kind(i, j);
                if kind == CellKind::KeepOut || self.seen[x] == 0 {
                    continue;
                }
                covered += 1;
                covered_reachable += usize::from(kind == CellKind::Reachable);
                multi += usize::from(self.multi[x]);
            }
        }
        let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        CoverageReport {
            coverage: ratio(covered, target),
            reachable_coverage: ratio(covered_reachable, reachable),
            overlap: ratio(multi, covered),
            target_area_m2: target as f64 * area,
            covered_area_m2: covered as f64 * area,
            unreachable_area_m2: unreachable as f64 * area,
            owed_area_m2: owed as f64 * area,
            keep_out_area_m2: keep_out as f64 * area,
            missed_regions: self.missed(grid),
        }
    }

    /// Missed reachable cells as 8-connected regions, largest first.
    fn missed(&self, grid: &Grid) -> Vec<MissedRegion> {
        let nc = grid.nc;
        let missed =
            |x: usize| self.seen[x] == 0 && grid.kind(x / nc, x % nc) == CellKind::Reachable;
        let mut done = vec![false; grid.ns * nc];
        let mut out = Vec::new();
        for x0 in 0..grid.ns * nc {
            if done[x0] || !missed(x0) {
                continue;
            }
            done[x0] = true;
            let mut queue = VecDeque::from([x0]);
            let (mut region, mut cells) = (Bounds::new(grid, x0), 0usize);
            while let Some(x) = queue.pop_front() {
                cells += 1;
                region.add(grid, x);
                let (i, j) = (x / nc, x % nc);
                for y in grid.neighbours((i + grid.ext) * nc + j) {
                    let (a, b) = (y / nc, y % nc);
                    if a < grid.ext || a >= grid.ext + grid.ns {
                        continue;
                    }
                    let t = (a - grid.ext) * nc + b;
                    if !done[t] && missed(t) {
                        done[t] = true;
                        queue.push_back(t);
                    }
                }
            }
            out.push(region.finish(grid, cells));
        }
        out.sort_by_key(|r| std::cmp::Reverse(r.cells));
        out
    }
}

/// A region's bounding box, kept as cell indices (the ring's columns unwrapped from its
/// first cell).
struct Bounds {
    i: (usize, usize),
    j: (isize, isize),
    j0: usize,
}

impl Bounds {
    fn new(grid: &Grid, x: usize) -> Self {
        let (i, j) = (x / grid.nc, x % grid.nc);
        Self {
            i: (i, i),
            j: (0, 0),
            j0: j,
        }
    }

    fn add(&mut self, grid: &Grid, x: usize) {
        let (i, j) = (x / grid.nc, x % grid.nc);
        self.i = (self.i.0.min(i), self.i.1.max(i));
        let mut dj = j as isize - self.j0 as isize;
        if grid.ring {
            let n = grid.nc as isize;
            dj = (dj + n / 2).rem_euclid(n) - n / 2;
        }
        self.j = (self.j.0.min(dj), self.j.1.max(dj));
    }

    fn finish(&self, grid: &Grid, cells: usize) -> MissedRegion {
        let s = |i: usize| grid.s(i + grid.ext);
        let phi = |dj: isize| {
            let c = grid.c(self.j0) + dj as f64 * grid.dc;
            wrap(c / grid.radius).to_degrees()
        };
        let half_s = 0.5 * grid.ds;
        let half_phi = (0.5 * grid.dc / grid.radius).to_degrees();
        MissedRegion {
            s: [s(self.i.0) - half_s, s(self.i.1) + half_s],
            phi_deg: [phi(self.j.0) - half_phi, phi(self.j.1) + half_phi],
            cells,
        }
    }
}

/// What the sensor saw (serialized as the inspection summary's first keys).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CoverageReport {
    /// Covered target cells over target cells.
    pub coverage: f64,
    /// Covered reachable cells over reachable cells.
    pub reachable_coverage: f64,
    /// Covered cells seen during two stripes or more, over covered cells.
    pub overlap: f64,
    /// The target's area (keep-outs excluded), m².
    pub target_area_m2: f64,
    /// What was seen of it, m².
    pub covered_area_m2: f64,
    /// Unreachable (margin below `margin_min`, or cut off), m².
    pub unreachable_area_m2: f64,
    /// Reachable by margin, but seen by no foothold (too near a keep-out): owed to a person, m².
    pub owed_area_m2: f64,
    /// Inside the keep-outs, m².
    pub keep_out_area_m2: f64,
    /// The missed reachable cells, as connected regions, largest first.
    pub missed_regions: Vec<MissedRegion>,
}

/// A connected region of missed reachable cells.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MissedRegion {
    /// Its axial extent, m.
    pub s: [f64; 2],
    /// Its circumferential extent, ° (from the first to the last, wrapped).
    pub phi_deg: [f64; 2],
    /// Its cells.
    pub cells: usize,
}

/// One walked interval of a stripe, as the run reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct StripeCoverage {
    /// Its angle, °.
    pub phi_deg: f64,
    /// Its axial extent as walked, m.
    pub s: [f64; 2],
    /// Phases whose inner foothold lies on it.
    pub phases: usize,
    /// The smallest adhesion margin of those phases.
    pub adhesion_margin_min: f64,
    /// The smallest clearance of those phases, m.
    pub clearance_min: f64,
}

/// The stripes' rows from the phases that ran.
pub fn stripe_rows(
    route: &Route,
    phase_stripe: &[Option<usize>],
    phases: &[PhaseReport],
) -> Vec<StripeCoverage> {
    let mut rows: Vec<StripeCoverage> = route
        .stripes
        .iter()
        .map(|s| StripeCoverage {
            phi_deg: s.phi.to_degrees(),
            s: [s.s.0, s.s.1],
            phases: 0,
            adhesion_margin_min: f64::INFINITY,
            clearance_min: f64::INFINITY,
        })
        .collect();
    for (p, k) in phases.iter().zip(phase_stripe) {
        if let Some(row) = k.and_then(|k| rows.get_mut(k)) {
            row.phases += 1;
            row.adhesion_margin_min = row.adhesion_margin_min.min(p.adhesion_margin_min);
            row.clearance_min = row.clearance_min.min(p.clearance_min);
        }
    }
    rows
}
