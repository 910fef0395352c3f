//! The 3D view of the log, in Foxglove's types. Three scene topics, so that a seek (which
//! re-reads the latest message of each topic) finds everything again:
//! - `/scene/static`, once at t = 0: the surface, the desired path, the barrier box;
//! - `/scene/path`, at 1 Hz: the whole travelled path so far (at most [`MAX_PATH_POINTS`]);
//! - `/scene`, at 10 Hz: the arm, and the path since the last `/scene/path`.
//!
//! `/tf` places the frames and `/joint_states` drives the URDF (both at most 50 Hz).

use foxglove::messages::{
    line_primitive, Color, CubePrimitive, Duration, FrameTransform, FrameTransforms, JointState,
    JointStates, KeyValuePair, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    Vector3 as FVector3,
};
use nalgebra::{UnitQuaternion, Vector3};
use skinbot_sim::Sample;

use crate::spec::Plane;

use crate::error::Result;
use crate::messages::time;
use crate::out::Out;
use crate::{MAX_PATH_POINTS, PATH_RATE_HZ, PATH_SPACING_NS, SCENE_RATE_HZ, TF_RATE_HZ};

/// What the 3D view remembers between samples.
#[derive(Default)]
pub(crate) struct Scene3d {
    pub(crate) last_tf_ns: Option<u64>,
    pub(crate) last_scene_ns: Option<u64>,
    pub(crate) last_path_ns: Option<u64>,
    pub(crate) last_point_ns: Option<u64>,
    /// The whole travelled path, every `stride`-th point at [`PATH_SPACING_NS`].
    pub(crate) path: Vec<Vector3<f64>>,
    stride: u64,
    points: u64,
    /// The points since the last `/scene/path` (the first is its last point, so they join).
    pub(crate) recent: Vec<Vector3<f64>>,
}

impl Scene3d {
    /// Adds a point of the travelled path (every [`PATH_SPACING_NS`]).
    pub(crate) fn add_point(&mut self, x: Vector3<f64>) {
        if self.stride == 0 {
            self.stride = 1;
        }
        if self.points.is_multiple_of(self.stride) {
            self.path.push(x);
            if self.path.len() > MAX_PATH_POINTS {
                self.path = self.path.iter().step_by(2).copied().collect();
                self.stride *= 2;
            }
        }
        self.points += 1;
        self.recent.push(x);
    }
}

/// True when `period_ns` has passed since `last` (or there was none), and then `last` is now.
pub(crate) fn due(last: &mut Option<u64>, ns: u64, period_ns: u64) -> bool {
    let go = last.is_none_or(|t| ns >= t + period_ns);
    if go {
        *last = Some(ns);
    }
    go
}

pub(crate) fn vector(v: Vector3<f64>) -> FVector3 {
    FVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(crate) fn point(v: Vector3<f64>) -> Point3 {
    Point3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(crate) fn quaternion(q: UnitQuaternion<f64>) -> Quaternion {
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

pub(crate) fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

pub(crate) fn origin() -> Pose {
    Pose {
        position: Some(vector(Vector3::zeros())),
        orientation: Some(quaternion(UnitQuaternion::identity())),
    }
}

/// An entity at time `ns` in `frame_id`, frame-locked (it follows `/tf`), kept until replaced.
pub(crate) fn entity(ns: u64, frame_id: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(time(ns)),
        frame_id: frame_id.to_string(),
        id: id.to_string(),
        lifetime: Some(Duration::default()),
        frame_locked: true,
        ..Default::default()
    }
}

/// An entity holding one line strip through `points` (`thickness` in screen pixels).
pub(crate) fn line_entity(
    ns: u64,
    frame_id: &str,
    id: &str,
    points: Vec<Point3>,
    thickness: f64,
    color: Color,
) -> SceneEntity {
    let mut e = entity(ns, frame_id, id);
    e.lines.push(LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(origin()),
        thickness,
        scale_invariant: true,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    });
    e
}

/// The transform from `parent` to `child` at `ns`: `child`'s origin `at` and orientation
/// `rot` in `parent`.
pub(crate) fn transform(
    ns: u64,
    parent: &str,
    child: &str,
    at: Vector3<f64>,
    rot: UnitQuaternion<f64>,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(time(ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(vector(at)),
        rotation: Some(quaternion(rot)),
    }
}

/// The frames in the surface (the plane frame with O at the joint axis): `robot` (point A,
/// axes along the arm), `holder` (the URDF's root, at O) and `reference` (x_d, the barrier's).
pub(crate) fn arm_frames(s: &Sample<'_>, ns: u64) -> [FrameTransform; 3] {
    let arm = UnitQuaternion::from_euler_angles(0.0, -s.q.z, s.q.x);
    let still = UnitQuaternion::identity();
    [
        transform(ns, "surface", "robot", s.out.x, arm),
        transform(ns, "surface", "holder", Vector3::zeros(), still),
        transform(ns, "surface", "reference", s.reference.pos, still),
    ]
}

/// The URDF's joints, in its units: the slide is r = k θs in metres (its effort is left out:
/// τs is a screw torque, not the URDF's force).
pub(crate) fn joint_states(s: &Sample<'_>, ns: u64) -> JointStates {
    let x = s.out.x;
    let r = x.norm();
    let joint = |name: &str, position: f64, velocity: f64, effort: Option<f64>| JointState {
        name: name.to_string(),
        position: Some(position),
        velocity: Some(velocity),
        acceleration: None,
        effort,
    };
    let r_dot = s.out.xdot.dot(&x) / r.max(f64::MIN_POSITIVE);
    JointStates {
        timestamp: Some(time(ns)),
        joints: vec![
            joint("rotation", s.q.x, s.qd.x, Some(s.out.tau.x)),
            joint("pitch", s.q.z, s.qd.z, Some(s.out.tau.z)),
            joint("slide", r, r_dot, None),
        ],
    }
}

/// The surface and the desired path: sent once, kept until replaced.
pub(crate) fn static_scene(out: &mut Out, plane: &Plane<'_>) -> Result<()> {
    use skinbot_core::{Time, Trajectory};
    let sim = plane.timing;
    let n = 600u64;
    let end_ns = sim.steps() * sim.period_ns();
    let pts: Vec<Vector3<f64>> = (0..=n)
        .map(|i| {
            let t = Time::from_nanos(end_ns / n * i + end_ns % n * i / n);
            plane.reference.sample(t).pos
        })
        .collect();
    // the plane z = 0 of the surface frame, under the whole workspace and the base
    let (lo, hi) = pts.iter().fold(
        (Vector3::zeros(), Vector3::zeros()),
        |(lo, hi): (Vector3<f64>, Vector3<f64>), p| (lo.inf(p), hi.sup(p)),
    );
    let centre = (lo + hi) / 2.0;
    let mut surface = entity(0, "surface", "surface");
    surface.cubes.push(CubePrimitive {
        pose: Some(Pose {
            position: Some(vector(Vector3::new(centre.x, centre.y, -0.005))),
            orientation: Some(quaternion(UnitQuaternion::identity())),
        }),
        size: Some(vector(Vector3::new(
            hi.x - lo.x + 0.5,
            hi.y - lo.y + 0.5,
            0.01,
        ))),
        color: Some(color(0.6, 0.65, 0.7, 0.5)),
    });
    surface.metadata.push(KeyValuePair {
        key: "what".to_string(),
        value:
            "the equivalent inclined plane (aircraft skin), tilted by alpha about the world y axis"
                .to_string(),
    });
    let desired = line_entity(
        0,
        "surface",
        "desired_path",
        pts.into_iter().map(point).collect(),
        2.0,
        color(0.2, 0.5, 1.0, 1.0),
    );
    // the barrier: the box ±b around the reference point, which e1 must never leave
    let b = plane.bounds;
    let mut barrier = entity(0, "reference", "barrier");
    barrier.cubes.push(CubePrimitive {
        pose: Some(origin()),
        size: Some(vector(2.0 * b)),
        color: Some(color(0.9, 0.15, 0.15, 0.25)),
    });
    barrier.metadata.push(KeyValuePair {
        key: "what".to_string(),
        value: format!(
            "the barrier: e1 = x - x_d stays inside +-b = ({}, {}, {}) m",
            b.x, b.y, b.z
        ),
    });
    let upd = SceneUpdate {
        deletions: Vec::new(),
        entities: vec![surface, desired, barrier],
    };
    let ch = out.ch.scene_static;
    out.write(ch, 0, &upd)
}

impl Scene3d {
    /// The 3D view's share of a sample: `/tf` and `/joint_states` (50 Hz), the travelled
    /// path's points (50 Hz), `/scene/path` (1 Hz) and `/scene` (10 Hz).
    pub(crate) fn sample(&mut self, out: &mut Out, s: &Sample<'_>, ns: u64) -> Result<()> {
        let x = s.out.x;
        if due(&mut self.last_tf_ns, ns, 1_000_000_000 / TF_RATE_HZ) {
            // world → surface (tilted by α about world y) → robot (point A, axes along the
            // arm), holder (the URDF's root, at O); surface → reference (x_d, the barrier's)
            let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -s.slope);
            let mut transforms = vec![transform(ns, "world", "surface", Vector3::zeros(), tilt)];
            transforms.extend(arm_frames(s, ns));
            let tf = FrameTransforms { transforms };
            let ch = out.ch.tf;
            out.write(ch, ns, &tf)?;
            let js = joint_states(s, ns);
            let ch = out.ch.joint_states;
            out.write(ch, ns, &js)?;
        }
        if due(&mut self.last_point_ns, ns, PATH_SPACING_NS) {
            self.add_point(x);
        }
        if due(&mut self.last_path_ns, ns, 1_000_000_000 / PATH_RATE_HZ) {
            let mut pts: Vec<Point3> = self.path.iter().copied().map(point).collect();
            pts.push(point(x));
            let whole = line_entity(
                ns,
                "surface",
                "travelled_path",
                pts,
                2.0,
                color(1.0, 0.45, 0.1, 1.0),
            );
            let upd = SceneUpdate {
                deletions: Vec::new(),
                entities: vec![whole],
            };
            let ch = out.ch.scene_path;
            out.write(ch, ns, &upd)?;
            self.recent.clear();
            self.recent.push(x);
        }
        if due(&mut self.last_scene_ns, ns, 1_000_000_000 / SCENE_RATE_HZ) {
            let mut pts: Vec<Point3> = self.recent.iter().copied().map(point).collect();
            pts.push(point(x));
            let recent = line_entity(
                ns,
                "surface",
                "travelled_path_recent",
                pts,
                2.0,
                color(1.0, 0.45, 0.1, 1.0),
            );
            // the arm, from point A back to the base (r along −x of the robot frame)
            let arm_line = line_entity(
                ns,
                "robot",
                "arm",
                vec![
                    point(Vector3::zeros()),
                    point(Vector3::new(-x.norm(), 0.0, 0.0)),
                ],
                3.0,
                color(0.3, 0.3, 0.3, 1.0),
            );
            let upd = SceneUpdate {
                deletions: Vec::new(),
                entities: vec![recent, arm_line],
            };
            let ch = out.ch.scene;
            out.write(ch, ns, &upd)?;
        }
        Ok(())
    }
}
