//! The static margin map m_s(φ) of a double-frame robot on a fuselage (MODEL.md section 12):
//! where on the ring its cups hold at rest, before any dynamics.
//!
//! For a skin point at angle φ from the crown, m_s is section 9's margin at rest (q̇ = q̈ = 0,
//! no disturbance) in the worst of 16 stances: either frame holding, the other frame's foot
//! on the holder's tangent plane (θp = 0) at the far end of the stroke the gait uses, its arm
//! at each of 8 headings ψ = 0°, 45°, ..., 315° from the plane frame's x. On a cylinder it
//! depends on φ alone. No heap, no panics; generic over f32/f64.

use nalgebra::Vector3;

use crate::adhesion::{adhesion, AdhesionLimit, SuctionCups};
use crate::fault::Fault;
use crate::params::{Gravity, Model};
use crate::validate::{check, Limit, ParamError};
use crate::{c, Real};

/// The number of arm headings each holder is tried with.
pub const HEADINGS: u32 = 8;

/// Which frame holds in a stance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Holder {
    /// The inner frame holds; the outer frame's foot is out on its arm.
    Inner,
    /// The outer frame holds; the inner frame's foot is out on its arm.
    Outer,
}

impl Holder {
    /// `inner` or `outer`.
    pub fn name(self) -> &'static str {
        match self {
            Holder::Inner => "inner",
            Holder::Outer => "outer",
        }
    }
}

/// m_s at one φ, and the stance that sets it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticMargin<T> {
    /// The smallest margin over the stances.
    pub margin: T,
    /// The limit that sets it (section 9's names: slip or twist where shear binds).
    pub limit: AdhesionLimit,
    /// The frame holding in the worst stance.
    pub holder: Holder,
    /// The worst stance's heading ψ, as its index: ψ = index × 45°.
    pub heading: u32,
}

/// The two frames of a walk, as the map needs them: each frame's model as the mover (its
/// mass, r1, stroke and lead) and its cups as the holder (their holder mass the frame's own).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginMap<T> {
    /// [inner frame moving (the outer holds), outer frame moving (the inner holds)], with
    /// exact gravity.
    movers: [Model<T>; 2],
    /// [the outer frame's cups, the inner frame's cups]: the holder's of each stance.
    holders: [SuctionCups<T>; 2],
    /// θs of the foot at the far end of the stroke, for each mover.
    theta_s: [T; 2],
}

impl<T: Real> MarginMap<T> {
    /// The map of a robot whose inner frame moves as `inner` and holds with `inner_cups`, and
    /// whose outer frame does the same with `outer` and `outer_cups` (their `holder_mass`
    /// should be that frame's mass), its foot out at the arm's length `reach` (MODEL.md:
    /// stroke_max − 0.01 m). Both models get exact gravity; `reach` must be a state the
    /// guards of both allow (r ≥ r_min, θs = reach/k within the slide guard).
    pub fn try_new(
        inner: Model<T>,
        inner_cups: SuctionCups<T>,
        outer: Model<T>,
        outer_cups: SuctionCups<T>,
        reach: T,
    ) -> Result<Self, ParamError> {
        let reach = check("reach", reach, Limit::POSITIVE)?;
        let exact = |m: Model<T>| -> Result<Model<T>, ParamError> {
            Model::try_new(m.params().with_gravity(Gravity::Exact)?, *m.guards())
        };
        let movers = [exact(inner)?, exact(outer)?];
        let mut theta_s = [T::zero(); 2];
        for ((i, m), slot) in movers.iter().enumerate().zip(theta_s.iter_mut()) {
            let t = reach / m.params().k();
            let q = Vector3::new(T::zero(), t, T::zero());
            if m.check_q(&q).is_err() {
                let r_min = crate::to_f64(m.guards().r_min);
                let hi = m
                    .guards()
                    .slide
                    .map_or(f64::INFINITY, |(_, hi)| crate::to_f64(hi * m.params().k()));
                let limit = Limit::Within {
                    lo: r_min,
                    hi,
                    lo_open: false,
                    hi_open: false,
                };
                return Err(ParamError::new("reach", crate::to_f64(reach), limit).at(i));
            }
            *slot = t;
        }
        Ok(Self {
            movers,
            holders: [outer_cups, inner_cups],
            theta_s,
        })
    }

    /// m_s at the angle `phi` from the crown (rad, any value: it is wrapped to the ring, and
    /// α = |φ|). A fault for a non-finite φ, never a non-finite margin.
    pub fn at(&self, phi: T) -> Result<StaticMargin<T>, Fault> {
        if !phi.is_finite() {
            return Err(Fault::NonFinite { input: "phi" });
        }
        let tau = T::two_pi();
        let wrapped = phi - tau * (phi / tau).round();
        // |φ| on the ring; rounding at ±π can leave an ulp beyond, which the guard refuses
        let alpha = wrapped.abs().min(T::pi());
        let zero = Vector3::zeros();
        let mut worst: Option<StaticMargin<T>> = None;
        let stances = self
            .movers
            .iter()
            .zip(&self.holders)
            .zip(&self.theta_s)
            .zip([Holder::Outer, Holder::Inner]);
        for (((mover, cups), theta_s), holder) in stances {
            let model = mover
                .with_alpha(alpha)
                .map_err(|_| Fault::NonFinite { input: "phi" })?;
            for k in 0..HEADINGS {
                let psi = T::two_pi() * c::<T>(f64::from(k)) / c::<T>(f64::from(HEADINGS));
                let q = Vector3::new(psi, *theta_s, T::zero());
                let a = adhesion(&model, cups, &q, &zero, &zero, &zero)?;
                if worst.is_none_or(|w| a.margin < w.margin) {
                    worst = Some(StaticMargin {
                        margin: a.margin,
                        limit: a.limit,
                        holder,
                        heading: k,
                    });
                }
            }
        }
        worst.ok_or(Fault::NonFinite { input: "phi" })
    }
}

#[cfg(test)]
mod tests;
