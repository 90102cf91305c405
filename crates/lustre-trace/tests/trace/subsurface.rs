//! The dipole in the ray tracer (src/subsurface.rs): energy against the closed form, light
//! through thin parts lit from behind, no NaN, and the same image for 1 and 2 threads.
//!
//! Scenes are written in the scene format so that the loader's `subsurface` table is what
//! is tested, end to end.

use lustre_core::scene::Scene;
use lustre_models::bssrdf::dipole::DipoleMaterial;
use lustre_models::fresnel::dielectric as fresnel_dielectric;
use lustre_testkit::text::camera_up;
use lustre_trace::{render, Integrator, TraceOptions};
use std::f32::consts::PI;

fn load(toml: &str) -> Scene {
    match lustre_scene::load_str(toml, "test", std::path::Path::new(".")) {
        Ok(s) => s.scene,
        Err(e) => panic!("{e}"),
    }
}

fn opts(scene: &Scene, integrator: Integrator, spp: u32) -> TraceOptions<'static> {
    TraceOptions {
        integrator,
        spp,
        ..TraceOptions::from_scene(scene)
    }
}

/// A slab `size` mm, top face at y = 0, of the given material table, seen from straight
/// above by a narrow camera (a 28 mm patch at the centre: wide enough to average the sample
/// placement's noise, narrow enough that every pixel's profile stays on the slab), under a
/// directional light of irradiance 1 from straight above.
fn slab_scene(size: [f32; 3], subsurface: &str, light_y: f32, camera_y: f32) -> String {
    format!(
        r#"
background = [0.0, 0.0, 0.0]
[camera]
eye = [0.0, {camera_y}, 0.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 8.0
width = 16
height = 16
near = 1
far = 1000
[render]
renderer = "direct"
convention = "radiometric"
spp = 1
[[material]]
name = "medium"
subsurface = {subsurface}
[[light]]
type = "directional"
direction = [0.0, {dir}, 0.0]
intensity = 1.0
[[object]]
shape = "box"
size = [{sx}, {sy}, {sz}]
material = "medium"
transform = [{{ translate = [0.0, {ty}, 0.0] }}]
"#,
        dir = -light_y.signum(),
        sx = size[0],
        sy = size[1],
        sz = size[2],
        ty = -0.5 * size[1],
    )
}

fn mean(film: &lustre_core::film::Film) -> [f32; 3] {
    let mut m = [0.0f32; 3];
    for p in &film.pixels {
        for c in 0..3 {
            m[c] += p[c] / film.pixels.len() as f32;
        }
    }
    m
}

#[test]
fn slab_under_uniform_light_gives_the_closed_form_total_reflectance() {
    // Skin 1 (Jensen et al. 2001, Fig. 5): its profile holds 99.9% of R_d within ~30 mm in
    // red, so a 120 x 120 mm slab is "infinite" over the central 28 mm. The diffusion radiance there
    // is L = F_t(0) R_d F_t(0) E / pi (E = 1: light and view along the normal). Single
    // scattering is switched off: this checks the dipole and the point cloud alone.
    let toml = slab_scene(
        [120.0, 30.0, 120.0],
        r#"{ preset = "skin1", unit = "mm", single_scattering = false }"#,
        1.0,
        200.0,
    );
    let scene = load(&toml);
    let film = render(&scene, &opts(&scene, Integrator::Direct, 1));
    let got = mean(&film);
    eprintln!("slab: {got:?}");
    let m = DipoleMaterial::measured("skin1", 1.0).unwrap();
    let ft = 1.0 - fresnel_dielectric(1.0, 1.3) as f32;
    let rd = m.total_rd();
    for c in 0..3 {
        let want = ft * ft * rd[c] / PI;
        let err = (got[c] - want).abs() / want;
        // 3%: the sum over samples one mean free path apart, read as disks, against the
        // closed-form integral (the hierarchy adds < 1%, see docs/subsurface.md).
        assert!(
            err < 0.03,
            "channel {c}: rendered {} vs F_t^2 R_d E / pi = {want} ({:.2}% off)",
            got[c],
            100.0 * err
        );
    }
}

/// A thin slab (2 mm) or a thick one, lit only from behind, seen from the front.
fn backlit(thickness: f32, material: &str, spp: u32) -> String {
    let camera = camera_up([0.0, 0.0, 120.0], [0.0; 3], [0.0, 1.0, 0.0], 8.0, 12, 12);
    format!(
        r#"
background = [0.0, 0.0, 0.0]
{camera}
near = 1
far = 1000
[render]
renderer = "direct"
convention = "radiometric"
spp = {spp}
[[material]]
name = "medium"
{material}
[[light]]
type = "point"
position = [0.0, 10.0, -80.0]
intensity = 8000.0
[[object]]
shape = "box"
size = [60.0, 60.0, {thickness}]
material = "medium"
"#
    )
}

#[test]
fn thin_parts_lit_from_behind_glow_and_lambert_does_not() {
    let marble = r#"subsurface = { preset = "marble", unit = "mm" }"#;
    let lambert = "model = \"lambert\"\ncolor = [0.83, 0.79, 0.75]";
    let thin = load(&backlit(2.0, marble, 1));
    let thick = load(&backlit(20.0, marble, 1));
    let flat = load(&backlit(2.0, lambert, 1));
    let o = |s: &Scene| opts(s, Integrator::Direct, 1);
    let (a, b, c) = (
        mean(&render(&thin, &o(&thin))),
        mean(&render(&thick, &o(&thick))),
        mean(&render(&flat, &o(&flat))),
    );
    // The point light gives the back face E ~ 8000 / 80^2 = 1.25; through 2 mm of marble
    // a good part of that comes out of the front.
    for ch in 0..3 {
        assert!(a[ch] > 0.02, "thin marble front, channel {ch}: {}", a[ch]);
        assert!(b[ch] < 0.25 * a[ch], "thick {} vs thin {}", b[ch], a[ch]);
        assert_eq!(c[ch], 0.0, "a Lambertian front face in shadow is black");
    }
    // Marble absorbs blue most: the transmitted light is warm.
    assert!(a[0] > a[2]);
}

#[test]
fn same_image_on_one_and_two_threads_and_no_nan() {
    // Area light too, so that pass 1's light sampling is covered.
    let mut toml = backlit(
        3.0,
        r#"model = "lambert"
color = [0.0, 0.0, 0.0]
subsurface = { preset = "wholemilk", unit = "mm", points = 6000 }"#,
        2,
    );
    toml.push_str(
        r#"
[[light]]
type = "quad"
corner = [-20.0, 40.0, -40.0]
edge_u = [40.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 20.0]
radiance = 5.0
two_sided = true
"#,
    );
    let scene = load(&toml);
    let run = |threads: usize, integrator: Integrator| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| render(&scene, &opts(&scene, integrator, 2)))
    };
    for integrator in [Integrator::Direct, Integrator::Path] {
        let one = run(1, integrator);
        let two = run(2, integrator);
        assert!(
            one.pixels
                .iter()
                .flatten()
                .all(|v| v.is_finite() && *v >= 0.0),
            "no NaN, no negative values"
        );
        assert!(
            one.pixels
                .iter()
                .zip(&two.pixels)
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)),
            "{integrator:?}: 1 and 2 threads differ"
        );
        assert!(mean(&one)[0] > 0.0);
    }
}

#[test]
fn an_environment_lights_the_medium_with_its_transmitted_irradiance() {
    // A sphere in a constant environment of radiance 1 and no other light: nothing
    // occludes a convex object, so every irradiance sample of pass 1 estimates
    // E_t = integral over the hemisphere of F_t(cos) cos dw = 2 pi integral_0^1 F_t(mu) mu dmu.
    // The mean over the cloud averages the samples' Monte Carlo noise.
    let toml = r#"
[environment]
radiance = [1.0, 1.0, 1.0]
[camera]
eye = [0.0, 0.0, 200.0]
look_at = [0.0, 0.0, 0.0]
width = 8
height = 8
[render]
renderer = "direct"
convention = "radiometric"
[[material]]
name = "medium"
subsurface = { preset = "marble", unit = "mm", single_scattering = false }
[[object]]
shape = "sphere"
radius = 20.0
material = "medium"
"#;
    let scene = load(toml);
    let accel = lustre_trace::accel::Accel::new(&scene);
    let light = lustre_trace::subsurface::SubsurfaceLight::build(&scene, &accel);
    let cloud = light.cloud(0).expect("the sphere has a cloud");
    let desc = scene.materials[0].subsurface.as_ref().expect("subsurface");
    let material = DipoleMaterial::from_description(desc).expect("valid");
    let n = 4096;
    let exact: f32 = (0..n)
        .map(|i| {
            let mu = (i as f32 + 0.5) / n as f32;
            2.0 * PI * material.transmittance(mu) * mu / n as f32
        })
        .sum();
    let count = cloud.samples.len() as f32;
    assert!(count > 100.0, "{count} samples");
    for c in 0..3 {
        let mean = cloud.samples.iter().map(|s| s.e[c]).sum::<f32>() / count;
        assert!(
            (mean - exact).abs() <= 0.02 * exact,
            "channel {c}: mean E_t {mean}, exact {exact}"
        );
    }
}
