//! Exact gravity under the belly (MODEL.md section 12), against the world's weight.

use super::*;

/// Under the belly (MODEL.md section 12): exact gravity at α = 135° and 180°, where the
/// plane-frame gravity is −g (sinα, 0, cosα) = g (−√½, 0, √½) and (0, 0, g), written out
/// here: G = −J_cᵀ m1 g⃗, and G = ∂Ep/∂q by central differences.
fn exact_gravity_under_the_belly<T: Real>(tol: f64) {
    let paper = Model::<T>::paper();
    let exact = Model::try_new(
        paper.params().with_gravity(Gravity::Exact).unwrap(),
        *paper.guards(),
    )
    .unwrap();
    let g = 9.81;
    let half = 0.5f64.sqrt();
    for (alpha, g_vec) in [
        (0.75 * core::f64::consts::PI, [-g * half, 0.0, g * half]),
        (core::f64::consts::PI, [0.0, 0.0, g]),
        (-0.75 * core::f64::consts::PI, [g * half, 0.0, g * half]),
    ] {
        let m = exact.with_alpha(c(alpha)).unwrap();
        let g_vec = Vector3::new(c::<T>(g_vec[0]), c(g_vec[1]), c(g_vec[2]));
        for q in sample_q::<T>() {
            let want = weight_of_the_centre_of_mass(&m, &q, &g_vec);
            let got = m.gravity(&q);
            let h = step_for::<T>();
            for i in 0..3 {
                let scale = tol * (1.0 + crate::to_f32(want.norm()) as f64);
                assert_close(got[i], want[i], scale, "G_exact under the belly");
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                let d = (m.potential_energy(&qp) - m.potential_energy(&qm)) / (h + h);
                assert_close(got[i], d, scale * 1e3, "G = ∂Ep/∂q under the belly");
            }
        }
    }
    // the paper's potential is refused there
    assert!(paper.with_alpha(c(0.75 * core::f64::consts::PI)).is_err());
}

gen_tests!(exact_gravity_under_the_belly, 1e-5, 1e-12);
