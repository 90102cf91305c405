//! glTF 2.0 import: the node hierarchy, camera and lights map as documented; `.glb` and
//! `.gltf` + `.bin` give the same scene; bad files give located errors.

use crate::support::gltf_writer::{glb, quad_buffer, quad_json};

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
    match s.lights[1].kind {
        LightKind::Spot {
            position,
            direction,
            cutoff,
            profile,
        } => {
            assert_eq!(position, Vec3::new(0.0, 0.0, 6.0));
            assert_eq!(direction, -Vec3::Z);
            assert!((cutoff - 0.5).abs() < 1e-6);
            let SpotProfile::Gltf { inner_angle } = profile else {
                panic!("{profile:?}")
            };
            assert!((inner_angle - 0.2).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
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
        w.contains("baseColorTexture ('albedo.png')") && w.contains("not applied"),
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
