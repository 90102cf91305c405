//! The shared render path: crops, cancellation and the overrides' checks.

use glam::Vec3;
use lustre_core::scene::{Renderer, Scene};
use lustre_render::overrides::Overrides;
use lustre_render::{render, Job, RenderError};
use lustre_testkit::text::camera;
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

/// The render of the pixel window `crop` of `scene`.
fn render_crop(scene: &Scene, crop: [u32; 4]) -> Result<lustre_render::Rendered, RenderError> {
    render(
        scene,
        &Job {
            crop: Some(crop),
            ..Job::default()
        },
    )
}

#[test]
fn a_crop_is_the_window_of_the_whole_frame() {
    let scene = cornell(Renderer::Path, 24);
    let full = render(&scene, &Job::default()).expect("renders").film;
    let win = [3, 5, 17, 20];
    let part = render_crop(&scene, win).expect("renders");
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
    let outside = render_crop(&scene, [0, 0, 25, 24]);
    assert!(matches!(outside, Err(RenderError::Invalid(m)) if m.contains("outside")));
    let raster = cornell(Renderer::Raster, 24);
    let refused = render_crop(&raster, [0, 0, 8, 8]);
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
    let e = Overrides {
        sample_clamp: Some(-1.0),
        ..Overrides::default()
    }
    .apply(&mut s)
    .expect_err("a negative sample clamp is refused");
    assert_eq!(e.field, "sample-clamp");
    assert_eq!(s.settings.sample_clamp, scene.settings.sample_clamp);
    assert_eq!(
        s.settings.spp, scene.settings.spp,
        "a refused set changes nothing"
    );
}

#[test]
fn a_material_index_out_of_range_is_refused_for_every_renderer() {
    // The one policy (Scene::invalid_material): neither renderer draws such an object in
    // its own way; the shared render path refuses the scene, naming the object.
    for renderer in [Renderer::Raster, Renderer::Direct, Renderer::Path] {
        let mut scene = cornell(renderer, 8);
        let bad = scene.materials.len();
        scene.objects[1].material = bad;
        match render(&scene, &Job::default()) {
            Err(RenderError::Invalid(m)) => assert!(
                m.contains("object 1") && m.contains(&format!("material index {bad}")),
                "{renderer:?}: {m}"
            ),
            other => panic!("{renderer:?}: {:?}", other.map(|r| r.window)),
        }
        let slices = [scene.clone(), scene];
        assert!(matches!(
            lustre_render::render_slices(&slices, &Job::default()),
            Err(RenderError::Invalid(_))
        ));
    }
}

/// A 2 x 2 Lambertian quad at the origin, seen by a camera on +z, lit by a directional
/// light arriving from above and in front (from (0, 1, 0.5)). `pose`: "front" (facing +z),
/// "back" (facing -z) or "tilted" (facing (0, 0.866, 0.5)). Its vertex normals are
/// `normals`, given in world space (None: the face's own).
fn lit_quad(renderer: Renderer, pose: &str, normals: Option<Vec3>) -> Scene {
    let rotate = match pose {
        "back" => "transform = [{ rotate = { axis = [0, 1, 0], angle = 180 } }]",
        "tilted" => "transform = [{ rotate = { axis = [1, 0, 0], angle = -60 } }]",
        _ => "",
    };
    let camera = camera([0.0, 0.0, 4.0], [0.0; 3], 20.0, 17, 17);
    let text = format!(
        r#"
{camera}
[render]
renderer = "{r}"
convention = "radiometric"
spp = 64
[[material]]
name = "white"
model = "lambert"
color = [0.8, 0.8, 0.8]
[[object]]
shape = "quad"
size = [2.0, 2.0]
material = "white"
{rotate}
[[light]]
type = "directional"
direction = [0.0, -1.0, -0.5]
intensity = 1.0
"#,
        r = match renderer {
            Renderer::Raster => "raster",
            Renderer::Direct => "direct",
            Renderer::Path => "path",
        }
    );
    let mut scene = lustre_scene::load_str(&text, "quad.toml", std::path::Path::new("."))
        .expect("the quad scene loads")
        .scene;
    if let Some(n) = normals {
        // World-space normals into the object's space (its transform is a rotation).
        let n = glam::Mat3::from_mat4(scene.objects[0].transform).transpose() * n;
        let mesh = std::sync::Arc::make_mut(&mut scene.objects[0].mesh);
        mesh.normals = vec![n; mesh.positions.len()];
    }
    scene
}

fn centre(renderer: Renderer, pose: &str, normals: Option<Vec3>) -> f32 {
    let scene = lit_quad(renderer, pose, normals);
    let film = render(&scene, &Job::default()).expect("renders").film;
    // The middle pixel: its centre's ray meets the quad at the origin, seen along +z.
    film.pixels[(8 * film.width + 8) as usize][1]
}

#[test]
fn both_renderers_shade_a_two_sided_quad_alike_from_either_side_and_at_a_silhouette() {
    // The one two-sided rule (lustre_core::two_sided) in both renderers. Lambert 0.8 under
    // irradiance 1 at cos = 0.5 / |(0, 1, 0.5)| = 0.447: L = 0.8 / pi * 0.447.
    let cos = 0.5 / (1.25f32).sqrt();
    let want = 0.8 / std::f32::consts::PI * cos;
    for pose in ["front", "back"] {
        for renderer in [Renderer::Raster, Renderer::Direct] {
            let got = centre(renderer, pose, None);
            assert!(
                (got - want).abs() <= 1e-4,
                "{renderer:?} {pose}: {got} vs {want}"
            );
        }
    }
    // A silhouette: the face (tilted toward the light) looks at the viewer but its vertex
    // normals point up and slightly away from the viewer, on the face's side (a rim's
    // normals). The geometric normal decides the side, and the shading normal is tilted
    // until it just faces the viewer: about (0, 1, 0.001), so cos = 1 / |(0, 1, 0.5)| =
    // 0.894. Judged by the shading normal alone it would be flipped to (0, -1, 0.05), away
    // from the light: black.
    let rim = Vec3::new(0.0, 1.0, -0.05).normalize();
    let cos = 1.0 / (1.25f32).sqrt();
    let want = 0.8 / std::f32::consts::PI * cos;
    for renderer in [Renderer::Raster, Renderer::Direct] {
        let got = centre(renderer, "tilted", Some(rim));
        assert!(
            (got - want).abs() <= 2e-3 * want,
            "{renderer:?} rim: {got} vs {want}"
        );
    }
    let raster = centre(Renderer::Raster, "tilted", Some(rim));
    let traced = centre(Renderer::Direct, "tilted", Some(rim));
    assert!(
        (raster - traced).abs() <= 1e-4,
        "raster {raster}, tracer {traced}"
    );
}
