//! Link-time proof that the controller step cannot panic: the panic handler calls a symbol
//! that is defined nowhere, so if any panic path in `BlfConfig::step`, `SmcConfig::step`,
//! the configuration constructors, the reference sampling, the guarded kinematics or the
//! Cartesian dynamics, the exact gravity, the adhesion monitor or the static margin map survives optimisation, this binary fails to link
//! (`undefined symbol: skinbot_core_can_panic`). Inputs come from volatile reads, so
//! the optimiser cannot specialise the code to known values. It is built, never run.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use nalgebra::Vector3;
use skinbot_core::{
    adhesion, BlfConfig, BlfGains, ControlInput, FuzzyBasis, Gravity, MarginMap, Model, Period,
    RefSample, Sinusoid, SmcConfig, SuctionCups, Time, Trajectory,
};

static mut INPUT: [f32; 16] = [0.0; 16];
static mut OUTPUT: [f32; 8] = [0.0; 8];

fn read(i: usize) -> f32 {
    // SAFETY: a volatile read of a static the program never writes concurrently.
    unsafe { core::ptr::read_volatile(core::ptr::addr_of!(INPUT).cast::<f32>().add(i % 16)) }
}

fn write(i: usize, v: f32) {
    // SAFETY: a volatile write of a static the program never reads concurrently.
    unsafe {
        core::ptr::write_volatile(core::ptr::addr_of_mut!(OUTPUT).cast::<f32>().add(i % 8), v)
    }
}

fn v3(o: usize) -> Vector3<f32> {
    Vector3::new(read(o), read(o + 1), read(o + 2))
}

#[entry]
fn main() -> ! {
    let model = Model::<f32>::paper();
    let smc = SmcConfig::paper(model);
    let sinusoid = Sinusoid::<f32>::paper();
    loop {
        let input = ControlInput {
            q: v3(0),
            qd: v3(3),
            reference: RefSample {
                pos: v3(6),
                vel: v3(9),
                acc: v3(12),
            },
        };
        // the constructors too, on gains and a period the optimiser cannot know
        let mut gains = BlfGains::paper();
        gains.b = v3(13);
        gains.gamma = read(12);
        let period = Period::from_secs_f64(f64::from(read(15))).unwrap_or(Period::PAPER);
        if let Ok(blf) = BlfConfig::try_new(model, gains, FuzzyBasis::paper(), period) {
            let mut st = blf.init_state();
            match blf.step(&mut st, &input) {
                Ok(o) => write(0, o.tau.x + o.tau.y + o.tau.z),
                Err(f) => write(1, f.kind().len() as f32 + st.last_tau().x),
            }
        }
        if let Ok(smc) = &smc {
            let mut st = smc.init_state();
            if let Ok(o) = smc.step(&mut st, &input) {
                write(2, o.tau.x);
            }
        }
        let tick = u64::from(read(14).to_bits()) << 20;
        write(5, sinusoid.sample(Time::at_tick(tick, Period::PAPER)).pos.y);
        if let Ok(cd) = model.cartesian(&input.q, &input.qd) {
            write(3, cd.mass.m11 + cd.coriolis.m22 + cd.gravity.z);
        }
        if let Ok(q) = model.inverse(&input.reference.pos) {
            write(4, q.x);
        }
        // the adhesion monitor, on measured q̈ (here: volatile), with cups and a holder mass
        // the optimiser cannot know, and the exact gravity's G
        let cups = SuctionCups::try_new(4, read(1), read(2), read(3), read(4), read(5))
            .unwrap_or(SuctionCups::paper());
        if let Ok(a) = adhesion(&model, &cups, &input.q, &input.qd, &v3(10), &v3(7)) {
            let lost = a.check().is_err();
            write(6, a.margin + a.normal_force + f32::from(u8::from(lost)));
        }
        let exact = model.params().with_gravity(Gravity::Exact);
        if let Ok(m) = exact.and_then(|p| Model::try_new(p, *model.guards())) {
            write(7, m.gravity(&input.q).y);
        }
        // the static margin map (MODEL.md section 12) at an angle and a reach the optimiser
        // cannot know, on any φ of the ring
        if let Ok(map) = MarginMap::try_new(model, cups, model, cups, read(8)) {
            match map.at(read(9)) {
                Ok(m) => write(1, m.margin + m.heading as f32),
                Err(f) => write(1, f.kind().len() as f32),
            }
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    extern "C" {
        /// Defined nowhere: referencing it makes any reachable panic a link error.
        fn skinbot_core_can_panic() -> !;
    }
    // SAFETY: never called in a correct build; the link fails if it is reachable at all.
    unsafe { skinbot_core_can_panic() }
}
