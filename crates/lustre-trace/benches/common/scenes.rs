//! The benchmark scenes, shared by `benches/trace.rs` and `examples/cornell.rs` (each includes it
//! with `#[path]`), so the figures in docs/trace.md and the Mitsuba comparison render the
//! same thing.
#![allow(dead_code)]

use lustre_core::light::{AreaLight, AreaShape};
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::Object;
use lustre_core::scene::Scene;
use lustre_core::shading::Convention;
use lustre_core::spectrum::Rgb;
use lustre_trace::{Integrator, TraceOptions};
use std::sync::Arc;

/// The light patch of the Cornell data, lowered 0.1 mm under the ceiling (y = 548.8) so the
/// emitter is not coplanar with the ceiling quad.
pub const LIGHT_Y: f32 = 548.7;
pub const LIGHT_RADIANCE: f32 = 15.0;
pub const LIGHT_COLOR: [f32; 3] = [1.0, 0.85, 0.65];

/// The scene crate's `cornell_box` example (measured geometry in mm, the data page's camera,
/// Lambertian white / red / green) with its point light replaced by the area light of the
/// original box: the quad 213..343 x 227..332 under the ceiling, emitting downward.
pub fn cornell_area(width: u32, height: u32) -> Scene {
    let mut s = lustre_scene::example("cornell_box")
        .expect("cornell_box example")
        .load()
        .expect("cornell_box example loads")
        .scene;
    s.camera.width = width;
    s.camera.height = height;
    // The data page's 35 mm lens on 25 mm film, as compare/mitsuba_cornell.py's Mitsuba
    // scene has it (the example narrows the view to stay inside the box's front edges).
    s.camera.fov_y = 39.31f32.to_radians();
    s.lights.clear();
    s.convention = Convention::Radiometric;
    s.area_lights.push(AreaLight {
        name: "ceiling_light".into(),
        // edge_u x edge_v = (130, 0, 0) x (0, 0, 105) points down (-y).
        shape: AreaShape::Quad {
            corner: Vec3::new(213.0, LIGHT_Y, 227.0),
            edge_u: Vec3::new(130.0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 0.0, 105.0),
        },
        color: Rgb(LIGHT_COLOR).into(),
        radiance: LIGHT_RADIANCE,
        two_sided: false,
    });
    s
}

/// The options the Cornell figures and the Mitsuba comparison render with: `spp` samples
/// per pixel from seed `seed`, paths of at most 8 bounces (Mitsuba's max_depth 9), the
/// whole frame, no progress line.
pub fn cornell_options(integrator: Integrator, spp: u32, seed: u64) -> TraceOptions<'static> {
    TraceOptions {
        integrator,
        spp,
        seed,
        max_depth: 8,
        crop: None,
        progress: None,
    }
}

/// The sphere grid of the rendering-framework issue: 10 x 10 `uv_sphere(0.45, 140, 70)`
/// spaced 1.0, camera at (0, 0, 12), fov 45, 1920 x 1080, one point light. `shared` makes
/// all spheres instances of one mesh (as the scene crate's `bench_spheres` does);
/// otherwise each has its own copy, which the BVH flattens into one world-space tree.
pub fn sphere_grid(shared: bool) -> Scene {
    let mut s = lustre_scene::example("bench_spheres")
        .expect("bench_spheres example")
        .load()
        .expect("bench_spheres example loads")
        .scene;
    if !shared {
        let mesh = lustre_scene::shapes::uv_sphere(0.45, 140, 70);
        s.objects = s
            .objects
            .iter()
            .map(|o| Object {
                mesh: Arc::new(mesh.clone()),
                ..o.clone()
            })
            .collect();
    }
    let _ = Mat4::IDENTITY;
    s
}
