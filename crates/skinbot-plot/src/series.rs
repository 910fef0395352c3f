//! The time series of a run in bounded memory: a min/max envelope per quantity and axis in
//! at most [`BUCKETS`] time buckets, and a thinned 3-D path of at most [`PATH_POINTS`]
//! points, however long the run.
//!
//! A bucket holds `width` samples; when there are `2 × BUCKETS` of them, neighbours merge
//! and `width` doubles. A bucket keeps, per channel, its smallest and largest value with
//! their times, so a figure draws the exact envelope of the data (spikes included, which a
//! plain decimation would drop) from a few thousand points. The log is streamed once by
//! skinbot-log's reader, never read whole.

use std::path::Path;

use skinbot_log::messages::PhaseEnd;
use skinbot_log::reader::{Item, LoggedSample, Reader};
use skinbot_log::topics;
use skinbot_sim::Sample;

/// Buckets a figure is drawn from (about twice the pixel width of a panel).
pub const BUCKETS: usize = 2000;
/// Points of the thinned 3-D path.
pub const PATH_POINTS: usize = 4000;

/// Longest controller name kept from a log (it goes into every figure title).
const MAX_NAME: usize = 64;

/// The plotted quantities, each per axis (x, y, z; for τ: rotation, slide, pitch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Q {
    /// Position x, m.
    X = 0,
    /// Reference x_d, m.
    Xd = 1,
    /// Error e1, m.
    E1 = 2,
    /// Joint torque τ, N·m.
    Tau = 3,
    /// Fuzzy estimate Φ, N.
    Phi = 4,
    /// True unknown dynamics f, N.
    F = 5,
    /// The holder's adhesion: the contact force N (axis 0, N) and the margin (axis 1);
    /// from simulation samples (`compare --plot`), 0 when read from a log.
    Adhesion = 6,
}

const NQ: usize = 7;

/// One channel in one bucket: the extremes and when they happened.
#[derive(Clone, Copy, Debug)]
struct Extremes {
    t_min: f64,
    min: f64,
    t_max: f64,
    max: f64,
}

impl Extremes {
    fn new(t: f64, v: f64) -> Self {
        Self {
            t_min: t,
            min: v,
            t_max: t,
            max: v,
        }
    }

    fn add(&mut self, o: &Extremes) {
        if o.min < self.min {
            (self.min, self.t_min) = (o.min, o.t_min);
        }
        if o.max > self.max {
            (self.max, self.t_max) = (o.max, o.t_max);
        }
    }
}

#[derive(Clone, Debug)]
struct Bucket {
    count: u64,
    ch: [[Extremes; 3]; NQ],
}

/// The series a figure needs, reduced as it arrives (SI units).
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Controller name.
    pub controller: String,
    /// Barrier b, m.
    pub b: [f64; 3],
    /// First and last sample time, s.
    pub span: Option<(f64, f64)>,
    /// Samples seen.
    pub samples: u64,
    buckets: Vec<Bucket>,
    width: u64,
    /// (x, x_d) every `path_stride`-th sample.
    path: Vec<([f64; 3], [f64; 3])>,
    path_stride: u64,
    /// A mission log's phases (`/gait/phase`), in order.
    pub phases: Vec<PhaseEnd>,
    /// The scenario's name (the log's `skinbot` metadata; empty when it has none).
    pub scenario: String,
    /// An inspection log's every target cell at its end (`/inspection/coverage`).
    pub coverage: Option<Box<skinbot_log::reader::LoggedCoverage>>,
    /// A mission log's static margin map (`/gait/margin`).
    pub margin: Option<skinbot_log::messages::StaticMargin>,
}

fn a3(v: nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Series {
    /// Adds one sample: the six quantities at time `t` (s).
    pub fn add(&mut self, t: f64, values: [[f64; 3]; NQ]) {
        if self.width == 0 {
            self.width = 1;
            self.path_stride = 1;
        }
        self.span = Some(match self.span {
            Some((t0, _)) => (t0, t),
            None => (t, t),
        });
        let fresh = || Bucket {
            count: 1,
            ch: values.map(|q| q.map(|v| Extremes::new(t, v))),
        };
        match self.buckets.last_mut() {
            Some(b) if b.count < self.width => {
                for (chq, vq) in b.ch.iter_mut().zip(values.iter()) {
                    for (c, v) in chq.iter_mut().zip(vq.iter()) {
                        c.add(&Extremes::new(t, *v));
                    }
                }
                b.count += 1;
            }
            _ => self.buckets.push(fresh()),
        }
        if self.buckets.len() >= 2 * BUCKETS {
            let merged: Vec<Bucket> = self
                .buckets
                .chunks(2)
                .map(|pair| {
                    let mut b = pair[0].clone();
                    if let Some(o) = pair.get(1) {
                        for (chq, oq) in b.ch.iter_mut().zip(o.ch.iter()) {
                            for (c, oc) in chq.iter_mut().zip(oq.iter()) {
                                c.add(oc);
                            }
                        }
                        b.count += o.count;
                    }
                    b
                })
                .collect();
            self.buckets = merged;
            self.width *= 2;
        }
        if self.samples.is_multiple_of(self.path_stride) {
            self.path
                .push((values[Q::X as usize], values[Q::Xd as usize]));
            if self.path.len() >= 2 * PATH_POINTS {
                self.path = self.path.iter().step_by(2).copied().collect();
                self.path_stride *= 2;
            }
        }
        self.samples += 1;
    }

    /// Adds a simulation sample (for `compare --plot`).
    pub fn push(&mut self, s: &Sample<'_>) {
        self.b = a3(s.bounds);
        self.add(
            s.t,
            [
                a3(s.out.x),
                a3(s.reference.pos),
                a3(s.out.e1),
                a3(s.out.tau),
                a3(s.out.estimate),
                a3(s.f_true),
                [s.adhesion.normal_force, s.adhesion.margin, 0.0],
            ],
        );
    }

    /// The envelope of quantity `q` on `axis` as a polyline: each bucket's extremes in time
    /// order.
    pub fn column(&self, q: Q, axis: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(self.buckets.len() * 2);
        for b in &self.buckets {
            let Some(e) = b.ch.get(q as usize).and_then(|c| c.get(axis)) else {
                continue;
            };
            if e.t_min <= e.t_max {
                out.push((e.t_min, e.min));
                if e.t_max > e.t_min {
                    out.push((e.t_max, e.max));
                }
            } else {
                out.push((e.t_max, e.max));
                out.push((e.t_min, e.min));
            }
        }
        out
    }

    /// The thinned 3-D path: (x, x_d) pairs.
    pub fn path(&self) -> &[([f64; 3], [f64; 3])] {
        &self.path
    }

    /// Reads the series from a skinbot MCAP log, streaming it once. The errors name the file.
    pub fn from_mcap(path: &Path) -> crate::Result<Self> {
        let shown = path.display().to_string();
        let mut s = Series::default();
        for item in Reader::open(path)? {
            match item? {
                Item::PhaseEnd(e) => s.phases.push(e),
                Item::Coverage(c) => s.coverage = Some(c),
                Item::Margin(m) => s.margin = Some(m),
                Item::Sample(smp) => s.add_logged(&smp).map_err(|e| {
                    crate::error::error!("{shown}: the sample at t = {} ns: {e}", smp.time_ns)
                })?,
            }
        }
        s.scenario = skinbot_log::reader::scenario_name(path).unwrap_or_default();
        if s.samples == 0 {
            crate::error::bail!("{shown}: the log has no samples (a run that ended in a fault at t = 0 logs none; its /log channel says why)");
        }
        Ok(s)
    }

    /// Adds a sample read from a log, its values checked to be finite f32s.
    fn add_logged(&mut self, smp: &LoggedSample) -> crate::Result<()> {
        let (c, j, k) = (&smp.cartesian, &smp.joint, &smp.controller);
        let (ca, js, co) = (topics::CARTESIAN, topics::JOINT_STATE, topics::CONTROLLER);
        let values = [
            checked(ca, "x", XYZ, c.x.f64s())?,
            checked(ca, "x_d", XYZ, c.x_d.f64s())?,
            checked(ca, "e1", XYZ, c.e1.f64s())?,
            checked(js, "tau", ["r", "s", "p"], j.tau.f64s())?,
            checked(co, "phi", XYZ, k.estimate.f64s())?,
            checked(co, "f_true", XYZ, k.f_true.f64s())?,
            [0.0; 3],
        ];
        self.b = checked(co, "b", XYZ, [k.b.x, k.b.y, k.b.z].map(decimal))?;
        if self.controller.is_empty() {
            self.controller = k
                .controller
                .chars()
                .filter(|c| !c.is_control())
                .take(MAX_NAME)
                .collect();
        }
        self.add(smp.time_ns as f64 * 1e-9, values);
        Ok(())
    }
}

/// The log holds f32 values; a larger number is not skinbot's and would break the axes.
const LIMIT: f64 = f32::MAX as f64;

const XYZ: [&str; 3] = ["x", "y", "z"];

/// The three components of `field` (on `topic`, named `names`), finite and within f32.
fn checked(topic: &str, field: &str, names: [&str; 3], v: [f64; 3]) -> crate::Result<[f64; 3]> {
    for (x, c) in v.iter().zip(names) {
        if !x.is_finite() || x.abs() > LIMIT {
            crate::error::bail!("{topic} field {field}.{c} = {x:e} is not a finite f32");
        }
    }
    Ok(v)
}

/// An f32 as the decimal it was printed from (0.005, not 0.004999999888241291): the
/// figures print the barrier b.
fn decimal(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope keeps every extreme of a long series in bounded memory, and each
    /// bucket's extremes come out in time order.
    #[test]
    fn envelope_is_exact_and_bounded() {
        let mut s = Series::default();
        let n = 1_000_003u64;
        for i in 0..n {
            let t = i as f64 * 1e-3;
            // a slow sine with one spike of +7 at i = 777_777 and one of −5 at i = 3
            let mut v = (t * 0.5).sin();
            if i == 777_777 {
                v = 7.0;
            }
            if i == 3 {
                v = -5.0;
            }
            s.add(t, [[v, 0.0, 0.0]; NQ]);
        }
        assert_eq!(s.samples, n);
        assert!(
            s.buckets.len() < 2 * BUCKETS && s.buckets.len() >= BUCKETS / 2,
            "{}",
            s.buckets.len()
        );
        assert!(s.path().len() < 2 * PATH_POINTS);
        let col = s.column(Q::E1, 0);
        let max = col.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = col.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!((max, min), (7.0, -5.0), "spikes survive");
        assert!(col.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        assert!(col.iter().any(|p| p.0 == 777.777 && p.1 == 7.0));
        assert_eq!(s.span, Some((0.0, (n - 1) as f64 * 1e-3)));
        // an untouched channel stays exactly 0
        assert!(s.column(Q::E1, 1).iter().all(|p| p.1 == 0.0));
    }
}
