//! The fuzzy basis ξ of eqs. (32)-(34), computed in the log domain.
//!
//! Rule i applies membership function i to every input: μ_i(x_j) = exp(−½((x_j − c_i)/σ)²).
//! The product of N Gaussians underflows f32 (and f64 far from the centres), so
//! ξ = softmax(−½ Σ_j ((x_j − c_i)/σ)²) (MODEL.md section 5), which equals the normalised
//! product exactly and never divides 0 by 0.

use nalgebra::SVector;

use crate::validate::{check, check_count, check_each, Limit, ParamError};
use crate::{c, Real};

/// Rule base: `R` rules, rule i centred at `centres[i]` on every input, common width σ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyBasis<T, const R: usize> {
    centres: [T; R],
    width: T,
    /// 1/σ, so that the 12 × R distances cost multiplications, not divisions.
    inv_width: T,
    /// Inputs are clamped to [min c − 1000σ, max c + 1000σ] so that squares never overflow;
    /// past that distance the basis is one-hot to machine precision anyway.
    lo: T,
    hi: T,
}

impl<T: Real> FuzzyBasis<T, 7> {
    /// The paper's rule base (eq. 34): seven rules, c_i = −1.5 + 0.5 (i − 1), σ = 0.6.
    pub fn paper() -> Self {
        let mut centres = [T::zero(); 7];
        for (i, ci) in centres.iter_mut().enumerate() {
            *ci = c(-1.5 + 0.5 * i as f64);
        }
        Self::build(centres, c(0.6))
    }
}

impl<T: Real, const R: usize> FuzzyBasis<T, R> {
    /// Validated construction: at least one rule, finite centres, width finite and > 0.
    pub fn try_new(centres: [T; R], width: T) -> Result<Self, ParamError> {
        check_count("centres", R, 1, u32::MAX)?;
        check_each("centres", centres.iter(), Limit::Finite)?;
        check("width", width, Limit::POSITIVE)?;
        Ok(Self::build(centres, width))
    }

    fn build(centres: [T; R], width: T) -> Self {
        let big = width * c(1000.0);
        let first = centres.first().copied().unwrap_or(T::zero());
        let lo = centres.iter().fold(first, |a, b| a.min(*b));
        let hi = centres.iter().fold(first, |a, b| a.max(*b));
        Self {
            centres,
            width,
            inv_width: T::one() / width,
            lo: lo - big,
            hi: hi + big,
        }
    }

    /// The centres c_i.
    pub fn centres(&self) -> &[T; R] {
        &self.centres
    }

    /// The width σ.
    pub fn width(&self) -> T {
        self.width
    }

    /// The log-weights ℓ_i = −½ Σ_j ((x_j − c_i)/σ)² of each rule (ln of the product of the
    /// memberships, eq. 34).
    pub fn log_weights<const N: usize>(&self, x: &[T; N]) -> [T; R] {
        let half: T = c(0.5);
        // each input limited to [lo, hi] once, for all the rules, NaN to lo (not clamp: clamp
        // asserts lo <= hi, a panic path firmware must not link; and not max then min, whose
        // NaN handling costs more than these two compares)
        let mut xc = *x;
        for v in xc.iter_mut() {
            *v = if *v > self.hi {
                self.hi
            } else if *v >= self.lo {
                *v
            } else {
                self.lo
            };
        }
        // the rules' sums over the inputs, input by input: each sum adds its terms in the
        // same order as rule by rule, and the rules' sums are independent (SIMD lanes)
        let mut acc = [T::zero(); R];
        for xj in xc.iter() {
            for (a, ci) in acc.iter_mut().zip(self.centres.iter()) {
                let d = (*xj - *ci) * self.inv_width;
                *a += d * d;
            }
        }
        acc.map(|a| -half * a)
    }

    /// ξ(x) of eq. (32): non-negative, sums to 1, exact to within 5e-18 absolute (weights below
    /// e^-40 of the largest are 0). For non-finite input every rule gets the
    /// same weight 1/R (callers check their inputs first; this only keeps the result finite).
    pub fn basis<const N: usize>(&self, x: &[T; N]) -> SVector<T, R> {
        let l = self.log_weights(x);
        let max = l
            .iter()
            .fold(T::min_value().unwrap_or(-T::one()), |a, b| a.max(*b));
        let mut xi = SVector::<T, R>::zeros();
        let mut sum = T::zero();
        // Weights below e^-40 (≈ 4.2e-18 of the largest, which is 1) are set to exactly 0:
        // that is below the precision of the sum (≥ 1) in f64 and f32, and it keeps the
        // products the controller forms with ξ (θ ξ, e2 ξᵀ) out of f32's subnormal range,
        // where each operation costs ~100× on common CPUs (measured: 2× on the whole step).
        let cutoff: T = c(-40.0);
        for (e, li) in xi.iter_mut().zip(l.iter()) {
            let d = *li - max;
            // the largest weight is e⁰ = 1 exactly, as exp gives it
            *e = if d == T::zero() {
                T::one()
            } else if d > cutoff {
                crate::fastmath::exp(d)
            } else {
                T::zero()
            };
            sum += *e;
        }
        if sum.is_finite() && sum >= T::one() {
            xi / sum
        } else {
            SVector::repeat(T::one() / c::<T>(R as f64))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::*;

    fn sums_to_one_and_matches_product<T: Real>(tol: f64) {
        let f = FuzzyBasis::<T, 7>::paper();
        // near the centres the direct product does not underflow: compare
        let inputs: [[f64; 12]; 3] = [
            [0.0; 12],
            [
                0.1, -0.2, 0.3, 0.5, -0.5, 0.2, 0.0, 0.4, -0.1, 0.3, 0.2, -0.3,
            ],
            [1.0, 1.2, 0.9, 0.4, 0.2, -0.1, 0.8, 0.7, 0.1, 0.0, 0.1, 0.2],
        ];
        for raw in inputs {
            let x: [T; 12] = raw.map(c);
            let xi = f.basis(&x);
            assert_close(xi.sum(), T::one(), tol, "Σξ = 1");
            // the direct formula of eq. (32)-(34), in f64
            let mut prods = [0f64; 7];
            for (i, p) in prods.iter_mut().enumerate() {
                let ci = -1.5 + 0.5 * i as f64;
                *p = raw
                    .iter()
                    .map(|xj| (-0.5 * ((xj - ci) / 0.6f64).powi(2)).exp())
                    .product();
            }
            let total: f64 = prods.iter().sum();
            assert!(
                total > 1e-300,
                "test inputs must not underflow the direct formula"
            );
            for (a, p) in xi.iter().zip(prods.iter()) {
                assert_close(*a, c::<T>(p / total), tol, "ξ vs normalised product");
            }
        }
        // far from the centres: still finite, sums to 1, one-hot on the nearest rule
        let far: [T; 12] = [c(40.0); 12];
        let xi = f.basis(&far);
        assert_close(xi.sum(), T::one(), tol, "Σξ = 1 far away");
        assert_close(xi[6], T::one(), tol, "nearest rule wins");
        let huge: [T; 12] = [T::max_value().unwrap_or(T::one()); 12];
        let xi = f.basis(&huge);
        assert!(xi.iter().all(|v| v.is_finite()));
        assert_close(xi.sum(), T::one(), tol, "Σξ = 1 at the largest float");
    }

    gen_tests!(sums_to_one_and_matches_product, 1e-5, 1e-12);

    #[test]
    fn refuses_bad_rule_base() {
        use std::string::ToString;
        assert_eq!(
            FuzzyBasis::<f64, 3>::try_new([0.0, 1.0, 2.0], 0.0)
                .unwrap_err()
                .param,
            "width"
        );
        assert_eq!(
            FuzzyBasis::<f64, 2>::try_new([0.0, f64::NAN], 1.0)
                .unwrap_err()
                .to_string(),
            "centres[1] = NaN: must be finite"
        );
        assert_eq!(
            FuzzyBasis::<f64, 0>::try_new([], 1.0).unwrap_err().param,
            "centres"
        );
    }
}
