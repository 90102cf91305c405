//! Environment light in the tracer: white furnaces with exact answers, spectral mode,
//! hiding from the camera, and determinism.

use crate::common::{self, with_threads};
use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::math::Vec3;
use lustre_core::scene::Scene;
use lustre_testkit::scenes::furnace_sphere;
use lustre_testkit::text::camera;
use lustre_trace::{render, Integrator, TraceOptions};

fn load(text: &str) -> Scene {
    lustre_scene::load_str(text, "test.toml", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// A unit sphere filling a small image, inside a constant environment of radiance 1.
fn furnace(material: &str, renderer: &str, color_mode: &str, size: u32, fov: u32) -> Scene {
    let camera = camera([0.0, 0.0, 4.0], [0.0; 3], f64::from(fov), size, size);
    let render = format!("renderer = \"{renderer}\"\ncolor_mode = \"{color_mode}\"");
    load(&furnace_sphere(&camera, &render, material, [256, 128]))
}

fn opts(integrator: Integrator, spp: u32) -> TraceOptions<'static> {
    common::opts(integrator, spp, 6)
}

/// The white furnace: a white Lambertian sphere in a constant environment of radiance 1
/// renders 1 in every pixel (the sphere and the background), both integrators, within
/// 1e-3 at 256 spp, but for one lost sample at most: near the silhouette of the tessellated
/// sphere a grazing BRDF sample about the shading normal can point below the facet, and
/// such a path ends (about 1 sample in 10^5, whatever the sampler), so a pixel may lose 1/256.
/// The image's mean is within 1e-4.
#[test]
fn a_white_lambertian_sphere_in_a_white_furnace_renders_one() {
    for (integrator, renderer) in [(Integrator::Direct, "direct"), (Integrator::Path, "path")] {
        let s = furnace(
            "model = \"lambert\"\ncolor = [1, 1, 1]",
            renderer,
            "rgb",
            12,
            20,
        );
        let film = render(&s, &opts(integrator, 256));
        let mut worst = 0.0f32;
        let mut sum = 0.0f64;
        for p in &film.pixels {
            for c in p {
                worst = worst.max((c - 1.0).abs());
                sum += *c as f64;
            }
        }
        let one_lost = 1.0 / 256.0;
        assert!(
            worst < 1e-3 || (worst - one_lost).abs() < 1e-3,
            "{integrator:?}: worst pixel is off by {worst}"
        );
        let mean = sum / (3 * film.pixels.len()) as f64;
        assert!((mean - 1.0).abs() < 1e-4, "{integrator:?}: mean {mean}");
    }
}

/// The same furnace in spectral mode: white (D65) light on a white sphere is white.
#[test]
fn the_furnace_is_white_in_spectral_mode() {
    let s = furnace(
        "model = \"lambert\"\ncolor = [1, 1, 1]",
        "direct",
        "spectral",
        8,
        20,
    );
    let film = render(&s, &opts(Integrator::Direct, 256));
    let mean: Vec<f32> = (0..3)
        .map(|c| film.pixels.iter().map(|p| p[c]).sum::<f32>() / film.pixels.len() as f32)
        .collect();
    for m in &mean {
        assert!((m - 1.0).abs() < 0.02, "{mean:?}");
    }
}

/// The directional albedo of a material at normal incidence, by 2^20 stratified samples of
/// its own sampler.
fn albedo_normal(m: &dyn Brdf) -> f32 {
    let n = 1024;
    let mut sum = 0.0f64;
    let wo = Vec3::Z;
    for i in 0..n {
        for j in 0..n {
            let u = lustre_core::math::Vec2::new(
                (i as f32 + 0.5) / n as f32,
                (j as f32 + 0.5) / n as f32,
            );
            if let Some(s) = m.sample(wo, u, &EvalContext::RGB) {
                if s.pdf > 0.0 && s.wi.z > 0.0 {
                    sum += (s.f[1] * s.wi.z / s.pdf) as f64;
                }
            }
        }
    }
    (sum / (n * n) as f64) as f32
}

/// A microfacet conductor with Fresnel = 1 renders its own directional albedo (the energy
/// its single-scattering lobe keeps) at the centre of the sphere, where wo is the normal,
/// at several roughnesses (1024 spp: a rough lobe's estimate is noisier than a furnace's);
/// the background is exactly 1.
#[test]
fn a_fresnel_one_conductor_renders_its_albedo() {
    for alpha in [0.05, 0.2, 0.5, 1.0] {
        let mat = format!(
            "model = \"cook_torrance\"\nkd = 0\nks = 1\nalpha = {alpha}\ndistribution = \"ggx\"\nshadowing = \"smith\"\nfresnel = \"none\""
        );
        let s = furnace(&mat, "direct", "rgb", 31, 40);
        let film = render(&s, &opts(Integrator::Direct, 1024));
        let centre = film.get(15, 15)[1];
        let expect = albedo_normal(&s.materials[0]);
        assert!(
            expect > 0.2 && expect <= 1.0 + 1e-3,
            "alpha {alpha}: albedo {expect}"
        );
        assert!(
            (centre - expect).abs() < 0.01,
            "alpha {alpha}: centre {centre}, albedo {expect}"
        );
        assert!(
            (film.get(0, 0)[1] - 1.0).abs() < 1e-6,
            "the background is the environment"
        );
    }
}

fn studio_scene(visible: bool) -> Scene {
    let camera = camera([0.0, 0.0, 4.0], [0.0; 3], 35.0, 24, 18);
    load(&format!(
        r#"
background = [0.1, 0.2, 0.3]
{camera}

[render]
renderer = "path"
convention = "radiometric"

[environment]
name = "studio"
visible = {visible}

[[material]]
name = "metal"
model = "conductor"
material = "Cu"
alpha = 0.2

[[material]]
name = "white"
model = "lambert"

[[object]]
shape = "sphere"
radius = 0.8
material = "metal"
transform = [{{ translate = [-0.9, 0, 0] }}]

[[object]]
shape = "sphere"
radius = 0.8
material = "white"
transform = [{{ translate = [0.9, 0, 0] }}]
"#
    ))
}

#[test]
fn identical_bytes_for_any_thread_count_with_an_environment() {
    let s = studio_scene(true);
    for integrator in [Integrator::Direct, Integrator::Path] {
        let o = opts(integrator, 4);
        let one = with_threads(1, || render(&s, &o));
        let three = with_threads(3, || render(&s, &o));
        let bits = |f: &lustre_core::film::Film| -> Vec<[u32; 3]> {
            f.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
        };
        assert_eq!(bits(&one), bits(&three), "{integrator:?}");
        assert!(one.pixels.iter().all(|p| p.iter().all(|v| v.is_finite())));
    }
}

/// Hidden from the camera, the environment still lights the spheres, and the background
/// colour shows where camera rays leave the scene.
#[test]
fn a_hidden_environment_lights_the_scene_but_shows_the_background() {
    let hidden = render(&studio_scene(false), &opts(Integrator::Path, 8));
    let shown = render(&studio_scene(true), &opts(Integrator::Path, 8));
    let near = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5);
    assert!(
        near(hidden.get(0, 0), [0.1, 0.2, 0.3]),
        "{:?}",
        hidden.get(0, 0)
    );
    assert!(!near(shown.get(0, 0), [0.1, 0.2, 0.3]));
    // The white sphere's centre pixel is lit.
    let c = hidden.get(17, 9);
    assert!(c[1] > 0.1, "{c:?}");
}
