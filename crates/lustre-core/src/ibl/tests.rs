//! Tests of the image-based lighting tables against exact integrals.

use super::*;
use crate::environment::{direction_of_uv, EnvMap, EnvSource};
use crate::math::Vec2;
use crate::shading::tests::Grey;
use crate::spectrum::Rgb;

/// Unit normals spread over the sphere (a Fibonacci lattice).
fn normals(n: usize) -> Vec<Vec3> {
    let golden = PI * (3.0 - 5f32.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = golden * i as f32;
            Vec3::new(r * phi.cos(), y, r * phi.sin())
        })
        .collect()
}

/// The exact irradiance of the piecewise-constant map at normal n (map frame): the sum over
/// texels of L max(n . w, 0) dw, each texel split into 4 x 4 parts so that the cosine is
/// integrated finely.
fn exact_irradiance(map: &EnvMap, n: Vec3) -> [f64; 3] {
    let (w, h) = (map.width, map.height);
    let mut e = [0.0f64; 3];
    let ss = 4;
    for y in 0..h {
        let d_omega = map.texel_solid_angle(y) as f64 / (ss * ss) as f64;
        for x in 0..w {
            let t = map.texel(x, y);
            let mut c = 0.0f64;
            for j in 0..ss {
                for i in 0..ss {
                    let uv = Vec2::new(
                        (x as f32 + (i as f32 + 0.5) / ss as f32) / w as f32,
                        (y as f32 + (j as f32 + 0.5) / ss as f32) / h as f32,
                    );
                    c += n.dot(direction_of_uv(uv)).max(0.0) as f64;
                }
            }
            for k in 0..3 {
                e[k] += t[k] as f64 * c * d_omega;
            }
        }
    }
    e
}

/// The SH irradiance's errors (luminance) over 400 normals, as Ramamoorthi and Hanrahan
/// measure them: each normal's absolute error divided by the irradiance averaged over all
/// normals (a bound that holds for any lighting cannot be relative to each normal's own
/// value, which is zero behind a point light). Returns (mean, largest) of that, and the
/// mean error relative to each normal's own irradiance, for the record. Only the first
/// `kept` coefficients are used (9: Ramamoorthi and Hanrahan's bands l <= 2; all of them:
/// with band 4).
fn sh_errors(map: Arc<EnvMap>, kept: usize) -> (f64, f64, f64) {
    let mut tables = EnvTables::new(&EnvSource::Map(map.clone()), &[EvalContext::RGB]);
    for c in tables.sh[0].iter_mut().skip(kept) {
        *c = Spectrum::ZERO;
    }
    let ns = normals(400);
    let pairs: Vec<(f64, f64)> = ns
        .iter()
        .map(|n| {
            let e = exact_irradiance(&map, *n);
            let exact = Rgb([e[0] as f32, e[1] as f32, e[2] as f32]).luminance() as f64;
            let s = sh::irradiance(&tables.sh[0], *n);
            (Rgb([s[0], s[1], s[2]]).luminance() as f64, exact)
        })
        .collect();
    let count = pairs.len() as f64;
    let mean_e = pairs.iter().map(|p| p.1).sum::<f64>() / count;
    let mean = pairs.iter().map(|p| (p.0 - p.1).abs()).sum::<f64>() / count / mean_e;
    let max = pairs.iter().map(|p| (p.0 - p.1).abs()).fold(0.0, f64::max) / mean_e;
    let own = pairs
        .iter()
        .map(|p| (p.0 - p.1).abs() / p.1.max(1e-9))
        .sum::<f64>()
        / count;
    (mean, max, own)
}

#[test]
fn sh_irradiance_of_a_constant_environment_is_exact() {
    // Exact coefficients: E = pi L at every normal, to float rounding.
    let tables = EnvTables::new(
        &EnvSource::Constant(Rgb([0.5, 1.0, 2.0])),
        &[EvalContext::RGB],
    );
    for n in normals(50) {
        let e = sh::irradiance(&tables.sh[0], n);
        for (c, l) in [0.5f32, 1.0, 2.0].into_iter().enumerate() {
            assert!((e[c] - PI * l).abs() <= 1e-5 * PI * l, "{n}: {e:?}");
        }
    }
    // A constant *map* is projected texel by texel: E = pi L within the quadrature's 1e-3.
    let map = Arc::new(EnvMap::new(64, 32, vec![[1.0; 3]; 64 * 32]));
    let tables = EnvTables::new(&EnvSource::Map(map), &[EvalContext::RGB]);
    for n in normals(50) {
        let e = sh::irradiance(&tables.sh[0], n);
        assert!((e[1] - PI).abs() <= 1e-3 * PI, "{n}: {e:?}");
    }
}

#[test]
fn sh_irradiance_of_the_studio_is_within_ramamoorthi_and_hanrahans_bound() {
    // The bound: within 3 % of the exact irradiance on average (Ramamoorthi and
    // Hanrahan's measure). The generated studio is not natural light: nearly all of its
    // energy is in a few small, bright soft boxes (close to point lights, R&H's worst
    // case), and their nine terms miss it: measured 3.5 % on average, 9.4 % at worst,
    // checked below so that this test is known to fail at the bound without band 4. With
    // band 4 (sh.rs): measured 1.2 % on average, 4.0 % at worst (1.7 % of each normal's own
    // irradiance); the second bound is that worst case rounded up.
    let map = Arc::new(crate::studio::studio_map(256));
    let (mean9, max9, _) = sh_errors(map.clone(), 9);
    eprintln!("studio, 9 terms: mean error {mean9:.4}, max {max9:.4}");
    assert!(
        mean9 > 0.03,
        "nine terms were measured above the bound: {mean9}"
    );
    let (mean, max, own) = sh_errors(map, sh::SH_COUNT);
    eprintln!("studio: mean error {mean:.4}, max {max:.4} (of the mean irradiance); {own:.4} of each normal's own");
    assert!(mean <= 0.03 && max <= 0.045, "mean {mean}, max {max}");
}

#[test]
fn sh_irradiance_of_the_sky_is_within_ramamoorthi_and_hanrahans_bound() {
    // Measured: 0.07 % on average, 0.2 % at worst (nine terms: 0.4 % and 1.1 %), within
    // the 3 % bound. The sky without its sun (the sun is lit as a directional light, not
    // through SH).
    let env = crate::sky::sky(&crate::sky::SkyParams::default(), 256).expect("sky");
    let map = env.map().expect("a map").clone();
    let (mean, max, own) = sh_errors(Arc::new(map), sh::SH_COUNT);
    eprintln!("sky: mean error {mean:.4}, max {max:.4} (of the mean irradiance); {own:.4} of each normal's own");
    assert!(mean <= 0.03 && max <= 0.09, "mean {mean}, max {max}");
}

#[test]
fn the_response_of_a_lambertian_is_all_diffuse_with_its_albedo() {
    let m = crate::material::Material::single("white", "lambert", Arc::new(Grey(0.8)));
    let r = Response::of_material(&m, &[EvalContext::RGB]);
    assert!(r.glossy.is_empty());
    for v in &r.diffuse {
        assert!((v[0] - 0.8).abs() < 1e-4, "{v:?}");
    }
}

#[test]
fn the_equivalent_roughness_inverts_the_lobes_concentration() {
    for a in [0.05f32, 0.2, 0.5, 0.9] {
        let back = split_sum::equivalent_alpha(prefilter::lobe_concentration(a));
        assert!((back - a).abs() < 0.01, "{a} -> {back}");
    }
}

#[test]
fn a_white_lambertian_in_a_constant_environment_reflects_it_exactly() {
    // Radiometric convention: L = albedo x E / pi = 1 for a unit environment, any normal,
    // any view.
    let env = Environment::constant(Rgb([1.0; 3]));
    let mats = vec![crate::material::Material::single(
        "white",
        "lambert",
        Arc::new(Grey(1.0)),
    )];
    let shading = EnvShading::new(&env, &mats, &[EvalContext::RGB], 1.0);
    for n in normals(20) {
        let frame = Frame::from_normal(n);
        let wo = (n + Vec3::new(0.3, 0.1, -0.2)).normalize();
        let l = shading.shade(0, &mats[0], &frame, wo);
        assert!((l[0] - 1.0).abs() < 1e-4, "{n}: {l:?}");
    }
    // A BRDF that is not one of the materials gets nothing (found by address only).
    let other = Grey(1.0);
    assert!(shading
        .shade(0, &other, &Frame::from_normal(Vec3::Y), Vec3::Y)
        .is_black());
}
