//! Runtime dispatch of the Monte Carlo hot loop (the exact model's translation lanes) to copies compiled for AVX2 where the running CPU has it, the portable
//! (baseline x86-64, SSE2) code elsewhere.
//!
//! Both copies are the same Rust source compiled twice: an AVX2 copy is the portable closure
//! inlined into a function with `#[target_feature(enable = "avx2")]`, which lets the compiler
//! use 256-bit registers (four doubles) and gathers. FMA is deliberately not enabled: Rust never
//! contracts `a * b + c` into a fused operation on its own, so without FMA every floating-point
//! operation of the AVX2 copy is the same IEEE 754 operation on the same operands as in the
//! portable copy, and the results are the same bits on every machine (tested in
//! `propagation/exact.rs`); with FMA they would differ in the last bits from
//! machine to machine (docs/design.md, "SIMD").
//!
//! This is the crate's only `unsafe`: calling a `#[target_feature]` function is unsafe because
//! it is undefined behaviour on a CPU without the feature, and the call is made only after
//! `is_x86_feature_detected!` has found the feature on the running CPU.
#![allow(unsafe_code)]

/// The instruction set a hot loop runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Isa {
    /// The baseline target's instructions (SSE2 on x86-64).
    Portable,
    /// AVX2 (x86-64 only; never chosen where the CPU lacks it).
    Avx2,
}

impl Isa {
    /// The best instruction set of the running CPU (detected once, then a cached load).
    #[inline]
    pub(crate) fn detect() -> Self {
        if has_avx2() { Self::Avx2 } else { Self::Portable }
    }

    /// Runs `f`, compiled for this instruction set (see the module docs). `Avx2` on a CPU
    /// without AVX2 runs the portable copy.
    #[allow(clippy::inline_always)] // the closure must be inlined into the chosen copy
    #[inline(always)]
    pub(crate) fn run<R>(self, f: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        if self == Self::Avx2 && has_avx2() {
            // SAFETY: the running CPU has AVX2 (detected just above), the one precondition of
            // calling a function compiled with `target_feature(enable = "avx2")`.
            return unsafe { avx2(f) };
        }
        f()
    }
}

/// `f()` compiled with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// Whether the running CPU has AVX2 (`false` off x86-64).
#[inline]
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
