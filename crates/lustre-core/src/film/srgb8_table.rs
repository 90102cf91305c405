//! The 8-bit sRGB encoding of a display value in [0, 1] by table lookup, with the bytes of
//! [`encode_srgb8`], whose `powf` is most of what encoding a pixel costs.
//!
//! `encode_srgb8` never decreases as its argument grows, so it is a step function of 255
//! steps: code k for x in [t_k, t_(k+1)). The table holds the thresholds t_1 .. t_255, each
//! found once by bisection over the f32 bit patterns with `encode_srgb8` itself, and, per
//! bucket of 2^17 consecutive bit patterns (a 1/64 octave), the code of the bucket's first
//! value; a value's code is its bucket's, stepped past the thresholds that lie in the bucket
//! at or below the value (at most two, checked when the table is made: the curve gains at
//! most about 1.3 codes over a bucket, the one starting at 0.5). That it gives
//! `encode_srgb8`'s bytes for every f32 rests on `encode_srgb8` being monotone, which the
//! tests check around every threshold and over a sweep of the whole range, and an ignored
//! test checks for every f32 in [0, 1].

use super::encode_srgb8;
use std::sync::OnceLock;

/// Bit patterns per bucket, as a shift.
const BUCKET_SHIFT: u32 = 17;
/// The bit pattern of 1.0.
const ONE_BITS: u32 = 0x3F80_0000;

pub struct Srgb8Table {
    /// `thresholds[k]`: the smallest f32 whose code is k or more (k = 1 ..= 255);
    /// `thresholds[0]` is 0, `thresholds[256]` and `thresholds[257]` +infinity (no code
    /// above 255; two so that two steps from any code stay inside the array).
    thresholds: [f32; 258],
    /// Per bucket of bit patterns below 1.0: the code of its first value.
    buckets: Vec<u8>,
}

impl Srgb8Table {
    /// The table, made on first use (about 8,000 encodings).
    pub fn get() -> &'static Srgb8Table {
        static TABLE: OnceLock<Srgb8Table> = OnceLock::new();
        TABLE.get_or_init(Srgb8Table::new)
    }

    fn new() -> Srgb8Table {
        let code = |bits: u32| encode_srgb8(f32::from_bits(bits));
        let mut thresholds = [0.0f32; 258];
        thresholds[256] = f32::INFINITY;
        thresholds[257] = f32::INFINITY;
        for (k, t) in thresholds.iter_mut().enumerate().take(256).skip(1) {
            // code(lo) < k <= code(hi) throughout.
            let (mut lo, mut hi) = (0u32, ONE_BITS);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if code(mid) as usize >= k {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            *t = f32::from_bits(hi);
        }
        let buckets: Vec<u8> = (0..ONE_BITS >> BUCKET_SHIFT)
            .map(|b| code(b << BUCKET_SHIFT))
            .collect();
        // `encode` takes two steps at most: no bucket holds more than two thresholds.
        let mut per_bucket = vec![0u8; buckets.len()];
        for t in &thresholds[1..256] {
            per_bucket[(t.to_bits() >> BUCKET_SHIFT) as usize] += 1;
        }
        assert!(
            per_bucket.iter().all(|&n| n <= 2),
            "sRGB table buckets too coarse"
        );
        Srgb8Table {
            thresholds,
            buckets,
        }
    }

    /// `encode_srgb8(x)` for any f32 `x` (it clamps to [0, 1]; NaN gives 0).
    #[inline]
    pub fn encode(&self, x: f32) -> u8 {
        // On the bits: the float tests compile to a classification of the value.
        let bits = x.to_bits();
        if bits.wrapping_sub(1) >= ONE_BITS - 1 {
            // Not in (0, 1): code 255 from 1 to +infinity, else (zero, below zero, NaN) 0,
            // as encode_srgb8 gives.
            return if (ONE_BITS..=f32::INFINITY.to_bits()).contains(&bits) {
                255
            } else {
                0
            };
        }
        let code = self.buckets[(x.to_bits() >> BUCKET_SHIFT) as usize] as usize;
        // At most two thresholds in a bucket (see `new`): two steps, without branches.
        let code = code + (x >= self.thresholds[code + 1]) as usize;
        let code = code + (x >= self.thresholds[code + 1]) as usize;
        code as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(table: &Srgb8Table, bits: u32) {
        let x = f32::from_bits(bits);
        assert_eq!(table.encode(x), encode_srgb8(x), "{x:e} ({bits:#x})");
    }

    #[test]
    fn the_table_gives_encode_srgb8_around_every_threshold() {
        let table = Srgb8Table::get();
        for t in &table.thresholds[1..256] {
            let bits = t.to_bits();
            for b in bits.saturating_sub(4096)..=(bits + 4096).min(ONE_BITS) {
                check(table, b);
            }
        }
    }

    #[test]
    fn the_table_gives_encode_srgb8_over_a_sweep_of_the_range() {
        let table = Srgb8Table::get();
        for bits in (0..=ONE_BITS).step_by(97) {
            check(table, bits);
        }
        for x in [
            0.0,
            -0.0,
            -1.0,
            1.0,
            1.5,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            0.003_130_8,
            0.5,
            1.0 - f32::EPSILON / 2.0,
        ] {
            assert_eq!(table.encode(x), encode_srgb8(x), "{x:e}");
        }
    }

    /// Every f32 in [0, 1] (about 1.07e9 of them; some seconds in a release build:
    /// `cargo test --release -p lustre-core --lib srgb8_table -- --ignored`).
    #[test]
    #[ignore]
    fn the_table_gives_encode_srgb8_for_every_f32_in_the_unit_interval() {
        let table = Srgb8Table::get();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u32;
        let wrong: usize = std::thread::scope(|scope| {
            let workers: Vec<_> = (0..threads)
                .map(|t| {
                    scope.spawn(move || {
                        (t..=ONE_BITS)
                            .step_by(threads as usize)
                            .filter(|&b| {
                                let x = f32::from_bits(b);
                                table.encode(x) != encode_srgb8(x)
                            })
                            .count()
                    })
                })
                .collect();
            workers.into_iter().map(|w| w.join().unwrap()).sum()
        });
        assert_eq!(wrong, 0);
    }
}
