//! The run crate's own checks against references it did not make.

use std::path::Path;

use skinbot_scenario::Scenario;
use skinbot_sim::{ControllerKind, Simulation};

use crate::drive::run;

fn paper() -> Scenario {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    Scenario::load(&root.join("scenarios/paper.toml")).expect("the paper scenario")
}

/// The simulator's own paper run, for examples and tests without a file, is the one
/// `scenarios/paper.toml` describes, to the bit, with either controller.
#[test]
fn the_simulators_paper_run_is_the_paper_scenarios() {
    let s = paper();
    for kind in ControllerKind::ALL {
        let from_file = run(s.to_simulation(kind), |_| true);
        let built = run(Simulation::paper(kind), |_| true);
        assert!(from_file.completed, "{kind:?}");
        assert_eq!(from_file, built, "{kind:?}");
    }
}
