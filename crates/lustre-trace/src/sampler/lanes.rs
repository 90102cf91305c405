//! Sobol' draws of many paths at once: the first [`PREFILLED_SLOTS`] slots of one vertex for
//! every path of a queue, computed over lanes of eight paths before the paths are shaded.
//!
//! A slot's draw is two parts. The slot's hash (two 64-bit mixes of the pixel key and the
//! slot, a third for the second coordinate's scramble) depends on the pixel and the slot
//! alone, not on the sample, so the paths of one pixel share it: the queue is in path order,
//! where a pixel's samples are neighbours, and the hashes are computed once per run of one
//! pixel's paths. What depends on the sample (the Owen shuffle of its index, the two
//! Sobol' dimensions and their scrambles: three Laine-Karras hashes, two bit reversals and
//! a superset sum, all on 32-bit integers) runs on eight paths at once, in one AVX2
//! register where the processor has AVX2 and in a lane loop elsewhere. Both compute
//! exactly what [`SobolSampler::uniform2`] computes (integer arithmetic, and a conversion to
//! float that is exact), tested bit for bit on random keys, indices and vertices.

use super::{
    laine_karras, mix64, pascal_superset_sum, slot_hash, to_unit, PathSampler, PREFILLED_SLOTS,
};
use crate::accel::SimdLevel;
use glam::Vec2;

const LANES: usize = 8;

/// What a slot's hash gives its draws: the index shuffle's seed and the two coordinates'
/// scramble seeds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct SlotSeeds {
    shuffle: u32,
    x: u32,
    y: u32,
}

impl SlotSeeds {
    #[inline]
    fn of(key: u64, vertex: u32, draw: u32) -> SlotSeeds {
        let h = slot_hash(key, vertex, draw);
        SlotSeeds {
            shuffle: h as u32,
            x: (h >> 32) as u32,
            y: mix64(h) as u32,
        }
    }
}

/// The draws of the first [`PREFILLED_SLOTS`] slots of one vertex for a queue of up to `N`
/// paths (`N` a multiple of eight), held structure-of-arrays so that each step of the draw
/// loads eight paths' integers at once. A fixed-size value: the batch schedule keeps one on
/// its stack. [`VertexDraws::push`] each path (until [`VertexDraws::is_full`]),
/// [`VertexDraws::compute`], then [`VertexDraws::draws`] in push order.
pub struct VertexDraws<const N: usize> {
    len: usize,
    index_reversed: [u32; N],
    /// Per slot: the index shuffle's seed and the two coordinates' scramble seeds, per path.
    seeds: [[[u32; N]; 3]; PREFILLED_SLOTS],
    /// Per slot: the two coordinates, per path.
    values: [[[f32; N]; 2]; PREFILLED_SLOTS],
    /// The pixel key and vertex of the last path pushed, and its slots' seeds.
    last: Option<(u64, u32)>,
    last_seeds: [SlotSeeds; PREFILLED_SLOTS],
}

impl<const N: usize> VertexDraws<N> {
    pub fn new() -> VertexDraws<N> {
        const { assert!(N.is_multiple_of(LANES), "a queue is whole lanes of eight") };
        VertexDraws {
            len: 0,
            index_reversed: [0; N],
            seeds: [[[0; N]; 3]; PREFILLED_SLOTS],
            values: [[[0.0; N]; 2]; PREFILLED_SLOTS],
            last: None,
            last_seeds: [SlotSeeds::default(); PREFILLED_SLOTS],
        }
    }

    /// Empty the queue (the seeds of the last pixel stay known).
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    pub fn is_full(&self) -> bool {
        self.len == N
    }

    /// Queue the draws of path vertex `bounce` of `sampler` (0: the camera ray's hit).
    /// Returns false, queueing nothing, for an independent sampler (whose draws have no
    /// slots) or a full queue.
    #[inline]
    pub fn push(&mut self, sampler: &PathSampler, bounce: u32) -> bool {
        let PathSampler::Sobol(s) = sampler else {
            return false;
        };
        if self.len == N {
            return false;
        }
        let vertex = bounce + 1;
        if self.last != Some((s.key, vertex)) {
            for (d, seeds) in self.last_seeds.iter_mut().enumerate() {
                *seeds = SlotSeeds::of(s.key, vertex, d as u32);
            }
            self.last = Some((s.key, vertex));
        }
        let k = self.len;
        self.index_reversed[k] = s.index_reversed;
        for (slot, seeds) in self.seeds.iter_mut().zip(&self.last_seeds) {
            slot[0][k] = seeds.shuffle;
            slot[1][k] = seeds.x;
            slot[2][k] = seeds.y;
        }
        self.len += 1;
        true
    }

    /// The queued paths' draws, eight paths at a time, at `simd` (the accelerator's level;
    /// every level gives the same bits).
    pub fn compute(&mut self, simd: SimdLevel) {
        for start in (0..self.len).step_by(LANES) {
            let lanes = start..start + LANES;
            let index = lanes_of(&self.index_reversed, start);
            for (seeds, values) in self.seeds.iter().zip(self.values.iter_mut()) {
                let (x, y) = draw8(
                    simd,
                    index,
                    lanes_of(&seeds[0], start),
                    lanes_of(&seeds[1], start),
                    lanes_of(&seeds[2], start),
                );
                values[0][lanes.clone()].copy_from_slice(&x);
                values[1][lanes.clone()].copy_from_slice(&y);
            }
        }
    }

    /// The draws of the `k`-th queued path, slot by slot.
    #[inline]
    pub fn draws(&self, k: usize) -> [Vec2; PREFILLED_SLOTS] {
        std::array::from_fn(|d| Vec2::new(self.values[d][0][k], self.values[d][1][k]))
    }
}

impl<const N: usize> Default for VertexDraws<N> {
    fn default() -> Self {
        VertexDraws::new()
    }
}

/// The camera's first slot (the film position: vertex 0, draw 0) of one pixel's samples,
/// eight sample indices at a time. The slot's seeds depend on the pixel alone, so they are
/// hashed once per pixel; each group of eight runs the sample-dependent part of the draw in
/// lanes (`draw8`), the same bits as each sample's own
/// [`SobolSampler::uniform2`](crate::sampler::SobolSampler::uniform2) (tested).
pub struct CameraDraws {
    seeds: SlotSeeds,
}

impl CameraDraws {
    /// The camera slot of the pixel whose key is `key` (`Rng::pixel_key`).
    #[inline]
    pub fn new(key: u64) -> CameraDraws {
        CameraDraws {
            seeds: SlotSeeds::of(key, 0, 0),
        }
    }

    /// The first draws of samples `first..first + 8` (`first` a multiple of eight), at
    /// `simd`, with the samples' indices bit-reversed (what their samplers start from:
    /// `PathSampler::sobol_at_reversed`).
    #[inline]
    pub fn draws8(&self, simd: SimdLevel, first: u32) -> ([Vec2; LANES], [u32; LANES]) {
        debug_assert!(first.is_multiple_of(LANES as u32));
        // first + l is first | l (the low three bits of `first` are clear), so its reversal
        // is first's reversal with l's three bits reversed into the top: one reversal for
        // the eight.
        let high = first.reverse_bits();
        let index: [u32; LANES] = std::array::from_fn(|l| high | (l as u32).reverse_bits());
        let (x, y) = draw8(
            simd,
            &index,
            &[self.seeds.shuffle; LANES],
            &[self.seeds.x; LANES],
            &[self.seeds.y; LANES],
        );
        (std::array::from_fn(|l| Vec2::new(x[l], y[l])), index)
    }
}

/// Lanes `start..start + 8` of a queue array.
#[inline]
fn lanes_of<const N: usize>(a: &[u32; N], start: usize) -> &[u32; LANES] {
    a[start..start + LANES].try_into().expect("eight lanes")
}

/// Eight lanes' 2D draws, at `simd`.
#[inline]
fn draw8(
    simd: SimdLevel,
    index_reversed: &[u32; LANES],
    shuffle: &[u32; LANES],
    sx: &[u32; LANES],
    sy: &[u32; LANES],
) -> ([f32; LANES], [f32; LANES]) {
    #[cfg(target_arch = "x86_64")]
    match simd {
        // SAFETY: the level is `SimdLevel::detect`'s, which found AVX2.
        SimdLevel::Avx2 | SimdLevel::Avx512 => unsafe {
            return avx2::draw8(index_reversed, shuffle, sx, sy);
        },
        SimdLevel::Baseline => {}
    }
    let _ = simd;
    draw8_portable(index_reversed, shuffle, sx, sy)
}

/// The lane loop: [`SobolSampler::uniform2`]'s steps for each lane.
fn draw8_portable(
    index_reversed: &[u32; LANES],
    shuffle: &[u32; LANES],
    sx: &[u32; LANES],
    sy: &[u32; LANES],
) -> ([f32; LANES], [f32; LANES]) {
    let mut x = [0.0; LANES];
    let mut y = [0.0; LANES];
    for l in 0..LANES {
        let i = laine_karras(index_reversed[l], shuffle[l]).reverse_bits();
        x[l] = to_unit(laine_karras(i, sx[l]).reverse_bits());
        y[l] = to_unit(laine_karras(pascal_superset_sum(i), sy[l]).reverse_bits());
    }
    (x, y)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::LANES;
    use std::arch::x86_64::*;

    /// The Laine-Karras hash of eight lanes (see `super::laine_karras`): 32-bit wrapping
    /// products are `vpmulld`'s low halves.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn laine_karras(v: __m256i, seed: __m256i) -> __m256i {
        let mut v = _mm256_add_epi32(v, seed);
        for c in [0x6c50_b47cu32, 0xb82f_1e52, 0xc7af_e638, 0x8d22_f6e6] {
            v = _mm256_xor_si256(v, _mm256_mullo_epi32(v, _mm256_set1_epi32(c as i32)));
        }
        v
    }

    /// Each lane's 32 bits reversed: the bytes reversed by a shuffle, then each byte's bits
    /// through a 16-entry table of reversed nibbles.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn reverse_bits(v: __m256i) -> __m256i {
        let bytes = _mm256_setr_epi8(
            3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10,
            9, 8, 15, 14, 13, 12,
        );
        // rev4[n] is n's four bits reversed; as the high nibble, shifted up by four.
        let rev4_low = _mm256_setr_epi8(
            0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15, 0, 8, 4, 12, 2, 10, 6, 14, 1, 9,
            5, 13, 3, 11, 7, 15,
        );
        let rev4_high = _mm256_slli_epi16(rev4_low, 4);
        let nibble = _mm256_set1_epi8(0x0f);
        let v = _mm256_shuffle_epi8(v, bytes);
        let low = _mm256_and_si256(v, nibble);
        let high = _mm256_and_si256(_mm256_srli_epi16(v, 4), nibble);
        _mm256_or_si256(
            _mm256_shuffle_epi8(rev4_high, low),
            _mm256_shuffle_epi8(rev4_low, high),
        )
    }

    /// `super::pascal_superset_sum` on eight lanes.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn pascal_superset_sum(i: __m256i) -> __m256i {
        let mut y = i;
        y = _mm256_xor_si256(
            y,
            _mm256_and_si256(_mm256_srli_epi32(y, 1), _mm256_set1_epi32(0x5555_5555)),
        );
        y = _mm256_xor_si256(
            y,
            _mm256_and_si256(_mm256_srli_epi32(y, 2), _mm256_set1_epi32(0x3333_3333)),
        );
        y = _mm256_xor_si256(
            y,
            _mm256_and_si256(_mm256_srli_epi32(y, 4), _mm256_set1_epi32(0x0f0f_0f0f)),
        );
        y = _mm256_xor_si256(
            y,
            _mm256_and_si256(_mm256_srli_epi32(y, 8), _mm256_set1_epi32(0x00ff_00ff)),
        );
        _mm256_xor_si256(y, _mm256_srli_epi32(y, 16))
    }

    /// `super::draw8_portable` in one AVX2 register per quantity.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn draw8(
        index_reversed: &[u32; LANES],
        shuffle: &[u32; LANES],
        sx: &[u32; LANES],
        sy: &[u32; LANES],
    ) -> ([f32; LANES], [f32; LANES]) {
        let load = |a: &[u32; LANES]| _mm256_loadu_si256(a.as_ptr().cast());
        // `super::to_unit`: the 24 high bits, converted exactly, times 2^-24 (exact).
        let to_unit = |v: __m256i| {
            _mm256_mul_ps(
                _mm256_cvtepi32_ps(_mm256_srli_epi32(v, 8)),
                _mm256_set1_ps(1.0 / 16_777_216.0),
            )
        };
        let i = reverse_bits(laine_karras(load(index_reversed), load(shuffle)));
        let x = to_unit(reverse_bits(laine_karras(i, load(sx))));
        let y = to_unit(reverse_bits(laine_karras(pascal_superset_sum(i), load(sy))));
        let mut out = ([0.0; LANES], [0.0; LANES]);
        _mm256_storeu_ps(out.0.as_mut_ptr(), x);
        _mm256_storeu_ps(out.1.as_mut_ptr(), y);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::SobolSampler;
    use lustre_core::sampling::Rng;
    use lustre_core::scene::SamplerKind;

    fn levels() -> Vec<SimdLevel> {
        let top = SimdLevel::detect();
        let mut v = vec![SimdLevel::Baseline];
        if top != SimdLevel::Baseline {
            v.push(SimdLevel::Avx2);
        }
        v
    }

    /// The camera slot drawn in lanes is each sample's own first draw, bit for bit, and a
    /// sampler moved past it draws next what the sampler that drew it draws next.
    #[test]
    fn camera_draws_are_each_samples_first_draw_bit_for_bit() {
        let mut rng = Rng::new(0xca3e, 24);
        for level in levels() {
            for _ in 0..200 {
                let key = Rng::pixel_key(rng.next_u32() % 4096, rng.next_u32() % 4096, 7);
                let camera = CameraDraws::new(key);
                // Small indices (a pixel's first samples) and ones of every bit width.
                let first = match rng.next_u32() % 3 {
                    0 => 8 * (rng.next_u32() % 64),
                    1 => (rng.next_u32() >> (rng.next_u32() % 32)) & !7,
                    _ => u32::MAX - 7,
                };
                let (got, reversed) = camera.draws8(level, first);
                for (l, g) in got.iter().enumerate() {
                    let index = first + l as u32;
                    assert_eq!(reversed[l], index.reverse_bits());
                    let mut own = PathSampler::for_pixel_sample(SamplerKind::Sobol, key, index);
                    let want = own.uniform2();
                    assert_eq!(
                        (g.x.to_bits(), g.y.to_bits()),
                        (want.x.to_bits(), want.y.to_bits()),
                        "{level:?}, index {index}"
                    );
                    let mut skipped = PathSampler::sobol_at_reversed(key, reversed[l]);
                    skipped.skip_camera_draw();
                    assert_eq!(skipped.uniform().to_bits(), own.uniform().to_bits());
                    assert_eq!(skipped.uniform2(), own.uniform2());
                }
            }
        }
    }

    /// Every lane level gives each queued path the values its own sampler draws at that
    /// vertex, bit for bit: random keys, indices (all bit widths) and vertices, queues of
    /// any length (part-filled last lanes) and runs of one pixel's samples.
    #[test]
    fn lane_draws_are_the_one_path_draws_bit_for_bit() {
        let mut rng = Rng::new(0x5eed, 24);
        for level in levels() {
            for round in 0..300 {
                let n = (rng.next_u32() % 64) as usize + 1;
                let mut samplers = Vec::new();
                let mut bounces = Vec::new();
                let mut key = Rng::pixel_key(rng.next_u32() % 4096, rng.next_u32() % 4096, 3);
                let bounce = rng.next_u32() % 12;
                for k in 0..n {
                    // Runs of one pixel, as in a wave; some entries at another vertex.
                    if rng.next_u32().is_multiple_of(5) {
                        key = Rng::pixel_key(rng.next_u32(), rng.next_u32(), round);
                    }
                    let index = match k % 3 {
                        0 => k as u32,
                        1 => rng.next_u32() >> (rng.next_u32() % 32),
                        _ => rng.next_u32(),
                    };
                    let b = if rng.next_u32().is_multiple_of(7) {
                        rng.next_u32() % 1000
                    } else {
                        bounce
                    };
                    samplers.push(PathSampler::Sobol(SobolSampler::new(key, index)));
                    bounces.push(b);
                }
                let mut draws = VertexDraws::<64>::new();
                for (s, &b) in samplers.iter().zip(&bounces) {
                    assert!(draws.push(s, b));
                }
                assert_eq!(draws.is_full(), n == 64);
                draws.compute(level);
                for (k, (s, &b)) in samplers.iter().zip(&bounces).enumerate() {
                    // The one-path draws: 2D for each slot, and 1D (the pair's first value).
                    let mut two = s.clone();
                    let mut one = s.clone();
                    two.start_vertex(b);
                    one.start_vertex(b);
                    for d in 0..PREFILLED_SLOTS {
                        let want = two.uniform2();
                        let got = draws.draws(k)[d];
                        assert_eq!(
                            (got.x.to_bits(), got.y.to_bits()),
                            (want.x.to_bits(), want.y.to_bits()),
                            "{level:?}, path {k}, slot {d}"
                        );
                        assert_eq!(one.uniform().to_bits(), got.x.to_bits());
                    }
                    // A sampler handed the draws returns them, then computes the rest.
                    let mut pre = s.clone();
                    pre.set_prefilled(b, &draws.draws(k));
                    pre.start_vertex(b);
                    let mut plain = s.clone();
                    plain.start_vertex(b);
                    for d in 0..PREFILLED_SLOTS + 3 {
                        if d.is_multiple_of(2) {
                            assert_eq!(pre.uniform().to_bits(), plain.uniform().to_bits());
                        } else {
                            assert_eq!(pre.uniform2(), plain.uniform2());
                        }
                    }
                    // At another vertex the handed draws are not used.
                    pre.start_vertex(b + 1);
                    plain.start_vertex(b + 1);
                    assert_eq!(pre.uniform2(), plain.uniform2());
                }
            }
        }
    }

    #[test]
    fn the_avx2_bit_reversal_and_superset_sum_match_the_scalar_ones() {
        if SimdLevel::detect() == SimdLevel::Baseline {
            return;
        }
        let mut rng = Rng::new(99, 1);
        for _ in 0..20_000 {
            let index: [u32; LANES] = std::array::from_fn(|_| rng.next_u32());
            let seeds: [[u32; LANES]; 3] =
                std::array::from_fn(|_| std::array::from_fn(|_| rng.next_u32()));
            // SAFETY: AVX2 was detected above.
            let got = unsafe { avx2::draw8(&index, &seeds[0], &seeds[1], &seeds[2]) };
            let want = draw8_portable(&index, &seeds[0], &seeds[1], &seeds[2]);
            let bits = |a: [f32; LANES]| a.map(f32::to_bits);
            assert_eq!((bits(got.0), bits(got.1)), (bits(want.0), bits(want.1)));
        }
    }

    #[test]
    fn an_independent_sampler_or_a_full_queue_queues_nothing() {
        let mut draws = VertexDraws::<8>::new();
        let s = PathSampler::for_pixel_sample(SamplerKind::Independent, 5, 1);
        assert!(!draws.push(&s, 0));
        let s = PathSampler::for_pixel_sample(SamplerKind::Sobol, 5, 1);
        for _ in 0..8 {
            assert!(draws.push(&s, 0));
        }
        assert!(draws.is_full() && !draws.push(&s, 0));
    }
}
