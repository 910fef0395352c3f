//! A walk's 3D view: the static scene (the fuselage, the inspection path, the planned
//! footholds) and each sample's share (`/gait`, `/tf`, `/joint_states`, the feet's paths,
//! the cup rings); see `walk` for the topics.

use foxglove::messages::{
    CubePrimitive, CylinderPrimitive, FrameTransforms, KeyValuePair, Pose, SceneUpdate,
};
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use skinbot_core::SkinPoint;
use skinbot_sim::gait::Which;
use skinbot_sim::Mission;
use skinbot_sim::Sample;

use foxglove::messages::{SceneEntity, SpherePrimitive};
use nalgebra::{Matrix3, Rotation3};
use skinbot_core::{Fuselage, PlaneFrame};

use crate::coverage_scene::CoverageScene;
use crate::error::Result;
use crate::messages::{time, Gait, StaticMargin};
use crate::out::Out;
use crate::scene::{
    arm_frames, color, due, entity, joint_states, line_entity, origin, point, quaternion,
    transform, vector, Scene3d,
};
use crate::{PATH_RATE_HZ, PATH_SPACING_NS, SCENE_RATE_HZ, TF_RATE_HZ};

/// Colours of the two frames, the same in every view.
const INNER: (f64, f64, f64) = (0.15, 0.45, 0.9);
const OUTER: (f64, f64, f64) = (0.85, 0.35, 0.1);

/// The phase being logged.
pub(crate) struct Now {
    pub(crate) mover: Which,
    pub(crate) holder: SkinPoint<f64>,
    pub(crate) target: SkinPoint<f64>,
    pub(crate) frame: PlaneFrame<f64>,
    pub(crate) index: u32,
    pub(crate) segment: &'static str,
    pub(crate) foot: Vector3<f64>,
    pub(crate) clearance: f64,
}

/// A walk's 3D view and its state between samples.
pub(crate) struct WalkScene {
    pub(crate) period_ns: u64,
    /// How often `/scene/path` is sent, ns: every second ([`PATH_RATE_HZ`]), an inspection's
    /// once a phase (its hours of trails and a thousand footholds, resent every second, would
    /// be most of the log).
    pub(crate) path_period_ns: u64,
    /// The cups' ring radius, m (the discs of the view).
    pub(crate) ring: f64,
    pub(crate) fuselage: Fuselage<f64>,
    /// Each frame's foot, world: the mover's follows the samples.
    pub(crate) feet: [Vector3<f64>; 2],
    /// The travelled paths of the inner and the outer foot.
    pub(crate) trails: [Scene3d; 2],
    /// Footholds landed on, in order.
    pub(crate) landed: Vec<(Which, Vector3<f64>)>,
    /// How many of them `/scene/path` has sent.
    landed_sent: usize,
    /// `/scene/path` messages sent (their entities' numbers).
    path_updates: u64,
    pub(crate) now: Option<Now>,
    /// Mission time of the last sample seen, ns.
    pub(crate) last_ns: u64,
    /// The planned phases (what a phase that could not start was to be).
    pub(crate) planned: Vec<skinbot_sim::gait::Phase>,
    /// The scenario's name.
    pub(crate) scenario: String,
    /// An inspection's coverage mesh.
    pub(crate) coverage: Option<CoverageScene>,
}

impl WalkScene {
    /// The view at the start of `mission`: the first phase's feet, nothing travelled.
    pub(crate) fn new(mission: &Mission, scenario: &str) -> Self {
        let w = &mission.walk;
        let mut feet = [Vector3::zeros(); 2];
        if let Some(p) = mission.phases.first() {
            feet[slot(p.mover)] = p.from;
            let holder = match p.mover {
                Which::Inner => Which::Outer,
                Which::Outer => Which::Inner,
            };
            feet[slot(holder)] = w.fuselage.point(&p.holder);
        }
        WalkScene {
            period_ns: 1_000_000_000 / u64::from(w.rate_hz.max(1)),
            path_period_ns: if mission.inspection.is_some() {
                mission.phase_ns().max(1_000_000_000 / PATH_RATE_HZ)
            } else {
                1_000_000_000 / PATH_RATE_HZ
            },
            ring: w.inner.cups.ring_radius().max(w.outer.cups.ring_radius()),
            fuselage: w.fuselage,
            feet,
            trails: Default::default(),
            landed: Vec::new(),
            landed_sent: 0,
            path_updates: 0,
            now: None,
            last_ns: 0,
            planned: mission.phases.clone(),
            scenario: scenario.to_string(),
            coverage: mission
                .inspection
                .as_ref()
                .map(|p| CoverageScene::new(&p.grid, w.fuselage)),
        }
    }
}

pub(crate) fn slot(w: Which) -> usize {
    match w {
        Which::Inner => 0,
        Which::Outer => 1,
    }
}

pub(crate) fn rgb(c: (f64, f64, f64), a: f64) -> foxglove::messages::Color {
    color(c.0, c.1, c.2, a)
}

pub(crate) fn frame_colour(w: Which) -> (f64, f64, f64) {
    match w {
        Which::Inner => INNER,
        Which::Outer => OUTER,
    }
}

pub(crate) fn rotation(axes: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*axes))
}

pub(crate) fn spheres(ns: u64, id: &str, feet: &[(Which, Vector3<f64>)], size: f64) -> SceneEntity {
    let mut e = entity(ns, "fuselage", id);
    for (w, at) in feet {
        e.spheres.push(SpherePrimitive {
            pose: Some(Pose {
                position: Some(vector(*at)),
                orientation: Some(quaternion(UnitQuaternion::identity())),
            }),
            size: Some(vector(Vector3::repeat(size))),
            color: Some(rgb(frame_colour(*w), 0.9)),
        });
    }
    e
}

pub(crate) fn what(e: &mut SceneEntity, text: String) {
    e.metadata.push(KeyValuePair {
        key: "what".to_string(),
        value: text,
    });
}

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
        let w = &mission.walk;
        let radius = w.fuselage.radius();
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
        // the inspection path on the skin, every centimetre of the unrolled path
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
                pts.push(point(w.fuselage.point(&p) + w.fuselage.normal(&p) * 2e-3));
            }
        }
        let mut path = line_entity(0, "fuselage", "inspection_path", pts, 2.0, {
            color(0.2, 0.75, 0.3, 1.0)
        });
        what(
            &mut path,
            "the inspection path on the skin (the rivet line)".to_string(),
        );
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
        let upd = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![fuselage, path, footholds],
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

    /// A walk's share of a sample: `/gait`, `/tf` and `/joint_states` (50 Hz), the feet's
    /// paths (50 Hz), `/scene/path` (1 Hz) and `/scene` (10 Hz).
    pub(crate) fn sample(
        &mut self,
        out: &mut Out,
        scene3d: &mut Scene3d,
        s: &Sample<'_>,
        ns: u64,
    ) -> Result<()> {
        let Some((gait_ch, _)) = out.ch.gait else {
            return Ok(());
        };
        let walk = &mut *self;
        let Some(now) = walk.now.as_ref() else {
            return Ok(());
        };
        let deg = |a: f64| a.to_degrees() as f32;
        let gait = Gait {
            timestamp: time(ns),
            phase: now.index,
            mover: now.mover.name().to_string(),
            segment: now.segment.to_string(),
            inner_attached: now.mover == Which::Outer,
            outer_attached: now.mover == Which::Inner,
            clearance: now.clearance as f32,
            foot: now.foot.into(),
            holder_s: now.holder.s as f32,
            holder_phi_deg: deg(now.holder.phi),
            alpha_deg: deg(now.frame.alpha),
            target_s: now.target.s as f32,
            target_phi_deg: deg(now.target.phi),
        };
        let (mover, frame, foot) = (now.mover, now.frame, now.foot);
        let feet = walk.feet;
        let ring = walk.ring;
        if due(
            &mut walk.trails[slot(mover)].last_point_ns,
            ns,
            PATH_SPACING_NS,
        ) {
            walk.trails[slot(mover)].add_point(foot);
        }
        out.write(gait_ch, ns, &gait)?;
        if due(&mut scene3d.last_tf_ns, ns, 1_000_000_000 / TF_RATE_HZ) {
            let plane = rotation(&frame.axes);
            let mut transforms = vec![
                transform(
                    ns,
                    "world",
                    "fuselage",
                    Vector3::zeros(),
                    UnitQuaternion::identity(),
                ),
                transform(ns, "fuselage", "surface", frame.origin, plane),
            ];
            transforms.extend(arm_frames(s, ns));
            // each frame's foot: the holder's on its foothold, the mover's where it is; both
            // with the holder's plane's axes (the frames slide, they do not turn)
            transforms.push(transform(ns, "fuselage", "inner", feet[0], plane));
            transforms.push(transform(ns, "fuselage", "outer", feet[1], plane));
            let tf = FrameTransforms { transforms };
            let ch = out.ch.tf;
            out.write(ch, ns, &tf)?;
            let js = joint_states(s, ns);
            let ch = out.ch.joint_states;
            out.write(ch, ns, &js)?;
        }
        if due(&mut scene3d.last_path_ns, ns, self.path_period_ns) {
            self.path_update(out, ns, mover, foot)?;
        }
        if due(
            &mut scene3d.last_scene_ns,
            ns,
            1_000_000_000 / SCENE_RATE_HZ,
        ) {
            let mut pts: Vec<_> = self.trails[slot(mover)]
                .recent
                .iter()
                .copied()
                .map(point)
                .collect();
            pts.push(point(foot));
            let mut entities = vec![
                line_entity(
                    ns,
                    "fuselage",
                    "travelled_path_recent",
                    pts,
                    2.0,
                    rgb(frame_colour(mover), 1.0),
                ),
                line_entity(
                    ns,
                    "robot",
                    "arm",
                    vec![
                        point(Vector3::zeros()),
                        point(Vector3::new(-s.out.x.norm(), 0.0, 0.0)),
                    ],
                    3.0,
                    color(0.3, 0.3, 0.3, 1.0),
                ),
            ];
            for w in [Which::Inner, Which::Outer] {
                let holds = w != mover;
                let mut e = entity(ns, w.name(), &format!("{}_cups", w.name()));
                e.cylinders.push(CylinderPrimitive {
                    pose: Some(origin()),
                    size: Some(vector(Vector3::new(2.0 * ring, 2.0 * ring, 0.01))),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: Some(if holds {
                        color(0.1, 0.7, 0.2, 0.6)
                    } else {
                        color(0.95, 0.6, 0.1, 0.6)
                    }),
                });
                e.cubes.push(CubePrimitive {
                    pose: Some(origin()),
                    size: Some(vector(Vector3::new(0.04, 0.04, 0.04))),
                    color: Some(rgb(frame_colour(w), 1.0)),
                });
                e.metadata.push(KeyValuePair {
                    key: "state".to_string(),
                    value: if holds { "attached" } else { "moving" }.to_string(),
                });
                entities.push(e);
            }
            let upd = SceneUpdate {
                deletions: Vec::new(),
                entities,
            };
            let ch = out.ch.scene;
            out.write(ch, ns, &upd)?;
        }
        Ok(())
    }
}

impl WalkScene {
    /// `/scene/path`: what is new since the last one, as entities of their own (Foxglove
    /// keeps the earlier ones): each foot's path since then (`inner_path/K`,
    /// `outer_path/K`, from the last point sent, so the pieces join) and the footholds
    /// landed on since (`footholds_landed/K`).
    pub(crate) fn path_update(
        &mut self,
        out: &mut Out,
        ns: u64,
        mover: Which,
        foot: Vector3<f64>,
    ) -> Result<()> {
        let k = self.path_updates;
        self.path_updates += 1;
        let mut entities = Vec::new();
        for w in [Which::Inner, Which::Outer] {
            let trail = &mut self.trails[slot(w)];
            if w == mover {
                trail.recent.push(foot);
            }
            if trail.recent.len() >= 2 {
                let pts: Vec<_> = trail.recent.iter().copied().map(point).collect();
                let mut e = line_entity(
                    ns,
                    "fuselage",
                    &format!("{}_path/{k}", w.name()),
                    pts,
                    2.0,
                    rgb(frame_colour(w), 1.0),
                );
                what(&mut e, format!("the {} frame's foot: its path", w.name()));
                entities.push(e);
            }
            // the next piece starts where this one ends
            if let Some(last) = trail.recent.last().copied() {
                trail.recent.clear();
                trail.recent.push(last);
            }
        }
        if self.landed.len() > self.landed_sent {
            let new = &self.landed[self.landed_sent..];
            let mut e = spheres(ns, &format!("footholds_landed/{k}"), new, 0.03);
            what(&mut e, "footholds landed on".to_string());
            entities.push(e);
            self.landed_sent = self.landed.len();
        }
        if entities.is_empty() {
            return Ok(());
        }
        let upd = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        let ch = out.ch.scene_path;
        out.write(ch, ns, &upd)
    }
}

/// A skin point as (s, R φ) on the skin unrolled.
fn unrolled(radius: f64, p: &SkinPoint<f64>) -> Vector2<f64> {
    Vector2::new(p.s, radius * p.phi)
}
