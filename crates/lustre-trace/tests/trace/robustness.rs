//! Intersection robustness: no leaks at shared edges and vertices, no self-intersection
//! (acne) on curved meshes, and no panic or NaN on bad input.

use crate::common::*;
use lustre_core::light::AreaShape;
use lustre_core::math::{Mat4, Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;
use lustre_core::sampling::{uniform_sphere, Rng};
use lustre_trace::accel::{Accel, Ray};
use lustre_trace::{render, Integrator};
use std::sync::Arc;

/// Points on every vertex and edge of a mesh, in world space via `xf`: the vertices, the
/// edge midpoints and a few random points along every edge.
fn vertex_and_edge_points(mesh: &TriangleMesh, xf: Mat4, rng: &mut Rng) -> Vec<Vec3> {
    let mut pts: Vec<Vec3> = mesh.positions.clone();
    for t in &mesh.indices {
        for k in 0..3 {
            let a = mesh.positions[t[k] as usize];
            let b = mesh.positions[t[(k + 1) % 3] as usize];
            pts.push(0.5 * (a + b));
            for _ in 0..3 {
                let s = rng.uniform();
                pts.push(a + (b - a) * s);
            }
        }
    }
    pts.into_iter().map(|p| xf.transform_point3(p)).collect()
}

fn count_leaks(accel: &Accel, centre: Vec3, targets: &[Vec3], rng: &mut Rng) -> (usize, usize) {
    let mut leaks = 0;
    let mut shot = 0;
    for &p in targets {
        // From inside, near the centre, through the vertex or edge point.
        let o = centre + (uniform_sphere(rng.uniform2()) * 0.05);
        shot += 1;
        if accel
            .intersect(&Ray::new(o, p - o, f32::INFINITY))
            .is_none()
        {
            leaks += 1;
        }
        // From outside, through the point toward an interior point: the ray must cross the
        // surface at the vertex or edge. (Aiming from an arbitrary outside point could
        // merely graze a convex silhouette edge, where hit and miss are both right.)
        let q = centre + (uniform_sphere(rng.uniform2()) * 0.05);
        let o = p + (p - q).normalize() * 30.0;
        shot += 1;
        if accel
            .intersect(&Ray::new(o, p - o, f32::INFINITY))
            .is_none()
        {
            leaks += 1;
        }
    }
    (leaks, shot)
}

#[test]
fn closed_meshes_leak_no_rays_at_edges_or_vertices() {
    let mut rng = Rng::new(3, 4);
    let ico = Arc::new(icosphere(1.0, 3));
    let boxm = Arc::new(cube(Vec3::splat(-1.0), Vec3::splat(1.0)));
    // Each mesh once flattened (one object) and once instanced (shared by two objects
    // under a rotation and translation), so both bottom-level paths are exercised.
    let rot = Mat4::from_translation(Vec3::new(5.0, -2.0, 1.0))
        * Mat4::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    for mesh in [ico, boxm] {
        let flat = scene(
            camera(Vec3::Z * 5.0, Vec3::ZERO, 40.0, 4, 4),
            vec![object(mesh.clone(), Mat4::IDENTITY, 0)],
            vec![lambert(0.5)],
        );
        let inst = scene(
            camera(Vec3::Z * 5.0, Vec3::ZERO, 40.0, 4, 4),
            vec![
                object(mesh.clone(), rot, 0),
                object(mesh.clone(), Mat4::from_translation(Vec3::X * 40.0), 0),
            ],
            vec![lambert(0.5)],
        );
        for (s, xf) in [(&flat, Mat4::IDENTITY), (&inst, rot)] {
            let accel = Accel::new(s);
            let targets = vertex_and_edge_points(&mesh, xf, &mut rng);
            let centre = xf.transform_point3(Vec3::ZERO);
            let (leaks, shot) = count_leaks(&accel, centre, &targets, &mut rng);
            assert_eq!(leaks, 0, "{leaks} of {shot} rays leaked");
        }
    }

    // The cube's exact corner from its exact centre: the ray passes through a vertex
    // shared by six triangles along a direction with three equal components.
    let s = scene(
        camera(Vec3::Z * 5.0, Vec3::ZERO, 40.0, 4, 4),
        vec![object(
            Arc::new(cube(Vec3::splat(-1.0), Vec3::splat(1.0))),
            Mat4::IDENTITY,
            0,
        )],
        vec![lambert(0.5)],
    );
    let accel = Accel::new(&s);
    for x in [-1.0f32, 1.0] {
        for y in [-1.0f32, 1.0] {
            for z in [-1.0f32, 1.0] {
                let d = Vec3::new(x, y, z);
                assert!(accel
                    .intersect(&Ray::new(Vec3::ZERO, d, f32::INFINITY))
                    .is_some());
                assert!(accel
                    .intersect(&Ray::new(d * 3.0, -d, f32::INFINITY))
                    .is_some());
            }
        }
    }
}

/// Rays leaving a convex closed mesh outward must never hit it again, whatever their angle
/// (down to grazing), whatever the mesh's size and distance from the origin: that is what
/// self-intersection (acne) would be.
#[test]
fn rays_leaving_a_curved_mesh_never_hit_it_again() {
    let mesh = Arc::new(uv_sphere(1.0, 40, 20));
    let mut rng = Rng::new(11, 12);
    for xf in [
        Mat4::IDENTITY,
        Mat4::from_translation(Vec3::new(1000.0, -300.0, 20.0))
            * Mat4::from_scale(Vec3::splat(50.0)),
        Mat4::from_scale(Vec3::splat(1e-3)),
    ] {
        // Two objects share the mesh (instanced) and one alone (flattened): both paths.
        for shared in [false, true] {
            let mut objects = vec![object(mesh.clone(), xf, 0)];
            if shared {
                objects.push(object(
                    mesh.clone(),
                    Mat4::from_translation(Vec3::new(0.0, 1e6, 0.0)),
                    0,
                ));
            }
            let s = scene(
                camera(Vec3::Z, Vec3::ZERO, 40.0, 4, 4),
                objects,
                vec![lambert(0.5)],
            );
            let accel = Accel::new(&s);
            let centre = xf.transform_point3(Vec3::ZERO);
            let scale = xf.transform_vector3(Vec3::X).length();
            let mut tested = 0;
            for _ in 0..20_000 {
                let dir = uniform_sphere(rng.uniform2());
                let o = centre + dir * (3.0 * scale);
                let ray = Ray::new(
                    o,
                    centre - o + uniform_sphere(rng.uniform2()) * 0.5 * scale,
                    f32::INFINITY,
                );
                let Some(hit) = accel.intersect(&ray) else {
                    continue;
                };
                let surf = accel.surface(&ray, &hit);
                // Outward geometric normal of this convex mesh.
                let ng = if surf.ng.dot(surf.p - centre) > 0.0 {
                    surf.ng
                } else {
                    -surf.ng
                };
                // A random outward direction, including very grazing ones.
                let mut w = uniform_sphere(rng.uniform2());
                if w.dot(ng) < 0.0 {
                    w = -w;
                }
                if rng.uniform() < 0.3 {
                    w = (w - ng * w.dot(ng) + ng * 1e-3).normalize();
                }
                if w.dot(ng) <= 0.0 {
                    continue;
                }
                let o = accel.offset(surf.p, surf.ng, w);
                tested += 1;
                assert!(
                    accel.intersect(&Ray::new(o, w, f32::INFINITY)).is_none(),
                    "self-intersection at {:?} toward {w:?}",
                    surf.p
                );
            }
            assert!(tested > 10_000);
        }
    }
}

/// A coarse, strongly curved sphere under a point light, one sample per pixel: every pixel
/// whose whole filter footprint sees the lit side (cos > 0.35 to the light on the true
/// sphere, well inside the terminator even for the coarse facets) is lit, so no sample was
/// shadowed by its own surface.
#[test]
fn no_acne_on_a_coarse_sphere() {
    let mesh = Arc::new(uv_sphere(1.0, 24, 12));
    let cam = camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0, 64, 64);
    let light = Vec3::new(3.0, 2.0, 4.0);
    let mut s = scene(
        cam,
        vec![object(mesh, Mat4::IDENTITY, 0)],
        vec![lambert(0.8)],
    );
    s.lights.push(point_light(light, 30.0));
    let film = render(&s, &opts(Integrator::Direct, 1, 1));
    // Faces lie inside the unit sphere by at most 1 - cos(pi/12 * sqrt 2 / 2).
    let r_in = (std::f32::consts::PI / 12.0 * 0.7072).cos();
    let mut tested = 0;
    for y in 0..64 {
        for x in 0..64 {
            let mut ok = true;
            for (dx, dy) in [(-0.5, -0.5), (1.5, -0.5), (-0.5, 1.5), (1.5, 1.5)] {
                let (o, d) = s
                    .camera
                    .ray_through(Vec2::new(x as f32 + dx, y as f32 + dy));
                // Ray against the inscribed sphere: a hit there is a hit on the mesh.
                let b = o.dot(d);
                let disc = b * b - (o.length_squared() - r_in * r_in);
                if disc <= 0.0 {
                    ok = false;
                    break;
                }
                let p = o + d * (-b - disc.sqrt());
                let n = p.normalize();
                if n.dot((light - p).normalize()) < 0.35 {
                    ok = false;
                    break;
                }
            }
            if ok {
                tested += 1;
                assert!(film.get(x, y)[1] > 0.0, "acne at pixel ({x},{y})");
            }
        }
    }
    assert!(tested > 300, "only {tested} pixels tested");
}

#[test]
fn bad_input_renders_without_panic_or_nan() {
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 40.0, 16, 12);
    // Empty scene: background only.
    let mut s = scene(cam, Vec::new(), Vec::new());
    s.background = lustre_core::spectrum::Rgb([0.1, 0.2, 0.3]);
    // Importance sampling gives the background bit for bit; splatting's weighted mean
    // gives it to rounding.
    s.settings.pixel_filter = lustre_core::scene::PixelFilter::Importance;
    let f = render(&s, &opts(Integrator::Path, 2, 4));
    assert!(f.pixels.iter().all(|p| *p == [0.1, 0.2, 0.3]));
    s.settings.pixel_filter = lustre_core::scene::PixelFilter::Splat;
    let f = render(&s, &opts(Integrator::Path, 2, 4));
    assert!(f
        .pixels
        .iter()
        .all(|p| (0..3).all(|c| (p[c] - [0.1, 0.2, 0.3][c]).abs() < 1e-6)));

    // Degenerate, NaN and out-of-range triangles, a bad material index, a singular
    // transform, NaN light data, degenerate area lights.
    let bad = TriangleMesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::X * 2.0,
            Vec3::new(f32::NAN, 0.0, 0.0),
            Vec3::Y,
        ],
        normals: vec![Vec3::ZERO; 5],
        tangents: Some(vec![Vec3::splat(f32::NAN); 5]),
        uvs: None,
        indices: vec![[0, 1, 2], [0, 3, 4], [0, 1, 99], [0, 0, 0], [0, 1, 4]],
    };
    let bad = Arc::new(bad);
    let mut s = scene(
        cam,
        vec![
            object(bad.clone(), Mat4::IDENTITY, 0),
            object(bad.clone(), Mat4::from_scale(Vec3::ZERO), 0),
            object(bad.clone(), Mat4::from_translation(Vec3::Z), 42),
            object(Arc::new(TriangleMesh::default()), Mat4::IDENTITY, 0),
        ],
        vec![lambert(0.5)],
    );
    s.lights.push(point_light(Vec3::new(0.0, 0.0, 2.0), 5.0));
    s.lights.push(point_light(Vec3::splat(f32::NAN), 5.0));
    s.lights
        .push(point_light(Vec3::new(0.0, 1.0, 2.0), f32::NAN));
    for shape in [
        AreaShape::Quad {
            corner: Vec3::ZERO,
            edge_u: Vec3::X,
            edge_v: Vec3::X,
        },
        AreaShape::Disc {
            center: Vec3::ZERO,
            normal: Vec3::ZERO,
            radius: 1.0,
        },
        AreaShape::Sphere {
            center: Vec3::ZERO,
            radius: -1.0,
        },
        AreaShape::Mesh { object: 77 },
        AreaShape::Mesh { object: 0 },
        AreaShape::Sphere {
            center: Vec3::new(0.0, 0.0, 1.0),
            radius: 0.2,
        },
    ] {
        s.area_lights.push(area(shape, 1.0, false));
    }
    s.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::ZERO,
            edge_u: Vec3::X,
            edge_v: Vec3::Y,
        },
        f32::NAN,
        true,
    ));
    for integ in [Integrator::Direct, Integrator::Path] {
        let f = render(&s, &opts(integ, 2, 5));
        assert!(f
            .pixels
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0));
    }
    // A crop outside the image and a zero-size film.
    let mut o = opts(Integrator::Direct, 1, 1);
    o.crop = Some([100, 100, 200, 200]);
    let f = render(&s, &o);
    assert_eq!((f.width, f.height), (16, 12));
    assert!(f.pixels.iter().flatten().all(|v| *v == 0.0));
    s.camera.width = 0;
    let f = render(&s, &opts(Integrator::Path, 1, 1));
    assert!(f.pixels.is_empty());
}

/// The shadow tester the CLI hands to the rasterizer: blocked under the occluder, visible
/// beside it, for both the normal-free and the normal-offset query; directional lights too.
#[test]
fn shadow_tester_answers_like_the_tracer() {
    use lustre_core::light::Incidence;
    use lustre_core::spectrum::Spectrum;
    use lustre_trace::ShadowTester;
    let plane = Arc::new(square(5.0, 0.0));
    let occluder = Arc::new(square(0.5, 1.0));
    let s = scene(
        camera(Vec3::Z * 5.0, Vec3::ZERO, 40.0, 4, 4),
        vec![
            object(plane, Mat4::IDENTITY, 0),
            object(occluder, Mat4::IDENTITY, 0),
        ],
        vec![lambert(0.5)],
    );
    let tester = ShadowTester::new(&s);
    let light = Vec3::new(0.0, 0.0, 2.0);
    let inc = |p: Vec3| {
        let d = light - p;
        Incidence {
            wi: d.normalize(),
            distance: d.length(),
            scale: Spectrum::ONE,
        }
    };
    for (p, lit) in [
        (Vec3::new(0.0, 0.0, 0.0), false),
        (Vec3::new(0.9, -0.3, 0.0), false),
        (Vec3::new(1.1, 0.0, 0.0), true),
        (Vec3::new(3.0, 2.0, 0.0), true),
        // On the occluder's top: nothing between it and the light.
        (Vec3::new(0.2, 0.1, 1.0), true),
    ] {
        assert_eq!(tester.visible(p, &inc(p)), lit, "at {p:?}");
        assert_eq!(
            tester.visible_from_surface(p, Vec3::Z, &inc(p)),
            lit,
            "at {p:?}"
        );
    }
    let sun = Incidence {
        wi: Vec3::Z,
        distance: f32::INFINITY,
        scale: Spectrum::ONE,
    };
    assert!(!tester.visible(Vec3::ZERO, &sun));
    assert!(tester.visible(Vec3::new(2.0, 0.0, 0.0), &sun));
}
