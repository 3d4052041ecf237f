//! Values that MLS operators can act on: anything that forms a vector space.

/// A field value an MLS operator can combine linearly (a scalar, a fixed-size
/// vector, or a conservative state).
pub trait Linear: Copy + Send + Sync {
    /// The additive identity.
    fn zero() -> Self;
    /// `self += a * x`.
    fn axpy(&mut self, a: f64, x: &Self);
}

impl Linear for f64 {
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        *self += a * x;
    }
}

impl<const N: usize> Linear for [f64; N] {
    #[inline(always)]
    fn zero() -> Self {
        [0.0; N]
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        for (s, v) in self.iter_mut().zip(x) {
            *s += a * v;
        }
    }
}
