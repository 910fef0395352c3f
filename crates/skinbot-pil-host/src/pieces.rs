//! Small pieces of the exchange: frames on the wire and answers compared and named.

use nalgebra::Vector3;
use skinbot_pil::{encode, Command, Frame, Refusal, Status, MAX_WIRE};

/// An answer's torque, N·m.
pub(crate) fn torque(c: &Command) -> Vector3<f64> {
    Vector3::new(
        f64::from(c.tau[0]),
        f64::from(c.tau[1]),
        f64::from(c.tau[2]),
    )
}

pub(crate) fn f3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The non-empty segments of bytes written to the link.
pub(crate) fn segments(bytes: &[u8]) -> Vec<&[u8]> {
    bytes.split(|b| *b == 0).filter(|s| !s.is_empty()).collect()
}

pub(crate) fn framed(f: &Frame) -> Vec<u8> {
    let mut out = [0u8; MAX_WIRE];
    let n = encode(f, &mut out);
    out.get(..n).unwrap_or(&[]).to_vec()
}

pub(crate) fn status_name(s: Status) -> &'static str {
    match s {
        Status::Ok => "ok",
        Status::Fault => "fault",
        Status::Holding => "holding",
        Status::Stopped => "stopped",
    }
}

pub(crate) fn code_name(c: &Command) -> &'static str {
    match c.status {
        Status::Ok => "",
        Status::Fault => skinbot_pil::fault_guard(c.code),
        _ => Refusal::of(c.code).map_or("?", Refusal::name),
    }
}

/// The two answers agree: everything but the cost, torques bit for bit.
pub(crate) fn same(a: &Command, b: &Command) -> bool {
    a.seq == b.seq
        && a.status == b.status
        && a.code == b.code
        && a.refused == b.refused
        && a.tau.map(f32::to_bits) == b.tau.map(f32::to_bits)
}
