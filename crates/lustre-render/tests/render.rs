//! The shared render path: crops, cancellation and the overrides' checks.

use lustre_core::scene::{Renderer, Scene};
use lustre_render::overrides::Overrides;
use lustre_render::{render, Job, RenderError};
use std::sync::atomic::AtomicBool;

fn cornell(renderer: Renderer, width: u32) -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/cornell_box.toml"
    );
    let mut scene = lustre_scene::load_file(std::path::Path::new(path))
        .expect("the example loads")
        .scene;
    Overrides {
        renderer: Some(renderer),
        width: Some(width),
        spp: Some(2),
        ..Overrides::default()
    }
    .apply(&mut scene)
    .expect("valid overrides");
    scene
}

#[test]
fn an_unraised_cancel_flag_changes_no_byte_and_a_raised_one_stops() {
    for renderer in [Renderer::Path, Renderer::Raster] {
        let scene = cornell(renderer, 24);
        let plain = render(&scene, &Job::default()).expect("renders");
        let flag = AtomicBool::new(false);
        let watched = render(
            &scene,
            &Job {
                cancel: Some(&flag),
                ..Job::default()
            },
        )
        .expect("renders");
        assert_eq!(plain, watched);
        assert!(plain.film.pixels.iter().any(|p| p[0] > 0.0));
        let raised = AtomicBool::new(true);
        let stopped = render(
            &scene,
            &Job {
                cancel: Some(&raised),
                ..Job::default()
            },
        );
        assert_eq!(stopped, Err(RenderError::Cancelled));
    }
}

#[test]
fn a_crop_is_the_window_of_the_whole_frame() {
    let scene = cornell(Renderer::Path, 24);
    let full = render(&scene, &Job::default()).expect("renders").film;
    let win = [3, 5, 17, 20];
    let part = render(
        &scene,
        &Job {
            crop: Some(win),
            ..Job::default()
        },
    )
    .expect("renders");
    assert_eq!(part.window, win);
    for y in win[1]..win[3] {
        for x in win[0]..win[2] {
            assert_eq!(part.film.get(x - win[0], y - win[1]), full.get(x, y));
        }
    }
}

#[test]
fn bad_crops_and_overrides_are_refused_with_their_field() {
    let scene = cornell(Renderer::Path, 24);
    let outside = render(
        &scene,
        &Job {
            crop: Some([0, 0, 25, 24]),
            ..Job::default()
        },
    );
    assert!(matches!(outside, Err(RenderError::Invalid(m)) if m.contains("outside")));
    let raster = cornell(Renderer::Raster, 24);
    let refused = render(
        &raster,
        &Job {
            crop: Some([0, 0, 8, 8]),
            ..Job::default()
        },
    );
    assert!(matches!(refused, Err(RenderError::Invalid(m)) if m.contains("ray tracer")));
    let mut s = scene.clone();
    let e = Overrides {
        spp: Some(0),
        ..Overrides::default()
    }
    .apply(&mut s)
    .expect_err("spp 0 is refused");
    assert_eq!(e.field, "spp");
    let e = Overrides {
        msaa: Some(3),
        ..Overrides::default()
    }
    .apply(&mut s)
    .expect_err("msaa 3 is refused");
    assert_eq!(e.field, "msaa");
    assert_eq!(
        s.settings.spp, scene.settings.spp,
        "a refused set changes nothing"
    );
}
