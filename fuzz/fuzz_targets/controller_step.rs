//! The controller step (BLF-fuzzy and SMC, f32 and f64) and the guarded model functions from
//! raw bytes: every result must be a fault or finite numbers, and a faulted step must leave
//! the state untouched. Any panic, NaN or infinity is a crash.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;
use skinbot_core::blf::BlfConfig;
use skinbot_core::reference::RefSample;
use skinbot_core::smc::{SmcConfig, SmcGains};
use skinbot_core::{ControlInput, Controller, Model, Real};

fn values(data: &[u8]) -> [f64; 17] {
    // 16 × 8 bytes as f64 (any bit pattern: NaN, ±∞, subnormals), plus a step count byte.
    let mut v = [0.0; 17];
    for (i, slot) in v.iter_mut().take(16).enumerate() {
        let mut b = [0u8; 8];
        for (j, x) in b.iter_mut().enumerate() {
            *x = data.get(i * 8 + j).copied().unwrap_or(0);
        }
        *slot = f64::from_le_bytes(b);
    }
    v[16] = f64::from(data.get(128).copied().unwrap_or(1) % 8 + 1);
    v
}

fn check<T: Real>(v: &[f64; 17]) {
    let c = |i: usize| -> T { nalgebra::convert(v[i]) };
    let v3 = |i: usize| Vector3::new(c(i), c(i + 1), c(i + 2));
    let input = ControlInput {
        q: v3(0),
        qd: v3(3),
        reference: RefSample { pos: v3(6), vel: v3(9), acc: v3(12) },
        dt: c(15),
    };
    let m = Model::<T>::paper();
    let finite = |x: &[T]| x.iter().all(|e| e.is_finite());
    let blf = BlfConfig::paper(m).expect("paper gains");
    let mut st = blf.init_state();
    for _ in 0..(v[16] as usize) {
        let before = st;
        match blf.step(&mut st, &input) {
            Ok(o) => {
                assert!(finite(o.tau.as_slice()) && finite(o.fx.as_slice()) && finite(o.phi.as_slice()));
                assert!(o.v1.is_finite() && o.theta_norm.is_finite());
                assert!(finite(st.theta.as_slice()));
            }
            Err(_) => assert_eq!(st, before, "a faulted step changed the state"),
        }
    }
    let smc = SmcConfig::try_new(m, SmcGains::paper()).expect("paper gains");
    let mut ss = smc.init_state();
    if let Ok(o) = smc.step(&mut ss, &input) {
        assert!(finite(o.tau.as_slice()));
    }
    if let Ok(cd) = m.cartesian(&input.q, &input.qd) {
        assert!(finite(cd.mass.as_slice()) && finite(cd.coriolis.as_slice()) && finite(cd.gravity.as_slice()));
    }
    if let Ok(ji) = m.jacobian_inv(&input.q) {
        assert!(finite(ji.as_slice()));
    }
    if let Ok(q) = m.inverse(&input.reference.pos) {
        assert!(finite(q.as_slice()));
    }
}

fuzz_target!(|data: &[u8]| {
    let v = values(data);
    check::<f64>(&v);
    check::<f32>(&v);
});
