//! The firmware's side of the link: every segment received answered, the controller run only
//! on a sample it verified, and the fault contract kept.

use nalgebra::Vector3;
use skinbot_core::{ControlInput, RefSample};

use crate::config::Ctl;
use crate::frame::{
    decode, encode, Command, ConfigReply, Frame, Refusal, Sample, Status, MAX_WIRE,
};

/// Periods the firmware holds the last good torque without a good sample before it stops.
pub const MAX_HOLD: u32 = 3;

/// Measures the cost of the controller's step: instructions under QEMU's `-icount`, DWT
/// cycles on a board.
pub trait Meter {
    /// Runs `f` and returns its cost.
    fn measure(&mut self, f: &mut dyn FnMut()) -> u32;
}

/// A meter that measures nothing (cost 0): the host's.
pub struct NoMeter;

impl Meter for NoMeter {
    fn measure(&mut self, f: &mut dyn FnMut()) -> u32 {
        f();
        0
    }
}

/// The firmware's link state: its controller (after a valid configuration), the last good
/// sample and torque, and the periods held since.
#[derive(Clone, Debug)]
pub struct Station {
    ctl: Option<Ctl>,
    last_seq: u32,
    last_tau: [f32; 3],
    /// Refused segments since the last good sample.
    misses: u32,
    stopped: bool,
    refused: u32,
}

impl Default for Station {
    fn default() -> Self {
        Self::new()
    }
}

fn f3(v: &[f32; 3]) -> Vector3<f32> {
    Vector3::new(v[0], v[1], v[2])
}

impl Station {
    /// At reset: not configured (every sample is answered `stopped`).
    pub const fn new() -> Self {
        Station {
            ctl: None,
            last_seq: 0,
            last_tau: [0.0; 3],
            misses: 0,
            stopped: true,
            refused: 0,
        }
    }

    /// Answers one segment of the wire (the bytes between two zeros): writes the reply,
    /// framed, into `out` and returns its length (0 for an empty segment, which is only two
    /// zeros in a row).
    pub fn handle(
        &mut self,
        segment: &[u8],
        meter: &mut dyn Meter,
        out: &mut [u8; MAX_WIRE],
    ) -> usize {
        if segment.is_empty() {
            return 0;
        }
        let reply = match decode(segment) {
            Ok(Frame::Config(c)) => self.configure(&c),
            Ok(Frame::Sample(s)) => self.sample(&s, meter),
            Ok(_) => self.refuse(Refusal::Kind),
            Err(r) => self.refuse(r),
        };
        encode(&reply, out)
    }

    fn configure(&mut self, c: &crate::Config) -> Frame {
        let built = c.build();
        *self = Station::new();
        let mut reply = ConfigReply {
            seq: c.seq,
            ok: built.is_ok(),
            param: [0; 16],
            index: 0xFF,
            value: 0.0,
        };
        match built {
            Ok(ctl) => {
                self.ctl = Some(ctl);
                self.stopped = false;
            }
            Err(e) => {
                for (d, s) in reply.param.iter_mut().zip(e.param.bytes()) {
                    *d = s;
                }
                reply.index = e.index.map_or(0xFF, |i| u8::try_from(i).unwrap_or(0xFE));
                reply.value = e.value as f32;
            }
        }
        Frame::ConfigReply(reply)
    }

    fn command(&self, status: Status, code: u8, tau: [f32; 3], cost: u32) -> Frame {
        Frame::Command(Command {
            seq: self.last_seq,
            status,
            code,
            tau,
            cost,
            refused: self.refused,
        })
    }

    /// A segment refused: counted, and held (or stopped, after [`MAX_HOLD`]).
    fn refuse(&mut self, why: Refusal) -> Frame {
        self.refused = self.refused.saturating_add(1);
        self.misses = self.misses.saturating_add(1);
        if self.ctl.is_none() {
            return self.command(Status::Stopped, Refusal::NotConfigured as u8, [0.0; 3], 0);
        }
        if self.stopped || self.misses > MAX_HOLD {
            self.stopped = true;
            return self.command(Status::Stopped, Refusal::LinkLost as u8, [0.0; 3], 0);
        }
        self.command(Status::Holding, why as u8, self.last_tau, 0)
    }

    fn sample(&mut self, s: &Sample, meter: &mut dyn Meter) -> Frame {
        if self.ctl.is_none() {
            return self.refuse(Refusal::NotConfigured);
        }
        if self.stopped {
            return self.refuse(Refusal::LinkLost);
        }
        if s.seq <= self.last_seq {
            return self.refuse(Refusal::Late);
        }
        // the periods since the last good sample that brought none: a gap in the sequence
        let gap = s.seq - self.last_seq - 1;
        if gap.max(self.misses) > MAX_HOLD {
            self.stopped = true;
            self.last_seq = s.seq;
            return self.refuse(Refusal::LinkLost);
        }
        let input = ControlInput {
            q: f3(&s.q),
            qd: f3(&s.qd),
            reference: RefSample {
                pos: f3(&s.x_d),
                vel: f3(&s.xdot_d),
                acc: f3(&s.xddot_d),
            },
        };
        let mut outcome = None;
        let cost = match &mut self.ctl {
            Some(Ctl::Blf(c, st)) => meter.measure(&mut || {
                outcome = Some(
                    c.step(st, &input)
                        .map(|o| o.tau)
                        .map_err(|f| (f, st.last_tau())),
                );
            }),
            Some(Ctl::Smc(c, st)) => meter.measure(&mut || {
                outcome = Some(
                    c.step(st, &input)
                        .map(|o| o.tau)
                        .map_err(|f| (f, st.last_tau())),
                );
            }),
            None => 0,
        };
        self.last_seq = s.seq;
        self.misses = 0;
        let arr = |v: Vector3<f32>| [v.x, v.y, v.z];
        match outcome {
            Some(Ok(tau)) => {
                self.last_tau = arr(tau);
                self.command(Status::Ok, 0, self.last_tau, cost)
            }
            Some(Err((f, held))) => {
                self.last_tau = arr(held);
                self.command(Status::Fault, crate::fault_code(&f), self.last_tau, cost)
            }
            None => self.command(Status::Stopped, Refusal::NotConfigured as u8, [0.0; 3], 0),
        }
    }
}
