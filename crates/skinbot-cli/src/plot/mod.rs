//! `skinbot plot`: the paper's Figs. 4-7 from an MCAP log (read back, not re-simulated),
//! and the BLF-vs-SMC figures of `skinbot compare --plot`.
//!
//! Every figure is written as SVG and as PNG, the SVG rasterised at twice its size by resvg
//! (`style`). Text uses DejaVu Sans compiled into the binary (the `dejavu` crate, for
//! plotters' text layout and for the rasteriser), so figures render the same on a machine
//! with no fonts installed. One style holds in every figure: the colours of the controllers
//! and quantities, a frame round each chart, plain-decimal ticks, units on every axis, and a
//! title that names the scenario.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::CliError;
use skinbot_files::Plan;

mod axes;
mod draw;
mod glyphs;
mod series;
mod style;
mod sweep;
mod view3d;
mod walk;
use draw::*;
pub use series::{Series, Q};
pub use sweep::{sweep_figures, SWEEP_FIGURES};
pub use walk::{walk_figures, WalkRow, WalkRows, WALK_FIGURES};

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

/// A tracking error's points in millimetres (the unit a reader thinks of them in).
fn mm(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.into_iter().map(|(t, e)| (t, e * 1e3)).collect()
}

/// The barrier ±b of `axis`, in mm, as dashed lines over the run.
fn bound_traces(s: &Series, axis: usize) -> [Trace; 2] {
    let (t0, t1) = s.span.unwrap_or((0.0, 1.0));
    let b = s.b[axis] * 1e3;
    [
        Trace {
            label: format!("±b = ±{b} mm"),
            points: vec![(t0, b), (t1, b)],
            color: C_BOUND,
            dashed: true,
            marker: false,
            clipped: false,
        },
        Trace {
            label: String::new(),
            points: vec![(t0, -b), (t1, -b)],
            color: C_BOUND,
            dashed: true,
            marker: false,
            clipped: false,
        },
    ]
}

/// The figures of one run (each as `.svg` and `.png`).
pub const FIGURES: [&str; 5] = [
    "fig4_trajectory",
    "fig4_trajectory_3d",
    "fig5_errors",
    "fig6_torques",
    "fig7_fuzzy",
];

/// The figures of `compare --plot`.
pub const COMPARE_FIGURES: [&str; 4] = [
    "fig5_errors_compare",
    "fig6_torques_compare",
    "fig4_trajectory_3d_compare",
    "fig_adhesion_compare",
];

/// Checks the figure files `names` in `dir` (given by `flag`) as outputs of `plan`, before
/// anything runs: `dir` must be a directory or not exist, and every figure must be a file
/// that may be replaced.
pub fn plan_figures(
    plan: &mut Plan,
    flag: &str,
    dir: &Path,
    names: &[&str],
) -> Result<(), CliError> {
    plan.directory(flag, dir)?;
    for name in names {
        for ext in ["svg", "png"] {
            plan.output("figure", &dir.join(format!("{name}.{ext}")))?;
        }
    }
    Ok(())
}

/// ", scenario NAME" for a title, or nothing when the name is unknown.
fn scenario_tag(name: &str) -> String {
    let name = printable(name);
    if name.is_empty() {
        String::new()
    } else {
        format!(", scenario {name}")
    }
}

/// Figs. 4-7 of one run.
pub fn figures(dir: &Path, s: &Series) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    // what and which: the controller, and the scenario the log ran
    let who = format!(
        "{}{}",
        if s.controller.is_empty() {
            String::new()
        } else {
            format!(" ({})", printable(&s.controller))
        },
        scenario_tag(&s.scenario)
    );
    // the run's line in its controller's colour, as in every figure
    let actual = controller_colour(&s.controller);
    let mut files = Vec::new();
    // a panel per axis: `ylabel`, `la` and `lb` name the axis where they say "{}"
    let per_axis =
        |data_a: Q, la: &str, data_b: Q, lb: &str, ylabel: &str| -> Vec<(String, Vec<Trace>)> {
            (0..3)
                .map(|i| {
                    let named = |t: &str| t.replace("{}", AXES[i]);
                    (
                        named(ylabel),
                        vec![
                            Trace {
                                label: named(lb),
                                points: s.column(data_b, i),
                                color: C_REF,
                                dashed: false,
                                marker: false,
                                clipped: false,
                            },
                            Trace {
                                label: named(la),
                                points: s.column(data_a, i),
                                color: actual,
                                dashed: false,
                                marker: false,
                                clipped: false,
                            },
                        ],
                    )
                })
                .collect()
        };
    // reference and actual are one line at this scale: a fourth panel shows the difference
    let mut panels = per_axis(Q::X, "actual {}", Q::Xd, "reference {}_d", "{} (m)");
    panels.push((
        "error e1 = x − x_d (mm)".into(),
        (0..3)
            .map(|i| Trace {
                label: format!("e1 {}", AXES[i]),
                points: mm(s.column(Q::E1, i)),
                color: C_AXES[i],
                dashed: false,
                marker: false,
                clipped: false,
            })
            .collect(),
    ));
    let fig4 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 4: tracking trajectory{who}, and the tracking error"),
        panels,
    };
    files.extend(write_figure(dir, "fig4_trajectory", &fig4)?);
    files.extend(write_3d(
        dir,
        "fig4_trajectory_3d",
        &format!("Fig. 4: trajectory in 3-D{who}; plane frame, x up the slope"),
        &[s],
    )?);
    let fig5 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 5: position tracking errors e1 = x − x_d{who}"),
        panels: (0..3)
            .map(|i| {
                let mut v = vec![Trace {
                    label: format!("e1 {}", AXES[i]),
                    points: mm(s.column(Q::E1, i)),
                    color: actual,
                    dashed: false,
                    marker: false,
                    clipped: false,
                }];
                v.extend(bound_traces(s, i));
                (format!("e1 {} (mm)", AXES[i]), v)
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig5_errors", &fig5)?);
    let fig6 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 6: motor driving torques{who}"),
        panels: (0..3)
            .map(|i| {
                (
                    format!("{} (N·m)", JOINTS[i]),
                    vec![Trace {
                        label: JOINTS[i].into(),
                        points: s.column(Q::Tau, i),
                        color: actual,
                        dashed: false,
                        marker: false,
                        clipped: false,
                    }],
                )
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig6_torques", &fig6)?);
    let fig7 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 7: fuzzy approximation Φ of the unknown dynamics f{who}"),
        panels: per_axis(
            Q::Phi,
            "Φ {} (fuzzy estimate)",
            Q::F,
            "f {} (true)",
            "f and Φ along {} (N)",
        ),
    };
    files.extend(write_figure(dir, "fig7_fuzzy", &fig7)?);
    Ok(files)
}

/// Figs. 5 and 6 with BLF-fuzzy and SMC on shared axes (and Fig. 4 in 3-D with both).
pub fn compare_figures(dir: &Path, blf: &Series, smc: &Series) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    let on = scenario_tag(&blf.scenario);
    let mut files = Vec::new();
    let fig5 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 5: tracking errors, sliding mode vs BLF backstepping{on}"),
        panels: (0..3)
            .map(|i| {
                let mut v = vec![
                    Trace {
                        label: "sliding mode (MODEL.md §6)".into(),
                        points: mm(smc.column(Q::E1, i)),
                        color: C_SMC,
                        dashed: false,
                        marker: false,
                        clipped: false,
                    },
                    Trace {
                        label: "BLF-fuzzy backstepping".into(),
                        points: mm(blf.column(Q::E1, i)),
                        color: C_BLF,
                        dashed: false,
                        marker: false,
                        clipped: false,
                    },
                ];
                v.extend(bound_traces(blf, i));
                (format!("e1 {} (mm)", AXES[i]), v)
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig5_errors_compare", &fig5)?);
    let fig6 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 6: joint torques, sliding mode vs BLF backstepping{on}"),
        panels: (0..3)
            .map(|i| {
                // the sliding mode's chatter can dwarf the BLF torques: then the panel is the
                // BLF's range, and the chatter is cut at its edges (and said so)
                let (s, b) = (smc.column(Q::Tau, i), blf.column(Q::Tau, i));
                let span = |v: &[(f64, f64)]| {
                    let (lo, hi) = v
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), p| {
                            (a.min(p.1), c.max(p.1))
                        });
                    hi - lo
                };
                let clipped = span(&s) > 5.0 * span(&b) && span(&b) > 0.0;
                (
                    format!(
                        "{} (N·m){}",
                        JOINTS[i],
                        if clipped { ", SMC clipped" } else { "" }
                    ),
                    vec![
                        Trace {
                            label: if clipped {
                                "sliding mode (MODEL.md §6), cut at the panel's edges".into()
                            } else {
                                "sliding mode (MODEL.md §6)".into()
                            },
                            points: s,
                            color: C_SMC,
                            dashed: false,
                            marker: false,
                            clipped,
                        },
                        Trace {
                            label: "BLF-fuzzy backstepping".into(),
                            points: b,
                            color: C_BLF,
                            dashed: false,
                            marker: false,
                            clipped: false,
                        },
                    ],
                )
            })
            .collect(),
    };
    files.extend(write_figure(dir, "fig6_torques_compare", &fig6)?);
    // the paper's question: does the controller shake the cups loose?
    let adhesion = Figure {
        x_label: TIME.into(),
        title: format!("Adhesion of the holder, sliding mode vs BLF backstepping{on}"),
        panels: [
            ("contact normal force N (N)", 0),
            ("adhesion margin (dimensionless; ≤ 0: the cups let go)", 1),
        ]
        .into_iter()
        .map(|(label, axis)| {
            let mut v = vec![
                Trace {
                    label: "sliding mode (MODEL.md §6)".into(),
                    points: smc.column(Q::Adhesion, axis),
                    color: C_SMC,
                    dashed: false,
                    marker: false,
                    clipped: false,
                },
                Trace {
                    label: "BLF-fuzzy backstepping".into(),
                    points: blf.column(Q::Adhesion, axis),
                    color: C_BLF,
                    dashed: false,
                    marker: false,
                    clipped: false,
                },
            ];
            if axis == 1 {
                let (t0, t1) = blf.span.unwrap_or((0.0, 1.0));
                v.push(Trace {
                    label: "0: the cups let go".into(),
                    points: vec![(t0, 0.0), (t1, 0.0)],
                    color: C_BOUND,
                    dashed: true,
                    marker: false,
                    clipped: false,
                });
            }
            (label.to_string(), v)
        })
        .collect(),
    };
    files.extend(write_figure(dir, "fig_adhesion_compare", &adhesion)?);
    files.extend(write_3d(
        dir,
        "fig4_trajectory_3d_compare",
        &format!("Fig. 4: trajectories in 3-D, both controllers{on}; plane frame, x up the slope"),
        &[blf, smc],
    )?);
    Ok(files)
}

/// Runs `skinbot plot`.
pub fn main(a: Args) -> Result<(), CliError> {
    let mut plan = Plan::reading(&[&a.log]);
    plan.directory("-o", &a.output)?;
    let s = Series::from_mcap(&a.log).map_err(|e| CliError::Input(format!("{e:#}")))?;
    // a mission's log (it has /gait/phase) gets the walk's figures
    let names: &[&str] = if s.phases.is_empty() {
        &FIGURES
    } else {
        &WALK_FIGURES
    };
    plan_figures(&mut plan, "-o", &a.output, names)?;
    let files = if s.phases.is_empty() {
        figures(&a.output, &s)?
    } else {
        let rows = WalkRows::from_phase_ends(&s.controller, &s.phases);
        // the fuselage the figures draw is one skinbot-core accepts (a crafted log's is not)
        skinbot_core::Fuselage::try_new(rows.radius).map_err(|e| {
            CliError::Input(format!(
                "{}: {} fuselage_radius = {}: {e}",
                a.log.display(),
                skinbot_log::topics::GAIT_PHASE,
                rows.radius
            ))
        })?;
        walk_figures(&a.output, &[rows], &s.phases[0].scenario)?
    };
    for f in files {
        crate::say!("{}", f.display());
    }
    Ok(())
}
