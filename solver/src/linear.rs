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

/// `y += a x` over the components of a value made of `f64`s only, in one
/// flat loop: the compiler packs that into vector registers (four components
/// of a 2D state in one AVX2 register), where field by field it kept `rho`,
/// the momentum and the energy apart. Each component is the same `y + a * x`
/// either way, so the bits do not change.
///
/// # Safety
///
/// `T` must be `#[repr(C)]` with `f64` (or arrays of `f64`) fields only, so
/// that it is `size_of::<T>() / 8` consecutive `f64`s without padding.
#[inline(always)]
pub(crate) unsafe fn axpy_components<T>(y: &mut T, a: f64, x: &T) {
    let n = std::mem::size_of::<T>() / std::mem::size_of::<f64>();
    // SAFETY: by the contract above, both are n initialised, aligned `f64`s,
    // and `y` is borrowed mutably, so the two do not overlap.
    let (y, x) = unsafe {
        (
            std::slice::from_raw_parts_mut((y as *mut T).cast::<f64>(), n),
            std::slice::from_raw_parts((x as *const T).cast::<f64>(), n),
        )
    };
    for (s, v) in y.iter_mut().zip(x) {
        *s += a * v;
    }
}
