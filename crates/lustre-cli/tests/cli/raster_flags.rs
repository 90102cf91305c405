//! The raster renderer's command-line settings: antialiasing, fast Phong, and area lights
//! drawn whatever chose the raster.

use crate::common::render;

fn out(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lustre-raster-flags-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn area_warnings(stderr: &[u8]) -> usize {
    String::from_utf8_lossy(stderr)
        .matches("area light(s) (quads or emissive meshes)")
        .count()
}

/// The render succeeded without the raster's area-light warning, and its PNG `name` is lit
/// by the box's ceiling panel: far from the black image of an unlit box.
fn lit_by_the_panel_without_warning(o: &std::process::Output, name: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(area_warnings(&o.stderr), 0, "{err}");
    assert!(mean_value(&out(name)) > 20.0);
}

/// The built-in area-lit Cornell box rendered with `flags` into the PNG `name`.
fn cornell_box_area(flags: &[&str], name: &str) -> std::process::Output {
    let example = ["--example", "cornell_box_area"];
    render(None, &[&example[..], flags].concat(), &out(name))
        .output()
        .unwrap()
}

/// The mean of a PNG's 8-bit values.
fn mean_value(path: &std::path::Path) -> f64 {
    let img = image::open(path).unwrap().to_rgb8();
    let sum: u64 = img.as_raw().iter().map(|&v| v as u64).sum();
    sum as f64 / img.as_raw().len() as f64
}

#[test]
fn raster_on_an_area_lit_scene_draws_its_light_whatever_chose_it() {
    // The flag chooses the raster for a scene that asks for the path tracer.
    let o = cornell_box_area(&["--renderer", "raster", "--width", "48"], "area_flag.png");
    lit_by_the_panel_without_warning(&o, "area_flag.png");
    // The scene file chooses it.
    let toml = lustre_scene::example("cornell_box_area")
        .unwrap()
        .toml
        .replace("renderer = \"path\"", "renderer = \"raster\"");
    let path = out("area_raster.toml");
    std::fs::write(&path, toml).unwrap();
    let o = render(Some(&path), &["--width", "48"], &out("area_file.png"))
        .output()
        .unwrap();
    lit_by_the_panel_without_warning(&o, "area_file.png");
    // The tracer draws area lights: no warning either.
    let flags = ["--renderer", "direct", "--width", "24", "--spp", "1"];
    let o = cornell_box_area(&flags, "area_direct.png");
    assert!(o.status.success());
    assert_eq!(area_warnings(&o.stderr), 0);
}

#[test]
fn msaa_and_fast_phong_flags_render_and_bad_counts_are_refused() {
    let flags = ["--msaa", "4", "--sample-shading", "--shading", "fast-phong"];
    let o = render(
        None,
        &[&flags[..], &["--width", "64"]].concat(),
        &out("msaa.png"),
    )
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = render(None, &["--msaa", "3"], &out("msaa3.png"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let path = out("msaa3.toml");
    std::fs::write(
        &path,
        "[camera]\neye = [0, 0, 4]\nlook_at = [0, 0, 0]\nwidth = 16\nheight = 16\n[render]\nmsaa = 3\n",
    )
    .unwrap();
    let o = render(Some(&path), &[], &out("m.png")).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("msaa") && err.contains(":7:"), "{err}");
}
