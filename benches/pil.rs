//! Processor in the loop under QEMU: the paper's first 2 s (2 000 exchanges) with the
//! controller on each board's PIL image, QEMU's start and the configuration included. Its
//! throughput is exchanges per wall second; the aim is the 20 s run in at most 60 s, so at
//! least 333 a second. Needs qemu-system-arm (scripts/test.sh installs it); builds the
//! images if needed.
//!
//!   cargo bench -p skinbot-bench --bench pil

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use skinbot_pil_host::inject::Faults;
use skinbot_pil_host::qemu::{Machine, Qemu};
use skinbot_pil_host::PilSpec;
use skinbot_scenario::{Override, Scenario};

fn pil(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let two_s = Override::parse("simulation.duration_s=2").expect("an override");
    let s = Scenario::load_with(&root.join("scenarios/paper.toml"), &[two_s]).expect("paper");
    let exchanges = s.simulation().steps();
    let images = skinbot_workspace::pil_images();
    let mut g = c.benchmark_group("pil_paper_2s");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(75));
    g.warm_up_time(Duration::from_secs(1));
    g.throughput(Throughput::Elements(exchanges));
    for machine in Machine::ALL {
        g.bench_function(machine.name(), |b| {
            b.iter(|| {
                let (q, mut link) =
                    Qemu::start(&images.join(machine.image()), machine).expect("QEMU starts");
                let spec = PilSpec {
                    faults: Faults {
                        drop: 0.0,
                        corrupt: 0.0,
                        delay: 0.0,
                        delay_periods: 1,
                        seed: 1,
                        burst: None,
                    },
                    timeout: Duration::from_secs(5),
                    log: None,
                    keep_going: &|| true,
                };
                let run = skinbot_pil_host::run(&s, &mut link, spec).expect("the run");
                assert_eq!(
                    run.report.mismatches, 0,
                    "the firmware is the host's f32 station"
                );
                assert!(run.summary.completed);
                drop(q);
                run.report.exchanges
            })
        });
    }
    g.finish();
}

criterion_group!(benches, pil);
criterion_main!(benches);
