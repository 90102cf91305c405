use super::*;

#[test]
fn the_masked_repeat_wraps_as_the_wrap_mode_does() {
    for n in [1, 2, 3, 4, 5, 8, 512, 640] {
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            for i in -3000..3000 {
                assert_eq!(wrapped(wrap, i, n), wrap.index(i, n), "{wrap:?} {i} {n}");
            }
            for i in [i64::MIN / 4, -(1 << 40) - 3, (1 << 40) + 5, i64::MAX / 4] {
                assert_eq!(wrapped(wrap, i, n), wrap.index(i, n), "{wrap:?} {i} {n}");
            }
        }
    }
}

fn ramp(w: usize, h: usize) -> MipMap {
    // Texel (x, y) holds (x, y, 1): bilinear interpolation reproduces a linear function.
    let t = (0..h)
        .flat_map(|y| (0..w).map(move |x| [x as f32, y as f32, 1.0]))
        .collect();
    MipMap::build(w, h, t)
}

#[test]
fn bilinear_reproduces_a_linear_ramp_between_texel_centres() {
    let m = ramp(8, 4);
    // u = (x + 0.5) / 8 maps texel centre x; between centres the value is linear.
    for &(u, v) in &[(0.3f32, 0.4f32), (0.5, 0.5), (0.0625, 0.125), (0.81, 0.6)] {
        let got = m.level(0).bilinear_channels::<3>(u, v, Wrap::Clamp);
        let want_x = (u as f64 * 8.0 - 0.5).clamp(0.0, 7.0);
        let want_y = (v as f64 * 4.0 - 0.5).clamp(0.0, 3.0);
        assert!((got[0] - want_x).abs() < 1e-5, "{got:?} {want_x}");
        assert!((got[1] - want_y).abs() < 1e-5, "{got:?} {want_y}");
        assert_eq!(got[2], 1.0);
    }
}

#[test]
fn a_uniform_image_is_exact_on_every_level_and_lookup() {
    let v = 0.123_456_79f32;
    for (w, h) in [(7, 5), (16, 16), (1, 9), (3, 1)] {
        let m = MipMap::build(w, h, vec![[v, 2.0 * v, 0.3]; w * h]);
        let last = m.level(m.level_count() - 1);
        assert_eq!((last.width, last.height), (1, 1));
        for l in (0..m.level_count()).map(|i| m.level(i)) {
            assert!(l.texels.iter().all(|t| *t == [v, 2.0 * v, 0.3]));
        }
        for (i, wrap) in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror]
            .into_iter()
            .enumerate()
        {
            let u = 0.37 + i as f32 * 1.1;
            let got = m.trilinear_channels::<3>(u, -0.8, [0.2, 0.0], [0.0, 0.05], wrap);
            assert_eq!(got, [v as f64, (2.0 * v) as f64, 0.3f32 as f64]);
        }
    }
}

#[test]
fn uniform_lookups_return_the_texel_bits() {
    // Every bilinear and trilinear lookup of a uniform pyramid, at any coordinates and
    // footprint and in every wrap mode, is the texel `uniform` reports, bit for bit.
    for v in [0.3f32, 0.0, 1.0e-40, 7.5e37, -2.5, 1.0 / 3.0] {
        for (w, h) in [(7, 5), (16, 16), (1, 1), (3, 1), (512, 2)] {
            let texel = [v, 0.5 * v + 0.25, 0.125];
            for m in [
                MipMap::build(w, h, vec![texel; w * h]),
                MipMap::single(w, h, vec![texel; w * h]),
            ] {
                let got = m.uniform().expect("a uniform pyramid");
                assert_eq!(got.map(f32::to_bits), texel.map(f32::to_bits));
                let want = texel.map(|c| (c as f64).to_bits());
                for i in 0..300 {
                    let (u, v) = (i as f32 * 0.0731 - 7.0, i as f32 * -0.0417 + 3.0);
                    let d = [0.001 * (i % 37) as f32, 0.0002 * (i % 11) as f32];
                    let d2 = [0.0, 0.003 * (i % 29) as f32];
                    for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                        let tri = m.trilinear_channels::<3>(u, v, d, d2, wrap);
                        let bi = m.level(0).bilinear_channels::<3>(u, v, wrap);
                        assert_eq!(tri.map(f64::to_bits), want, "{v} {w}x{h} {i}");
                        assert_eq!(bi.map(f64::to_bits), want, "{v} {w}x{h} {i}");
                    }
                }
            }
        }
    }
    // Not uniform: two texels differ (on level 0, or only on a coarser level, where a
    // box of huge values overflows), a channel is -0 or not finite.
    let mut two = vec![[0.5f32; 3]; 64];
    two[63][1] = 0.25;
    assert_eq!(MipMap::build(8, 8, two).uniform(), None);
    assert_eq!(MipMap::build(2, 2, vec![[3.0e38; 3]; 4]).uniform(), None);
    assert_eq!(
        MipMap::single(2, 2, vec![[3.0e38; 3]; 4]).uniform(),
        Some([3.0e38; 3])
    );
    assert_eq!(
        MipMap::build(4, 4, vec![[0.5, -0.0, 0.5]; 16]).uniform(),
        None
    );
    assert_eq!(MipMap::build(4, 4, vec![[f32::NAN; 3]; 16]).uniform(), None);
    assert_eq!(
        MipMap::build(4, 4, vec![[f32::INFINITY; 3]; 16]).uniform(),
        None
    );
}

/// A bilinear read written plainly: every tap through `Wrap::index`, the float floor.
fn plain_bilinear(l: &Level, u: f32, v: f32, wrap: Wrap) -> [f64; 3] {
    let finite = |c: f32| if c.is_finite() { c as f64 } else { 0.0 };
    let x = (finite(u) * l.width as f64 - 0.5).clamp(-1e15, 1e15);
    let y = (finite(v) * l.height as f64 - 0.5).clamp(-1e15, 1e15);
    let (fx, fy) = (x.floor(), y.floor());
    let (tx, ty) = (x - fx, y - fy);
    let (x0, y0) = (fx as i64, fy as i64);
    let tap = |i: i64, j: i64| l.texels[wrap.index(j, l.height) * l.width + wrap.index(i, l.width)];
    let (a, b, c, d) = (
        tap(x0, y0),
        tap(x0 + 1, y0),
        tap(x0, y0 + 1),
        tap(x0 + 1, y0 + 1),
    );
    std::array::from_fn(|k| {
        let top = lerp(a[k] as f64, b[k] as f64, tx);
        let bottom = lerp(c[k] as f64, d[k] as f64, tx);
        lerp(top, bottom, ty)
    })
}

#[test]
fn the_two_levels_read_side_by_side_give_the_plain_reads_bits() {
    // A trilinear lookup's two bilinear reads, computed together, against each level
    // read plainly and blended, bit for bit, on images of random texels (powers of two
    // and not, thin ones), in every wrap mode, inside and across the edges, at footprints
    // from under a texel to the whole image; and the one-level read likewise.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    for (w, h) in [(64, 64), (37, 20), (1, 5), (3, 1), (16, 8)] {
        let texels = (0..w * h).map(|_| [next(), next(), next()]).collect();
        let m = MipMap::build(w, h, texels);
        for i in 0..2000 {
            let (u, v) = (next() * 5.0 - 2.0, next() * 5.0 - 2.0);
            let scale = [1e-4, 1e-2, 0.1, 0.7][i % 4];
            let d = [next() * scale, next() * scale];
            let d2 = [next() * scale, -next() * scale];
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                let (l0, t) = m.level_of_detail(d, d2);
                let a = plain_bilinear(&m.level(l0), u, v, wrap);
                let want = match (l0 + 1 < m.level_count()).then(|| m.level(l0 + 1)) {
                    Some(next) if t != 0.0 => {
                        let b = plain_bilinear(&next, u, v, wrap);
                        std::array::from_fn(|k| lerp(a[k], b[k], t))
                    }
                    _ => a,
                };
                let got = m.trilinear_channels::<3>(u, v, d, d2, wrap);
                let scalar = m.trilinear_channels::<1>(u, v, d, d2, wrap);
                let one = m.level(0).bilinear_channels::<3>(u, v, wrap);
                let plain_one = plain_bilinear(&m.level(0), u, v, wrap);
                let bits = |x: [f64; 3]| x.map(f64::to_bits);
                assert_eq!(bits(got), bits(want), "{w}x{h} {i} {wrap:?}");
                assert_eq!(scalar[0].to_bits(), want[0].to_bits(), "{w}x{h} {i}");
                assert_eq!(bits(one), bits(plain_one), "{w}x{h} {i} {wrap:?}");
            }
        }
    }
}

#[test]
fn the_level_of_detail_log2_is_libm_s_to_4_ulp() {
    // Log-uniform x over (1, 2^30] (footprints up to 2^15 texels, past any pyramid's
    // top) and the neighbourhoods of powers of two and of sqrt 2's mantissa: within
    // 4 * 2^-52 max(1, |log2 x|) of libm's log2 (measured: 2.75, at most 3.6e-15),
    // exact at powers of two, never below the previous x's value (monotone, so levels
    // never swap).
    let mut state = 0x853c_49e6_748f_ea9bu64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut worst, mut worst_ulps) = (0.0f64, 0.0f64);
    let mut err = |got: f64, x: f64| {
        let want = x.log2();
        let ulp = f64::EPSILON * want.abs().max(1.0);
        worst = worst.max((got - want).abs());
        worst_ulps = worst_ulps.max((got - want).abs() / ulp);
    };
    for _ in 0..1_000_000 {
        let x = 2f64.powf(30.0 * next());
        if x > 1.0 {
            err(lod_log2(x), x);
        }
    }
    for e in 0..30 {
        let p = 2f64.powi(e);
        assert_eq!(lod_log2(p), e as f64);
        let mut x = p * std::f64::consts::SQRT_2;
        for _ in 0..2000 {
            let (a, b) = (lod_log2(x), lod_log2(f64::from_bits(x.to_bits() + 1)));
            assert!(b >= a, "{x}");
            err(a, x);
            x = f64::from_bits(x.to_bits() - 1);
        }
        let mut x = p;
        for _ in 0..2000 {
            x = f64::from_bits(x.to_bits() + 1);
            err(lod_log2(x), x);
        }
    }
    assert!(worst_ulps <= 4.0, "{worst_ulps} {worst:e}");
    eprintln!("the level of detail's log2: {worst:e} from libm's, {worst_ulps} of the bound");
}

#[test]
fn the_fast_floor_is_floor() {
    for x in [
        0.0f64,
        -0.0,
        0.5,
        -0.5,
        1.0,
        -1.0,
        2.999,
        -2.999,
        -3.0,
        1e15,
        -1e15,
        -1e-300,
        7.5e14,
        1e30,
        -1e30,
        4.5e15 + 1.0,
    ] {
        if x.abs() <= 1.0e15 {
            assert_eq!(floor_clamped(x), x.floor() as i64, "{x}");
        }
        assert_eq!(floor(x), x.floor(), "{x}");
    }
}

#[test]
fn non_power_of_two_levels_halve_rounding_up() {
    let m = ramp(5, 3);
    let sizes: Vec<_> = (0..m.level_count())
        .map(|i| (m.level(i).width, m.level(i).height))
        .collect();
    assert_eq!(sizes, vec![(5, 3), (3, 2), (2, 1), (1, 1)]);
    // Level 1, texel (0, 0) averages x in {0, 1}, y in {0, 1}.
    assert_eq!(m.level(1).texels[0], [0.5, 0.5, 1.0]);
    // Texel (2, 0) of level 1 covers the odd last column 4 twice.
    assert_eq!(m.level(1).texels[2], [4.0, 0.5, 1.0]);
}

#[test]
fn the_level_of_detail_follows_the_footprint() {
    // A 4 x 4 checker of 0 and 1: level 0 alternates, level 2 (1 x 1) is 0.5.
    let t = (0..16)
        .map(|i| {
            let v = ((i % 4 + i / 4) % 2) as f32;
            [v, v, v]
        })
        .collect();
    let m = MipMap::build(4, 4, t);
    assert_eq!(m.level_count(), 3);
    // A footprint of 4 texels: lod = 2, the average.
    let far = m.trilinear_channels::<3>(0.125, 0.125, [1.0, 0.0], [0.0, 1.0], Wrap::Repeat);
    assert_eq!(far[0], 0.5);
    // A footprint under a texel at a texel centre: the texel itself.
    let near = m.trilinear_channels::<3>(0.125, 0.125, [0.01, 0.0], [0.0, 0.01], Wrap::Repeat);
    assert_eq!(near[0], 0.0);
    // Level 1 (2 x 2) is uniform 0.5 too, so lod 1.5 also gives 0.5; lod 0.5 blends
    // level 0's bilinear value (0 at this centre) with 0.5 half and half.
    let half = m.trilinear_channels::<3>(
        0.125,
        0.125,
        [2f32.powf(0.5) / 4.0, 0.0],
        [0.0, 0.0],
        Wrap::Repeat,
    );
    assert!((half[0] - 0.25).abs() < 1e-6, "{half:?}");
}

#[test]
fn non_finite_coordinates_and_footprints_give_finite_values() {
    let m = ramp(4, 4);
    for got in [
        m.trilinear_channels::<3>(f32::NAN, 0.5, [0.0; 2], [0.0; 2], Wrap::Repeat),
        m.trilinear_channels::<3>(0.5, f32::INFINITY, [f32::NAN; 2], [0.0; 2], Wrap::Mirror),
        m.trilinear_channels::<3>(0.5, 0.5, [f32::INFINITY; 2], [0.0; 2], Wrap::Clamp),
    ] {
        assert!(got.iter().all(|v| v.is_finite()), "{got:?}");
    }
}
