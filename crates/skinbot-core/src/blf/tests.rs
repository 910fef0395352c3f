//! Tests of the BLF-fuzzy controller: hand-worked values, finite differences of α, the
//! barrier, the adaptive law and the limits of its gains.

use super::*;
use crate::reference::{RefSample, Sinusoid, Trajectory};
use crate::testutil::*;
use crate::time::Time;

fn input_at<T: Real>(model: &Model<T>, offset: Vector3<T>) -> ControlInput<T> {
    let reference = Sinusoid::<T>::paper().sample(Time::ZERO);
    let q = model.inverse(&(reference.pos + offset)).unwrap();
    let qd = model.jacobian_inv(&q).unwrap() * reference.vel;
    ControlInput { q, qd, reference }
}

/// The barrier term opposes the error and grows without bound towards ±b; at the bound
/// the step is a fault and the state is untouched.
fn barrier_term_sign_and_growth<T: Real>(tol: f64) {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let b = 0.005;
    let mut prev = T::zero();
    for frac in [0.1, 0.5, 0.9, 0.99, 0.999] {
        let e = frac * b;
        let mut st = ctl.init_state();
        let out = ctl
            .step(
                &mut st,
                &input_at(&model, Vector3::new(c(e), T::zero(), T::zero())),
            )
            .unwrap();
        // sign: opposes e1; magnitude: e/(b² − e²) (the formula of eq. 35)
        assert!(out.barrier.x < T::zero(), "barrier term must oppose e1 > 0");
        // against the formula at the measured error (FK rounding moves e1 a little in f32)
        let em = to_f64(out.e1.x);
        assert_close64(em, e, 1e-6, "e1 as requested");
        let expected = -em / (b * b - em * em);
        assert_close(out.barrier.x, c(expected), tol * 10.0, "barrier term value");
        assert!(
            out.barrier.x.abs() > prev,
            "barrier term grows towards the bound"
        );
        prev = out.barrier.x.abs();
        // V1 matches eq. (23) on the one non-zero axis
        let v1 = 0.5 * (b * b / (b * b - em * em)).ln();
        let got = barrier_lyapunov(&out.e1, &ctl.bounds()).unwrap();
        assert_close(got, c(v1), tol * 10.0, "V1");
        // negative side mirrors
        let out = ctl
            .step(
                &mut st,
                &input_at(&model, Vector3::new(c(-e), T::zero(), T::zero())),
            )
            .unwrap();
        assert!(out.barrier.x > T::zero());
    }
    assert!(
        prev > c(5e4),
        "the term must become very large near the bound: {prev:?}"
    );
    let mut st = ctl.init_state();
    st.theta[(1, 3)] = c(0.25);
    let before = st;
    for off in [
        Vector3::new(T::zero(), c(0.0052), T::zero()),
        Vector3::new(T::zero(), T::zero(), c(-0.006)),
    ] {
        let err = ctl.step(&mut st, &input_at(&model, off)).unwrap_err();
        assert!(matches!(err, Fault::BarrierReached { .. }), "{err:?}");
        assert_eq!(st, before, "a faulted step leaves the state untouched");
    }
}

/// With e2 held at 0, the leakage −2aθ drives θ to 0 like e^{−2at}.
fn leakage_drives_theta_to_zero<T: Real>(tol: f64) {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let mut st = ctl.init_state();
    st.theta = SMatrix::repeat(T::one());
    let n0 = st.theta.norm();
    // e1 = 0 and ẋ = ẋ_d give α = ẋ_d, so e2 = ẋ − α = 0.
    let inp = input_at(&model, Vector3::zeros());
    let steps = 2000; // 2 s at 1 kHz
    for _ in 0..steps {
        let out = ctl.step(&mut st, &inp).unwrap();
        assert!(out.e2.norm() < c(1e-3));
    }
    let expected = n0 * c::<T>((-6.0f64).exp()); // e^{−2a·t}, 2a = 3 /s, t = 2 s
    assert_close(
        st.theta.norm(),
        expected,
        tol * 10.0,
        "θ decays as e^{-2at}",
    );
    for _ in 0..20000 {
        ctl.step(&mut st, &inp).unwrap();
    }
    assert!(st.theta.norm() < n0 * c::<T>(1e-4), "θ → 0");
}

/// The adaptive law moves Φ in the direction that reduces e2ᵀ(f − Φ) growth: with
/// e2 > 0 on one axis, Φ on that axis grows (θ̇ = γ ξ e2).
fn adaptation_direction<T: Real>() {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let mut st = ctl.init_state();
    let mut inp = input_at(&model, Vector3::zeros());
    // add velocity along +x: e2.x > 0
    let j_inv = model.jacobian_inv(&inp.q).unwrap();
    inp.qd += j_inv * Vector3::new(c(0.01), T::zero(), T::zero());
    let first = ctl.step(&mut st, &inp).unwrap();
    assert!(first.e2.x > T::zero());
    let second = ctl.step(&mut st, &inp).unwrap();
    assert!(second.estimate.x > first.estimate.x);
    assert_eq!(first.estimate, Vector3::zeros(), "θ(0) = 0 gives Φ = 0");
}

/// Eq. (35) at a state worked by hand. q = [0, 1, 0] (paper robot: r = 1) puts A at
/// x = [1, 0, 0] with J = [[0,1,0],[1,0,0],[0,0,1]], so ẋ = [θ̇s, θ̇r, θ̇p] and τ = Jᵀ Fx
/// swaps the first two components. With q̇ = [0.02, 0.01, −0.03] rad/s, x_d =
/// [0.999, 0.002, −0.001] m, ẋ_d = [0.005, 0.025, −0.02] m/s, ẍ_d = [0.1, −0.2, 0.3] m/s²
/// and K1 = 10:
/// - e1 = [0.001, −0.002, 0.001], ẋ = [0.01, 0.02, −0.03];
/// - α = ẋ_d − K1 e1 = [−0.005, 0.045, −0.03];
/// - α̇ = ẍ_d − K1 (ẋ − ẋ_d) = [0.05, −0.15, 0.4];
/// - e2 = ẋ − α = [0.015, −0.025, 0];
/// - barrier −e1/(b² − e1²) with b² = 25e-6: [−0.001/24e-6, 0.002/21e-6, −0.001/24e-6]
///   = [−41.666667, 95.238095, −41.666667];
/// - damping −(K2 + l) e2 = −104 e2 = [−1.56, 2.6, 0];
/// - θ with constant rows [2, −3, 0.5] gives Φ = [2, −3, 0.5] (Σξ = 1);
/// - Fx = damping + barrier − Φ = [−45.226667, 100.838095, −42.166667];
/// - τ = [100.838095, −45.226667, −42.166667];
/// - V1 = ½ (−ln 0.96 − ln 0.84 − ln 0.96) = 0.127998689;
/// - eq. (37) over h = 1 ms: θ' = e^{−2ah} θ + γ(1 − e^{−2ah})/(2a) e2 ξᵀ with γ/(2a) = 1, so
///   each row of θ' sums (Σξ = 1) to 7 row e^{−0.003} + (1 − e^{−0.003}) e2_i =
///   [13.958107870, −20.937169293, 3.489515734].
fn law_at_a_hand_worked_state<T: Real>(tol: f64) {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let v = |a: f64, b: f64, c_: f64| Vector3::new(c::<T>(a), c(b), c(c_));
    let input = ControlInput {
        q: v(0.0, 1.0, 0.0),
        qd: v(0.02, 0.01, -0.03),
        reference: RefSample {
            pos: v(0.999, 0.002, -0.001),
            vel: v(0.005, 0.025, -0.02),
            acc: v(0.1, -0.2, 0.3),
        },
    };
    let mut st = ctl.init_state();
    for (i, row) in [2.0, -3.0, 0.5].iter().enumerate() {
        for j in 0..7 {
            st.theta[(i, j)] = c(*row);
        }
    }
    let out = ctl.step(&mut st, &input).unwrap();
    let expect = [
        ("e1", out.e1, [0.001, -0.002, 0.001]),
        ("x", out.x, [1.0, 0.0, 0.0]),
        ("ẋ", out.xdot, [0.01, 0.02, -0.03]),
        ("α", out.alpha, [-0.005, 0.045, -0.03]),
        ("α̇", out.alpha_dot, [0.05, -0.15, 0.4]),
        ("e2", out.e2, [0.015, -0.025, 0.0]),
        (
            "barrier",
            out.barrier,
            [-41.666_666_667, 95.238_095_238, -41.666_666_667],
        ),
        ("damping", out.damping, [-1.56, 2.6, 0.0]),
        ("Φ", out.estimate, [2.0, -3.0, 0.5]),
        (
            "Fx",
            out.fx,
            [-45.226_666_667, 100.838_095_238, -42.166_666_667],
        ),
        (
            "τ",
            out.tau,
            [100.838_095_238, -45.226_666_667, -42.166_666_667],
        ),
    ];
    for (what, got, want) in expect {
        for k in 0..3 {
            assert_close(got[k], c(want[k]), tol, what);
        }
    }
    let v1 = barrier_lyapunov(&out.e1, &ctl.bounds()).unwrap();
    assert_close(v1, c(0.127_998_689), tol, "V1");
    assert_eq!(st.last_tau(), out.tau, "the state keeps the torque");
    let sums = [13.958_107_870, -20.937_169_293, 3.489_515_734];
    for (i, want) in sums.iter().enumerate() {
        let got = st.theta().row(i).sum();
        assert_close(got, c(*want), tol, "row sums of θ after eq. (37)");
    }
    // the adaptive part alone, which a wrong γ or a wrong sign of e2 ξᵀ would change:
    // (sum − 7 row e^{−0.003}) / (1 − e^{−0.003}) = e2_i
    let d = (-0.003f64).exp();
    for (i, row) in [2.0, -3.0, 0.5].iter().enumerate() {
        let adaptive = (to_f64(st.theta().row(i).sum()) - 7.0 * row * d) / (1.0 - d);
        // f32 keeps the row sums (≈ 14) to ~1e-6, so the adaptive part (≈ 4.5e-5) to ~1e-3
        let abs_tol = if tol > 1e-6 { 3e-3 } else { 1e-7 };
        let want = [0.015, -0.025, 0.0][i];
        assert!(
            (adaptive - want).abs() < abs_tol,
            "γ(1 − e^{{−2ah}})/(2a) e2: {adaptive} vs {want}"
        );
    }
}

/// α̇ is the time derivative of α = ẋ_d − K1 (x − x_d) along a motion: central
/// differences of the α the controller reports at t ± h, for a joint motion
/// q(t) = q0 + q̇ t that leaves the reference (ẋ ≠ ẋ_d, so the K1 term counts).
fn alpha_dot_is_the_derivative_of_alpha<T: Real>(tol: f64) {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let traj = Sinusoid::<T>::paper();
    let t0 = Time::from_nanos(700_000_000);
    let h_ns: u64 = if core::mem::size_of::<T>() == 4 {
        3_000_000
    } else {
        1_000
    };
    let r0 = traj.sample(t0);
    let q0 = model
        .inverse(&(r0.pos + Vector3::new(c(1e-3), c(-1e-3), c(5e-4))))
        .unwrap();
    let dv = Vector3::new(c(0.05), c(-0.03), c(0.04));
    let qd = model.jacobian_inv(&q0).unwrap() * (r0.vel + dv);
    let at = |t: Time, dt: T| {
        let input = ControlInput {
            q: q0 + qd * dt,
            qd,
            reference: traj.sample(t),
        };
        ctl.step(&mut ctl.init_state(), &input).unwrap()
    };
    let h: T = c(h_ns as f64 * 1e-9);
    let plus = at(t0.plus_nanos(h_ns), h);
    let minus = at(t0.minus_nanos(h_ns), -h);
    let mid = at(t0, T::zero());
    for k in 0..3 {
        let fd = (plus.alpha[k] - minus.alpha[k]) / (h + h);
        assert_close(mid.alpha_dot[k], fd, tol, "α̇ vs central difference of α");
    }
    // the K1 term is not negligible here: flipping its sign would move α̇ by 2 K1 |ẋ − ẋ_d|
    assert!(to_f64((mid.xdot - r0.vel).norm()) > 0.05);
}

/// The proof's conditions are rules: k1 > 0, K2 > ½, b > 0, l > 0, γ > 0, a > 0.
#[test]
fn refuses_bad_gains() {
    use std::string::ToString;
    let m = Model::<f64>::paper();
    let f = FuzzyBasis::paper();
    let p = Period::PAPER;
    let refused = |g: BlfGains<f64>| BlfConfig::try_new(m, g, f, p).unwrap_err();
    let mut g = BlfGains::paper();
    g.b.y = 0.0;
    assert_eq!(refused(g).to_string(), "b[1] = 0: must be finite and > 0");
    let mut g = BlfGains::paper();
    g.k2.z = 0.5;
    assert_eq!((refused(g).param, refused(g).index), ("k2", Some(2)));
    for (name, set) in [
        (
            "gamma",
            (|g: &mut BlfGains<f64>, v| g.gamma = v) as fn(&mut BlfGains<f64>, f64),
        ),
        ("a", |g, v| g.a = v),
        ("l", |g, v| g.l = v),
    ] {
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut g = BlfGains::paper();
            set(&mut g, v);
            assert_eq!(refused(g).param, name, "{name} = {v}");
        }
    }
    let mut g = BlfGains::paper();
    g.k1.x = -1.0;
    assert_eq!(refused(g).param, "k1");
    assert!(BlfConfig::try_new(m, BlfGains::paper(), f, p).is_ok());
}

/// Leakage and gain at the edges of their ranges: a tiny a still adapts (γ h e2 per step,
/// not 0 from an underflow), an a or a γ whose constants overflow is refused.
#[test]
fn adaptive_constants_at_the_edges() {
    let m = Model::<f64>::paper();
    let f = FuzzyBasis::paper();
    let mut g = BlfGains::paper();
    g.a = 1e-321;
    let ctl = BlfConfig::try_new(m, g, f, Period::PAPER).unwrap();
    let mut st = ctl.init_state();
    let mut inp = input_at(&m, Vector3::zeros());
    inp.qd += m.jacobian_inv(&inp.q).unwrap() * Vector3::new(0.01, 0.0, 0.0);
    let out = ctl.step(&mut st, &inp).unwrap();
    assert_close64(
        st.theta().row(0).sum(),
        3.0 * 1e-3 * out.e2.x,
        1e-9,
        "γ h e2 for a → 0",
    );
    // 2a overflows; γ/(2a) overflows over a 1000 s period
    let long = Period::from_nanos(1_000_000_000_000).unwrap();
    for (a, gamma, h) in [(1e308, 3.0, Period::PAPER), (1e-3, 1e306, long)] {
        let mut g = BlfGains::paper();
        g.a = a;
        g.gamma = gamma;
        let e = BlfConfig::try_new(m, g, f, h).unwrap_err();
        assert!(e.param == "a" || e.param == "gamma", "{e}");
    }
}

/// The decay of θ over one step is e^{−2ah} for the configured period h (e2 = 0 here,
/// so the step is pure decay).
#[test]
fn adaptive_law_uses_the_configured_period() {
    let m = Model::<f64>::paper();
    for h_ns in [1_000_000u64, 250_000, 20_000_000] {
        let period = Period::from_nanos(h_ns).unwrap();
        let ctl = BlfConfig::try_new(m, BlfGains::paper(), FuzzyBasis::paper(), period).unwrap();
        let h = h_ns as f64 * 1e-9;
        let mut st = ctl.init_state();
        st.theta = SMatrix::repeat(1.0);
        let inp = input_at(&m, Vector3::zeros()); // e2 = 0: pure decay
        ctl.step(&mut st, &inp).unwrap();
        assert_close64(
            st.theta[(0, 0)],
            (-3.0 * h).exp(),
            1e-12,
            "e^{-2ah}, 2a = 3",
        );
    }
}

#[test]
fn bad_inputs_are_faults() {
    let m = Model::<f64>::paper();
    let ctl = BlfConfig::paper(m).unwrap();
    let good = input_at(&m, Vector3::zeros());
    let mut st = ctl.init_state();
    let mut i = good;
    i.qd.y = f64::NAN;
    assert_eq!(ctl.step(&mut st, &i), Err(Fault::NonFinite { input: "qd" }));
    let mut i = good;
    i.reference = RefSample {
        acc: Vector3::repeat(f64::INFINITY),
        ..i.reference
    };
    assert_eq!(
        ctl.step(&mut st, &i),
        Err(Fault::NonFinite { input: "reference" })
    );
    let mut i = good;
    i.q.z = 1.2;
    assert!(matches!(
        ctl.step(&mut st, &i),
        Err(Fault::PitchOutOfRange { .. })
    ));
}

/// A state started at Φ(0) = φ0 gives Φ = φ0 at the first step wherever the state is (ξ sums
/// to 1), and Fx differs from a fresh state's by −φ0; a non-finite φ0 entry starts at 0.
fn an_estimate_started_at_phi0<T: Real>(tol: f64) {
    let model = Model::<T>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let phi0 = Vector3::new(c::<T>(3.5), c(-20.0), c(41.0));
    for offset in [Vector3::zeros(), Vector3::new(c(1e-3), c(-2e-3), c(5e-4))] {
        let inp = input_at(&model, offset);
        let out = ctl.step(&mut ctl.init_state_with(&phi0), &inp).unwrap();
        let cold = ctl.step(&mut ctl.init_state(), &inp).unwrap();
        for i in 0..3 {
            assert_close(out.estimate[i], phi0[i], tol, "Φ(0) = φ0");
            assert_close(out.fx[i] - cold.fx[i], -phi0[i], tol, "Fx shifts by −φ0");
        }
    }
    let nan = Vector3::new(c::<T>(1.0), T::from_subset(&f64::NAN), c(2.0));
    let st = ctl.init_state_with(&nan);
    assert!(st.theta.row(1).iter().all(|v| *v == T::zero()));
    assert!(st.theta.row(2).iter().all(|v| *v == c(2.0)));
}

gen_tests!(an_estimate_started_at_phi0, 1e-4, 1e-12);
gen_tests!(barrier_term_sign_and_growth, 1e-4, 1e-9);
gen_tests!(leakage_drives_theta_to_zero, 1e-3, 1e-9);
gen_tests!(adaptation_direction);
gen_tests!(law_at_a_hand_worked_state, 1e-3, 1e-9);
gen_tests!(alpha_dot_is_the_derivative_of_alpha, 1e-2, 1e-6);

/// The f32 controller on an f32 plant (the paper's model, semi-implicit Euler at 1 kHz, no
/// friction or disturbance) for 6 s from tick `k0`; the largest |e1| per axis.
fn f32_loop_from(k0: u64) -> [f32; 3] {
    let model = Model::<f32>::paper();
    let ctl = BlfConfig::paper(model).unwrap();
    let traj = Sinusoid::<f32>::paper();
    let r0 = traj.sample(Time::at_tick(k0, ctl.period()));
    let mut q = model
        .inverse(&(r0.pos + Vector3::new(1e-3, -1e-3, 1e-3)))
        .unwrap();
    let mut qd = model.jacobian_inv(&q).unwrap() * r0.vel;
    let mut st = ctl.init_state();
    let h = ctl.period().secs::<f32>();
    let mut worst = [0f32; 3];
    for k in k0..k0 + 6000 {
        let reference = traj.sample(Time::at_tick(k, ctl.period()));
        let out = ctl
            .step(&mut st, &ControlInput { q, qd, reference })
            .unwrap();
        for (w, e) in worst.iter_mut().zip(out.e1.iter()) {
            *w = w.max(e.abs());
        }
        qd += model.joint_acceleration(&q, &qd, &out.tau) * h;
        q += qd * h;
    }
    worst
}

/// Integer time: an f32 loop started after 10 hours, or after 116 days, tracks the paper's
/// sinusoid exactly as one started at the same phase at t = 0 (float seconds in f32 would
/// step the reference by 4 ms after 10 h, and by 1 s after 116 days).
#[test]
fn f32_tracking_after_hours_and_days_is_as_at_the_start() {
    let at_start = f32_loop_from(0);
    assert!(
        at_start.iter().all(|e| *e > 1e-4 && *e < 5e-3),
        "{at_start:?}"
    );
    // 10 h and 10 000 002 s (115.7 days) are whole periods of 6 s: the same phase as t = 0
    for k0 in [36_000_000, 10_000_002_000] {
        assert_eq!(f32_loop_from(k0), at_start, "tick {k0}");
    }
    // and a phase that is not 0: from 10 h + 1.234 s as from 1.234 s
    assert_eq!(f32_loop_from(36_001_234), f32_loop_from(1_234));
}

/// Valid but extreme gains (γ/(2a) far above K2 + l) and an absurd reference velocity: the
/// torque stays finite while θ would overflow. The step must fault and leave θ as it was, so
/// that the next ordinary step works (a found-by-review regression).
#[test]
fn an_overflowing_theta_is_a_fault_not_a_committed_state() {
    let m = Model::<f64>::paper();
    let mut g = BlfGains::paper();
    (g.k2, g.l, g.gamma, g.a) = (Vector3::repeat(0.6), 0.01, 1e6, 1.5);
    let ctl = BlfConfig::try_new(m, g, FuzzyBasis::paper(), Period::PAPER).unwrap();
    let mut st = ctl.init_state();
    let good = input_at(&m, Vector3::zeros());
    let mut bad = good;
    bad.reference.vel = Vector3::new(-1e306, 0.0, 0.0);
    let before = st;
    assert!(ctl.step(&mut st, &bad).is_err());
    assert_eq!(st, before, "θ untouched");
    assert!(
        ctl.step(&mut st, &good).is_ok(),
        "the next ordinary step works"
    );
    assert!(st.theta().iter().all(|v| v.is_finite()));
}

/// `step_at` is `step`, bit for bit, with the sines and cosines of the input's q, and with
/// those of another q (which it must not use).
fn step_at_is_step<T: Real>() {
    let model = Model::<T>::paper();
    let blf = BlfConfig::paper(model).unwrap();
    let input = input_at(&model, Vector3::new(c(1e-3), c(-5e-4), c(2e-4)));
    let other = JointTrig::of(&(input.q + Vector3::repeat(c::<T>(0.01))));
    for at_q in [JointTrig::of(&input.q), other] {
        let (mut a, mut b) = (blf.init_state(), blf.init_state());
        for _ in 0..3 {
            let want = blf.step(&mut a, &input).unwrap();
            assert_eq!(blf.step_at(&mut b, &input, &at_q).unwrap(), want);
        }
        assert_eq!(a, b);
    }
}

#[test]
fn step_at_is_step_f32() {
    step_at_is_step::<f32>();
}

#[test]
fn step_at_is_step_f64() {
    step_at_is_step::<f64>();
}
