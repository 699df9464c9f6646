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
//! One kernel is written with AVX2 intrinsics instead, [`xoshiro_x4`]: four xoshiro256++
//! generators side by side, for which the compiler finds no SIMD form (it keeps the sixteen
//! state words in scalar registers and spills them). Integer operations only, so the same bits
//! as the portable loop it replaces (`random.rs`, tested there).
//!
//! [`words_to_le_bytes`] copies a stream's buffered words into a byte buffer as one `memcpy` on
//! little-endian targets (the bytes of a `u64` slice are its little-endian bytes there).
//!
//! This is the crate's only `unsafe`: calling a `#[target_feature]` function is unsafe because
//! it is undefined behaviour on a CPU without the feature, and the call is made only after
//! `is_x86_feature_detected!` has found the feature on the running CPU; the kernel's unaligned
//! loads and stores take raw pointers, each to a whole array or slice part of the right size; the
//! copy of words into bytes writes exactly the bytes of the words, into a slice at least as long.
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

/// Four xoshiro256++ generators side by side (Blackman & Vigna 2021), one per 64-bit lane of a
/// 256-bit register, where the CPU has AVX2 (`None` elsewhere: the caller runs its portable
/// loop). `g[w][k]` is state word `w` of generator `k`; one step a pair of slots, generators 0
/// and 1's outputs to `first`, 2 and 3's to `second` (as long as `first`; whole pairs); returns
/// the states after the last step.
#[allow(clippy::inline_always)] // the dispatch is one branch before the loop
#[inline(always)]
pub(crate) fn xoshiro_x4(g: [[u64; 4]; 4], first: &mut [u64], second: &mut [u64]) -> Option<[[u64; 4]; 4]> {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the running CPU has AVX2 (detected just above).
        return Some(unsafe { xoshiro_x4_avx2(g, first, second) });
    }
    let _ = (g, first, second);
    None
}

/// [`xoshiro_x4`] with AVX2 intrinsics (no rotate instruction: shifts and an OR).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn xoshiro_x4_avx2(g: [[u64; 4]; 4], first: &mut [u64], second: &mut [u64]) -> [[u64; 4]; 4] {
    use std::arch::x86_64::{
        __m256i, _mm_storeu_si128, _mm256_add_epi64, _mm256_castsi256_si128, _mm256_extracti128_si256,
        _mm256_loadu_si256, _mm256_or_si256, _mm256_slli_epi64, _mm256_srli_epi64, _mm256_storeu_si256,
        _mm256_xor_si256,
    };
    macro_rules! rotl {
        ($x:expr, $r:literal, $rr:literal) => {
            _mm256_or_si256(_mm256_slli_epi64::<$r>($x), _mm256_srli_epi64::<$rr>($x))
        };
    }
    // SAFETY (the loads): each pointer is to a whole [u64; 4], 32 readable bytes.
    let [mut s0, mut s1, mut s2, mut s3]: [__m256i; 4] =
        std::array::from_fn(|w| unsafe { _mm256_loadu_si256(g[w].as_ptr().cast()) });
    for (a, b) in first.chunks_exact_mut(2).zip(second.chunks_exact_mut(2)) {
        let out = _mm256_add_epi64(rotl!(_mm256_add_epi64(s0, s3), 23, 41), s0);
        let t = _mm256_slli_epi64::<17>(s1);
        s2 = _mm256_xor_si256(s2, s0);
        s3 = _mm256_xor_si256(s3, s1);
        s1 = _mm256_xor_si256(s1, s2);
        s0 = _mm256_xor_si256(s0, s3);
        s2 = _mm256_xor_si256(s2, t);
        s3 = rotl!(s3, 45, 19);
        // SAFETY: `a` and `b` are two u64 each, 16 writable bytes.
        unsafe {
            _mm_storeu_si128(a.as_mut_ptr().cast(), _mm256_castsi256_si128(out));
            _mm_storeu_si128(b.as_mut_ptr().cast(), _mm256_extracti128_si256::<1>(out));
        }
    }
    let mut after = [[0u64; 4]; 4];
    for (w, v) in after.iter_mut().zip([s0, s1, s2, s3]) {
        // SAFETY: each pointer is to a whole [u64; 4], 32 writable bytes.
        unsafe { _mm256_storeu_si256(w.as_mut_ptr().cast(), v) };
    }
    after
}

/// `dst[8j .. 8j + 8] = words[j].to_le_bytes()` for every word, as one `memcpy` on
/// little-endian targets (the same bytes; the element loop it replaces stored one word a cycle).
///
/// # Panics
/// If `dst` is shorter than `8 · words.len()`.
#[inline]
pub(crate) fn words_to_le_bytes(words: &[u64], dst: &mut [u8]) {
    let dst = &mut dst[..8 * words.len()];
    #[cfg(target_endian = "little")]
    {
        // SAFETY: `dst` has exactly `8 · words.len()` bytes (sliced above, which panics
        // otherwise); the two slices cannot overlap (one is borrowed mutably); on a little-endian
        // target a word's memory is its little-endian bytes, and every byte of a `u64` is
        // initialised.
        unsafe { std::ptr::copy_nonoverlapping(words.as_ptr().cast::<u8>(), dst.as_mut_ptr(), dst.len()) };
    }
    #[cfg(not(target_endian = "little"))]
    for (b, v) in dst.chunks_exact_mut(8).zip(words) {
        b.copy_from_slice(&v.to_le_bytes());
    }
}
