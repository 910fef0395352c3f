//! A direct protobuf encoder for skinbot's three per-sample messages, which are most of a log.
//! prost's generic encoder walks each nested `Xyz` twice (its length, then its fields) and
//! writes a byte at a time; this one writes the same bytes from the known layout of
//! `proto/skinbot.proto` (every tag below 16, every nested message shorter than 128 bytes)
//! in a fraction of the time (profiled). The tests check it byte for byte against prost.

use foxglove::messages::Timestamp;

use crate::messages::{
    Adhesion, Cartesian, Controller, Gait, Joint, JointState, PhaseEnd, Pil, RobotDescription,
    StaticMargin, Xyz,
};

const VARINT: u8 = 0;
const LEN: u8 = 2;
const FIXED32: u8 = 5;

/// The key byte of field `tag` (< 16) with wire type `wire`.
const fn key(tag: u8, wire: u8) -> u8 {
    (tag << 3) | wire
}

fn varint(buf: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        buf.push((v as u8) | 0x80);
        v >>= 7;
    }
    buf.push(v as u8);
}

fn varint_len(v: u64) -> usize {
    // 1 byte per started 7 bits; 0 takes one byte
    (64 - (v | 1).leading_zeros() as usize).div_ceil(7)
}

/// A proto3 `float` field: left out when it equals 0 (as prost does, −0.0 included).
fn float(buf: &mut Vec<u8>, tag: u8, v: f32) {
    if v != 0.0 {
        buf.push(key(tag, FIXED32));
        buf.extend_from_slice(&v.to_le_bytes());
    }
}

/// A nested message of three floats (`Xyz`, `Joint`): always written, as prost writes a
/// required message field.
fn three(buf: &mut Vec<u8>, tag: u8, v: [f32; 3]) {
    // assembled on the stack and appended at once: one capacity check, not eight
    let mut b = [0u8; 17];
    b[0] = key(tag, LEN);
    let mut n = 2;
    for (field, x) in (1..).zip(v) {
        if x != 0.0 {
            let [b0, b1, b2, b3] = x.to_le_bytes();
            if let Some(slot) = b.get_mut(n..n + 5) {
                slot.copy_from_slice(&[key(field, FIXED32), b0, b1, b2, b3]);
            }
            n += 5;
        }
    }
    b[1] = (n - 2) as u8;
    buf.extend_from_slice(&b[..n]);
}

fn xyz(buf: &mut Vec<u8>, tag: u8, v: &Xyz) {
    three(buf, tag, [v.x, v.y, v.z]);
}

fn joint(buf: &mut Vec<u8>, tag: u8, v: &Joint) {
    three(buf, tag, [v.r, v.s, v.p]);
}

/// A `google.protobuf.Timestamp` as the `foxglove` crate writes it (`sec`, `nsec` as
/// varints, each left out when 0).
fn timestamp(buf: &mut Vec<u8>, tag: u8, t: &Timestamp) {
    let (sec, nsec) = (u64::from(t.sec()), u64::from(t.nsec()));
    let part = |v: u64| if v == 0 { 0 } else { 1 + varint_len(v) };
    buf.push(key(tag, LEN));
    buf.push((part(sec) + part(nsec)) as u8);
    if sec != 0 {
        buf.push(key(1, VARINT));
        varint(buf, sec);
    }
    if nsec != 0 {
        buf.push(key(2, VARINT));
        varint(buf, nsec);
    }
}

/// A proto3 `string` field: left out when empty.
fn string(buf: &mut Vec<u8>, tag: u8, s: &str) {
    if !s.is_empty() {
        buf.push(key(tag, LEN));
        varint(buf, s.len() as u64);
        buf.extend_from_slice(s.as_bytes());
    }
}

/// Appends the message's protobuf encoding to `buf`.
pub(crate) trait Wire {
    /// Appends the encoding to `buf`.
    fn wire(&self, buf: &mut Vec<u8>);
}

impl Wire for JointState {
    fn wire(&self, buf: &mut Vec<u8>) {
        buf.reserve(80);
        timestamp(buf, 1, &self.timestamp);
        joint(buf, 2, &self.q);
        joint(buf, 3, &self.qd);
        joint(buf, 4, &self.tau);
    }
}

impl Wire for Cartesian {
    fn wire(&self, buf: &mut Vec<u8>) {
        buf.reserve(128);
        timestamp(buf, 1, &self.timestamp);
        xyz(buf, 2, &self.x);
        xyz(buf, 3, &self.xdot);
        xyz(buf, 4, &self.x_d);
        xyz(buf, 5, &self.xdot_d);
        xyz(buf, 6, &self.e1);
        xyz(buf, 7, &self.e2);
    }
}

impl Wire for Controller {
    fn wire(&self, buf: &mut Vec<u8>) {
        buf.reserve(256 + self.controller.len());
        timestamp(buf, 1, &self.timestamp);
        string(buf, 2, &self.controller);
        xyz(buf, 3, &self.fx);
        xyz(buf, 4, &self.barrier);
        xyz(buf, 5, &self.estimate);
        xyz(buf, 6, &self.damping);
        xyz(buf, 7, &self.switching);
        xyz(buf, 8, &self.f_true);
        float(buf, 9, self.v1);
        xyz(buf, 10, &self.barrier_usage);
        xyz(buf, 11, &self.b);
        xyz(buf, 12, &self.minus_b);
        float(buf, 13, self.theta_norm);
        xyz(buf, 14, &self.alpha_virtual);
        float(buf, 15, self.slope_deg);
    }
}

impl Wire for Adhesion {
    fn wire(&self, buf: &mut Vec<u8>) {
        buf.reserve(96 + self.limit.len());
        timestamp(buf, 1, &self.timestamp);
        float(buf, 2, self.normal_force);
        float(buf, 3, self.margin);
        string(buf, 4, &self.limit);
        float(buf, 5, self.detach);
        float(buf, 6, self.slip);
        float(buf, 7, self.tip);
        float(buf, 8, self.twist);
        float(buf, 9, self.shear);
        xyz(buf, 10, &self.force);
        xyz(buf, 11, &self.moment);
    }
}

impl Wire for RobotDescription {
    fn wire(&self, buf: &mut Vec<u8>) {
        string(buf, 1, &self.data);
    }
}

/// A walk's `/gait/margin`, once: prost's own encoder.
impl Wire for StaticMargin {
    fn wire(&self, buf: &mut Vec<u8>) {
        prost::Message::encode_raw(self, buf);
    }
}

/// A walk's `/gait` message: one more per sample, with strings; prost's own encoder (the
/// direct one is for the three messages that are most of a log).
impl Wire for Gait {
    fn wire(&self, buf: &mut Vec<u8>) {
        prost::Message::encode_raw(self, buf);
    }
}

/// One message per PIL exchange: prost's own encoder.
impl Wire for Pil {
    fn wire(&self, buf: &mut Vec<u8>) {
        prost::Message::encode_raw(self, buf);
    }
}

/// One message per phase: prost's own encoder.
impl Wire for PhaseEnd {
    fn wire(&self, buf: &mut Vec<u8>) {
        prost::Message::encode_raw(self, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message;

    /// Random floats, with 0, −0, NaN, ±∞ and subnormals among them often.
    struct Gen(u64);

    impl Gen {
        fn next(&mut self) -> u64 {
            // splitmix64
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn f(&mut self) -> f32 {
            let r = self.next();
            match r % 8 {
                0 => 0.0,
                1 => -0.0,
                2 => [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e-42][(r >> 8) as usize % 4],
                _ => f32::from_bits((r >> 16) as u32),
            }
        }
        fn xyz(&mut self) -> Xyz {
            Xyz {
                x: self.f(),
                y: self.f(),
                z: self.f(),
            }
        }
        fn joint(&mut self) -> Joint {
            Joint {
                r: self.f(),
                s: self.f(),
                p: self.f(),
            }
        }
        fn time(&mut self) -> Timestamp {
            let r = self.next();
            let sec = match r % 4 {
                0 => 0,
                1 => u32::MAX,
                _ => (r >> 8) as u32 % 100_000,
            };
            let nsec = if r & 0x10 == 0 {
                0
            } else {
                (r >> 40) as u32 % 1_000_000_000
            };
            Timestamp::new(sec, nsec)
        }
    }

    fn same<M: Message + Wire + std::fmt::Debug>(m: &M) {
        let mut ours = Vec::new();
        m.wire(&mut ours);
        assert_eq!(ours, m.encode_to_vec(), "{m:?}");
    }

    /// The direct encoder writes exactly prost's bytes, for every message, over random values
    /// and every special float (a key, a length or a skipped zero off by one turns it red).
    #[test]
    fn same_bytes_as_prost() {
        let mut g = Gen(7);
        for i in 0..20_000 {
            same(&JointState {
                timestamp: g.time(),
                q: g.joint(),
                qd: g.joint(),
                tau: g.joint(),
            });
            same(&Cartesian {
                timestamp: g.time(),
                x: g.xyz(),
                xdot: g.xyz(),
                x_d: g.xyz(),
                xdot_d: g.xyz(),
                e1: g.xyz(),
                e2: g.xyz(),
            });
            let name = ["", "smc", "blf-fuzzy", &"n".repeat(200)][i % 4].to_string();
            same(&RobotDescription {
                data: name.repeat(i % 3),
            });
            same(&Adhesion {
                timestamp: g.time(),
                normal_force: g.f(),
                margin: g.f(),
                limit: name.clone(),
                detach: g.f(),
                slip: g.f(),
                tip: g.f(),
                twist: g.f(),
                shear: g.f(),
                force: g.xyz(),
                moment: g.xyz(),
            });
            same(&Controller {
                timestamp: g.time(),
                controller: name,
                fx: g.xyz(),
                barrier: g.xyz(),
                estimate: g.xyz(),
                damping: g.xyz(),
                switching: g.xyz(),
                f_true: g.xyz(),
                v1: g.f(),
                barrier_usage: g.xyz(),
                b: g.xyz(),
                minus_b: g.xyz(),
                theta_norm: g.f(),
                alpha_virtual: g.xyz(),
                slope_deg: g.f(),
            });
        }
    }

    #[test]
    fn varint_lengths() {
        for (v, n) in [
            (0u64, 1),
            (1, 1),
            (127, 1),
            (128, 2),
            (16_383, 2),
            (16_384, 3),
            (u32::MAX as u64, 5),
            (u64::MAX, 10),
        ] {
            let mut b = Vec::new();
            varint(&mut b, v);
            assert_eq!((b.len(), varint_len(v)), (n, n), "{v}");
        }
    }
}
