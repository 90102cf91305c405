//! glTF 2.0 import: the node hierarchy, camera and lights map as documented; `.glb` and
//! `.gltf` + `.bin` give the same scene; bad files give located errors.

use crate::support::gltf_writer::{glb, quad_buffer, quad_json};
use crate::support::spot;

use lustre_core::light::{LightKind, SpotProfile};
use lustre_core::math::{Mat4, Vec3};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-gltf-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_pair(dir: &std::path::Path) -> (PathBuf, PathBuf) {
    let bin = quad_buffer();
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let gltf = dir.join("scene.gltf");
    std::fs::write(&gltf, quad_json(Some("scene.bin"), bin.len())).unwrap();
    let glb_path = dir.join("scene.glb");
    std::fs::write(&glb_path, glb(&quad_json(None, bin.len()), &bin)).unwrap();
    (gltf, glb_path)
}

#[test]
fn glb_and_gltf_with_an_external_buffer_give_the_same_scene() {
    let dir = temp_dir("same");
    let (gltf, glb_path) = write_pair(&dir);
    let a = lustre_scene::formats::import_file(&gltf).unwrap();
    let b = lustre_scene::formats::import_file(&glb_path).unwrap();
    let body = |t: &str| t.split_once('\n').unwrap().1.to_string();
    assert_eq!(body(&a.toml), body(&b.toml));
    assert_eq!(a.meshes.len(), 1);
    assert_eq!(a.meshes[0].1.mesh, b.meshes[0].1.mesh);
    let sa = lustre_scene::load_file(&gltf).unwrap();
    let sb = lustre_scene::load_file(&glb_path).unwrap();
    assert_eq!(
        format!("{:?}", sa.scene.objects),
        format!("{:?}", sb.scene.objects)
    );
    assert_eq!(sa.scene.camera, sb.scene.camera);
    assert_eq!(sa.scene.lights, sb.scene.lights);
}

#[test]
fn hierarchy_camera_lights_and_materials_map_as_documented() {
    let dir = temp_dir("map");
    let (gltf, _) = write_pair(&dir);
    let loaded = lustre_scene::load_file(&gltf).unwrap();
    let s = &loaded.scene;
    // Node world matrices: root T(1,0,0) S(2) then the child's T(0,1,0).
    assert_eq!(s.objects.len(), 2);
    let child = Mat4::from_translation(Vec3::X)
        * Mat4::from_scale(Vec3::splat(2.0))
        * Mat4::from_translation(Vec3::Y);
    assert_eq!(s.objects[0].transform, child);
    let by_matrix = Mat4::from_translation(Vec3::X)
        * Mat4::from_scale(Vec3::splat(2.0))
        * Mat4::from_translation(Vec3::new(0.5, -1.0, 0.25));
    assert_eq!(s.objects[1].transform, by_matrix);
    assert!(std::sync::Arc::ptr_eq(
        &s.objects[0].mesh,
        &s.objects[1].mesh
    ));
    // Camera: yfov exactly, aspect 1.5 as whole pixels.
    assert_eq!(s.camera.eye, Vec3::new(0.0, 0.0, 10.0));
    assert_eq!(s.camera.look_at, Vec3::new(0.0, 0.0, 9.0));
    assert!((s.camera.fov_y - 0.75).abs() < 1e-6, "{}", s.camera.fov_y);
    assert_eq!(s.camera.width as f32 / s.camera.height as f32, 1.5);
    assert_eq!((s.camera.near, s.camera.far), (0.5, 50.0));
    // Lights: candela / 683 = W/sr; the spot's cone in the glTF profile.
    assert_eq!(s.lights.len(), 2);
    assert!((s.lights[0].intensity - 10.0).abs() < 1e-4);
    assert_eq!(
        s.lights[0].kind,
        LightKind::Point {
            position: Vec3::new(0.0, 4.0, 4.0)
        }
    );
    let (position, direction, cutoff, profile) = spot(&s.lights[1].kind);
    assert_eq!(position, Vec3::new(0.0, 0.0, 6.0));
    assert_eq!(direction, -Vec3::Z);
    assert!((cutoff - 0.5).abs() < 1e-6);
    let SpotProfile::Gltf { inner_angle } = profile else {
        panic!("{profile:?}")
    };
    assert!((inner_angle - 0.2).abs() < 1e-6);
    assert!((s.lights[1].intensity - 2.0).abs() < 1e-5);
    // Material onto principled; the texture and the unknown extension named in warnings.
    let m = s
        .materials
        .iter()
        .find(|m| m.name == "red")
        .expect("material red");
    assert_eq!(m.lobes.len(), 1, "{m:?}");
    let w = loaded.warnings.join("\n");
    assert!(
        w.contains("occlusionTexture (embedded image 0)") && w.contains("not applied"),
        "{w}"
    );
    assert!(
        w.contains("EXT_made_up") && !w.contains("KHR_lights_punctual,"),
        "{w}"
    );
}

#[test]
fn bad_gltf_files_give_located_errors() {
    let dir = temp_dir("bad");
    let bin = quad_buffer();
    // Missing buffer file: the path looked for.
    let p = dir.join("missing.gltf");
    std::fs::write(&p, quad_json(Some("nothere.bin"), bin.len())).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("missing.gltf") && e.contains("nothere.bin"),
        "{e}"
    );
    // Truncated external buffer.
    std::fs::write(dir.join("short.bin"), &bin[..100]).unwrap();
    let p = dir.join("short.gltf");
    std::fs::write(&p, quad_json(Some("short.bin"), bin.len())).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("declares 140 bytes") && e.contains("holds 100"),
        "{e}"
    );
    // A GLB whose binary chunk is shorter than an accessor reads: a byte offset.
    let json = quad_json(None, 100);
    let p = dir.join("short.glb");
    std::fs::write(&p, glb(&json, &bin[..100])).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(e.contains("byte ") && e.contains("of the file"), "{e}");
    // An index past the vertex count.
    let mut bad = bin.clone();
    let n = bad.len();
    bad[n - 2..].copy_from_slice(&7u16.to_le_bytes());
    let p = dir.join("index.glb");
    std::fs::write(&p, glb(&quad_json(None, bad.len()), &bad)).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("index 5 is 7, out of range (POSITION has 4 vertices)"),
        "{e}"
    );
    // Malformed JSON: serde's line and column.
    let p = dir.join("broken.gltf");
    std::fs::write(
        &p,
        "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ oops ]\n}",
    )
    .unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(e.contains("line 3"), "{e}");
    // Non-triangle primitives are refused by name.
    let p = dir.join("lines.glb");
    let json =
        quad_json(None, bin.len()).replace("\"material\": 0", "\"material\": 0, \"mode\": 1");
    std::fs::write(&p, glb(&json, &bin)).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(e.contains("mode LINES is not supported"), "{e}");
}

/// A textured quad: glTF UVs (0,0) (1,0) (1,1) (0,1) on the corners, a base-colour image
/// in the file beside it and a metallic-roughness image in the GLB's binary chunk.
/// `base_info` is the JSON of the baseColorTexture's texture info.
fn textured_glb(dir: &std::path::Path, base_info: &str, sampler: &str) -> PathBuf {
    // Rows top to bottom: red, green / blue, grey 188.
    let albedo = crate::support::gltf_writer::png_rgb8(
        2,
        2,
        &[255, 0, 0, 0, 255, 0, 0, 0, 255, 188, 188, 188],
    );
    std::fs::write(dir.join("albedo.png"), &albedo).unwrap();
    // Green = roughness, blue = metallic.
    let mr = crate::support::gltf_writer::png_rgb8(
        2,
        2,
        &[0, 51, 255, 0, 102, 0, 0, 153, 255, 0, 204, 0],
    );
    let mut bin = quad_buffer();
    let mr_offset = bin.len();
    bin.extend(&mr);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let json = quad_json(None, bin.len())
        .replace(
            r#""metallicFactor": 0.25, "roughnessFactor": 0.5}, "occlusionTexture": {"index": 0}}]"#,
            &format!(
                r#""metallicFactor": 0.5, "roughnessFactor": 1, "baseColorTexture": {base_info}, "metallicRoughnessTexture": {{"index": 1}}}}}}]"#
            ),
        )
        .replace("[0.8, 0.1, 0.1, 1]", "[0.5, 1, 1, 1]")
        .replace(
            r#""textures": [{"source": 0}]"#,
            &format!(r#""samplers": [{sampler}], "textures": [{{"source": 0, "sampler": 0}}, {{"source": 1}}]"#),
        )
        .replace(
            r#"{"buffer": 0, "byteOffset": 128, "byteLength": 12}"#,
            &format!(
                r#"{{"buffer": 0, "byteOffset": 128, "byteLength": 12}}, {{"buffer": 0, "byteOffset": {mr_offset}, "byteLength": {}}}"#,
                mr.len()
            ),
        );
    // The images: one file beside the .glb, one in its binary chunk.
    let (head, rest) = json.split_once(r#""images": ["#).unwrap();
    let rest = &rest[rest.find("\"meshes\"").unwrap()..];
    let json = format!(
        r#"{head}"images": [{{"uri": "albedo.png"}}, {{"bufferView": 3, "mimeType": "image/png"}}],
  {rest}"#
    );
    assert!(json.contains("metallicRoughnessTexture") && json.contains("\"bufferView\": 3"));
    let p = dir.join("textured.glb");
    std::fs::write(&p, glb(&json, &bin)).unwrap();
    p
}

/// The material's texture for parameter `name`, looked up at Lustre UV `uv`.
fn texel(m: &lustre_core::material::Material, name: &str, uv: [f32; 2]) -> [f64; 3] {
    let t = m.textures.as_ref().expect("textured");
    let p = t.lobes[0]
        .params
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no texture on {name}"));
    p.texture
        .eval(&lustre_core::texture::TexPoint::at(uv.into()))
}

/// The material "red" of the textured quad.
fn red(loaded: &lustre_scene::LoadedScene) -> &lustre_core::material::Material {
    loaded
        .scene
        .materials
        .iter()
        .find(|m| m.name == "red")
        .unwrap()
}

fn assert_near(a: [f64; 3], b: [f64; 3], tol: f64) {
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() <= tol, "{a:?} != {b:?}");
    }
}

#[test]
fn gltf_textures_resolve_to_their_texels_times_the_factors() {
    let dir = temp_dir("textured");
    let p = textured_glb(
        &dir,
        r#"{"index": 0}"#,
        r#"{"wrapS": 33071, "wrapT": 33071, "minFilter": 9729}"#,
    );
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let m = red(&loaded);
    let srgb = |b: u8| lustre_core::film::srgb_decode(b as f32 / 255.0) as f64;
    // glTF's v = 0 is the image's top row; Lustre's mesh keeps (u, 1 - v).
    assert_eq!(
        loaded.scene.objects[0].mesh.uvs.as_ref().unwrap()[0],
        lustre_core::math::Vec2::new(0.0, 1.0)
    );
    // Base colour: sRGB texels times baseColorFactor [0.5, 1, 1]. Texel centres at the
    // quarter points; Lustre UV (0.25, 0.75) is glTF (0.25, 0.25), the top-left texel.
    assert_near(texel(m, "base_color", [0.25, 0.75]), [0.5, 0.0, 0.0], 1e-6);
    assert_near(texel(m, "base_color", [0.75, 0.75]), [0.0, 1.0, 0.0], 1e-6);
    assert_near(texel(m, "base_color", [0.25, 0.25]), [0.0, 0.0, 1.0], 1e-6);
    let g = srgb(188);
    assert_near(texel(m, "base_color", [0.75, 0.25]), [0.5 * g, g, g], 1e-6);
    // Metallic = blue x 0.5, roughness = green x 1, both linear.
    let metallic = |uv| texel(m, "metallic", uv)[0];
    let roughness = |uv| texel(m, "roughness", uv)[0];
    assert!((metallic([0.25, 0.75]) - 0.5).abs() < 1e-6);
    assert!((metallic([0.75, 0.75]) - 0.0).abs() < 1e-6);
    assert!((roughness([0.25, 0.75]) - 0.2).abs() < 1e-6);
    assert!((roughness([0.75, 0.75]) - 0.4).abs() < 1e-6);
    assert!((roughness([0.25, 0.25]) - 0.6).abs() < 1e-6);
    assert!((roughness([0.75, 0.25]) - 0.8).abs() < 1e-6);
    // The sampler: CLAMP_TO_EDGE and LINEAR (no mip-maps) onto clamp and bilinear; the
    // texture without a sampler repeats and is filtered trilinearly.
    let param = |name: &str| {
        let t = m.textures.as_ref().unwrap().lobes[0]
            .params
            .iter()
            .find(|p| p.name == name)
            .unwrap()
            .texture
            .clone();
        match t {
            lustre_core::texture::Texture::Scale { a, .. } => match *a {
                lustre_core::texture::Texture::Image(i) => i,
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
    };
    let base = param("base_color");
    assert_eq!(base.wrap, lustre_core::texture::Wrap::Clamp);
    assert_eq!(base.filter, lustre_core::texture::Filter::Bilinear);
    let rough = param("roughness");
    assert_eq!(rough.wrap, lustre_core::texture::Wrap::Repeat);
    assert_eq!(rough.filter, lustre_core::texture::Filter::Trilinear);
    // Clamped: past the right edge reads the right column.
    assert_near(texel(m, "base_color", [1.7, 0.75]), [0.0, 1.0, 0.0], 1e-6);
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("baseColorTexture ("), "{w}");
    // Imported, the images are carried in memory, named for lustre convert.
    let imported = lustre_scene::formats::import_file(&p).unwrap();
    let names: Vec<&str> = imported.images.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["textured.image0.png", "textured.image1.png"]);
}

#[test]
fn khr_texture_transform_reads_the_texel_the_extension_names() {
    let dir = temp_dir("transform");
    // Rotate a quarter turn counter-clockwise, then offset by half a tile in u.
    let p = textured_glb(
        &dir,
        r#"{"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "rotation": 1.5707963267948966, "scale": [1, 1]}}}"#,
        "{}",
    );
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let m = red(&loaded);
    // glTF uv (0.25, 0.75): o + R uv = (0.5 - 0.75, 0.25) = (-0.25, 0.25), repeated to
    // (0.75, 0.25): the top-right texel (green). It is Lustre UV (0.25, 0.25).
    assert_near(texel(m, "base_color", [0.25, 0.25]), [0.0, 1.0, 0.0], 1e-4);
    // glTF (0.75, 0.25): (0.5 - 0.25, 0.75) = (0.25, 0.75), the bottom-left texel (blue).
    assert_near(texel(m, "base_color", [0.75, 0.75]), [0.0, 0.0, 1.0], 1e-4);
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("KHR_texture_transform"), "{w}");
}

#[test]
fn a_jpeg_texture_is_refused_by_name() {
    let dir = temp_dir("jpeg");
    let p = textured_glb(&dir, r#"{"index": 0}"#, "{}");
    std::fs::write(dir.join("albedo.png"), [0xFF, 0xD8, 0xFF, 0xE0, 0, 16]).unwrap();
    let e = lustre_scene::load_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("baseColorTexture") && e.contains("JPEG") && e.contains("PNG"),
        "{e}"
    );
}

#[test]
fn sparse_accessors_substitute_onto_their_base_and_onto_zeros() {
    let mut bin = quad_buffer();
    let extra = bin.len();
    // Sparse POSITION: vertex 2 becomes (1, 1, 0.5). u16 index 2, padded, then the value.
    bin.extend(2u16.to_le_bytes());
    bin.extend([0, 0]);
    for x in [1.0f32, 1.0, 0.5] {
        bin.extend(x.to_le_bytes());
    }
    // TEXCOORD_0 without a view: zeros, with vertices 1 and 2 (u8 indices) set.
    let uv_at = bin.len();
    bin.extend([1u8, 2, 0, 0]);
    for x in [1.0f32, 0.0, 1.0, 1.0] {
        bin.extend(x.to_le_bytes());
    }
    let json = |index: u8| {
        let mut b = bin.clone();
        b[uv_at + 1] = index;
        let j = quad_json(None, b.len())
            .replace(
                r#"{"buffer": 0, "byteOffset": 128, "byteLength": 12}"#,
                &format!(
                    r#"{{"buffer": 0, "byteOffset": 128, "byteLength": 12}}, {{"buffer": 0, "byteOffset": {extra}, "byteLength": {}}}"#,
                    b.len() - extra
                ),
            )
            .replace(
                r#""count": 4, "type": "VEC3", "min": [-0.5,-0.5,0], "max": [0.5,0.5,0]}"#,
                r#""count": 4, "type": "VEC3", "min": [-0.5,-0.5,0], "max": [1,1,0.5], "sparse": {"count": 1, "indices": {"bufferView": 3, "componentType": 5123}, "values": {"bufferView": 3, "byteOffset": 4}}}"#,
            )
            .replace(
                r#"{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}"#,
                &format!(
                    r#"{{"componentType": 5126, "count": 4, "type": "VEC2", "sparse": {{"count": 2, "indices": {{"bufferView": 3, "byteOffset": {}, "componentType": 5121}}, "values": {{"bufferView": 3, "byteOffset": {}}}}}}}"#,
                    uv_at - extra,
                    uv_at - extra + 4
                ),
            );
        assert!(j.matches("sparse").count() == 2, "{j}");
        glb(&j, &b)
    };
    let imported = lustre_scene::formats::gltf::import_bytes(&json(2), "s.glb", "s", |_| {
        Err("no files".into())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let mesh = &imported.meshes[0].1.mesh;
    assert_eq!(
        mesh.positions,
        [
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(1.0, 1.0, 0.5),
            Vec3::new(-0.5, 0.5, 0.0)
        ]
    );
    // glTF UVs (0,0) (1,0) (1,1) (0,0), stored as (u, 1 - v).
    let uv = |u, v| lustre_core::math::Vec2::new(u, v);
    assert_eq!(
        mesh.uvs.as_deref().unwrap(),
        [uv(0.0, 1.0), uv(1.0, 1.0), uv(1.0, 0.0), uv(0.0, 1.0)]
    );
    // An index past the accessor's count is a located error.
    let e = lustre_scene::formats::gltf::import_bytes(&json(9), "s.glb", "s", |_| {
        Err("no files".into())
    })
    .unwrap_err();
    assert!(
        e.contains("s.glb") && e.contains("sparse indices") && e.contains("index 1 is 9"),
        "{e}"
    );
}

#[test]
fn an_orthographic_gltf_camera_maps_onto_an_orthographic_camera() {
    let bin = quad_buffer();
    let json = quad_json(None, bin.len()).replace(
        r#"{"type": "perspective", "perspective": {"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.5, "zfar": 50}}"#,
        r#"{"type": "orthographic", "orthographic": {"xmag": 3, "ymag": 2, "znear": 0.5, "zfar": 50}}"#,
    );
    assert!(json.contains("xmag"));
    let dir = temp_dir("ortho");
    let p = dir.join("ortho.glb");
    std::fs::write(&p, glb(&json, &bin)).unwrap();
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let c = loaded.scene.camera;
    // ymag is half the height; xmag / ymag the aspect.
    assert_eq!(
        c.projection,
        lustre_core::camera::Projection::Orthographic { height: 4.0 }
    );
    assert_eq!((c.width, c.height), (540, 360));
    assert_eq!((c.near, c.far), (0.5, 50.0));
    assert_eq!(c.eye, Vec3::new(0.0, 0.0, 10.0));
}

#[test]
fn a_gltf_normal_texture_becomes_the_material_s_normal_map_with_its_scale() {
    let dir = temp_dir("gltf-normal-map");
    let bin = quad_buffer();
    let json = quad_json(None, bin.len()).replace(
        r#""occlusionTexture": {"index": 0}"#,
        r#""normalTexture": {"index": 0, "scale": 0.5}"#,
    );
    assert!(json.contains("normalTexture"), "{json}");
    let p = dir.join("normal.glb");
    std::fs::write(&p, glb(&json, &bin)).unwrap();
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let m = loaded
        .scene
        .materials
        .iter()
        .find(|m| m.name == "red")
        .expect("material red");
    match m.relief.as_deref() {
        Some(lustre_core::texture::relief::Relief::NormalMap {
            strength,
            convention,
            ..
        }) => {
            assert_eq!(*strength, 0.5);
            assert_eq!(
                *convention,
                lustre_core::texture::relief::NormalConvention::OpenGl
            );
        }
        other => panic!("{other:?}"),
    }
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("normalTexture"), "{w}");
}
