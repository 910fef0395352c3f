//! Inspecting a fuselage barrel (MODEL.md section 12): the target's cells and keep-outs on
//! the unrolled skin ([`grid`]), the covering path of boustrophedon stripes joined by
//! margin-weighted A* transits ([`route`]), and the coverage measured from the simulated
//! sensor ([`coverage`]).
//!
//! Everything is on the unrolled skin (s, c = R φ), in metres; φ is wrapped to (-π, π].

use skinbot_core::validate::{check, Limit};
use skinbot_core::ParamError;

use crate::gait::{margin_map, plan_segments, GaitError, Phase, Walk};

pub mod coverage;
pub mod grid;
pub mod route;

pub use coverage::{stripe_rows, Coverage, CoverageReport, MissedRegion, StripeCoverage};
pub use grid::{CellKind, Grid};
pub use route::{plan_route, Route, Stripe};

/// Most cells a target may have.
pub const MAX_CELLS: usize = 10_000_000;

/// A rectangle of the skin the robot must keep off and owes no coverage: [s_a, s_b) ×
/// [φ_a, φ_b), m and rad (windows, doors, antennas).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeepOut {
    /// Axial range, m.
    pub s: (f64, f64),
    /// Circumferential range, rad (φ_a < φ_b; it may cross ±180°: φ_b up to φ_a + 2π).
    pub phi: (f64, f64),
}

/// What to inspect and how (MODEL.md section 12), validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Inspection {
    /// Axial range [s0, s1], m.
    pub s: (f64, f64),
    /// Circumferential range [φ0, φ1], rad; the whole ring when it spans 2π.
    pub phi: (f64, f64),
    /// The keep-outs.
    pub keep_outs: Vec<KeepOut>,
    /// The sensor's footprint diameter w, m.
    pub sensor_width: f64,
    /// The standoffs between which the sensor sees, m.
    pub standoff: (f64, f64),
    /// The planned overlap o of neighbouring stripes, in [0, 0.9).
    pub overlap: f64,
    /// The cell's side, m.
    pub cell: f64,
    /// The smallest static margin a foothold may have.
    pub margin_min: f64,
    /// κ: how much the transits avoid low margins.
    pub kappa: f64,
    /// How far a foothold keeps its centre from every keep-out, m (R_c + d_cup/2).
    pub clear: f64,
}

/// What an [`Inspection`] is made of, before [`Inspection::try_new`] validates it.
#[derive(Clone, Debug, PartialEq)]
pub struct InspectionParts {
    /// Axial range [s0, s1], m.
    pub s: (f64, f64),
    /// Circumferential range [φ0, φ1], rad; the whole ring when it spans 2π.
    pub phi: (f64, f64),
    /// The keep-outs.
    pub keep_outs: Vec<KeepOut>,
    /// The sensor's footprint diameter w, m.
    pub sensor_width: f64,
    /// The standoffs between which the sensor sees, m.
    pub standoff: (f64, f64),
    /// The planned overlap o of neighbouring stripes.
    pub overlap: f64,
    /// The cell's side, m.
    pub cell: f64,
    /// The smallest static margin a foothold may have.
    pub margin_min: f64,
    /// κ: how much the transits avoid low margins.
    pub kappa: f64,
    /// How far a foothold keeps its centre from every keep-out, m (R_c + d_cup/2).
    pub clear: f64,
}

impl Inspection {
    /// Validated: s0 < s1; φ0 < φ1 ≤ φ0 + 2π; every keep-out's ranges increasing; w > cell >
    /// 0; standoff_min < standoff_max; overlap in [0, 0.9); margin_min finite; κ ≥ 0;
    /// clear ≥ 0. Errors name the field (`s[1]`, `keep_out[2][3]` for a keep-out's φ_b, ...). That the
    /// target is not all keep-out, and its size, are [`Grid::new`]'s to check.
    pub fn try_new(parts: InspectionParts) -> Result<Self, ParamError> {
        let InspectionParts {
            s,
            phi,
            keep_outs,
            sensor_width,
            standoff,
            overlap,
            cell,
            margin_min,
            kappa,
            clear,
        } = parts;
        range("s", s, f64::INFINITY)?;
        range("phi_deg", phi, std::f64::consts::TAU).map_err(ParamError::in_radians)?;
        // a keep-out is [s_a, s_b, φ_a, φ_b]: errors name keep_out[i][j]
        for (i, k) in keep_outs.iter().enumerate() {
            let at = |e: ParamError, first: usize| {
                let j = first + usize::from(e.index.unwrap_or(0));
                let mut e = ParamError::new("keep_out", e.value, e.limit).at2(i, j);
                e.angle = first == 2;
                e
            };
            range("keep_out", k.s, f64::INFINITY).map_err(|e| at(e, 0))?;
            range("keep_out", k.phi, std::f64::consts::TAU).map_err(|e| at(e, 2))?;
        }
        check("cell", cell, Limit::POSITIVE)?;
        check("sensor_width", sensor_width, Limit::Above(cell))?;
        check("standoff", standoff.0, Limit::Finite).map_err(|e| e.at(0))?;
        check("standoff", standoff.1, Limit::Above(standoff.0)).map_err(|e| e.at(1))?;
        let below = Limit::Within {
            lo: 0.0,
            hi: 0.9,
            lo_open: false,
            hi_open: true,
        };
        check("overlap", overlap, below)?;
        check("margin_min", margin_min, Limit::Finite)?;
        check("kappa", kappa, Limit::NON_NEGATIVE)?;
        check("clear", clear, Limit::NON_NEGATIVE)?;
        Ok(Self {
            s,
            phi,
            keep_outs,
            sensor_width,
            standoff,
            overlap,
            cell,
            margin_min,
            kappa,
            clear,
        })
    }

    /// The target spans the whole ring.
    pub fn full_ring(&self) -> bool {
        self.phi.1 - self.phi.0 >= std::f64::consts::TAU - 1e-9
    }
}

/// An inspection planned: its cells, its route, the walk's phases and which interval each
/// phase's inner foothold lies on.
#[derive(Clone, Debug)]
pub struct InspectionPlan {
    /// What was asked.
    pub inspection: Inspection,
    /// The cells.
    pub grid: Grid,
    /// The route (section 10's path).
    pub route: Route,
    /// For each phase, the interval (index in `route.stripes`) of the inner frame's next
    /// foothold, or None on a transit.
    pub phase_stripe: Vec<Option<usize>>,
}

/// Why an inspection cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum InspectionError {
    /// A parameter of the inspection (its cells, its margins).
    #[error("{0}")]
    Param(#[from] ParamError),
    /// More cells than [`MAX_CELLS`].
    #[error("the target has {cells} cells ({ns} along the axis by {nc} round): at most 10000000 (a smaller target or a larger cell)")]
    TooManyCells {
        /// Cells.
        cells: f64,
        /// Along the axis.
        ns: f64,
        /// Round the ring.
        nc: f64,
    },
    /// The keep-outs leave no target cell.
    #[error("the {keep_outs} keep-out(s) cover the whole target: at least one cell of it must lie outside them")]
    AllKeptOut {
        /// Keep-outs.
        keep_outs: usize,
    },
    /// No covering route: no stripe has a walkable interval of one step, or a transit cannot
    /// reach the next one.
    #[error("no covering route: no stripe has a walkable interval of one step ({step} m), or the next one cannot be reached over footholds (too near a keep-out or below margin_min)")]
    NoRoute {
        /// The step, m.
        step: f64,
    },
    /// The gait cannot walk the route.
    #[error("{0}")]
    Gait(#[from] GaitError),
}

impl InspectionPlan {
    /// Plans `insp` for the walk `w` with steps of `step` m: the cells, the route, then the
    /// phases section 10's planner places along it.
    pub fn new(
        w: &Walk,
        insp: Inspection,
        step: f64,
    ) -> Result<(Self, Vec<Phase>), InspectionError> {
        let map = margin_map(w)?;
        let grid = Grid::new(&insp, w.fuselage.radius(), &map, step)?;
        // the frames pass each other at a stripe's end no nearer than the gait lets them (and
        // 2 mm for the skin's curve and where the holder stands)
        let gap = crate::gait::passing_gap(w) + 0.002;
        let route = plan_route(&grid, &insp, step, gap).ok_or(InspectionError::NoRoute { step })?;
        let (phases, segments) = plan_segments(w, &route.path, step)?;
        let phase_stripe = segments
            .iter()
            .map(|s| route.segments.get(*s).copied().flatten())
            .collect();
        let plan = Self {
            inspection: insp,
            grid,
            route,
            phase_stripe,
        };
        Ok((plan, phases))
    }

    /// The planned coverage: what the sensor would see with the foot on the path at every
    /// point of it (sampled every half cell), stripes and transits alike.
    pub fn planned(&self) -> CoverageReport {
        let mut cov = self.coverage();
        let g = &self.grid;
        let r = g.radius;
        for (k, w) in self.route.path.windows(2).enumerate() {
            let stripe = self.route.segments[k].map(|x| x as u32);
            let dphi = crate::gait::wrap(w[1].phi - w[0].phi);
            let len = (w[1].s - w[0].s).hypot(dphi * r);
            let n = (2.0 * len / g.ds.min(g.dc)).ceil().max(1.0) as usize;
            for i in 0..=n {
                let f = i as f64 / n as f64;
                let phi = crate::gait::wrap(w[0].phi + f * dphi);
                let p = (w[0].s + f * (w[1].s - w[0].s), phi * r);
                cov.mark(g, p, p, stripe);
            }
        }
        cov.report(g)
    }

    /// A coverage accumulator for a walk of this plan.
    pub fn coverage(&self) -> Coverage {
        Coverage::new(&self.grid, &self.inspection, self.phase_stripe.clone())
    }
}

/// A range [a, b]: finite, a < b, b − a ≤ `span`; errors name `name[0]` or `name[1]`.
fn range(name: &'static str, r: (f64, f64), span: f64) -> Result<(), ParamError> {
    check(name, r.0, Limit::Finite).map_err(|e| e.at(0))?;
    check(name, r.1, Limit::Above(r.0)).map_err(|e| e.at(1))?;
    if r.1 - r.0 > span + 1e-9 {
        return Err(ParamError::new(name, r.1, Limit::AtMost(r.0 + span)).at(1));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
