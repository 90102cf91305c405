//! Rays along an axis, with both signs of zero in their other components, that start
//! exactly on a face plane of the trees' boxes (the case where a zero direction component
//! meets a plane through the origin): closest hit, any hit and the visible emitter against
//! the brute-force triangle test, on every SIMD level and traversal variant.

use super::tests::brute_force;
use super::*;
use glam::Mat4;
use lustre_core::light::AreaLight;
use lustre_core::mesh::TriangleMesh;
use lustre_core::spectrum::Rgb;
use lustre_testkit::built::{self, triangle_mesh};

/// The unit cube's surface, two triangles a face: every box of its subtrees has faces in
/// the planes 0 and 1.
fn cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    let faces = [
        [0, 2, 6, 4],
        [1, 5, 7, 3],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 6, 7, 5],
    ];
    let indices = faces
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    (p, indices)
}

/// 80 small triangles far from every test ray (coordinates 50 to 60), so that the trees
/// are walked (a small bottom level is tested without its tree).
fn far() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut indices = Vec::new();
    for k in 0..80u32 {
        let c = Vec3::new(
            50.0 + (k % 9) as f32,
            50.0 + (k / 9) as f32,
            50.0 + (k % 7) as f32,
        );
        p.extend([c, c + Vec3::X * 0.5, c + Vec3::Y * 0.5]);
        indices.push([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    (p, indices)
}

fn mesh(parts: &[(Vec<Vec3>, Vec<[u32; 3]>)]) -> Arc<TriangleMesh> {
    let mut p = Vec::new();
    let mut indices = Vec::new();
    for (pp, ii) in parts {
        let base = p.len() as u32;
        p.extend_from_slice(pp);
        indices.extend(ii.iter().map(|t| t.map(|i| i + base)));
    }
    Arc::new(triangle_mesh(p, Vec::new(), indices))
}

/// The triangle (0, 0, 0), (0, 1, 0), (0, 0, 1) with the far ones, the cube with them
/// (flattened), six instances of one mesh of both (translated by whole units along z, so
/// object space keeps the planes exact, and more than a linear top level's items) and the
/// cube as a mesh light beside the far triangles.
fn scenes() -> Vec<(&'static str, Scene)> {
    let lone = (vec![Vec3::ZERO, Vec3::Y, Vec3::Z], vec![[0, 1, 2]]);
    let at =
        |m: &Arc<TriangleMesh>, t: Vec3| built::object(m.clone(), Mat4::from_translation(t), 0);
    let light = AreaLight {
        name: "cube".into(),
        shape: AreaShape::Mesh { object: 0 },
        color: Rgb::WHITE.into(),
        radiance: 1.0,
        two_sided: true,
    };
    let (far_mesh, cube_alone) = (mesh(&[far()]), mesh(&[cube()]));
    let both = mesh(&[cube(), far()]);
    let flat = |m: Arc<TriangleMesh>, lights| {
        built::grey_scene(
            5.0,
            vec![at(&m, Vec3::ZERO), at(&far_mesh, Vec3::ZERO)],
            lights,
        )
    };
    let instances = (0..6)
        .map(|k| at(&both, Vec3::new(0.0, 0.0, 3.0 * k as f32)))
        .collect();
    vec![
        ("lone triangle", flat(mesh(&[lone]), vec![])),
        ("flattened cube", flat(cube_alone.clone(), vec![])),
        ("instanced cubes", built::grey_scene(5.0, instances, vec![])),
        ("emissive cube", flat(cube_alone, vec![light])),
    ]
}

/// Along each axis both ways, from outside the boxes and from their faces, with the other
/// two coordinates on a face (0 or 1) or between (0.5), and either sign of zero in the
/// other two direction components; and the ray from (3, 0, 0) along (-1, -0, -0).
fn rays() -> Vec<Ray> {
    let mut out = vec![Ray::new(
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(-1.0, -0.0, -0.0),
        f32::INFINITY,
    )];
    let coords = [0.0, 0.5, 1.0];
    for a in 0..3 {
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        for sign in [1.0f32, -1.0] {
            let starts = if sign > 0.0 {
                [-3.0, 0.0, 1.0]
            } else {
                [4.0, 1.0, 0.0]
            };
            for start in starts {
                for (&ob, &oc) in coords
                    .iter()
                    .flat_map(|b| coords.iter().map(move |c| (b, c)))
                {
                    for (zb, zc) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
                        let mut o = [0.0; 3];
                        let mut d = [0.0; 3];
                        (o[a], o[b], o[c]) = (start, ob, oc);
                        (d[a], d[b], d[c]) = (sign, zb, zc);
                        out.push(Ray::new(
                            Vec3::from_array(o),
                            Vec3::from_array(d),
                            f32::INFINITY,
                        ));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn axis_rays_from_box_faces_meet_what_brute_force_meets() {
    let top = SimdLevel::detect();
    let levels: Vec<SimdLevel> = [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512]
        .into_iter()
        .filter(|&l| l <= top)
        .collect();
    let mut hits = 0;
    for (name, scene) in scenes() {
        let reference = Accel::new(&scene);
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
        let emissive = !scene.area_lights.is_empty();
        for ray in rays() {
            let want = brute_force(&reference, &ray).map(|(t, _, _)| t);
            hits += want.is_some() as usize;
            for a in &variants {
                let level = a.simd;
                assert_eq!(
                    a.intersect(&ray).map(|h| h.t),
                    want,
                    "{name} {level:?}: {ray:?}"
                );
                for tmax in [f32::INFINITY, want.map_or(1.0, |t| t * 1.5)] {
                    let seg = Ray::new(ray.o, ray.d, tmax);
                    assert_eq!(
                        a.occluded(&seg),
                        want.is_some(),
                        "{name} {level:?}: {seg:?}"
                    );
                }
                if emissive {
                    assert!(a.emitters_testable_alone(), "{name}");
                    assert_eq!(
                        a.visible_emitter(&ray).map(|h| h.t),
                        want,
                        "{name} {level:?}: {ray:?}"
                    );
                }
            }
        }
    }
    assert!(hits > 1000, "only {hits} rays hit");
}
