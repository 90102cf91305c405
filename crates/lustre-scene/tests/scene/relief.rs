//! `normal_map` and `bump` on a material, and MTL texture maps: what is accepted, and
//! located errors for what is refused.

use crate::support::{load_error, one_object, warns};
use lustre_core::texture::relief::{NormalConvention, Relief};
use lustre_scene::load_str;
use std::path::{Path, PathBuf};

fn scene(material: &str, shape: &str) -> String {
    one_object(material, shape)
}

fn error(material: &str, dir: &Path) -> String {
    load_error(&scene(material, "shape = \"sphere\""), dir, material)
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-scene-relief-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn normal_maps_and_bumps_are_read_with_their_fields() {
    let d = tmp("ok");
    lustre_core::film::Film::new(4, 2, [0.5, 0.5, 1.0])
        .write_exr(&d.join("n.exr"))
        .unwrap();
    let m = |text: &str| {
        let loaded = load_str(&scene(text, "shape = \"sphere\""), "t.toml", &d)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let s = loaded.scene;
        (*s.materials[0].relief.clone().expect("a relief")).clone()
    };
    match m("model = \"lambert\"\nnormal_map = { image = \"n.exr\", strength = 0.5, convention = \"directx\" }") {
        Relief::NormalMap { strength, convention, .. } => {
            assert_eq!((strength, convention), (0.5, NormalConvention::DirectX))
        }
        other => panic!("{other:?}"),
    }
    match m("lobes = [{ model = \"lambert\" }]\nbump = { texture = \"checker\", a = 0, b = 1, height = 0.25 }") {
        Relief::Bump { height, .. } => assert_eq!(height, 0.25),
        other => panic!("{other:?}"),
    }
    // The defaults: OpenGL, strength 1, height 1.
    match m("model = \"lambert\"\nnormal_map = [0.5, 0.5, 1]") {
        Relief::NormalMap {
            strength,
            convention,
            ..
        } => {
            assert_eq!((strength, convention), (1.0, NormalConvention::OpenGl))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_mapped_material_gives_its_mesh_mikktspace_tangents_along_u() {
    let loaded = load_str(
        &scene(
            "model = \"lambert\"\nnormal_map = [0.6, 0.5, 0.9]",
            "shape = \"plane\"",
        ),
        "t.toml",
        Path::new("."),
    )
    .unwrap();
    let mesh = &loaded.scene.objects[0].mesh;
    for t in mesh.tangents.as_ref().unwrap() {
        assert!((*t - lustre_core::math::Vec3::X).length() < 1e-5, "{t:?}");
    }
}

#[test]
fn bad_maps_are_located_errors() {
    let d = tmp("bad");
    std::fs::write(d.join("bad.png"), b"not a png").unwrap();
    for (material, expected) in [
        (
            "model = \"lambert\"\nnormal_map = [0.5, 0.5]",
            "field \"normal_map\": a constant normal is a colour",
        ),
        (
            "model = \"lambert\"\nnormal_map = { image = \"missing.png\" }",
            "missing.png",
        ),
        (
            "model = \"lambert\"\nnormal_map = { image = \"bad.png\" }",
            "bad.png",
        ),
        (
            "model = \"lambert\"\nnormal_map = { image = \"a.png\", convention = \"up\" }",
            "field \"convention\": must be one of \"opengl\", \"directx\"",
        ),
        (
            "model = \"lambert\"\nnormal_map = { image = \"a.png\", strength = \"x\" }",
            "field \"strength\": must be a finite number",
        ),
        (
            "model = \"lambert\"\nnormal_map = { image = \"a.png\", strenght = 1 }",
            "unknown field",
        ),
        ("model = \"lambert\"\nbump = 0.5", "field \"bump\": must be a height texture"),
        ("model = \"lambert\"\nbump = { height = 2 }", "needs an \"image\" or a \"texture\""),
        (
            "model = \"lambert\"\nbump = { texture = \"checker\", a = 0, b = 1 }\nnormal_map = [0.5, 0.5, 1]",
            "give either \"normal_map\" or \"bump\", not both",
        ),
        (
            "lobes = [{ model = \"lambert\", bump = { texture = \"checker\", a = 0, b = 1 } }]",
            "belongs to the material, not to one of its lobes",
        ),
    ] {
        let e = error(material, &d);
        assert!(e.contains(expected), "{material}: {e}");
        assert!(e.starts_with("t.toml:"), "not located: {e}");
    }
}

#[test]
fn a_map_on_a_mesh_without_uvs_warns_that_it_is_ignored() {
    let d = tmp("nouv");
    std::fs::write(d.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let loaded = load_str(
        &scene(
            "model = \"lambert\"\nnormal_map = [0.6, 0.5, 0.9]",
            "shape = \"obj\"\nfile = \"tri.obj\"",
        ),
        "t.toml",
        &d,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        warns(&loaded, &["has no UVs", "normal map"]),
        "{:?}",
        loaded.warnings
    );
}

const MTL_SCENE: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[object]]\nname = \"o\"\nshape = \"obj\"\nfile = \"models/quad.obj\"\n";

#[test]
fn mtl_maps_drive_the_phong_material_relative_to_the_mtl_file() {
    let d = tmp("mtl");
    let sub = d.join("models");
    std::fs::create_dir_all(sub.join("tex")).unwrap();
    for name in ["kd.exr", "ks.exr", "ns.exr", "h.exr", "n.exr"] {
        lustre_core::film::Film::new(2, 2, [0.5, 0.5, 1.0])
            .write_exr(&sub.join("tex").join(name))
            .unwrap();
    }
    std::fs::write(
        sub.join("quad.obj"),
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3 4/4\nusemtl b\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    std::fs::write(
        sub.join("quad.mtl"),
        "newmtl a\nKd 0.8 0.4 0.2\nKs 0.5 0.5 0.5\nNs 40\nmap_Kd -s 2 2 tex/kd.exr\nmap_Ks tex/ks.exr\nmap_Ns tex/ns.exr\nmap_Bump -bm 0.05 -mm 0 1 tex/h.exr\nmap_d tex/h.exr\n\nnewmtl b\nKd 0.5 0.5 0.5\nnorm tex/n.exr\n",
    )
    .unwrap();
    let loaded = load_str(MTL_SCENE, "t.toml", &d).unwrap_or_else(|e| panic!("{e}"));
    let by_name = |n: &str| {
        loaded
            .scene
            .materials
            .iter()
            .find(|m| m.name.ends_with(n))
            .unwrap_or_else(|| panic!("no material {n}"))
    };
    let a = by_name("/a");
    let names: Vec<&str> = a.textures.as_ref().unwrap().lobes[0]
        .params
        .iter()
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(names, ["color", "ks", "n"]);
    match a.relief.as_deref() {
        Some(Relief::Bump { height, .. }) => assert_eq!(*height, 0.05),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        by_name("/b").relief.as_deref(),
        Some(Relief::NormalMap { .. })
    ));
    let w = loaded.warnings.join("\n");
    assert!(w.contains("-mm 0 1") && w.contains("not supported"), "{w}");
    assert!(w.contains("map_d (opacity) is not rendered"), "{w}");
    // A missing map is an error that names the file where the MTL file is.
    std::fs::remove_file(sub.join("tex/ks.exr")).unwrap();
    let e = match load_str(MTL_SCENE, "t.toml", &d) {
        Ok(_) => panic!("a missing map is refused"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("models/tex/ks.exr") && e.contains("map_Ks"),
        "{e}"
    );
}
