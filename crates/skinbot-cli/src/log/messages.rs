//! The messages of the log, as serde writes them: skinbot's plot messages and Foxglove's
//! `FrameTransforms`, `SceneUpdate` and `Log`, with the field names of their schemas.

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

#[derive(Serialize, Clone, Copy)]
pub(super) struct Time {
    pub(super) sec: u32,
    pub(super) nsec: u32,
}

pub(super) fn time(ns: u64) -> Time {
    Time {
        sec: (ns / 1_000_000_000) as u32,
        nsec: (ns % 1_000_000_000) as u32,
    }
}

/// Logged values are rounded to f32 (7 significant digits, more than a plot or the 3D view
/// can show): it halves the JSON, and so the time a logged run takes (profiled). The summary
/// and the metrics are computed in f64 from the simulation, not from the log.
#[derive(Serialize, Clone, Copy)]
pub(super) struct Xyz {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) z: f32,
}

pub(super) fn xyz(x: f64, y: f64, z: f64) -> Xyz {
    Xyz {
        x: x as f32,
        y: y as f32,
        z: z as f32,
    }
}

impl From<Vector3<f64>> for Xyz {
    fn from(v: Vector3<f64>) -> Self {
        xyz(v.x, v.y, v.z)
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Joint {
    /// rotation θr
    pub(super) r: f32,
    /// slide θs
    pub(super) s: f32,
    /// pitch θp
    pub(super) p: f32,
}

impl From<Vector3<f64>> for Joint {
    fn from(v: Vector3<f64>) -> Self {
        Joint {
            r: v.x as f32,
            s: v.y as f32,
            p: v.z as f32,
        }
    }
}

#[derive(Serialize)]
pub(super) struct JointStateMsg {
    pub(super) timestamp: Time,
    pub(super) q: Joint,
    pub(super) qd: Joint,
    pub(super) tau: Joint,
}

#[derive(Serialize)]
pub(super) struct CartesianMsg {
    pub(super) timestamp: Time,
    pub(super) x: Xyz,
    pub(super) xdot: Xyz,
    pub(super) x_d: Xyz,
    pub(super) xdot_d: Xyz,
    pub(super) e1: Xyz,
    pub(super) e2: Xyz,
}

#[derive(Serialize)]
pub(super) struct ControllerMsg {
    pub(super) timestamp: Time,
    pub(super) controller: &'static str,
    pub(super) fx: Xyz,
    pub(super) barrier: Xyz,
    pub(super) phi: Xyz,
    pub(super) damping: Xyz,
    pub(super) switching: Xyz,
    pub(super) f_true: Xyz,
    pub(super) v1: f32,
    pub(super) barrier_usage: Xyz,
    pub(super) b: Xyz,
    pub(super) minus_b: Xyz,
    pub(super) theta_norm: f32,
    pub(super) alpha_virtual: Xyz,
    pub(super) slope_deg: f32,
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Quat {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) w: f64,
}

impl From<UnitQuaternion<f64>> for Quat {
    fn from(q: UnitQuaternion<f64>) -> Self {
        Quat {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

pub(super) const IDENTITY: Quat = Quat {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

#[derive(Serialize)]
pub(super) struct FrameTransform<'a> {
    pub(super) timestamp: Time,
    pub(super) parent_frame_id: &'a str,
    pub(super) child_frame_id: &'a str,
    pub(super) translation: Xyz,
    pub(super) rotation: Quat,
}

#[derive(Serialize)]
pub(super) struct FrameTransforms<'a> {
    pub(super) transforms: Vec<FrameTransform<'a>>,
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Color {
    pub(super) r: f64,
    pub(super) g: f64,
    pub(super) b: f64,
    pub(super) a: f64,
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Pose {
    pub(super) position: Xyz,
    pub(super) orientation: Quat,
}

pub(super) const ORIGIN: Pose = Pose {
    position: Xyz {
        x: 0.0,
        y: 0.0,
        z: 0.0,
    },
    orientation: IDENTITY,
};

#[derive(Serialize)]
pub(super) struct Cube {
    pub(super) pose: Pose,
    pub(super) size: Xyz,
    pub(super) color: Color,
}

#[derive(Serialize)]
pub(super) struct Line {
    #[serde(rename = "type")]
    pub(super) kind: u8,
    pub(super) pose: Pose,
    pub(super) thickness: f64,
    pub(super) scale_invariant: bool,
    pub(super) points: Vec<Xyz>,
    pub(super) color: Color,
    pub(super) colors: [Color; 0],
    pub(super) indices: [u32; 0],
}

#[derive(Serialize)]
pub(super) struct KeyValue {
    pub(super) key: &'static str,
    pub(super) value: String,
}

#[derive(Serialize)]
pub(super) struct Entity<'a> {
    pub(super) timestamp: Time,
    pub(super) frame_id: &'a str,
    pub(super) id: String,
    pub(super) lifetime: Time,
    pub(super) frame_locked: bool,
    pub(super) metadata: Vec<KeyValue>,
    pub(super) arrows: [u8; 0],
    pub(super) cubes: Vec<Cube>,
    pub(super) spheres: [u8; 0],
    pub(super) cylinders: [u8; 0],
    pub(super) lines: Vec<Line>,
    pub(super) triangles: [u8; 0],
    pub(super) texts: [u8; 0],
    pub(super) models: [u8; 0],
}

impl<'a> Entity<'a> {
    pub(super) fn new(ns: u64, frame_id: &'a str, id: &str) -> Self {
        Entity {
            timestamp: time(ns),
            frame_id,
            id: id.to_string(),
            lifetime: time(0),
            frame_locked: true,
            metadata: Vec::new(),
            arrows: [],
            cubes: Vec::new(),
            spheres: [],
            cylinders: [],
            lines: Vec::new(),
            triangles: [],
            texts: [],
            models: [],
        }
    }
}

#[derive(Serialize)]
pub(super) struct SceneUpdate<'a> {
    pub(super) deletions: [u8; 0],
    pub(super) entities: Vec<Entity<'a>>,
}

#[derive(Serialize)]
pub(super) struct LogMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) level: u8,
    pub(super) message: &'a str,
    pub(super) name: &'a str,
    pub(super) file: &'a str,
    pub(super) line: u32,
}

/// Foxglove log levels.
#[derive(Clone, Copy)]
pub enum Level {
    /// INFO
    Info = 2,
    /// WARNING
    Warning = 3,
    /// ERROR
    Error = 4,
}

pub(super) fn line(points: Vec<Xyz>, thickness: f64, color: Color) -> Line {
    Line {
        kind: 0,
        pose: ORIGIN,
        thickness,
        scale_invariant: true,
        points,
        color,
        colors: [],
        indices: [],
    }
}
