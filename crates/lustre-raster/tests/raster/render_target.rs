//! A render target kept across frames gives, frame after frame, the bytes of a fresh render
//! of each frame's scene, whatever it held before, whatever the sizes and the thread count;
//! an 8-bit target holds the bytes of the linear film's PNG.

use crate::common::*;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::scene::{Scene, ShadingMode, ToneMap};
use lustre_core::spectrum::Rgb;
use lustre_raster::{
    render, render_cancellable, render_into, render_into_cancellable, RasterOptions, RenderTarget,
    TargetFormat,
};
use lustre_scene::shapes::uv_sphere;
use std::sync::atomic::AtomicBool;

/// Spheres in front of a quad at `width` x `height`; `bright` lights them far above 1 (so
/// that the 8-bit encodings clamp and tone map).
fn spheres(width: u32, height: u32, mode: ShadingMode, bright: bool) -> Scene {
    spheres_of(width, height, mode, bright, 30)
}

/// As [`spheres`], each sphere of `segments` x `segments / 2` quads.
fn spheres_of(width: u32, height: u32, mode: ShadingMode, bright: bool, segments: u32) -> Scene {
    let cam = camera(Vec3::new(0.2, 0.3, 3.0), Vec3::ZERO, 55.0, width, height);
    let mut s = with_shading(scene(cam), mode);
    s.ambient = Rgb([0.15; 3]).into();
    s.materials
        .push(phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0));
    let mut light = point_light(Vec3::new(2.0, 3.0, 4.0));
    if bright {
        light.intensity = 6.0;
    }
    s.lights.push(light);
    for i in 0..5 {
        let x = i as f32 * 0.5 - 1.0;
        add_transformed(
            &mut s,
            uv_sphere(0.3, segments, segments / 2),
            0,
            Mat4::from_translation(Vec3::new(x, 0.2 * i as f32 - 0.4, -0.3 * i as f32)),
        );
    }
    add(
        &mut s,
        quad(
            Vec3::new(-1.5, -1.5, -1.5),
            Vec3::new(1.5, -1.5, -1.5),
            Vec3::new(1.5, 0.5, -1.5),
            Vec3::new(-1.5, 0.5, -1.5),
        ),
        0,
    );
    s
}

/// Frames of different scenes and sizes (not multiples of the tile size; one with no
/// pixels), backgrounds (a colour, black, the sky) and sample counts.
fn frames() -> Vec<Scene> {
    let mut black = spheres(200, 70, ShadingMode::Gouraud, false);
    black.background = Rgb([0.0; 3]);
    let mut sky = spheres(97, 61, ShadingMode::Phong, false);
    sky.environment = lustre_core::environment::named("sky");
    sky.settings.msaa = 4;
    let mut empty = spheres(0, 40, ShadingMode::Phong, false);
    empty.objects.clear();
    vec![
        spheres(150, 100, ShadingMode::Phong, false),
        black,
        sky,
        empty,
        spheres(150, 100, ShadingMode::Phong, true),
        spheres(33, 150, ShadingMode::Flat, true),
        spheres(150, 100, ShadingMode::FastPhong, false),
    ]
}

fn bits(pixels: &[[f32; 3]]) -> Vec<[u32; 3]> {
    pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn in_pool<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(work)
}

#[test]
fn a_kept_linear_target_gives_a_fresh_render_s_bytes_frame_after_frame() {
    let mut target = RenderTarget::new(TargetFormat::Linear);
    assert_eq!((target.width(), target.height()), (0, 0));
    for (i, s) in frames().iter().enumerate() {
        render_into(s, &RasterOptions::default(), &mut target);
        let fresh = render(s, &RasterOptions::default());
        let film = target.film().expect("a linear target holds a film");
        assert_eq!((film.width, film.height), (s.camera.width, s.camera.height));
        assert_eq!((target.width(), target.height()), (film.width, film.height));
        assert_eq!(bits(&film.pixels), bits(&fresh.pixels), "frame {i}");
        assert!(target.rgba8().is_none());
    }
}

/// Frames whose working arrays differ in size and kind: many setup chunks then few and
/// back, vertex intensities (Gouraud) kept or not, triangles cut by the near plane (the
/// setup's clipped vertices) in some frames only, one sample per pixel or four.
fn frames_of_every_size() -> Vec<Scene> {
    let mut inside = spheres_of(120, 90, ShadingMode::Phong, false, 60);
    // The eye inside the first sphere: its triangles cross the near plane.
    inside.camera = camera(Vec3::new(-1.0, -0.4, 0.05), Vec3::ZERO, 70.0, 120, 90);
    let mut dense_msaa = spheres_of(160, 96, ShadingMode::Phong, false, 120);
    dense_msaa.settings.msaa = 4;
    let mut empty = spheres(64, 64, ShadingMode::Phong, false);
    empty.objects.clear();
    // An object without a material: its vertices get the defaults in the kept arrays.
    let mut unshaded = spheres_of(160, 96, ShadingMode::Gouraud, false, 120);
    let missing = unshaded.materials.len();
    unshaded.objects[0].material = missing;
    vec![
        spheres_of(160, 96, ShadingMode::Phong, false, 120),
        unshaded,
        spheres_of(40, 30, ShadingMode::Gouraud, false, 8),
        inside,
        spheres_of(160, 96, ShadingMode::Gouraud, false, 120),
        empty,
        spheres_of(90, 200, ShadingMode::Flat, true, 16),
        dense_msaa,
        spheres_of(160, 96, ShadingMode::Phong, false, 120),
        spheres_of(40, 30, ShadingMode::Phong, false, 8),
    ]
}

#[test]
fn a_kept_target_gives_fresh_bytes_after_larger_and_smaller_frames() {
    let formats = [
        TargetFormat::Linear,
        TargetFormat::Srgb8 {
            exposure: 0.0,
            tonemap: ToneMap::Clamp,
        },
    ];
    let frames = frames_of_every_size();
    for format in formats {
        let mut target = RenderTarget::new(format);
        // Twice through: the second pass starts from the arrays the last frame left.
        for (i, s) in frames.iter().chain(&frames).enumerate() {
            render_into(s, &RasterOptions::default(), &mut target);
            let fresh = render(s, &RasterOptions::default());
            let label = format!("frame {i}, {format:?}");
            match target.film() {
                Some(film) => assert_eq!(bits(&film.pixels), bits(&fresh.pixels), "{label}"),
                None => {
                    let want = fresh.to_srgb8(0.0, ToneMap::Clamp);
                    let rgba = target.rgba8().expect("an 8-bit target holds bytes");
                    let rgb: Vec<u8> = rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
                    assert!(rgb == want, "{label}");
                }
            }
        }
    }
}

#[test]
fn an_srgb8_target_holds_the_bytes_of_the_linear_film_s_png() {
    for (exposure, tonemap) in [
        (0.0, ToneMap::Clamp),
        (1.5, ToneMap::Clamp),
        (-0.5, ToneMap::Reinhard),
    ] {
        let mut target = RenderTarget::new(TargetFormat::Srgb8 { exposure, tonemap });
        for (i, s) in frames().iter().enumerate() {
            render_into(s, &RasterOptions::default(), &mut target);
            let want = render(s, &RasterOptions::default()).to_srgb8(exposure, tonemap);
            let rgba = target.rgba8().expect("an 8-bit target holds bytes");
            let label = format!("frame {i}, exposure {exposure}, {tonemap:?}");
            assert_eq!(rgba.len() * 3, want.len(), "{label}");
            assert!(rgba.iter().all(|p| p[3] == 255), "{label}");
            let rgb: Vec<u8> = rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
            assert!(rgb == want, "{label}");
            assert!(target.film().is_none());
            assert_eq!(target.width(), s.camera.width);
        }
    }
}

#[test]
fn kept_targets_give_the_same_bytes_for_any_thread_count() {
    let run = |threads: usize| {
        in_pool(threads, || {
            let mut linear = RenderTarget::new(TargetFormat::Linear);
            let mut display = RenderTarget::new(TargetFormat::Srgb8 {
                exposure: 0.0,
                tonemap: ToneMap::Clamp,
            });
            frames()
                .iter()
                .map(|s| {
                    render_into(s, &RasterOptions::default(), &mut linear);
                    render_into(s, &RasterOptions::default(), &mut display);
                    (
                        bits(&linear.film().unwrap().pixels),
                        display.rgba8().unwrap().to_vec(),
                    )
                })
                .collect::<Vec<_>>()
        })
    };
    let one = run(1);
    assert!(one == run(2));
    assert!(one == run(3));
}

#[test]
fn a_cancelled_render_leaves_its_target_without_an_image() {
    let s = spheres(150, 100, ShadingMode::Phong, false);
    let raised = AtomicBool::new(true);
    for format in [
        TargetFormat::Linear,
        TargetFormat::Srgb8 {
            exposure: 0.0,
            tonemap: ToneMap::Clamp,
        },
    ] {
        let mut target = RenderTarget::new(format);
        render_into(&s, &RasterOptions::default(), &mut target);
        let first = (
            target.film().map(|f| bits(&f.pixels)),
            target.rgba8().map(<[_]>::to_vec),
        );
        let result = render_into_cancellable(&s, &RasterOptions::default(), &mut target, &raised);
        assert!(result.is_err());
        assert_eq!((target.width(), target.height()), (0, 0));
        assert!(target.film().is_none_or(|f| f.pixels.is_empty()));
        assert!(target.rgba8().is_none_or(<[_]>::is_empty));
        // The next frame is whole again.
        let lowered = AtomicBool::new(false);
        render_into_cancellable(&s, &RasterOptions::default(), &mut target, &lowered)
            .expect("an unraised flag never cancels");
        let again = (
            target.film().map(|f| bits(&f.pixels)),
            target.rgba8().map(<[_]>::to_vec),
        );
        assert!(first == again, "{format:?}");
    }
    assert!(render_cancellable(&s, &RasterOptions::default(), &raised).is_err());
}

/// One small sphere at `x` (in view: -1.2 to 1.2) over an empty background, `width` x
/// `height`: most tiles hold no triangle, and which ones depends on `x`.
fn sphere_at(x: f32, width: u32, height: u32, background: [f32; 3]) -> Scene {
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 55.0, width, height);
    let mut s = with_shading(scene(cam), ShadingMode::Phong);
    s.background = Rgb(background);
    s.ambient = Rgb([0.15; 3]).into();
    s.materials
        .push(phong([0.8, 0.3, 0.2], 0.1, 0.6, 0.3, 32.0));
    s.lights.push(point_light(Vec3::new(2.0, 3.0, 4.0)));
    add_transformed(
        &mut s,
        uv_sphere(0.25, 24, 12),
        0,
        Mat4::from_translation(Vec3::new(x, 0.1, 0.0)),
    );
    s
}

/// Frames that a kept target's record of background tiles must follow: the sphere moving
/// over tiles that were empty and back, the background colour changing (to a value of the
/// same 8-bit encoding, and back), the image resized (to the same pixel count in another
/// shape too), MSAA, the environment in view and gone, an empty scene, a frame of no
/// pixels.
fn moving_frames() -> Vec<Scene> {
    let grey = [0.2, 0.3, 0.4];
    let mut msaa = sphere_at(-0.3, 300, 200, grey);
    msaa.settings.msaa = 4;
    let mut sky = sphere_at(0.5, 300, 200, grey);
    sky.environment = lustre_core::environment::named("sky");
    let mut empty = sphere_at(0.0, 300, 200, grey);
    empty.objects.clear();
    let mut negative_zero = sphere_at(0.0, 300, 200, [-0.0, 0.0, 0.0]);
    negative_zero.objects.clear();
    vec![
        sphere_at(-1.0, 300, 200, grey),
        sphere_at(1.0, 300, 200, grey),
        sphere_at(-1.0, 300, 200, grey),
        sphere_at(-1.0, 300, 200, grey),
        sphere_at(0.0, 300, 200, [0.2, 0.3, 0.6]),
        // The same 8-bit bytes as 0.6, other linear bits.
        sphere_at(0.0, 300, 200, [0.2, 0.3, 0.6001]),
        sphere_at(0.0, 300, 200, grey),
        msaa,
        sphere_at(-0.3, 300, 200, grey),
        sky,
        sphere_at(0.5, 300, 200, grey),
        empty,
        sphere_at(1.1, 300, 200, grey),
        negative_zero,
        sphere_at(0.0, 300, 200, [0.0; 3]),
        sphere_at(0.0, 200, 300, [0.0; 3]),
        sphere_at(0.0, 130, 70, [0.0; 3]),
        sphere_at(0.0, 0, 70, [0.0; 3]),
        sphere_at(0.0, 130, 70, [0.0; 3]),
        sphere_at(-1.0, 300, 200, grey),
    ]
}

/// Each frame of `frames` rendered in turn into one kept target of each format on a pool of
/// `threads` threads, checked against a fresh render of the frame.
fn check_kept_against_fresh(frames: &[Scene], threads: usize) {
    in_pool(threads, || {
        for format in [
            TargetFormat::Linear,
            TargetFormat::Srgb8 {
                exposure: 0.0,
                tonemap: ToneMap::Clamp,
            },
        ] {
            let mut target = RenderTarget::new(format);
            for (i, s) in frames.iter().enumerate() {
                render_into(s, &RasterOptions::default(), &mut target);
                let fresh = render(s, &RasterOptions::default());
                let label = format!("frame {i}, {format:?}, {threads} threads");
                assert_eq!(
                    (target.width(), target.height()),
                    (fresh.width, fresh.height)
                );
                match target.film() {
                    Some(film) => assert_eq!(bits(&film.pixels), bits(&fresh.pixels), "{label}"),
                    None => {
                        let want = fresh.to_srgb8(0.0, ToneMap::Clamp);
                        let rgba = target.rgba8().expect("an 8-bit target holds bytes");
                        let rgb: Vec<u8> = rgba.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
                        assert!(rgb == want, "{label}");
                    }
                }
            }
        }
    });
}

#[test]
fn a_kept_target_skipping_its_background_tiles_gives_fresh_bytes_as_geometry_moves() {
    let frames = moving_frames();
    for threads in 1..=3 {
        check_kept_against_fresh(&frames, threads);
    }
}

#[test]
fn pixels_changed_through_the_mutable_views_are_all_written_again() {
    let frames = [
        sphere_at(-1.0, 300, 200, [0.2, 0.3, 0.4]),
        sphere_at(1.0, 300, 200, [0.2, 0.3, 0.4]),
    ];
    let mut linear = RenderTarget::new(TargetFormat::Linear);
    let mut display = RenderTarget::new(TargetFormat::Srgb8 {
        exposure: 0.0,
        tonemap: ToneMap::Clamp,
    });
    assert!(linear.rgba8_mut().is_none() && display.film_pixels_mut().is_none());
    for round in 0..3 {
        for s in &frames {
            render_into(s, &RasterOptions::default(), &mut linear);
            render_into(s, &RasterOptions::default(), &mut display);
            // Draw over every pixel, as a caller's overlay would.
            linear.film_pixels_mut().unwrap().fill([7.0, -1.0, 0.5]);
            display.rgba8_mut().unwrap().fill([1, 2, 3, 4]);
        }
        for s in &frames {
            render_into(s, &RasterOptions::default(), &mut linear);
            render_into(s, &RasterOptions::default(), &mut display);
            let fresh = render(s, &RasterOptions::default());
            let film = linear.film().unwrap();
            assert_eq!(bits(&film.pixels), bits(&fresh.pixels), "round {round}");
            let rgb: Vec<u8> = display
                .rgba8()
                .unwrap()
                .iter()
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            assert!(rgb == fresh.to_srgb8(0.0, ToneMap::Clamp), "round {round}");
        }
    }
}
