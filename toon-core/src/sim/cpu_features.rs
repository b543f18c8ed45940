//! Which instruction sets the simulator's hot code runs with.
//!
//! The crate is built for the target it is compiled for: x86-64-v2 (SSE4.2) in this
//! workspace (`.cargo/config.toml`), plain x86-64 (SSE2) as a dependency of another, so
//! the binary runs on any CPU of that level. The hot paths, the rasterizer's band loop,
//! the toon pass's fragment stage and each draw's clipping and triangle setup, are
//! compiled a second time with AVX2 and FMA and run that way where the CPU has both
//! ([`wide`]): there `f32::mul_add` (the plane equations, the viewport transform) is one
//! instruction instead of a libm call, four `i64` edge values or `f64` polynomial terms
//! fit one register, and lane selects are blends. Rounding is one
//! instruction on both paths where the build's target has SSE4.1
//! (`dsl::math::rounding`).
//!
//! What those paths call must be inlined into them to be compiled that way, so their
//! helpers are `#[inline(always)]` and written without `array::from_fn` / `array::map`,
//! which are not always inlined (and, out of line, are baseline code).
//!
//! The results are the same bit for bit on either path: Rust never fuses a multiply and
//! an add on its own, `mul_add` is exactly rounded everywhere, and every other operation
//! is IEEE-exact in both encodings, so only the speed differs. A test renders the same
//! scene both ways and compares the bytes.

#[cfg(test)]
use std::cell::Cell;

#[cfg(test)]
thread_local! {
    /// Set by [`baseline_only`] to take the baseline path on this thread.
    static BASELINE_ONLY: Cell<bool> = const { Cell::new(false) };
}

/// Whether the AVX2 + FMA compilation of the hot paths can run on this CPU (the check
/// is a cached load after the first call).
#[inline]
pub(crate) fn wide() -> bool {
    #[cfg(test)]
    if BASELINE_ONLY.with(Cell::get) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Runs `f` with [`wide`] false on this thread, so that tests can compare both paths.
#[cfg(test)]
pub(crate) fn baseline_only<R>(f: impl FnOnce() -> R) -> R {
    super::with_thread_flag(&BASELINE_ONLY, f)
}
