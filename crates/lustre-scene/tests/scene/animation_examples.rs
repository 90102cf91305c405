//! The animated examples: each has an animation, and the scene at every frame (and at the
//! middle of each frame) is a valid camera, so no frame of a sequence fails or draws NaN.

use std::path::Path;

#[test]
fn animated_examples_resolve_at_every_frame() {
    for name in [
        "teapot_turntable",
        "cornell_box_flythrough",
        "copper_light_orbit",
    ] {
        let e = lustre_scene::example(name).expect("registered");
        let a = lustre_scene::animation::load_str(e.toml, name, Path::new(".")).unwrap();
        let anim = a.animation.expect("an [animation] table");
        for n in 0..anim.frames {
            for t in [n as f64, n as f64 + 0.5] {
                let s = anim
                    .scene_at(&a.loaded.scene, t)
                    .unwrap_or_else(|e| panic!("{name} at {t}: {e}"));
                let c = &s.camera;
                assert!(c.eye.is_finite() && c.look_at.is_finite() && c.fov_y.is_finite());
                for o in &s.objects {
                    assert!(o.transform.is_finite(), "{name} at {t}");
                }
            }
        }
    }
}

#[test]
fn a_still_example_has_no_animation() {
    let e = lustre_scene::example("teapot_phong").unwrap();
    let a = lustre_scene::animation::load_str(e.toml, "teapot_phong", Path::new(".")).unwrap();
    assert!(a.animation.is_none());
}
