//! The random streams of Monte Carlo chunks (two interleaved xoshiro256++ generators) and the
//! raw variates drawn from any generator: uniforms on [0, 1) ([`unit_block`]) and ziggurat
//! standard normals ([`standard_normal`], [`standard_normal_block`]), one at a time or in blocks.
//!
//! xoshiro256++ (Blackman & Vigna 2021, "Scrambled linear pseudorandom number generators", ACM
//! TOMS 47(4)) passes BigCrush and PractRand and costs a few integer operations per 64-bit
//! output. Two independent generators run side by side as lanes: their dependency chains
//! overlap, and their eight state words stay in registers (four lanes spilled to the stack and
//! measured 8 % slower in the 6-DOF study's sampling, one lane 7 %). About half the cost per
//! output of the ChaCha8 stream it replaces in the sampling loop. Integer arithmetic is exact,
//! so the same state gives the same bits on every machine and whatever instructions the
//! compiler picks.
//!
//! Each stream's state (4 words a lane) is drawn from `ChaCha8Rng::seed_from_u64(seed)` with
//! `set_stream(k)`, so streams of different chunks (and seeds) are as unrelated as ChaCha8's.

use rand::rand_core::{Infallible, TryRng};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::simd::Isa;

/// Lanes (independent generators) of a stream.
const LANES: usize = 2;
/// Outputs buffered for single draws: two steps of every lane.
const BUFFER: usize = 2 * LANES;

/// A random stream: two xoshiro256++ generators interleaved (output `j` of the stream is lane
/// `j mod 2`'s output `j div 2`), seeded from a ChaCha8 stream.
///
/// Bulk reads of `AHEAD_MIN` outputs or more make the stream generate `AHEAD` outputs ahead
/// into a buffer, four generators at a time (`Stream::generate_ahead`): each lane's next
/// `AHEAD / 2` steps as two segments, the second from the lane's state jumped ahead by
/// `AHEAD / 4` steps (the precomputed linear map of xoshiro's state update, `JUMP`). Every
/// read takes the next whole steps of the same sequence, buffered or not, so the outputs are
/// those of the two generators stepped one step at a time.
#[derive(Debug, Clone)]
pub struct Stream {
    /// `s[w][l]`: state word `w` of lane `l`, after the last step generated (into `ahead` or
    /// read).
    s: [[u64; LANES]; 4],
    /// Buffered outputs for [`TryRng::try_next_u64`].
    buf: [u64; BUFFER],
    /// Next unread output in `buf` (`BUFFER` when empty).
    next: usize,
    /// Outputs of steps generated ahead (whole steps, in stream order); empty until a bulk read.
    ahead: Vec<u64>,
    /// Outputs of `ahead` already read (even: whole steps).
    taken: usize,
}

/// Outputs a stream generates ahead at once for bulk reads (2 lanes × 2 segments × 512 steps).
const AHEAD: usize = 2048;

/// Steps of each segment of [`Stream::generate_ahead`], the distance of [`JUMP`].
const SEGMENT_STEPS: usize = AHEAD / 4;

/// Bulk reads of this many outputs or more are served from outputs generated ahead.
const AHEAD_MIN: usize = 64;

/// One step of xoshiro256's state update (the linear part, without the output function).
#[inline]
fn advance(s: &mut [u64; 4]) {
    let t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = s[3].rotate_left(45);
}

/// The state update applied [`SEGMENT_STEPS`] times, a linear map over GF(2) on the 256 state
/// bits, as tables of the images of each 4-bit group: `table[g][v]` is the image of the state
/// whose only bits are `v` at bits `4g … 4g + 3` (word `g / 16`). A jump is the XOR of 64 table
/// entries, instead of 512 steps.
struct Jump {
    table: Vec<[[u64; 4]; 16]>,
}

impl Jump {
    fn new(steps: usize) -> Self {
        let column = |b: usize| {
            let mut s = [0u64; 4];
            s[b / 64] = 1 << (b % 64);
            for _ in 0..steps {
                advance(&mut s);
            }
            s
        };
        let columns: Vec<[u64; 4]> = (0..256).map(column).collect();
        let table = (0..64)
            .map(|g| {
                std::array::from_fn(|v| {
                    let mut s = [0u64; 4];
                    for k in 0..4 {
                        if v >> k & 1 == 1 {
                            for (w, c) in s.iter_mut().zip(columns[4 * g + k]) {
                                *w ^= c;
                            }
                        }
                    }
                    s
                })
            })
            .collect();
        Self { table }
    }

    /// The state `steps` updates after `s`.
    fn apply(&self, s: [u64; 4]) -> [u64; 4] {
        let mut out = [0u64; 4];
        for (g, t) in self.table.iter().enumerate() {
            let v = (s[g / 16] >> (4 * (g % 16))) & 0xf;
            for (o, x) in out.iter_mut().zip(t[v as usize]) {
                *o ^= x;
            }
        }
        out
    }
}

/// Four xoshiro256++ generators side by side (`g[w][k]`: state word `w` of generator `k`): the
/// outputs of generators 0 and 1 into consecutive pairs of `first`, of 2 and 3 into `second`,
/// one step a pair; returns the states after. The portable form of `crate::simd::xoshiro_x4`.
fn four_generators(g: [[u64; 4]; 4], first: &mut [u64], second: &mut [u64]) -> [[u64; 4]; 4] {
    #[inline]
    fn lanes(a: [u64; 4], b: [u64; 4], f: impl Fn(u64, u64) -> u64) -> [u64; 4] {
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }
    let [mut s0, mut s1, mut s2, mut s3] = g;
    for (a, b) in first.chunks_exact_mut(2).zip(second.chunks_exact_mut(2)) {
        let sum = lanes(s0, s3, u64::wrapping_add);
        let out = lanes(sum, s0, |x, y| x.rotate_left(23).wrapping_add(y));
        let t = lanes(s1, s1, |x, _| x << 17);
        s2 = lanes(s2, s0, |x, y| x ^ y);
        s3 = lanes(s3, s1, |x, y| x ^ y);
        s1 = lanes(s1, s2, |x, y| x ^ y);
        s0 = lanes(s0, s3, |x, y| x ^ y);
        s2 = lanes(s2, t, |x, y| x ^ y);
        s3 = lanes(s3, s3, |x, _| x.rotate_left(45));
        a.copy_from_slice(&out[..2]);
        b.copy_from_slice(&out[2..]);
    }
    [s0, s1, s2, s3]
}

/// The jump of [`SEGMENT_STEPS`] steps (built once: 256 × 512 state updates, about 0.1 ms).
static JUMP: std::sync::LazyLock<Jump> = std::sync::LazyLock::new(|| Jump::new(SEGMENT_STEPS));

impl Stream {
    /// Stream `k` of `seed`: the state from ChaCha8 stream `k` of `seed`.
    pub fn new(seed: u64, k: u64) -> Self {
        let mut c = ChaCha8Rng::seed_from_u64(seed);
        c.set_stream(k);
        let mut s = [[0u64; LANES]; 4];
        for l in 0..LANES {
            for w in &mut s {
                w[l] = c.next_u64();
            }
            // An all-zero state is xoshiro's one fixed point (probability 2⁻²⁵⁶).
            if s.iter().all(|w| w[l] == 0) {
                s[0][l] = 0x9E37_79B9_7F4A_7C15;
            }
        }
        Self { s, buf: [0; BUFFER], next: BUFFER, ahead: Vec::new(), taken: 0 }
    }

    /// One step of every lane: one output a lane, in lane order.
    #[inline]
    fn step(&mut self) -> [u64; LANES] {
        let s = &mut self.s;
        let mut out = [0u64; LANES];
        for l in 0..LANES {
            out[l] = s[0][l].wrapping_add(s[3][l]).rotate_left(23).wrapping_add(s[0][l]);
            let t = s[1][l] << 17;
            s[2][l] ^= s[0][l];
            s[3][l] ^= s[1][l];
            s[1][l] ^= s[2][l];
            s[0][l] ^= s[3][l];
            s[2][l] ^= t;
            s[3][l] = s[3][l].rotate_left(45);
        }
        out
    }

    /// Fills `ahead` with the outputs of the next [`AHEAD`] / 2 steps (with AVX2 where the CPU
    /// has it): lane `l`'s steps `0 … SEGMENT_STEPS − 1` from its state and steps `SEGMENT_STEPS
    /// …` from its state jumped ahead ([`JUMP`]), the four generators side by side, one SIMD lane
    /// each (integer operations: the same bits on every instruction set).
    fn generate_ahead(&mut self) {
        self.generate_ahead_with(Isa::detect());
    }

    /// [`Self::generate_ahead`] with the instruction set `isa`.
    fn generate_ahead_with(&mut self, isa: Isa) {
        let jump = &*JUMP;
        // generator g: lane g % 2, segment g / 2
        let mut g = [[0u64; 4]; 4];
        for l in 0..LANES {
            let s = [self.s[0][l], self.s[1][l], self.s[2][l], self.s[3][l]];
            let far = jump.apply(s);
            for w in 0..4 {
                g[w][l] = s[w];
                g[w][LANES + l] = far[w];
            }
        }
        self.ahead.resize(AHEAD, 0);
        let (first, second) = self.ahead.split_at_mut(AHEAD / 2);
        let fast = if isa == Isa::Avx2 { crate::simd::xoshiro_x4(g, first, second) } else { None };
        let g = fast.unwrap_or_else(|| four_generators(g, first, second));
        for (s, g) in self.s.iter_mut().zip(&g) {
            s.copy_from_slice(&g[LANES..]);
        }
        self.taken = 0;
    }

    /// Up to `max` outputs generated ahead and not yet read, marked read (whole steps: an odd
    /// count ends inside the step it started, whose other output is dropped).
    fn take_ahead(&mut self, max: usize) -> &[u64] {
        let n = max.min(self.ahead.len() - self.taken);
        let start = self.taken;
        self.taken += n.div_ceil(2) * 2;
        &self.ahead[start..start + n]
    }

    /// The next `out.len().div_ceil(2)` steps' outputs into `out` (the last one's second output
    /// dropped when `out.len()` is odd): from the outputs generated ahead (a new buffer of them
    /// for a bulk read), else step by step.
    fn take_steps(&mut self, out: &mut [u64]) {
        let mut out = out;
        while !out.is_empty() {
            if self.taken == self.ahead.len() && out.len() >= AHEAD_MIN {
                self.generate_ahead();
            }
            if self.taken == self.ahead.len() {
                let mut parts = out.chunks_exact_mut(LANES);
                for part in &mut parts {
                    part.copy_from_slice(&self.step());
                }
                let rest = parts.into_remainder();
                if !rest.is_empty() {
                    let v = self.step();
                    rest.copy_from_slice(&v[..rest.len()]);
                }
                return;
            }
            let w = self.take_ahead(out.len());
            let n = w.len();
            out[..n].copy_from_slice(w);
            out = &mut out[n..];
        }
    }

    /// Fills `out` with the stream's next outputs (whole steps; a partial last step discards its
    /// unused outputs). Leaves the single-draw buffer alone.
    pub fn fill_u64(&mut self, out: &mut [u64]) {
        self.take_steps(out);
    }
}

impl TryRng for Stream {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok((self.try_next_u64()? >> 32) as u32)
    }

    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        if self.next == BUFFER {
            let mut b = [0u64; BUFFER];
            self.take_steps(&mut b);
            self.buf = b;
            self.next = 0;
        }
        let v = self.buf[self.next];
        self.next += 1;
        Ok(v)
    }

    /// Bytes of whole steps, little-endian (the bulk path of block sampling).
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        let mut dst = dst;
        while !dst.is_empty() {
            let words = dst.len().div_ceil(8);
            if self.taken == self.ahead.len() && words >= AHEAD_MIN {
                self.generate_ahead();
            }
            if self.taken == self.ahead.len() {
                let mut parts = dst.chunks_exact_mut(8 * LANES);
                for part in &mut parts {
                    for (b, v) in part.chunks_exact_mut(8).zip(self.step()) {
                        b.copy_from_slice(&v.to_le_bytes());
                    }
                }
                let rest = parts.into_remainder();
                if !rest.is_empty() {
                    let mut bytes = [0u8; 8 * LANES];
                    for (b, v) in bytes.chunks_exact_mut(8).zip(self.step()) {
                        b.copy_from_slice(&v.to_le_bytes());
                    }
                    rest.copy_from_slice(&bytes[..rest.len()]);
                }
                break;
            }
            let w = self.take_ahead(words);
            let n = (8 * w.len()).min(dst.len());
            let whole = n / 8;
            crate::simd::words_to_le_bytes(&w[..whole], &mut dst[..8 * whole]);
            if whole < w.len() {
                dst[8 * whole..n].copy_from_slice(&w[whole].to_le_bytes()[..n - 8 * whole]);
            }
            dst = &mut dst[n..];
        }
        Ok(())
    }
}

/// A uniform number in [0, 1) from the top 53 bits of one 64-bit draw.
#[inline]
pub(crate) fn unit_f64<R: rand::Rng + ?Sized>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Ziggurat tables for the standard normal (Marsaglia & Tsang 2000, 256 layers; the layout of
/// Doornik 2005, "An improved ziggurat method to generate normal random samples").
struct Ziggurat {
    x: [f64; 257],
    /// `x · 2⁻⁵²`: a signed 53-bit integer times this is the candidate `u · x`, u ∈ [−1, 1).
    x_scaled: [f64; 257],
    f: [f64; 257],
}

/// The right edge of the base layer, R, for 256 layers (Marsaglia & Tsang 2000).
const ZIG_R: f64 = 3.654_152_885_361_009;
/// The common area of each layer, V, for R above.
const ZIG_V: f64 = 0.004_928_673_233_99;

static ZIGGURAT: std::sync::LazyLock<Ziggurat> = std::sync::LazyLock::new(|| {
    let f = |x: f64| (-0.5 * x * x).exp();
    let mut x = [0.0; 257];
    x[0] = ZIG_V / f(ZIG_R);
    x[1] = ZIG_R;
    for i in 2..256 {
        let y = ZIG_V / x[i - 1] + f(x[i - 1]);
        x[i] = if y < 1.0 { (-2.0 * y.ln()).sqrt() } else { 0.0 };
    }
    x[256] = 0.0;
    let mut fv = [0.0; 257];
    for i in 0..257 {
        fv[i] = f(x[i]);
    }
    let x_scaled = x.map(|v| v * (1.0 / (1u64 << 52) as f64));
    Ziggurat { x, x_scaled, f: fv }
});

/// A standard normal variate by the ziggurat method (Marsaglia & Tsang 2000, with Doornik's 2005
/// uniform-sign layout and Marsaglia's 1964 tail algorithm). About 99 % of draws take one 64-bit
/// random number and one comparison. Deterministic given the generator's state.
#[inline]
pub fn standard_normal<R: rand::Rng + ?Sized>(rng: &mut R) -> f64 {
    let bits = rng.next_u64();
    ziggurat_from(bits, rng)
}

/// The ziggurat's candidate from one 64-bit draw: layer `bits & 0xff`, a uniform `u` in [−1, 1)
/// from the top 53 bits read as a signed integer `v` (`u = v · 2⁻⁵²`, so `u · x = v · (x 2⁻⁵²)`
/// exactly: one product), and whether it lies inside the layer's rectangle (accepted at once).
#[allow(clippy::inline_always)] // the block loop must stay branch-free
#[inline(always)]
fn ziggurat_candidate(zig: &Ziggurat, bits: u64) -> (f64, bool) {
    let i = (bits & 0xff) as usize;
    let x = (bits.cast_signed() >> 11) as f64 * zig.x_scaled[i];
    (x, x.abs() < zig.x[i + 1])
}

/// The ziggurat run whose first draw is `bits`: the candidate, then the tail or wedge test and
/// further draws from `rng` as needed.
fn ziggurat_from<R: rand::Rng + ?Sized>(mut bits: u64, rng: &mut R) -> f64 {
    let zig = &*ZIGGURAT;
    loop {
        let (x, inside) = ziggurat_candidate(zig, bits);
        if inside {
            return x;
        }
        let i = (bits & 0xff) as usize;
        if i == 0 {
            // Tail beyond R (Marsaglia 1964).
            loop {
                let a = -(1.0 - unit_f64(rng)).ln() / ZIG_R;
                let b = -(1.0 - unit_f64(rng)).ln();
                if 2.0 * b >= a * a {
                    return if x < 0.0 { -(ZIG_R + a) } else { ZIG_R + a };
                }
            }
        }
        if zig.f[i + 1] + (zig.f[i] - zig.f[i + 1]) * unit_f64(rng) < (-0.5 * x * x).exp() {
            return x;
        }
        bits = rng.next_u64();
    }
}

/// Fills `out` with uniform variates on [0, 1), each from the top 53 bits of one 64-bit draw
/// (as `unit_f64`), the draws read in bulk (`fill_bytes`, 256 at a time); deterministic given
/// the generator's state. From a fresh Monte Carlo stream ([`Stream`], whose bulk bytes are its
/// successive outputs in whole steps of its lanes) and an even length, the values of repeated
/// `unit_f64` calls.
pub fn unit_block<R: rand::Rng + ?Sized>(rng: &mut R, out: &mut [f64]) {
    const B: usize = 256;
    let mut bytes = [0u8; 8 * B];
    for part in out.chunks_mut(B) {
        rng.fill_bytes(&mut bytes[..8 * part.len()]);
        for (v, b) in part.iter_mut().zip(bytes.chunks_exact(8)) {
            let w = <[u8; 8]>::try_from(b).map_or(0, u64::from_le_bytes);
            *v = (w >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        }
    }
}

/// Word `j` of little-endian bytes.
#[inline]
fn word(bytes: &[u8], j: usize) -> u64 {
    <[u8; 8]>::try_from(&bytes[8 * j..8 * j + 8]).map_or(0, u64::from_le_bytes)
}

/// Fills `out` with standard normal variates by the ziggurat (as [`standard_normal`]), in
/// blocks of 256: the block's 64-bit draws come in one bulk read of the generator
/// (`fill_bytes`), every candidate is formed in a loop without branches or carried state
/// other than one bit a candidate in a 64-bit mask of rejections (an earlier loop compacted the
/// rejected indices into a list, whose next store address waited on the previous comparison: a
/// third of the draw time), and the ≈ 1 % that fall outside their rectangle finish afterwards,
/// in index order, with further draws. Not the same values as repeated [`standard_normal`] calls
/// (the draws are consumed in another order), but the same distribution, and deterministic given
/// the generator's state.
pub fn standard_normal_block<R: rand::Rng + ?Sized>(rng: &mut R, out: &mut [f64]) {
    normal_block_with::<R, false>(rng, out, 0.0, 1.0);
}

/// `mean + std · z` for the normals `z` of [`standard_normal_block`] (the same draws), the map
/// applied as each value is made instead of in a second pass over `out`: the values of
/// [`standard_normal_block`] followed by the map, bit for bit.
pub fn normal_block<R: rand::Rng + ?Sized>(rng: &mut R, out: &mut [f64], mean: f64, std: f64) {
    normal_block_with::<R, true>(rng, out, mean, std);
}

/// [`standard_normal_block`], then `mean + std · z` with `AFFINE`.
fn normal_block_with<R: rand::Rng + ?Sized, const AFFINE: bool>(rng: &mut R, out: &mut [f64], mean: f64, std: f64) {
    const B: usize = 256;
    let zig = &*ZIGGURAT;
    let isa = Isa::detect();
    let mut bytes = [0u8; 8 * B];
    for part in out.chunks_mut(B) {
        let n = part.len();
        rng.fill_bytes(&mut bytes[..8 * n]);
        let mut rejected = [0u64; B / 64];
        candidates::<AFFINE>(isa, zig, part, &bytes[..8 * n], &mut rejected, (mean, std));
        for (k, &mask) in rejected.iter().enumerate() {
            let mut m = mask;
            while m != 0 {
                let j = 64 * k + m.trailing_zeros() as usize;
                m &= m - 1;
                let z = ziggurat_from(word(&bytes, j), rng);
                part[j] = if AFFINE { mean + std * z } else { z };
            }
        }
    }
}

/// The ziggurat's candidates of `words` into `part`, one each, and bit `j % 64` of
/// `rejected[j / 64]` set where candidate `j` lies outside its rectangle; with AVX2 where the
/// CPU has it (`crate::simd`): the loop of [`candidates_with`], whose every operation is exact
/// or one IEEE operation on the same operands, so the same bits on every instruction set.
/// With `AFFINE`, `part` gets `mean + std · x` of each candidate `x` (`affine = (mean, std)`).
fn candidates<const AFFINE: bool>(
    isa: Isa,
    zig: &Ziggurat,
    part: &mut [f64],
    words: &[u8],
    rejected: &mut [u64],
    affine: (f64, f64),
) {
    #[allow(clippy::inline_always)] // inlined into the chosen instruction set's copy
    isa.run(
        #[inline(always)]
        || candidates_with::<AFFINE>(zig, part, words, rejected, affine),
    );
}

/// `2⁸⁴ + 2⁵²`: see [`signed_53_to_f64`].
const TWO_84_52: f64 = 19_342_813_118_337_666_422_669_312.0;
/// `2⁵²`.
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// The top 53 bits of `bits` read as a signed integer (`(bits as i64 >> 11) as f64`, exactly)
/// by integer operations and two exact subtractions, which vectorise where a 64-bit integer
/// conversion does not (AVX2 has none): `y = v + 2⁵²` in `[0, 2⁵³)` is the unsigned top 53 bits
/// with bit 52 flipped; its high 21 and low 32 bits become `2⁸⁴ + h 2³²` and `2⁵² + l` by
/// setting an exponent, and `(2⁸⁴ + h 2³² − (2⁸⁴ + 2⁵²)) + (2⁵² + l − 2⁵²) = v`, every step exact
/// (each result is representable).
#[allow(clippy::inline_always)] // the hot path
#[inline(always)]
fn signed_53_to_f64(bits: u64) -> f64 {
    let y = (bits >> 11) ^ (1 << 52);
    let hi = f64::from_bits(0x4530_0000_0000_0000 | (y >> 32)) - TWO_84_52;
    let lo = f64::from_bits(0x4330_0000_0000_0000 | (y & 0xffff_ffff)) - TWO_52;
    hi + lo
}

/// The loop of [`candidates`], written so that it vectorises: the conversion by
/// [`signed_53_to_f64`], the two table lookups as gathers, the rejection bits as shifts and an
/// OR-reduction. (An AVX2 form with gathers measured no faster on the development machine's AMD
/// Zen 3 when the conversion was scalar: docs/performance.md.)
#[allow(clippy::inline_always)] // inlined into the chosen instruction set's copy
#[inline(always)]
fn candidates_with<const AFFINE: bool>(
    zig: &Ziggurat,
    part: &mut [f64],
    words: &[u8],
    rejected: &mut [u64],
    (mean, std): (f64, f64),
) {
    for ((v64, w64), mask) in part.chunks_mut(64).zip(words.chunks(8 * 64)).zip(rejected.iter_mut()) {
        let mut m = 0u64;
        for (j, (v, w)) in v64.iter_mut().zip(w64.chunks_exact(8)).enumerate() {
            let w = <[u8; 8]>::try_from(w).map_or(0, u64::from_le_bytes);
            let i = (w & 0xff) as usize;
            let x = signed_53_to_f64(w) * zig.x_scaled[i];
            *v = if AFFINE { mean + std * x } else { x };
            let inside = x.abs() < zig.x[i + 1];
            m |= u64::from(!inside) << j;
        }
        *mask = m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The reference output of xoshiro256++ (Vigna's xoshiro256plusplus.c) from the state
    // s = [1, 2, 3, 4]: 41943041, 58720359, 3588806011781223, 3591011842654386.
    #[test]
    fn lanes_are_xoshiro256plusplus() {
        let mut r = Stream::new(1, 0);
        r.s = [[1; LANES], [2; LANES], [3; LANES], [4; LANES]];
        let want = [41_943_041u64, 58_720_359, 3_588_806_011_781_223, 3_591_011_842_654_386];
        for w in want {
            assert_eq!(r.step(), [w; LANES]);
        }
    }

    // The jump tables against 512 plain state updates, from random states and a single bit.
    #[test]
    fn jump_is_512_updates() {
        let mut r = Stream::new(3, 9);
        for k in 0..50 {
            let mut s = [r.next_u64(), r.next_u64(), r.next_u64(), r.next_u64()];
            if k == 0 {
                s = [0, 0, 1 << 63, 0];
            }
            let want = (0..SEGMENT_STEPS).fold(s, |mut s, _| {
                advance(&mut s);
                s
            });
            assert_eq!(JUMP.apply(s), want);
        }
    }

    // The outputs generated ahead, portable against AVX2 (where the CPU has it): the same words
    // and the same state after them, three buffers in a row.
    #[test]
    fn generated_ahead_on_every_isa() {
        let (mut a, mut b) = (Stream::new(8, 2), Stream::new(8, 2));
        for _ in 0..3 {
            a.generate_ahead_with(Isa::Portable);
            b.generate_ahead_with(Isa::Avx2);
            assert_eq!((&a.ahead, a.s), (&b.ahead, b.s));
        }
    }

    /// The stream as it was written before outputs were generated ahead: two lanes stepped one
    /// step at a time for every read (the reference of `reads_are_the_plain_two_lane_stream`).
    struct Plain {
        s: [[u64; LANES]; 4],
        buf: [u64; BUFFER],
        next: usize,
    }

    impl Plain {
        fn step(&mut self) -> [u64; LANES] {
            let s = &mut self.s;
            let mut out = [0u64; LANES];
            for l in 0..LANES {
                out[l] = s[0][l].wrapping_add(s[3][l]).rotate_left(23).wrapping_add(s[0][l]);
                let t = s[1][l] << 17;
                s[2][l] ^= s[0][l];
                s[3][l] ^= s[1][l];
                s[1][l] ^= s[2][l];
                s[0][l] ^= s[3][l];
                s[2][l] ^= t;
                s[3][l] = s[3][l].rotate_left(45);
            }
            out
        }
        fn fill(&mut self, out: &mut [u64]) {
            for part in out.chunks_mut(LANES) {
                let v = self.step();
                part.copy_from_slice(&v[..part.len()]);
            }
        }
        fn next(&mut self) -> u64 {
            if self.next == BUFFER {
                let (a, b) = (self.step(), self.step());
                self.buf[..LANES].copy_from_slice(&a);
                self.buf[LANES..].copy_from_slice(&b);
                self.next = 0;
            }
            self.next += 1;
            self.buf[self.next - 1]
        }
    }

    // Reads of every kind and size (single draws, bulk reads of odd and even lengths below and
    // above the bulk threshold and across buffers of outputs generated ahead, bytes of lengths
    // that end inside a word) against the plain two-lane stream: the same values in the same
    // order, on the instruction set the CPU has.
    #[test]
    fn reads_are_the_plain_two_lane_stream() {
        let mut a = Stream::new(21, 4);
        let mut p = Plain { s: a.s, buf: [0; BUFFER], next: BUFFER };
        let sizes = [1usize, 3, 63, 64, 65, 2047, 2048, 2049, 5000, 7, 256, 4096, 129];
        for (k, &n) in sizes.iter().cycle().take(60).enumerate() {
            match k % 3 {
                0 => {
                    let (mut x, mut y) = (vec![0u64; n], vec![0u64; n]);
                    a.fill_u64(&mut x);
                    p.fill(&mut y);
                    assert_eq!(x, y, "fill of {n} (read {k})");
                }
                1 => {
                    for _ in 0..n % 11 {
                        assert_eq!(a.next_u64(), p.next(), "single draw (read {k})");
                    }
                }
                _ => {
                    let len = 8 * n - n % 5;
                    let mut x = vec![0u8; len];
                    a.fill_bytes(&mut x);
                    let mut y = vec![0u64; len.div_ceil(8)];
                    p.fill(&mut y);
                    let bytes: Vec<u8> = y.iter().flat_map(|v| v.to_le_bytes()).take(len).collect();
                    assert_eq!(x, bytes, "bytes of {len} (read {k})");
                }
            }
        }
    }

    // Bulk and single draws read the same stream (fill_u64 vs next_u64, whole steps), and
    // different chunks or seeds give different streams.
    #[test]
    fn bulk_single_and_streams() {
        let mut a = Stream::new(7, 3);
        let mut b = a.clone();
        let mut bulk = [0u64; 16];
        a.fill_u64(&mut bulk);
        let single: Vec<u64> = (0..16).map(|_| b.next_u64()).collect();
        assert_eq!(bulk.as_slice(), single.as_slice());
        let mut bytes = [0u8; 40];
        Stream::new(7, 3).fill_bytes(&mut bytes);
        assert_eq!(u64::from_le_bytes(bytes[8..16].try_into().unwrap()), bulk[1]);
        assert_ne!(Stream::new(7, 4).next_u64(), bulk[0]);
        assert_ne!(Stream::new(8, 3).next_u64(), bulk[0]);
    }

    // The block normals against the plain reading of the method, written here as the loop before
    // the rejection masks: every candidate, then each rejected one finished in index order with
    // later draws of the same stream. The same bits for 10⁵ normals and for lengths that are not
    // multiples of 64 or 256.
    #[test]
    fn block_normals_finish_rejections_in_index_order() {
        let zig = &*ZIGGURAT;
        for n in [100_000, 4093, 70, 3] {
            let mut got = vec![0.0; n];
            standard_normal_block(&mut Stream::new(4, 6), &mut got);
            let mut rng = Stream::new(4, 6);
            let mut want = Vec::with_capacity(n);
            for start in (0..n).step_by(256) {
                let m = (n - start).min(256);
                let mut bytes = vec![0u8; 8 * m];
                rng.fill_bytes(&mut bytes);
                let words: Vec<u64> =
                    bytes.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().unwrap())).collect();
                let first = want.len();
                want.extend(words.iter().map(|&w| ziggurat_candidate(zig, w).0));
                for (j, &w) in words.iter().enumerate() {
                    if !ziggurat_candidate(zig, w).1 {
                        want[first + j] = ziggurat_from(w, &mut rng);
                    }
                }
            }
            assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "n = {n}");
        }
    }

    // The conversion of the top 53 bits against Rust's `as` (the signed shift and the integer
    // conversion): bit for bit at the ends of the range (±2⁵², 0, ±1) and for 10⁵ stream words;
    // then the candidates and rejection masks of 10⁴ words, portable against AVX2 (where the
    // CPU has it), and against the scalar `ziggurat_candidate`.
    #[test]
    fn vector_candidates_are_the_scalar_ones() {
        let direct = |w: u64| (w.cast_signed() >> 11) as f64;
        let mut words: Vec<u64> = [0u64, 1 << 11, u64::MAX, 1 << 63, (1 << 63) - 1, (1 << 63) | (1 << 11), 0x7ff]
            .into_iter()
            .chain({
                let mut r = Stream::new(12, 1);
                (0..100_000).map(move |_| r.next_u64())
            })
            .collect();
        for &w in &words {
            assert_eq!(signed_53_to_f64(w).to_bits(), direct(w).to_bits(), "{w:#x}");
        }
        words.truncate(10_240);
        let zig = &*ZIGGURAT;
        let mut want = vec![0.0; words.len()];
        let mut want_mask = vec![0u64; words.len() / 64];
        for (j, &w) in words.iter().enumerate() {
            let (x, inside) = ziggurat_candidate(zig, w);
            want[j] = x;
            want_mask[j / 64] |= u64::from(!inside) << (j % 64);
        }
        for isa in [Isa::Portable, Isa::Avx2] {
            let mut got = vec![0.0; words.len()];
            let mut mask = vec![0u64; words.len() / 64];
            let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
            candidates::<false>(isa, zig, &mut got, &bytes, &mut mask, (0.0, 1.0));
            assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "{isa:?}");
            assert_eq!(mask, want_mask, "{isa:?}");
        }
    }

    // The block normals against the candidates rebuilt from the first 256 64-bit words of the
    // stream (one bulk read) by the ziggurat formulas (layer = low 8 bits, uniform from the top 53
    // read as a signed integer): every accepted candidate is the block's value at its index, and
    // the rejected ones (about 1 %) are normals finished with later draws.
    #[test]
    fn block_normals_are_the_ziggurat_candidates() {
        let zig = &*ZIGGURAT;
        let mut words = Stream::new(5, 0);
        let mut block = vec![0.0; 256];
        standard_normal_block(&mut Stream::new(5, 0), &mut block);
        let mut rejected = 0;
        for &z in &block {
            let w = words.next_u64();
            let i = (w & 0xff) as usize;
            let u = (w.cast_signed() >> 11) as f64 / (1u64 << 52) as f64;
            let x = u * zig.x[i];
            if x.abs() < zig.x[i + 1] {
                assert_eq!(z, x);
            } else {
                rejected += 1;
            }
        }
        assert!(rejected > 0 && rejected < 15, "{rejected} rejected candidates of 256");
    }
}
