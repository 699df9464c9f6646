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

/// Lanes (independent generators) of a stream.
const LANES: usize = 2;
/// Outputs buffered for single draws: two steps of every lane.
const BUFFER: usize = 2 * LANES;

/// A random stream: two xoshiro256++ generators interleaved (output `j` of the stream is lane
/// `j mod 2`'s output `j div 2`), seeded from a ChaCha8 stream.
#[derive(Debug, Clone)]
pub struct Stream {
    /// `s[w][l]`: state word `w` of lane `l`.
    s: [[u64; LANES]; 4],
    /// Buffered outputs for [`TryRng::try_next_u64`].
    buf: [u64; BUFFER],
    /// Next unread output in `buf` (`BUFFER` when empty).
    next: usize,
}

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
        Self { s, buf: [0; BUFFER], next: BUFFER }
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

    /// Fills `out` with the stream's next outputs (whole steps; a partial last step discards its
    /// unused outputs). Leaves the single-draw buffer alone.
    pub fn fill_u64(&mut self, out: &mut [u64]) {
        let mut parts = out.chunks_exact_mut(LANES);
        for part in &mut parts {
            part.copy_from_slice(&self.step());
        }
        let rest = parts.into_remainder();
        if !rest.is_empty() {
            let v = self.step();
            rest.copy_from_slice(&v[..rest.len()]);
        }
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
            let (a, b) = (self.step(), self.step());
            self.buf[..LANES].copy_from_slice(&a);
            self.buf[LANES..].copy_from_slice(&b);
            self.next = 0;
        }
        let v = self.buf[self.next];
        self.next += 1;
        Ok(v)
    }

    /// Bytes of whole steps, little-endian (the bulk path of block sampling).
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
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
    const B: usize = 256;
    let zig = &*ZIGGURAT;
    let mut bytes = [0u8; 8 * B];
    let mut words = [0u64; B];
    for part in out.chunks_mut(B) {
        let n = part.len();
        rng.fill_bytes(&mut bytes[..8 * n]);
        for (w, b) in words.iter_mut().zip(bytes[..8 * n].chunks_exact(8)) {
            *w = <[u8; 8]>::try_from(b).map_or(0, u64::from_le_bytes);
        }
        let mut rejected = [0u64; B / 64];
        candidates(zig, part, &words, &mut rejected);
        for (k, &mask) in rejected.iter().enumerate() {
            let mut m = mask;
            while m != 0 {
                let j = 64 * k + m.trailing_zeros() as usize;
                m &= m - 1;
                part[j] = ziggurat_from(words[j], rng);
            }
        }
    }
}

/// The ziggurat's candidates of `words` into `part`, one each, and bit `j % 64` of
/// `rejected[j / 64]` set where candidate `j` lies outside its rectangle. (An AVX2 form of this
/// loop, with gathers for the two table lookups, measured no faster on the development machine's
/// AMD Zen 3, whose gathers are slow: docs/performance.md.)
fn candidates(zig: &Ziggurat, part: &mut [f64], words: &[u64], rejected: &mut [u64]) {
    for ((v64, w64), mask) in part.chunks_mut(64).zip(words.chunks(64)).zip(rejected.iter_mut()) {
        let mut m = 0u64;
        for (j, (v, &w)) in v64.iter_mut().zip(w64).enumerate() {
            let (x, inside) = ziggurat_candidate(zig, w);
            *v = x;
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
