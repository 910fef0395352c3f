//! The scenario files of skinbot: the TOML format of a run ([`Scenario`]: the robot, the
//! reference or the walk on a fuselage, the controller, the disturbances, the timing), its
//! `--set` overrides ([`Override`]), the sweep files ([`sweep`]) and the validated types they
//! become; and the model at one state that `skinbot inspect` shows ([`inspect`]). What a run
//! reports is skinbot-run's.
//!
//! Every section is optional and defaults to the paper's Section 5 values (MODEL.md
//! section 7), except `name`. Unknown fields are errors. Angles are in degrees and named
//! `*_deg`; everything else is SI. The format is documented field by field in
//! `docs/scenario.md` and shown whole in `scenarios/paper.toml`.
//!
//! One job a module: [`raw`] is what serde reads (names, types, defaults taken from the
//! validated types' `paper()` values); `map`, `mission` and `inspection` turn it into
//! validated types and check no value themselves: every value goes into the constructor of
//! the type it builds (skinbot-core's and skinbot-sim's, all by the core's `validate` rule
//! book: a walk's step is a `StepSpec`), and `error` puts the type's `ParamError` under the
//! field's TOML path. What they refuse themselves is the file's form: a table given in two
//! forms at once, a drawn path beside an `[inspection]`, a name that cannot name a log file.
//! `overrides` applies `--set`; `mission` builds the walk that skinbot-run plans; [`sweep`]
//! reads sweep files the same way (a distribution's values by the rule book; a parameter's
//! form, and whether a truncated normal's window can be drawn from, are its own).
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
