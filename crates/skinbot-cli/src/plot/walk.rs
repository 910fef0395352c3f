//! The figures of a walk on a fuselage: the footholds of both frames on the skin unrolled
//! (s, R φ), and the clearance, adhesion margin and tracking error of every phase. From a
//! mission log's `/gait/phase` messages (`skinbot plot`) or from the walks themselves
//! (`skinbot compare --plot`).

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::draw::{register_font, write_figure, Figure, Trace};
use super::style::{controller_colour, printable, write_svg_png, C_BOUND, C_FRAMES};
use skinbot_log::messages::PhaseEnd;
use skinbot_scenario::WalkSummary;

/// The figures of a walk (each as `.svg` and `.png`).
pub const WALK_FIGURES: [&str; 3] = ["fig_walk_footholds", "fig_walk_phases", "fig_walk_3d"];

/// One phase, as the figures need it.
#[derive(Clone, Debug)]
pub struct WalkRow {
    /// `inner` or `outer`.
    pub mover: String,
    /// The holder's foothold (s m, φ °).
    pub holder: (f64, f64),
    /// The mover's planned foothold (s m, φ °).
    pub target: (f64, f64),
    /// Where the mover's foot ended (s m, φ °); none when the phase failed.
    pub end: Option<(f64, f64)>,
    /// Smallest clearance over the travel, m.
    pub clearance_min: f64,
    /// Smallest adhesion margin of the holder.
    pub margin_min: f64,
    /// Largest |e1|, m.
    pub error_max_abs: f64,
}

/// The phases of one walk.
#[derive(Clone, Debug, Default)]
pub struct WalkRows {
    /// The controller.
    pub controller: String,
    /// The fuselage's radius, m.
    pub radius: f64,
    /// Every phase, in order.
    pub rows: Vec<WalkRow>,
}

impl WalkRows {
    /// The phases of a walk's summary.
    pub fn from_summary(w: &WalkSummary, radius: f64) -> Self {
        WalkRows {
            controller: w.controller.to_string(),
            radius,
            rows: w
                .phases
                .iter()
                .map(|p| WalkRow {
                    mover: p.mover.to_string(),
                    holder: (p.holder_s_m, p.holder_phi_deg),
                    target: (p.foothold_s_m, p.foothold_phi_deg),
                    // a phase the walk stopped in did not land
                    end: p.completed.then_some((p.end_s_m, p.end_phi_deg)),
                    clearance_min: p.clearance_min,
                    margin_min: p.adhesion_margin_min,
                    error_max_abs: p.error_max_abs(),
                })
                .collect(),
        }
    }

    /// The phases of a mission log's `/gait/phase` messages (the one the walk stopped in
    /// too, up to where it stopped, as `compare --plot` draws it).
    pub fn from_phase_ends(controller: &str, ends: &[PhaseEnd]) -> Self {
        WalkRows {
            controller: controller.to_string(),
            radius: ends.first().map_or(1.0, |e| e.fuselage_radius),
            rows: ends
                .iter()
                .map(|e| WalkRow {
                    mover: e.mover.clone(),
                    holder: (e.holder_s, e.holder_phi_deg),
                    target: (e.target_s, e.target_phi_deg),
                    end: e.completed.then_some((e.end_s, e.end_phi_deg)),
                    clearance_min: e.clearance_min,
                    margin_min: e.adhesion_margin_min,
                    error_max_abs: e
                        .e1_min
                        .f64s()
                        .iter()
                        .chain(&e.e1_max.f64s())
                        .fold(0.0, |m, v| m.max(v.abs())),
                })
                .collect(),
        }
    }

    /// The footholds of `frame` in order, on the skin unrolled (s, R φ): where it held, and
    /// where it landed.
    fn footholds(&self, frame: &str) -> Vec<(f64, f64)> {
        self.footholds_deg(frame)
            .into_iter()
            .map(|(s, phi)| (s, self.radius * phi.to_radians()))
            .collect()
    }

    /// The footholds of `frame` in order as skin points (s m, φ °).
    pub(super) fn footholds_deg(&self, frame: &str) -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for r in &self.rows {
            let p = if r.mover == frame {
                r.end
            } else {
                Some(r.holder)
            };
            if let Some(p) = p {
                let same = pts
                    .last()
                    .is_some_and(|q| (q.0 - p.0).abs() < 1e-6 && (q.1 - p.1).abs() < 1e-6);
                if !same {
                    pts.push(p);
                }
            }
        }
        pts
    }
}

/// The figures of `runs` (one walk, or one per controller) into `dir`.
pub fn walk_figures(dir: &Path, runs: &[WalkRows], scenario: &str) -> anyhow::Result<Vec<PathBuf>> {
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
            traces.push(Trace {
                label: format!("{frame} frame's footholds{}", who(r)),
                points: r.footholds(frame),
                color: colour,
                dashed: false,
                marker: true,
                clipped: false,
            });
        }
    }
    let footholds = Figure {
        title: format!("Footholds of {walk} on the skin unrolled{vs}"),
        x_label: "axial station s (m)".into(),
        panels: vec![("arc from the crown R φ (m)".into(), traces)],
    };
    let mut files = write_figure(dir, "fig_walk_footholds", &footholds)?;
    let per_phase = |f: fn(&WalkRow) -> f64, zero: bool| {
        let mut v: Vec<Trace> = runs
            .iter()
            .map(|r| Trace {
                label: printable(&r.controller),
                points: r
                    .rows
                    .iter()
                    .enumerate()
                    .map(|(i, row)| (i as f64, f(row)))
                    .filter(|(_, y)| y.is_finite())
                    .collect(),
                color: controller_colour(&r.controller),
                dashed: false,
                marker: true,
                clipped: false,
            })
            .collect();
        let n = runs.iter().map(|r| r.rows.len()).max().unwrap_or(1);
        if zero {
            v.push(Trace {
                label: "0".into(),
                points: vec![(0.0, 0.0), (n.saturating_sub(1) as f64, 0.0)],
                color: C_BOUND,
                dashed: true,
                marker: false,
                clipped: false,
            });
        }
        v
    };
    let phases = Figure {
        title: format!("Every phase of {walk}: clearance, adhesion, tracking{vs}"),
        x_label: "phase (index)".into(),
        panels: vec![
            (
                "clearance min while travelling (mm)".into(),
                per_phase(|r| r.clearance_min * 1e3, true),
            ),
            (
                "holder's adhesion margin min (dimensionless)".into(),
                per_phase(|r| r.margin_min, true),
            ),
            (
                "|e1| max (mm)".into(),
                per_phase(|r| r.error_max_abs * 1e3, false),
            ),
        ],
    };
    files.extend(write_figure(dir, "fig_walk_phases", &phases)?);
    let title = format!("{walk} on the fuselage (world X along its axis, Z up){vs}");
    let title = title[..1].to_uppercase() + &title[1..];
    files.extend(write_svg_png(dir, "fig_walk_3d", |a| {
        super::view3d::draw_walk_3d(a, &title, runs)
    })?);
    Ok(files)
}
