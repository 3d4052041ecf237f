//! Run-time dispatch of the hot loops to wider vector instructions.
//!
//! The default x86-64 target has SSE2 only. Where the CPU has AVX2 and FMA,
//! the residual's and the MLS operators' loops run compiled for them
//! instead: four-wide registers hold a 2D state, or a 3D velocity-temperature
//! pair, in one, and the fits' multiply-adds are one instruction. The
//! arithmetic is the same IEEE operations in the same order (Rust never
//! contracts `a * b + c` into a fused multiply-add and never reassociates;
//! the fused ones are written `f64::mul_add`, which the baseline computes
//! with libm's correctly rounded `fma`), so both paths give the same results
//! bit for bit; `tests/simd.rs` checks it.

use std::sync::atomic::{AtomicBool, Ordering};

static DISABLED: AtomicBool = AtomicBool::new(false);

/// Allows (the default) or forbids the AVX2 + FMA path, e.g. to compare the two.
pub fn set_enabled(enabled: bool) {
    DISABLED.store(!enabled, Ordering::Relaxed);
}

/// Whether the hot loops run compiled for AVX2 and FMA: the CPU has both and
/// [`set_enabled`] has not turned it off.
pub fn enabled() -> bool {
    !DISABLED.load(Ordering::Relaxed) && detected()
}

#[cfg(target_arch = "x86_64")]
fn detected() -> bool {
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn detected() -> bool {
    false
}

/// A piece of work for [`dispatch`]: its `run` is `#[inline(always)]` and
/// calls `#[inline(always)]` code only, so that all of it is compiled into
/// the AVX2 + FMA copy. (A closure cannot be forced inline, and the compiler keeps
/// a large one out of line, compiled for the baseline.)
pub(crate) trait Work {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `work` compiled for AVX2 and FMA where [`enabled`], else as it is.
#[inline(always)]
pub(crate) fn dispatch<W: Work>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    if enabled() {
        // SAFETY: `enabled` has checked that the CPU supports AVX2 and FMA.
        return unsafe { with_avx2(work) };
    }
    work.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn with_avx2<W: Work>(work: W) -> W::Output {
    work.run()
}
