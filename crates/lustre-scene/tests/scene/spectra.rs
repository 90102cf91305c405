//! Colour fields that are spectra: the syntax, the normalisations, and the errors.

use lustre_core::brdf::EvalContext;
use lustre_core::spectrum::{Color, Wavelengths};
use lustre_scene::{load_file, load_str, LoadedScene, SceneError};
use std::path::{Path, PathBuf};

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

fn load(text: &str) -> LoadedScene {
    load_str(text, "scene.toml", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn error(text: &str) -> SceneError {
    match load_str(text, "scene.toml", Path::new(".")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Expect an error at `line` (of the scene file) mentioning every needle.
fn expect_error(text: &str, line: usize, needles: &[&str]) {
    let e = error(text);
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("scene.toml:{line}:")),
        "wrong place: {msg}"
    );
    for n in needles {
        assert!(msg.contains(n), "'{n}' not in: {msg}");
    }
}

fn point_light(color: &str) -> String {
    format!("{CAMERA}\n[[light]]\ntype = \"point\"\nposition = [0, 0, 3]\ncolor = {color}\n")
}

/// A material scene: line 8 is the `color` line.
fn material(model: &str, field: &str, value: &str) -> String {
    format!(
        "{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"{model}\"\n{field} = {value}\n\n[[object]]\nshape = \"sphere\"\nmaterial = \"m\"\n"
    )
}

fn spectral(c: &Color) -> &lustre_core::spectrum::SpectralColor {
    match c {
        Color::Spectral(s) => s,
        other => panic!("expected a spectrum, got {other:?}"),
    }
}

/// A fresh folder under the target directory for files a test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn rgb_and_grey_light_colours_still_load() {
    let s = load(&point_light("[1, 0.5, 0.25]")).scene;
    assert_eq!(s.lights[0].color.light_rgb().0, [1.0, 0.5, 0.25]);
    let s = load(&point_light("0.5")).scene;
    assert_eq!(s.lights[0].color.light_rgb().0, [0.5; 3]);
}

#[test]
fn illuminants_and_blackbodies_are_light_spectra_of_unit_luminance() {
    let s = load(&point_light("{ illuminant = \"D65\" }")).scene;
    let d65 = spectral(&s.lights[0].color);
    for c in d65.light_rgb().0 {
        assert!((c - 1.0).abs() < 1e-4, "{:?}", d65.light_rgb());
    }
    let s = load(&point_light("{ blackbody = 3200, scale = 2 }")).scene;
    let bb = spectral(&s.lights[0].color);
    let rgb = bb.light_rgb();
    assert!((rgb.luminance() - 2.0).abs() < 2e-3, "{rgb:?}");
    assert!(rgb.0[0] > rgb.0[1] && rgb.0[1] > rgb.0[2], "warm: {rgb:?}");
    let s = load(&point_light("{ illuminant = \"A\" }")).scene;
    let a = spectral(&s.lights[0].color).light_rgb();
    assert!(a.0[0] > a.0[2], "{a:?}");
}

#[test]
fn embedded_and_inline_tables_load() {
    let s = load(&point_light("{ file = \"data:cornell_box_light.csv\" }")).scene;
    let light = spectral(&s.lights[0].color);
    assert_eq!(light.table().lambda, vec![400.0, 500.0, 600.0, 700.0]);
    // Read in spectral mode the values keep their shape: 0 at 400 nm, rising to 700 nm.
    let ctx = EvalContext::spectral(Wavelengths([400.0, 500.0, 600.0, 700.0]));
    let v = ctx.light(&s.lights[0].color);
    assert_eq!(v[0], 0.0);
    assert!(v[1] < v[2] && v[2] < v[3], "{v:?}");
    assert!((v[3] / v[1] - 18.4 / 8.0).abs() < 1e-4);

    let text = point_light("{ wavelengths = [400, 550, 700], values = [1, 2, 3] }");
    let s = load(&text).scene;
    assert_eq!(
        spectral(&s.lights[0].color).table().value,
        vec![1.0, 2.0, 3.0]
    );
}

#[test]
fn a_material_spectrum_is_a_reflectance_rendered_as_one() {
    let text = material(
        "lambert",
        "color",
        "{ file = \"data:cornell_box_reflectance.csv\", column = \"red\" }",
    );
    let loaded = load(&text);
    assert!(
        !loaded.warnings.iter().any(|w| w.contains("RGB only")),
        "{:?}",
        loaded.warnings
    );
    let brdf = &loaded.scene.materials[0];
    let albedo = |ctx: &EvalContext| {
        use lustre_core::brdf::Brdf;
        brdf.albedo(lustre_core::math::Vec3::Z, ctx)
    };
    // The measured red paint: 0.04 at 400 nm, about 0.6 past 650 nm.
    let lambdas = [400.0, 500.0, 600.0, 680.0];
    let a = albedo(&EvalContext::spectral(Wavelengths(lambdas)));
    assert!((a[0] - 0.040).abs() < 1e-5, "{a:?}");
    assert!(a[3] > 0.5, "{a:?}");
    // In RGB mode it is the spectrum's colour under D65: red.
    let rgb = albedo(&EvalContext::RGB);
    assert!(rgb[0] > 3.0 * rgb[1] && rgb[0] > 3.0 * rgb[2], "{rgb:?}");
}

#[test]
fn an_rgb_only_parameter_warns_instead_of_dropping_the_spectrum() {
    // Cook-Torrance reads its Schlick F0 in RGB only.
    let text = material(
        "cook_torrance",
        "f0",
        "{ wavelengths = [400, 700], values = [0.5, 0.9] }",
    );
    let loaded = load(&text);
    assert!(
        loaded.warnings.iter().any(|w| w.contains("\"f0\"")
            && w.contains("RGB only")
            && w.starts_with("scene.toml:")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn a_file_is_relative_to_the_scene_and_csv_errors_name_its_line() {
    let dir = scratch("spectra_relative");
    std::fs::write(
        dir.join("paint.csv"),
        "# my paint\nwavelength_nm,blue,red\n400,0.8,0.1\n700,0.1,0.8\n",
    )
    .unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        material(
            "lambert",
            "color",
            "{ file = \"paint.csv\", column = \"red\" }",
        ),
    )
    .unwrap();
    let s = load_file(&scene).unwrap_or_else(|e| panic!("{e}")).scene;
    assert_eq!(s.materials.len(), 1);

    std::fs::write(
        dir.join("paint.csv"),
        "# my paint\nwavelength_nm,blue,red\n400,0.8,0.1\n500,0.5,oops\n",
    )
    .unwrap();
    let msg = load_file(&scene).unwrap_err().to_string();
    let csv = dir.join("paint.csv").display().to_string();
    assert!(msg.contains(":8:"), "the scene's line: {msg}");
    assert!(msg.contains("field \"color\""), "{msg}");
    assert!(
        msg.contains(&format!("{csv}:4:")),
        "the CSV's own line: {msg}"
    );
    assert!(msg.contains("'oops' is not a number"), "{msg}");

    let missing = material("lambert", "color", "{ file = \"nope.csv\" }");
    std::fs::write(&scene, missing).unwrap();
    let msg = load_file(&scene).unwrap_err().to_string();
    assert!(msg.contains("nope.csv"), "{msg}");
}

#[test]
fn spectrum_errors_name_the_field() {
    expect_error(
        &point_light("{ illuminant = \"D56\" }"),
        8,
        &[
            "light \"point light 1\" field \"color\"",
            "unknown illuminant \"D56\"",
            "\"D65\"",
        ],
    );
    expect_error(
        &point_light("{ wavelengths = [400, 500, 450], values = [1, 1, 1] }"),
        8,
        &["field \"color\"", "entry 3", "must increase"],
    );
    expect_error(
        &point_light("{ wavelengths = [400, 500], values = [1, -0.2] }"),
        8,
        &["entry 2", "negative"],
    );
    expect_error(
        &point_light("{ wavelengths = [400, 500], values = [1] }"),
        8,
        &["one value per wavelength"],
    );
    expect_error(
        &point_light("{ blackbody = -5 }"),
        8,
        &["\"blackbody\"", "kelvin"],
    );
    expect_error(
        &point_light("{ illuminant = \"D65\", blackbody = 5000 }"),
        8,
        &["one source"],
    );
    expect_error(
        &point_light("{ illuminat = \"D65\" }"),
        8,
        &["unknown key \"illuminat\"", "did you mean \"illuminant\""],
    );
    expect_error(
        &point_light("{ illuminant = \"D65\", column = 2 }"),
        8,
        &["\"column\" applies to \"file\" only"],
    );
    expect_error(
        &point_light("{ file = \"data:cornell_box_reflectance.csv\" }"),
        8,
        &[
            "data:cornell_box_reflectance.csv",
            "3 value columns",
            "\"white\"",
        ],
    );
    expect_error(
        &point_light("{ file = \"data:cornell_box_reflectance.csv\", column = \"blue\" }"),
        8,
        &["no column named \"blue\""],
    );
    expect_error(&point_light("[1, -1, 0]"), 8, &["negative"]);
    expect_error(&point_light("\"red\""), 8, &["expected a colour"]);
}

#[test]
fn a_reflectance_above_one_is_refused() {
    expect_error(
        &material(
            "lambert",
            "color",
            "{ wavelengths = [400, 500, 600], values = [0.5, 1.2, 0.5] }",
        ),
        8,
        &[
            "material \"m\" field \"color\"",
            "1.2",
            "500 nm",
            "out of range [0, 1]",
        ],
    );
    // A light is not a reflectance: the same table is a fine light colour.
    load(&point_light(
        "{ wavelengths = [400, 500, 600], values = [0.5, 1.2, 0.5] }",
    ));
    // Light spectra are not material colours.
    expect_error(
        &material("lambert", "color", "{ illuminant = \"D65\" }"),
        8,
        &["a light's spectrum"],
    );
    // A spectrum for a parameter that is not a colour.
    expect_error(
        &material(
            "phong",
            "ks",
            "{ wavelengths = [400, 500], values = [0.5, 0.5] }",
        ),
        8,
        &["field \"ks\"", "expected a number"],
    );
}

#[test]
fn an_emissive_object_takes_a_spectrum() {
    let text = format!(
        "{CAMERA}\n[[object]]\nshape = \"sphere\"\nemission = {{ blackbody = 5000, scale = 3 }}\n"
    );
    let s = load(&text).scene;
    let rgb = s.area_lights[0].color.light_rgb();
    assert!((rgb.luminance() - 3.0).abs() < 3e-3, "{rgb:?}");
}
