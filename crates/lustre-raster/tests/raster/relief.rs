//! Normal and bump maps in the rasterizer: a flat map renders the bytes of
//! no map in every shading mode, a tilted map lights a plane as the analytically tilted
//! plane, light from below the geometric surface is rejected, a ramp's bump is its tilted
//! normal, and grazing views stay finite (docs/textures.md). The lit-plane checks are
//! lustre-testkit's, the ones the tracer passes on the same scenes.

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use lustre_raster::{render, RasterOptions};
use lustre_testkit::plane::{
    check_constant_tilted_map, check_grazing_stays_finite, check_light_from_below_is_rejected,
    check_ramp_bump,
};
use lustre_testkit::scenes::BallOnFloor;
use lustre_testkit::{load, scratch_dir};
use std::path::Path;

fn raster(s: &Scene) -> Film {
    render(s, &RasterOptions::default())
}

/// The `[render]` table of the testkit's lit plane: Phong shading.
const PLANE: &str = "shading = \"phong\"";

#[test]
fn a_flat_normal_map_or_a_flat_bump_renders_the_bytes_of_no_map() {
    let d = Path::new(".");
    let scene = |relief: &str, shading: &str, mode: &str| {
        let material = format!("model = \"cook_torrance\"\nalpha = 0.3\n{relief}");
        BallOnFloor {
            top: "ambient = [0.1, 0.1, 0.1]",
            render: &format!("shading = \"{shading}\"\ncolor_mode = \"{mode}\""),
            ball: &material,
            floor: &material,
            ..BallOnFloor::default()
        }
        .text()
    };
    for mode in ["rgb", "spectral"] {
        for shading in ["flat", "gouraud", "phong", "fast-phong"] {
            let plain = raster(&load(&scene("", shading, mode), d));
            for relief in [
                "normal_map = [0.5, 0.5, 1.0]",
                r#"bump = { texture = "checker", a = 0.25, b = 0.25, scale = 5, height = 3 }"#,
            ] {
                let s = load(&scene(relief, shading, mode), d);
                assert!(
                    raster(&s).pixels == plain.pixels,
                    "{mode} {shading}, {relief}: the image differs from the unmapped one"
                );
            }
        }
    }
}

#[test]
fn a_constant_tilted_normal_map_lights_the_plane_as_the_tilted_plane() {
    // Flat shading reads the map at each triangle's centroid and Gouraud at its corners: on
    // a plane under a directional light every mode gives the tilted plane's one value.
    for shading in ["phong", "flat", "gouraud"] {
        check_constant_tilted_map(&format!("shading = \"{shading}\""), raster);
    }
}

#[test]
fn light_from_below_the_geometric_surface_is_rejected() {
    check_light_from_below_is_rejected(PLANE, raster);
}

#[test]
fn the_bump_of_a_linear_ramp_is_the_ramp_s_tilted_normal() {
    // Phong per pixel and flat at the centroids (Gouraud reads the plane's corners, where
    // the clamped ramp's central difference is one-sided).
    for shading in ["phong", "flat"] {
        check_ramp_bump(
            &format!("shading = \"{shading}\""),
            raster,
            &scratch_dir(&format!("raster-relief-ramp-{shading}")),
        );
    }
}

#[test]
fn grazing_views_and_lights_of_a_strong_map_stay_finite_and_non_negative() {
    check_grazing_stays_finite(PLANE, raster);
}
