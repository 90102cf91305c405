//! Multisample antialiasing: coverage comes out in proportion to the samples covered, the
//! bytes do not depend on the thread count, and the resolve is a box filter.

use crate::common::*;
use lustre_core::film::Film;
use lustre_core::math::{Vec2, Vec3};
use lustre_core::scene::{Scene, ShadingMode};
use lustre_core::spectrum::Rgb;
use lustre_raster::{render, RasterOptions};

const SIZE: u32 = 64;

/// White where covered (a Lambert reflector of albedo 1 facing a light straight on gives
/// exactly 1), black background: a pixel's value is its covered fraction.
fn coverage_scene(corners: &[Vec2], msaa: u32, sample_shading: bool, mode: ShadingMode) -> Scene {
    let mut s = with_shading(scene(screen_plane_camera(SIZE)), mode);
    s.background = Rgb([0.0; 3]);
    s.materials.push(lambert([1.0; 3]));
    s.lights.push(directional_light(Vec3::new(0.0, 0.0, -1.0)));
    let p: Vec<Vec3> = corners
        .iter()
        .map(|c| screen_to_plane(SIZE, c.x, c.y))
        .collect();
    let indices = (1..p.len() as u32 - 1).map(|k| [0, k, k + 1]).collect();
    add(&mut s, mesh(p, indices, Vec3::Z), 0);
    s.settings.msaa = msaa;
    s.settings.sample_shading = sample_shading;
    s
}

/// A screen-space quad whose right edge runs down the middle of pixel column 20.
const VERTICAL_HALF: [Vec2; 4] = [
    Vec2::new(-4.0, -4.0),
    Vec2::new(20.5, -4.0),
    Vec2::new(20.5, 70.0),
    Vec2::new(-4.0, 70.0),
];

fn value(film: &Film, x: u32, y: u32) -> f32 {
    film.get(x, y)[1]
}

#[test]
fn a_half_covered_pixel_comes_out_half_way() {
    let vertical = VERTICAL_HALF;
    let horizontal = [
        Vec2::new(-4.0, -4.0),
        Vec2::new(70.0, -4.0),
        Vec2::new(70.0, 30.5),
        Vec2::new(-4.0, 30.5),
    ];
    // The diagonal through every pixel centre (i + 0.5, i + 0.5).
    let diagonal = [
        Vec2::new(0.0, 0.0),
        Vec2::new(64.0, 64.0),
        Vec2::new(0.0, 64.0),
    ];
    for mode in [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong] {
        for sample_shading in [false, true] {
            for msaa in [4u32, 8] {
                let tolerance = 1.0 / msaa as f32 + 1e-4;
                let label = format!("{mode:?} msaa {msaa} sample shading {sample_shading}");
                let film = render(
                    &coverage_scene(&vertical, msaa, sample_shading, mode),
                    &RasterOptions::default(),
                );
                for y in 8..56 {
                    let v = value(&film, 20, y);
                    assert!((v - 0.5).abs() <= tolerance, "{label}: vertical ({y}) {v}");
                    assert!((value(&film, 19, y) - 1.0).abs() < 1e-4, "{label}");
                    assert_eq!(value(&film, 21, y), 0.0, "{label}");
                }
                let film = render(
                    &coverage_scene(&horizontal, msaa, sample_shading, mode),
                    &RasterOptions::default(),
                );
                for x in 8..56 {
                    let v = value(&film, x, 30);
                    assert!(
                        (v - 0.5).abs() <= tolerance,
                        "{label}: horizontal ({x}) {v}"
                    );
                    assert!((value(&film, x, 29) - 1.0).abs() < 1e-4, "{label}");
                    assert_eq!(value(&film, x, 31), 0.0, "{label}");
                }
                let film = render(
                    &coverage_scene(&diagonal, msaa, sample_shading, mode),
                    &RasterOptions::default(),
                );
                for i in 4..60 {
                    let v = value(&film, i, i);
                    assert!((v - 0.5).abs() <= tolerance, "{label}: diagonal ({i}) {v}");
                }
            }
        }
    }
}

#[test]
fn without_antialiasing_a_pixel_is_in_or_out() {
    let vertical = VERTICAL_HALF;
    let film = render(
        &coverage_scene(&vertical, 1, false, ShadingMode::Phong),
        &RasterOptions::default(),
    );
    for y in 0..SIZE {
        // The edge runs through the centres of column 20: a right edge, so they are out.
        assert!((value(&film, 19, y) - 1.0).abs() < 1e-4);
        assert_eq!(value(&film, 20, y), 0.0);
    }
}

#[test]
fn coverage_follows_the_area_across_a_sloped_edge() {
    // An edge of slope 1/8 through the image: along it, the mean of the antialiased values
    // of a column is the area under the edge (within one sample per column), where a
    // one-sample render steps in whole pixels.
    let corners = [
        Vec2::new(-4.0, -4.0),
        Vec2::new(70.0, -4.0),
        Vec2::new(70.0, 20.0 + 74.0 / 8.0),
        Vec2::new(-4.0, 20.0),
    ];
    for msaa in [4u32, 8] {
        let film = render(
            &coverage_scene(&corners, msaa, false, ShadingMode::Phong),
            &RasterOptions::default(),
        );
        for x in 0..SIZE {
            let column: f32 = (0..SIZE).map(|y| value(&film, x, y)).sum();
            let edge_y = 20.0 + (x as f32 + 0.5 + 4.0) / 8.0;
            assert!(
                (column - edge_y).abs() <= 1.0 / msaa as f32 + 0.07,
                "msaa {msaa}, column {x}: {column} vs {edge_y}"
            );
        }
    }
}
