//! The skinbot simulator: the closed loop's parts, one control period's step, and the models
//! a walk on a fuselage is planned and measured with.
//!
//! - The closed loop: the plant of MODEL.md section 4 ([`plant`]) with its friction,
//!   disturbance and changing slope ([`environment`]), a fixed-step RK4 integrator
//!   ([`rk4`]), the controller a run uses ([`controller`]), and one control period with a
//!   zero-order-hold controller ([`run`]: a [`Simulation`] stepped a period at a time; the
//!   loop that steps it is skinbot-run's `drive`). A run's reference, initial state and
//!   timing ([`reference`](mod@reference), [`initial`], [`timing`]), what its observers see of each period
//!   ([`sample`]) and its metrics ([`metrics`]).
//! - The walk: the double-frame gait's types (the walk, its frames, its phases and their
//!   reports), each phase's model, timing and reference, the static margin map and the
//!   planner of footholds along a path ([`gait`]; skinbot-run runs the phases); a planned
//!   mission ([`mission`]); and the inspection's grid of cells, its route planner and its
//!   coverage ([`inspection`]).
//!
//! The modules form a DAG (checked by a test). Every value of the validated types here
//! (`environment`, `initial`, `timing`, `inspection`) is checked with the core's rule book,
//! `skinbot_core::validate`.
//!
//! The scenario files that describe a run are skinbot-scenario's, one level up. This crate
//! depends on skinbot-core alone and writes nothing to stdout or stderr. Everything here is
//! `f64`; the controllers come from `skinbot-core` unchanged, so what runs here is what runs
//! in firmware.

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
pub use run::{Actuation, Current, RunResult, Simulation, SimulationParts};
pub use sample::{Sample, TimedFault};
pub use timing::SimConfig;

/// Nanoseconds per second (sim time is an integer count of nanoseconds).
pub use skinbot_core::time::NS_PER_S;
