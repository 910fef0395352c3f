//! The figures of a walk on a fuselage: the footholds of both frames on the skin unrolled
//! (s, R φ), and the clearance, adhesion margin and tracking error of every phase. From a
//! mission log's `/gait/phase` messages (`skinbot plot`) or from the walks themselves
//! (`skinbot compare --plot`).

use crate::error::Context;
use std::path::{Path, PathBuf};

use crate::draw::{register_font, write_figure, Figure, Trace};
pub use crate::rows::{WalkRow, WalkRows};
use crate::style::{controller_colour, printable, write_svg_png, C_FRAMES};

/// The figures of a walk (each as `.svg` and `.png`).
pub const WALK_FIGURES: [&str; 3] = ["fig_walk_footholds", "fig_walk_phases", "fig_walk_3d"];

/// The figures of `runs` (one walk, or one per controller) into `dir`.
pub fn walk_figures(dir: &Path, runs: &[WalkRows], scenario: &str) -> crate::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    register_font();
    // what and which: the walk by its scenario's name, and the controllers compared
    let name = printable(scenario);
    let walk = if name.is_empty() {
        "the walk".to_string()
    } else {
        format!("the walk {name}")
    };
    let vs = if runs.len() > 1 {
        let names: Vec<String> = runs.iter().map(|r| printable(&r.controller)).collect();
        format!(", {}", names.join(" vs "))
    } else {
        String::new()
    };
    let mut files = write_figure(
        dir,
        "fig_walk_footholds",
        &footholds_figure(runs, &walk, &vs),
    )?;
    files.extend(write_figure(
        dir,
        "fig_walk_phases",
        &phases_figure(runs, &walk, &vs),
    )?);
    let title = format!("{walk} on the fuselage (world X along its axis, Z up){vs}");
    let title = title[..1].to_uppercase() + &title[1..];
    files.extend(write_svg_png(dir, "fig_walk_3d", |a| {
        crate::view3d::draw_walk_3d(a, &title, runs)
    })?);
    Ok(files)
}

/// The footholds of both frames of every run in `runs` on the skin unrolled (s, R φ); its
/// title names the walk `walk` and the controllers compared `vs`.
fn footholds_figure(runs: &[WalkRows], walk: &str, vs: &str) -> Figure {
    // a legend says whose footholds only when there are several runs
    let who = |r: &WalkRows| {
        if runs.len() > 1 {
            format!(" ({})", printable(&r.controller))
        } else {
            String::new()
        }
    };
    let mut traces = Vec::new();
    for (r, colours) in runs.iter().zip(C_FRAMES) {
        for (frame, colour) in ["inner", "outer"].into_iter().zip(colours) {
            // a walk across ±180° is cut at the seam rather than drawn across the figure
            let deg = r.footholds_deg(frame);
            for (k, run) in crate::coverage::cut_at_seam(&deg).into_iter().enumerate() {
                let label = if k == 0 {
                    format!("{frame} frame's footholds{}", who(r))
                } else {
                    String::new()
                };
                let points = run
                    .into_iter()
                    .map(|(s, phi)| (s, r.radius * phi.to_radians()))
                    .collect();
                traces.push(Trace {
                    marker: true,
                    ..Trace::line(label, points, colour)
                });
            }
        }
    }
    Figure {
        title: format!("Footholds of {walk} on the skin unrolled{vs}"),
        x_label: "axial station s (m)".into(),
        panels: vec![("arc from the crown R φ (m)".into(), traces)],
    }
}

/// The clearance, adhesion margin and tracking error of every phase of `runs`; its title
/// names the walk `walk` and the controllers compared `vs`.
fn phases_figure(runs: &[WalkRows], walk: &str, vs: &str) -> Figure {
    Figure {
        title: format!("Every phase of {walk}: clearance, adhesion, tracking{vs}"),
        x_label: "phase (index)".into(),
        panels: vec![
            (
                "clearance min while travelling (mm)".into(),
                per_phase(runs, |r| r.clearance_min * 1e3, true),
            ),
            (
                "holder's adhesion margin min (dimensionless)".into(),
                per_phase(runs, |r| r.margin_min, true),
            ),
            (
                "|e1| max (mm)".into(),
                per_phase(runs, |r| r.error_max_abs * 1e3, false),
            ),
        ],
    }
}

/// The value `f` of every phase of each run (its finite ones, a dot each, in the run's
/// controller's colour), and a dashed 0 across the phases when `zero` says.
fn per_phase(runs: &[WalkRows], f: fn(&WalkRow) -> f64, zero: bool) -> Vec<Trace> {
    let mut v: Vec<Trace> = runs
        .iter()
        .map(|r| {
            let points = r
                .rows
                .iter()
                .enumerate()
                .map(|(i, row)| (i as f64, f(row)))
                .filter(|(_, y)| y.is_finite())
                .collect();
            Trace {
                marker: true,
                ..Trace::line(
                    printable(&r.controller),
                    points,
                    controller_colour(&r.controller),
                )
            }
        })
        .collect();
    let n = runs.iter().map(|r| r.rows.len()).max().unwrap_or(1);
    if zero {
        v.push(Trace::limit(
            "0",
            vec![(0.0, 0.0), (n.saturating_sub(1) as f64, 0.0)],
        ));
    }
    v
}
