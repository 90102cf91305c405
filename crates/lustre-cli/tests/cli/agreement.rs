//! The two renderers agree where physics says they must: on direct light from the lecture's
//! lights, the rasterizer (one sample at each pixel centre) and the ray tracer (many samples
//! under a tent filter) compute the same radiance, because both call the one lighting
//! function. They differ only at silhouettes and light-cone edges, where the tracer's pixel
//! filter averages and the rasterizer point-samples.
//!
//! Tolerance: pixels within 2% of the image's maximum value, for 98% of the pixels without
//! shadows and 96% with them (shadow boundaries are edges too; at 200 pixels across they are
//! about 3% of the image).

use lustre_core::film::Film;
use lustre_core::scene::Scene;

fn load(name: &str, width: u32) -> Scene {
    let mut s = lustre_scene::example(name).unwrap().load().unwrap().scene;
    let aspect = s.camera.height as f32 / s.camera.width as f32;
    s.camera.width = width;
    s.camera.height = (width as f32 * aspect).round() as u32;
    s
}

fn traced(scene: &Scene, spp: u32) -> Film {
    let mut opts = lustre_trace::TraceOptions::from_scene(scene);
    opts.integrator = lustre_trace::Integrator::Direct;
    opts.spp = spp;
    opts.max_depth = 1;
    lustre_trace::render(scene, &opts)
}

fn agree(a: &Film, b: &Film, what: &str, required: f64) {
    let peak = a
        .pixels
        .iter()
        .flat_map(|p| p.iter().copied())
        .fold(0f32, f32::max)
        .max(1e-6);
    let within = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| (0..3).all(|k| (p[k] - q[k]).abs() <= 0.02 * peak))
        .count();
    let share = within as f64 / a.pixels.len() as f64;
    assert!(
        share >= required,
        "{what}: only {:.2}% of pixels agree",
        100.0 * share
    );
}

#[test]
fn raster_and_tracer_agree_without_shadows_where_none_can_exist() {
    // Convex spheres apart from each other cannot shadow anything.
    let scene = load("plastic_spheres", 220);
    // Remove the floor so that nothing can be in shadow.
    let mut scene = scene;
    scene.objects.retain(|o| o.name != "floor");
    let raster = lustre_raster::render(&scene, &Default::default());
    agree(&raster, &traced(&scene, 16), "plastic spheres", 0.98);
}

#[test]
fn raster_with_shadow_rays_agrees_with_the_tracer() {
    // The lights scene: a directional, a point and a spot light, objects casting shadows on
    // the floor.
    let mut scene = load("lights", 200);
    scene.settings.raster_shadows = true;
    let tester = lustre_trace::ShadowTester::new(&scene);
    let visible =
        |p, ng, inc: &lustre_core::light::Incidence| tester.visible_from_surface(p, ng, inc);
    let raster = lustre_raster::render(
        &scene,
        &lustre_raster::RasterOptions {
            progress: None,
            visibility: Some(&visible),
            ..Default::default()
        },
    );
    let trace = traced(&scene, 16);
    agree(&raster, &trace, "lights with shadows", 0.96);
    // And the shadows are really there: without them the images differ.
    let unshadowed = lustre_raster::render(&scene, &Default::default());
    let differing = unshadowed
        .pixels
        .iter()
        .zip(&raster.pixels)
        .filter(|(p, q)| (p[0] - q[0]).abs() > 0.05)
        .count();
    assert!(differing > 200, "only {differing} pixels are shadowed");
}
