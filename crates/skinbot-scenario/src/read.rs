//! How a scenario is read: from a file or text, with `--set` overrides, and a robot file.

use std::path::Path;

use skinbot_core::{RobotParams, SuctionCups};

use crate::error::{parse, parse_tree, read, At};
use crate::raw::{self, RawRobot};
use crate::{map, overrides, Override, Scenario, ScenarioError};

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (file, text) = read(path)?;
        Self::from_toml(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Self, ScenarioError> {
        let raw: raw::Raw = parse(text, file)?;
        map::scenario(raw, text, &At { file })
    }

    /// Reads and validates a scenario file with `overrides` applied (`--set`).
    pub fn load_with(path: &Path, overrides: &[Override]) -> Result<Self, ScenarioError> {
        let (file, text) = read(path)?;
        Self::from_toml_with(&text, &file, overrides)
    }

    /// Parses and validates scenario text with `overrides` applied in order: each value goes
    /// through the same types and rules as the file's, and errors name the file and the
    /// overrides (`paper.toml with --set robot.m1=-1: robot.m1 = -1: ...`). The scenario's
    /// source (what a log attaches) is then the effective TOML, headed by a comment saying
    /// so; without overrides it is the file as written.
    pub fn from_toml_with(
        text: &str,
        file: &str,
        overrides: &[Override],
    ) -> Result<Self, ScenarioError> {
        if overrides.is_empty() {
            return Self::from_toml(text, file);
        }
        let mut tree: toml::Table = parse(text, file)?;
        let shown: Vec<String> = overrides.iter().map(Override::shown).collect();
        let label = format!("{file} with --set {}", shown.join(" --set "));
        overrides::apply(&mut tree, overrides, file)?;
        let effective = toml::to_string(&tree).map_err(|e| ScenarioError::Parse {
            file: label.clone(),
            path: "(file)".into(),
            message: format!("cannot write the effective scenario: {e}"),
        })?;
        let source = format!("# {label}: the effective scenario\n{effective}");
        let raw: raw::Raw = parse_tree(tree, &label)?;
        map::scenario(raw, &source, &At { file: &label })
    }
}

/// Reads the robot of a TOML file: a robot file (only a `[robot]` table; a file without one
/// gives the paper's robot) or a whole scenario (a file with a `name`), validated as a
/// scenario. Unknown tables and fields are refused in both, as in scenarios.
pub fn load_robot(path: &Path) -> Result<(RobotParams<f64>, SuctionCups<f64>), ScenarioError> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct OnlyRobot {
        #[serde(default)]
        robot: RawRobot,
        #[serde(default)]
        adhesion: raw::RawAdhesion,
    }
    let (file, text) = read(path)?;
    let is_scenario = toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("name"));
    if is_scenario {
        let s = Scenario::from_toml(&text, &file)?;
        return Ok((*s.plant.model().params(), s.cups));
    }
    let raw: OnlyRobot = parse(&text, &file)?;
    let at = At { file: &file };
    let cups = map::cups(&raw.adhesion, &at)?;
    Ok((raw.robot.to_params(&file, "robot")?, cups))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use skinbot_core::{Time, Trajectory};
    use skinbot_sim::plant::Disturbance;

    #[test]
    fn defaults_are_the_paper() {
        let s = Scenario::from_toml("name = \"p\"\n", "p.toml").unwrap();
        // the numbers of Section 5, written out here independently of the code's paper()
        let got = *s.plant().model();
        let p = got.params();
        assert_eq!(
            (p.m1(), p.r1(), p.length(), p.k(), p.g()),
            (6.0, 0.05, 0.2, 1.0, 9.81)
        );
        assert!((p.alpha() - std::f64::consts::FRAC_PI_6).abs() < 1e-15);
        assert!((got.guards().pitch_max() - std::f64::consts::FRAC_PI_3).abs() < 1e-15);
        assert_eq!(s.simulation().steps(), 20_000);
        assert_eq!(s.simulation().period_ns(), 1_000_000);
        let g = s.blf().gains();
        assert_eq!(
            (g.k1.x, g.k2.y, g.b.z, g.l, g.gamma, g.a),
            (10.0, 100.0, 0.005, 4.0, 3.0, 1.5)
        );
        assert_eq!(s.blf().fuzzy().centres()[0], -1.5);
        assert_eq!(s.blf().fuzzy().width(), 0.6);
        assert_eq!(
            (s.smc().gains().gamma.x, s.smc().gains().delta.y),
            (150.0, 0.002)
        );
        assert_eq!(s.plant().disturbance(), &Disturbance::paper());
        assert_eq!(s.plant().friction().coulomb(), Vector3::repeat(0.3));
        let x0 = got.forward(&s.initial().q());
        let r0 = s.reference().sample(Time::ZERO);
        assert_eq!(r0.pos, Vector3::new(1.0, 1.5, 1.0));
        assert!((x0 - r0.pos - Vector3::new(1e-3, -1e-3, 1e-3)).norm() < 1e-12);
        assert!((got.jacobian(&s.initial().q()) * s.initial().qd() - r0.vel).norm() < 1e-12);
    }

    #[test]
    fn errors_name_file_field_value() {
        let e = Scenario::from_toml("name = \"p\"\n[robot]\nm1 = -2.0\n", "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.toml") && e.contains("robot"), "{e}");
        let e = Scenario::from_toml("name = \"p\"\n[controller.blf]\nk1=[10,10,10]\nk2=[100,100,100]\nb=[0.005,-1,0.005]\nl=4\ngamma=3\na=1.5\ncentres=[-1.5,-1,-0.5,0,0.5,1,1.5]\nwidth=0.6\n", "b.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "b.toml: controller.blf.b[1] = -1: must be finite and > 0"
        );
        let e = Scenario::from_toml("name = \"p\"\n[simulation]\nbogus = 1\n", "u.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("u.toml: simulation"), "{e}");
        assert!(e.contains("bogus"), "{e}");
        assert!(!e.contains('\n'));
        // a field missing from the document itself: from the text and from the tree that
        // `--set` overrides go into, both name it "(top level)"
        let e = Scenario::from_toml("", "e.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("e.toml: (top level): missing field `name`"),
            "{e}"
        );
        let set = super::Override::parse("robot.m1=6").unwrap();
        let e = Scenario::from_toml_with("", "e.toml", &[set])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("e.toml with --set robot.m1=6: (top level): missing field `name`"),
            "{e}"
        );
    }

    /// The message a scenario of `[mission]` `body` (after a two-point path) is refused with.
    fn mission_refused(body: &str) -> String {
        let text = format!("name = \"m\"\n[mission]\npath = [[0.0, 45.0], [1.0, 45.0]]\n{body}");
        Scenario::from_toml(&text, "m.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_walk_is_refused_by_the_rule_book_under_its_toml_path() {
        assert_eq!(
            mission_refused("stroke = [-0.1, 0.3]\n"),
            "m.toml: mission.stroke[0] = -0.1: must be finite and > 0"
        );
        assert_eq!(
            mission_refused("stroke = [0.2, 0.21]\n"),
            "m.toml: mission.stroke[1] = 0.21: must be finite and > 0.22 \
             (stroke[0] + 2 cm: a step keeps 1 cm inside each end)"
        );
        assert_eq!(
            mission_refused("clearance = 0.0\n"),
            "m.toml: mission.clearance = 0: must be finite, in (0, 1000)"
        );
        assert_eq!(
            mission_refused("tolerance = inf\n"),
            "m.toml: mission.tolerance = inf: must be finite, in (0, 1000)"
        );
        assert_eq!(
            mission_refused("settle_s = 1000.0\n"),
            "m.toml: mission.settle_s = 1000: must be finite, in [0, 1000)"
        );
        assert_eq!(
            mission_refused("step_durations = [1.0, 0.0, 1.0]\n"),
            "m.toml: mission.step_durations[1] = 0: must be a whole number of nanoseconds, \
             from 1e-9 to 1000000 s"
        );
        // the phase's timing is the durations and settle_s together, at the rate
        assert!(mission_refused("settle_s = 0.0005\n").starts_with(
            "m.toml: mission.step_durations: [1.0, 2.0, 1.0] and settle_s = 0.0005: a phase \
             (4.0005 s) must be a whole number of control periods (1000 Hz): "
        ));
    }

    #[test]
    fn a_drawn_path_has_two_points_and_an_inspection_none() {
        let one = "name = \"m\"\n[mission]\npath = [[0.0, 45.0]]\n";
        assert_eq!(
            Scenario::from_toml(one, "m.toml").unwrap_err().to_string(),
            "m.toml: mission.path = 1 values: must be at least 2 values"
        );
        let both = "name = \"m\"\n[inspection]\ns = [0.0, 1.0]\n[mission]\npath = [[0.0, 0.0], [1.0, 0.0]]\n";
        assert!(Scenario::from_toml(both, "m.toml")
            .unwrap_err()
            .to_string()
            .starts_with(
                "m.toml: mission.path: 2 point(s): an [inspection] plans the path itself"
            ));
        let walk = "name = \"m\"\n[mission]\npath = [[0.0, 45.0], [1.0, 45.0]]\n";
        let m = Scenario::from_toml(walk, "m.toml").unwrap();
        let m = m.mission().unwrap();
        assert_eq!(m.path.len(), 2);
        assert!((m.path[1].phi - 45f64.to_radians()).abs() < 1e-15);
        // the step left out is the longest the stroke allows: 0.30 - 0.10 - 2 cm
        assert!((m.step - 0.18).abs() < 1e-12);
    }
}
