//! Seeded fault injection on the link, in each direction: a frame is dropped, corrupted (one
//! bit flipped), delayed by whole periods, or delivered; and bursts of dropped frames.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// What the injector asks for, in both directions.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Faults {
    /// Probability that a frame is lost.
    pub drop: f64,
    /// Probability that a frame has one bit flipped.
    pub corrupt: f64,
    /// Probability that a frame arrives `delay_periods` periods late.
    pub delay: f64,
    /// How late a delayed frame arrives, periods (≥ 1).
    pub delay_periods: u32,
    /// The draws' seed.
    pub seed: u64,
    /// Host → firmware frames lost in a row from a tick: (tick, count).
    pub burst: Option<(u64, u32)>,
}

/// A frame's fate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    /// Delivered as it is.
    Deliver,
    /// Lost.
    Drop,
    /// One bit flipped: the byte at this index of the frame's COBS body, that bit.
    Corrupt(usize, u8),
    /// Delivered this many periods late.
    Delay(u32),
}

/// Frames of one direction, by fate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Counts {
    /// Frames sent (host → firmware: built; firmware → host: received from the link).
    pub frames: u64,
    /// Lost by injection.
    pub dropped: u64,
    /// Corrupted by injection.
    pub corrupted: u64,
    /// Delayed by injection.
    pub delayed: u64,
}

/// The injector of one direction: its own stream of draws from the seed.
pub struct Injector {
    rng: ChaCha8Rng,
    faults: Faults,
    /// What it did.
    pub counts: Counts,
}

impl Injector {
    /// The injector of direction `stream` (0: host → firmware, 1: firmware → host).
    pub fn new(faults: Faults, stream: u64) -> Injector {
        let mut rng = ChaCha8Rng::seed_from_u64(faults.seed);
        rng.set_stream(stream);
        Injector {
            rng,
            faults,
            counts: Counts::default(),
        }
    }

    fn uniform(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// The fate of a frame whose COBS body is `len` bytes long, at `tick` (a burst applies to
    /// the host → firmware direction only: `in_burst`).
    pub fn fate(&mut self, len: usize, in_burst: bool) -> Fate {
        self.counts.frames += 1;
        // one draw a frame, whatever the probabilities, so that a seed gives the same fates
        // to the same frames when only one probability changes
        let u = self.uniform();
        let (i, bit) = (self.rng.next_u64(), self.rng.next_u64());
        let f = &self.faults;
        let fate = if in_burst || u < f.drop {
            Fate::Drop
        } else if u < f.drop + f.corrupt && len > 0 {
            Fate::Corrupt((i % len as u64) as usize, (bit % 8) as u8)
        } else if u < f.drop + f.corrupt + f.delay {
            Fate::Delay(f.delay_periods.max(1))
        } else {
            Fate::Deliver
        };
        match fate {
            Fate::Drop => self.counts.dropped += 1,
            Fate::Corrupt(..) => self.counts.corrupted += 1,
            Fate::Delay(_) => self.counts.delayed += 1,
            Fate::Deliver => {}
        }
        fate
    }
}

/// `wire` (a zero, a COBS body, a zero) with its fate applied to the body's byte `i`.
pub fn corrupt(wire: &[u8], i: usize, bit: u8) -> Vec<u8> {
    let mut w = wire.to_vec();
    if let Some(b) = w.get_mut(1 + i) {
        *b ^= 1 << bit;
    }
    w
}
