//! Processor in the loop: the serial protocol between skinbot's simulated plant (the host) and
//! the controller running on the robot's microcontroller (the firmware), and the firmware's
//! side of it, [`Station`], so that the host and the firmware share one definition.
//! `firmware/PROTOCOL.md` documents every byte.
//!
//! - A frame is `version, kind, payload, CRC-32` (little-endian), COBS-encoded and sent
//!   between two zero bytes, so that a receiver resynchronises on the next zero after garbage.
//! - The host sends a [`Config`] at reset, then a [`Sample`] every control period; the
//!   firmware answers each with a [`ConfigReply`] or a [`Command`].
//! - The fault contract: a frame the firmware cannot verify is never given to the controller;
//!   a lost, late or corrupt frame makes it hold the last good torque for at most
//!   [`MAX_HOLD`] periods, then stop (zero torque) until the next [`Config`].
//!
//! `no_std`, no heap, no panicking paths in the firmware's use.

#![no_std]
#![deny(missing_docs)]

mod bytes;
mod config;
mod frame;
mod station;

pub use config::{Config, ControllerCode, GravityCode};
pub use frame::{
    decode, encode, Command, ConfigReply, Frame, Refusal, Sample, Status, COMMAND_LEN, CONFIG_LEN,
    CONFIG_REPLY_LEN, MAX_FRAME, MAX_WIRE, SAMPLE_LEN, VERSION,
};
pub use station::{Meter, NoMeter, Station, MAX_HOLD};

/// The fault code of a controller's fault in a [`Command`] (`status` = [`Status::Fault`]):
/// the core's table ([`skinbot_core::FaultKind::code`]).
pub fn fault_code(f: &skinbot_core::Fault) -> u8 {
    f.fault_kind().code()
}

/// The guard a fault code of [`fault_code`] names (`"barrier"`, ...), `"?"` for another.
pub fn fault_guard(code: u8) -> &'static str {
    skinbot_core::FaultKind::of_code(code).map_or("?", skinbot_core::FaultKind::guard)
}

#[cfg(test)]
mod tests;
