//! Tests of the two-level BVH: closest and any hit against brute force on watertight
//! height fields, triangle soups and instances, every SIMD level alike, and the hit
//! reconstruction (face shading, tangents).

use super::primitive::analytic_hit;
use super::*;
use glam::{Mat4, Quat};
use lustre_core::light::AreaLight;
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::sampling::{uniform_sphere, Rng};
use lustre_core::spectrum::Rgb;
use lustre_testkit::built::{self, grid_triangles, triangle_mesh};

/// An n x n height field with shared vertices: every interior edge belongs to two
/// triangles and every interior vertex to six, the cases where a non-watertight test leaks.
fn height_field(n: u32, rng: &mut Rng) -> TriangleMesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let h = 0.3 * rng.uniform();
            positions.push(Vec3::new(i as f32 / n as f32, h, j as f32 / n as f32) * 2.0 - 1.0);
        }
    }
    triangle_mesh(positions, Vec::new(), grid_triangles(n, n))
}

/// Random triangles of random sizes (some needle-thin) in the cube [-1, 1]^3.
fn soup(n: u32, rng: &mut Rng) -> TriangleMesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for k in 0..n {
        let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
        let s = 0.02 + 0.3 * rng.uniform();
        for _ in 0..3 {
            positions.push(c + uniform_sphere(rng.uniform2()) * s);
        }
        indices.push([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    triangle_mesh(positions, Vec::new(), indices)
}

fn scene(objects: Vec<Object>, area_lights: Vec<AreaLight>) -> Scene {
    // Every object's material 0: an object without one is left out.
    built::grey_scene(5.0, objects, area_lights)
}

fn object(mesh: Arc<TriangleMesh>, transform: Mat4) -> Object {
    built::object(mesh, transform, 0)
}

/// The closest hit by testing every triangle of every instance with the scalar
/// watertight test (and the analytic shapes), no tree: (t, instance, slot).
pub(super) fn brute_force(accel: &Accel, ray: &Ray) -> Option<(f32, u32, u32)> {
    let mut best: Option<(f32, u32, u32)> = None;
    for (i, inst) in accel.instances.iter().enumerate() {
        let found = match inst.shape {
            Shape::Mesh { blas } => {
                let (o, d) = match inst.to_obj {
                    None => (ray.o, ray.d),
                    Some(m) => (m.transform_point3(ray.o), m.transform_vector3(ray.d)),
                };
                let Some(wr) = WoopRay::new(o, d) else {
                    continue;
                };
                let mut b: Option<(f32, u32)> = None;
                for (s, tri) in accel.blas[blas as usize].tris.iter().enumerate() {
                    if let Some((t, _, _)) = wr.triangle(tri, ray.tmax) {
                        if b.is_none_or(|(bt, _)| t < bt) {
                            b = Some((t, s as u32));
                        }
                    }
                }
                b
            }
            _ => analytic_hit(&inst.shape, ray.o, ray.d, ray.tmax).map(|t| (t, 0)),
        };
        if let Some((t, s)) = found {
            if best.is_none_or(|(bt, _, _)| t < bt) {
                best = Some((t, i as u32, s));
            }
        }
    }
    best
}

/// Scenes: flattened meshes (a height field and a soup, one object each), the same
/// meshes instanced (shared by three objects each, rotated, scaled, one mirrored),
/// and both with a quad and a sphere light.
fn scenes(rng: &mut Rng) -> Vec<(&'static str, Scene, Arc<TriangleMesh>)> {
    let field = Arc::new(height_field(12, rng));
    let soup = Arc::new(soup(300, rng));
    let lights = vec![
        AreaLight {
            name: "q".into(),
            shape: AreaShape::Quad {
                corner: Vec3::new(-0.5, 0.9, -0.5),
                edge_u: Vec3::X,
                edge_v: Vec3::Z,
            },
            color: Rgb::WHITE.into(),
            radiance: 1.0,
            two_sided: false,
        },
        AreaLight {
            name: "s".into(),
            shape: AreaShape::Sphere {
                center: Vec3::new(0.3, -0.6, 0.2),
                radius: 0.2,
            },
            color: Rgb::WHITE.into(),
            radiance: 1.0,
            two_sided: false,
        },
    ];
    let flat = scene(
        vec![
            object(field.clone(), Mat4::IDENTITY),
            object(soup.clone(), Mat4::IDENTITY),
        ],
        lights.clone(),
    );
    let xfs = [
        Mat4::from_scale_rotation_translation(
            Vec3::splat(0.7),
            Quat::from_rotation_y(0.4),
            Vec3::new(0.2, 0.1, 0.0),
        ),
        Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 0.5, 1.2),
            Quat::from_rotation_x(1.1),
            Vec3::new(-0.3, 0.0, 0.4),
        ),
        Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)), // mirrored
    ];
    let mut objs = Vec::new();
    for m in [&field, &soup] {
        for xf in xfs {
            objs.push(object(m.clone(), xf));
        }
    }
    let instanced = scene(objs, lights);
    vec![
        ("flattened", flat, field.clone()),
        ("instanced", instanced, field),
    ]
}

/// Rays from random points outside and inside the scene in random directions, and rays
/// aimed exactly at the height field's vertices and edge midpoints (world space for the
/// flattened copy): (ray, aimed at an edge or vertex).
fn rays(rng: &mut Rng, field: &TriangleMesh) -> Vec<(Ray, bool)> {
    let mut out = Vec::new();
    for _ in 0..4000 {
        let o = uniform_sphere(rng.uniform2()) * (0.5 + 3.0 * rng.uniform());
        let d = uniform_sphere(rng.uniform2());
        out.push((Ray::new(o, d, f32::INFINITY), false));
    }
    for t in &field.indices {
        for k in 0..3 {
            let a = field.positions[t[k] as usize];
            let b = field.positions[t[(k + 1) % 3] as usize];
            for target in [a, 0.5 * (a + b)] {
                let o = Vec3::new(0.0, 3.0, 0.0) + uniform_sphere(rng.uniform2()) * 0.5;
                out.push((Ray::new(o, target - o, f32::INFINITY), true));
            }
        }
    }
    out
}

#[test]
fn wide_tree_closest_hit_equals_brute_force() {
    let mut rng = Rng::new(11, 0);
    for (name, scene, field) in scenes(&mut rng) {
        let accel = Accel::new(&scene);
        let (mut hits, mut exact) = (0, 0);
        for (ray, on_edge) in rays(&mut rng, &field) {
            let got = accel.intersect(&ray);
            let want = brute_force(&accel, &ray);
            assert_eq!(got.is_some(), want.is_some(), "{name}: {ray:?}");
            let (Some(h), Some((t, inst, slot))) = (got, want) else {
                continue;
            };
            hits += 1;
            if h.t == t {
                exact += 1;
            } else {
                // Only where two triangles meet can the nearest t be reached by two
                // neighbours whose rounded t differ by an ulp or so.
                assert!(on_edge, "{name}: {ray:?}: {h:?} vs {t} {inst} {slot}");
                assert!((h.t - t).abs() <= 1e-6 * t, "{name}: {ray:?}: {h:?} vs {t}");
            }
            // The reported triangle really is hit there, with those barycentrics.
            let inst = &accel.instances[h.inst as usize];
            if let Shape::Mesh { blas } = inst.shape {
                let (o, d) = match inst.to_obj {
                    None => (ray.o, ray.d),
                    Some(m) => (m.transform_point3(ray.o), m.transform_vector3(ray.d)),
                };
                let tri = &accel.blas[blas as usize].tris[h.slot as usize];
                let scalar = WoopRay::new(o, d).unwrap().triangle(tri, ray.tmax);
                assert_eq!(scalar, Some((h.t, h.b1, h.b2)), "{name}: {ray:?}");
            }
        }
        assert!(hits > 2000, "{name}: only {hits} hits");
        assert!(exact * 100 > hits * 99, "{name}: {exact} of {hits} exact");
    }
}

#[test]
fn every_simd_level_and_linear_top_level_give_the_same_hits() {
    let mut rng = Rng::new(12, 0);
    let mut linear = 0;
    let mut world = 0;
    let top = SimdLevel::detect();
    let levels: Vec<SimdLevel> = [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512]
        .into_iter()
        .filter(|&l| l <= top)
        .collect();
    // The test's scenes and the flattened one without its lights: a top level of one
    // world tree, which the queries walk without the top level.
    let mut all = scenes(&mut rng);
    let mut one_tree = all[0].clone();
    one_tree.0 = "one tree";
    one_tree.1.area_lights.clear();
    all.push(one_tree);
    for (name, scene, field) in all {
        let fast = Accel::new(&scene);
        linear += fast.linear_top as usize;
        world += fast.world_tree.is_some() as usize;
        // Every combination of the three choices (the level, the top level's loop, the
        // one world tree walked at once) against the default one.
        let variants: Vec<Accel> = levels
            .iter()
            .flat_map(|&l| [(l, false), (l, true)])
            .flat_map(|(l, linear)| [(l, linear, false), (l, linear, true)])
            .map(|(level, linear_top, world_tree)| {
                let mut a = Accel::new(&scene);
                a.simd = level;
                a.linear_top = linear_top && a.instances.len() <= LINEAR_TOP;
                if !world_tree {
                    a.world_tree = None;
                }
                a
            })
            .collect();
        for (ray, _) in rays(&mut rng, &field) {
            let short = Ray { tmax: 0.7, ..ray };
            for v in &variants {
                assert_eq!(fast.intersect(&ray), v.intersect(&ray), "{name}: {ray:?}");
                assert_eq!(fast.occluded(&short), v.occluded(&short), "{name}: {ray:?}");
            }
        }
    }
    assert!(linear > 0, "no test scene has a linear top level");
    assert!(world > 0, "no test scene is one world tree");
}

/// The test's scenes, and the flattened one with an emissive soup of 40 triangles (a
/// single-use mesh: flattened, its triangles tested alone) or two instances of it, one
/// emissive (instanced: not tested alone).
fn scenes_with_mesh_emitter(rng: &mut Rng) -> Vec<(&'static str, Scene, Arc<TriangleMesh>)> {
    let mut out = scenes(rng);
    let lamp = Arc::new(soup(40, rng));
    let (_, flat, field) = out[0].clone();
    for (name, copies) in [("flattened, mesh light", 1), ("instanced, mesh light", 2)] {
        let mut scene = flat.clone();
        let lamp_object = scene.objects.len();
        for k in 0..copies {
            let xf = Mat4::from_translation(Vec3::new(0.0, 0.4 * k as f32, 0.0));
            scene.objects.push(object(lamp.clone(), xf));
        }
        scene.area_lights.push(AreaLight {
            name: "m".into(),
            shape: AreaShape::Mesh {
                object: lamp_object,
            },
            color: Rgb::WHITE.into(),
            radiance: 1.0,
            two_sided: false,
        });
        out.push((name, scene, field.clone()));
    }
    out
}

#[test]
fn visible_emitter_is_the_closest_hit_when_that_is_an_emitter() {
    let mut rng = Rng::new(13, 0);
    let mut seen = 0;
    let mut seen_mesh = 0;
    for (name, scene, field) in scenes_with_mesh_emitter(&mut rng) {
        let accel = Accel::new(&scene);
        // An instanced emissive mesh is not tested alone: its rays take the closest hit.
        assert_eq!(
            accel.emitters_testable_alone(),
            name != "instanced, mesh light",
            "{name}"
        );
        if !accel.emitters_testable_alone() {
            continue;
        }
        // Rays aimed at the lights as well as the test's own rays.
        let mut rays: Vec<Ray> = rays(&mut rng, &field).into_iter().map(|r| r.0).collect();
        for l in &scene.area_lights {
            let target = match l.shape {
                AreaShape::Quad {
                    corner,
                    edge_u,
                    edge_v,
                } => corner + edge_u * rng.uniform() + edge_v * rng.uniform(),
                AreaShape::Disc { center, .. } | AreaShape::Sphere { center, .. } => center,
                // A point inside one of the mesh's triangles (its lamp is not moved).
                AreaShape::Mesh { object } => {
                    let mesh = &scene.objects[object].mesh;
                    let t = mesh.indices[rng.next_u32() as usize % mesh.indices.len()];
                    let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                    // Rays at the triangles' corners and edges (the emitters' box is
                    // tight there) and along the axes through them, as well as inside.
                    for p in [a, b, c, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5] {
                        for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                            rays.push(Ray::new(p - axis * 3.0, axis, f32::INFINITY));
                            let o =
                                p + Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
                            rays.push(Ray::new(o, p - o, f32::INFINITY));
                            // Moving in a plane through the corner or edge point.
                            rays.push(Ray::new(
                                p - axis.cross(Vec3::ONE) * 2.0,
                                axis.cross(Vec3::ONE),
                                f32::INFINITY,
                            ));
                        }
                    }
                    (a + b + c) / 3.0
                }
            };
            for _ in 0..500 {
                let o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 8.0 - 4.0;
                rays.push(Ray::new(o, target - o, f32::INFINITY));
            }
        }
        for ray in rays {
            let want = accel
                .intersect(&ray)
                .filter(|h| accel.hit_light(h).is_some());
            assert_eq!(accel.visible_emitter(&ray), want, "{name}: {ray:?}");
            seen += want.is_some() as usize;
            seen_mesh += want.is_some_and(|h| !accel.analytic.contains(&h.inst)) as usize;
        }
    }
    assert!(seen > 100, "only {seen} rays saw an emitter");
    assert!(
        seen_mesh > 100,
        "only {seen_mesh} rays saw the mesh emitter"
    );
}

#[test]
fn any_hit_agrees_with_closest_hit() {
    let mut rng = Rng::new(12, 0);
    for (name, scene, field) in scenes(&mut rng) {
        let accel = Accel::new(&scene);
        let (mut blocked, mut clear) = (0, 0);
        for (ray, _) in rays(&mut rng, &field) {
            // Segments ending before, at about, and beyond the closest hit.
            let t = accel.intersect(&ray).map_or(10.0, |h| h.t);
            for f in [0.5, 0.999, 1.001, 2.0] {
                let seg = Ray::new(ray.o, ray.d, t * f);
                let any = accel.occluded(&seg);
                assert_eq!(any, accel.intersect(&seg).is_some(), "{name}: {seg:?}");
                if any {
                    blocked += 1;
                } else {
                    clear += 1;
                }
            }
        }
        assert!(
            blocked > 1000 && clear > 1000,
            "{name}: {blocked} / {clear}"
        );
    }
}

/// The world-space tree's precomputed face shading agrees with interpolating the vertex
/// normals at the hit (the general path, which instanced meshes and emissive-mesh
/// samples take): the same geometric normal, shading normals within 1e-6; and a
/// hit has a tangent exactly where its mesh has tangents and its material is
/// anisotropic. Faceted walls with vertex normals (Cornell box), smooth and flat
/// teapots, and Ward's brushed steel.
#[test]
fn face_shading_matches_interpolation_and_tangents_follow_anisotropy() {
    for name in [
        "cornell_box",
        "teapot_phong",
        "teapot_flat",
        "brushed_steel_teapot",
    ] {
        let scene = lustre_scene::example(name).unwrap().load().unwrap().scene;
        let accel = Accel::new(&scene);
        let cam = &scene.camera;
        let (mut flat, mut smooth, mut tangents, mut hits) = (0, 0, 0, 0);
        for j in 0..48 {
            for i in 0..64 {
                let film = glam::Vec2::new(
                    (i as f32 + 0.5) * cam.width as f32 / 64.0,
                    (j as f32 + 0.5) * cam.height as f32 / 48.0,
                );
                let (o, d) = cam.ray_through(film);
                let ray = Ray::new(o, d, f32::INFINITY);
                let Some(hit) = accel.intersect(&ray) else {
                    continue;
                };
                let inst = &accel.instances[hit.inst as usize];
                let Shape::Mesh { blas } = inst.shape else {
                    continue;
                };
                let s = accel.surface(&ray, &hit);
                let object = s.object.unwrap();
                let bl = &accel.blas[blas as usize];
                let (_, prim) = bl.ids[hit.slot as usize];
                let t = bl.tris[hit.slot as usize];
                let xf = &accel.objects[object];
                let cross = (t[1] - t[0]).cross(t[2] - t[0]);
                let ng_world = match inst.to_obj {
                    None => cross,
                    Some(_) => xf.normal * cross * xf.det_sign,
                };
                let (ng, ns, _) = accel.shading(object, prim as usize, hit.b1, hit.b2, ng_world);
                assert!(
                    (s.ng - ng).length() < 1e-6,
                    "{name}: ng {:?} vs {ng:?}",
                    s.ng
                );
                assert!(
                    (s.ns - ns).length() < 1e-6,
                    "{name}: ns {:?} vs {ns:?}",
                    s.ns
                );
                let o = &scene.objects[object];
                let anisotropic = scene.materials[o.material]
                    .lobes()
                    .contains(LobeFlags::ANISOTROPIC);
                assert_eq!(
                    s.tangent.is_some(),
                    anisotropic && o.mesh.tangents.is_some(),
                    "{name}: object {}",
                    o.name
                );
                hits += 1;
                tangents += s.tangent.is_some() as usize;
                if inst.to_obj.is_none() {
                    match bl.faces[hit.slot as usize].flat_ns {
                        Some(_) => flat += 1,
                        None => smooth += 1,
                    }
                }
            }
        }
        assert!(hits > 500, "{name}: {hits} hits");
        match name {
            // Every face but the measured left wall, which bends a little (its two
            // triangles share averaged vertex normals), is planar.
            "cornell_box" => assert!(flat > hits * 3 / 4 && smooth > 0, "{flat} {smooth}"),
            "teapot_phong" => assert!(smooth > hits / 4, "{name}: {smooth} smooth"),
            "brushed_steel_teapot" => assert!(tangents > hits / 4, "{tangents} tangents"),
            _ => {}
        }
    }
}

/// The offset scale's plain comparisons give `OFFSET_REL * max(|p|_inf, extent * 1e-3,
/// 1e-6)` with `f32::max`, bit for bit, on points from the origin to far outside the scene,
/// with ties between components and against the floor, for a small, a unit and a huge
/// scene (whose floors are 1e-6 and extent * 1e-3).
#[test]
fn the_offset_scale_is_the_largest_component_or_the_floor() {
    let mut rng = Rng::new(0x0ff5e7, 2);
    for size in [1e-5f32, 1.0, 3e4] {
        let mesh = Arc::new(soup(4, &mut rng));
        let s = scene(
            vec![object(mesh, Mat4::from_scale(Vec3::splat(size)))],
            Vec::new(),
        );
        let accel = Accel::new(&s);
        let floor = (accel.extent * 1e-3).max(1e-6);
        let reference = |p: Vec3| OFFSET_REL * max_abs(p).max(accel.extent * 1e-3).max(1e-6);
        let mut points = vec![
            Vec3::ZERO,
            Vec3::splat(floor),
            Vec3::new(-floor, floor, 0.0),
        ];
        for _ in 0..20_000 {
            let scale = 10f32.powf(rng.uniform() * 16.0 - 8.0) * size;
            let mut p =
                (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0) * scale;
            if rng.uniform() < 0.2 {
                p.y = -p.x; // a tie between two components
            }
            points.push(p);
        }
        for p in points {
            assert_eq!(
                accel.offset_scale(p).to_bits(),
                reference(p).to_bits(),
                "p {p:?}, scene size {size}"
            );
        }
    }
}

/// The 8-wide trees of both leaf sizes (a small soup, up to two packets a leaf, and a big
/// one, one packet a leaf), each the scene's one world tree, against testing every
/// triangle: the closest hit's distance and triangle, and the any hit of segments ending
/// before, at about and beyond it.
#[test]
fn small_and_big_trees_equal_brute_force() {
    let mut rng = Rng::new(14, 0);
    for (name, n) in [("small soup", 50), ("big soup", 3000)] {
        let mesh = Arc::new(soup(n, &mut rng));
        let accel = Accel::new(&scene(vec![object(mesh, Mat4::IDENTITY)], Vec::new()));
        assert!(accel.world_tree.is_some(), "{name}");
        let bl = &accel.blas[0];
        let most = bl.leaf_packs_most();
        assert_eq!(
            most,
            if n as usize <= crate::bvh::SMALL_TREE {
                2
            } else {
                1
            }
        );
        let (mut hits, mut blocked, mut clear) = (0, 0, 0);
        for _ in 0..10_000 {
            let o = uniform_sphere(rng.uniform2()) * (0.2 + 2.0 * rng.uniform());
            // Most rays aimed at a point of a random triangle, the rest anywhere.
            let [a, b, c] = bl.tris[rng.next_u32() as usize % bl.tris.len()];
            let (u, v) = (rng.uniform(), rng.uniform());
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            let d = if rng.uniform() < 0.7 {
                a + (b - a) * u + (c - a) * v - o
            } else {
                uniform_sphere(rng.uniform2())
            };
            let ray = Ray::new(o, d, f32::INFINITY);
            let got = accel.intersect(&ray);
            let want = brute_force(&accel, &ray);
            assert_eq!(got.map(|h| h.t), want.map(|w| w.0), "{name}: {ray:?}");
            if let Some(h) = got {
                hits += 1;
                let tri = &bl.tris[h.slot as usize];
                let scalar = WoopRay::new(ray.o, ray.d).unwrap().triangle(tri, ray.tmax);
                assert_eq!(scalar, Some((h.t, h.b1, h.b2)), "{name}: {ray:?}");
            }
            let t = got.map_or(5.0, |h| h.t);
            for f in [0.5, 0.999, 1.001, 2.0] {
                let seg = Ray::new(ray.o, ray.d, t * f);
                let any = accel.occluded(&seg);
                assert_eq!(any, brute_force(&accel, &seg).is_some(), "{name}: {seg:?}");
                if any {
                    blocked += 1;
                } else {
                    clear += 1;
                }
            }
        }
        assert!(
            hits > 2000 && blocked > 2000 && clear > 2000,
            "{name}: {hits} {blocked} {clear}"
        );
    }
}

/// A ray with any component of its origin or direction infinite or NaN hits nothing and
/// is blocked by nothing, on every path of the queries (the one-lane finiteness test).
#[test]
fn non_finite_rays_meet_nothing() {
    let mut rng = Rng::new(15, 0);
    let mesh = Arc::new(soup(200, &mut rng));
    let one_tree = Accel::new(&scene(
        vec![object(mesh.clone(), Mat4::IDENTITY)],
        Vec::new(),
    ));
    let instanced = Accel::new(&scene(
        vec![
            object(mesh.clone(), Mat4::IDENTITY),
            object(mesh, Mat4::from_translation(Vec3::X)),
        ],
        Vec::new(),
    ));
    let (o, d) = (Vec3::new(0.0, 0.0, -3.0), Vec3::Z);
    // The finite ray hits the soup.
    assert!(one_tree.intersect(&Ray::new(o, d, f32::INFINITY)).is_some());
    for bad in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN] {
        for k in 0..6 {
            let (mut o, mut d) = (o.to_array(), d.to_array());
            if k < 3 {
                o[k] = bad;
            } else {
                d[k - 3] = bad;
            }
            let ray = Ray::new(Vec3::from_array(o), Vec3::from_array(d), f32::INFINITY);
            for accel in [&one_tree, &instanced] {
                assert_eq!(accel.intersect(&ray), None, "{ray:?}");
                assert!(!accel.occluded(&ray), "{ray:?}");
            }
        }
    }
}
