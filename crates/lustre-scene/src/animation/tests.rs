use super::*;
use lustre_core::light::LightKind;

const BASE: &str = r#"
[camera]
eye = [0, 0, 10]
look_at = [0, 0, 0]
fov = 40
width = 32
height = 24

[[light]]
name = "key"
type = "point"
position = [4, 0, 0]

[[light]]
name = "sun"
type = "directional"
direction = [0, -1, 0]

[[object]]
name = "box"
shape = "box"
transform = [ { translate = [1, 0, 0] } ]
"#;

fn load(anim: &str) -> Result<AnimatedScene, SceneError> {
    load_str(&format!("{BASE}\n{anim}"), "anim.toml", Path::new("."))
}

fn ok(anim: &str) -> (Scene, Animation) {
    let a = load(anim).unwrap_or_else(|e| panic!("{e}"));
    (a.loaded.scene, a.animation.expect("an animation"))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-4
}

#[test]
fn a_scene_without_the_table_has_no_animation() {
    let a = load("").unwrap();
    assert!(a.animation.is_none());
}

#[test]
fn camera_keys_move_the_camera_and_hold_outside() {
    let (base, anim) = ok(r#"
[animation]
frames = 11
[animation.camera]
eye = [ { frame = 0, value = [0, 0, 10] }, { frame = 10, value = [10, 0, 10] } ]
fov = [ { frame = 0, value = 40 }, { frame = 10, value = 60 } ]
"#);
    let s = anim.scene_at(&base, 5.0).unwrap();
    assert!(close(s.camera.eye, Vec3::new(5.0, 0.0, 10.0)));
    assert!((s.camera.fov_y - 50f32.to_radians()).abs() < 1e-6);
    // Width and height are not animated: whatever the base (after CLI overrides) says.
    assert_eq!((s.camera.width, s.camera.height), (32, 24));
    // The base scene is unchanged by evaluating another instant.
    assert!(close(base.camera.eye, Vec3::new(0.0, 0.0, 10.0)));
}

#[test]
fn object_turntable_spins_about_its_own_origin_and_loops() {
    let (base, anim) = ok(r#"
[animation]
frames = 8
[[animation.object]]
name = "box"
turntable = { axis = [0, 0, 1] }
"#);
    let at = |t: f64| anim.scene_at(&base, t).unwrap().objects[0].transform;
    // The box's origin sits at (1, 0, 0) and stays there; its +x corner turns about it.
    for t in [0.0, 2.0, 5.0] {
        assert!(close(at(t).transform_point3(Vec3::ZERO), Vec3::X));
    }
    assert!(close(
        at(2.0).transform_point3(Vec3::X),
        Vec3::new(1.0, 1.0, 0.0)
    ));
    // Frame 8 (one past the last) is frame 0 again: a seamless loop.
    assert!(at(8.0).abs_diff_eq(at(0.0), 1e-5));
}

#[test]
fn object_keys_translate_rotate_and_scale_about_the_pivot() {
    let (base, anim) = ok(r#"
[animation]
frames = 11
[[animation.object]]
name = "box"
pivot = [1, 0, 0]
translate = [ { frame = 0, value = [0, 0, 0] }, { frame = 10, value = [0, 0, 4] } ]
rotate = [ { frame = 0, value = { axis = [0, 0, 1], angle = 0 } }, { frame = 10, value = { axis = [0, 0, 1], angle = 90 } } ]
scale = [ { frame = 0, value = 1 }, { frame = 10, value = 3 } ]
"#);
    let m = anim.scene_at(&base, 10.0).unwrap().objects[0].transform;
    // Object point (1, 0, 0) -> placed (2, 0, 0) -> scaled about the pivot (4, 0, 0) ->
    // rotated 90 degrees about z through the pivot (1, 3, 0) -> moved up (1, 3, 4).
    assert!(close(m.transform_point3(Vec3::X), Vec3::new(1.0, 3.0, 4.0)));
}

#[test]
fn light_orbit_and_keys() {
    let (base, anim) = ok(r#"
[animation]
frames = 4
[[animation.light]]
name = "key"
orbit = { axis = [0, 0, 1] }
intensity = [ { frame = 0, value = 1 }, { frame = 4, value = 3 } ]
color = [ { frame = 0, value = [1, 0, 0] }, { frame = 4, value = [0, 0, 1] } ]
[[animation.light]]
name = "sun"
direction = [ { frame = 0, value = [0, -1, 0] }, { frame = 2, value = [0, 0, -2] } ]
"#);
    let s = anim.scene_at(&base, 1.0).unwrap();
    match s.lights[0].kind {
        LightKind::Point { position } => assert!(close(position, Vec3::new(0.0, 4.0, 0.0))),
        _ => panic!(),
    }
    assert!((s.lights[0].intensity - 1.5).abs() < 1e-6);
    assert_eq!(s.lights[0].color, Color::from(Rgb([0.75, 0.0, 0.25])));
    match anim.scene_at(&base, 2.0).unwrap().lights[1].kind {
        LightKind::Directional { direction } => {
            assert!(close(direction, Vec3::new(0.0, 0.0, -1.0)))
        }
        _ => panic!(),
    }
}

#[test]
fn shutter_times_are_slice_midpoints() {
    let (_, anim) = ok("[animation]\nframes = 10\nshutter = [0, 0.5]\ntime_samples = 4\n");
    assert!(anim.has_motion_blur());
    let t = anim.shutter_times(3);
    assert_eq!(t, vec![3.0625, 3.1875, 3.3125, 3.4375]);
    let (_, still) = ok("[animation]\nframes = 10\n");
    assert!(!still.has_motion_blur());
    assert_eq!(still.shutter_times(3), vec![3.0]);
}

/// The error's text and its line (1-based, in the combined file).
fn error(anim: &str) -> (String, usize) {
    let e = load(anim).expect_err("must fail");
    let line = e.line().expect("located");
    (e.to_string(), line)
}

fn line_of(anim: &str, needle: &str) -> usize {
    let text = format!("{BASE}\n{anim}");
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle")
        + 1
}

#[test]
fn keys_out_of_order_are_refused_where_they_are() {
    let anim = "[animation]\nframes = 20\n[animation.camera]\neye = [\n  { frame = 5, value = [0, 0, 9] },\n  { frame = 2, value = [0, 0, 8] },\n]\n";
    let (msg, line) = error(anim);
    assert!(
        msg.contains("out of order") && msg.contains("animation.camera field \"eye\""),
        "{msg}"
    );
    assert_eq!(line, line_of(anim, "frame = 2"));
}

#[test]
fn key_frames_outside_the_animation_are_refused() {
    let anim = "[animation]\nframes = 10\n[[animation.light]]\nname = \"key\"\nintensity = [ { frame = 0, value = 1 }, { frame = 12, value = 2 } ]\n";
    let (msg, line) = error(anim);
    assert!(
        msg.contains("outside the animation's frames [0, 10]"),
        "{msg}"
    );
    assert_eq!(line, line_of(anim, "frame = 12"));
}

#[test]
fn bad_fields_are_located_errors() {
    for (anim, needle, words) in [
        ("[animation]\nframes = 10\nfsp = 3\n", "fsp", "fsp"),
        ("[animation]\nframes = 0\n", "frames = 0", "outside [1,"),
        ("[animation]\nframes = 5\nshutter = [0.5, 0.2]\n", "shutter", "open <= close"),
        ("[animation]\nframes = 5\n[[animation.object]]\nname = \"bx\"\nturntable = {}\n", "name = \"bx\"", "did you mean \"box\""),
        ("[animation]\nframes = 5\n[[animation.light]]\nname = \"sun\"\nposition = [ { frame = 0, value = [0, 1, 0] } ]\n", "position = [ {", "has no position"),
        ("[animation]\nframes = 5\n[animation.camera]\ninterpolation = \"cubic\"\n", "cubic", "\"linear\", \"smooth\""),
        ("[animation]\nframes = 5\n[animation.camera]\nfov = [ { frame = 0, value = 200 } ]\n", "value = 200", "(0, 180)"),
        ("[animation]\nframes = 5\n[[animation.object]]\nname = \"box\"\nrotate = [ { frame = 0, value = [0, 1, 0] } ]\n", "rotate = [", "axis ="),
    ] {
        let (msg, line) = error(anim);
        assert!(msg.contains(words), "{anim}: {msg}");
        assert_eq!(line, line_of(anim, needle), "{anim}: {msg}");
        assert!(msg.starts_with("anim.toml:"), "{msg}");
    }
}

#[test]
fn frames_outside_the_range_and_degenerate_cameras_are_errors() {
    let (base, anim) = ok("[animation]\nframes = 10\n[animation.camera]\neye = [ { frame = 0, value = [0, 0, 10] }, { frame = 9, value = [0, 0, 0] } ]\n");
    assert!(anim.check_frame(9).is_ok());
    let e = anim.check_frame(10).unwrap_err().to_string();
    assert!(
        e.contains("frame 10 is outside") && e.contains("last frame is 9"),
        "{e}"
    );
    // At frame 9 the eye reaches look_at: refused, not a NaN image.
    let e = anim.scene_at(&base, 9.0).unwrap_err().to_string();
    assert!(e.contains("eye must differ from look_at"), "{e}");
}

#[test]
fn a_direction_through_zero_is_refused_at_that_instant() {
    let anim = "[animation]\nframes = 10\n[[animation.light]]\nname = \"sun\"\ndirection = [ { frame = 0, value = [0, -1, 0] }, { frame = 4, value = [0, 1, 0] } ]\n";
    let (base, a) = ok(anim);
    assert!(a.scene_at(&base, 1.0).is_ok());
    let e = a.scene_at(&base, 2.0).unwrap_err();
    assert!(e.to_string().contains("zero vector"), "{e}");
    assert_eq!(e.line(), Some(line_of(anim, "[[animation.light]]")));
}
