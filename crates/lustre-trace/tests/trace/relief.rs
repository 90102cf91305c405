//! Normal and bump maps in the tracer: a flat map renders the bytes of no map, a tilted
//! map lights a plane as the analytically tilted plane, light from below the geometric
//! surface is rejected, a ramp's bump is its tilted normal, grazing views stay finite, and
//! a white furnace returns the sky-view factor of the tilt (docs/textures.md).

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_trace::{render, Integrator, TraceOptions};
use std::f32::consts::PI;
use std::path::{Path, PathBuf};

fn load(text: &str, dir: &Path) -> Scene {
    lustre_scene::load_str(text, "test.toml", dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-trace-relief-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn trace(s: &Scene) -> Film {
    render(s, &TraceOptions::from_scene(s))
}

/// A 4 x 4 Lambertian plane (UV = (x + 2, y + 2) / 4) filling the view from above, lit by
/// a directional light of intensity 2 from `wi`; radiometric, `material` added to the
/// plane's material.
fn plane(material: &str, wi: [f32; 3], eye: [f32; 3]) -> String {
    format!(
        r#"
background = [0, 0, 0]
[camera]
eye = {eye:?}
look_at = [0, 0, 0]
up = [0, 1, 0]
fov = 30
width = 24
height = 24
[render]
renderer = "direct"
spp = 2
convention = "radiometric"
[[material]]
name = "floor"
model = "lambert"
color = [0.8, 0.8, 0.8]
{material}
[[light]]
name = "sun"
type = "directional"
direction = [{}, {}, {}]
intensity = 2
[[object]]
name = "floor"
shape = "plane"
size = [4, 4]
material = "floor"
"#,
        -wi[0], -wi[1], -wi[2]
    )
}

/// The radiance of the plane with shading normal `n` lit from `wi` (both unit): Lambert's
/// 0.8 / pi times 2 cos, zero from below either normal.
fn lambert_plane(n: [f32; 3], wi: [f32; 3]) -> f32 {
    let cos = n[0] * wi[0] + n[1] * wi[1] + n[2] * wi[2];
    if wi[2] <= 0.0 || cos <= 0.0 {
        0.0
    } else {
        0.8 / PI * 2.0 * cos
    }
}

fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

/// The normal-map colour of unit normal `n`.
fn encode(n: [f32; 3]) -> String {
    let c = n.map(|x| 0.5 * (x + 1.0));
    format!("[{}, {}, {}]", c[0], c[1], c[2])
}

/// Every pixel of `film` is `expected` within a relative 1e-5.
fn all_pixels(film: &Film, expected: f32, what: &str) {
    for (i, p) in film.pixels.iter().enumerate() {
        for c in p {
            assert!(
                (c - expected).abs() <= 1e-5 * expected.max(1e-3),
                "{what}: pixel {i} is {c}, expected {expected}"
            );
        }
    }
}

#[test]
fn a_flat_normal_map_or_a_flat_bump_renders_the_bytes_of_no_map() {
    let d = temp_dir("flat");
    // A sphere with UVs and tangents, lit by a point and an area light, in both modes.
    let scene = |relief: &str, mode: &str| {
        format!(
            r#"
[camera]
eye = [0, -4, 2]
look_at = [0, 0, 0.5]
up = [0, 0, 1]
width = 40
height = 30
[render]
renderer = "direct"
spp = 4
color_mode = "{mode}"
[[material]]
name = "ball"
model = "cook_torrance"
alpha = 0.3
{relief}
[[light]]
name = "key"
type = "point"
position = [2, -3, 4]
intensity = 30
[[light]]
name = "panel"
type = "quad"
corner = [-1, -1, 3]
edge_u = [2, 0, 0]
edge_v = [0, 2, 0]
radiance = 2
[[object]]
name = "ball"
shape = "sphere"
radius = 0.8
material = "ball"
[[object]]
name = "floor"
shape = "plane"
size = [6, 6]
material = "ball"
transform = [{{ translate = [0, 0, -0.8] }}]
"#
        )
    };
    for mode in ["rgb", "spectral"] {
        let plain = trace(&load(&scene("", mode), &d));
        for relief in [
            "normal_map = [0.5, 0.5, 1.0]",
            r#"normal_map = { texture = "checker", a = [0.5, 0.5, 1], b = [0.5, 0.5, 1], scale = 7 }"#,
            r#"bump = { texture = "checker", a = 0.25, b = 0.25, scale = 5, height = 3 }"#,
        ] {
            let s = load(&scene(relief, mode), &d);
            assert!(s.materials[0].relief.is_some());
            assert!(
                trace(&s).pixels == plain.pixels,
                "{mode}, {relief}: the image differs from the unmapped one"
            );
        }
    }
}

#[test]
fn a_constant_tilted_normal_map_lights_the_plane_as_the_tilted_plane() {
    let d = Path::new(".");
    let theta = 35f32.to_radians();
    let wi = unit([0.3, 0.2, 0.9]);
    // The plane's u runs along +x and v along +y.
    let n = [theta.sin(), 0.0, theta.cos()];
    let film = trace(&load(
        &plane(&format!("normal_map = {}", encode(n)), wi, [0.0, 0.0, 6.0]),
        d,
    ));
    all_pixels(&film, lambert_plane(n, wi), "opengl");
    // Green up and down: the DirectX reading of a +v tilt is a -v tilt.
    let n = [0.0, theta.sin(), theta.cos()];
    let flipped = [0.0, -theta.sin(), theta.cos()];
    let film = trace(&load(
        &plane(
            &format!("normal_map = {{ texture = \"scale\", input = {}, by = 1, convention = \"directx\" }}", encode(n)),
            wi,
            [0.0, 0.0, 6.0],
        ),
        d,
    ));
    all_pixels(&film, lambert_plane(flipped, wi), "directx");
    // Strength 0.5 halves the tangent-space x and y.
    let half = unit([0.5 * theta.sin(), 0.0, theta.cos()]);
    let n = [theta.sin(), 0.0, theta.cos()];
    let film = trace(&load(
        &plane(
            &format!(
                "normal_map = {{ texture = \"mix\", a = {0}, b = {0}, strength = 0.5 }}",
                encode(n)
            ),
            wi,
            [0.0, 0.0, 6.0],
        ),
        d,
    ));
    all_pixels(&film, lambert_plane(half, wi), "strength 0.5");
}

#[test]
fn light_from_below_the_geometric_surface_is_rejected() {
    // The map tilts the normal 60 degrees toward +x; the light comes from 20 degrees below
    // the horizon on that side, in the upper hemisphere of the tilted normal.
    let theta = 60f32.to_radians();
    let n = [theta.sin(), 0.0, theta.cos()];
    let below = 20f32.to_radians();
    let wi = [below.cos(), 0.0, -below.sin()];
    assert!(n[0] * wi[0] + n[2] * wi[2] > 0.3);
    let film = trace(&load(
        &plane(&format!("normal_map = {}", encode(n)), wi, [0.0, 0.0, 6.0]),
        Path::new("."),
    ));
    assert!(film.pixels.iter().all(|p| *p == [0.0; 3]), "light leaks");
}

/// A linear ramp h = u as a 256 x 4 EXR (texel centres at (i + 0.5) / 256).
fn ramp(dir: &Path) {
    let mut f = Film::new(256, 4, [0.0; 3]);
    for (i, p) in f.pixels.iter_mut().enumerate() {
        *p = [((i % 256) as f32 + 0.5) / 256.0; 3];
    }
    f.write_exr(&dir.join("ramp.exr")).unwrap();
}

#[test]
fn the_bump_of_a_linear_ramp_is_the_ramp_s_tilted_normal() {
    let d = temp_dir("ramp");
    ramp(&d);
    let wi = unit([0.3, 0.2, 0.9]);
    for height in [0.5f32, 2.0] {
        // d = height * u over a plane 4 units wide: the slope is height / 4 along x.
        let n = unit([-height / 4.0, 0.0, 1.0]);
        let film = trace(&load(
            &plane(
                &format!("bump = {{ image = \"ramp.exr\", wrap = \"clamp\", height = {height} }}"),
                wi,
                [0.0, 0.0, 6.0],
            ),
            &d,
        ));
        all_pixels(&film, lambert_plane(n, wi), &format!("height {height}"));
    }
}

#[test]
fn grazing_views_and_lights_of_a_strong_map_stay_finite_and_non_negative() {
    let d = Path::new(".");
    // A checker of normals tilted 70 degrees either way, seen and lit at grazing angles.
    let t = 70f32.to_radians();
    let map = format!(
        "normal_map = {{ texture = \"checker\", a = {}, b = {}, scale = 9, filter = \"bilinear\" }}",
        encode([t.sin(), 0.0, t.cos()]),
        encode([-t.sin(), 0.0, t.cos()])
    );
    for (eye, wi) in [
        ([0.0, -6.0, 0.05], unit([0.0, 1.0, 0.01])),
        ([6.0, 0.0, 0.2], unit([-1.0, 0.0, 0.02])),
        ([0.5, -6.0, 0.5], unit([1.0, 0.1, 0.0005])),
    ] {
        let film = trace(&load(&plane(&map, wi, eye), d));
        for p in &film.pixels {
            assert!(p.iter().all(|c| c.is_finite() && *c >= 0.0), "{p:?}");
        }
    }
}

/// A unit Lambertian sphere of albedo 1 in a constant environment of radiance 1.
fn furnace(relief: &str, dir: &Path) -> Scene {
    load(
        &format!(
            r#"
[camera]
eye = [0, 0, 4]
look_at = [0, 0, 0]
fov = 20
width = 16
height = 16
[render]
renderer = "path"
convention = "radiometric"
max_depth = 6
[environment]
radiance = [1, 1, 1]
[[material]]
name = "m"
model = "lambert"
color = [1, 1, 1]
{relief}
[[object]]
shape = "sphere"
radius = 1
segments = [128, 64]
material = "m"
"#
        ),
        dir,
    )
}

/// The mean and the largest value over the pixels that show the sphere.
fn sphere_stats(film: &Film) -> (f32, f32) {
    let (w, h) = (film.width as f32, film.height as f32);
    let (mut sum, mut n, mut max) = (0.0f64, 0, 0.0f32);
    for (i, p) in film.pixels.iter().enumerate() {
        let (x, y) = (
            (i % film.width as usize) as f32 + 0.5,
            (i / film.width as usize) as f32 + 0.5,
        );
        // The sphere's image has a radius of about 0.72 of the half-width at fov 20.
        let r = ((x - 0.5 * w).powi(2) + (y - 0.5 * h).powi(2)).sqrt() / (0.5 * w);
        if r < 0.6 {
            for c in p {
                assert!(c.is_finite() && *c >= 0.0);
                max = max.max(*c);
            }
            sum += p[1] as f64;
            n += 1;
        }
    }
    ((sum / n as f64) as f32, max)
}

#[test]
fn a_white_furnace_returns_the_sky_view_factor_of_the_tilt_and_never_more_than_one() {
    let d = temp_dir("furnace");
    let opts = |spp| TraceOptions {
        integrator: Integrator::Path,
        spp,
        seed: 3,
        max_depth: 6,
        crop: None,
        progress: None,
    };
    // Without a map every pixel is exactly 1.
    let (mean, max) = sphere_stats(&render(&furnace("", &d), &opts(64)));
    assert!(
        (mean - 1.0).abs() < 1e-3 && max <= 1.0 + 1e-3,
        "{mean} {max}"
    );
    // A constant tilt theta: the cosine lobe around the tilted normal loses its part below
    // the geometric horizon, (1 - cos theta) / 2.
    for deg in [20f32, 45.0] {
        let t = deg.to_radians();
        let s = furnace(
            &format!("normal_map = {}", encode([t.sin(), 0.0, t.cos()])),
            &d,
        );
        let (mean, max) = sphere_stats(&render(&s, &opts(1024)));
        let expected = 0.5 * (1.0 + t.cos());
        eprintln!(
            "furnace, constant tilt {deg} degrees: mean {mean} (expected {expected}), max {max}"
        );
        assert!(
            (mean - expected).abs() < 0.01 && max <= 1.0 + 1e-4,
            "{deg} degrees: mean {mean}, expected {expected}; max {max}"
        );
    }
    // A bumpy sphere (a grid of grooves): darker, never brighter, than the smooth one.
    let bumpy = furnace(
        r#"bump = { texture = "grid", line = 1, fill = 0, width = 0.3, scale = [24, 12], height = 0.05 }"#,
        &d,
    );
    let (mean, max) = sphere_stats(&render(&bumpy, &opts(256)));
    eprintln!("furnace, grid bump: mean {mean}, max {max}");
    assert!(
        mean < 0.999 && mean > 0.5 && max <= 1.0 + 1e-4,
        "{mean} {max}"
    );
}
