//! Property tests over random states: the model identities (f32 and f64), and the promise
//! that no input, however wild, makes the model or a controller panic or return a
//! non-finite number instead of a fault.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use std::vec;

use crate::blf::BlfConfig;
use crate::property;
use crate::testutil::*;
use crate::{c, ControlInput, Fault, Model, Real};

fn guarded_q() -> impl Strategy<Value = [f64; 3]> {
    (-3.1f64..3.1, 0.05f64..3.0, -1.0f64..1.0).prop_map(|(a, b, c)| [a, b, c])
}

fn vel() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-3.0f64..3.0)
}

fn v3<T: Real>(a: [f64; 3]) -> Vector3<T> {
    Vector3::new(c(a[0]), c(a[1]), c(a[2]))
}

/// The model's identities (J J⁻¹ = I, IK(FK(q)) = q, M and Mx symmetric positive definite,
/// Ṁ − 2C skew) at one random state, for one scalar type.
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn no_input_panics(q in wild3(), qd in wild3(), xd in wild3(), vd in wild3(), ad in wild3(), h in wild(), steps in 1usize..4) {
        let mut v = [0.0; 16];
        for (slot, x) in v.iter_mut().zip(q.iter().chain(&qd).chain(&xd).chain(&vd).chain(&ad).chain([h].iter())) {
            *slot = *x;
        }
        prop_assert_eq!(property::check_both(&v, steps), Ok(()));
    }

    /// Near the reference, where the controller actually produces torques (the wild
    /// strategy above mostly exercises the fault paths).
    #[test]
    fn near_reference_gives_finite_torque(
        t_ns in 0u64..20_000_000_000, off in prop::array::uniform3(-4.9e-3f64..4.9e-3), dv in vel(), h_us in 10u64..100_000
    ) {
        use crate::reference::{Sinusoid, Trajectory};
        use crate::{BlfGains, FuzzyBasis, Period, Time};
        let m = Model::<f64>::paper();
        let r = Sinusoid::<f64>::paper().sample(Time::from_nanos(t_ns));
        let q = m.inverse(&(r.pos + Vector3::from(off))).unwrap();
        let qd = m.jacobian_inv(&q).unwrap() * (r.vel + Vector3::from(dv));
        let period = Period::from_nanos(h_us * 1000).unwrap();
        let blf = BlfConfig::try_new(m, BlfGains::paper(), FuzzyBasis::paper(), period).unwrap();
        let mut st = blf.init_state();
        let out = blf.step(&mut st, &ControlInput { q, qd, reference: r });
        match out {
            Ok(o) => prop_assert!(o.tau.iter().all(|v| v.is_finite())),
            Err(f) => prop_assert!(matches!(f, Fault::BarrierReached { .. }), "{f:?}"),
        }
    }
}

/// Replays the fuzzer's seeds (`fuzz/seeds/`) and every recorded crash input
/// (`fuzz/regressions/`) through the same property: fault or finite, never a panic. The
/// byte layout is the fuzz target's ([`property::decode`]).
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
            let (v, steps) = property::decode(&data);
            assert_eq!(
                property::check_both(&v, steps),
                Ok(()),
                "{}",
                path.display()
            );
            n += 1;
        }
    }
    assert!(n >= 3, "expected the fuzz seeds in {}", root.display());
}
