//! Values that MLS operators can act on: anything that forms a vector space.

/// A field value an MLS operator can combine linearly (a scalar, a fixed-size
/// vector, or a conservative state).
pub trait Linear: Copy + Send + Sync {
    /// The additive identity.
    fn zero() -> Self;
    /// `self += a * x`, each component rounded twice (the product, then the sum).
    fn axpy(&mut self, a: f64, x: &Self);
    /// `self += a * x`, each component rounded once (a fused multiply-add,
    /// [`f64::mul_add`]): the form of the MLS fits and reconstructions. One
    /// instruction in the code that [`crate::simd`] compiles for FMA, a call
    /// to libm's correctly rounded `fma` elsewhere; the same bits either way.
    fn fused_axpy(&mut self, a: f64, x: &Self);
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
    #[inline(always)]
    fn fused_axpy(&mut self, a: f64, x: &Self) {
        *self = a.mul_add(*x, *self);
    }
}

impl<const N: usize> Linear for [f64; N] {
    #[inline(always)]
    fn zero() -> Self {
        [0.0; N]
    }
    #[inline(always)]
    fn axpy(&mut self, a: f64, x: &Self) {
        axpy_slice(self, a, x);
    }
    #[inline(always)]
    fn fused_axpy(&mut self, a: f64, x: &Self) {
        fused_axpy_slice(self, a, x);
    }
}

/// The [`Linear::axpy`] and [`Linear::fused_axpy`] of a [`Components`]
/// type, as one flat loop over its components, inside its `impl Linear`.
macro_rules! axpy_by_components {
    () => {
        #[inline(always)]
        fn axpy(&mut self, a: f64, x: &Self) {
            let (y, x) = $crate::linear::components(self, x);
            $crate::linear::axpy_slice(y, a, x);
        }

        #[inline(always)]
        fn fused_axpy(&mut self, a: f64, x: &Self) {
            let (y, x) = $crate::linear::components(self, x);
            $crate::linear::fused_axpy_slice(y, a, x);
        }
    };
}
pub(crate) use axpy_by_components;

/// `y += a x`, component by component.
#[inline(always)]
pub(crate) fn axpy_slice(y: &mut [f64], a: f64, x: &[f64]) {
    for (s, v) in y.iter_mut().zip(x) {
        *s += a * v;
    }
}

/// `y += a x` rounded once per component.
#[inline(always)]
pub(crate) fn fused_axpy_slice(y: &mut [f64], a: f64, x: &[f64]) {
    for (s, v) in y.iter_mut().zip(x) {
        *s = a.mul_add(*v, *s);
    }
}

/// A value made of `f64`s only, whose components [`components`] views as
/// one flat slice: one loop over them, which the compiler packs into vector
/// registers (four components of a 2D state in one AVX2 register), where
/// field by field it kept `rho`, the momentum and the energy apart. Each
/// component is the same operation either way, so the bits do not change.
///
/// # Safety
///
/// The type must be `#[repr(C)]` with `f64` (or arrays of `f64`) fields only,
/// so that it is `size_of::<Self>() / 8` consecutive `f64`s without padding.
pub(crate) unsafe trait Components: Copy {}

/// The components of `y` and `x` as flat slices.
#[inline(always)]
pub(crate) fn components<'a, T: Components>(y: &'a mut T, x: &'a T) -> (&'a mut [f64], &'a [f64]) {
    let n = std::mem::size_of::<T>() / std::mem::size_of::<f64>();
    // SAFETY: by the contract of `Components`, both are n initialised,
    // aligned `f64`s, and `y` is borrowed mutably, so the two do not overlap.
    unsafe {
        (
            std::slice::from_raw_parts_mut((y as *mut T).cast::<f64>(), n),
            std::slice::from_raw_parts((x as *const T).cast::<f64>(), n),
        )
    }
}
