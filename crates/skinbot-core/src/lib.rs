#![doc = include_str!("../README.md")]
#![no_std]
#![deny(missing_docs)]
// No panicking paths in library code: these lints are denied outside tests so that firmware
// built on this crate can prove (by link check) that `step` cannot panic.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod adhesion;
pub mod blf;
pub mod controller;
pub mod dynamics;
mod fastmath;
pub mod fault;
pub mod fuselage;
pub mod fuzzy;
pub mod kinematics;
pub mod limit;
pub mod margin_map;
pub mod params;
pub mod reference;
pub mod smc;
pub mod time;
pub mod validate;

#[cfg(any(test, feature = "fuzzing"))]
pub mod property;

// What a firmware author needs, at the crate root.
pub use adhesion::{adhesion, adhesion_at, Adhesion, AdhesionLimit, SuctionCups};
pub use blf::{BlfConfig, BlfGains, BlfState};
pub use controller::{ControlInput, ControlOutput, Controller, ControllerState};
pub use dynamics::CartesianDynamics;
pub use fault::{Axis, Fault, FaultKind};
pub use fuselage::{Fuselage, PlaneFrame, SkinPoint};
pub use fuzzy::FuzzyBasis;
pub use kinematics::JointTrig;
pub use margin_map::{Holder, MarginMap, StaticMargin};
pub use params::{Gravity, Guards, Model, RobotParams};
pub use reference::{Hold, RefSample, Sinusoid, Trajectory, Waypoints};
pub use smc::{SmcConfig, SmcGains, SmcState};
pub use time::{Period, Time};
pub use validate::{Limit, ParamError};

/// Scalar type of every model function: `f32` on a Cortex-M4F, `f64` on a desktop.
pub trait Real: nalgebra::RealField + Copy {}
impl<T: nalgebra::RealField + Copy> Real for T {}

/// Converts an `f64` constant to the scalar type.
#[inline(always)]
pub(crate) fn c<T: Real>(v: f64) -> T {
    nalgebra::convert(v)
}

/// Whether every value is finite, tested without a branch per value: x − x is 0 for a finite
/// x and NaN for ±∞ and NaN, so the sum of the differences is 0 exactly when all are finite
/// (a sum of zeros cannot overflow). Two operations a value, where `is_finite` and an
/// iterator's early exit cost five; the hot paths test a few dozen values a step.
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the test itself
pub(crate) fn all_finite<T: Real>(v: &[T]) -> bool {
    v.iter().fold(T::zero(), |acc, x| acc + (*x - *x)) == T::zero()
}

/// Converts a scalar to `f64` for error reports (exact for `f32` and `f64`).
#[inline]
pub(crate) fn to_f64<T: Real>(v: T) -> f64 {
    let w: Option<f64> = v.to_subset();
    w.unwrap_or(f64::NAN)
}

/// Converts a scalar to `f32` for fault reports (values in faults are for humans, not maths).
#[inline]
pub(crate) fn to_f32<T: Real>(v: T) -> f32 {
    to_f64(v) as f32
}

#[cfg(test)]
pub(crate) mod testutil;

#[cfg(test)]
mod proptests;

#[cfg(test)]
mod tests {
    /// Finite values of every size pass, one non-finite value anywhere fails, in both types.
    #[test]
    fn all_finite_finds_any_non_finite_value() {
        fn check<T: super::Real>(big: T, inf: T, nan: T) {
            let zero = T::zero();
            assert!(super::all_finite::<T>(&[]));
            assert!(super::all_finite(&[zero, -zero, big, -big, T::one()]));
            for bad in [inf, -inf, nan] {
                for at in 0..4 {
                    let mut v = [big, -big, zero, T::one()];
                    v[at] = bad;
                    assert!(!super::all_finite(&v), "{at}");
                }
            }
        }
        check(f64::MAX, f64::INFINITY, f64::NAN);
        check(f32::MAX, f32::INFINITY, f32::NAN);
    }
}
