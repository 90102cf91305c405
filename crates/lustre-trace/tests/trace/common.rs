//! Scene-building helpers shared by the integration tests. Meshes are built here (not by the
//! scene crate) so that the tests pin the exact geometry their tolerances are derived from.
#![allow(dead_code)]

use lustre_core::camera::Camera;
use lustre_core::light::{AreaLight, AreaShape, Falloff, Light, LightKind};
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use lustre_core::scene::Scene;
use lustre_core::spectrum::Rgb;
use lustre_testkit::built::{self, triangle_mesh};
pub use lustre_testkit::built::{object, scene};
use lustre_trace::{Integrator, TraceOptions};
use std::collections::HashMap;
use std::f32::consts::PI;
use std::sync::Arc;

pub fn lambert(rho: f32) -> Material {
    built::lambert("m", [rho; 3])
}

/// A UV sphere (same layout as the scene crate's): `nu` around, `nv` pole to pole, exact
/// normals. Vertices lie on the sphere, faces inside it.
pub fn uv_sphere(radius: f32, nu: u32, nv: u32) -> TriangleMesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for j in 0..=nv {
        let theta = PI * j as f32 / nv as f32;
        for i in 0..=nu {
            let phi = 2.0 * PI * i as f32 / nu as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            positions.push(n * radius);
            normals.push(n);
        }
    }
    let row = nu + 1;
    let mut indices = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = j * row + i;
            let (b, c) = (a + 1, a + row);
            let d = c + 1;
            if j != 0 {
                indices.push([a, c, b]);
            }
            if j != nv - 1 {
                indices.push([b, c, d]);
            }
        }
    }
    triangle_mesh(positions, normals, indices)
}

/// An icosphere with shared vertices (each edge's midpoint made once): a closed,
/// watertight-by-construction mesh.
pub fn icosphere(radius: f32, levels: u32) -> TriangleMesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                positions.push((positions[a as usize] + positions[b as usize]).normalize());
                positions.len() as u32 - 1
            })
        };
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let normals = positions.clone();
    let positions = positions.iter().map(|p| *p * radius).collect();
    triangle_mesh(positions, normals, faces)
}

/// The parallelogram corner + s u + t v as two triangles, normals along u x v.
pub fn quad(corner: Vec3, u: Vec3, v: Vec3) -> TriangleMesh {
    let n = u.cross(v).normalize();
    let positions = vec![corner, corner + u, corner + u + v, corner + v];
    triangle_mesh(positions, vec![n; 4], vec![[0, 1, 2], [0, 2, 3]])
}

/// The square [-half, half]^2 at height z as a [`quad`] facing +z.
pub fn square(half: f32, z: f32) -> TriangleMesh {
    quad(
        Vec3::new(-half, -half, z),
        Vec3::new(2.0 * half, 0.0, 0.0),
        Vec3::new(0.0, 2.0 * half, 0.0),
    )
}

/// An axis-aligned box with 8 shared vertices and no vertex normals (flat, closed).
pub fn cube(lo: Vec3, hi: Vec3) -> TriangleMesh {
    let p = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut indices = Vec::new();
    for [a, b, c, d] in quads {
        indices.push([a, b, c]);
        indices.push([a, c, d]);
    }
    triangle_mesh((0..8).map(p).collect(), Vec::new(), indices)
}

pub fn camera(eye: Vec3, look_at: Vec3, fov_deg: f32, width: u32, height: u32) -> Camera {
    let forward = (look_at - eye).normalize();
    let up = if forward.cross(Vec3::Y).length() < 1e-3 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    Camera {
        eye,
        look_at,
        up,
        fov_y: fov_deg.to_radians(),
        width,
        height,
        near: 0.01,
        far: 1000.0,
        projection: lustre_core::camera::Projection::Perspective,
    }
}

pub fn point_light(position: Vec3, intensity: f32) -> Light {
    Light {
        name: "p".into(),
        kind: LightKind::Point { position },
        color: Rgb::WHITE.into(),
        intensity,
        falloff: Falloff::InverseSquare,
    }
}

pub fn area(shape: AreaShape, radiance: f32, two_sided: bool) -> AreaLight {
    AreaLight {
        name: "a".into(),
        shape,
        color: Rgb::WHITE.into(),
        radiance,
        two_sided,
    }
}

pub fn opts(integrator: Integrator, spp: u32, max_depth: u32) -> TraceOptions<'static> {
    TraceOptions {
        integrator,
        spp,
        seed: 7,
        max_depth,
        crop: None,
        progress: None,
    }
}

pub fn mean(film: &lustre_core::film::Film) -> f64 {
    film.pixels.iter().map(|p| p[1] as f64).sum::<f64>() / film.pixels.len() as f64
}

pub fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

/// The camera of the closed-room scenes: 40 x 30 pixels, inside the room near its z = 4 wall.
pub fn room_camera() -> Camera {
    camera(
        Vec3::new(0.0, 1.0, 3.5),
        Vec3::new(0.0, 1.0, 0.0),
        50.0,
        40,
        30,
    )
}

/// A closed 3 x 2.5 x 5.5 room around `room_camera()`: a box wound inside out, so that its
/// faces look inward.
pub fn room_walls() -> TriangleMesh {
    let mut m = cube(Vec3::new(-1.5, 0.0, -1.5), Vec3::new(1.5, 2.5, 4.0));
    m.indices.iter_mut().for_each(|t| t.swap(1, 2));
    m
}

/// The room's lights: a one-sided 0.8 x 0.8 quad of radiance 5 just under the ceiling and a
/// point light of intensity 2 at (1, 2, 1).
pub fn light_the_room(s: &mut Scene) {
    s.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::new(-0.4, 2.49, -0.4),
            edge_u: Vec3::new(0.8, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 0.0, 0.8),
        },
        5.0,
        false,
    ));
    s.lights.push(point_light(Vec3::new(1.0, 2.0, 1.0), 2.0));
}

/// The bits of every channel of every pixel: equal bits are equal images, NaNs included.
pub fn bits(f: &lustre_core::film::Film) -> Vec<[u32; 3]> {
    f.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

/// The images of `s` with direct light and with paths (4 samples, depth 6) are the same
/// bytes rendered on 1 and on 2 threads, and not black.
pub fn same_bytes_for_one_and_two_threads(s: &Scene) {
    for integ in [Integrator::Direct, Integrator::Path] {
        let o = opts(integ, 4, 6);
        let one = with_threads(1, || lustre_trace::render(s, &o));
        let two = with_threads(2, || lustre_trace::render(s, &o));
        assert_eq!(bits(&one), bits(&two), "{integ:?}");
        assert!(one.pixels.iter().any(|p| p[1] > 0.0));
    }
}

/// The lit closed room of `room_walls` (material 0) seen by `room_camera`, with a UV sphere
/// of radius 0.4 (24 x 12) at each of `balls` (centre, material).
pub fn lit_room(balls: &[(Vec3, usize)], materials: Vec<Material>) -> Scene {
    let ball = Arc::new(uv_sphere(0.4, 24, 12));
    let mut objects = vec![object(Arc::new(room_walls()), Mat4::IDENTITY, 0)];
    for &(centre, material) in balls {
        objects.push(object(
            ball.clone(),
            Mat4::from_translation(centre),
            material,
        ));
    }
    let mut s = scene(room_camera(), objects, materials);
    light_the_room(&mut s);
    s
}

/// The rectangle [-0.3, 0.7] x [0.2, 0.9] at height 1 as a one-sided quad light of radiance
/// 2 facing down, added to `s`: its extents (x0, x1, y0, y1, h).
pub fn add_form_factor_quad(s: &mut Scene) -> (f32, f32, f32, f32, f32) {
    let (x0, x1, y0, y1, h) = (-0.3f32, 0.7f32, 0.2f32, 0.9f32, 1.0f32);
    // edge_u x edge_v points down (toward the receiver).
    s.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::new(x0, y0, h),
            edge_u: Vec3::new(0.0, y1 - y0, 0.0),
            edge_v: Vec3::new(x1 - x0, 0.0, 0.0),
        },
        2.0,
        false,
    ));
    (x0, x1, y0, y1, h)
}
