//! What a log is asked to hold: where it goes, its rate, its encoding ([`LogSpec`]), what it
//! says of its scenario ([`About`]), and whether it is a run on the plane ([`Plane`]) or a
//! walk on a fuselage.

use std::path::Path;

use nalgebra::Vector3;
use skinbot_sim::{Mission, Reference, SimConfig};

use crate::encoding::Encoding;

/// Where and how a run is logged.
#[derive(Clone, Copy, Debug)]
pub struct LogSpec<'a> {
    /// The MCAP file to write; none for a live view alone (`run --live --no-log`).
    pub path: Option<&'a Path>,
    /// Every `every`-th control tick is logged.
    pub every: u64,
    /// The message encoding.
    pub encoding: Encoding,
}

/// What a log says of the scenario of the run it holds (its metadata and its attachment).
#[derive(Clone, Copy, Debug)]
pub struct About<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// Its description.
    pub description: &'a str,
    /// The TOML it was read from (the effective one, its overrides applied): attached.
    pub source: &'a str,
    /// The controller the scenario selects (`compare` logs a run of the other one too).
    pub own_controller: &'static str,
}

/// A run on the plane, as its log draws it: its timing, the reference the desired path is
/// drawn from, and the barrier's bounds b.
#[derive(Clone, Copy)]
pub struct Plane<'a> {
    /// The timing.
    pub timing: &'a SimConfig,
    /// The reference.
    pub reference: &'a Reference,
    /// The barrier bounds b, m.
    pub bounds: Vector3<f64>,
}

/// What a log holds: a run on the plane, or a walk on a fuselage.
#[derive(Clone, Copy)]
pub(crate) enum Subject<'a> {
    /// `pil`: with the `/pil` channel.
    Plane {
        plane: Plane<'a>,
        pil: bool,
    },
    Walk(&'a Mission),
}
