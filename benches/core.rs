//! Criterion benchmarks: controller steps (f32, f64), model evaluation, one RK4 plant step,
//! the whole paper scenario without a log and with the full MCAP log at 1 kHz, and the
//! compression of that log's chunks at the zstd levels that bound its size and cost.
//!
//! Run with `cargo bench --bench core`; targets and measured figures are in the README's
//! performance section.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;
use skinbot_core::{BlfConfig, ControlInput, Model, Real, Sinusoid, SmcConfig, Time, Trajectory};
use skinbot_log::{Encoding, LogSpec, Logger};
use skinbot_run::record;
use skinbot_scenario::Scenario;
use skinbot_sim::{ControllerKind, Rk4};

fn input<T: Real>(model: &Model<T>) -> ControlInput<T> {
    let reference = Sinusoid::<T>::paper().sample(Time::from_nanos(1_300_000_000));
    let off = Vector3::new(
        nalgebra::convert(1e-3),
        nalgebra::convert(-5e-4),
        nalgebra::convert(8e-4),
    );
    let q = model
        .inverse(&(reference.pos + off))
        .expect("inside the guards");
    let qd = model.jacobian_inv(&q).expect("inside the guards") * reference.vel;
    ControlInput { q, qd, reference }
}

fn controller_steps(c: &mut Criterion) {
    fn bench<T: Real>(c: &mut Criterion, name: &str) {
        let m = Model::<T>::paper();
        let inp = input(&m);
        let blf = BlfConfig::paper(m).expect("paper gains are valid");
        let mut st = blf.init_state();
        c.bench_function(&format!("blf_step_{name}"), |b| {
            b.iter(|| blf.step(&mut st, black_box(&inp)))
        });
        let smc = SmcConfig::paper(m).expect("paper gains are valid");
        let mut ss = smc.init_state();
        c.bench_function(&format!("smc_step_{name}"), |b| {
            b.iter(|| smc.step(&mut ss, black_box(&inp)))
        });
    }
    bench::<f64>(c, "f64");
    bench::<f32>(c, "f32");
}

fn model_eval(c: &mut Criterion) {
    let m = Model::<f64>::paper();
    let inp = input(&m);
    let (q, qd) = (inp.q, inp.qd);
    c.bench_function("model_mass_coriolis_gravity", |b| {
        b.iter(|| {
            (
                m.mass(black_box(&q)),
                m.coriolis(black_box(&q), &qd),
                m.gravity(black_box(&q)),
            )
        })
    });
    c.bench_function("model_jacobian_inv_dot", |b| {
        b.iter(|| {
            (
                m.jacobian(black_box(&q)),
                m.jacobian_inv(black_box(&q)),
                m.jacobian_dot(black_box(&q), &qd),
            )
        })
    });
    c.bench_function("model_cartesian_mx_cx_gx", |b| {
        b.iter(|| m.cartesian(black_box(&q), black_box(&qd)))
    });
}

fn paper() -> Scenario {
    // the package is benches/; the scenarios are the repository's
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    Scenario::load(&path).expect("the paper scenario is valid")
}

fn plant_step(c: &mut Criterion) {
    let s = paper();
    let rk = Rk4::new(1e-3).expect("valid step");
    let y = skinbot_sim::plant::join(&s.initial().q(), &s.initial().qd());
    let tau = Vector3::new(1.0, 2.0, 3.0);
    c.bench_function("rk4_plant_step", |b| {
        b.iter(|| rk.step(s.plant(), 0.5, black_box(&y), &tau))
    });
    // one RK4 stage: the equations of motion once (at a new time each call, so that the
    // disturbance is not served from the plant's per-time cache)
    use skinbot_sim::Dynamics;
    let mut t = 0.0;
    c.bench_function("plant_stage", |b| {
        b.iter(|| {
            t += 1e-3;
            s.plant().eom(black_box(t), black_box(&y), &tau)
        })
    });
}

/// One control period of the closed loop (controller, metric, RK4 step), steady state.
fn control_period(c: &mut Criterion) {
    let s = paper();
    let mut g = c.benchmark_group("control_period");
    for kind in [ControllerKind::BlfFuzzy, ControllerKind::Smc] {
        // per period: the paper run's time / its 20 000 steps
        g.bench_function(kind.name(), |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    let sim = s.to_simulation(kind);
                    let steps = sim.steps();
                    let t0 = std::time::Instant::now();
                    black_box(skinbot_run::drive::run(sim, |_| true));
                    total += t0.elapsed() / u32::try_from(steps).expect("steps fit u32");
                }
                total
            })
        });
    }
    g.finish();
}

fn whole_run(c: &mut Criterion) {
    let s = paper();
    let mut g = c.benchmark_group("paper_scenario_20s_1kHz");
    g.sample_size(20);
    g.bench_function("no_log", |b| {
        b.iter(|| skinbot_run::drive::run(s.to_simulation(ControllerKind::BlfFuzzy), |_| true))
    });
    let dir = std::env::temp_dir().join(format!("skinbot-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let target = dir.join("paper.mcap");
    let spec = |encoding| LogSpec {
        path: Some(&target),
        every: 1,
        encoding,
    };
    for (name, encoding) in [
        ("mcap_log_1kHz", Encoding::Protobuf),
        ("mcap_log_1kHz_json", Encoding::Json),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                record::run(
                    &s,
                    ControllerKind::BlfFuzzy,
                    Some(spec(encoding)),
                    None,
                    |_| true,
                )
                .expect("run")
            })
        });
    }
    g.finish();
    // the logging cost per sample on the simulation's thread (serialising and batching; zstd
    // runs on the writer thread)
    let m = Model::<f64>::paper();
    let inp = input(&m);
    let blf = BlfConfig::paper(m).expect("paper gains are valid");
    let out = blf
        .step(&mut blf.init_state(), &inp)
        .expect("a step near the reference");
    for (name, encoding) in [
        ("log_one_sample", Encoding::Protobuf),
        ("log_one_sample_json", Encoding::Json),
    ] {
        let about = skinbot_run::header::about(&s);
        let plane = skinbot_run::header::plane(&s);
        let mut lg =
            Logger::create(spec(encoding), &about, plane, "blf-fuzzy", None).expect("logger");
        let zero = Vector3::zeros();
        let held = skinbot_core::adhesion(
            &m,
            &skinbot_core::SuctionCups::paper(),
            &inp.q,
            &inp.qd,
            &zero,
            &zero,
        )
        .expect("a state inside the guards");
        let mut tick = 0u64;
        c.bench_function(name, |b| {
            b.iter(|| {
                tick += 1;
                let sample = skinbot_sim::Sample {
                    tick,
                    time_ns: tick * 1_000_000,
                    t: tick as f64 * 1e-3,
                    q: inp.q,
                    qd: inp.qd,
                    reference: inp.reference,
                    out: &out,
                    f_true: out.fx,
                    slope: 0.5,
                    bounds: Vector3::repeat(0.005),
                    kind: ControllerKind::BlfFuzzy,
                    theta_norm: 0.5,
                    adhesion: held,
                };
                lg.sample(black_box(&sample));
            })
        });
        drop(lg);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// What the full-rate log's size and cost are made of: the paper log's own chunk payloads (the
/// MCAP records, as the writer hands them to zstd) compressed afresh at each zstd level, one
/// 512 KiB chunk at a time as the writer does. Prints, for each level, the compressed bytes and
/// the file size they would make (the rest of the file, the message indexes and the summary,
/// unchanged), then times the levels a writer could afford against the unlogged run
/// (`paper_scenario_20s_1kHz/no_log`). Level 19 is timed once, outside criterion (seconds).
fn log_compression(c: &mut Criterion) {
    let s = paper();
    let dir = std::env::temp_dir().join(format!("skinbot-bench-z-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let target = dir.join("paper.mcap");
    let spec = LogSpec {
        path: Some(&target),
        every: 1,
        encoding: Encoding::Protobuf,
    };
    record::run(&s, ControllerKind::BlfFuzzy, Some(spec), None, |_| true).expect("run");
    let file = std::fs::read(&target).expect("the log");
    let _ = std::fs::remove_dir_all(&dir);
    let mut chunks = Vec::new();
    let mut stored = 0;
    for record in mcap::read::LinearReader::new(&file).expect("an MCAP file") {
        if let mcap::records::Record::Chunk { header, data } = record.expect("a record") {
            assert_eq!(header.compression, "zstd");
            stored += data.len();
            let raw = zstd::bulk::decompress(&data, header.uncompressed_size as usize)
                .expect("a zstd chunk");
            chunks.push(raw);
        }
    }
    let raw: usize = chunks.iter().map(Vec::len).sum();
    let compress = |z: &mut zstd::bulk::Compressor<'_>| -> usize {
        chunks
            .iter()
            .map(|chunk| z.compress(chunk).expect("compress").len())
            .sum()
    };
    let mb = |b: usize| b as f64 / 1e6;
    eprintln!(
        "paper log: {:.3} MB, of which chunks {:.3} MB (records {:.3} MB raw, {} chunks); \
         the rest (message indexes, summary) {:.3} MB",
        mb(file.len()),
        mb(stored),
        mb(raw),
        chunks.len(),
        mb(file.len() - stored)
    );
    for level in [-5, -2, -1, 1, 2, 3, 5, 9, 19] {
        let mut z = zstd::bulk::Compressor::new(level).expect("a zstd level");
        let t0 = std::time::Instant::now();
        let bytes = compress(&mut z);
        let once = t0.elapsed();
        eprintln!(
            "zstd level {level:>3}: chunks {:.3} MB, file {:.3} MB (one pass {:.1} ms)",
            mb(bytes),
            mb(file.len() - stored + bytes),
            once.as_secs_f64() * 1e3
        );
    }
    let mut g = c.benchmark_group("log_compression");
    g.sample_size(20);
    for level in [-2, -1, 1, 3] {
        let mut z = zstd::bulk::Compressor::new(level).expect("a zstd level");
        g.bench_function(format!("zstd_level_{level}"), |b| {
            b.iter(|| black_box(compress(&mut z)))
        });
    }
    g.finish();
}

/// One case of the shipped Monte Carlo sweep (sweeps/mass-friction-mc.toml: the paper's 20 s
/// run with a drawn mass, friction and disturbance), both controllers: the case's draws, its
/// scenario read with the overrides, and the two runs. 500 cases on 2 cores take 250 × this.
fn sweep_case(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let sweep = skinbot_scenario::sweep::Sweep::load(&root.join("sweeps/mass-friction-mc.toml"))
        .expect("the shipped sweep");
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    let mut i = 0u64;
    g.bench_function("mass_friction_mc_case", |b| {
        b.iter(|| {
            i = (i + 1) % sweep.cases();
            let case = sweep.case(i);
            let s = sweep.scenario(&case).expect("a valid case");
            for kind in &sweep.controllers {
                black_box(skinbot_run::drive::run(s.to_simulation(*kind), |_| true));
            }
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    controller_steps,
    model_eval,
    plant_step,
    control_period,
    whole_run,
    log_compression,
    sweep_case
);
criterion_main!(benches);
