//! The configuration frame: the controller, its gains, the model and the period, in f32, and
//! the controller built from it by skinbot-core's own validated constructors.

use nalgebra::Vector3;
use skinbot_core::{
    BlfConfig, BlfGains, BlfState, FuzzyBasis, Gravity, Guards, Model, ParamError, Period,
    RobotParams, SmcConfig, SmcGains, SmcState,
};

use crate::bytes::{Get, Put};

/// The controller a [`Config`] asks for (its byte).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerCode {
    /// The BLF-fuzzy controller, 7 rules.
    BlfFuzzy = 0,
    /// The sliding-mode baseline.
    Smc = 1,
}

/// The gravity potential of a [`Config`] (its byte).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GravityCode {
    /// The paper's.
    Paper = 0,
    /// The exact one (MODEL.md section 10).
    Exact = 1,
}

/// Everything the firmware needs to build its controller, as the host sends it at reset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Sequence number (0).
    pub seq: u32,
    /// The controller.
    pub controller: ControllerCode,
    /// The gravity potential of the model.
    pub gravity: GravityCode,
    /// The control period, ns.
    pub period_ns: u32,
    /// m1, r1, L, k, g, α (kg, m, m, m/rad, m/s², rad).
    pub model: [f32; 6],
    /// The pitch guard (rad) and r_min (m).
    pub guards: [f32; 2],
    /// The slide's stroke limits (rad), if any.
    pub slide: Option<[f32; 2]>,
    /// BLF-fuzzy: k1 (3), K2 (3), b (3), l, γ, a.
    pub blf: [f32; 12],
    /// The fuzzy rules' 7 centres and their width.
    pub fuzzy: [f32; 8],
    /// Sliding mode: λ (3), k_s (3), γ (3), δ (3).
    pub smc: [f32; 12],
    /// The sliding mode's error limit (m), if any.
    pub smc_limit: Option<[f32; 3]>,
}

/// A controller built from a [`Config`], with its state.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Ctl {
    Blf(BlfConfig<f32, 7>, BlfState<f32, 7>),
    Smc(SmcConfig<f32>, SmcState<f32>),
}

fn v3(a: &[f32]) -> Vector3<f32> {
    let g = |i: usize| a.get(i).copied().unwrap_or(f32::NAN);
    Vector3::new(g(0), g(1), g(2))
}

fn sub<const N: usize>(a: &[f32], from: usize) -> [f32; N] {
    let mut out = [f32::NAN; N];
    if let Some(s) = a.get(from..from + N) {
        out.copy_from_slice(s);
    }
    out
}

impl Config {
    /// The controller, built by skinbot-core's validated constructors (their error names the
    /// first refused parameter).
    pub(crate) fn build(&self) -> Result<Ctl, ParamError> {
        let [m1, r1, length, k, g, alpha] = self.model;
        let gravity = match self.gravity {
            GravityCode::Paper => Gravity::Paper,
            GravityCode::Exact => Gravity::Exact,
        };
        let params = RobotParams::try_new(m1, r1, length, k, g, alpha)?.with_gravity(gravity)?;
        let slide = self.slide.map(|[lo, hi]| (lo, hi));
        let guards = Guards::try_new(self.guards[0], self.guards[1], slide)?;
        let model = Model::try_new(params, guards)?;
        let period = Period::from_nanos(u64::from(self.period_ns))?;
        match self.controller {
            ControllerCode::BlfFuzzy => {
                let b = &self.blf;
                let gains = BlfGains {
                    k1: v3(b),
                    k2: v3(b.get(3..).unwrap_or(&[])),
                    b: v3(b.get(6..).unwrap_or(&[])),
                    l: b[9],
                    gamma: b[10],
                    a: b[11],
                };
                let fuzzy = FuzzyBasis::try_new(sub::<7>(&self.fuzzy, 0), self.fuzzy[7])?;
                let c = BlfConfig::try_new(model, gains, fuzzy, period)?;
                Ok(Ctl::Blf(c, c.init_state()))
            }
            ControllerCode::Smc => {
                let s = &self.smc;
                let gains = SmcGains {
                    lambda: v3(s),
                    ks: v3(s.get(3..).unwrap_or(&[])),
                    gamma: v3(s.get(6..).unwrap_or(&[])),
                    delta: v3(s.get(9..).unwrap_or(&[])),
                };
                let mut c = SmcConfig::try_new(model, gains, period)?;
                if let Some(limit) = self.smc_limit {
                    c = c.with_error_limit(v3(&limit))?;
                }
                Ok(Ctl::Smc(c, c.init_state()))
            }
        }
    }

    pub(crate) fn put(&self, p: &mut Put<'_>) {
        p.u32(self.seq);
        p.u8(self.controller as u8);
        p.u8(self.gravity as u8);
        p.u8(u8::from(self.slide.is_some()) | (u8::from(self.smc_limit.is_some()) << 1));
        p.u8(0);
        p.u32(self.period_ns);
        p.f32s(&self.model);
        p.f32s(&self.guards);
        p.f32s(&self.slide.unwrap_or([0.0; 2]));
        p.f32s(&self.blf);
        p.f32s(&self.fuzzy);
        p.f32s(&self.smc);
        p.f32s(&self.smc_limit.unwrap_or([0.0; 3]));
    }

    pub(crate) fn get(g: &mut Get<'_>) -> Option<Config> {
        let seq = g.u32()?;
        let controller = match g.u8()? {
            0 => ControllerCode::BlfFuzzy,
            1 => ControllerCode::Smc,
            _ => return None,
        };
        let gravity = match g.u8()? {
            0 => GravityCode::Paper,
            1 => GravityCode::Exact,
            _ => return None,
        };
        let flags = g.u8()?;
        g.u8()?;
        let period_ns = g.u32()?;
        let model = g.f32s()?;
        let guards = g.f32s()?;
        let slide: [f32; 2] = g.f32s()?;
        let blf = g.f32s()?;
        let fuzzy = g.f32s()?;
        let smc = g.f32s()?;
        let limit: [f32; 3] = g.f32s()?;
        Some(Config {
            seq,
            controller,
            gravity,
            period_ns,
            model,
            guards,
            slide: (flags & 1 != 0).then_some(slide),
            blf,
            fuzzy,
            smc,
            smc_limit: (flags & 2 != 0).then_some(limit),
        })
    }
}

impl Config {
    /// The configuration of the host's f64 controllers, in f32: `kind`'s controller, with
    /// both controllers' gains (the firmware builds the one it is asked for).
    pub fn of(
        controller: ControllerCode,
        blf: &BlfConfig<f64, 7>,
        smc: &SmcConfig<f64>,
    ) -> Result<Config, &'static str> {
        let m = blf.model();
        let p = m.params();
        let g = m.guards();
        let f = |x: f64| x as f32;
        let f3 = |v: &Vector3<f64>| [f(v.x), f(v.y), f(v.z)];
        let period_ns = u32::try_from(blf.period().nanos())
            .map_err(|_| "a control period longer than 4.29 s")?;
        let bg = blf.gains();
        let sg = smc.gains();
        let mut fuzzy = [0f32; 8];
        for (d, c) in fuzzy.iter_mut().zip(blf.fuzzy().centres()) {
            *d = f(*c);
        }
        fuzzy[7] = f(blf.fuzzy().width());
        let cat = |parts: [[f32; 3]; 4]| {
            let mut out = [0f32; 12];
            for (d, s) in out.iter_mut().zip(parts.iter().flatten()) {
                *d = *s;
            }
            out
        };
        let mut blf_gains = cat([f3(&bg.k1), f3(&bg.k2), f3(&bg.b), [0.0; 3]]);
        blf_gains[9] = f(bg.l);
        blf_gains[10] = f(bg.gamma);
        blf_gains[11] = f(bg.a);
        Ok(Config {
            seq: 0,
            controller,
            gravity: match p.gravity() {
                Gravity::Paper => GravityCode::Paper,
                _ => GravityCode::Exact,
            },
            period_ns,
            model: [p.m1(), p.r1(), p.length(), p.k(), p.g(), p.alpha()].map(f),
            guards: [f(g.pitch_max()), f(g.r_min())],
            slide: g.slide().map(|(lo, hi)| [f(lo), f(hi)]),
            blf: blf_gains,
            fuzzy,
            smc: cat([f3(&sg.lambda), f3(&sg.ks), f3(&sg.gamma), f3(&sg.delta)]),
            smc_limit: smc.error_limit().map(|v| f3(&v)),
        })
    }
}
