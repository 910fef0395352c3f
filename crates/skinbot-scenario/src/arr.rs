//! A TOML array of exactly N numbers, for every table that has one.

use serde::Deserialize;

/// A TOML array of exactly `N` numbers. (serde's `[f64; N]` stops reading after `N`
/// elements, so `[0.3, 0.3, 0.3, "junk"]` would pass as three numbers.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arr<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Arr<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Exact<const N: usize>;
        impl<'de, const N: usize> serde::de::Visitor<'de> for Exact<N> {
            type Value = Arr<N>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Arr<N>, A::Error> {
                let mut out = [0.0; N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                let mut n = N;
                while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n > N {
                    return Err(serde::de::Error::invalid_length(n, &self));
                }
                Ok(Arr(out))
            }
        }
        d.deserialize_seq(Exact::<N>)
    }
}

impl<const N: usize> Default for Arr<N> {
    fn default() -> Self {
        Arr([0.0; N])
    }
}

impl<const N: usize> From<[f64; N]> for Arr<N> {
    fn from(a: [f64; N]) -> Self {
        Arr(a)
    }
}

impl From<nalgebra::Vector3<f64>> for Arr<3> {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Arr(v.into())
    }
}
