//! The wavefront schedule against the batch one: the same bits, for every wave size and
//! thread count.

use super::Schedule;
use crate::{render_window_scheduled, Integrator, TraceOptions};
use lustre_core::film::Film;
use lustre_core::scene::{PixelFilter, SamplerKind, Scene};

fn example(name: &str, width: u32, height: u32) -> Scene {
    let path = format!("{}/../../examples/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let mut scene = lustre_scene::load_file(std::path::Path::new(&path))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .scene;
    scene.camera.width = width;
    scene.camera.height = height;
    scene
}

fn opts(integrator: Integrator, spp: u32, crop: Option<[u32; 4]>) -> TraceOptions<'static> {
    TraceOptions {
        integrator,
        spp,
        seed: 5,
        max_depth: 6,
        crop,
        progress: None,
    }
}

fn bits(film: &Film) -> Vec<[u32; 3]> {
    film.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn lit(film: &Film) -> usize {
    film.pixels
        .iter()
        .filter(|p| p.iter().any(|&v| v > 0.0))
        .count()
}

/// Every example family the tracer carries (area and lecture lights, mirrors, glass with
/// absorbing interiors, measured and subsurface materials, textures under an environment,
/// anisotropic metal, spectral dispersion), both integrators, both pixel filters, both
/// samplers: the wavefront image is the batch image, bit for bit.
#[test]
fn the_wavefront_gives_the_batch_image_bit_for_bit() {
    let names = [
        "cornell_box",
        "cornell_box_area",
        "cornell_box_measured",
        "glass_cornell",
        "goblet",
        "lights",
        "subsurface_marble",
        "bricks",
        "studio_showcase",
        "brushed_steel_teapot",
        "copper_roughness",
        "plastic_spheres",
        "prism_spectrum",
    ];
    for name in names {
        let mut scene = example(name, 20, 14);
        for (integrator, sampler, filter) in [
            (Integrator::Path, SamplerKind::Sobol, PixelFilter::Splat),
            (
                Integrator::Direct,
                SamplerKind::Independent,
                PixelFilter::Importance,
            ),
        ] {
            scene.settings.sampler = sampler;
            scene.settings.pixel_filter = filter;
            let o = opts(integrator, 3, None);
            let (batch, _) = render_window_scheduled(&scene, &o, Schedule::Batch);
            let (wave, _) = render_window_scheduled(&scene, &o, Schedule::Wavefront { wave: 97 });
            assert!(
                lit(&batch) > batch.pixels.len() / 20,
                "{name} {integrator:?}: {} of {} pixels lit",
                lit(&batch),
                batch.pixels.len()
            );
            assert!(
                bits(&batch) == bits(&wave),
                "{name} {integrator:?} {sampler:?} {filter:?}: the schedules differ"
            );
        }
    }
}

/// The same bytes for any wave size, thread count and crop: a wave holds the samples of
/// consecutive pixels of one row, and a path's value never depends on its neighbours.
#[test]
fn the_wavefront_image_is_the_same_for_any_wave_size_thread_count_and_crop() {
    let scene = example("cornell_box_area", 33, 21);
    let o = opts(Integrator::Path, 4, None);
    let (reference, _) = render_window_scheduled(&scene, &o, Schedule::Wavefront { wave: 1024 });
    assert!(lit(&reference) > reference.pixels.len() / 2);
    for (wave, threads) in [(1, 1), (7, 3), (130, 2), (4096, 4)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let (film, _) =
            pool.install(|| render_window_scheduled(&scene, &o, Schedule::Wavefront { wave }));
        assert!(
            bits(&film) == bits(&reference),
            "wave {wave}, {threads} threads: another image"
        );
    }
    // Two crops, traced separately, are the whole image's pixels.
    let parts: Vec<(Film, [u32; 4])> = [[0, 0, 33, 9], [0, 9, 33, 21]]
        .into_iter()
        .map(|c| {
            render_window_scheduled(
                &scene,
                &opts(Integrator::Path, 4, Some(c)),
                Schedule::Wavefront { wave: 50 },
            )
        })
        .collect();
    let merged = crate::merge(&parts, 33, 21).expect("the crops tile the image");
    assert!(bits(&merged) == bits(&reference));
}

/// The scene setting reaches the renderer: `trace_schedule = "wavefront"` renders through
/// the wavefront (the same image as the batch schedule, so the setting is checked by the
/// schedule it maps to, and the render by its bytes).
#[test]
fn the_trace_schedule_setting_picks_the_schedule() {
    use lustre_core::scene::TraceSchedule;
    assert_eq!(
        Schedule::from_setting(TraceSchedule::Wavefront),
        Schedule::Wavefront { wave: super::WAVE }
    );
    assert_eq!(
        Schedule::from_setting(TraceSchedule::Batch),
        Schedule::Batch
    );
    let mut scene = example("cornell_box", 16, 12);
    let o = opts(Integrator::Path, 2, None);
    scene.settings.trace_schedule = TraceSchedule::Wavefront;
    let by_setting = crate::render(&scene, &o);
    let (by_batch, _) = render_window_scheduled(&scene, &o, Schedule::Batch);
    assert!(bits(&by_setting) == bits(&by_batch));
}

/// Motion blur renders each instant as its own scene, so it runs under the scene's schedule
/// too: the wavefront gives the batch's blurred image, bit for bit.
#[test]
fn motion_blur_under_the_wavefront_is_the_batch_image() {
    use lustre_core::scene::TraceSchedule;
    let still = example("cornell_box_area", 18, 12);
    let mut moved = still.clone();
    moved.camera.eye += glam::Vec3::new(15.0, 0.0, 0.0);
    let o = opts(Integrator::Path, 4, None);
    let under = |schedule: TraceSchedule| {
        let slices: Vec<Scene> = [&still, &moved]
            .into_iter()
            .map(|s| {
                let mut s = s.clone();
                s.settings.trace_schedule = schedule;
                s
            })
            .collect();
        crate::motion::render_motion_window(&slices, &o).0
    };
    let batch = under(TraceSchedule::Batch);
    let wave = under(TraceSchedule::Wavefront);
    assert!(lit(&batch) > batch.pixels.len() / 2);
    assert!(bits(&batch) == bits(&wave));
}

/// With a sample clamp the paths keep their indirect light apart in both schedules alike:
/// the wavefront image is still the batch image, in RGB and spectral mode, and the clamp
/// changes it (the glass box's caustics exceed the limit).
#[test]
fn the_wavefront_clamps_samples_as_the_batch_does() {
    use lustre_core::spectrum::ColorMode;
    for mode in [ColorMode::Rgb, ColorMode::Spectral] {
        let name = format!("glass_cornell ({mode:?})");
        let mut scene = example("glass_cornell", 20, 14);
        scene.settings.color_mode = mode;
        let o = opts(Integrator::Path, 3, None);
        let (unclamped, _) = render_window_scheduled(&scene, &o, Schedule::Batch);
        scene.settings.sample_clamp = Some(0.5);
        let (batch, _) = render_window_scheduled(&scene, &o, Schedule::Batch);
        let (wave, _) = render_window_scheduled(&scene, &o, Schedule::Wavefront { wave: 61 });
        assert!(lit(&batch) > batch.pixels.len() / 20, "{name}");
        assert!(bits(&batch) == bits(&wave), "{name}: the schedules differ");
        assert!(
            bits(&batch) != bits(&unclamped),
            "{name}: the clamp changed nothing"
        );
    }
}
