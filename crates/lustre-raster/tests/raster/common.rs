//! Scenes built in code for the raster tests.
#![allow(dead_code)]

use lustre_core::brdf::Brdf;
use lustre_core::camera::Camera;
use lustre_core::film::Film;
use lustre_core::light::{Falloff, Light, LightKind};
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec2, Vec3, Vec4};
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::scene::{Scene, ShadingMode};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use lustre_models::phong::Phong;
use lustre_testkit::built;
use std::sync::Arc;

pub const BACKGROUND: [f32; 3] = [0.25, 0.5, 0.75];

pub fn camera(eye: Vec3, look_at: Vec3, fov_deg: f32, width: u32, height: u32) -> Camera {
    built::perspective(eye, look_at, fov_deg.to_radians(), width, height)
}

/// An empty scene seen by `camera` on the blue-grey `BACKGROUND`, classic convention.
pub fn scene(camera: Camera) -> Scene {
    Scene {
        background: Rgb(BACKGROUND),
        convention: Convention::Classic,
        ..built::scene(camera, Vec::new(), Vec::new())
    }
}

pub fn lambert(reflectance: [f32; 3]) -> Material {
    built::lambert("lambert", reflectance)
}

pub fn phong(color: [f32; 3], ka: f32, kd: f32, ks: f32, n: f32) -> Material {
    let brdf: Arc<dyn Brdf> = Arc::new(Phong {
        color: Rgb(color).into(),
        ka,
        kd,
        ks,
        n,
        normalized: false,
    });
    Material::single("phong", "phong", brdf)
}

pub fn point_light(position: Vec3) -> Light {
    Light {
        name: "point".into(),
        kind: LightKind::Point { position },
        color: Rgb::WHITE.into(),
        intensity: 1.0,
        falloff: Falloff::None,
    }
}

/// A light travelling along `direction`.
pub fn directional_light(direction: Vec3) -> Light {
    Light {
        name: "sun".into(),
        kind: LightKind::Directional {
            direction: direction.normalize(),
        },
        color: Rgb::WHITE.into(),
        intensity: 1.0,
        falloff: Falloff::None,
    }
}

/// A mesh from positions and triangles, every vertex normal the given one.
pub fn mesh(positions: Vec<Vec3>, indices: Vec<[u32; 3]>, normal: Vec3) -> TriangleMesh {
    let normals = vec![normal; positions.len()];
    built::triangle_mesh(positions, normals, indices)
}

/// A quad a, b, c, d (counter-clockwise seen from the front) as two triangles.
pub fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> TriangleMesh {
    let n = (b - a).cross(c - a).normalize();
    mesh(vec![a, b, c, d], vec![[0, 1, 2], [0, 2, 3]], n)
}

/// The square [-half, half]^2 at z = 0, facing +z.
pub fn square_at_z0(half: f32) -> TriangleMesh {
    quad(
        Vec3::new(-half, -half, 0.0),
        Vec3::new(half, -half, 0.0),
        Vec3::new(half, half, 0.0),
        Vec3::new(-half, half, 0.0),
    )
}

pub fn add(scene: &mut Scene, mesh: TriangleMesh, material: usize) {
    add_transformed(scene, mesh, material, Mat4::IDENTITY);
}

pub fn add_transformed(scene: &mut Scene, mesh: TriangleMesh, material: usize, transform: Mat4) {
    let name = format!("object{}", scene.objects.len());
    scene.objects.push(Object {
        name,
        mesh: Arc::new(mesh),
        transform,
        material,
    });
}

/// The largest difference between two films of one size, over every channel of every pixel.
pub fn max_difference(a: &Film, b: &Film) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
        .fold(0.0, f32::max)
}

pub fn with_shading(mut scene: Scene, mode: ShadingMode) -> Scene {
    scene.settings.shading = mode;
    scene
}

/// Screen position (x, y, depth, 1/w) of a world point.
pub fn project(camera: &Camera, p: Vec3) -> Vec4 {
    camera.clip_to_screen(camera.view_projection() * p.extend(1.0))
}

/// The ray through the centre of pixel (x, y).
pub fn pixel_ray(camera: &Camera, x: u32, y: u32) -> (Vec3, Vec3) {
    camera.ray_through(Vec2::new(x as f32 + 0.5, y as f32 + 0.5))
}

pub fn is_background(film: &Film, x: u32, y: u32) -> bool {
    film.get(x, y) == BACKGROUND
}

/// Screen-space barycentric weights of point p in the triangle (a, b, c) (2D).
pub fn barycentric(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> [f32; 3] {
    let area = (b - a).perp_dot(c - a);
    let l1 = (p - a).perp_dot(c - a) / area;
    let l2 = (b - a).perp_dot(p - a) / area;
    [1.0 - l1 - l2, l1, l2]
}

/// A camera looking at the plane z = 0 from (0, 0, 10) with a 90 degree square view, and the
/// world point on that plane that projects to screen position (sx, sy).
pub fn screen_plane_camera(size: u32) -> Camera {
    camera(Vec3::new(0.0, 0.0, 10.0), Vec3::ZERO, 90.0, size, size)
}

pub fn screen_to_plane(size: u32, sx: f32, sy: f32) -> Vec3 {
    let half = size as f32 / 2.0;
    Vec3::new((sx / half - 1.0) * 10.0, (1.0 - sy / half) * 10.0, 0.0)
}

/// A small deterministic generator for jitter.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next_f32(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}
