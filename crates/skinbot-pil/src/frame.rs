//! The frames: their fixed little-endian layouts, the CRC-32 and the COBS framing.

use crate::bytes::{Get, Put};
use crate::config::Config;

/// The protocol's version, byte 0 of every frame.
pub const VERSION: u8 = 1;

/// Kind bytes (byte 1).
const KIND_CONFIG: u8 = 0x01;
const KIND_SAMPLE: u8 = 0x02;
const KIND_CONFIG_REPLY: u8 = 0x81;
const KIND_COMMAND: u8 = 0x82;

/// Bytes of a frame around its payload: version, kind, and the CRC-32.
const OVERHEAD: usize = 2 + 4;
/// A [`Config`] frame's length, decoded (version, kind, payload, CRC).
pub const CONFIG_LEN: usize = OVERHEAD + 12 + 45 * 4;
/// A [`Sample`] frame's length, decoded.
pub const SAMPLE_LEN: usize = OVERHEAD + 8 + 15 * 4;
/// A [`Command`] frame's length, decoded.
pub const COMMAND_LEN: usize = OVERHEAD + 28;
/// A [`ConfigReply`] frame's length, decoded.
pub const CONFIG_REPLY_LEN: usize = OVERHEAD + 28;
/// The longest frame, decoded.
pub const MAX_FRAME: usize = CONFIG_LEN;
/// The longest frame on the wire: COBS adds a byte every 254 and one more, and the two
/// delimiting zeros.
pub const MAX_WIRE: usize = MAX_FRAME + MAX_FRAME / 254 + 1 + 2;

/// The state the host sends each control period (host → firmware).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Sequence number: the period's tick + 1 (the configuration is 0).
    pub seq: u32,
    /// The control tick k (t = k · period).
    pub tick: u32,
    /// q, rad.
    pub q: [f32; 3],
    /// q̇, rad/s.
    pub qd: [f32; 3],
    /// x_d, m.
    pub x_d: [f32; 3],
    /// ẋ_d, m/s.
    pub xdot_d: [f32; 3],
    /// ẍ_d, m/s².
    pub xddot_d: [f32; 3],
}

/// What the firmware's link is doing (a [`Command`]'s status).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The controller ran on this period's sample.
    Ok = 0,
    /// The controller ran and faulted (`code`: [`crate::fault_code`]); τ is its last good one.
    Fault = 1,
    /// A frame was refused (`code`: the [`Refusal`]); τ is the last good one, held.
    Holding = 2,
    /// Held too long, or not configured: τ is zero until the next configuration.
    Stopped = 3,
}

/// Why the firmware refused what it received (a [`Command`]'s `code` when holding or stopped).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// Not valid COBS.
    Framing = 16,
    /// Shorter or longer than its kind's frame.
    Length = 17,
    /// The CRC-32 does not match.
    Crc = 18,
    /// Another protocol version.
    Version = 19,
    /// A kind the firmware does not take.
    Kind = 20,
    /// A sample no newer than the last good one (late, or repeated).
    Late = 21,
    /// Longer than any frame (bytes dropped until the next zero).
    TooLong = 22,
    /// A sample before a valid configuration.
    NotConfigured = 23,
    /// Stopped: more than [`crate::MAX_HOLD`] periods without a good sample.
    LinkLost = 32,
}

impl Refusal {
    /// All of them.
    pub const ALL: [Refusal; 9] = [
        Refusal::Framing,
        Refusal::Length,
        Refusal::Crc,
        Refusal::Version,
        Refusal::Kind,
        Refusal::Late,
        Refusal::TooLong,
        Refusal::NotConfigured,
        Refusal::LinkLost,
    ];

    /// Its name in summaries (`"crc"`, `"late"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Refusal::Framing => "framing",
            Refusal::Length => "length",
            Refusal::Crc => "crc",
            Refusal::Version => "version",
            Refusal::Kind => "kind",
            Refusal::Late => "late",
            Refusal::TooLong => "too_long",
            Refusal::NotConfigured => "not_configured",
            Refusal::LinkLost => "link_lost",
        }
    }

    /// The refusal of a code byte.
    pub fn of(code: u8) -> Option<Refusal> {
        Refusal::ALL.into_iter().find(|r| *r as u8 == code)
    }
}

/// The firmware's answer to a [`Sample`] (firmware → host).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// The sample's sequence number (for a refusal: the last good sample's).
    pub seq: u32,
    /// What the link is doing.
    pub status: Status,
    /// The fault code ([`Status::Fault`]) or the [`Refusal`] (holding, stopped); 0 when ok.
    pub code: u8,
    /// The joint torque to apply, N·m.
    pub tau: [f32; 3],
    /// The controller step's cost: instructions under QEMU's `-icount`, DWT cycles on a board
    /// (0 when the controller did not run).
    pub cost: u32,
    /// Segments refused since the configuration.
    pub refused: u32,
}

/// The firmware's answer to a [`Config`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigReply {
    /// The configuration's sequence number.
    pub seq: u32,
    /// Whether skinbot-core's checks took it.
    pub ok: bool,
    /// The refused parameter's name (ASCII, zero-padded), when refused.
    pub param: [u8; 16],
    /// Its element's index (0xFF: none).
    pub index: u8,
    /// The refused value, SI units.
    pub value: f32,
}

impl ConfigReply {
    /// The refused parameter's name.
    pub fn param_name(&self) -> &str {
        let n = self.param.iter().position(|b| *b == 0).unwrap_or(16);
        core::str::from_utf8(self.param.get(..n).unwrap_or(&[])).unwrap_or("?")
    }
}

/// One frame, decoded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Frame {
    /// Host → firmware, at reset.
    Config(Config),
    /// Host → firmware, each period.
    Sample(Sample),
    /// Firmware → host, after a configuration.
    ConfigReply(ConfigReply),
    /// Firmware → host, after each sample or refused segment.
    Command(Command),
}

/// The frame's bytes, decoded (version, kind, payload, CRC-32 of what precedes it); its
/// length.
fn raw(frame: &Frame, buf: &mut [u8; MAX_FRAME]) -> usize {
    let mut p = Put::new(buf);
    p.u8(VERSION);
    match frame {
        Frame::Config(c) => {
            p.u8(KIND_CONFIG);
            c.put(&mut p);
        }
        Frame::Sample(s) => {
            p.u8(KIND_SAMPLE);
            p.u32(s.seq);
            p.u32(s.tick);
            for v in [&s.q, &s.qd, &s.x_d, &s.xdot_d, &s.xddot_d] {
                p.f32s(v);
            }
        }
        Frame::Command(c) => {
            p.u8(KIND_COMMAND);
            p.u32(c.seq);
            p.u8(c.status as u8);
            p.u8(c.code);
            p.bytes(&[0, 0]);
            p.f32s(&c.tau);
            p.u32(c.cost);
            p.u32(c.refused);
        }
        Frame::ConfigReply(r) => {
            p.u8(KIND_CONFIG_REPLY);
            p.u32(r.seq);
            p.u8(u8::from(!r.ok));
            p.u8(r.index);
            p.bytes(&[0, 0]);
            p.f32s(&[r.value]);
            p.bytes(&r.param);
        }
    }
    let n = p.len();
    let crc = crc32fast::hash(buf.get(..n).unwrap_or(&[]));
    if let Some(dst) = buf.get_mut(n..n + 4) {
        dst.copy_from_slice(&crc.to_le_bytes());
    }
    n + 4
}

/// `frame` on the wire: a zero, its bytes COBS-encoded, a zero. Returns the length written
/// into `out`.
pub fn encode(frame: &Frame, out: &mut [u8; MAX_WIRE]) -> usize {
    let mut buf = [0u8; MAX_FRAME];
    let n = raw(frame, &mut buf);
    out[0] = 0;
    let body = out.get_mut(1..MAX_WIRE - 1).unwrap_or(&mut []);
    let m = cobs::try_encode(buf.get(..n).unwrap_or(&[]), body).unwrap_or(0);
    if let Some(z) = out.get_mut(1 + m) {
        *z = 0;
    }
    m + 2
}

/// The frame of one segment of the wire (the COBS bytes between two zeros), or why it is
/// refused. Checked in this order: its length (`too_long`), COBS, a frame too short to hold
/// a CRC (`length`), the CRC-32, the version, the kind and its length.
pub fn decode(segment: &[u8]) -> Result<Frame, Refusal> {
    let mut buf = [0u8; MAX_WIRE];
    let body = unframe(segment, &mut buf)?;
    let mut g = Get::new(body);
    if g.u8() != Some(VERSION) {
        return Err(Refusal::Version);
    }
    let kind = g.u8().ok_or(Refusal::Length)?;
    let want = match kind {
        KIND_CONFIG => CONFIG_LEN,
        KIND_SAMPLE => SAMPLE_LEN,
        KIND_COMMAND => COMMAND_LEN,
        KIND_CONFIG_REPLY => CONFIG_REPLY_LEN,
        _ => return Err(Refusal::Kind),
    };
    // (the frame's length: its body and the CRC)
    if body.len() + 4 != want {
        return Err(Refusal::Length);
    }
    let frame = match kind {
        KIND_CONFIG => Config::get(&mut g).map(Frame::Config),
        KIND_SAMPLE => Sample::get(&mut g).map(Frame::Sample),
        KIND_COMMAND => Command::get(&mut g).map(Frame::Command),
        _ => ConfigReply::get(&mut g).map(Frame::ConfigReply),
    };
    frame.ok_or(Refusal::Length)
}

/// The body (version, kind, payload) of the frame of one segment of the wire, decoded into
/// `buf`, or why it is refused: its length (`too_long`), COBS, a frame too short to hold a
/// CRC (`length`), the CRC-32 of the body.
fn unframe<'a>(segment: &[u8], buf: &'a mut [u8; MAX_WIRE]) -> Result<&'a [u8], Refusal> {
    // the longest frame's COBS bytes, without its two zeros
    if segment.len() > MAX_WIRE - 2 {
        return Err(Refusal::TooLong);
    }
    let n = cobs::decode(segment, buf)
        .map_err(|_| Refusal::Framing)?
        .frame_size();
    let bytes = buf.get(..n).ok_or(Refusal::Framing)?;
    if n < OVERHEAD {
        return Err(Refusal::Length);
    }
    let (body, crc) = bytes.split_at(n - 4);
    let mut c = Get::new(crc);
    if c.u32() != Some(crc32fast::hash(body)) {
        return Err(Refusal::Crc);
    }
    Ok(body)
}

impl Sample {
    /// A sample's payload (`None`: too short).
    fn get(g: &mut Get<'_>) -> Option<Sample> {
        Some(Sample {
            seq: g.u32()?,
            tick: g.u32()?,
            q: g.f32s()?,
            qd: g.f32s()?,
            x_d: g.f32s()?,
            xdot_d: g.f32s()?,
            xddot_d: g.f32s()?,
        })
    }
}

impl Command {
    /// A command's payload (`None`: too short, or a status byte of none of the statuses).
    fn get(g: &mut Get<'_>) -> Option<Command> {
        let seq = g.u32()?;
        let status = match g.u8()? {
            0 => Status::Ok,
            1 => Status::Fault,
            2 => Status::Holding,
            3 => Status::Stopped,
            _ => return None,
        };
        let code = g.u8()?;
        g.array::<2>()?;
        Some(Command {
            seq,
            status,
            code,
            tau: g.f32s()?,
            cost: g.u32()?,
            refused: g.u32()?,
        })
    }
}

impl ConfigReply {
    /// A configuration reply's payload (`None`: too short).
    fn get(g: &mut Get<'_>) -> Option<ConfigReply> {
        let seq = g.u32()?;
        let ok = g.u8()? == 0;
        let index = g.u8()?;
        g.array::<2>()?;
        let value = g.f32()?;
        Some(ConfigReply {
            seq,
            ok,
            index,
            value,
            param: g.array()?,
        })
    }
}
