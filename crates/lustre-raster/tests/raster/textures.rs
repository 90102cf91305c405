//! Textures in the rasterizer: a uniform texture renders the constant's bytes in every
//! shading mode and both colour modes, and mip-mapping removes the moire of a checker
//! plane seen at a grazing angle.

use lustre_core::film::Film;
use lustre_raster::{render, RasterOptions};
use lustre_testkit::scenes::{checker_horizon, BallOnFloor};
use lustre_testkit::{load, mean_channel, scratch_dir};

/// The testkit's sphere on a plane, 64 x 48, with the given parameter lines for the sphere's
/// Phong material and the plane's Lambert one, under an ambient 0.2.
fn scene(sphere: &str, plane: &str, shading: &str, mode: &str) -> String {
    BallOnFloor {
        top: "background = [0.1, 0.1, 0.1]\nambient = [0.2, 0.2, 0.2]",
        width: 64,
        height: 48,
        render: &format!("shading = \"{shading}\"\ncolor_mode = \"{mode}\""),
        ball: &format!("model = \"phong\"\n{sphere}"),
        floor: &format!("model = \"lambert\"\n{plane}"),
        ..BallOnFloor::default()
    }
    .text()
}

#[test]
fn a_uniform_texture_renders_the_bytes_of_its_constant() {
    let d = scratch_dir("raster-tex-uniform");
    // A uniform 8-bit PNG: its texels decode to one sRGB value, written out as the constant.
    let v8 = 140u8;
    image::RgbImage::from_pixel(5, 3, image::Rgb([v8, v8 / 2, 20]))
        .save(d.join("flat.png"))
        .unwrap();
    let lin = |v: u8| lustre_core::film::srgb_decode(v as f32 / 255.0);
    let constant_floor = format!("color = [{:?}, {:?}, {:?}]", lin(v8), lin(v8 / 2), lin(20));
    let textured_floor = r#"color = { image = "flat.png", scale = 7, rotation_deg = 30 }"#;
    let constant_ball = "color = [0.6, 0.3, 0.2]\nks = 0.25\nn = 20";
    let textured_ball = r#"color = { texture = "checker", a = [0.6, 0.3, 0.2], b = [0.6, 0.3, 0.2], scale = 8 }
ks = { texture = "mix", a = 0.25, b = 0.25, amount = { texture = "grid", line = 0, fill = 1 } }
n = { texture = "scale", input = 20, by = 1 }"#;
    for shading in ["flat", "gouraud", "phong"] {
        for mode in ["rgb", "spectral"] {
            let a = load(&scene(constant_ball, &constant_floor, shading, mode), &d);
            let b = load(&scene(textured_ball, textured_floor, shading, mode), &d);
            assert!(b.materials.iter().all(|m| m.textures.is_some()));
            let (fa, fb) = (
                render(&a, &RasterOptions::default()),
                render(&b, &RasterOptions::default()),
            );
            assert!(
                fa.pixels == fb.pixels,
                "{shading} {mode}: the textured image differs"
            );
        }
    }
}

/// The sphere-and-plane scene lit by the studio alone.
fn under_the_studio(sphere: &str, plane: &str) -> String {
    BallOnFloor {
        top: "background = [0.1, 0.1, 0.1]\n[environment]\nname = \"studio\"",
        width: 64,
        height: 48,
        render: "shading = \"phong\"\ncolor_mode = \"rgb\"",
        ball: &format!("model = \"phong\"\n{sphere}"),
        floor: &format!("model = \"lambert\"\n{plane}"),
        key: 0.0,
        ..BallOnFloor::default()
    }
    .text()
}

#[test]
fn a_textured_material_is_lit_by_the_environment_with_its_texture() {
    let d = scratch_dir("raster-tex-studio");
    let ball = "color = [0.6, 0.3, 0.2]\nks = 0.25\nn = 20";
    let uniform =
        r#"color = { texture = "checker", a = [0.7, 0.7, 0.7], b = [0.7, 0.7, 0.7], scale = 4 }"#;
    let checker =
        r#"color = { texture = "checker", a = [0.9, 0.9, 0.9], b = [0.1, 0.1, 0.1], scale = 4 }"#;
    let options = RasterOptions::default();
    let constant = render(
        &load(&under_the_studio(ball, "color = [0.7, 0.7, 0.7]"), &d),
        &options,
    );
    let flat = render(&load(&under_the_studio(ball, uniform), &d), &options);
    assert!(
        constant.pixels == flat.pixels,
        "a uniform texture under the studio differs from its constant"
    );
    let checked = render(&load(&under_the_studio(ball, checker), &d), &options);
    // The floor's pixels, below the sphere: the checker's two albedos (9:1) must show as
    // two clearly different levels of environment light, not one mean and not black.
    let floor: Vec<f32> = (40..48)
        .flat_map(|y| (0..64).map(move |x| (x, y)))
        .map(|(x, y)| mean_channel(&checked.pixels[(y * checked.width + x) as usize]))
        .collect();
    let (lo, hi) = floor
        .iter()
        .fold((f32::MAX, 0.0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    assert!(lo > 0.0, "a floor pixel is black under the studio");
    assert!(
        hi > 4.0 * lo,
        "the checker does not show in the environment light: {lo} .. {hi}"
    );
}

/// Standard deviation of the pixel values in the rows just below the horizon, relative to
/// their mean: a filtered checker there is an even grey, an aliased one a noisy pattern.
pub fn horizon_contrast(f: &Film) -> f64 {
    let lum = |p: &[f32; 3]| (p[0] + p[1] + p[2]) as f64 / 3.0;
    let first = (0..f.height)
        .find(|&y| (0..f.width).any(|x| lum(&f.pixels[(y * f.width + x) as usize]) > 0.0))
        .expect("the plane is in view");
    let rows = first + 1..first + 7;
    let v: Vec<f64> = rows
        .flat_map(|y| (0..f.width).map(move |x| (y * f.width + x) as usize))
        .map(|i| lum(&f.pixels[i]))
        .collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / v.len() as f64;
    var.sqrt() / mean
}

#[test]
fn mip_mapping_removes_the_moire_at_the_horizon() {
    let d = scratch_dir("raster-tex-horizon");
    // A 64 x 64 checker image of 8 x 8 texel cells, black and white.
    image::GrayImage::from_fn(64, 64, |x, y| {
        image::Luma([if (x / 8 + y / 8) % 2 == 0 { 255 } else { 0 }])
    })
    .save(d.join("checker.png"))
    .unwrap();
    let render_with = |t: &str| {
        let text = checker_horizon(t, [0.0; 3], 160, 120);
        render(&load(&text, &d), &RasterOptions::default())
    };
    let image_off = render_with(r#"{ image = "checker.png", scale = 50, filter = "bilinear" }"#);
    let image_on = render_with(r#"{ image = "checker.png", scale = 50 }"#);
    let pattern_off = render_with(
        r#"{ texture = "checker", a = 0.9, b = 0.1, scale = 400, filter = "bilinear" }"#,
    );
    let pattern_on = render_with(r#"{ texture = "checker", a = 0.9, b = 0.1, scale = 400 }"#);
    let c = [&image_off, &image_on, &pattern_off, &pattern_on].map(horizon_contrast);
    eprintln!(
        "horizon contrast: image off {:.3} on {:.3}, pattern off {:.3} on {:.3}",
        c[0], c[1], c[2], c[3]
    );
    assert!(
        c[0] > 0.5 && c[2] > 0.5,
        "{c:?}: without filtering the horizon aliases"
    );
    // Measured: 0.87 and 0.80 unfiltered, 0.10 and 0.00 filtered (the image's coarsest
    // levels are its exact mean; the band's lower rows still resolve a little pattern).
    assert!(
        c[1] < 0.2 && c[3] < 0.05,
        "{c:?}: filtered, the horizon is an even grey"
    );
}

#[test]
fn a_colourful_textured_floor_renders_alike_in_both_colour_modes() {
    // A 16 x 16 PNG of saturated and pale colours across the gamut (sRGB bytes), on the
    // floor under the white key light and ambient: the spectral image (each texel's
    // spectrum precomputed, the taps' spectra filtered) must match the RGB image within
    // the upsampling's and the 32-wavelength quadrature's error: per channel within 8 % of
    // the RGB value (or of 0.05 where that is darker), 0.5 % on average (measured: 6.3 %
    // and 0.2 %, the largest on the most saturated texels).
    let d = scratch_dir("raster-tex-spectral-rgb");
    image::RgbImage::from_fn(16, 16, |x, y| {
        let (u, v) = (x as f32 / 15.0, y as f32 / 15.0);
        image::Rgb([
            (255.0 * u) as u8,
            (255.0 * v) as u8,
            (255.0 * (1.0 - 0.5 * (u + v))) as u8,
        ])
    })
    .save(d.join("colours.png"))
    .unwrap();
    let ball = "color = [0.6, 0.3, 0.2]\nks = 0.25\nn = 20";
    let floor = r#"color = { image = "colours.png", scale = 2 }"#;
    let film = |mode: &str| {
        render(
            &load(&scene(ball, floor, "phong", mode), &d),
            &RasterOptions::default(),
        )
    };
    let (rgb, spectral) = (film("rgb"), film("spectral"));
    let (mut worst, mut sum) = (0f32, 0f32);
    for (a, b) in rgb.pixels.iter().zip(&spectral.pixels) {
        for k in 0..3 {
            let e = (a[k] - b[k]).abs() / a[k].max(0.05);
            worst = worst.max(e);
            sum += e;
        }
    }
    let mean = sum / (3 * rgb.pixels.len()) as f32;
    assert!(worst < 0.08 && mean < 0.005, "worst {worst}, mean {mean}");
}
