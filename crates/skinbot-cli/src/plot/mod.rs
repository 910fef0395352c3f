//! `skinbot plot`: the paper's Figs. 4-7 from an MCAP log (read back, not re-simulated),
//! and the BLF-vs-SMC figures of `skinbot compare --plot`.
//!
//! Every figure is written as SVG and PNG. Text uses DejaVu Sans compiled into the binary
//! (the `dejavu` crate through plotters' `ab_glyph` backend), so figures render the same on
//! a machine with no fonts installed.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};
use serde_json::Value;
use skinbot_sim::Sample;

use crate::topics;
use crate::CliError;

mod draw;
use draw::*;

/// Arguments of `skinbot plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP log written by `skinbot run`.
    log: PathBuf,
    /// Directory for the figures (created if missing).
    #[arg(
        short = 'o',
        long = "output",
        value_name = "DIR",
        default_value = "figures"
    )]
    output: PathBuf,
}

/// The time series a figure needs (SI units; per-axis vectors in x, y, z order).
#[derive(Default, Debug, Clone)]
pub struct Series {
    /// Controller name.
    pub controller: String,
    /// t, s.
    pub t: Vec<f64>,
    /// Position x, m.
    pub x: Vec<[f64; 3]>,
    /// Reference x_d, m.
    pub x_d: Vec<[f64; 3]>,
    /// Error e1, m.
    pub e1: Vec<[f64; 3]>,
    /// Joint torque τ, N·m.
    pub tau: Vec<[f64; 3]>,
    /// Fuzzy estimate Φ, N.
    pub phi: Vec<[f64; 3]>,
    /// True unknown dynamics f, N.
    pub f_true: Vec<[f64; 3]>,
    /// Barrier b, m.
    pub b: [f64; 3],
}

fn a3(v: nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Series {
    /// Appends a simulation sample (for `compare --plot`).
    pub fn push(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        self.x.push(a3(s.out.x));
        self.x_d.push(a3(s.reference.pos));
        self.e1.push(a3(s.out.e1));
        self.tau.push(a3(s.out.tau));
        self.phi.push(a3(s.out.phi));
        self.f_true.push(a3(s.f_true));
        self.b = a3(s.bounds);
    }

    /// Reads the series back from a skinbot MCAP log.
    pub fn from_mcap(path: &Path) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        let mut s = Series::default();
        let mut cart: Vec<(u64, Value)> = Vec::new();
        let mut joint: Vec<(u64, Value)> = Vec::new();
        let mut ctl: Vec<(u64, Value)> = Vec::new();
        let stream = mcap::MessageStream::new(&bytes)
            .with_context(|| format!("{}: not an MCAP file", path.display()))?;
        for m in stream {
            let m = m.with_context(|| format!("{}: damaged MCAP file", path.display()))?;
            let dest = match m.channel.topic.as_str() {
                topics::CARTESIAN => &mut cart,
                topics::JOINT_STATE => &mut joint,
                topics::CONTROLLER => &mut ctl,
                _ => continue,
            };
            let v: Value = serde_json::from_slice(&m.data)
                .with_context(|| format!("{}: bad JSON on {}", path.display(), m.channel.topic))?;
            dest.push((m.log_time, v));
        }
        if cart.is_empty() || cart.len() != joint.len() || cart.len() != ctl.len() {
            bail!(
                "{}: not a skinbot log (messages: /robot/cartesian {}, /robot/joint_state {}, /controller {})",
                path.display(),
                cart.len(),
                joint.len(),
                ctl.len()
            );
        }
        let xyz = |v: &Value, k: &str| -> anyhow::Result<[f64; 3]> {
            let o = &v[k];
            let g = |c: &str| {
                o[c].as_f64()
                    .ok_or_else(|| anyhow!("field {k}.{c} missing"))
            };
            Ok([g("x")?, g("y")?, g("z")?])
        };
        let rsp = |v: &Value, k: &str| -> anyhow::Result<[f64; 3]> {
            let o = &v[k];
            let g = |c: &str| {
                o[c].as_f64()
                    .ok_or_else(|| anyhow!("field {k}.{c} missing"))
            };
            Ok([g("r")?, g("s")?, g("p")?])
        };
        for (((tc, c), (_, j)), (_, k)) in cart.iter().zip(&joint).zip(&ctl) {
            s.t.push(*tc as f64 * 1e-9);
            s.x.push(xyz(c, "x")?);
            s.x_d.push(xyz(c, "x_d")?);
            s.e1.push(xyz(c, "e1")?);
            s.tau.push(rsp(j, "tau")?);
            s.phi.push(xyz(k, "phi")?);
            s.f_true.push(xyz(k, "f_true")?);
            s.b = xyz(k, "b")?;
        }
        s.controller = ctl
            .first()
            .and_then(|(_, v)| v["controller"].as_str())
            .unwrap_or("")
            .to_string();
        Ok(s)
    }

    fn stride(&self) -> usize {
        (self.t.len() / 4000).max(1)
    }

    fn column(&self, data: &[[f64; 3]], axis: usize) -> Vec<(f64, f64)> {
        self.t
            .iter()
            .zip(data)
            .step_by(self.stride())
            .map(|(t, v)| (*t, v[axis]))
            .collect()
    }
}

fn bound_traces(s: &Series, axis: usize) -> [Trace; 2] {
    let (t0, t1) = (
        s.t.first().copied().unwrap_or(0.0),
        s.t.last().copied().unwrap_or(1.0),
    );
    let b = s.b[axis];
    [
        Trace {
            label: format!("±b = ±{b} m"),
            points: vec![(t0, b), (t1, b)],
            color: C_BOUND,
            dashed: true,
        },
        Trace {
            label: String::new(),
            points: vec![(t0, -b), (t1, -b)],
            color: C_BOUND,
            dashed: true,
        },
    ]
}

/// Figs. 4-7 of one run.
pub fn figures(dir: &Path, s: &Series) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    let who = if s.controller.is_empty() {
        String::new()
    } else {
        format!(" ({})", s.controller)
    };
    let mut files = Vec::new();
    let per_axis = |data_a: &[[f64; 3]],
                    la: &str,
                    data_b: &[[f64; 3]],
                    lb: &str,
                    unit: &str,
                    names: [&str; 3]|
     -> Vec<(String, Vec<Trace>)> {
        (0..3)
            .map(|i| {
                (
                    format!("{} ({unit})", names[i]),
                    vec![
                        Trace {
                            label: lb.to_string(),
                            points: s.column(data_b, i),
                            color: C_REF,
                            dashed: false,
                        },
                        Trace {
                            label: la.to_string(),
                            points: s.column(data_a, i),
                            color: C_ACTUAL,
                            dashed: false,
                        },
                    ],
                )
            })
            .collect()
    };
    let fig4 = Figure {
        title: format!("Fig. 4: tracking trajectory{who}"),
        panels: per_axis(&s.x, "actual x", &s.x_d, "reference x_d", "m", AXES),
    };
    files.extend(write_figure(dir, "fig4_trajectory", &fig4)?);
    files.extend(write_3d(
        dir,
        "fig4_trajectory_3d",
        &format!("Fig. 4: trajectory in 3-D{who}: x, y horizontal, z up (m)"),
        &[s],
    )?);
    let fig5 = Figure {
        title: format!("Fig. 5: position tracking errors e1 = x − x_d{who}"),
        panels: (0..3)
            .map(|i| {
                let mut v = vec![Trace {
                    label: format!("e1 {}", AXES[i]),
                    points: s.column(&s.e1, i),
                    color: C_ACTUAL,
                    dashed: false,
                }];
                v.extend(bound_traces(s, i));
                (format!("e1 {} (m)", AXES[i]), v)
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig5_errors", &fig5)?);
    let fig6 = Figure {
        title: format!("Fig. 6: motor driving torques{who}"),
        panels: (0..3)
            .map(|i| {
                (
                    format!("{} (N·m)", JOINTS[i]),
                    vec![Trace {
                        label: JOINTS[i].into(),
                        points: s.column(&s.tau, i),
                        color: C_ACTUAL,
                        dashed: false,
                    }],
                )
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig6_torques", &fig6)?);
    let fig7 = Figure {
        title: format!("Fig. 7: fuzzy approximation Φ of the unknown dynamics f{who}"),
        panels: per_axis(
            &s.phi,
            "Φ (fuzzy estimate)",
            &s.f_true,
            "f (true)",
            "N",
            AXES,
        ),
    };
    files.extend(write_figure(dir, "fig7_fuzzy", &fig7)?);
    Ok(files)
}

/// Figs. 5 and 6 with BLF-fuzzy and SMC on shared axes (and Fig. 4 in 3-D with both).
pub fn compare_figures(dir: &Path, blf: &Series, smc: &Series) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    let mut files = Vec::new();
    let fig5 = Figure {
        title: "Fig. 5: tracking errors, sliding mode vs BLF backstepping".into(),
        panels: (0..3)
            .map(|i| {
                let mut v = vec![
                    Trace {
                        label: "sliding mode (MODEL.md §6)".into(),
                        points: smc.column(&smc.e1, i),
                        color: C_OTHER,
                        dashed: false,
                    },
                    Trace {
                        label: "BLF-fuzzy backstepping".into(),
                        points: blf.column(&blf.e1, i),
                        color: C_ACTUAL,
                        dashed: false,
                    },
                ];
                v.extend(bound_traces(blf, i));
                (format!("e1 {} (m)", AXES[i]), v)
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig5_errors_compare", &fig5)?);
    let fig6 = Figure {
        title: "Fig. 6: joint torques, sliding mode vs BLF backstepping".into(),
        panels: (0..3)
            .map(|i| {
                (
                    format!("{} (N·m)", JOINTS[i]),
                    vec![
                        Trace {
                            label: "sliding mode (MODEL.md §6)".into(),
                            points: smc.column(&smc.tau, i),
                            color: C_OTHER,
                            dashed: false,
                        },
                        Trace {
                            label: "BLF-fuzzy backstepping".into(),
                            points: blf.column(&blf.tau, i),
                            color: C_ACTUAL,
                            dashed: false,
                        },
                    ],
                )
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig6_torques_compare", &fig6)?);
    files.extend(write_3d(
        dir,
        "fig4_trajectory_3d_compare",
        "Fig. 4: trajectories in 3-D: x, y horizontal, z up (m)",
        &[blf, smc],
    )?);
    Ok(files)
}

/// Runs `skinbot plot`.
pub fn main(a: Args) -> Result<(), CliError> {
    let s = Series::from_mcap(&a.log).map_err(|e| CliError::Input(format!("{e:#}")))?;
    let files = figures(&a.output, &s)?;
    for f in files {
        crate::say!("{}", f.display());
    }
    Ok(())
}
