//! The skinbot simulator: the plant of MODEL.md section 4 with friction, disturbance and a
//! changing slope ([`plant`]), a fixed-step RK4 integrator ([`rk4`]), the TOML scenario
//! format ([`scenario`]), the closed-loop runner with a zero-order-hold controller
//! ([`run`]) and the metrics of a run ([`metrics`]).
//!
//! Everything here is `f64`; the controllers come from `skinbot-core` unchanged, so what
//! runs here is what runs in firmware.

pub mod metrics;
pub mod plant;
pub mod rk4;
pub mod run;
pub mod scenario;

pub use metrics::Metrics;
pub use plant::{Disturbance, Friction, Plant, Slope};
pub use rk4::{Dynamics, Rk4};
pub use run::{ControllerKind, RunResult, Sample, Simulation};
pub use scenario::{Scenario, ScenarioError};

/// Nanoseconds per second (sim time is an integer count of nanoseconds).
pub const NS_PER_S: u64 = 1_000_000_000;
