//! Shading from the original geometry: a coarse sphere with the exact sphere's normals at its
//! vertices, Phong-shaded, against the analytic sphere.
//!
//! On a sphere the normalised interpolation of exact vertex normals at a point of a triangle
//! is exactly the radial direction of that point (the vertices are radius times their
//! normals), so the coarse mesh shades each pixel as the analytic sphere shades the surface
//! point in the same direction from the centre. The camera is far and the light directional,
//! so that point's few-percent offset from the polygon changes neither the light nor the view
//! by a visible amount; what is left is the normal field, which the test measures.

use crate::common::*;
use lustre_core::math::Vec3;
use lustre_core::mesh::TriangleMesh;
use lustre_core::scene::ShadingMode;
use lustre_raster::{render, RasterOptions};
use lustre_scene::normals::{compute_normals, Weighting};
use lustre_scene::shapes::uv_sphere;

const SIZE: u32 = 160;
const KD: f32 = 0.7;
const KS: f32 = 0.3;
const N: f32 = 12.0;

/// The nearest hit of a ray on the mesh: the point on the polygon, if any.
fn hit(mesh: &TriangleMesh, o: Vec3, d: Vec3) -> Option<Vec3> {
    let mut best: Option<f32> = None;
    for tri in &mesh.indices {
        let [a, b, c] = tri.map(|v| mesh.positions[v as usize]);
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best.map(|t| o + d * t)
}

/// Largest difference, over the pixel centres the sphere covers, between the raster's Phong
/// shading of `mesh` and the analytic sphere's (Phong's model, the lecture's form).
fn worst_difference(mesh: TriangleMesh) -> (f32, usize) {
    let eye = Vec3::new(18.0, -28.0, 14.0);
    let mut cam = camera(eye, Vec3::ZERO, 4.2, SIZE, SIZE);
    // Near and far planes close around the sphere: the depth buffer then tells the front
    // faces from the back faces they share the silhouette edges with.
    (cam.near, cam.far) = (eye.length() - 2.0, eye.length() + 2.0);
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.materials.push(phong([1.0, 0.8, 0.6], 0.0, KD, KS, N));
    let travel = Vec3::new(-0.4, 0.7, -0.6).normalize();
    s.lights.push(directional_light(travel));
    let geometry = mesh.clone();
    add(&mut s, mesh, 0);
    let film = render(&s, &RasterOptions::default());
    let mut worst = 0.0f32;
    let mut checked = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let (o, d) = pixel_ray(&s.camera, x, y);
            let Some(on_polygon) = hit(&geometry, o, d) else {
                continue;
            };
            if is_background(&film, x, y) {
                continue;
            }
            let n = on_polygon.normalize();
            let p = n; // the unit sphere's point in the same direction
            let l = -travel;
            let v = (eye - p).normalize();
            if n.dot(v) <= 0.0 {
                // The polygon's silhouette band: the point in the same direction is on the
                // far side of the analytic sphere's silhouette, which no pixel sees.
                continue;
            }
            let r = 2.0 * n.dot(l) * n - l;
            let diffuse = KD * n.dot(l).max(0.0);
            let spec = if n.dot(l) > 0.0 {
                KS * r.dot(v).max(0.0).powf(N)
            } else {
                0.0
            };
            let got = film.get(x, y);
            for (c, base) in [1.0f32, 0.8, 0.6].into_iter().enumerate() {
                let e = (got[c] - (base * diffuse + spec)).abs();
                worst = worst.max(e);
            }
            checked += 1;
        }
    }
    (worst, checked)
}

#[test]
fn a_coarse_sphere_with_exact_normals_shades_like_the_analytic_sphere() {
    let (worst, checked) = worst_difference(uv_sphere(1.0, 12, 6));
    assert!(checked > 10_000, "{checked} pixels");
    assert!(worst < 1.0 / 255.0, "{} / 255", worst * 255.0);
}

#[test]
fn the_same_sphere_with_averaged_normals_does_not() {
    // The averaged normals of a 12 x 6 cut lean toward the larger faces around each vertex:
    // the test above can tell the two apart.
    let averaged = compute_normals(&uv_sphere(1.0, 12, 6), Weighting::Angle, 40f32.to_radians());
    let (worst, _) = worst_difference(averaged);
    assert!(worst > 4.0 / 255.0, "{} / 255", worst * 255.0);
}
