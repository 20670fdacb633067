//! Box spaces (Gymnasium's `Box`): bounds, sampling, membership, clipping.

use crate::geom::Real;
use rand::Rng;

/// An axis-aligned box `[low, high]` in `R^N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxSpace<const N: usize> {
    /// Lower bounds.
    pub low: [Real; N],
    /// Upper bounds.
    pub high: [Real; N],
}

impl<const N: usize> BoxSpace<N> {
    /// Builds a box. Callers keep `low <= high`.
    #[must_use]
    pub const fn new(low: [Real; N], high: [Real; N]) -> Self {
        Self { low, high }
    }

    /// A uniform sample.
    pub fn sample(&self, rng: &mut impl Rng) -> [Real; N] {
        std::array::from_fn(|i| self.low[i] + (self.high[i] - self.low[i]) * rng.random::<Real>())
    }

    /// Is `x` inside the closed box (and finite)?
    #[must_use]
    pub fn contains(&self, x: &[Real; N]) -> bool {
        (0..N).all(|i| x[i].is_finite() && x[i] >= self.low[i] && x[i] <= self.high[i])
    }

    /// Clamps `x` into the box.
    #[must_use]
    pub fn clip(&self, x: [Real; N]) -> [Real; N] {
        std::array::from_fn(|i| x[i].clamp(self.low[i], self.high[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn samples_are_contained_and_clip_is_projection() {
        let b = BoxSpace::new([-1.0, 0.0], [1.0, 2.0]);
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
        for _ in 0..1000 {
            assert!(b.contains(&b.sample(&mut rng)));
        }
        assert_eq!(b.clip([5.0, -3.0]), [1.0, 0.0]);
        assert!(!b.contains(&[f64::NAN, 1.0]));
    }
}
