//! skinbot's own log messages (`skinbot.*`): one Rust type each, written by both encoders:
//! prost for protobuf (the fields and tags of `proto/skinbot.proto`) and serde for JSON (the
//! field names of `schemas/skinbot.*.json`). `plot` reads them back with the same types.
//! Foxglove's messages (`foxglove.*`) are the `foxglove` crate's own types.

use foxglove::messages::Timestamp;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Simulation time `ns` as a Foxglove timestamp (sec, nsec).
pub fn time(ns: u64) -> Timestamp {
    // u32 seconds reach year 2106 of simulation time; a run is at most 1e9 steps of ≤ 1 s
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A Cartesian vector in the plane frame, rounded to f32 (7 significant digits, more than a
/// plot or the 3D view can show). The summary and the metrics are computed in f64 from the
/// simulation, not from the log.
#[derive(Clone, Copy, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Xyz {
    /// x, up the slope
    #[prost(float, tag = "1")]
    pub x: f32,
    /// y, across the slope
    #[prost(float, tag = "2")]
    pub y: f32,
    /// z, out of the surface
    #[prost(float, tag = "3")]
    pub z: f32,
}

impl From<Vector3<f64>> for Xyz {
    fn from(v: Vector3<f64>) -> Self {
        Xyz {
            x: v.x as f32,
            y: v.y as f32,
            z: v.z as f32,
        }
    }
}

impl Xyz {
    /// The components in f64.
    pub fn f64s(&self) -> [f64; 3] {
        [self.x, self.y, self.z].map(f64::from)
    }
}

/// A joint vector: rotation θr, slide θs, pitch θp.
#[derive(Clone, Copy, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Joint {
    /// rotation θr
    #[prost(float, tag = "1")]
    pub r: f32,
    /// slide θs
    #[prost(float, tag = "2")]
    pub s: f32,
    /// pitch θp
    #[prost(float, tag = "3")]
    pub p: f32,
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

impl Joint {
    /// The components in f64.
    pub fn f64s(&self) -> [f64; 3] {
        [self.r, self.s, self.p].map(f64::from)
    }
}

/// `skinbot.JointState` on `/robot/joint_state`.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct JointState {
    /// simulation time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// q, rad
    #[prost(message, required, tag = "2")]
    pub q: Joint,
    /// q̇, rad/s
    #[prost(message, required, tag = "3")]
    pub qd: Joint,
    /// τ = Jᵀ Fx, N·m
    #[prost(message, required, tag = "4")]
    pub tau: Joint,
}

/// `skinbot.Cartesian` on `/robot/cartesian`.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Cartesian {
    /// simulation time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// position of point A, m
    #[prost(message, required, tag = "2")]
    pub x: Xyz,
    /// velocity of point A, m/s
    #[prost(message, required, tag = "3")]
    pub xdot: Xyz,
    /// reference x_d, m
    #[prost(message, required, tag = "4")]
    pub x_d: Xyz,
    /// reference velocity, m/s
    #[prost(message, required, tag = "5")]
    pub xdot_d: Xyz,
    /// e1 = x − x_d, m
    #[prost(message, required, tag = "6")]
    pub e1: Xyz,
    /// e2 = ẋ − α (s for smc), m/s
    #[prost(message, required, tag = "7")]
    pub e2: Xyz,
}

/// `skinbot.Controller` on `/controller`.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Controller {
    /// simulation time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// blf-fuzzy or smc
    #[prost(string, tag = "2")]
    pub controller: String,
    /// Fx, N
    #[prost(message, required, tag = "3")]
    pub fx: Xyz,
    /// barrier term, N
    #[prost(message, required, tag = "4")]
    pub barrier: Xyz,
    /// Φ, the fuzzy estimate, N (the schema's field `phi`)
    #[prost(message, required, tag = "5")]
    #[serde(rename = "phi")]
    pub estimate: Xyz,
    /// damping term, N
    #[prost(message, required, tag = "6")]
    pub damping: Xyz,
    /// switching term, N
    #[prost(message, required, tag = "7")]
    pub switching: Xyz,
    /// the true unknown dynamics f, N
    #[prost(message, required, tag = "8")]
    pub f_true: Xyz,
    /// V1
    #[prost(float, tag = "9")]
    pub v1: f32,
    /// |e1| / b
    #[prost(message, required, tag = "10")]
    pub barrier_usage: Xyz,
    /// b, m
    #[prost(message, required, tag = "11")]
    pub b: Xyz,
    /// −b, m
    #[prost(message, required, tag = "12")]
    pub minus_b: Xyz,
    /// ‖θ‖
    #[prost(float, tag = "13")]
    pub theta_norm: f32,
    /// α, m/s
    #[prost(message, required, tag = "14")]
    pub alpha_virtual: Xyz,
    /// inclination, °
    #[prost(float, tag = "15")]
    pub slope_deg: f32,
}

/// `skinbot.Adhesion` on `/adhesion`: the holder's wrench and its cups' margins.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Adhesion {
    /// simulation time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// N, N
    #[prost(float, tag = "2")]
    pub normal_force: f32,
    /// min(detach, shear, tip)
    #[prost(float, tag = "3")]
    pub margin: f32,
    /// detach, slip, tip or twist
    #[prost(string, tag = "4")]
    pub limit: String,
    /// N / P
    #[prost(float, tag = "5")]
    pub detach: f32,
    /// sliding alone
    #[prost(float, tag = "6")]
    pub slip: f32,
    /// tipping
    #[prost(float, tag = "7")]
    pub tip: f32,
    /// spinning alone
    #[prost(float, tag = "8")]
    pub twist: f32,
    /// sliding and spinning
    #[prost(float, tag = "9")]
    pub shear: f32,
    /// F at O, N
    #[prost(message, required, tag = "10")]
    pub force: Xyz,
    /// M about O, N·m
    #[prost(message, required, tag = "11")]
    pub moment: Xyz,
}

/// `skinbot.RobotDescription` on `/robot_description`: the URDF.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct RobotDescription {
    /// the URDF document
    #[prost(string, tag = "1")]
    pub data: String,
}

/// `skinbot.StaticMargin` on `/gait/margin`: a walk's static margin map m_s(φ) (MODEL.md
/// section 12), once at t = 0 (missions only): the worst stance at rest of either frame
/// holding, every degree from the crown to the belly, and an inspection's `margin_min`. In
/// f64, so that a figure drawn from the log is the one drawn from the walk.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct StaticMargin {
    /// 0
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// angle from the crown, °
    #[prost(double, repeated, tag = "2")]
    pub phi_deg: Vec<f64>,
    /// the static margin there
    #[prost(double, repeated, tag = "3")]
    pub margin: Vec<f64>,
    /// the limit that sets it
    #[prost(string, repeated, tag = "4")]
    pub limit: Vec<String>,
    /// the walk is an inspection
    #[prost(bool, tag = "5")]
    pub inspection: bool,
    /// the inspection's margin_min (0 for a drawn path)
    #[prost(double, tag = "6")]
    pub margin_min: f64,
}

/// `skinbot.Gait` on `/gait`: a walk's state at every logged sample (missions only).
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Gait {
    /// mission time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// phase index
    #[prost(uint32, tag = "2")]
    pub phase: u32,
    /// inner or outer
    #[prost(string, tag = "3")]
    pub mover: String,
    /// lift, travel, lower or settle
    #[prost(string, tag = "4")]
    pub segment: String,
    /// the inner frame holds
    #[prost(bool, tag = "5")]
    pub inner_attached: bool,
    /// the outer frame holds
    #[prost(bool, tag = "6")]
    pub outer_attached: bool,
    /// the moving foot's clearance to the skin, m
    #[prost(float, tag = "7")]
    pub clearance: f32,
    /// the moving foot, world, m
    #[prost(message, required, tag = "8")]
    pub foot: Xyz,
    /// the holder's foothold s, m
    #[prost(float, tag = "9")]
    pub holder_s: f32,
    /// the holder's foothold φ, °
    #[prost(float, tag = "10")]
    pub holder_phi_deg: f32,
    /// the holder's plane's α, °
    #[prost(float, tag = "11")]
    pub alpha_deg: f32,
    /// the target foothold s, m
    #[prost(float, tag = "12")]
    pub target_s: f32,
    /// the target foothold φ, °
    #[prost(float, tag = "13")]
    pub target_phi_deg: f32,
}

/// `skinbot.PhaseEnd` on `/gait/phase`: one phase's row of the table, at its end.
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct PhaseEnd {
    /// mission time at the phase's end
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// phase index
    #[prost(uint32, tag = "2")]
    pub phase: u32,
    /// inner or outer
    #[prost(string, tag = "3")]
    pub mover: String,
    /// ended on its foothold
    #[prost(bool, tag = "4")]
    pub completed: bool,
    /// why not
    #[prost(string, tag = "5")]
    pub fault: String,
    /// m
    #[prost(double, tag = "6")]
    pub holder_s: f64,
    /// °
    #[prost(double, tag = "7")]
    pub holder_phi_deg: f64,
    /// °
    #[prost(double, tag = "8")]
    pub alpha_deg: f64,
    /// m
    #[prost(double, tag = "9")]
    pub target_s: f64,
    /// °
    #[prost(double, tag = "10")]
    pub target_phi_deg: f64,
    /// m
    #[prost(double, tag = "11")]
    pub end_s: f64,
    /// °
    #[prost(double, tag = "12")]
    pub end_phi_deg: f64,
    /// m
    #[prost(double, tag = "13")]
    pub step_length: f64,
    /// s
    #[prost(double, tag = "14")]
    pub duration_s: f64,
    /// m
    #[prost(message, required, tag = "15")]
    pub e1_min: Xyz,
    /// m
    #[prost(message, required, tag = "16")]
    pub e1_max: Xyz,
    /// m
    #[prost(double, tag = "17")]
    pub clearance_min: f64,
    /// s, < 0: none
    #[prost(double, tag = "18")]
    pub skin_contact_s: f64,
    /// 1
    #[prost(double, tag = "19")]
    pub adhesion_margin_min: f64,
    /// detach, slip, tip or twist
    #[prost(string, tag = "20")]
    pub adhesion_limit: String,
    /// °
    #[prost(double, tag = "21")]
    pub landing_tilt_deg: f64,
    /// m
    #[prost(double, tag = "22")]
    pub end_error: f64,
    /// m
    #[prost(double, tag = "23")]
    pub fuselage_radius: f64,
    /// the scenario's name
    #[prost(string, tag = "24")]
    pub scenario: String,
}

/// `skinbot.Pil` on `/pil`: one exchange of processor in the loop (`skinbot pil`).
#[derive(Clone, PartialEq, prost::Message, Serialize, Deserialize)]
pub struct Pil {
    /// simulation time
    #[prost(message, required, tag = "1")]
    pub timestamp: Timestamp,
    /// the sample's sequence number
    #[prost(uint32, tag = "2")]
    pub seq: u32,
    /// ok, fault, holding, stopped or none
    #[prost(string, tag = "3")]
    pub status: String,
    /// the fault's guard or the refusal
    #[prost(string, tag = "4")]
    pub code: String,
    /// the host applied the last torque it received
    #[prost(bool, tag = "5")]
    pub held: bool,
    /// µs
    #[prost(float, tag = "6")]
    pub round_trip_us: f32,
    /// the step's cost on the MCU
    #[prost(uint32, tag = "7")]
    pub instructions: u32,
    /// segments the firmware refused
    #[prost(uint32, tag = "8")]
    pub refused: u32,
    /// frames lost by injection so far
    #[prost(uint32, tag = "9")]
    pub dropped: u32,
    /// frames corrupted by injection so far
    #[prost(uint32, tag = "10")]
    pub corrupted: u32,
    /// frames delayed by injection so far
    #[prost(uint32, tag = "11")]
    pub delayed: u32,
    /// answers for an earlier period
    #[prost(uint32, tag = "12")]
    pub late: u32,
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
