//! Same bytes for any thread count; crops merged equal the whole render.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::math::Vec3;
use lustre_core::scene::Scene;
use lustre_trace::{merge, render, render_window, Integrator, MergeError};

/// A small closed room with a ceiling light, two instanced spheres and a point light: every
/// code path (flattened and instanced meshes, area and point lights, indirect light).
fn room() -> Scene {
    let balls = [
        (Vec3::new(-0.6, 0.4, 0.0), 1),
        (Vec3::new(0.6, 0.4, 0.3), 0),
    ];
    lit_room(&balls, vec![lambert(0.7), lambert(0.3)])
}

#[test]
fn identical_bytes_for_one_and_two_threads() {
    same_bytes_for_one_and_two_threads(&room());
}

#[test]
fn crops_merge_to_the_whole_render_exactly() {
    let s = room();
    let (w, h) = (s.camera.width, s.camera.height);
    let whole = render(&s, &opts(Integrator::Path, 4, 6));
    let windows = [
        [0, 0, 17, 11],
        [17, 0, 40, 11],
        [0, 11, 23, 30],
        [23, 11, 40, 30],
    ];
    // Full-size films from `render` ...
    let parts: Vec<(Film, [u32; 4])> = windows
        .iter()
        .map(|&win| {
            let mut o = opts(Integrator::Path, 4, 6);
            o.crop = Some(win);
            (with_threads(2, || render(&s, &o)), win)
        })
        .collect();
    let merged = merge(&parts, w, h).unwrap();
    assert_eq!(bits(&merged), bits(&whole));
    // ... and window-size films from `render_window`, with an overlap that agrees.
    let mut parts: Vec<(Film, [u32; 4])> = windows
        .iter()
        .chain([[10, 5, 30, 20]].iter())
        .map(|&win| {
            let mut o = opts(Integrator::Path, 4, 6);
            o.crop = Some(win);
            render_window(&s, &o)
        })
        .collect();
    assert_eq!(parts[0].0.width, 17);
    let merged = merge(&parts, w, h).unwrap();
    assert_eq!(bits(&merged), bits(&whole));

    // Errors: a gap, a disagreement, a window outside the image, a wrong-size film.
    assert_eq!(
        merge(&parts[1..4], w, h).unwrap_err(),
        MergeError::Uncovered { x: 0, y: 0 }
    );
    parts[4].0.pixels[0][0] += 1.0;
    assert!(matches!(
        merge(&parts, w, h),
        Err(MergeError::Conflict { x: 10, y: 5 })
    ));
    assert!(matches!(
        merge(&[(Film::new(1, 1, [0.0; 3]), [0, 0, 50, 1])], w, h),
        Err(MergeError::BadWindow { .. })
    ));
    assert!(matches!(
        merge(&[(Film::new(3, 3, [0.0; 3]), [0, 0, 2, 2])], w, h),
        Err(MergeError::SizeMismatch { .. })
    ));
}

#[test]
fn progress_reaches_one() {
    let s = room();
    let last = std::sync::Mutex::new(0.0f32);
    let cb = |f: f32| {
        let mut l = last.lock().unwrap();
        *l = l.max(f);
    };
    let mut o = opts(Integrator::Direct, 1, 1);
    o.progress = Some(&cb);
    render(&s, &o);
    assert_eq!(*last.lock().unwrap(), 1.0);
}
