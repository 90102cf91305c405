//! Spectral lookups: every tap's spectrum precomputed, blended with the RGB lookup's
//! weights, bounded like a reflectance, and round-tripping to the RGB lookup.

use super::mip::MipMap;
use super::{Filter, ImageTexture, TexPoint, Texture, UvTransform, Wrap};
use crate::color::reflectance_to_srgb;
use crate::color::texel::TexelCoeffs;
use crate::math::Vec2;
use crate::spectrum::Wavelengths;
use std::sync::Arc;

/// A small deterministic generator (xorshift), so the test needs no crate.
fn noise(seed: &mut u64) -> f32 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 40) as f32 / (1u64 << 24) as f32
}

fn colourful(w: usize, h: usize) -> Vec<[f32; 3]> {
    let mut s = 0x9e37_79b9_7f4a_7c15;
    (0..w * h)
        .map(|_| [noise(&mut s), noise(&mut s), noise(&mut s)])
        .collect()
}

fn image(map: MipMap, filter: Filter) -> Texture {
    Texture::Image(ImageTexture {
        map: Arc::new(map),
        wrap: Wrap::Repeat,
        filter,
        transform: UvTransform::default(),
        source: "test".into(),
    })
}

fn points() -> impl Iterator<Item = TexPoint> {
    (0..200).map(|i| {
        let f = i as f32;
        TexPoint {
            uv: Vec2::new(f * 0.0137 - 0.4, f * 0.0291 + 0.1),
            duv_dx: Vec2::new(0.002 * (i % 9) as f32, 0.0),
            duv_dy: Vec2::new(0.0, 0.03 * (i % 4) as f32),
        }
    })
}

#[test]
fn a_lookups_spectrum_blends_the_precomputed_texel_spectra_of_its_taps() {
    let map = MipMap::build(13, 7, colourful(13, 7));
    let spectra = map.spectral_levels().to_vec();
    let all: Vec<TexelCoeffs> = spectra.iter().flatten().copied().collect();
    let tex = image(map.clone(), Filter::Trilinear);
    for p in points() {
        let t = tex.eval_spectral(&p);
        // The RGB value is the RGB lookup's, bit for bit.
        assert_eq!(t.rgb, tex.eval(&p));
        // Every term is a texel's own precomputed spectrum; the weights sum to 1.
        let mut sum = 0f32;
        for (w, c) in t.spectrum.blend().expect("one flat blend").terms() {
            assert!(all.contains(&c), "{c:?} is no texel's spectrum");
            assert!((-1e-6..=1.0 + 1e-6).contains(&w), "weight {w}");
            sum += w;
        }
        assert!((sum - 1.0).abs() < 1e-5, "weights sum to {sum}");
        // Filtering the spectra gives back the filtered colour (to the table's accuracy).
        let back = reflectance_to_srgb(|l| t.spectrum.at(&Wavelengths([l; 4]))[0] as f64);
        for k in 0..3 {
            assert!(
                (back[k] - t.rgb[k]).abs() < 4e-3,
                "{p:?}: {back:?} vs {:?}",
                t.rgb
            );
        }
    }
}

#[test]
fn in_gamut_texels_give_reflectances_in_zero_one() {
    let tex = image(MipMap::build(16, 16, colourful(16, 16)), Filter::Trilinear);
    let mix = Texture::Mix {
        a: Box::new(tex.clone()),
        b: Box::new(Texture::constant([0.9, 0.1, 0.05])),
        amount: Box::new(Texture::constant([0.3; 3])),
    };
    for t in [&tex, &mix] {
        for p in points() {
            let s = t.eval_spectral(&p).spectrum;
            for l in (360..=830).step_by(5) {
                let v = s.at(&Wavelengths([l as f32; 4]))[0];
                assert!((0.0..=1.0 + 1e-6).contains(&v), "{l} nm: {v}");
            }
        }
    }
}

#[test]
fn a_uniform_images_spectrum_is_its_constants_exactly() {
    let c = [0.62f32, 0.21, 0.07];
    let tex = image(MipMap::build(5, 3, vec![c; 15]), Filter::Trilinear);
    let constant = Texture::constant(c.map(|v| v as f64));
    let want = constant.eval_spectral(&TexPoint::default()).spectrum;
    let w = Wavelengths([402.0, 517.0, 633.0, 781.0]);
    for p in points() {
        let got = tex.eval_spectral(&p).spectrum;
        assert_eq!(got, want);
        assert_eq!(
            got.at(&w),
            crate::color::upsample::reflectance(crate::spectrum::Rgb(c), &w)
        );
    }
}

#[test]
fn a_mix_of_two_colours_blends_their_two_spectra() {
    let (a, b) = ([0.8, 0.2, 0.1], [0.1, 0.3, 0.9]);
    let mix = Texture::Mix {
        a: Box::new(Texture::constant(a)),
        b: Box::new(Texture::constant(b)),
        amount: Box::new(Texture::constant([0.25; 3])),
    };
    let s = mix.eval_spectral(&TexPoint::default()).spectrum;
    let (sa, sb) = (
        TexelCoeffs::of_rgb(a.map(|v| v as f32)),
        TexelCoeffs::of_rgb(b.map(|v| v as f32)),
    );
    assert_eq!(s.blend().expect("one flat blend").terms().count(), 2);
    for l in [380.0f32, 450.0, 550.0, 650.0, 800.0] {
        let want = 0.75 * sa.at(l) + 0.25 * sb.at(l);
        let got = s.at(&Wavelengths([l; 4]))[0];
        assert!((got - want).abs() < 1e-6, "{l}: {got} vs {want}");
    }
}

/// A product of two colours, a mix of more spectra than one blend holds and a clamp inside
/// [0, 1] are evaluated from the texels' stored spectra: the exact product, weighted sum
/// and clamp of the inputs' spectra, with no read of the coefficient table.
#[test]
fn products_large_mixes_and_clamps_read_no_table() {
    use crate::color::rgb_table::lookups_on_this_thread;
    let a = image(MipMap::build(9, 5, colourful(9, 5)), Filter::Trilinear);
    let b = image(MipMap::build(6, 11, colourful(6, 11)), Filter::Trilinear);
    let kd = Texture::constant([0.9, 0.5, 0.2]);
    let product = Texture::Scale {
        a: Box::new(a.clone()),
        b: Box::new(kd.clone()),
    };
    // Two trilinear images: up to 16 distinct texel spectra, more than one blend holds.
    let mix = Texture::Mix {
        a: Box::new(a.clone()),
        b: Box::new(b.clone()),
        amount: Box::new(Texture::constant([0.375; 3])),
    };
    let clamp = Texture::Clamp {
        input: Box::new(product.clone()),
        min: 0.05,
        max: 0.6,
    };
    for t in [&a, &b, &kd, &product, &mix, &clamp] {
        let _ = t.eval_spectral(&TexPoint::default()); // pyramids' spectra made here
    }
    let w = Wavelengths([391.0, 488.0, 577.0, 702.0]);
    let before = lookups_on_this_thread();
    let (mut overflowed, mut clamped) = (false, false);
    // The footprints of `points` and wider ones, which read two mip levels of each image.
    let wide = points().map(|p| TexPoint {
        duv_dx: p.duv_dx * 40.0 + Vec2::new(0.05, 0.0),
        duv_dy: p.duv_dy * 4.0 + Vec2::new(0.0, 0.07),
        ..p
    });
    for p in points().chain(wide) {
        let (sa, sb, sk) = (
            a.eval_spectral(&p).spectrum.at(&w),
            b.eval_spectral(&p).spectrum.at(&w),
            kd.eval_spectral(&p).spectrum.at(&w),
        );
        let prod = product.eval_spectral(&p);
        assert_eq!(prod.rgb, product.eval(&p));
        assert_eq!(prod.spectrum.at(&w), sa * sk);
        let m = mix.eval_spectral(&p).spectrum;
        overflowed |= m.blend().is_none();
        let got = m.at(&w);
        for i in 0..4 {
            let want = 0.625 * sa[i] + 0.375 * sb[i];
            assert!((got[i] - want).abs() < 1e-6, "{p:?}: {got:?} vs {want}");
        }
        // A value the clamp leaves alone keeps its spectrum; one it moves is clamped at
        // every wavelength.
        let c = clamp.eval_spectral(&p).spectrum.at(&w);
        if prod.rgb.iter().all(|v| (0.05..=0.6).contains(v)) {
            assert_eq!(c, sa * sk);
        } else {
            clamped = true;
            assert_eq!(c, (sa * sk).map(|v| v.clamp(0.05, 0.6)));
        }
    }
    assert!(overflowed, "some mix holds more spectra than one blend");
    assert!(clamped, "some value is clamped");
    assert_eq!(lookups_on_this_thread(), before, "a lookup read the table");
}
