//! What a log is asked to hold: where it goes, its rate, its encoding ([`LogSpec`]), and
//! whether it is a run on the plane or a walk on a fuselage.

use std::path::Path;

use skinbot_scenario::Mission;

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

/// What a log holds: a run on the plane, or a walk on a fuselage.
#[derive(Clone, Copy)]
pub(crate) enum Subject<'a> {
    Plane,
    Walk(&'a Mission),
}
