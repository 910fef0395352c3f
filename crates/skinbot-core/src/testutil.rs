//! Test helpers: sample states, tolerances and the f32/f64 test generator.

use nalgebra::Vector3;

use crate::{c, Real};

/// Runs a generic test function once for f32 and once for f64, each with its own
/// tolerance: `gen_tests!(name, tol_f32, tol_f64)` or `gen_tests!(name)` for exact checks.
macro_rules! gen_tests {
    ($name:ident, $t32:expr, $t64:expr) => {
        mod $name {
            #[test]
            fn f32() {
                super::$name::<f32>($t32);
            }
            #[test]
            fn f64() {
                super::$name::<f64>($t64);
            }
        }
    };
    ($name:ident) => {
        mod $name {
            #[test]
            fn f32() {
                super::$name::<f32>();
            }
            #[test]
            fn f64() {
                super::$name::<f64>();
            }
        }
    };
}
pub(crate) use gen_tests;

/// Finite-difference step suited to the precision (≈ ε^(1/3) for central differences).
pub fn step_for<T: Real>() -> T {
    if core::mem::size_of::<T>() == 4 {
        c(3e-3)
    } else {
        c(1e-6)
    }
}

/// Relative-or-absolute closeness: |a - b| ≤ tol · max(1, |a|, |b|).
pub fn assert_close<T: Real>(a: T, b: T, tol: f64, what: &str) {
    let (a, b) = (to_f64(a), to_f64(b));
    let scale = 1f64.max(a.abs()).max(b.abs());
    assert!(
        (a - b).abs() <= tol * scale,
        "{what}: {a} vs {b} (tol {tol}, scale {scale})"
    );
}

/// Exact conversion of a scalar to f64 (both f32 and f64 are subsets of f64).
pub(crate) use crate::to_f64;

/// Closeness in f64 without going through f32 (for f64 tests that need more than 7 digits).
pub fn assert_close64(a: f64, b: f64, tol: f64, what: &str) {
    let scale = 1f64.max(a.abs()).max(b.abs());
    assert!(
        (a - b).abs() <= tol * scale,
        "{what}: {a} vs {b} (tol {tol})"
    );
}

/// Joint positions inside the default guards, spread over the range.
pub fn sample_q<T: Real>() -> [Vector3<T>; 6] {
    [
        Vector3::new(c(0.0), c(1.0), c(0.0)),
        Vector3::new(c(0.7), c(1.7), c(0.5)),
        Vector3::new(c(-2.5), c(0.3), c(-0.9)),
        Vector3::new(c(3.0), c(2.4), c(1.0)),
        Vector3::new(c(1.2), c(0.05), c(-0.3)),
        Vector3::new(c(-0.4), c(0.9), c(1.04)),
    ]
}

/// Joint velocities to pair with [`sample_q`].
pub fn sample_qd<T: Real>() -> [Vector3<T>; 6] {
    [
        Vector3::new(c(0.1), c(-0.2), c(0.3)),
        Vector3::new(c(-1.0), c(0.5), c(0.2)),
        Vector3::new(c(0.0), c(0.0), c(0.0)),
        Vector3::new(c(2.0), c(-1.5), c(-0.7)),
        Vector3::new(c(0.3), c(0.3), c(0.3)),
        Vector3::new(c(-0.5), c(1.0), c(-1.2)),
    ]
}

/// The paper's robot, and a second one with k ≠ 1 (so that the k of MODEL.md E4/E5 shows),
/// a different slope, mass and geometry.
pub fn models<T: Real>() -> [crate::Model<T>; 4] {
    let paper = crate::Model::<T>::paper();
    let mut other = paper;
    other.params = crate::RobotParams::try_new(c(4.0), c(0.08), c(0.3), c(0.35), c(9.81), c(0.9))
        .unwrap_or(paper.params);
    // both again with MODEL.md section 8's exact gravity
    let (mut paper_exact, mut other_exact) = (paper, other);
    paper_exact.params = paper.params.with_gravity(crate::Gravity::Exact).unwrap();
    other_exact.params = other.params.with_gravity(crate::Gravity::Exact).unwrap();
    [paper, other, paper_exact, other_exact]
}
