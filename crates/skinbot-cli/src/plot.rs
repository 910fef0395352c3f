//! `skinbot plot`: the paper's Figs. 4-7 from an MCAP log (read back, not re-simulated),
//! and the BLF-vs-SMC figures of `skinbot compare --plot`.
//!
//! Every figure is written as SVG and PNG. Text uses DejaVu Sans compiled into the binary
//! (the `dejavu` crate through plotters' `ab_glyph` backend), so figures render the same on
//! a machine with no fonts installed.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;
use skinbot_sim::Sample;

use crate::CliError;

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
                "/robot/cartesian" => &mut cart,
                "/robot/joint_state" => &mut joint,
                "/controller" => &mut ctl,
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

const FONT: &str = "DejaVu Sans";
const AXES: [&str; 3] = ["x", "y", "z"];
const JOINTS: [&str; 3] = ["τr (rotation)", "τs (slide)", "τp (pitch)"];

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid TTF; a failure would only lose text, so it is ignored.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// One line of a panel.
struct Trace {
    label: String,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
}

/// A figure: a title and stacked panels (y label, traces).
struct Figure {
    title: String,
    panels: Vec<(String, Vec<Trace>)>,
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&fig.title, (FONT, 22)).map_err(err)?;
    let areas = root.split_evenly((fig.panels.len(), 1));
    for (area, (ylabel, traces)) in areas.iter().zip(&fig.panels) {
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for tr in traces {
            for (x, y) in &tr.points {
                x0 = x0.min(*x);
                x1 = x1.max(*x);
                y0 = y0.min(*y);
                y1 = y1.max(*y);
            }
        }
        if !(x0.is_finite() && y0.is_finite()) {
            continue;
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let pad = ((y1 - y0) * 0.08).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(38)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc(ylabel.as_str())
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .y_label_formatter(&|v| format!("{v:.3e}"))
            .draw()
            .map_err(err)?;
        for tr in traces {
            let color = tr.color;
            let style = ShapeStyle::from(&color).stroke_width(if tr.dashed { 1 } else { 2 });
            let series = if tr.dashed {
                chart
                    .draw_series(DashedLineSeries::new(
                        tr.points.iter().copied(),
                        6,
                        4,
                        style,
                    ))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(tr.points.iter().copied(), style))
                    .map_err(err)?
            };
            if !tr.label.is_empty() {
                series.label(tr.label.as_str()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 18, y)],
                        ShapeStyle::from(&color).stroke_width(2),
                    )
                });
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// The 3-D projection of Fig. 4 (reference and actual path).
fn draw_3d<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    runs: &[&Series],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, (FONT, 22)).map_err(err)?;
    let all = runs.iter().flat_map(|s| s.x.iter().chain(s.x_d.iter()));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in all {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let r = |i: usize| (lo[i] - 0.05)..(hi[i] + 0.05);
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_3d(r(0), r(2), r(1))
        .map_err(err)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FONT, 12))
        .max_light_lines(3)
        .draw()
        .map_err(err)?;
    let colors = [RGBColor(220, 90, 20), RGBColor(30, 150, 60)];
    let first = runs.first().ok_or_else(|| anyhow!("no data"))?;
    let st = first.stride();
    chart
        .draw_series(LineSeries::new(
            first.x_d.iter().step_by(st).map(|p| (p[0], p[2], p[1])),
            ShapeStyle::from(&BLUE).stroke_width(2),
        ))
        .map_err(err)?
        .label("reference x_d")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLUE));
    for (s, c) in runs.iter().zip(colors) {
        chart
            .draw_series(LineSeries::new(
                s.x.iter().step_by(st).map(|p| (p[0], p[2], p[1])),
                ShapeStyle::from(&c).stroke_width(1),
            ))
            .map_err(err)?
            .label(format!("actual x ({})", s.controller))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 13))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

const W: u32 = 1000;
const H: u32 = 900;

fn write_figure(dir: &Path, name: &str, fig: &Figure) -> anyhow::Result<Vec<PathBuf>> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    draw(SVGBackend::new(&svg, (W, H)).into_drawing_area(), fig)
        .with_context(|| format!("cannot draw {}", svg.display()))?;
    draw(BitMapBackend::new(&png, (W, H)).into_drawing_area(), fig)
        .with_context(|| format!("cannot draw {}", png.display()))?;
    Ok(vec![svg, png])
}

fn write_3d(dir: &Path, name: &str, title: &str, runs: &[&Series]) -> anyhow::Result<Vec<PathBuf>> {
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.png"));
    draw_3d(
        SVGBackend::new(&svg, (W, H)).into_drawing_area(),
        title,
        runs,
    )
    .with_context(|| format!("cannot draw {}", svg.display()))?;
    draw_3d(
        BitMapBackend::new(&png, (W, H)).into_drawing_area(),
        title,
        runs,
    )
    .with_context(|| format!("cannot draw {}", png.display()))?;
    Ok(vec![svg, png])
}

const C_ACTUAL: RGBColor = RGBColor(220, 90, 20);
const C_REF: RGBColor = RGBColor(30, 90, 220);
const C_BOUND: RGBColor = RGBColor(200, 0, 0);
const C_OTHER: RGBColor = RGBColor(30, 150, 60);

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
        println!("{}", f.display());
    }
    Ok(())
}
