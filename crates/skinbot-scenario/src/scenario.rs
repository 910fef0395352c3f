//! The validated [`Scenario`] and how it is read.

use skinbot_core::{BlfConfig, SmcConfig, SuctionCups};
use skinbot_sim::controller::ControllerKind;
use skinbot_sim::plant::Plant;
use skinbot_sim::run::Simulation;
use skinbot_sim::{Initial, Reference, SimConfig};

use crate::MissionSpec;

/// A validated scenario: every part is a validated type, and the parts agree with each
/// other (the controllers run at the simulation's period, the initial state lies inside
/// the model's guards and the barrier), which is why the fields are read through methods.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub(crate) name: String,
    pub(crate) description: String,
    pub(crate) source: String,
    pub(crate) plant: Plant,
    pub(crate) reference: Reference,
    pub(crate) kind: ControllerKind,
    pub(crate) blf: BlfConfig<f64, 7>,
    pub(crate) smc: SmcConfig<f64>,
    pub(crate) initial: Initial,
    pub(crate) simulation: SimConfig,
    pub(crate) cups: SuctionCups<f64>,
    pub(crate) stop_on_adhesion_loss: bool,
    pub(crate) mission: Option<MissionSpec>,
}

impl Scenario {
    /// The run of this scenario with controller `kind` (which may differ from the
    /// scenario's own, [`Scenario::kind`]).
    pub fn to_simulation(&self, kind: ControllerKind) -> Simulation {
        Simulation::from_parts(skinbot_sim::run::SimulationParts {
            plant: self.plant().clone(),
            reference: self.reference().clone(),
            kind,
            blf: self.blf(),
            smc: self.smc(),
            initial: self.initial(),
            timing: *self.simulation(),
            cups: *self.cups(),
            stop_on_adhesion_loss: self.stop_on_adhesion_loss(),
        })
    }

    /// Name (used for the default log file name).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Free text.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The walk on a fuselage (`[mission]`, or an `[inspection]`), not planned
    /// (skinbot-run plans it); `None` for a scenario with a `[reference]`.
    pub fn mission(&self) -> Option<&MissionSpec> {
        self.mission.as_ref()
    }

    /// The holder's suction cups (`[adhesion]`).
    pub fn cups(&self) -> &SuctionCups<f64> {
        &self.cups
    }

    /// Whether losing adhesion ends the run in a fault (`[adhesion] stop_on_loss`).
    pub fn stop_on_adhesion_loss(&self) -> bool {
        self.stop_on_adhesion_loss
    }

    /// The TOML text the scenario was read from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The controller the scenario selects.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    /// BLF-fuzzy controller configuration (also the bounds b of the metrics).
    pub fn blf(&self) -> &BlfConfig<f64, 7> {
        &self.blf
    }

    /// Sliding-mode configuration.
    pub fn smc(&self) -> &SmcConfig<f64> {
        &self.smc
    }

    /// Initial state.
    pub fn initial(&self) -> &Initial {
        &self.initial
    }

    /// Timing.
    pub fn simulation(&self) -> &SimConfig {
        &self.simulation
    }
}
