//! The texture syntax: what it accepts, and located errors for what it refuses.

use crate::support::{load_error, one_object, warns};
use lustre_core::texture::{TexPoint, Texture};
use lustre_scene::load_str;
use std::path::Path;

fn material(params: &str) -> String {
    one_object(
        &format!("model = \"cook_torrance\"\n{params}"),
        "shape = \"sphere\"",
    )
}

fn error(params: &str, dir: &Path) -> String {
    load_error(&material(params), dir, params)
}

fn tmp() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-scene-tex-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn every_kind_of_texture_is_accepted_and_evaluated() {
    let d = tmp();
    lustre_core::film::Film::new(4, 2, [0.2, 0.4, 0.6])
        .write_exr(&d.join("c.exr"))
        .unwrap();
    let text = material(
        r#"color = { texture = "mix", a = { texture = "checker", a = [1, 0, 0], b = [0, 0, 1], scale = 4 }, b = { image = "c.exr", wrap = "clamp", offset = [0.5, 0], rotation_deg = 45 }, amount = 0.25 }
alpha = { texture = "grid", line = 0.1, fill = { texture = "scale", input = 0.5, by = 0.8 }, width = 0.1, scale = [8, 4] }"#,
    );
    let loaded = load_str(&text, "t.toml", &d).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let tex = loaded.scene.materials[0].textures.as_ref().unwrap();
    let params: Vec<_> = tex.lobes[0]
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(params, ["color", "alpha"]);
    // At UV (0.1, 0.1) the checker is in an even cell (red); the image is uniform.
    let color = tex.lobes[0].params[0]
        .texture
        .eval(&TexPoint::at([0.1, 0.1].into()));
    let want = [0.75 + 0.25 * 0.2, 0.25 * 0.4, 0.25 * 0.6];
    for k in 0..3 {
        assert!((color[k] - want[k]).abs() < 1e-6, "{color:?}");
    }
    // Between the grid lines: the scaled fill.
    let alpha = tex.lobes[0].params[1]
        .texture
        .eval(&TexPoint::at([0.06, 0.12].into()));
    assert!((alpha[0] - 0.4).abs() < 1e-12, "{alpha:?}");
}

#[test]
fn out_of_range_textures_are_clamped_with_a_warning() {
    let loaded = load_str(
        &material(r#"alpha = { texture = "checker", a = -0.5, b = 3, scale = 2 }"#),
        "t.toml",
        Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        warns(&loaded, &["\"alpha\"", "clamped"]),
        "{:?}",
        loaded.warnings
    );
    let t = &loaded.scene.materials[0].textures.as_ref().unwrap().lobes[0].params[0].texture;
    assert!(matches!(t, Texture::Clamp { .. }));
    let (lo, hi) = t.bounds();
    assert!(lo[0] >= 0.0 && hi[0].is_finite(), "{lo:?} {hi:?}");
}

#[test]
fn bad_textures_are_located_errors() {
    let d = tmp();
    std::fs::write(d.join("photo.jpg"), b"\xff\xd8\xff").unwrap();
    let cases: &[(&str, &[&str])] = &[
        (
            r#"alpha = { texture = "chekcer", a = 0, b = 1 }"#,
            &[
                "t.toml:8:",
                "unknown texture \"chekcer\"",
                "did you mean \"checker\"",
            ],
        ),
        (
            r#"alpha = { texture = "checker", a = 0, b = 1, sclae = 3 }"#,
            &["t.toml:8:", "\"sclae\"", "did you mean \"scale\""],
        ),
        (
            r#"alpha = { texture = "checker", a = 0 }"#,
            &["texture field \"b\": missing"],
        ),
        (
            r#"alpha = { texture = "checker", a = "x", b = 1 }"#,
            &["texture field \"a\": expected a finite number"],
        ),
        (
            r#"alpha = { texture = "checker", a = 0, b = 1, scale = 0 }"#,
            &["\"scale\"", "other than 0"],
        ),
        (
            r#"alpha = { texture = "mix", a = 0, b = { texture = "grid", line = 1, fill = 0, width = 2 } }"#,
            &["\"b.width\"", "[0, 1]"],
        ),
        (
            r#"alpha = { image = "missing.png" }"#,
            &["t.toml:8:", "field \"alpha\"", "missing.png"],
        ),
        (
            r#"alpha = { image = "photo.jpg" }"#,
            &["photo.jpg", "unsupported image format"],
        ),
        (
            r#"alpha = { image = "x.png", wrap = "tile" }"#,
            &["\"wrap\"", "\"repeat\", \"clamp\", \"mirror\""],
        ),
        (
            r#"distribution = { texture = "checker", a = 0, b = 1 }"#,
            &[
                "field \"distribution\"",
                "only number and colour parameters",
            ],
        ),
        (
            r#"glossiness = { texture = "checker", a = 0, b = 1 }"#,
            &["field \"glossiness\"", "unknown parameter"],
        ),
    ];
    for (params, wants) in cases {
        let e = error(params, &d);
        for w in *wants {
            assert!(e.contains(w), "{params}\n  gave: {e}\n  without: {w}");
        }
    }
}

#[test]
fn every_built_in_shape_has_uvs_in_the_unit_square() {
    use lustre_core::math::{Vec2, Vec3};
    use lustre_scene::shapes;
    let profile = [
        Vec2::new(0.5, 0.0),
        Vec2::new(1.0, 0.5),
        Vec2::new(0.3, 1.0),
    ];
    let meshes = [
        ("sphere", shapes::uv_sphere(1.0, 16, 8)),
        ("plane", shapes::quad(Vec2::new(2.0, 3.0))),
        ("box", shapes::cuboid(Vec3::ONE)),
        ("cylinder", shapes::cylinder(1.0, 2.0, 12, true)),
        ("cone", shapes::cone(1.0, 2.0, 12, true)),
        ("revolution", shapes::revolution(&profile, 12)),
        ("teapot", lustre_scene::teapot::teapot(4)),
    ];
    for (name, m) in meshes {
        let uvs = m.uvs.as_ref().unwrap_or_else(|| panic!("{name}: no UVs"));
        assert_eq!(uvs.len(), m.positions.len(), "{name}");
        assert!(
            uvs.iter()
                .all(|t| (0.0..=1.0).contains(&t.x) && (0.0..=1.0).contains(&t.y)),
            "{name}"
        );
        // Not all one point: the parameterisation spans the square.
        let (lo, hi) = uvs
            .iter()
            .fold((Vec2::splat(1.0), Vec2::ZERO), |(lo, hi), t| {
                (lo.min(*t), hi.max(*t))
            });
        assert!(
            lo.cmple(Vec2::splat(0.01)).all() && hi.cmpge(Vec2::splat(0.99)).all(),
            "{name}: {lo} {hi}"
        );
    }
}
