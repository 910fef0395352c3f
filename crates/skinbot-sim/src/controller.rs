//! Which controller a run uses, and the one value that steps it in the hot loop.

use skinbot_core::{
    BlfConfig, BlfState, ControlInput, ControlOutput, Fault, JointTrig, SmcConfig, SmcState,
};

/// Which controller a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// The BLF backstepping controller with fuzzy approximation (`blf-fuzzy`).
    BlfFuzzy,
    /// The sliding-mode baseline of MODEL.md section 6 (`smc`).
    Smc,
}

impl ControllerKind {
    /// The name used in scenarios and output (`blf-fuzzy`, `smc`).
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::BlfFuzzy => "blf-fuzzy",
            ControllerKind::Smc => "smc",
        }
    }

    /// Both kinds, BLF first.
    pub const ALL: [ControllerKind; 2] = [ControllerKind::BlfFuzzy, ControllerKind::Smc];

    /// The kind named `name` ([`ControllerKind::name`]).
    pub fn from_name(name: &str) -> Option<ControllerKind> {
        ControllerKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Its place in [`ControllerKind::ALL`].
    pub fn index(self) -> usize {
        match self {
            ControllerKind::BlfFuzzy => 0,
            ControllerKind::Smc => 1,
        }
    }
}

/// A configured controller with its state. One value per run, stepped in the hot loop: no
/// box, so no indirection per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub(crate) enum AnyController {
    Blf(BlfConfig<f64, 7>, BlfState<f64, 7>),
    Smc(SmcConfig<f64>, SmcState<f64>),
}

impl AnyController {
    pub(crate) fn new(kind: ControllerKind, blf: &BlfConfig<f64, 7>, smc: &SmcConfig<f64>) -> Self {
        match kind {
            ControllerKind::BlfFuzzy => AnyController::Blf(*blf, blf.init_state()),
            ControllerKind::Smc => AnyController::Smc(*smc, smc.init_state()),
        }
    }

    /// ‖θ‖ of the BLF controller's adaptive weights, 0 for SMC.
    pub(crate) fn theta_norm(&self) -> f64 {
        match self {
            AnyController::Blf(_, s) => s.theta().norm(),
            AnyController::Smc(..) => 0.0,
        }
    }

    pub(crate) fn step(
        &mut self,
        input: &ControlInput<f64>,
        at_q: &JointTrig<f64>,
    ) -> Result<ControlOutput<f64>, Fault> {
        match self {
            AnyController::Blf(c, s) => c.step_at(s, input, at_q),
            AnyController::Smc(c, s) => c.step_at(s, input, at_q),
        }
    }
}
