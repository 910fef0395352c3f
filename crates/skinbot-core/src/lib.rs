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

pub mod blf;
pub mod controller;
pub mod dynamics;
pub mod fault;
pub mod fuzzy;
pub mod kinematics;
pub mod params;
pub mod reference;
pub mod smc;

pub use controller::{ControlInput, ControlOutput, Controller};
pub use dynamics::CartesianDynamics;
pub use fault::{Axis, Fault, ParamError};
pub use params::{Guards, Model, RobotParams};

/// Scalar type of every model function: `f32` on a Cortex-M4F, `f64` on a desktop.
pub trait Real: nalgebra::RealField + Copy {}
impl<T: nalgebra::RealField + Copy> Real for T {}

/// Converts an `f64` constant to the scalar type.
#[inline(always)]
pub(crate) fn c<T: Real>(v: f64) -> T {
    nalgebra::convert(v)
}

/// Converts a scalar to `f32` for fault reports (values in faults are for humans, not maths).
#[inline]
pub(crate) fn to_f32<T: Real>(v: T) -> f32 {
    let w: Option<f64> = v.to_subset();
    match w {
        Some(x) => x as f32,
        None => f32::NAN,
    }
}

#[cfg(test)]
pub(crate) mod testutil;

#[cfg(test)]
mod proptests;
