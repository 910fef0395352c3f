//! The skinbot simulator: the plant of MODEL.md section 4 with friction, disturbance and a
//! changing slope ([`plant`]), a fixed-step RK4 integrator ([`rk4`]), the TOML scenario
//! format ([`scenario`]), the closed-loop runner with a zero-order-hold controller
//! ([`run`]) and the metrics of a run ([`metrics`]).
//!
//! The modules form a DAG (checked by a test): `sample` ← `metrics`; `plant`, `reference`,
//! `timing`, `controller` ← `scenario` ← `run`. Every value a scenario can set is checked by
//! the validated type it builds (the core's, or `plant` and `timing` here) with the core's
//! rule book, `skinbot_core::validate`; `scenario` only maps TOML onto those types.
//!
//! Everything here is `f64`; the controllers come from `skinbot-core` unchanged, so what
//! runs here is what runs in firmware.

pub mod controller;
pub mod environment;
pub mod files;
pub mod gait;
pub mod initial;
pub mod metrics;
pub mod plant;
pub mod reference;
pub mod rk4;
pub mod run;
pub mod sample;
pub mod scenario;
pub mod sweep;
pub mod timing;

pub use controller::ControllerKind;
pub use initial::Initial;
pub use metrics::Metrics;
pub use plant::{Disturbance, Friction, Plant, SineTerm, Slope};
pub use reference::Reference;
pub use rk4::{Dynamics, Rk4};
pub use run::{RunResult, Simulation};
pub use sample::{Sample, TimedFault};
pub use scenario::{Scenario, ScenarioError};
pub use timing::SimConfig;

/// Nanoseconds per second (sim time is an integer count of nanoseconds).
pub use skinbot_core::time::NS_PER_S;
