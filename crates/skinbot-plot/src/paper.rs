//! The paper's figures: Figs. 4-7 of one run (from its log or from its samples), and the
//! BLF-vs-SMC figures of `skinbot compare --plot`.

use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use crate::draw::*;
use crate::error::{Context, Result};
use crate::series::{Series, Q};
use crate::view3d::write_3d;

/// A tracking error's points in millimetres (the unit a reader thinks of them in).
fn mm(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points.into_iter().map(|(t, e)| (t, e * 1e3)).collect()
}

/// The barrier ±b of `axis`, in mm, as dashed lines over the run.
fn bound_traces(s: &Series, axis: usize) -> [Trace; 2] {
    let (t0, t1) = s.span.unwrap_or((0.0, 1.0));
    let b = s.b[axis] * 1e3;
    [
        Trace::limit(format!("±b = ±{b} mm"), vec![(t0, b), (t1, b)]),
        Trace::limit("", vec![(t0, -b), (t1, -b)]),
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

/// ", scenario NAME" for a title, or nothing when the name is unknown.
fn scenario_tag(name: &str) -> String {
    let name = printable(name);
    if name.is_empty() {
        String::new()
    } else {
        format!(", scenario {name}")
    }
}

/// A panel per axis: `ylabel`, `la` and `lb` name the axis where they say "{}"; the data `a`
/// in the run's colour over `b` in the reference's.
fn per_axis(
    s: &Series,
    actual: RGBColor,
    (data_a, la): (Q, &str),
    (data_b, lb): (Q, &str),
    ylabel: &str,
) -> Vec<(String, Vec<Trace>)> {
    (0..3)
        .map(|i| {
            let named = |t: &str| t.replace("{}", AXES[i]);
            (
                named(ylabel),
                vec![
                    Trace::line(named(lb), s.column(data_b, i), C_REF),
                    Trace::line(named(la), s.column(data_a, i), actual),
                ],
            )
        })
        .collect()
}

/// Creates `dir` and the font; returns the title's "(controller), scenario NAME" and the
/// run's colour.
fn start(dir: &Path, s: &Series) -> Result<(String, RGBColor)> {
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
    Ok((who, controller_colour(&s.controller)))
}

/// Fig. 4: x, y and z against their reference, and the tracking error below them.
pub fn fig4(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let (who, actual) = start(dir, s)?;
    // reference and actual are one line at this scale: a fourth panel shows the difference
    let mut panels = per_axis(
        s,
        actual,
        (Q::X, "actual {}"),
        (Q::Xd, "reference {}_d"),
        "{} (m)",
    );
    panels.push((
        "error e1 = x − x_d (mm)".into(),
        (0..3)
            .map(|i| Trace::line(format!("e1 {}", AXES[i]), mm(s.column(Q::E1, i)), C_AXES[i]))
            .collect(),
    ));
    let fig4 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 4: tracking trajectory{who}, and the tracking error"),
        panels,
    };
    write_figure(dir, "fig4_trajectory", &fig4)
}

/// Fig. 4 in 3-D: the path over its reference, in the plane frame.
pub fn fig4_3d(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let (who, _) = start(dir, s)?;
    write_3d(
        dir,
        "fig4_trajectory_3d",
        &format!("Fig. 4: trajectory in 3-D{who}; plane frame, x up the slope"),
        &[s],
    )
}

/// Fig. 5: the tracking errors e1 = x − x_d per axis, in mm, inside the barrier ±b.
pub fn fig5(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let (who, actual) = start(dir, s)?;
    let fig5 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 5: position tracking errors e1 = x − x_d{who}"),
        panels: (0..3)
            .map(|i| {
                let mut v = vec![Trace::line(
                    format!("e1 {}", AXES[i]),
                    mm(s.column(Q::E1, i)),
                    actual,
                )];
                v.extend(bound_traces(s, i));
                (format!("e1 {} (mm)", AXES[i]), v)
            })
            .collect(),
    };
    write_figure(dir, "fig5_errors", &fig5)
}

/// Fig. 6: the joint torques.
pub fn fig6(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let (who, actual) = start(dir, s)?;
    let fig6 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 6: motor driving torques{who}"),
        panels: (0..3)
            .map(|i| {
                (
                    format!("{} (N·m)", JOINTS[i]),
                    vec![Trace::line(JOINTS[i], s.column(Q::Tau, i), actual)],
                )
            })
            .collect(),
    };
    write_figure(dir, "fig6_torques", &fig6)
}

/// Fig. 7: the fuzzy estimate Φ against the unknown dynamics f it estimates.
pub fn fig7(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let (who, actual) = start(dir, s)?;
    let fig7 = Figure {
        x_label: TIME.into(),
        title: format!("Fig. 7: fuzzy approximation Φ of the unknown dynamics f{who}"),
        panels: per_axis(
            s,
            actual,
            (Q::Phi, "Φ {} (fuzzy estimate)"),
            (Q::F, "f {} (true)"),
            "f and Φ along {} (N)",
        ),
    };
    write_figure(dir, "fig7_fuzzy", &fig7)
}

/// Figs. 4-7 of one run (each as `.svg` and `.png`, named as [`FIGURES`]).
pub fn figures(dir: &Path, s: &Series) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for f in [fig4, fig4_3d, fig5, fig6, fig7] {
        files.extend(f(dir, s)?);
    }
    Ok(files)
}

/// The sliding mode's legend label.
const SMC: &str = "sliding mode (MODEL.md §6)";
/// The BLF-fuzzy controller's legend label.
const BLF: &str = "BLF-fuzzy backstepping";

/// The sliding mode's line and the BLF-fuzzy one over it, each in its controller's colour.
fn both(smc: Vec<(f64, f64)>, blf: Vec<(f64, f64)>) -> Vec<Trace> {
    vec![Trace::line(SMC, smc, C_SMC), Trace::line(BLF, blf, C_BLF)]
}

/// Fig. 5 of both controllers: their tracking errors per axis, in mm, inside the barrier.
fn errors_compared(blf: &Series, smc: &Series, on: &str) -> Figure {
    Figure {
        x_label: TIME.into(),
        title: format!("Fig. 5: tracking errors, sliding mode vs BLF backstepping{on}"),
        panels: (0..3)
            .map(|i| {
                let mut v = both(mm(smc.column(Q::E1, i)), mm(blf.column(Q::E1, i)));
                v.extend(bound_traces(blf, i));
                (format!("e1 {} (mm)", AXES[i]), v)
            })
            .collect(),
    }
}

/// The spread of the values of `v` (largest less smallest).
fn span(v: &[(f64, f64)]) -> f64 {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), p| {
            (a.min(p.1), c.max(p.1))
        });
    hi - lo
}

/// The panel of joint `i`'s torque, both controllers: the sliding mode's chatter can dwarf
/// the BLF torques, and then the panel is the BLF's range, and the chatter is cut at its
/// edges (and said so).
fn torque_panel(blf: &Series, smc: &Series, i: usize) -> (String, Vec<Trace>) {
    let (s, b) = (smc.column(Q::Tau, i), blf.column(Q::Tau, i));
    let clipped = span(&s) > 5.0 * span(&b) && span(&b) > 0.0;
    let smc_label = if clipped {
        "sliding mode (MODEL.md §6), cut at the panel's edges"
    } else {
        SMC
    };
    (
        format!(
            "{} (N·m){}",
            JOINTS[i],
            if clipped { ", SMC clipped" } else { "" }
        ),
        vec![
            Trace {
                clipped,
                ..Trace::line(smc_label, s, C_SMC)
            },
            Trace::line(BLF, b, C_BLF),
        ],
    )
}

/// Fig. 6 of both controllers: their joint torques.
fn torques_compared(blf: &Series, smc: &Series, on: &str) -> Figure {
    Figure {
        x_label: TIME.into(),
        title: format!("Fig. 6: joint torques, sliding mode vs BLF backstepping{on}"),
        panels: (0..3).map(|i| torque_panel(blf, smc, i)).collect(),
    }
}

/// The holder's adhesion under both controllers: the contact's normal force, and the
/// adhesion margin over the 0 at which the cups let go.
fn adhesion_compared(blf: &Series, smc: &Series, on: &str) -> Figure {
    Figure {
        x_label: TIME.into(),
        title: format!("Adhesion of the holder, sliding mode vs BLF backstepping{on}"),
        panels: [
            ("contact normal force N (N)", 0),
            ("adhesion margin (dimensionless; ≤ 0: the cups let go)", 1),
        ]
        .into_iter()
        .map(|(label, axis)| {
            let mut v = both(smc.column(Q::Adhesion, axis), blf.column(Q::Adhesion, axis));
            if axis == 1 {
                let (t0, t1) = blf.span.unwrap_or((0.0, 1.0));
                v.push(Trace::limit(
                    "0: the cups let go",
                    vec![(t0, 0.0), (t1, 0.0)],
                ));
            }
            (label.to_string(), v)
        })
        .collect(),
    }
}

/// Figs. 5 and 6 with BLF-fuzzy and SMC on shared axes (and Fig. 4 in 3-D with both).
pub fn compare_figures(dir: &Path, blf: &Series, smc: &Series) -> crate::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    let on = scenario_tag(&blf.scenario);
    let mut files = Vec::new();
    files.extend(write_figure(
        dir,
        "fig5_errors_compare",
        &errors_compared(blf, smc, &on),
    )?);
    files.extend(write_figure(
        dir,
        "fig6_torques_compare",
        &torques_compared(blf, smc, &on),
    )?);
    // the paper's question: does the controller shake the cups loose?
    files.extend(write_figure(
        dir,
        "fig_adhesion_compare",
        &adhesion_compared(blf, smc, &on),
    )?);
    files.extend(write_3d(
        dir,
        "fig4_trajectory_3d_compare",
        &format!("Fig. 4: trajectories in 3-D, both controllers{on}; plane frame, x up the slope"),
        &[blf, smc],
    )?);
    Ok(files)
}
