//! The shipped barrel inspection (`scenarios/barrel-inspection.toml`, 1,496 phases, 7,480 s
//! of robot time) walked whole with its default log (20 Hz) to a temporary file, as `skinbot
//! run` does. Its throughput is in robot seconds per wall second: the real-time factor
//! (the aim: at least 500). The log's size is printed once.
//!
//!   cargo bench -p skinbot-bench --bench inspection

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use skinbot_log::{Encoding, LogSpec};
use skinbot_run::record;
use skinbot_scenario::Scenario;

fn barrel(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let s = Scenario::load(&root.join("scenarios/barrel-inspection.toml")).expect("the barrel");
    let spec = s.mission().expect("an inspection");
    let m = &skinbot_run::plan::mission(spec).expect("the barrel is planned");
    let robot_s = m.phase_ns() * m.phases.len() as u64 / 1_000_000_000;
    let dir = std::env::temp_dir().join(format!("skinbot-bench-barrel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let target = dir.join("barrel.mcap");
    let spec = LogSpec {
        path: Some(&target),
        every: skinbot_run::default_every(&s),
        encoding: Encoding::Protobuf,
    };
    let mut g = c.benchmark_group("barrel_inspection");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(150));
    g.warm_up_time(Duration::from_secs(1));
    // elements per second = robot seconds per wall second
    g.throughput(Throughput::Elements(robot_s));
    let mut printed = false;
    g.bench_function("default_log", |b| {
        b.iter(|| {
            let w = record::walk(&s, m, s.kind(), Some(spec), None, &mut |_| true).expect("logged");
            assert!(w.summary.completed, "the barrel is inspected whole");
            if !std::mem::replace(&mut printed, true) {
                let bytes = std::fs::metadata(&target).map_or(0, |f| f.len());
                eprintln!(
                    "barrel log: {:.1} MB for {robot_s} s of robot time",
                    bytes as f64 / 1e6
                );
            }
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, barrel);
criterion_main!(benches);
