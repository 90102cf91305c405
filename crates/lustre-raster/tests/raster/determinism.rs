//! The image bytes do not depend on the number of threads.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::scene::{Scene, ShadingMode};
use lustre_raster::{render, RasterOptions};
use lustre_scene::shapes::uv_sphere;

fn busy_scene(mode: ShadingMode) -> Scene {
    let cam = camera(Vec3::new(0.3, 0.4, 3.0), Vec3::ZERO, 60.0, 240, 170);
    let mut s = with_shading(scene(cam), mode);
    s.ambient = lustre_core::spectrum::Rgb([0.2; 3]).into();
    s.materials
        .push(phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0));
    s.lights.push(point_light(Vec3::new(2.0, 3.0, 4.0)));
    for i in 0..12 {
        let (x, y, z) = (
            (i % 4) as f32 - 1.5,
            (i / 4) as f32 - 1.0,
            -(i as f32) * 0.35,
        );
        add_transformed(
            &mut s,
            uv_sphere(0.45, 40, 20),
            0,
            Mat4::from_translation(Vec3::new(x * 0.9, y * 0.9, z)),
        );
    }
    // A sphere around the eye's near plane, so clipping runs too, and a coplanar pair.
    add_transformed(
        &mut s,
        uv_sphere(0.3, 24, 12),
        0,
        Mat4::from_translation(Vec3::new(0.35, 0.4, 2.8)),
    );
    add(
        &mut s,
        quad(
            Vec3::new(-3.0, -3.0, -2.0),
            Vec3::new(3.0, -3.0, -2.0),
            Vec3::new(3.0, 3.0, -2.0),
            Vec3::new(-3.0, 3.0, -2.0),
        ),
        0,
    );
    s
}

fn render_with_threads(s: &Scene, threads: usize) -> Film {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| render(s, &RasterOptions::default()))
}

fn bits(f: &Film) -> Vec<u32> {
    f.pixels.iter().flat_map(|p| p.map(f32::to_bits)).collect()
}

#[test]
fn same_bytes_with_one_and_two_threads() {
    for mode in [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::FastPhong,
    ] {
        let s = busy_scene(mode);
        let one = render_with_threads(&s, 1);
        let two = render_with_threads(&s, 2);
        let three = render_with_threads(&s, 3);
        assert!(one.pixels.iter().any(|p| *p != BACKGROUND));
        assert_eq!(bits(&one), bits(&two), "{mode:?}");
        assert_eq!(bits(&one), bits(&three), "{mode:?}");
    }
}

#[test]
fn same_bytes_with_one_two_and_three_threads_with_multisampling() {
    for mode in [
        ShadingMode::Flat,
        ShadingMode::Gouraud,
        ShadingMode::Phong,
        ShadingMode::FastPhong,
    ] {
        for (msaa, sample_shading) in [(4, false), (8, false), (4, true)] {
            let mut s = busy_scene(mode);
            s.settings.msaa = msaa;
            s.settings.sample_shading = sample_shading;
            let one = render_with_threads(&s, 1);
            let two = render_with_threads(&s, 2);
            let three = render_with_threads(&s, 3);
            let label = format!("{mode:?} msaa {msaa} sample shading {sample_shading}");
            assert_eq!(bits(&one), bits(&two), "{label}");
            assert_eq!(bits(&one), bits(&three), "{label}");
            // Antialiasing changes the silhouettes' pixels.
            let plain = render_with_threads(&busy_scene(mode), 1);
            assert_ne!(bits(&one), bits(&plain), "{label}");
        }
    }
}
