//! The skinbot simulator: the plant of MODEL.md section 4 with friction, disturbance and a
//! changing slope ([`plant`]), a fixed-step RK4 integrator ([`rk4`]), the closed-loop runner
//! with a zero-order-hold controller ([`run`]), the metrics of a run ([`metrics`]), and the
//! double-frame walk on a fuselage ([`gait`]: the footholds planned, each phase run).
//!
//! The modules form a DAG (checked by a test). Every value of the validated types here
//! (`plant`, `timing`) is checked with the core's rule book, `skinbot_core::validate`.
//!
//! This crate is the closed loop's hot path, and only that: the scenario files that describe
//! a run are skinbot-scenario's, one level up. It depends on skinbot-core alone and writes
//! nothing to stdout or stderr. Everything here is `f64`; the controllers come from
//! `skinbot-core` unchanged, so what runs here is what runs in firmware.

#![deny(missing_docs)]

pub mod controller;
pub mod environment;
pub mod gait;
pub mod initial;
pub mod inspection;
pub mod metrics;
pub mod mission;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod run;
pub mod sample;
pub mod timing;

pub use controller::ControllerKind;
pub use initial::Initial;
pub use metrics::Metrics;
pub use mission::Mission;
pub use plant::{Disturbance, Friction, Plant, SineTerm, Slope};
pub use reference::Reference;
pub use rk4::{Dynamics, Rk4};
pub use run::{Actuation, Current, RunResult, Simulation};
pub use sample::{Sample, TimedFault};
pub use timing::SimConfig;

/// Nanoseconds per second (sim time is an integer count of nanoseconds).
pub use skinbot_core::time::NS_PER_S;
