//! Flat, Gouraud and Phong shading against known answers, and screen-space versus
//! perspective-correct interpolation.

use crate::common::*;
use lustre_core::camera::Camera;
use lustre_core::math::{Vec2, Vec3};
use lustre_core::scene::{Interpolation, Scene, ShadingMode};
use lustre_raster::{render, RasterOptions};

const W: u32 = 128;
const H: u32 = 96;

fn cam() -> Camera {
    camera(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 60.0, W, H)
}

/// A single triangle with three different vertex normals, white Lambert, light along -z.
/// Each vertex's intensity is then exactly its normal's z: 0.2, 0.5 and 0.9.
fn gouraud_triangle(corners: [Vec3; 3], interpolation: Interpolation) -> (Scene, [f32; 3]) {
    let mut s = with_shading(scene(cam()), ShadingMode::Gouraud);
    s.settings.interpolation = interpolation;
    s.materials.push(lambert([1.0; 3]));
    s.lights.push(directional_light(-Vec3::Z));
    let zs = [0.2f32, 0.5, 0.9];
    let normals: Vec<Vec3> = zs
        .iter()
        .map(|&z| Vec3::new(0.0, (1.0 - z * z).sqrt(), z))
        .collect();
    for (p, n) in corners.iter().zip(&normals) {
        // The viewer sees the lit side of each vertex (no two-sided flip).
        assert!((s.camera.eye - *p).dot(*n) > 0.0);
    }
    let mut m = mesh(corners.to_vec(), vec![[0, 1, 2]], Vec3::Z);
    m.normals = normals;
    add(&mut s, m, 0);
    (s, zs)
}

const RECEDING: [Vec3; 3] = [
    Vec3::new(-2.5, -1.5, 1.0),
    Vec3::new(2.5, -1.0, -6.0),
    Vec3::new(-0.5, 2.0, -2.0),
];

/// For every pixel well inside the triangle: (x, y, screen weights, perspective weights).
fn interior_pixels(c: &Camera, corners: &[Vec3; 3]) -> Vec<(u32, u32, [f32; 3], [f32; 3])> {
    let s: Vec<_> = corners.iter().map(|p| project(c, *p)).collect();
    let xy = |i: usize| Vec2::new(s[i].x, s[i].y);
    let mut out = Vec::new();
    for y in 0..c.height {
        for x in 0..c.width {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let b = barycentric(p, xy(0), xy(1), xy(2));
            if b.iter().all(|&v| v > 1e-3) {
                // Perspective: weights of 1/w, renormalised.
                let q = [b[0] * s[0].w, b[1] * s[1].w, b[2] * s[2].w];
                let sum = q[0] + q[1] + q[2];
                out.push((x, y, b, [q[0] / sum, q[1] / sum, q[2] / sum]));
            }
        }
    }
    out
}

fn dot3(w: [f32; 3], v: [f32; 3]) -> f32 {
    w[0] * v[0] + w[1] * v[1] + w[2] * v[2]
}

#[test]
fn gouraud_pixels_are_the_interpolated_vertex_intensities() {
    for interpolation in [Interpolation::Perspective, Interpolation::Screen] {
        let (s, intensities) = gouraud_triangle(RECEDING, interpolation);
        let film = render(&s, &RasterOptions::default());
        let pixels = interior_pixels(&s.camera, &RECEDING);
        assert!(pixels.len() > 1000);
        for (x, y, screen, perspective) in pixels {
            let w = if interpolation == Interpolation::Screen {
                screen
            } else {
                perspective
            };
            let expect = dot3(w, intensities);
            let got = film.get(x, y);
            for c in got {
                assert!(
                    (c - expect).abs() < 1e-3,
                    "{interpolation:?} ({x}, {y}): {c} vs {expect}"
                );
            }
        }
    }
}

#[test]
fn screen_and_perspective_differ_only_under_perspective() {
    let render_with =
        |corners: [Vec3; 3], i| render(&gouraud_triangle(corners, i).0, &RasterOptions::default());
    // Receding in depth: the lecture's screen-space interpolation is visibly off.
    let d = max_difference(
        &render_with(RECEDING, Interpolation::Screen),
        &render_with(RECEDING, Interpolation::Perspective),
    );
    assert!(d > 0.02, "receding triangle: difference {d}");
    // Parallel to the picture plane: w is the same at every vertex, so they agree.
    let parallel = RECEDING.map(|p| Vec3::new(p.x, p.y, -1.0));
    let d = max_difference(
        &render_with(parallel, Interpolation::Screen),
        &render_with(parallel, Interpolation::Perspective),
    );
    assert!(d < 1e-5, "parallel triangle: difference {d}");
}

#[test]
fn phong_shading_of_a_flat_quad_matches_the_model_per_pixel() {
    let (color, ka, kd, ks, n) = ([0.8f32, 0.3, 0.2], 0.1f32, 0.6f32, 0.3f32, 32.0f32);
    let light = Vec3::new(0.6, 0.8, 2.0);
    let cam = camera(
        Vec3::new(0.7, -1.2, 4.0),
        Vec3::new(0.2, 0.1, 0.0),
        50.0,
        W,
        H,
    );
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.ambient = lustre_core::spectrum::Rgb([1.0; 3]).into();
    s.materials.push(phong(color, ka, kd, ks, n));
    s.lights.push(point_light(light));
    let half = 3.0;
    add(&mut s, square_at_z0(half), 0);
    let film = render(&s, &RasterOptions::default());
    let mut checked = 0;
    let mut brightest = 0.0f32;
    for y in 0..H {
        for x in 0..W {
            let (o, d) = pixel_ray(&s.camera, x, y);
            let p = o + d * (-o.z / d.z);
            if p.x.abs() > half - 0.05 || p.y.abs() > half - 0.05 {
                continue;
            }
            // I = ka C Ia + kd C (N.L) + ks (R.V)^n, the lecture's formula.
            let nrm = Vec3::Z;
            let l = (light - p).normalize();
            let v = (s.camera.eye - p).normalize();
            let r = 2.0 * nrm.dot(l) * nrm - l;
            let spec = ks * r.dot(v).max(0.0).powf(n);
            let got = film.get(x, y);
            for c in 0..3 {
                let expect = ka * color[c] + kd * color[c] * nrm.dot(l).max(0.0) + spec;
                assert!(
                    (got[c] - expect).abs() < 2e-3 * expect.max(1.0),
                    "({x}, {y}) channel {c}: {} vs {expect}",
                    got[c]
                );
            }
            brightest = brightest.max(spec);
            checked += 1;
        }
    }
    assert!(checked > 5000, "{checked}");
    // The highlight is in the picture, so the specular term was really tested.
    assert!(brightest > 0.1, "{brightest}");
}

#[test]
fn flat_shading_gives_one_value_per_triangle_lit_at_its_centroid() {
    let light = Vec3::new(-1.0, 2.0, 2.0);
    let mut s = with_shading(scene(cam()), ShadingMode::Flat);
    s.materials.push(lambert([0.7; 3]));
    s.lights.push(point_light(light));
    // Two separate triangles with different orientations, and smooth vertex normals that
    // flat shading must ignore.
    let tris = [
        [
            Vec3::new(-2.5, -1.5, 0.0),
            Vec3::new(-0.3, -1.2, -1.0),
            Vec3::new(-1.5, 1.5, 0.5),
        ],
        [
            Vec3::new(0.3, -1.5, -0.5),
            Vec3::new(2.5, -1.0, 0.5),
            Vec3::new(1.0, 1.8, -1.5),
        ],
    ];
    for t in &tris {
        let mut m = mesh(t.to_vec(), vec![[0, 1, 2]], Vec3::Z);
        m.normals = vec![Vec3::X, Vec3::Y, Vec3::new(0.0, 0.6, 0.8)];
        add(&mut s, m, 0);
    }
    let film = render(&s, &RasterOptions::default());
    for t in &tris {
        let nrm = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        let expect = 0.7 * nrm.dot((light - centroid).normalize()).max(0.0);
        let mut seen = 0;
        for (x, y, _, _) in interior_pixels(&s.camera, t) {
            let got = film.get(x, y);
            assert!(
                (got[0] - expect).abs() < 1e-5,
                "({x}, {y}): {got:?} vs {expect}"
            );
            assert_eq!(got, film.get(x, y).map(|_| got[0]));
            seen += 1;
        }
        assert!(seen > 200);
    }
}

#[test]
fn anisotropic_models_follow_the_mesh_tangents() {
    use lustre_core::brdf::{ParamSet, ParamValue};
    let info = lustre_models::find("ward").expect("the Ward model is registered");
    let params = ParamSet::new()
        .with("alpha_x", ParamValue::Float(0.05))
        .with("alpha_y", ParamValue::Float(0.4));
    let built = info.instantiate(&params).unwrap();
    let render_with = |tangent: Option<Vec3>, mode: ShadingMode| {
        let cam = camera(Vec3::new(0.3, -0.8, 3.0), Vec3::ZERO, 50.0, 64, 48);
        let mut s = with_shading(scene(cam), mode);
        s.materials.push(lustre_core::material::Material::single(
            "brushed",
            "ward",
            built.brdf.clone(),
        ));
        s.lights.push(point_light(Vec3::new(0.5, 1.0, 2.0)));
        // A finely divided square, so that Gouraud's vertices sample the highlight.
        let n = 16u32;
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                positions.push(Vec3::new(4.0 * u - 2.0, 4.0 * v - 2.0, 0.0));
            }
        }
        let mut indices = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                indices.push([a, a + 1, a + n + 2]);
                indices.push([a, a + n + 2, a + n + 1]);
            }
        }
        let count = positions.len();
        let mut m = mesh(positions, indices, Vec3::Z);
        m.tangents = tangent.map(|t| vec![t; count]);
        add(&mut s, m, 0);
        render(&s, &RasterOptions::default())
    };
    for mode in [ShadingMode::Phong, ShadingMode::Gouraud] {
        let along_x = render_with(Some(Vec3::X), mode);
        let along_y = render_with(Some(Vec3::Y), mode);
        assert!(max_difference(&along_x, &along_y) > 1e-3, "{mode:?}");
        assert!(along_x.pixels.iter().flatten().all(|v| v.is_finite()));
    }
    // Without tangents the frame is built from the normal alone, and nothing breaks.
    let none = render_with(None, ShadingMode::Phong);
    assert!(none.pixels.iter().any(|p| *p != BACKGROUND));
}

/// Issue 3's analytic scene: a Lambertian plane of albedo rho under a point light of
/// intensity I at height d renders radiance rho / pi * I cos(theta) / r^2 in the
/// radiometric convention, at every pixel, in Phong shading.
#[test]
fn lambertian_plane_under_a_point_light_is_exact_in_the_radiometric_convention() {
    let (rho, intensity, d) = (0.6f32, 7.0f32, 2.0f32);
    let light = Vec3::new(0.3, -0.2, d);
    let cam = camera(Vec3::new(0.0, -2.5, 3.5), Vec3::ZERO, 55.0, W, H);
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.convention = lustre_core::shading::Convention::Radiometric;
    s.materials.push(lambert([rho; 3]));
    let mut l = point_light(light);
    l.intensity = intensity;
    l.falloff = lustre_core::light::Falloff::InverseSquare;
    l.color = lustre_core::spectrum::Rgb([1.0; 3]).into();
    s.lights.push(l);
    let half = 3.0;
    add(&mut s, square_at_z0(half), 0);
    let film = render(&s, &RasterOptions::default());
    let mut checked = 0;
    for y in 0..H {
        for x in 0..W {
            let (o, dir) = pixel_ray(&s.camera, x, y);
            let p = o + dir * (-o.z / dir.z);
            if dir.z >= 0.0 || p.x.abs() > half - 0.05 || p.y.abs() > half - 0.05 {
                continue;
            }
            let to_light = light - p;
            let r2 = to_light.length_squared();
            let cos = to_light.normalize().z;
            let expect = rho / std::f32::consts::PI * intensity * cos / r2;
            for got in film.get(x, y) {
                assert!(
                    (got - expect).abs() <= 1e-3 * expect,
                    "({x}, {y}): {got} vs {expect}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 5000, "{checked}");
}
