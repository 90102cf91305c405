//! What a valid scene turns into: transforms, shared meshes, lobes, lights, OBJ + MTL.

use glam::{Mat4, Vec3, Vec4};
use lustre_core::light::{AreaShape, Falloff, LightKind, SpotProfile};
use lustre_scene::load_str;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

fn load(text: &str) -> lustre_scene::LoadedScene {
    load_str(text, "scene.toml", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: Mat4, b: Mat4) -> bool {
    a.abs_diff_eq(b, 1e-5)
}

#[test]
fn object_transform_is_composed_in_the_order_written() {
    let text = format!(
        "{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [\n  {{ scale = [2, 3, 4] }},\n  {{ rotate = {{ axis = [0, 0, 1], angle = 90 }} }},\n  {{ translate = [1, 2, 3] }},\n]\n"
    );
    let s = load(&text).scene;
    // By hand: T(1,2,3) * Rz(90) * S(2,3,4). Rz(90) maps x -> y, y -> -x.
    // Columns: x axis -> (0, 2, 0), y axis -> (-3, 0, 0), z axis -> (0, 0, 4), translation (1, 2, 3).
    let expect = Mat4::from_cols(
        Vec4::new(0.0, 2.0, 0.0, 0.0),
        Vec4::new(-3.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 4.0, 0.0),
        Vec4::new(1.0, 2.0, 3.0, 1.0),
    );
    assert!(
        close(s.objects[0].transform, expect),
        "{}",
        s.objects[0].transform
    );
    // A raw matrix is row-major and may follow other steps.
    let text = format!(
        "{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ translate = [1, 0, 0] }}, {{ matrix = [[2, 0, 0, 0], [0, 1, 0, 5], [0, 0, 1, 0], [0, 0, 0, 1]] }}]\n"
    );
    let m = load(&text).scene.objects[0].transform;
    assert_eq!(m.transform_point3(Vec3::ZERO), Vec3::new(2.0, 5.0, 0.0));
}

#[test]
fn identical_shapes_share_one_mesh() {
    let text = format!(
        "{CAMERA}\n[[object]]\nshape = \"sphere\"\nsegments = 16\n\n[[object]]\nshape = \"sphere\"\nsegments = 16\ntransform = [{{ translate = [1, 0, 0] }}]\n\n[[object]]\nshape = \"sphere\"\nsegments = 20\n"
    );
    let s = load(&text).scene;
    assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[1].mesh));
    assert!(!Arc::ptr_eq(&s.objects[0].mesh, &s.objects[2].mesh));
    // Objects without a material share the default one.
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].name, "default");
}

#[test]
fn lobes_make_a_weighted_material() {
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"coat\"\nlobes = [\n  {{ model = \"lambert\", weight = 0.7, color = [0.8, 0.2, 0.1] }},\n  {{ model = \"phong\", weight = 0.3, kd = 0.0, ks = 1.0, ka = 0.0, n = 200 }},\n]\n"
    );
    let s = load(&text).scene;
    let m = &s.materials[0];
    assert_eq!(m.lobes.len(), 2);
    assert_eq!(m.lobes[0].model, "lambert");
    assert!((m.lobes[0].weight - 0.7).abs() < 1e-6);
    assert!((m.lobes[1].weight - 0.3).abs() < 1e-6);
}

#[test]
fn lights_of_every_kind() {
    let text = format!(
        r#"{CAMERA}
[render]
renderer = "direct"

[[light]]
type = "directional"
direction = [0, 0, -2]

[[light]]
name = "bulb"
type = "point"
position = [1, 2, 3]
intensity = 4
falloff = {{ constant = 1, linear = 0.5, quadratic = 0.25 }}

[[light]]
type = "spot"
position = [0, 0, 4]
look_at = [0, 0, 0]
cutoff = 30
exponent = 8

[[light]]
type = "spot"
position = [0, 0, 4]
direction = [0, 0, -1]
cutoff = 40
inner_angle = 20

[[light]]
type = "quad"
corner = [0, 0, 2]
edge_u = [1, 0, 0]
edge_v = [0, 1, 0]
radiance = 5

[[light]]
type = "disc"
center = [0, 0, 2]
normal = [0, 0, -1]
radius = 0.5

[[light]]
type = "sphere"
center = [0, 0, 2]
radius = 0.25

[[object]]
name = "panel"
shape = "quad"
emission = [2, 2, 2]
"#
    );
    let loaded = load(&text);
    let s = loaded.scene;
    assert_eq!(s.lights.len(), 4);
    assert_eq!(
        s.lights[0].kind,
        LightKind::Directional {
            direction: -Vec3::Z
        }
    );
    assert_eq!(s.lights[1].name, "bulb");
    assert_eq!(s.lights[1].intensity, 4.0);
    assert_eq!(
        s.lights[1].falloff,
        Falloff::Classic {
            constant: 1.0,
            linear: 0.5,
            quadratic: 0.25
        }
    );
    match s.lights[2].kind {
        LightKind::Spot {
            direction,
            cutoff,
            profile,
            ..
        } => {
            assert!((direction + Vec3::Z).length() < 1e-6);
            assert!((cutoff - 30f32.to_radians()).abs() < 1e-6);
            assert_eq!(profile, SpotProfile::OpenGl { exponent: 8.0 });
        }
        other => panic!("{other:?}"),
    }
    match s.lights[3].kind {
        LightKind::Spot {
            profile: SpotProfile::Smooth { inner_angle },
            ..
        } => {
            assert!((inner_angle - 20f32.to_radians()).abs() < 1e-6)
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.area_lights.len(), 4);
    assert!(matches!(s.area_lights[0].shape, AreaShape::Quad { .. }));
    assert_eq!(s.area_lights[0].radiance, 5.0);
    assert!(matches!(s.area_lights[1].shape, AreaShape::Disc { radius, .. } if radius == 0.5));
    assert!(matches!(s.area_lights[2].shape, AreaShape::Sphere { .. }));
    assert_eq!(s.area_lights[3].shape, AreaShape::Mesh { object: 0 });
    assert_eq!(s.area_lights[3].color.light_rgb().0, [2.0, 2.0, 2.0]);
}

#[test]
fn render_settings_are_read() {
    let text = format!(
        "{CAMERA}width = 320\nheight = 200\nfov = 60\n\n[render]\nrenderer = \"path\"\nshading = \"gouraud\"\ninterpolation = \"screen\"\ncull_backfaces = true\nconvention = \"radiometric\"\ncolor_mode = \"spectral\"\nexposure = -1.5\ntonemap = \"reinhard\"\nspp = 64\nseed = 7\nmax_depth = 5\nshadows = true\nsample_clamp = 12.5\n"
    );
    let s = load(&text).scene;
    use lustre_core::scene::*;
    assert_eq!(s.settings.renderer, Renderer::Path);
    assert_eq!(s.settings.shading, ShadingMode::Gouraud);
    assert_eq!(s.settings.interpolation, Interpolation::Screen);
    assert!(s.settings.cull_backfaces && s.settings.raster_shadows);
    assert_eq!(s.convention, lustre_core::shading::Convention::Radiometric);
    assert_eq!(
        s.settings.color_mode,
        lustre_core::spectrum::ColorMode::Spectral
    );
    assert_eq!(s.settings.exposure, -1.5);
    assert_eq!(s.settings.tonemap, ToneMap::Reinhard);
    assert_eq!(
        (s.settings.spp, s.settings.seed, s.settings.max_depth),
        (64, 7, 5)
    );
    assert_eq!(s.settings.sample_clamp, Some(12.5));
    assert_eq!((s.camera.width, s.camera.height), (320, 200));
}

/// A fresh folder under the target directory for files a test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const CUBE_OBJ: &str = "mtllib cube.mtl
o cube
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
usemtl red
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
usemtl blue
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
f 1 1 2
";

const CUBE_MTL: &str = "newmtl red
Ka 0.1 0.0 0.0
Kd 0.6 0.3 0.0
Ks 0.3 0.3 0.3
Ns 40
newmtl blue
Kd 0.0 0.0 0.5
Ks 0.2 0.2 0.2
";

#[test]
fn obj_with_mtl_imports_as_phong() {
    let dir = scratch("obj_with_mtl");
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(dir.join("cube.mtl"), CUBE_MTL).unwrap();
    let scene_path = dir.join("scene.toml");
    std::fs::write(
        &scene_path,
        format!("{CAMERA}\n[[object]]\nname = \"cube\"\nshape = \"obj\"\nfile = \"cube.obj\"\nnormals = \"angle\"\ncrease_angle = 30\n"),
    )
    .unwrap();
    let loaded = lustre_scene::load_file(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    assert_eq!(s.objects.len(), 2, "one object per material group");
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert!(
        names.contains(&"cube/red") && names.contains(&"cube/blue"),
        "{names:?}"
    );
    assert!(s.materials.iter().all(|m| m.lobes[0].model == "phong"));
    // The degenerate face (1 1 2) was dropped and reported.
    assert_eq!(s.triangle_count(), 12);
    assert!(
        loaded.warnings.iter().any(|w| w.contains("degenerate")),
        "{:?}",
        loaded.warnings
    );
    // Flat faces under a 30 degree crease: 4 vertices per face, 3 faces per group.
    for o in &s.objects {
        assert_eq!(o.mesh.positions.len(), 12);
    }
    // ka = max(Ka) = 0.1 and colour = Kd / max(Kd) = (1, 0.5, 0): the ambient reflectance
    // ka * colour is (0.1, 0.05, 0).
    let red = s.materials.iter().find(|m| m.name == "cube/red").unwrap();
    let ambient = lustre_core::Brdf::ambient(red, &lustre_core::brdf::EvalContext::default());
    for (got, want) in ambient.0.iter().zip([0.1, 0.05, 0.0]) {
        assert!((got - want).abs() < 1e-6, "{ambient:?}");
    }
}

#[test]
fn obj_materials_can_be_mapped_to_scene_materials() {
    let dir = scratch("obj_mapped");
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(dir.join("cube.mtl"), CUBE_MTL).unwrap();
    let text = format!("{CAMERA}\n[[material]]\nname = \"chalk\"\nmodel = \"lambert\"\n\n[[object]]\nshape = \"obj\"\nfile = \"cube.obj\"\nmaterials = {{ blue = \"chalk\" }}\n");
    let s = load_str(&text, "scene.toml", &dir).unwrap().scene;
    let chalk = s.materials.iter().position(|m| m.name == "chalk").unwrap();
    assert_eq!(s.objects.iter().filter(|o| o.material == chalk).count(), 1);
    // A key that names nothing in the file is an error.
    let text = format!("{CAMERA}\n[[material]]\nname = \"chalk\"\nmodel = \"lambert\"\n\n[[object]]\nshape = \"obj\"\nfile = \"cube.obj\"\nmaterials = {{ green = \"chalk\" }}\n");
    let err = load_str(&text, "scene.toml", &dir).unwrap_err().to_string();
    assert!(err.contains("green") && err.contains("\"red\""), "{err}");
}

#[test]
fn missing_mtl_names_the_path() {
    let dir = scratch("obj_missing_mtl");
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    let text = format!("{CAMERA}\n[[object]]\nshape = \"obj\"\nfile = \"cube.obj\"\n");
    let err = load_str(&text, "scene.toml", &dir).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains(&dir.join("cube.mtl").display().to_string()),
        "{msg}"
    );
    assert_eq!(err.line(), Some(7), "{msg}");
}

#[test]
fn computed_normals_keep_a_box_flat_and_a_sphere_smooth() {
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\nnormals = \"angle\"\n\n[[object]]\nshape = \"sphere\"\nsegments = 32\nnormals = \"area\"\ncrease_angle = 40\n");
    let s = load(&text).scene;
    assert_eq!(s.objects[0].mesh.positions.len(), 24);
    let sphere = &s.objects[1].mesh;
    for (p, n) in sphere.positions.iter().zip(&sphere.normals) {
        assert!(n.dot(p.normalize()) > 0.99);
    }
}

#[test]
fn orthographic_camera_syntax_and_its_errors() {
    let scene = |camera: &str| {
        format!(
            "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n{camera}\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\n\
             [[light]]\nname = \"l\"\ntype = \"directional\"\ndirection = [0, 0, -1]\n\
             [[object]]\nname = \"q\"\nshape = \"quad\"\nmaterial = \"m\"\n"
        )
    };
    let dir = std::path::Path::new(".");
    let s = lustre_scene::load_str(
        &scene("projection = \"orthographic\"\nview_height = 2.5"),
        "o.toml",
        dir,
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .scene;
    assert_eq!(
        s.camera.projection,
        lustre_core::camera::Projection::Orthographic { height: 2.5 }
    );
    let p = lustre_scene::load_str(&scene(""), "p.toml", dir)
        .unwrap()
        .scene;
    assert_eq!(
        p.camera.projection,
        lustre_core::camera::Projection::Perspective
    );
    for (camera, wanted) in [
        (
            "view_height = 2",
            "view_height\": applies to an orthographic camera",
        ),
        (
            "projection = \"orthographic\"",
            "an orthographic camera needs",
        ),
        (
            "projection = \"orthographic\"\nview_height = 2\nfov = 30",
            "fov\": applies to a perspective camera",
        ),
        (
            "projection = \"fisheye\"",
            "\"fisheye\" is not a projection",
        ),
        (
            "projection = \"orthographic\"\nview_height = -1",
            "must be greater than 0",
        ),
    ] {
        let e = lustre_scene::load_str(&scene(camera), "bad.toml", dir)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.toml:") && e.contains(wanted),
            "{camera}: {e}"
        );
    }
}
