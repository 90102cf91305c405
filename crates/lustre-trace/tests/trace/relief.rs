//! Normal and bump maps in the tracer: a flat map renders the bytes of no map, a tilted
//! map lights a plane as the analytically tilted plane, light from below the geometric
//! surface is rejected, a ramp's bump is its tilted normal, grazing views stay finite, and
//! a white furnace returns the sky-view factor of the tilt (docs/textures.md). The lit-plane
//! checks are lustre-testkit's, the ones the rasterizer passes on the same scenes.

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_testkit::plane::{
    check_constant_tilted_map, check_grazing_stays_finite, check_light_from_below_is_rejected,
    check_ramp_bump, encode_normal, tilted_x,
};
use lustre_testkit::scenes::{furnace_sphere, BallOnFloor};
use lustre_testkit::text::camera;
use lustre_testkit::{load, scratch_dir};
use lustre_trace::{render, Integrator, TraceOptions};
use std::path::Path;

fn trace(s: &Scene) -> Film {
    render(s, &TraceOptions::from_scene(s))
}

/// The `[render]` table of the testkit's lit plane: direct light, 2 samples per pixel.
const PLANE: &str = "renderer = \"direct\"\nspp = 2";

#[test]
fn a_flat_normal_map_or_a_flat_bump_renders_the_bytes_of_no_map() {
    let d = scratch_dir("trace-relief-flat");
    // A sphere with UVs and tangents, lit by a point and an area light, in both modes.
    let scene = |relief: &str, mode: &str| {
        let material = format!("model = \"cook_torrance\"\nalpha = 0.3\n{relief}");
        BallOnFloor {
            width: 40,
            height: 30,
            render: &format!("renderer = \"direct\"\nspp = 4\ncolor_mode = \"{mode}\""),
            ball: &material,
            floor: &material,
            panel: true,
            ..BallOnFloor::default()
        }
        .text()
    };
    for mode in ["rgb", "spectral"] {
        let plain = trace(&load(&scene("", mode), &d));
        for relief in [
            "normal_map = [0.5, 0.5, 1.0]",
            r#"normal_map = { texture = "checker", a = [0.5, 0.5, 1], b = [0.5, 0.5, 1], scale = 7 }"#,
            r#"bump = { texture = "checker", a = 0.25, b = 0.25, scale = 5, height = 3 }"#,
        ] {
            let s = load(&scene(relief, mode), &d);
            assert!(s.materials[0].relief.is_some());
            assert!(
                trace(&s).pixels == plain.pixels,
                "{mode}, {relief}: the image differs from the unmapped one"
            );
        }
    }
}

#[test]
fn a_constant_tilted_normal_map_lights_the_plane_as_the_tilted_plane() {
    check_constant_tilted_map(PLANE, trace);
}

#[test]
fn light_from_below_the_geometric_surface_is_rejected() {
    check_light_from_below_is_rejected(PLANE, trace);
}

#[test]
fn the_bump_of_a_linear_ramp_is_the_ramp_s_tilted_normal() {
    check_ramp_bump(PLANE, trace, &scratch_dir("trace-relief-ramp"));
}

#[test]
fn grazing_views_and_lights_of_a_strong_map_stay_finite_and_non_negative() {
    check_grazing_stays_finite(PLANE, trace);
}

/// A unit Lambertian sphere of albedo 1 in a constant environment of radiance 1.
fn furnace(relief: &str, dir: &Path) -> Scene {
    let camera = camera([0.0, 0.0, 4.0], [0.0; 3], 20.0, 16, 16);
    let material = format!("model = \"lambert\"\ncolor = [1, 1, 1]\n{relief}");
    let text = furnace_sphere(&camera, "renderer = \"path\"", &material, [128, 64]);
    load(&text, dir)
}

/// The mean and the largest value over the pixels that show the sphere.
fn sphere_stats(film: &Film) -> (f32, f32) {
    let (w, h) = (film.width as f32, film.height as f32);
    let (mut sum, mut n, mut max) = (0.0f64, 0, 0.0f32);
    for (i, p) in film.pixels.iter().enumerate() {
        let (x, y) = (
            (i % film.width as usize) as f32 + 0.5,
            (i / film.width as usize) as f32 + 0.5,
        );
        // The sphere's image has a radius of about 0.72 of the half-width at fov 20.
        let r = ((x - 0.5 * w).powi(2) + (y - 0.5 * h).powi(2)).sqrt() / (0.5 * w);
        if r < 0.6 {
            for c in p {
                assert!(c.is_finite() && *c >= 0.0);
                max = max.max(*c);
            }
            sum += p[1] as f64;
            n += 1;
        }
    }
    ((sum / n as f64) as f32, max)
}

#[test]
fn a_white_furnace_returns_the_sky_view_factor_of_the_tilt_and_never_more_than_one() {
    let d = scratch_dir("trace-relief-furnace");
    let opts = |spp| TraceOptions {
        integrator: Integrator::Path,
        spp,
        seed: 3,
        max_depth: 6,
        crop: None,
        progress: None,
    };
    // Without a map every pixel is exactly 1.
    let (mean, max) = sphere_stats(&render(&furnace("", &d), &opts(64)));
    assert!(
        (mean - 1.0).abs() < 1e-3 && max <= 1.0 + 1e-3,
        "{mean} {max}"
    );
    // A constant tilt theta: the cosine lobe around the tilted normal loses its part below
    // the geometric horizon, (1 - cos theta) / 2.
    for deg in [20f32, 45.0] {
        let t = deg.to_radians();
        let s = furnace(
            &format!("normal_map = {}", encode_normal(tilted_x(deg))),
            &d,
        );
        let (mean, max) = sphere_stats(&render(&s, &opts(1024)));
        let expected = 0.5 * (1.0 + t.cos());
        eprintln!(
            "furnace, constant tilt {deg} degrees: mean {mean} (expected {expected}), max {max}"
        );
        assert!(
            (mean - expected).abs() < 0.01 && max <= 1.0 + 1e-4,
            "{deg} degrees: mean {mean}, expected {expected}; max {max}"
        );
    }
    // A bumpy sphere (a grid of grooves): darker, never brighter, than the smooth one.
    let bumpy = furnace(
        r#"bump = { texture = "grid", line = 1, fill = 0, width = 0.3, scale = [24, 12], height = 0.05 }"#,
        &d,
    );
    let (mean, max) = sphere_stats(&render(&bumpy, &opts(256)));
    eprintln!("furnace, grid bump: mean {mean}, max {max}");
    assert!(
        mean < 0.999 && mean > 0.5 && max <= 1.0 + 1e-4,
        "{mean} {max}"
    );
}
