//! The lit plane of the relief tests: a 4 x 4 Lambertian plane of albedo 0.8 (UV =
//! (x + 2, y + 2) / 4, u along +x, v along +y) under a directional light of intensity 2,
//! radiometric, whose radiance under any constant shading normal is known in closed form.

//!
//! The checks below are the relief tests both renderers pass: each takes the body of the
//! renderer's `[render]` table and the call that renders a loaded scene, so the raster and the
//! tracer are held to the same scenes and the same answers.

use crate::text::camera_up;
use crate::{assert_uniform, load};
use lustre_core::film::Film;
use lustre_core::scene::Scene;
use std::f32::consts::PI;
use std::path::Path;

/// The plane seen from `eye`, lit from `wi` (unit, toward the light); `render` is the body of
/// the `[render]` table (the renderer and its settings), `material` lines added to the
/// plane's material (a normal map, a bump).
pub fn lit_plane(render: &str, material: &str, wi: [f32; 3], eye: [f32; 3]) -> String {
    let camera = camera_up(eye.map(f64::from), [0.0; 3], [0.0, 1.0, 0.0], 30.0, 24, 24);
    format!(
        r#"
background = [0, 0, 0]
{camera}
[render]
{render}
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

/// The radiance of the lit plane with shading normal `n` lit from `wi` (both unit):
/// Lambert's 0.8 / pi times 2 cos, zero from below either the geometric or the shading
/// normal.
pub fn lambert_radiance(n: [f32; 3], wi: [f32; 3]) -> f32 {
    let cos = n[0] * wi[0] + n[1] * wi[1] + n[2] * wi[2];
    if wi[2] <= 0.0 || cos <= 0.0 {
        0.0
    } else {
        0.8 / PI * 2.0 * cos
    }
}

/// `v` scaled to unit length.
pub fn unit(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / l)
}

/// The normal-map colour of unit normal `n`, as a scene-file RGB triple.
pub fn encode_normal(n: [f32; 3]) -> String {
    let c = n.map(|x| 0.5 * (x + 1.0));
    format!("[{}, {}, {}]", c[0], c[1], c[2])
}

/// The unit tangent-space normal tilted `degrees` from +z toward +x.
pub fn tilted_x(degrees: f32) -> [f32; 3] {
    let t = degrees.to_radians();
    [t.sin(), 0.0, t.cos()]
}

/// A linear ramp h = u written as `ramp.exr` in `dir`: 256 x 4 texels, texel centres at
/// (i + 0.5) / 256. Its bump over the 4-unit plane has the slope height / 4 along x.
pub fn write_ramp(dir: &Path) {
    let mut f = Film::new(256, 4, [0.0; 3]);
    for (i, p) in f.pixels.iter_mut().enumerate() {
        *p = [((i % 256) as f32 + 0.5) / 256.0; 3];
    }
    f.write_exr(&dir.join("ramp.exr")).unwrap();
}

/// A constant tilted normal map lights the plane as the analytically tilted plane: 35
/// degrees toward +u (OpenGL's green up), toward +v read as DirectX's green down (a -v tilt),
/// and at strength 0.5 (half the tangent-space x and y).
pub fn check_constant_tilted_map(render: &str, run: impl Fn(&Scene) -> Film) {
    let d = Path::new(".");
    let wi = unit([0.3, 0.2, 0.9]);
    let eye = [0.0, 0.0, 6.0];
    let theta = 35f32.to_radians();
    let n = tilted_x(35.0);
    let film = run(&load(
        &lit_plane(
            render,
            &format!("normal_map = {}", encode_normal(n)),
            wi,
            eye,
        ),
        d,
    ));
    assert_uniform(&film, lambert_radiance(n, wi), "opengl");
    let up = [0.0, theta.sin(), theta.cos()];
    let down = [0.0, -theta.sin(), theta.cos()];
    let map = format!(
        "normal_map = {{ texture = \"scale\", input = {}, by = 1, convention = \"directx\" }}",
        encode_normal(up)
    );
    let film = run(&load(&lit_plane(render, &map, wi, eye), d));
    assert_uniform(&film, lambert_radiance(down, wi), "directx");
    let half = unit([0.5 * theta.sin(), 0.0, theta.cos()]);
    let map = format!(
        "normal_map = {{ texture = \"mix\", a = {0}, b = {0}, strength = 0.5 }}",
        encode_normal(n)
    );
    let film = run(&load(&lit_plane(render, &map, wi, eye), d));
    assert_uniform(&film, lambert_radiance(half, wi), "strength 0.5");
}

/// Light from below the geometric surface is rejected: the map tilts the normal 60 degrees
/// toward +x and the light comes from 20 degrees below the horizon on that side, in the
/// upper hemisphere of the tilted normal; every pixel is black.
pub fn check_light_from_below_is_rejected(render: &str, run: impl Fn(&Scene) -> Film) {
    let n = tilted_x(60.0);
    let below = 20f32.to_radians();
    let wi = [below.cos(), 0.0, -below.sin()];
    assert!(n[0] * wi[0] + n[2] * wi[2] > 0.3);
    let map = format!("normal_map = {}", encode_normal(n));
    let film = run(&load(
        &lit_plane(render, &map, wi, [0.0, 0.0, 6.0]),
        Path::new("."),
    ));
    assert!(film.pixels.iter().all(|p| *p == [0.0; 3]), "light leaks");
}

/// The bump of a linear ramp (written into `dir`) is the ramp's tilted normal, for two
/// heights: d = height * u over a plane 4 units wide has the slope height / 4 along x.
pub fn check_ramp_bump(render: &str, run: impl Fn(&Scene) -> Film, dir: &Path) {
    write_ramp(dir);
    let wi = unit([0.3, 0.2, 0.9]);
    for height in [0.5f32, 2.0] {
        let n = unit([-height / 4.0, 0.0, 1.0]);
        let bump =
            format!("bump = {{ image = \"ramp.exr\", wrap = \"clamp\", height = {height} }}");
        let film = run(&load(&lit_plane(render, &bump, wi, [0.0, 0.0, 6.0]), dir));
        assert_uniform(&film, lambert_radiance(n, wi), &format!("height {height}"));
    }
}

/// A checker of normals tilted 70 degrees either way, seen and lit at grazing angles: every
/// pixel stays finite and non-negative.
pub fn check_grazing_stays_finite(render: &str, run: impl Fn(&Scene) -> Film) {
    let map = format!(
        "normal_map = {{ texture = \"checker\", a = {}, b = {}, scale = 9, filter = \"bilinear\" }}",
        encode_normal(tilted_x(70.0)),
        encode_normal(tilted_x(-70.0))
    );
    for (eye, wi) in [
        ([0.0, -6.0, 0.05], unit([0.0, 1.0, 0.01])),
        ([6.0, 0.0, 0.2], unit([-1.0, 0.0, 0.02])),
        ([0.5, -6.0, 0.5], unit([1.0, 0.1, 0.0005])),
    ] {
        let film = run(&load(&lit_plane(render, &map, wi, eye), Path::new(".")));
        for p in &film.pixels {
            assert!(p.iter().all(|c| c.is_finite() && *c >= 0.0), "{p:?}");
        }
    }
}
