//! Scenes built in code rather than written as text: the mesh, camera, material and scene
//! values the renderers' tests assemble by hand, each spelled once with the fields a test
//! does not vary.

use lustre_core::camera::{Camera, Projection};
use lustre_core::light::AreaLight;
use lustre_core::material::Material;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::{Object, TriangleMesh};
use lustre_core::scene::{RenderSettings, Scene};
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use lustre_models::lambert::Lambert;
use std::sync::Arc;

/// A mesh of `positions` and `indices` with the per-vertex `normals` given (none: the face
/// normals shade it), no tangents and no texture coordinates.
pub fn triangle_mesh(
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    indices: Vec<[u32; 3]>,
) -> TriangleMesh {
    TriangleMesh {
        positions,
        normals,
        tangents: None,
        uvs: None,
        indices,
    }
}

/// The triangles of a grid of (`nu` + 1) x (`nv` + 1) vertices stored row by row: two per
/// cell, each cell's vertices a, a + 1 along the row and a + row, a + row + 1 on the next.
pub fn grid_triangles(nu: u32, nv: u32) -> Vec<[u32; 3]> {
    let row = nu + 1;
    let mut indices = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = j * row + i;
            indices.push([a, a + row, a + 1]);
            indices.push([a + 1, a + row, a + row + 1]);
        }
    }
    indices
}

/// A perspective camera at `eye` toward `look_at` with +y up and a vertical field of view of
/// `fov_y` radians, clipping at 0.1 and 100; a test that needs other planes or another up
/// overrides those fields.
pub fn perspective(eye: Vec3, look_at: Vec3, fov_y: f32, width: u32, height: u32) -> Camera {
    Camera {
        eye,
        look_at,
        up: Vec3::Y,
        fov_y,
        width,
        height,
        near: 0.1,
        far: 100.0,
        projection: Projection::Perspective,
    }
}

/// A Lambertian material named `name` of reflectance `rgb`.
pub fn lambert(name: &str, rgb: [f32; 3]) -> Material {
    Material::single(
        name,
        "lambert",
        Arc::new(Lambert {
            reflectance: Rgb(rgb).into(),
        }),
    )
}

/// An instance of `mesh` named "o" under `transform`, shaded by material `material`.
pub fn object(mesh: Arc<TriangleMesh>, transform: Mat4, material: usize) -> Object {
    Object {
        name: "o".into(),
        mesh,
        transform,
        material,
    }
}

/// `objects` and `materials` seen by `camera` on black, under no light (the test adds its
/// own), radiometric, with the default render settings.
pub fn scene(camera: Camera, objects: Vec<Object>, materials: Vec<Material>) -> Scene {
    Scene {
        camera,
        objects,
        materials,
        lights: Vec::new(),
        area_lights: Vec::new(),
        background: Rgb::BLACK,
        environment: None,
        ambient: lustre_core::spectrum::FittedRgb::BLACK,
        convention: Convention::Radiometric,
        settings: RenderSettings::default(),
    }
}

/// `objects` (each of material 0, a grey Lambertian of albedo 0.5) and `area_lights` seen by
/// an 8 x 8 camera on the +z axis `distance` from the origin, looking at it (0.8 radians
/// vertically, near plane 0.01): the scenes that exercise an acceleration structure or the
/// emitters rather than a picture.
pub fn grey_scene(distance: f32, objects: Vec<Object>, area_lights: Vec<AreaLight>) -> Scene {
    let camera = Camera {
        near: 0.01,
        ..perspective(Vec3::new(0.0, 0.0, distance), Vec3::ZERO, 0.8, 8, 8)
    };
    Scene {
        area_lights,
        ..scene(camera, objects, vec![lambert("grey", [0.5; 3])])
    }
}
