//! A walk's static view, sent once at t = 0: the fuselage, the inspection path on the skin
//! and the planned footholds (`/scene/static`), an inspection's target with nothing seen yet
//! (`/scene/coverage`), and the walk's margin map (`/gait/margin`).

use foxglove::messages::{CylinderPrimitive, Pose, SceneEntity, SceneUpdate};
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use skinbot_core::SkinPoint;
use skinbot_sim::gait::Which;
use skinbot_sim::Mission;

use super::{spheres, what, WalkScene};
use crate::error::Result;
use crate::messages::{time, StaticMargin};
use crate::out::Out;
use crate::scene::{color, entity, line_entity, point, quaternion, vector};

/// m_s every degree from the crown to the belly, and an inspection's `margin_min`: the
/// walk's margin map (MODEL.md section 12), once at t = 0 on `/gait/margin`.
pub(crate) fn static_margin(out: &mut Out, mission: &Mission) -> Result<()> {
    let Some(ch) = out.ch.margin else {
        return Ok(());
    };
    let mut m = StaticMargin {
        timestamp: time(0),
        inspection: mission.inspection.is_some(),
        margin_min: mission
            .inspection
            .as_ref()
            .map_or(0.0, |p| p.inspection.margin_min),
        ..Default::default()
    };
    if let Ok(map) = skinbot_sim::gait::margin_map(&mission.walk) {
        for deg in 0..=180u32 {
            if let Ok(at) = map.at(f64::from(deg).to_radians()) {
                m.phi_deg.push(f64::from(deg));
                m.margin.push(at.margin);
                m.limit.push(at.limit.name().to_string());
            }
        }
    }
    out.write(ch, 0, &m)
}

impl WalkScene {
    /// The fuselage, the inspection path on the skin and the planned footholds: sent once.
    pub(crate) fn static_scene(&mut self, out: &mut Out, mission: &Mission) -> Result<()> {
        let upd = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![
                fuselage(mission),
                inspection_path(mission),
                planned_footholds(mission),
            ],
        };
        let ch = out.ch.scene_static;
        out.write(ch, 0, &upd)?;
        // an inspection's target, nothing seen yet
        if let (Some(scene), Some(plan), Some((ch, _))) = (
            self.coverage.as_mut(),
            mission.inspection.as_ref(),
            out.ch.coverage,
        ) {
            scene.update(out, ch, 0, &plan.grid, None)?;
        }
        Ok(())
    }
}

/// The fuselage: a cylinder about the world X axis, a metre longer than the path's span.
fn fuselage(mission: &Mission) -> SceneEntity {
    let radius = mission.walk.fuselage.radius();
    let (lo, hi) = mission
        .path
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.s), hi.max(p.s))
        });
    let length = hi - lo + 1.0;
    let mut fuselage = entity(0, "fuselage", "fuselage");
    fuselage.cylinders.push(CylinderPrimitive {
        // the cylinder's axis is its z: turned onto the fuselage's X
        pose: Some(Pose {
            position: Some(vector(Vector3::new((lo + hi) / 2.0, 0.0, 0.0))),
            orientation: Some(quaternion(UnitQuaternion::from_axis_angle(
                &Vector3::y_axis(),
                std::f64::consts::FRAC_PI_2,
            ))),
        }),
        size: Some(vector(Vector3::new(2.0 * radius, 2.0 * radius, length))),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(color(0.6, 0.65, 0.7, 0.35)),
    });
    what(
        &mut fuselage,
        format!("the fuselage: a cylinder of radius {radius} m about the world X axis"),
    );
    fuselage
}

/// The inspection path on the skin, every centimetre of the unrolled path.
fn inspection_path(mission: &Mission) -> SceneEntity {
    let f = &mission.walk.fuselage;
    let radius = f.radius();
    let mut pts = Vec::new();
    for pair in mission.path.windows(2) {
        let (a, b) = (unrolled(radius, &pair[0]), unrolled(radius, &pair[1]));
        let n = ((b - a).norm() / 0.01).ceil().max(1.0) as usize;
        for i in 0..=n {
            let u = a + (b - a) * (i as f64 / n as f64);
            let p = SkinPoint {
                s: u.x,
                phi: u.y / radius,
            };
            // 2 mm above the skin, so the cylinder does not hide it
            pts.push(point(f.point(&p) + f.normal(&p) * 2e-3));
        }
    }
    let mut path = line_entity(0, "fuselage", "inspection_path", pts, 2.0, {
        color(0.2, 0.75, 0.3, 1.0)
    });
    what(
        &mut path,
        "the inspection path on the skin (the rivet line)".to_string(),
    );
    path
}

/// The planned footholds of both frames: the first phase's holder and mover, then every
/// phase's foothold.
fn planned_footholds(mission: &Mission) -> SceneEntity {
    let w = &mission.walk;
    let mut planned: Vec<(Which, Vector3<f64>)> = Vec::new();
    if let Some(p) = mission.phases.first() {
        let holder = match p.mover {
            Which::Inner => Which::Outer,
            Which::Outer => Which::Inner,
        };
        planned.push((holder, w.fuselage.point(&p.holder)));
        planned.push((p.mover, p.from));
    }
    planned.extend(
        mission
            .phases
            .iter()
            .map(|p| (p.mover, w.fuselage.point(&p.to))),
    );
    let mut footholds = spheres(0, "footholds_planned", &planned, 0.02);
    what(
        &mut footholds,
        format!(
            "the planned footholds: the inner frame's blue, the outer's orange ({} phases)",
            mission.phases.len()
        ),
    );
    footholds
}

/// A skin point as (s, R φ) on the skin unrolled.
fn unrolled(radius: f64, p: &SkinPoint<f64>) -> Vector2<f64> {
    Vector2::new(p.s, radius * p.phi)
}
