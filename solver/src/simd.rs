//! Run-time dispatch of the hot loops to wider vector instructions.
//!
//! The default x86-64 target has SSE2 only. Where the CPU has AVX2, the
//! residual's loops run compiled for it instead: four-wide registers hold a
//! 2D state, or a 3D velocity-temperature pair, in one. The arithmetic is the
//! same IEEE operations in the same order (Rust never contracts `a * b + c`
//! into a fused multiply-add, and never reassociates), so both paths give the
//! same results bit for bit; `tests/simd.rs` checks it.

use std::sync::atomic::{AtomicBool, Ordering};

static DISABLED: AtomicBool = AtomicBool::new(false);

/// Allows (the default) or forbids the AVX2 path, e.g. to compare the two.
pub fn set_enabled(enabled: bool) {
    DISABLED.store(!enabled, Ordering::Relaxed);
}

/// Whether the hot loops run compiled for AVX2: the CPU has it and
/// [`set_enabled`] has not turned it off.
pub fn enabled() -> bool {
    !DISABLED.load(Ordering::Relaxed) && detected()
}

#[cfg(target_arch = "x86_64")]
fn detected() -> bool {
    std::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn detected() -> bool {
    false
}

/// A piece of work for [`dispatch`]: its `run` is `#[inline(always)]` and
/// calls `#[inline(always)]` code only, so that all of it is compiled into
/// the AVX2 copy. (A closure cannot be forced inline, and the compiler keeps
/// a large one out of line, compiled for the baseline.)
pub(crate) trait Work {
    type Output;
    fn run(self) -> Self::Output;
}

/// Runs `work` compiled for AVX2 where [`enabled`], else as it is.
#[inline(always)]
pub(crate) fn dispatch<W: Work>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    if enabled() {
        // SAFETY: `enabled` has checked that the CPU supports AVX2.
        return unsafe { with_avx2(work) };
    }
    work.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<W: Work>(work: W) -> W::Output {
    work.run()
}
