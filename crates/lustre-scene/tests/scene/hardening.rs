//! Inputs found by trying to break the loader: each is a clear, located error (or now loads),
//! never a panic, a hang or an unbounded read.

use lustre_scene::{load_file, load_str};
use std::path::{Path, PathBuf};

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nwidth = 32\nheight = 24\n";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lustre-hardening-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene in `dir` whose one object is `file`.
fn obj_scene(file: &str) -> String {
    format!("{CAMERA}\n[[object]]\nshape = \"obj\"\nfile = \"{file}\"\n")
}

fn load_error(text: &str, dir: &Path) -> String {
    match load_str(text, "scene.toml", dir) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const TRIANGLE: &str = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";

#[test]
fn mtl_kd_with_fewer_than_three_numbers_is_a_located_error() {
    let dir = scratch("mtl");
    std::fs::write(dir.join("t.obj"), TRIANGLE).unwrap();
    for key in ["Kd", "Ka", "Ks", "Ke"] {
        for numbers in ["", " 0.5", " 0.5 0.25"] {
            std::fs::write(dir.join("m.mtl"), format!("newmtl a\n{key}{numbers}\n")).unwrap();
            let text = obj_scene("t.obj");
            let caught = std::panic::catch_unwind(|| load_error(&text, &dir));
            let msg =
                caught.unwrap_or_else(|_| panic!("the loader panicked on \"{key}{numbers}\""));
            assert!(msg.starts_with("scene.toml:"), "{msg}");
            assert!(
                msg.contains("m.mtl:2: field \"{key}\"".replace("{key}", key).as_str()),
                "{msg}"
            );
        }
    }
}

#[test]
fn obj_errors_name_the_obj_line_and_field() {
    let dir = scratch("objline");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").unwrap();
    let msg = load_error(&obj_scene("bad.obj"), &dir);
    assert!(
        msg.contains("bad.obj:4: field \"f\": position index 9"),
        "{msg}"
    );
    std::fs::write(dir.join("nan.obj"), "v 0 0 zero\n").unwrap();
    let msg = load_error(&obj_scene("nan.obj"), &dir);
    assert!(
        msg.contains("nan.obj:1: field \"v\": \"zero\" is not a number"),
        "{msg}"
    );
}

#[test]
fn non_utf8_obj_names_its_line() {
    let dir = scratch("utf8");
    std::fs::write(dir.join("b.obj"), b"v 0 0 0\nv 1 0 0\n# caf\xe9\n").unwrap();
    let msg = load_error(&obj_scene("b.obj"), &dir);
    assert!(
        msg.contains("line 3, column 6") && msg.contains("not UTF-8"),
        "{msg}"
    );
}

#[test]
fn device_files_are_refused_before_reading() {
    let dir = scratch("devices");
    for device in ["/dev/zero", "/dev/urandom"] {
        // As an OBJ, as a spectrum CSV, as measured data, and as the scene file itself.
        let msg = load_error(&obj_scene(device), &dir);
        assert!(msg.contains("not a regular file"), "{msg}");
        let text = format!(
            "{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\ncolor = {{ file = \"{device}\" }}\n"
        );
        let msg = load_error(&text, &dir);
        assert!(msg.contains("not a regular file"), "{msg}");
        let text = format!(
            "{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"measured\"\nfile = \"{device}\"\n"
        );
        let msg = load_error(&text, &dir);
        assert!(msg.contains("not a regular file"), "{msg}");
        let msg = load_file(Path::new(device)).unwrap_err().to_string();
        assert!(msg.contains("not a regular file"), "{msg}");
    }
}

#[test]
fn a_scene_file_over_the_size_cap_is_refused_unread() {
    // A sparse file: its size is past the cap without writing the bytes.
    let p = scratch("big").join("big.toml");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(lustre_core::io::MAX_SCENE_FILE_BYTES + 1)
        .unwrap();
    let msg = load_file(&p).unwrap_err().to_string();
    assert!(msg.contains("more than the limit"), "{msg}");
}

#[test]
fn principled_subsurface_is_a_parameter_beside_the_medium_table() {
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"skin\"\nmodel = \"principled\"\nsubsurface = 0.5\n\
         \n[[material]]\nname = \"marble\"\nmodel = \"lambert\"\nsubsurface = {{ preset = \"marble\", unit = \"cm\" }}\n\
         \n[[material]]\nname = \"both\"\nsubsurface = {{ preset = \"skin1\", unit = \"mm\" }}\n\
         lobes = [{{ model = \"principled\", subsurface = 0.25 }}]\n"
    );
    let loaded = load_str(&text, "scene.toml", Path::new(".")).unwrap();
    let skin = &loaded.scene.materials[0];
    assert!(skin.subsurface.is_none());
    assert_eq!(skin.lobes[0].model, "principled");
    assert!(loaded.scene.materials[1].subsurface.is_some());
    // The principled parameter in a lobe, the medium on the material.
    let both = &loaded.scene.materials[2];
    assert!(both.subsurface.is_some());
    assert_eq!(both.lobes[0].model, "principled");
    // A number on a model without that parameter is that model's unknown parameter.
    let text =
        format!("{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\nsubsurface = 0.5\n");
    let msg = load_error(&text, Path::new("."));
    assert!(
        msg.starts_with("scene.toml:10:") && msg.contains("subsurface"),
        "{msg}"
    );
    // A misspelt field inside the table is still caught, at its line.
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\nsubsurface = {{ presett = \"marble\" }}\n"
    );
    let msg = load_error(&text, Path::new("."));
    assert!(msg.contains("presett"), "{msg}");
}

#[test]
fn a_million_character_unknown_model_gets_a_short_error() {
    let name = "q".repeat(1_000_000);
    let text = format!("{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"{name}\"\n");
    let msg = load_error(&text, Path::new("."));
    assert!(
        msg.contains("unknown model"),
        "{}",
        &msg[..200.min(msg.len())]
    );
    assert!(msg.len() < 2000, "a {}-byte message", msg.len());
    assert!(msg.contains("(1000000 characters)"), "{msg}");
    // The same for a million-character material name and an unknown choice.
    let text = format!("{CAMERA}\n[[material]]\nname = \"{name}\"\nmodel = \"phong\"\nks = 2\n");
    let msg = load_error(&text, Path::new("."));
    assert!(msg.len() < 2000, "a {}-byte message", msg.len());
    let text = format!("{CAMERA}\n[render]\nshading = \"{name}\"\n");
    let msg = load_error(&text, Path::new("."));
    assert!(msg.len() < 2000, "a {}-byte message", msg.len());
}

#[test]
fn area_lights_need_no_warning_in_either_renderer() {
    let text = format!(
        "{CAMERA}\n[render]\nrenderer = \"raster\"\n\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\n\
         \n[[object]]\nshape = \"quad\"\nmaterial = \"m\"\nemission = [1, 1, 1]\n"
    );
    let loaded = load_str(&text, "scene.toml", Path::new(".")).unwrap();
    let mut scene = loaded.scene;
    // The raster samples area lights (lustre-raster's area_samples), as the tracers do.
    let warned = lustre_scene::render_warnings(&scene);
    assert!(
        warned.iter().all(|w| !w.contains("area light")),
        "{warned:?}"
    );
    scene.settings.renderer = lustre_core::scene::Renderer::Path;
    assert!(lustre_scene::render_warnings(&scene)
        .iter()
        .all(|w| !w.contains("area light")));
}
