//! # The tracer's sample generators
//!
//! Each camera sample draws its numbers from a [`PathSampler`] made from (pixel, sample
//! index, seed) alone, so a pixel stays a pure function of the scene, the pixel and the seed
//! whatever the thread count or tiling.
//!
//! `sobol` (the default): padded, Owen-scrambled Sobol' points, after Burley, "Practical
//! Hash-based Owen Scrambling", JCGT 9(4), 2020. Every draw of a path has a *slot*, named by
//! the path vertex it belongs to (the camera, then bounce 0, 1, ...) and its position among
//! that vertex's draws. A slot's values over a pixel's samples are the first two dimensions
//! of the Sobol' sequence (Sobol' 1967; dimension 1 is the van der Corput sequence, the
//! radical inverse in base 2, and dimension 2 has the direction numbers of the primitive
//! polynomial x + 1, every m_k = 1, the first entry of Joe and Kuo, "Constructing Sobol'
//! sequences with better two-dimensional projections", SIAM J. Sci. Comput. 30(5), 2008),
//! which together form a (0,2)-sequence in base 2: the first 2^m points put exactly one
//! point in every elementary interval of area 2^-m. Each slot gets its own nested uniform
//! (Owen) scramble of each coordinate and its own Owen shuffle of the sample index, both
//! hashed from (pixel, seed, slot) with Burley's Laine-Karras-style permutation (his
//! section 3, the constants of his listing 2). The scramble keeps the net property and makes
//! every point uniform on [0,1)^2; the shuffle sends the indices [0, 2^m) onto one aligned
//! block [k 2^m, (k+1) 2^m) for every m, and every such block of a (0,2)-sequence is itself a
//! net, so a pixel with 2^m samples holds a whole net in every slot. The shuffle also
//! decorrelates the slots of a sample from one another (without it, two slots' values would
//! share their leading bits).
//!
//! Slots are fixed per vertex ([`PathSampler::start_vertex`]): a path that draws more at one
//! bounce (a dispersive choice, a transmission lobe) does not shift the slots of the next
//! one, so the samples of a pixel stay aligned where they matter most.
//!
//! The first [`PREFILLED_SLOTS`] slots of a vertex can be computed ahead for many paths at
//! once, over SIMD lanes ([`VertexDraws`], `sampler/lanes.rs`), and handed to each path's
//! sampler, which returns them as the draws it would have made, bit for bit.
//!
//! `independent`: the per-sample PCG stream of `Rng::for_pixel_sample`; slots are ignored
//! and the draws are exactly those the tracer made before it had a choice.

mod lanes;

pub use lanes::{CameraDraws, VertexDraws};

use glam::Vec2;
use lustre_core::sampling::{mix64, Rng};
use lustre_core::scene::SamplerKind;

/// Slots of one vertex that [`VertexDraws`] computes ahead, over lanes of many paths: the
/// draws a Lambert or microfacet vertex makes (the light choice, the light point, the BSDF
/// sample, Russian roulette). Later slots are drawn one at a time.
pub const PREFILLED_SLOTS: usize = 4;

/// The random numbers of one camera sample's path.
#[derive(Clone, Debug)]
pub enum PathSampler {
    Independent(Rng),
    Sobol(SobolSampler),
}

impl PathSampler {
    /// The generator of sample `sample` of the pixel whose key is
    /// `Rng::pixel_key(x, y, seed)`, positioned at the camera's slots.
    #[inline]
    pub fn for_pixel_sample(kind: SamplerKind, key: u64, sample: u32) -> PathSampler {
        match kind {
            SamplerKind::Independent => {
                PathSampler::Independent(Rng::for_pixel_sample(key, sample))
            }
            SamplerKind::Sobol => PathSampler::Sobol(SobolSampler::new(key, sample)),
        }
    }

    /// The Sobol' generator of the sample whose index, bit-reversed, is `index_reversed`
    /// (as [`CameraDraws::draws8`] gives it) of the pixel whose key is `key`: the
    /// generator [`PathSampler::for_pixel_sample`] makes for that index.
    #[inline]
    pub(crate) fn sobol_at_reversed(key: u64, index_reversed: u32) -> PathSampler {
        PathSampler::Sobol(SobolSampler::from_reversed_index(key, index_reversed))
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        match self {
            PathSampler::Independent(rng) => rng.uniform(),
            PathSampler::Sobol(s) => s.uniform(),
        }
    }

    /// Uniform in [0, 1)^2; a Sobol' slot's pairs are stratified together.
    #[inline]
    pub fn uniform2(&mut self) -> Vec2 {
        match self {
            PathSampler::Independent(rng) => rng.uniform2(),
            PathSampler::Sobol(s) => s.uniform2(),
        }
    }

    /// Move to the first slot of path vertex `bounce` (0: the camera ray's hit).
    #[inline]
    pub fn start_vertex(&mut self, bounce: u32) {
        if let PathSampler::Sobol(s) = self {
            s.vertex = bounce + 1;
            s.draw = 0;
        }
    }

    /// Move past the camera's first slot, whose value was drawn ahead ([`CameraDraws`]):
    /// the next draw is the one after it, as if [`PathSampler::uniform2`] had been called.
    /// Only for a Sobol' sampler (an independent one has no slots to skip: it must draw).
    #[inline]
    pub(crate) fn skip_camera_draw(&mut self) {
        if let PathSampler::Sobol(s) = self {
            debug_assert!(s.vertex == 0 && s.draw == 0, "the camera's first slot");
            s.draw = 1;
        }
    }

    /// Hand the sampler the values of the first [`PREFILLED_SLOTS`] slots of path vertex
    /// `bounce`, computed ahead by [`VertexDraws`]; its draws there return them instead of
    /// computing them. They are the values it would compute, bit for bit (tested), so the
    /// path is the same either way.
    #[inline]
    pub(crate) fn set_prefilled(&mut self, bounce: u32, draws: &[Vec2; PREFILLED_SLOTS]) {
        if let PathSampler::Sobol(s) = self {
            s.prefilled_vertex = bounce + 1;
            s.prefilled = *draws;
        }
    }
}

/// Padded Owen-scrambled Sobol' draws of one sample of one pixel (see the module page).
#[derive(Clone, Debug)]
pub struct SobolSampler {
    key: u64,
    /// The sample index with its bits reversed, the order the index shuffle works in.
    index_reversed: u32,
    /// 0: the camera's draws; b + 1: those of path vertex b.
    vertex: u32,
    /// Draws made so far at this vertex.
    draw: u32,
    /// The vertex whose first slots `prefilled` holds (`u32::MAX`: none).
    prefilled_vertex: u32,
    prefilled: [Vec2; PREFILLED_SLOTS],
}

impl SobolSampler {
    pub fn new(pixel_key: u64, index: u32) -> SobolSampler {
        SobolSampler::from_reversed_index(pixel_key, index.reverse_bits())
    }

    /// [`SobolSampler::new`] from the index already bit-reversed.
    #[inline]
    fn from_reversed_index(pixel_key: u64, index_reversed: u32) -> SobolSampler {
        SobolSampler {
            key: pixel_key,
            index_reversed,
            vertex: 0,
            draw: 0,
            prefilled_vertex: u32::MAX,
            prefilled: [Vec2::ZERO; PREFILLED_SLOTS],
        }
    }

    /// The hash of the current slot, then the next slot.
    #[inline]
    fn next_slot(&mut self) -> u64 {
        let h = slot_hash(self.key, self.vertex, self.draw);
        self.draw += 1;
        h
    }

    /// The current slot's value if it was computed ahead, then the next slot.
    #[inline]
    fn take_prefilled(&mut self) -> Option<Vec2> {
        if self.vertex == self.prefilled_vertex && (self.draw as usize) < PREFILLED_SLOTS {
            let v = self.prefilled[self.draw as usize];
            self.draw += 1;
            Some(v)
        } else {
            None
        }
    }

    // The draws below are `owen_scramble(sobol_dimN(owen_scramble(index, ..)), ..)` with the
    // bit reversals that cancel left out: `owen_scramble` is reverse . laine_karras . reverse
    // and `sobol_dim0` is a reversal, so of the seven reversals of a pair three remain.

    #[inline]
    pub fn uniform(&mut self) -> f32 {
        // A 1D slot is the first coordinate of the 2D slot's pair.
        if let Some(v) = self.take_prefilled() {
            return v.x;
        }
        let h = self.next_slot();
        // sobol_dim0 of the shuffled index, i.e. the shuffled index reversed.
        let x0 = laine_karras(self.index_reversed, h as u32);
        to_unit(laine_karras(x0.reverse_bits(), (h >> 32) as u32).reverse_bits())
    }

    #[inline]
    pub fn uniform2(&mut self) -> Vec2 {
        if let Some(v) = self.take_prefilled() {
            return v;
        }
        let h = self.next_slot();
        let x0 = laine_karras(self.index_reversed, h as u32);
        let i = x0.reverse_bits();
        let h2 = mix64(h);
        let a = laine_karras(i, (h >> 32) as u32);
        let b = laine_karras(pascal_superset_sum(i), h2 as u32);
        // Both coordinates' final reversals as one 64-bit reversal (x86 has no bit-reverse
        // instruction, so each is a byte swap and three shift-mask steps): reversing
        // `b << 32 | a` puts a reversed in the high half and b reversed in the low one.
        let both = ((b as u64) << 32 | a as u64).reverse_bits();
        Vec2::new(to_unit((both >> 32) as u32), to_unit(both as u32))
    }
}

/// The hash of slot `draw` of vertex `vertex` (0: the camera) of the pixel whose key is
/// `key`: the scramble and shuffle seeds of that slot, the same for all the pixel's samples.
#[inline]
fn slot_hash(key: u64, vertex: u32, draw: u32) -> u64 {
    let slot = (vertex as u64) << 32 | draw as u64;
    mix64(key ^ mix64(slot ^ 0x5be0_cd19_137e_2179))
}

/// 24 high bits to a float: exactly representable, strictly below 1.
#[inline]
fn to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The first Sobol' dimension as 32 fraction bits: the base-2 radical inverse of `i`.
#[inline]
pub fn sobol_dim0(i: u32) -> u32 {
    lustre_core::sampling::radical_inverse_base2(i)
}

/// The second Sobol' dimension as 32 fraction bits: the XOR of the direction numbers of
/// `i`'s set bits, v_1 = 1/2 and v_k = v_{k-1} XOR v_{k-1}/2 (every m_k = 1).
///
/// Those direction numbers are the rows of Pascal's triangle mod 2: v_{j+1} has the fraction
/// bit 2^-(r+1) set exactly when the binomial coefficient C(j, r) is odd, which by Lucas'
/// theorem is when the bits of r are a subset of those of j. So fraction bit 2^-(r+1) of the
/// point is the XOR of the index bits j whose bit pattern contains r's: a superset sum over
/// the five bits of a bit position, five shift-mask-XOR steps instead of a loop over the
/// index's 32 bits (which scrambled indices fill). The tests check it against that loop.
#[inline]
pub fn sobol_dim1(i: u32) -> u32 {
    pascal_superset_sum(i).reverse_bits()
}

/// [`sobol_dim1`] before its final bit reversal: bit r is the XOR of the bits j of `i`
/// whose positions contain r's bits (j & r == r), i.e. fraction bit 2^-(r+1) of the point.
#[inline]
fn pascal_superset_sum(i: u32) -> u32 {
    let mut y = i;
    y ^= (y >> 1) & 0x5555_5555;
    y ^= (y >> 2) & 0x3333_3333;
    y ^= (y >> 4) & 0x0f0f_0f0f;
    y ^= (y >> 8) & 0x00ff_00ff;
    y ^ (y >> 16)
}

/// A nested uniform scramble of the bits of `x` (most significant first), keyed by `seed`:
/// each bit is flipped or not as a hash of the bits above it decides (Burley 2020, the
/// Laine-Karras permutation applied to the reversed bits).
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// Burley's Laine-Karras-style hash of `v`, keyed by `seed`: each step changes a bit only as
/// the bits below it decide (additions carry upward, and products with even constants only
/// move bits up), so on reversed bits it is a nested uniform scramble.
#[inline]
fn laine_karras(mut v: u32, seed: u32) -> u32 {
    v = v.wrapping_add(seed);
    v ^= v.wrapping_mul(0x6c50_b47c);
    v ^= v.wrapping_mul(0xb82f_1e52);
    v ^= v.wrapping_mul(0xc7af_e638);
    v ^= v.wrapping_mul(0x8d22_f6e6);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For 2^m points, every elementary interval [a 2^-j, (a+1) 2^-j) x [b 2^-(m-j),
    /// (b+1) 2^-(m-j)) holds exactly one point.
    fn is_02_net(points: &[(u32, u32)], m: u32) -> bool {
        (0..=m).all(|j| {
            let mut seen = vec![false; 1 << m];
            points.iter().all(|&(x, y)| {
                let cell = if j == 0 { 0 } else { (x >> (32 - j)) as usize } << (m - j)
                    | if m - j == 0 {
                        0
                    } else {
                        (y >> (32 - (m - j))) as usize
                    };
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    /// [`sobol_dim1`] as its definition: the XOR of the direction numbers of `i`'s set bits.
    fn sobol_dim1_by_direction_numbers(mut i: u32) -> u32 {
        let mut v = 1u32 << 31;
        let mut x = 0;
        while i != 0 {
            if i & 1 != 0 {
                x ^= v;
            }
            i >>= 1;
            v ^= v >> 1;
        }
        x
    }

    #[test]
    fn the_superset_sum_gives_the_direction_numbers_xor_bit_for_bit() {
        // Every index below 2^20, each single bit and pairs of bits (the direction numbers
        // themselves and their XORs), and scrambled indices that fill all 32 bits.
        for i in 0..1u32 << 20 {
            assert_eq!(
                sobol_dim1(i),
                sobol_dim1_by_direction_numbers(i),
                "index {i:#x}"
            );
        }
        for a in 0..32 {
            for b in 0..32 {
                let i = (1u32 << a) | (1u32 << b);
                assert_eq!(
                    sobol_dim1(i),
                    sobol_dim1_by_direction_numbers(i),
                    "index {i:#x}"
                );
            }
        }
        let mut rng = Rng::new(0x50b0_1d1e, 1);
        for _ in 0..1_000_000 {
            let i = rng.next_u32();
            assert_eq!(
                sobol_dim1(i),
                sobol_dim1_by_direction_numbers(i),
                "index {i:#x}"
            );
        }
        assert_eq!(
            sobol_dim1(u32::MAX),
            sobol_dim1_by_direction_numbers(u32::MAX)
        );
    }

    /// The sampler's draws are the composition its documentation names, bit for bit: the
    /// shuffled index, the Sobol' dimension, the per-slot scramble.
    #[test]
    fn draws_are_the_scrambled_sobol_points_of_the_shuffled_index() {
        let mut rng = Rng::new(7, 11);
        for _ in 0..2000 {
            let key = Rng::pixel_key(rng.next_u32() % 4096, rng.next_u32() % 4096, 5);
            let index = rng.next_u32() >> (rng.next_u32() % 32);
            let mut smp = SobolSampler::new(key, index);
            let mut slot = SobolSampler::new(key, index);
            for vertex in 0..4 {
                smp.vertex = vertex;
                smp.draw = 0;
                slot.vertex = vertex;
                slot.draw = 0;
                for _ in 0..3 {
                    let h = slot.next_slot();
                    let i = owen_scramble(index, h as u32);
                    let u = to_unit(owen_scramble(sobol_dim0(i), (h >> 32) as u32));
                    assert_eq!(smp.uniform().to_bits(), u.to_bits());
                    let h = slot.next_slot();
                    let i = owen_scramble(index, h as u32);
                    let v = Vec2::new(
                        to_unit(owen_scramble(sobol_dim0(i), (h >> 32) as u32)),
                        to_unit(owen_scramble(sobol_dim1(i), mix64(h) as u32)),
                    );
                    let w = smp.uniform2();
                    assert_eq!(
                        (w.x.to_bits(), w.y.to_bits()),
                        (v.x.to_bits(), v.y.to_bits())
                    );
                }
            }
        }
    }

    #[test]
    fn the_first_two_sobol_dimensions_are_a_02_sequence() {
        // The known start of the second dimension: 0, 1/2, 3/4, 1/4.
        let d1: Vec<u32> = (0..4).map(sobol_dim1).collect();
        assert_eq!(d1, [0, 1 << 31, 3 << 30, 1 << 30]);
        for m in 0..=10 {
            let pts: Vec<(u32, u32)> = (0..1u32 << m)
                .map(|i| (sobol_dim0(i), sobol_dim1(i)))
                .collect();
            assert!(is_02_net(&pts, m), "2^{m} unscrambled points");
        }
        // The check can fail: points 1..=4 are no net (points 2 and 4 both lie in
        // [0, 1/2) x [1/2, 1)).
        let shifted: Vec<(u32, u32)> = (1..5).map(|i| (sobol_dim0(i), sobol_dim1(i))).collect();
        assert!(!is_02_net(&shifted, 2));
    }

    #[test]
    fn scrambled_and_shuffled_pixels_are_02_nets_in_every_slot() {
        for m in [2, 4, 6, 8] {
            for (px, slot_draws) in [(0u64, 0u32), (77, 1), (12345, 5)] {
                let key = Rng::pixel_key(px as u32, 3, 9);
                // The pairs of one slot over the pixel's 2^m samples.
                for vertex in [None, Some(0), Some(4)] {
                    let pts: Vec<(u32, u32)> = (0..1u32 << m)
                        .map(|s| {
                            let mut smp = PathSampler::for_pixel_sample(SamplerKind::Sobol, key, s);
                            if let Some(b) = vertex {
                                smp.start_vertex(b);
                            }
                            for _ in 0..slot_draws {
                                smp.uniform();
                            }
                            let u = smp.uniform2();
                            assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
                            let bits = |v: f32| ((v * 16_777_216.0) as u32) << 8;
                            (bits(u.x), bits(u.y))
                        })
                        .collect();
                    assert!(
                        is_02_net(&pts, m),
                        "2^{m} samples, pixel {px}, slot {slot_draws}"
                    );
                }
            }
        }
    }

    #[test]
    fn one_dimensional_slots_are_stratified() {
        let key = Rng::pixel_key(5, 6, 7);
        for m in [3, 7] {
            let mut seen = vec![false; 1 << m];
            for s in 0..1u32 << m {
                let mut smp = PathSampler::for_pixel_sample(SamplerKind::Sobol, key, s);
                smp.start_vertex(2);
                let u = smp.uniform();
                assert!((0.0..1.0).contains(&u));
                let cell = (u * (1 << m) as f32) as usize;
                assert!(
                    !std::mem::replace(&mut seen[cell], true),
                    "2^{m}: two in one stratum"
                );
            }
        }
    }

    /// The shuffle sends 0..2^m onto one aligned block k 2^m..(k+1) 2^m (the bits above the
    /// m low ones are flipped alike for all), and any such block of a (0,2)-sequence is a net.
    #[test]
    fn the_owen_shuffle_maps_every_power_of_two_prefix_onto_an_aligned_block() {
        for seed in [0, 1, 0xdead_beef] {
            for m in [1, 5, 9] {
                let mut seen = vec![false; 1 << m];
                let block = owen_scramble(0, seed) >> m;
                for i in 0..1u32 << m {
                    let j = owen_scramble(i, seed);
                    assert_eq!(j >> m, block);
                    assert!(!std::mem::replace(
                        &mut seen[(j & ((1 << m) - 1)) as usize],
                        true
                    ));
                }
                let pts: Vec<(u32, u32)> = (0..1u32 << m)
                    .map(|i| owen_scramble(i, seed))
                    .map(|j| (sobol_dim0(j), sobol_dim1(j)))
                    .collect();
                assert!(is_02_net(&pts, m));
            }
        }
    }

    /// Different slots of one pixel look independent: the correlation of two slots' values
    /// over many samples is near zero, and their mean is 1/2.
    #[test]
    fn slots_are_decorrelated_and_uniform() {
        let key = Rng::pixel_key(1, 2, 3);
        let n = 4096;
        let (mut sa, mut sb, mut sab) = (0.0f64, 0.0f64, 0.0f64);
        for s in 0..n {
            let mut smp = PathSampler::for_pixel_sample(SamplerKind::Sobol, key, s);
            let a = smp.uniform() as f64;
            smp.start_vertex(0);
            let b = smp.uniform() as f64;
            sa += a;
            sb += b;
            sab += a * b;
        }
        let n = n as f64;
        let cov = sab / n - (sa / n) * (sb / n);
        assert!((sa / n - 0.5).abs() < 1e-3 && (sb / n - 0.5).abs() < 1e-3);
        // Independent uniforms: the covariance's standard error is 1/12/sqrt(n) = 1.3e-3.
        assert!(cov.abs() < 5e-3, "covariance {cov}");
    }

    #[test]
    fn the_independent_sampler_is_the_pcg_stream() {
        let key = Rng::pixel_key(4, 5, 6);
        let mut a = PathSampler::for_pixel_sample(SamplerKind::Independent, key, 3);
        let mut b = Rng::for_pixel_sample(key, 3);
        a.start_vertex(1);
        assert_eq!(a.uniform(), b.uniform());
        assert_eq!(a.uniform2(), b.uniform2());
    }
}
