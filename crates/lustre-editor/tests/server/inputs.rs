//! The parameter inputs beyond a constant, over real sockets: the spectrum of a colour, the
//! images a texture may name, textured previews, and textures saved to the library and
//! applied to a scene in the scene syntax.

use super::{editor, floats, get, post, temp_path};
use serde_json::json;

/// A 2 x 2 8-bit RGB PNG, written with the image crate's encoder.
fn write_png(path: &std::path::Path) {
    let img = image::RgbImage::from_fn(2, 2, |x, _| {
        if x == 0 {
            image::Rgb([230, 20, 20])
        } else {
            image::Rgb([230, 230, 230])
        }
    });
    img.save(path).expect("writes the PNG");
}

#[test]
fn the_spectrum_of_a_colour_is_the_renderers_upsampling() {
    let ed = editor(None);
    let r = post(&ed, "/api/spectrum", &json!({ "color": [0.1, 0.2, 0.7] }));
    assert_eq!(r.status, 200);
    let v = r.json();
    assert_eq!(v["range_nm"], json!([360.0, 830.0]));
    let values = floats(&v["value"]);
    // A blue: high at 450 nm, low at 650 nm.
    assert!(values[18] > 0.5 && values[58] < 0.2, "{values:?}");
    let r = post(&ed, "/api/spectrum", &json!({ "color": [2.0, 0.0, 0.0] }));
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["max"], json!(1.0));
    ed.shutdown();
}

#[test]
fn textures_preview_save_and_apply_with_images_of_the_library_folder_only() {
    let path = temp_path("textures");
    let _ = std::fs::remove_file(&path);
    let dir = path.parent().unwrap().to_path_buf();
    write_png(&dir.join("stripes.png"));
    std::fs::write(dir.join("notes.txt"), "not an image").unwrap();
    let ed = editor(Some(path.clone()));
    let listed = get(&ed, "/api/textures").json();
    assert_eq!(listed["images"], json!(["stripes.png"]), "{listed}");

    let preview = |params: serde_json::Value| {
        post(
            &ed,
            "/api/preview",
            &json!({ "model": "lambert", "params": params, "size": 32, "environment": "lights" }),
        )
    };
    let constant = preview(json!({ "color": [0.5, 0.5, 0.5] }));
    let image = preview(json!({ "color": { "image": "stripes.png" } }));
    assert_eq!(
        image.status,
        200,
        "{}",
        String::from_utf8_lossy(&image.body)
    );
    assert_ne!(image.body, constant.body);
    // Under an environment (the studio, the default) a textured sample is lit by it: the
    // image differs from the same sample under the editor's lights.
    let checker = json!({ "color": { "texture": "checker", "a": 0.8, "b": 0.1 } });
    let lit = |environment: &str| {
        let r = post(
            &ed,
            "/api/preview",
            &json!({ "model": "lambert", "params": checker, "size": 32, "environment": environment }),
        );
        assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
        r.body
    };
    assert_ne!(lit("studio"), lit("lights"));
    // Nothing outside the folder's listing is read.
    for name in ["../x.png", "/etc/passwd", "notes.txt", "missing.png"] {
        let r = preview(json!({ "color": { "image": name } }));
        assert_eq!(r.status, 400, "{name}");
        assert_eq!(r.json()["param"], "color", "{name}");
    }
    // The reflectance views read the texture at the centre.
    let lobe = post(
        &ed,
        "/api/lobe",
        &json!({ "model": "lambert", "params": { "color": { "texture": "checker", "a": [0.6, 0.6, 0.6], "b": [0.0, 0.0, 0.0] } } }),
    );
    assert_eq!(lobe.status, 200);
    assert!((lobe.json()["albedo"][0].as_f64().unwrap() - 0.6).abs() < 1e-3);

    // Saved in the scene syntax, read back as the page sent it.
    let materials = json!([{ "name": "striped", "model": "lambert",
        "params": { "color": { "image": "stripes.png", "scale": 2 } } }]);
    let r = post(&ed, "/api/library", &json!({ "materials": materials }));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("color = { image = \"stripes.png\", scale = 2 }"),
        "{text}"
    );
    let back = get(&ed, "/api/library").json();
    assert_eq!(back["materials"], materials, "{back}");
    // The saved file loads as a scene's materials, the image found beside it.
    let scene = format!(
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nwidth = 8\nheight = 8\n{text}\n[[object]]\nshape = \"sphere\"\nmaterial = \"striped\"\n"
    );
    let loaded = lustre_scene::load_str(&scene, "lib.toml", &dir).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.scene.materials.iter().any(|m| m.textures.is_some()));

    // Applied to a scene in another folder: the image by its absolute path.
    let r = post(
        &ed,
        "/api/apply",
        &json!({ "scene": "default", "object": "teapot", "size": 64,
                 "material": { "name": "striped", "model": "lambert", "params": { "color": { "image": "stripes.png" } } } }),
    );
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    ed.shutdown();
    let _ = std::fs::remove_dir_all(&dir);
}
