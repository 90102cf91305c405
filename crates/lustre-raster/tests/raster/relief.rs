//! Normal and bump maps in the rasterizer: a flat map renders the bytes of no map in every
//! shading mode, a tilted map lights a plane as the analytically tilted
//! plane (the value the tracer's test of the same scene checks), light from below the
//! geometric surface is rejected, a ramp's bump is its tilted normal, and grazing views
//! stay finite (docs/textures.md).

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_raster::{render, RasterOptions};
use std::f32::consts::PI;
use std::path::{Path, PathBuf};

fn load(text: &str, dir: &Path) -> Scene {
    lustre_scene::load_str(text, "test.toml", dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-raster-relief-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn raster(s: &Scene) -> Film {
    render(s, &RasterOptions::default())
}

/// A 4 x 4 Lambertian plane (UV = (x + 2, y + 2) / 4) seen from `eye`, lit by a
/// directional light of intensity 2 from `wi`; radiometric, Phong shading.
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
shading = "phong"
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

fn encode(n: [f32; 3]) -> String {
    let c = n.map(|x| 0.5 * (x + 1.0));
    format!("[{}, {}, {}]", c[0], c[1], c[2])
}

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
    let d = Path::new(".");
    let scene = |relief: &str, shading: &str, mode: &str| {
        format!(
            r#"
ambient = [0.1, 0.1, 0.1]
[camera]
eye = [0, -4, 2]
look_at = [0, 0, 0.5]
up = [0, 0, 1]
width = 48
height = 36
[render]
shading = "{shading}"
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
        for shading in ["flat", "gouraud", "phong", "fast-phong"] {
            let plain = raster(&load(&scene("", shading, mode), d));
            for relief in [
                "normal_map = [0.5, 0.5, 1.0]",
                r#"bump = { texture = "checker", a = 0.25, b = 0.25, scale = 5, height = 3 }"#,
            ] {
                let s = load(&scene(relief, shading, mode), d);
                assert!(
                    raster(&s).pixels == plain.pixels,
                    "{mode} {shading}, {relief}: the image differs from the unmapped one"
                );
            }
        }
    }
}

#[test]
fn a_constant_tilted_normal_map_lights_the_plane_as_the_tilted_plane() {
    let d = Path::new(".");
    let theta = 35f32.to_radians();
    let wi = unit([0.3, 0.2, 0.9]);
    let n = [theta.sin(), 0.0, theta.cos()];
    // Flat shading reads the map at each triangle's centroid and Gouraud at its corners: on
    // a plane under a directional light every mode gives the tilted plane's one value.
    for shading in ["phong", "flat", "gouraud"] {
        let text = plane(&format!("normal_map = {}", encode(n)), wi, [0.0, 0.0, 6.0])
            .replace("shading = \"phong\"", &format!("shading = \"{shading}\""));
        let film = raster(&load(&text, d));
        all_pixels(&film, lambert_plane(n, wi), &format!("opengl, {shading}"));
        let n = [0.0, theta.sin(), theta.cos()];
        let flipped = [0.0, -theta.sin(), theta.cos()];
        let text = plane(
            &format!(
                "normal_map = {{ texture = \"scale\", input = {}, by = 1, convention = \"directx\" }}",
                encode(n)
            ),
            wi,
            [0.0, 0.0, 6.0],
        )
        .replace("shading = \"phong\"", &format!("shading = \"{shading}\""));
        let film = raster(&load(&text, d));
        all_pixels(
            &film,
            lambert_plane(flipped, wi),
            &format!("directx, {shading}"),
        );
    }
}

#[test]
fn light_from_below_the_geometric_surface_is_rejected() {
    let theta = 60f32.to_radians();
    let n = [theta.sin(), 0.0, theta.cos()];
    let below = 20f32.to_radians();
    let wi = [below.cos(), 0.0, -below.sin()];
    let film = raster(&load(
        &plane(&format!("normal_map = {}", encode(n)), wi, [0.0, 0.0, 6.0]),
        Path::new("."),
    ));
    assert!(film.pixels.iter().all(|p| *p == [0.0; 3]), "light leaks");
}

#[test]
fn the_bump_of_a_linear_ramp_is_the_ramp_s_tilted_normal() {
    let d = temp_dir("ramp");
    let mut f = Film::new(256, 4, [0.0; 3]);
    for (i, p) in f.pixels.iter_mut().enumerate() {
        *p = [((i % 256) as f32 + 0.5) / 256.0; 3];
    }
    f.write_exr(&d.join("ramp.exr")).unwrap();
    let wi = unit([0.3, 0.2, 0.9]);
    // Phong per pixel and flat at the centroids (Gouraud reads the plane's corners, where
    // the clamped ramp's central difference is one-sided).
    for shading in ["phong", "flat"] {
        for height in [0.5f32, 2.0] {
            let n = unit([-height / 4.0, 0.0, 1.0]);
            let text = plane(
                &format!("bump = {{ image = \"ramp.exr\", wrap = \"clamp\", height = {height} }}"),
                wi,
                [0.0, 0.0, 6.0],
            )
            .replace("shading = \"phong\"", &format!("shading = \"{shading}\""));
            let film = raster(&load(&text, &d));
            all_pixels(
                &film,
                lambert_plane(n, wi),
                &format!("height {height}, {shading}"),
            );
        }
    }
}

#[test]
fn grazing_views_and_lights_of_a_strong_map_stay_finite_and_non_negative() {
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
        let film = raster(&load(&plane(&map, wi, eye), Path::new(".")));
        for p in &film.pixels {
            assert!(p.iter().all(|c| c.is_finite() && *c >= 0.0), "{p:?}");
        }
    }
}
