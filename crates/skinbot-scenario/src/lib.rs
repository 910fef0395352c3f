//! The scenario files of skinbot: the TOML format of a run ([`Scenario`]: the robot, the
//! reference or the walk on a fuselage, the controller, the disturbances, the timing), its
//! `--set` overrides ([`Override`]), the sweep files ([`sweep`]), the validated types they
//! become, and what a run of one reports ([`Summary`], [`WalkSummary`]: what `run --summary`
//! writes).
//!
//! Every section is optional and defaults to the paper's Section 5 values (MODEL.md
//! section 7), except `name`. Unknown fields are errors. Angles are in degrees and named
//! `*_deg`; everything else is SI. The format is documented field by field in
//! `docs/scenario.md` and shown whole in `scenarios/paper.toml`.
//!
//! One job a module: [`raw`] is what serde reads (names, types, defaults taken from the
//! validated types' `paper()` values), `map` turns it into validated types (and checks
//! nothing itself: every rule is the core's `validate` or the simulator's types'), `error`
//! says what went wrong and where, `overrides` applies `--set`, `mission` plans a walk.
//!
//! Depends on skinbot-core and skinbot-sim (the types a scenario builds) and skinbot-files
//! (inputs are regular files); writes nothing to stdout or stderr.

#![deny(missing_docs)]

mod arr;
mod error;
pub mod inspect;
mod inspection;
mod map;
mod mission;
mod overrides;
pub mod raw;
mod read;
mod scenario;
pub mod sweep;

pub(crate) use error::parse as parse_text;
pub(crate) use error::read as read_file;
pub use error::ScenarioError;
pub use mission::MissionSpec;
pub(crate) use overrides::apply as apply_overrides;
pub use overrides::{value_of, Override};
pub use raw::RawRobot;
pub use read::load_robot;
pub use scenario::Scenario;
pub use skinbot_sim::reference::MAX_WAYPOINTS;
