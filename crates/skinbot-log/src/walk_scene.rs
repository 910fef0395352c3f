//! A walk's 3D view: the static scene (`static_view`: the fuselage, the inspection path, the
//! planned footholds) and each sample's share (`/gait`, `/tf`, `/joint_states`, the feet's paths,
//! the cup rings); see `walk` for the topics.

use foxglove::messages::{
    CubePrimitive, CylinderPrimitive, FrameTransforms, KeyValuePair, Pose, SceneUpdate,
};
use nalgebra::{UnitQuaternion, Vector3};
use skinbot_core::SkinPoint;
use skinbot_sim::gait::Which;
use skinbot_sim::Mission;
use skinbot_sim::Sample;

use foxglove::messages::{SceneEntity, SpherePrimitive};
use nalgebra::{Matrix3, Rotation3};
use skinbot_core::{Fuselage, PlaneFrame};

use crate::coverage_scene::CoverageScene;
use crate::error::Result;
use crate::messages::{time, Gait};
use crate::out::Out;
use crate::scene::{
    arm_frames, color, due, entity, joint_states, line_entity, origin, point, quaternion,
    transform, vector, Scene3d,
};
use crate::{PATH_RATE_HZ, PATH_SPACING_NS, SCENE_RATE_HZ, TF_RATE_HZ};

mod static_view;

pub(crate) use static_view::static_margin;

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

impl WalkScene {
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
        let Some(now) = self.now.as_ref() else {
            return Ok(());
        };
        let gait = now.gait(ns);
        let (mover, frame, foot) = (now.mover, now.frame, now.foot);
        let trail = &mut self.trails[slot(mover)];
        if due(&mut trail.last_point_ns, ns, PATH_SPACING_NS) {
            trail.add_point(foot);
        }
        out.write(gait_ch, ns, &gait)?;
        if due(&mut scene3d.last_tf_ns, ns, 1_000_000_000 / TF_RATE_HZ) {
            frames(out, s, ns, &frame, &self.feet)?;
        }
        if due(&mut scene3d.last_path_ns, ns, self.path_period_ns) {
            self.path_update(out, ns, mover, foot)?;
        }
        if due(
            &mut scene3d.last_scene_ns,
            ns,
            1_000_000_000 / SCENE_RATE_HZ,
        ) {
            self.scene(out, s, ns, mover, foot)?;
        }
        Ok(())
    }

    /// `/scene` at `ns`: the moving foot's recent path, the arm, and each frame's cup ring,
    /// green while it holds, orange while it moves.
    fn scene(
        &self,
        out: &mut Out,
        s: &Sample<'_>,
        ns: u64,
        mover: Which,
        foot: Vector3<f64>,
    ) -> Result<()> {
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
            entities.push(cups(ns, w, w != mover, self.ring));
        }
        let upd = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        let ch = out.ch.scene;
        out.write(ch, ns, &upd)
    }
}

impl Now {
    /// The phase's `/gait` message at `ns`.
    fn gait(&self, ns: u64) -> Gait {
        let deg = |a: f64| a.to_degrees() as f32;
        Gait {
            timestamp: time(ns),
            phase: self.index,
            mover: self.mover.name().to_string(),
            segment: self.segment.to_string(),
            inner_attached: self.mover == Which::Outer,
            outer_attached: self.mover == Which::Inner,
            clearance: self.clearance as f32,
            foot: self.foot.into(),
            holder_s: self.holder.s as f32,
            holder_phi_deg: deg(self.holder.phi),
            alpha_deg: deg(self.frame.alpha),
            target_s: self.target.s as f32,
            target_phi_deg: deg(self.target.phi),
        }
    }
}

/// `/tf` and `/joint_states` at `ns`: world → fuselage → surface (the holder's plane
/// `frame`), the arm's frames, and each frame's foot at `feet`.
fn frames(
    out: &mut Out,
    s: &Sample<'_>,
    ns: u64,
    frame: &PlaneFrame<f64>,
    feet: &[Vector3<f64>; 2],
) -> Result<()> {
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
    out.write(ch, ns, &js)
}

/// Frame `w`'s cup ring of radius `ring` at `ns`: green when it `holds`, orange when it moves.
fn cups(ns: u64, w: Which, holds: bool, ring: f64) -> SceneEntity {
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
    e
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
