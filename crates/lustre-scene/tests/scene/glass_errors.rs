//! Bad dielectric input gives located errors: an index <= 0 or NaN, an unknown table, a
//! formula with a pole in the visible, a CSV that does not cover the rendered wavelengths.

use lustre_scene::load_str;
use std::path::Path;

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

/// The material on lines 4-6, its third line `field`; the error must name line 6 and say
/// every needle.
fn expect(field: &str, base: &Path, needles: &[&str]) {
    let text = format!("{CAMERA}[[material]]\nname = \"glass\"\nmodel = \"dielectric\"\n{field}\n");
    let err = match load_str(&text, "scene.toml", base) {
        Ok(_) => panic!("expected an error for {field}"),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(msg.starts_with("scene.toml:7:"), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "'{n}' not in: {msg}");
    }
}

#[test]
fn a_non_positive_or_nan_index_is_refused_at_its_line() {
    expect("ior = -1.0", Path::new("."), &["ior", "out of range"]);
    expect("ior = 0.0", Path::new("."), &["ior", "out of range"]);
    expect("ior = nan", Path::new("."), &["ior", "finite"]);
    expect("ext_ior = -2", Path::new("."), &["ext_ior"]);
}

#[test]
fn unknown_tables_and_bad_formulas_are_refused_at_their_line() {
    expect(
        "ior_table = \"Cu\"",
        Path::new("."),
        &["ior_table", "BK7, water, PMMA"],
    );
    expect(
        "ior_formula = \"sellmeier 1 0 0 0.25 0 0\"",
        Path::new("."),
        &["ior_formula", "nm", "> 0"],
    );
    expect(
        "ior_formula = \"cauchy 1.5\"",
        Path::new("."),
        &["ior_formula", "2 or 3 numbers"],
    );
}

#[test]
fn a_table_that_misses_the_rendered_wavelengths_is_refused() {
    let dir = std::env::temp_dir().join(format!("lustre_glass_errors_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("short.csv"),
        "wavelength_nm,n\n400,1.53\n550,1.52\n700,1.51\n",
    )
    .unwrap();
    expect(
        "ior_file = \"short.csv\"",
        &dir,
        &["ior_file", "400-700 nm", "360-830"],
    );
    std::fs::write(
        dir.join("negative.csv"),
        "wavelength_nm,n\n300,1.5\n600,-0.2\n900,1.5\n",
    )
    .unwrap();
    expect("ior_file = \"negative.csv\"", &dir, &["ior_file", "> 0"]);
    std::fs::write(
        dir.join("good.csv"),
        "# a flat index\nwavelength_nm,n\n350,1.45\n850,1.45\n",
    )
    .unwrap();
    let text = format!(
        "{CAMERA}[[material]]\nname = \"glass\"\nmodel = \"dielectric\"\nior_file = \"good.csv\"\n"
    );
    load_str(&text, "scene.toml", &dir).expect("a covering table loads");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_raster_renderer_warns_about_transmitting_materials() {
    let text = format!(
        "{CAMERA}[render]\nrenderer = \"raster\"\n[[material]]\nname = \"glass\"\nmodel = \"rough_dielectric\"\n\
         [[object]]\nname = \"ball\"\nshape = \"sphere\"\nmaterial = \"glass\"\n"
    );
    let scene = load_str(&text, "scene.toml", Path::new(".")).unwrap().scene;
    let warnings = lustre_scene::render_warnings(&scene);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("\"glass\"") && w.contains("lets light through")),
        "{warnings:?}"
    );
    // The path tracer draws it: no warning.
    let path = text.replace("renderer = \"raster\"", "renderer = \"path\"");
    let scene = load_str(&path, "scene.toml", Path::new(".")).unwrap().scene;
    assert!(lustre_scene::render_warnings(&scene).is_empty());
}
