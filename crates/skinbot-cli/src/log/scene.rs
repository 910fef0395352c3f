//! The 3D scene of the log: the surface and the desired path, sent once at t = 0.

use nalgebra::Vector3;
use skinbot_sim::Scenario;

use super::messages::*;
use super::writer::Logger;

impl Logger {
    /// The surface and the desired path: sent once, kept until replaced.
    pub(super) fn static_scene(&mut self, scenario: &Scenario) -> anyhow::Result<()> {
        use skinbot_core::{Time, Trajectory};
        let sim = &scenario.simulation();
        let n = 600u64;
        let end_ns = sim.steps() * sim.period_ns();
        let pts: Vec<Xyz> = (0..=n)
            .map(|i| {
                let t = Time::from_nanos(end_ns / n * i + end_ns % n * i / n);
                scenario.reference().sample(t).pos.into()
            })
            .collect();
        let (lo, hi) = pts.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| {
                (
                    lo.inf(&Vector3::new(p.x, p.y, p.z).cast::<f64>()),
                    hi.sup(&Vector3::new(p.x, p.y, p.z).cast::<f64>()),
                )
            },
        );
        let mut surface = Entity::new(0, "surface", "surface");
        // the plane z = 0 of the surface frame, under the whole workspace and the base
        let lo = lo.inf(&Vector3::zeros());
        let hi = hi.sup(&Vector3::zeros());
        let centre = (lo + hi) / 2.0;
        surface.cubes.push(Cube {
            pose: Pose {
                position: xyz(centre.x, centre.y, -0.005),
                orientation: IDENTITY,
            },
            size: xyz(hi.x - lo.x + 0.5, hi.y - lo.y + 0.5, 0.01),
            color: Color {
                r: 0.6,
                g: 0.65,
                b: 0.7,
                a: 0.5,
            },
        });
        surface.metadata.push(KeyValue {
            key: "what",
            value: "the equivalent inclined plane (aircraft skin), tilted by alpha about the world y axis".to_string(),
        });
        let mut desired = Entity::new(0, "surface", "desired_path");
        desired.lines.push(line(
            pts,
            2.0,
            Color {
                r: 0.2,
                g: 0.5,
                b: 1.0,
                a: 1.0,
            },
        ));
        let upd = SceneUpdate {
            deletions: [],
            entities: vec![surface, desired],
        };
        let ch = self.ch.scene;
        self.write(ch, 0, &upd)
    }
}
