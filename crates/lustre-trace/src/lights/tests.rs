//! Emissive meshes sampled from their triangles made once give exactly what rebuilding each
//! sampled triangle from the mesh gives: the same points, normals, radiance and densities.

use super::*;
use glam::{Mat4, Quat};
use lustre_core::light::{AreaLight, AreaShape};
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::sampling::Rng;
use lustre_core::spectrum::Rgb;
use lustre_testkit::built::{self, grid_triangles, triangle_mesh};
use std::sync::Arc;

/// A unit UV sphere with its exact vertex normals times `normal_scale` (not unit, or
/// inward where it is negative).
fn sphere(nu: u32, nv: u32, normal_scale: f32) -> TriangleMesh {
    let mut positions = Vec::new();
    for j in 0..=nv {
        let theta = PI * j as f32 / nv as f32;
        for i in 0..=nu {
            let phi = 2.0 * PI * i as f32 / nu as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ));
        }
    }
    let normals = positions.iter().map(|p| *p * normal_scale).collect();
    triangle_mesh(positions, normals, grid_triangles(nu, nv))
}

/// Random triangles with random vertex normals: many of them lean across their faces.
fn leaning(n: u32, rng: &mut Rng) -> TriangleMesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    for k in 0..n {
        let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
        for _ in 0..3 {
            positions.push(c + lustre_core::sampling::uniform_sphere(rng.uniform2()) * 0.4);
            normals.push(lustre_core::sampling::uniform_sphere(rng.uniform2()));
        }
        indices.push([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    triangle_mesh(positions, normals, indices)
}

fn scene(objects: Vec<Object>) -> Scene {
    let area_lights = (0..objects.len())
        .map(|object| AreaLight {
            name: format!("light {object}"),
            shape: AreaShape::Mesh { object },
            color: Rgb([1.0, 0.8, 0.6]).into(),
            radiance: 1.0 + object as f32,
            two_sided: object % 2 == 0,
        })
        .collect();
    built::grey_scene(9.0, objects, area_lights)
}

fn object(mesh: TriangleMesh, transform: Mat4) -> Object {
    built::object(Arc::new(mesh), transform, 0)
}

/// [`Emitters::sample_at`] as it reads a mesh light: the sampled triangle rebuilt from the
/// mesh ([`Accel::world_triangle`]) and its normal from [`Accel::shading`].
fn sample_rebuilt(
    em: &Emitters,
    accel: &Accel,
    x: Vec3,
    u_sel: f32,
    u: Vec2,
) -> Option<LightSample> {
    let i = pick(&em.cdf, u_sel);
    let sel = em.pmf[i];
    let EmShape::Mesh {
        object,
        prims,
        cdf,
        area,
        ..
    } = &em.list[i].shape
    else {
        unreachable!("every light of these scenes is a mesh")
    };
    let (k, u) = pick_triangle(cdf, *area, u);
    let (t, n_world) = accel.world_triangle(*object, prims[k] as usize)?;
    let (p, b1, b2) = point_on_triangle(t, u);
    let (n, _, _) = accel.shading(*object, prims[k] as usize, b1, b2, n_world);
    let (wi, dist2, cos_l) = toward(x, p, n)?;
    Some(LightSample {
        wi,
        p,
        n,
        le: em.le(i, n, -wi),
        pdf: sel * (1.0 / area) * dist2 / cos_l,
    })
}

fn bits(s: &Option<LightSample>) -> Option<[u32; 14]> {
    s.map(|s| {
        let v = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        let [a, b, c] = v(s.wi);
        let [d, e, f] = v(s.p);
        let [g, h, i] = v(s.n);
        let l = s.le.0.map(f32::to_bits);
        [
            a,
            b,
            c,
            d,
            e,
            f,
            g,
            h,
            i,
            l[0],
            l[1],
            l[2],
            l[3],
            s.pdf.to_bits(),
        ]
    })
}

#[test]
fn mesh_lights_sample_their_prepared_triangles_as_the_rebuilt_ones() {
    let mut rng = Rng::new(17, 3);
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let turned = Mat4::from_scale_rotation_translation(
        Vec3::new(0.5, 2.0, 1.5),
        Quat::from_rotation_y(0.7),
        Vec3::new(0.3, -0.2, 0.1),
    );
    let mut faceted = sphere(12, 6, 1.0);
    faceted.normals.clear();
    let s = scene(vec![
        object(sphere(24, 12, 1.0), Mat4::IDENTITY),
        object(sphere(16, 8, -3.0), turned),
        object(faceted, mirror),
        object(leaning(40, &mut rng), Mat4::IDENTITY),
        object(leaning(40, &mut rng), mirror * turned),
    ]);
    let accel = Accel::new(&s);
    let em = Emitters::new(&s, &accel, &EvalContext::RGB);
    let mut per_point = 0;
    for e in &em.list {
        let EmShape::Mesh { tris, .. } = &e.shape else {
            panic!("every light of this scene is a mesh")
        };
        per_point += tris.iter().filter(|t| t.ng.is_none()).count();
    }
    // The leaning meshes keep some triangles whose normal is found per sample, and the
    // spheres none: both branches are compared below.
    assert!(
        per_point > 10,
        "{per_point} triangles with a normal per point"
    );
    let mut samples = 0;
    for _ in 0..200_000 {
        let x = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 8.0 - 4.0;
        let (u_sel, u) = (rng.uniform(), rng.uniform2());
        let got = em.sample_at(&accel, x, u_sel, u, &EvalContext::RGB);
        let want = sample_rebuilt(&em, &accel, x, u_sel, u);
        assert_eq!(bits(&got), bits(&want), "x {x}, u_sel {u_sel}, u {u}");
        samples += got.is_some() as u32;
    }
    assert!(samples > 190_000);
}
