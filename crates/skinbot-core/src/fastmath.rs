//! Sine, cosine and exponential for `f32` in single precision.
//!
//! `libm`'s `sinf`, `cosf` and `expf` (the `no_std` maths behind nalgebra) compute in double
//! precision, which a Cortex-M4F's single-precision FPU runs in software: they were most of
//! the controller step's instructions. These are Cephes' single-precision routines (a
//! Cody-Waite reduction by π/4 in three parts and minimax polynomials on [−π/4, π/4]; for exp
//! a reduction by ln 2 and a degree-6 polynomial). sin and cos are within 8e-8 absolute of
//! the exact values for |x| ≤ 8192 (relative to a value near a zero of sin or cos the error
//! grows, to some hundred ulps at large |x|: the reduction is by f32 multiples of π/4);
//! exp is within 1 ulp for −87 < x < 88. Outside those ranges the ordinary functions are used.
//!
//! For `f64`, sin and cos are the `libm` crate's (Rust's port of musl, within 1 ulp): they take
//! 79 instructions where glibc's take 118 (callgrind, the paper run's 200 000 calls), and they
//! are the same on every platform and CPU, where glibc picks an FMA variant or not at run
//! time. exp is the standard library's: glibc's is the faster here (43 instructions a call
//! against libm's 49).

use crate::Real;

/// x as f32 when T is f32 (by type, not by size: another 4-byte scalar type keeps its own
/// functions).
#[inline(always)]
fn as_f32<T: Real>(x: T) -> Option<f32> {
    if core::any::TypeId::of::<T>() == core::any::TypeId::of::<f32>() {
        nalgebra::try_convert::<T, f32>(x)
    } else {
        None
    }
}

/// (sin x, cos x).
#[inline(always)]
fn as_f64<T: Real>(x: T) -> Option<f64> {
    if core::any::TypeId::of::<T>() == core::any::TypeId::of::<f64>() {
        nalgebra::try_convert::<T, f64>(x)
    } else {
        None
    }
}

#[inline]
pub(crate) fn sin_cos<T: Real>(x: T) -> (T, T) {
    if let Some((s, c)) = as_f32(x).and_then(sin_cos_f32) {
        return (nalgebra::convert(s), nalgebra::convert(c));
    }
    if let Some(v) = as_f64(x) {
        let (s, c) = libm::sincos(v);
        return (nalgebra::convert(s), nalgebra::convert(c));
    }
    x.sin_cos()
}

/// e^x.
#[inline]
pub(crate) fn exp<T: Real>(x: T) -> T {
    if let Some(e) = as_f32(x).and_then(exp_f32) {
        return nalgebra::convert(e);
    }
    x.exp()
}

const FOPI: f32 = 1.273_239_5; // 4/π
const DP1: f32 = 0.785_156_25;
const DP2: f32 = 2.418_756_5e-4;
const DP3: f32 = 3.774_895e-8;

/// Cephes `sinf`/`cosf` in one: `None` outside |x| ≤ 8192 or for NaN.
pub(crate) fn sin_cos_f32(x: f32) -> Option<(f32, f32)> {
    let a = if x < 0.0 { -x } else { x };
    if a.is_nan() || a > 8192.0 {
        return None;
    }
    let mut j = (a * FOPI) as u32;
    let mut y = j as f32;
    if j & 1 == 1 {
        j += 1;
        y += 1.0;
    }
    let j = j & 7;
    let r = ((a - y * DP1) - y * DP2) - y * DP3;
    let z = r * r;
    let sin_poly = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
    let cos_poly =
        ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    // octant j of a ≥ 0: sin and cos from the two polynomials, with signs
    let (s, c) = match j {
        0 => (sin_poly, cos_poly),
        2 => (cos_poly, -sin_poly),
        4 => (-sin_poly, -cos_poly),
        _ => (-cos_poly, sin_poly), // 6
    };
    Some((if x.is_sign_negative() { -s } else { s }, c))
}

/// Cephes `expf`: `None` above 88 (overflow), below −87 (the result is then below f32's
/// normal range) or for NaN.
pub(crate) fn exp_f32(x: f32) -> Option<f32> {
    if x.is_nan() || x <= -87.0 || x >= 88.0 {
        return None;
    }
    const LOG2E: f32 = core::f32::consts::LOG2_E;
    // z = floor(x log2 e + ½), by truncation corrected for negatives
    let t = x * LOG2E + 0.5;
    let mut n = t as i32;
    if (n as f32) > t {
        n -= 1;
    }
    let z = n as f32;
    let r = (x - z * 0.693_359_4) - z * -2.121_944_4e-4;
    let r2 = r * r;
    let p = (((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2)
        * r
        + 1.666_666_5e-1)
        * r
        + 0.5)
        * r2
        + r
        + 1.0;
    // 2^n for n in [−126, 127] by its bits
    let bits = u32::try_from(n + 127).ok()?;
    Some(p * f32::from_bits(bits << 23))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the standard library's f64 functions over the ranges the controller uses and
    /// beyond: relative error (absolute near zero) below 3e-7.
    #[test]
    fn f32_kernels_match_f64() {
        let mut worst: f64 = 0.0;
        for i in -200_000..=200_000 {
            let x = i as f32 * 4e-4; // −80 .. 80 rad
            let (s, c) = sin_cos_f32(x).unwrap();
            let xd = f64::from(x);
            worst = worst
                .max((f64::from(s) - xd.sin()).abs())
                .max((f64::from(c) - xd.cos()).abs());
        }
        assert!(worst < 3e-7, "sin/cos error {worst}");
        for x in [
            8000.5f32,
            -8191.9,
            1e-30,
            -0.0,
            core::f32::consts::FRAC_PI_4,
        ] {
            let (s, c) = sin_cos_f32(x).unwrap();
            let xd = f64::from(x);
            assert!(
                (f64::from(s) - xd.sin()).abs() < 1e-6 && (f64::from(c) - xd.cos()).abs() < 1e-6,
                "{x}"
            );
        }
        assert!(sin_cos_f32(8193.0).is_none() && sin_cos_f32(f32::NAN).is_none());
        let mut worst: f64 = 0.0;
        for i in -8600..=8700 {
            let x = i as f32 * 0.01; // −86 .. 87
            let e = f64::from(exp_f32(x).unwrap());
            let want = f64::from(x).exp();
            worst = worst.max((e - want).abs() / want);
        }
        assert!(worst < 3e-7, "exp error {worst}");
        assert!(exp_f32(88.5).is_none() && exp_f32(-90.0).is_none() && exp_f32(f32::NAN).is_none());
        // e⁰ = 1 exactly (the fuzzy basis takes its largest weight as 1 without calling exp)
        assert_eq!((exp_f32(0.0), exp(0.0f64)), (Some(1.0), 1.0));
        // the generic entry points: f64 sin and cos are libm's and exp the standard library's,
        // bit for bit
        for x in [1.234f64, -3.0, 1e6, 0.0] {
            assert_eq!(sin_cos(x), libm::sincos(x));
        }
        assert_eq!(exp(-3.5f64), (-3.5f64).exp());
        assert_eq!(
            sin_cos(1e6f32),
            1e6f32.sin_cos(),
            "the fallback beyond 8192"
        );
    }
}
