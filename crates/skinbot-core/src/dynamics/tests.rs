//! Tests of the joint-space and Cartesian dynamics: properties of M and C, gravity as the
//! potential's gradient, the shared-trigonometry forms, hand-worked values.

use super::*;
use crate::testutil::*;

mod belly;

fn mass_is_spd<T: Real>() {
    for m in models::<T>() {
        for q in sample_q::<T>() {
            let mm = m.mass(&q);
            assert!(mm.cholesky().is_some(), "M not positive definite at {q:?}");
        }
    }
}

fn skew_property<T: Real>(tol: f64) {
    for m in models::<T>() {
        for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
            let h = step_for::<T>();
            let mdot = (m.mass(&(q + qd * h)) - m.mass(&(q - qd * h))) / (h + h);
            let n = mdot - m.coriolis(&q, &qd) * c::<T>(2.0);
            let s = n + n.transpose();
            let scale = mdot.norm() + m.coriolis(&q, &qd).norm();
            for v in s.iter() {
                assert_close(
                    *v,
                    T::zero(),
                    tol * (1.0 + crate::to_f32(scale) as f64),
                    "Ṁ − 2C skew",
                );
            }
            // And C q̇ matches the closed form of C times q̇.
            let cq = m.coriolis(&q, &qd) * qd;
            for (a, b) in cq.iter().zip(m.coriolis_qd(&q, &qd).iter()) {
                assert_close(*a, *b, tol, "C q̇ closed form");
            }
        }
    }
}

fn gravity_is_gradient<T: Real>(tol: f64) {
    for m in models::<T>() {
        for q in sample_q::<T>() {
            let g = m.gravity(&q);
            let h = step_for::<T>();
            for i in 0..3 {
                let (mut qp, mut qm) = (q, q);
                qp[i] += h;
                qm[i] -= h;
                let d = (m.potential_energy(&qp) - m.potential_energy(&qm)) / (h + h);
                assert_close(g[i], d, tol, "G = ∂Ep/∂q");
            }
        }
    }
}

/// −J_cᵀ m1 g⃗ at q for the plane-frame gravity `g_vec`, with J_c = ∂p/∂q the Jacobian of
/// the centre of mass p = (r − r1) û: J with its rotation and pitch columns scaled by
/// (r − r1)/r.
fn weight_of_the_centre_of_mass<T: Real>(
    m: &Model<T>,
    q: &Vector3<T>,
    g_vec: &Vector3<T>,
) -> Vector3<T> {
    let p = m.params();
    let r = p.k() * q.y;
    let mut jc = m.jacobian(q);
    let s = (r - p.r1()) / r;
    for row in 0..3 {
        jc[(row, 0)] *= s;
        jc[(row, 2)] *= s;
    }
    -(jc.transpose() * g_vec) * p.m1()
}

/// MODEL.md section 8: G_exact = −J_cᵀ m1 g⃗, with J_c = ∂p/∂q the Jacobian of the centre
/// of mass p = (r − r1) û (J with its rotation and pitch columns scaled by (r − r1)/r)
/// and g⃗ = −g (sinα, 0, cosα) in the plane frame; and the printed G equals it at θr = 0.
fn exact_gravity_is_the_weight_of_the_centre_of_mass<T: Real>(tol: f64) {
    for m in models::<T>() {
        let p = *m.params();
        let exact = Model::try_new(p.with_gravity(Gravity::Exact).unwrap(), *m.guards()).unwrap();
        let paper = Model::try_new(p.with_gravity(Gravity::Paper).unwrap(), *m.guards()).unwrap();
        let g_vec = Vector3::new(p.alpha().sin(), T::zero(), p.alpha().cos()) * -p.g();
        for q in sample_q::<T>() {
            let want = weight_of_the_centre_of_mass(&m, &q, &g_vec);
            let got = exact.gravity(&q);
            for i in 0..3 {
                assert_close(
                    got[i],
                    want[i],
                    tol * (1.0 + crate::to_f32(want.norm()) as f64),
                    "G_exact",
                );
            }
            let q0 = Vector3::new(T::zero(), q.y, q.z);
            for i in 0..3 {
                assert_close(
                    exact.gravity(&q0)[i],
                    paper.gravity(&q0)[i],
                    tol * 100.0,
                    "θr = 0",
                );
            }
        }
    }
}

fn inertia_prime_is_derivative<T: Real>(tol: f64) {
    for m in models::<T>() {
        for q in sample_q::<T>() {
            let h = step_for::<T>();
            let d = (m.inertia(q.y + h) - m.inertia(q.y - h)) / (h + h);
            assert_close(m.inertia_prime(q.y), d, tol, "I′ = dI/dθs");
        }
    }
}

fn cartesian_spd_and_skew<T: Real>(tol: f64) {
    for m in models::<T>() {
        for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
            let cd = m.cartesian(&q, &qd).unwrap();
            let sym = cd.mass - cd.mass.transpose();
            assert!(sym.norm() <= c::<T>(tol) * cd.mass.norm(), "Mx symmetric");
            assert!(cd.mass.cholesky().is_some(), "Mx positive definite");
            let h = step_for::<T>();
            let mp = m.cartesian(&(q + qd * h), &qd).unwrap().mass;
            let mm = m.cartesian(&(q - qd * h), &qd).unwrap().mass;
            let mdot = (mp - mm) / (h + h);
            let n = mdot - cd.coriolis * c::<T>(2.0);
            let s = n + n.transpose();
            let scale = mdot.norm() + cd.coriolis.norm() + T::one();
            assert!(
                s.norm() <= c::<T>(tol) * scale,
                "Ṁx − 2Cx skew: {}",
                s.norm()
            );
        }
    }
}

fn joint_and_cartesian_agree<T: Real>(tol: f64) {
    for m in models::<T>() {
        let qdd_set = sample_qd::<T>();
        for ((q, qd), qdd) in sample_q::<T>()
            .into_iter()
            .zip(sample_qd::<T>())
            .zip(qdd_set.iter().rev())
        {
            let cd = m.cartesian(&q, &qd).unwrap();
            let j = m.jacobian(&q);
            let xd = j * qd;
            let xdd = j * qdd + m.jacobian_dot(&q, &qd) * qd;
            let lhs = j.transpose() * (cd.mass * xdd + cd.coriolis * xd + cd.gravity);
            let rhs = m.mass(&q) * qdd + m.coriolis_qd(&q, &qd) + m.gravity(&q);
            for (a, b) in lhs.iter().zip(rhs.iter()) {
                assert_close(*a, *b, tol, "Jᵀ(Mx ẍ + Cx ẋ + Gx) = M q̈ + C q̇ + G");
            }
            // and the forward dynamics inverts the inverse dynamics
            let back = m.joint_acceleration(&q, &qd, &rhs);
            for (a, b) in back.iter().zip(qdd.iter()) {
                assert_close(*a, *b, tol, "q̈ from τ");
            }
        }
    }
}

/// Symbolic values at one state, worked by hand from MODEL.md (paper parameters,
/// θr = 0, θs = 1, θp = 0): r = 1, c = 0.2 − 1 + 0.1 = −0.7, λ = 30,
/// I = 10 (1 − 0.343) = 6.57, I′ = 30 (1 − 0.49) = 15.3,
/// G = [0, 6·9.81·sin(π/6), 6·9.81·0.95·cos(π/6)].
fn symbolic_values<T: Real>(tol: f64) {
    let m = Model::<T>::paper();
    let q = Vector3::new(T::zero(), T::one(), T::zero());
    assert_close(m.inertia(q.y), c(6.57), tol, "I");
    assert_close(m.inertia_prime(q.y), c(15.3), tol, "I′");
    let g = m.gravity(&q);
    assert_close(g.x, T::zero(), tol, "G1");
    assert_close(g.y, c(6.0 * 9.81 * 0.5), tol, "G2");
    assert_close(g.z, c(6.0 * 9.81 * 0.95 * 0.75f64.sqrt()), tol, "G3");
    assert_close(m.det_jacobian(&q), -T::one(), tol, "det J");
}

/// The shared-trigonometry forms give the numbers of the separate functions, to rounding:
/// the plant's q̈ (whose Jᵀ f is factored) and Mx a + Cx v + Gx.
fn shared_forms_agree<T: Real>(tol: f64) {
    for m in models::<T>() {
        for (q, qd) in sample_q::<T>().into_iter().zip(sample_qd::<T>()) {
            let tau = Vector3::new(c(1.5), c(-2.0), c(0.7));
            let ext = Vector3::new(c(0.3), c(-0.1), c(0.25));
            let net = tau - m.jacobian(&q).tr_mul(&ext);
            let (got, want) = (
                m.forward_dynamics(&q, &qd, &tau, &ext),
                m.joint_acceleration(&q, &qd, &net),
            );
            for (g, w) in got.iter().zip(want.iter()) {
                assert_close(*g, *w, tol, "q̈ with Jᵀ f factored");
            }
            let (v, a) = (qd * c::<T>(0.3), qd.yzx());
            let cd = m.cartesian(&q, &qd).unwrap();
            let want = cd.mass * a + cd.coriolis * v + cd.gravity;
            let got = m.cartesian_force(&q, &qd, &v, &a).unwrap();
            for (g, w) in got.iter().zip(want.iter()) {
                assert_close(*g, *w, tol, "Mx a + Cx v + Gx by vectors");
            }
        }
    }
}

gen_tests!(shared_forms_agree, 1e-3, 1e-9);
gen_tests!(mass_is_spd);
gen_tests!(skew_property, 2e-2, 1e-6);
gen_tests!(gravity_is_gradient, 2e-2, 1e-6);
gen_tests!(
    exact_gravity_is_the_weight_of_the_centre_of_mass,
    1e-5,
    1e-12
);
gen_tests!(inertia_prime_is_derivative, 2e-2, 1e-6);
gen_tests!(cartesian_spd_and_skew, 5e-2, 1e-5);
gen_tests!(joint_and_cartesian_agree, 1e-3, 1e-9);
gen_tests!(symbolic_values, 1e-5, 1e-12);
