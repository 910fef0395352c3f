//! Property tests over random states: the model identities (f32 and f64), and the promise
//! that no input, however wild, makes the model or a controller panic or return a
//! non-finite number instead of a fault.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::vec;

use crate::blf::BlfConfig;
use crate::reference::RefSample;
use crate::smc::{SmcConfig, SmcGains};
use crate::testutil::*;
use crate::{c, ControlInput, Controller, Fault, Model, Real};

fn guarded_q() -> impl Strategy<Value = [f64; 3]> {
    (-3.1f64..3.1, 0.05f64..3.0, -1.0f64..1.0).prop_map(|(a, b, c)| [a, b, c])
}

fn vel() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-3.0f64..3.0)
}

fn v3<T: Real>(a: [f64; 3]) -> Vector3<T> {
    Vector3::new(c(a[0]), c(a[1]), c(a[2]))
}

/// The identities of issue 2 at one random state, for one scalar type.
fn identities<T: Real>(q: [f64; 3], qd: [f64; 3], qdd: [f64; 3], tol: f64) {
    let (q, qd, qdd) = (v3::<T>(q), v3::<T>(qd), v3::<T>(qdd));
    for m in models::<T>() {
        let h = step_for::<T>();
        // J vs central differences of FK
        let j = m.jacobian(&q);
        for col in 0..3 {
            let mut e = Vector3::zeros();
            e[col] = h;
            let d = (m.forward(&(q + e)) - m.forward(&(q - e))) / (h + h);
            for row in 0..3 {
                assert_close(j[(row, col)], d[row], tol, "J");
            }
        }
        // J J⁻¹ = I and IK(FK(q)) = q
        let ji = m.jacobian_inv(&q).unwrap();
        let p = j * ji;
        for (a, b) in p.iter().zip(Matrix3::<T>::identity().iter()) {
            assert_close(*a, *b, tol, "J J⁻¹");
        }
        let back = m.inverse(&m.forward(&q)).unwrap();
        for i in 0..3 {
            assert_close(back[i], q[i], tol, "IK(FK)");
        }
        // Ṁ − 2C skew, M SPD
        let mdot = (m.mass(&(q + qd * h)) - m.mass(&(q - qd * h))) / (h + h);
        let n = mdot - m.coriolis(&q, &qd) * c::<T>(2.0);
        let scale = T::one() + mdot.norm() + m.coriolis(&q, &qd).norm();
        assert!(
            (n + n.transpose()).norm() <= scale * c::<T>(tol),
            "Ṁ − 2C skew"
        );
        assert!(m.mass(&q).cholesky().is_some(), "M SPD");
        // G = ∇Ep
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = h;
            let d = (m.potential_energy(&(q + e)) - m.potential_energy(&(q - e))) / (h + h);
            assert_close(m.gravity(&q)[i], d, tol, "G = ∇Ep");
        }
        // Cartesian form equals joint form
        let cd = m.cartesian(&q, &qd).unwrap();
        assert!(cd.mass.cholesky().is_some(), "Mx SPD");
        let xd = j * qd;
        let xdd = j * qdd + m.jacobian_dot(&q, &qd) * qd;
        let lhs = j.transpose() * (cd.mass * xdd + cd.coriolis * xd + cd.gravity);
        let rhs = m.mass(&q) * qdd + m.coriolis_qd(&q, &qd) + m.gravity(&q);
        let s = T::one() + rhs.norm();
        assert!(
            (lhs - rhs).norm() <= s * c::<T>(tol),
            "Jᵀ(Mx ẍ + Cx ẋ + Gx) = M q̈ + C q̇ + G"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn model_identities_f64(q in guarded_q(), qd in vel(), qdd in vel()) {
        identities::<f64>(q, qd, qdd, 1e-5);
    }

    #[test]
    fn model_identities_f32(q in guarded_q(), qd in vel(), qdd in vel()) {
        identities::<f32>(q, qd, qdd, 5e-2);
    }
}

/// Any f64, weighted towards the values that break things.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -10.0f64..10.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => prop::num::f64::ANY,
        1 => Just(f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e-300),
        1 => Just(1e30),
        1 => Just(core::f64::consts::FRAC_PI_3), // 60° exactly
        1 => Just(core::f64::consts::FRAC_PI_3 + 1e-7), // just past 60°
        1 => Just(1e-3),               // r_min exactly
        1 => Just(0.999e-3),           // just below r_min
    ]
}

fn wild3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(wild())
}

/// A result is acceptable when it is a fault, or when every number in it is finite.
fn check_controller<T: Real>(
    q: [f64; 3],
    qd: [f64; 3],
    xd: [f64; 3],
    vd: [f64; 3],
    ad: [f64; 3],
    dt: f64,
) {
    let m = Model::<T>::paper();
    let input = ControlInput {
        q: v3(q),
        qd: v3(qd),
        reference: RefSample {
            pos: v3(xd),
            vel: v3(vd),
            acc: v3(ad),
        },
        dt: c(dt),
    };
    let blf = BlfConfig::paper(m).unwrap();
    let mut st = blf.init_state();
    for _ in 0..3 {
        let before = st;
        match blf.step(&mut st, &input) {
            Ok(o) => {
                assert!(o
                    .tau
                    .iter()
                    .chain(o.fx.iter())
                    .chain(o.phi.iter())
                    .all(|v| v.is_finite()));
                assert!(st.theta.iter().all(|v| v.is_finite()));
            }
            Err(_) => assert_eq!(st, before),
        }
    }
    let smc = SmcConfig::try_new(m, SmcGains::paper()).unwrap();
    let mut s = smc.init_state();
    if let Ok(o) = smc.step(&mut s, &input) {
        assert!(o.tau.iter().all(|v| v.is_finite()));
    }
    // model functions: the guarded ones fault or give finite numbers
    match m.cartesian(&input.q, &input.qd) {
        Ok(cd) => assert!(cd
            .mass
            .iter()
            .chain(cd.coriolis.iter())
            .chain(cd.gravity.iter())
            .chain(cd.jacobian_inv.iter())
            .all(|v| v.is_finite())),
        Err(f) => assert!(!f.kind().is_empty()),
    }
    if let Ok(ji) = m.jacobian_inv(&input.q) {
        assert!(
            ji.iter().all(|v| v.is_finite()),
            "J⁻¹ finite whenever granted"
        );
    }
    if let Ok(qq) = m.inverse(&input.reference.pos) {
        assert!(qq.iter().all(|v| v.is_finite()));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn no_input_panics_f64(q in wild3(), qd in wild3(), xd in wild3(), vd in wild3(), ad in wild3(), dt in wild()) {
        check_controller::<f64>(q, qd, xd, vd, ad, dt);
    }

    #[test]
    fn no_input_panics_f32(q in wild3(), qd in wild3(), xd in wild3(), vd in wild3(), ad in wild3(), dt in wild()) {
        check_controller::<f32>(q, qd, xd, vd, ad, dt);
    }

    /// Near the reference, where the controller actually produces torques (the wild
    /// strategy above mostly exercises the fault paths).
    #[test]
    fn near_reference_gives_finite_torque(
        t in 0.0f64..20.0, off in prop::array::uniform3(-4.9e-3f64..4.9e-3), dv in vel(), dt in 1e-5f64..0.1
    ) {
        use crate::reference::{Sinusoid, Trajectory};
        let m = Model::<f64>::paper();
        let r = Sinusoid::<f64>::paper().sample(t);
        let q = m.inverse(&(r.pos + Vector3::from(off))).unwrap();
        let qd = m.jacobian_inv(&q).unwrap() * (r.vel + Vector3::from(dv));
        let blf = BlfConfig::paper(m).unwrap();
        let mut st = blf.init_state();
        let out = blf.step(&mut st, &ControlInput { q, qd, reference: r, dt });
        match out {
            Ok(o) => prop_assert!(o.tau.iter().all(|v| v.is_finite())),
            Err(f) => prop_assert!(matches!(f, Fault::BarrierReached { .. }), "{f:?}"),
        }
    }
}

/// Replays the fuzzer's seeds (`fuzz/seeds/`) and every recorded crash input
/// (`fuzz/regressions/`) through the same property: fault or finite, never a panic. The
/// byte layout is the fuzz target's: 16 little-endian f64 (q, q̇, x_d, ẋ_d, ẍ_d, h), then
/// a step count.
#[test]
fn fuzz_inputs_replay() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut n = 0;
    for dir in ["seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            if path
                .file_name()
                .is_some_and(|f| f.to_string_lossy().starts_with('.'))
            {
                continue;
            }
            let data = std::fs::read(&path).unwrap();
            let f = |i: usize| {
                let mut b = [0u8; 8];
                for (j, x) in b.iter_mut().enumerate() {
                    *x = data.get(i * 8 + j).copied().unwrap_or(0);
                }
                f64::from_le_bytes(b)
            };
            let v3 = |i: usize| [f(i), f(i + 1), f(i + 2)];
            check_controller::<f64>(v3(0), v3(3), v3(6), v3(9), v3(12), f(15));
            check_controller::<f32>(v3(0), v3(3), v3(6), v3(9), v3(12), f(15));
            n += 1;
        }
    }
    assert!(n >= 3, "expected the fuzz seeds in {}", root.display());
}
