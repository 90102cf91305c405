//! Mitsuba 3 XML import: mapping of sensors, BSDFs and emitters; located errors.

use lustre_core::light::{LightKind, SpotProfile};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-mitsuba-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const SENSOR: &str = r#"<sensor type="perspective">
    <float name="fov" value="$fov"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="200"/><integer name="height" value="100"/></film>
  </sensor>"#;

#[test]
fn sensor_bsdfs_shapes_and_emitters_map_as_documented() {
    let dir = temp_dir("map");
    let xml = format!(
        r#"<scene version="3.0.0">
  <default name="fov" value="60"/>
  {SENSOR}
  <integrator type="path"><integer name="max_depth" value="5"/></integrator>
  <bsdf type="roughconductor" id="copper"><string name="material" value="Cu"/><float name="alpha" value="0.2"/></bsdf>
  <bsdf type="roughplastic" id="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.6"/></bsdf>
  <shape type="sphere"><point name="center" x="1" y="0" z="0"/><float name="radius" value="0.5"/><ref id="copper"/></shape>
  <shape type="rectangle"><ref id="plastic"/><emitter type="area"><rgb name="radiance" value="2, 2, 2"/></emitter></shape>
  <shape type="cube"><bsdf type="diffuse"/></shape>
  <shape type="disk"/>
  <shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="0" y="2" z="0"/></shape>
  <emitter type="spot">
    <transform name="to_world"><lookat origin="0, 3, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
    <float name="cutoff_angle" value="30"/><float name="beam_width" value="10"/>
    <rgb name="intensity" value="4, 2, 1"/>
  </emitter>
  <emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
</scene>"#
    );
    let p = write(&dir, "map.xml", &xml);
    let loaded = lustre_scene::load_file(&p).unwrap();
    let s = &loaded.scene;
    // fov_axis defaults to x: tan(fov_y / 2) = tan(30 deg) / aspect 2.
    let expected = 2.0 * (30f64.to_radians().tan() / 2.0).atan();
    assert!(
        (s.camera.fov_y as f64 - expected).abs() < 1e-6,
        "{}",
        s.camera.fov_y
    );
    assert_eq!((s.camera.width, s.camera.height), (200, 100));
    assert_eq!(s.camera.eye, lustre_core::math::Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(s.settings.max_depth, 4);
    assert_eq!(s.objects.len(), 5);
    assert_eq!(s.area_lights.len(), 1);
    match s.lights[0].kind {
        LightKind::Spot {
            position,
            direction,
            cutoff,
            profile,
        } => {
            assert_eq!(position.y, 3.0);
            assert!((direction.y + 1.0).abs() < 1e-6);
            assert!((cutoff - 30f32.to_radians()).abs() < 1e-6);
            assert_eq!(
                profile,
                SpotProfile::LinearAngle {
                    inner_angle: 10f32.to_radians()
                }
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.lights[0].intensity, 4.0);
    assert!(s.environment.is_some());
    let w = loaded.warnings.join("\n");
    assert!(w.contains("body"), "the roughplastic body warning: {w}");
}

#[test]
fn bad_mitsuba_files_give_file_line_and_column() {
    let dir = temp_dir("bad");
    let err = |name: &str, body: &str| -> String {
        let p = write(&dir, name, body);
        lustre_scene::load_file(&p).unwrap_err().to_string()
    };
    let e = err(
        "plugin.xml",
        "<scene version=\"3.0.0\">\n  <shape type=\"bezier\"/>\n</scene>",
    );
    assert!(
        e.contains("plugin.xml:2:3") && e.contains("unknown or unsupported shape \"bezier\""),
        "{e}"
    );
    let e = err("glass.xml", &format!("<scene version=\"3.0.0\">\n  <default name=\"fov\" value=\"40\"/>\n  {SENSOR}\n  <bsdf type=\"dielectric\"><string name=\"int_ior\" value=\"unobtainium\"/></bsdf>\n</scene>"));
    assert!(
        e.contains("glass.xml:8:") && e.contains("unknown material \"unobtainium\""),
        "{e}"
    );
    let e = err(
        "noparam.xml",
        &format!("<scene version=\"3.0.0\">\n  {SENSOR}\n</scene>"),
    );
    assert!(e.contains("noparam.xml:3:5") && e.contains("$fov"), "{e}");
    let e = err("ref.xml", "<scene version=\"3.0.0\">\n<shape type=\"cube\">\n <ref id=\"nothing\"/>\n</shape>\n</scene>");
    assert!(
        e.contains("ref.xml:3:2") && e.contains("no BSDF with id \"nothing\""),
        "{e}"
    );
    let e = err("syntax.xml", "<scene>\n  <shape type=\"cube\">\n</scene>");
    assert!(
        e.contains("syntax.xml:3:") && e.contains("not well-formed"),
        "{e}"
    );
    // Recursive include: a.xml -> b.xml -> a.xml.
    write(
        &dir,
        "b.xml",
        "<scene version=\"3.0.0\">\n  <include filename=\"a.xml\"/>\n</scene>",
    );
    let e = err(
        "a.xml",
        "<scene version=\"3.0.0\">\n  <include filename=\"b.xml\"/>\n</scene>",
    );
    assert!(
        e.contains("b.xml:2:3") && e.contains("recursive include"),
        "{e}"
    );
    // A missing mesh file names the path looked for.
    let e = err("mesh.xml", "<scene version=\"3.0.0\">\n  <shape type=\"ply\">\n    <string name=\"filename\" value=\"gone.ply\"/>\n  </shape>\n</scene>");
    assert!(e.contains("mesh.xml:2:3") && e.contains("gone.ply"), "{e}");
}

#[test]
fn dielectric_bsdfs_map_onto_the_glass_models() {
    let dir = temp_dir("glass");
    let xml = format!(
        r#"<scene version="3.0.0">
  <default name="fov" value="40"/>
  {SENSOR}
  <shape type="sphere"><bsdf type="dielectric"><string name="int_ior" value="water"/></bsdf></shape>
  <shape type="cube"><bsdf type="roughdielectric"><float name="int_ior" value="1.7"/><float name="alpha" value="0.2"/><string name="distribution" value="ggx"/></bsdf></shape>
  <shape type="rectangle"><bsdf type="thindielectric"/></shape>
  <emitter type="constant"><rgb name="radiance" value="1"/></emitter>
</scene>"#
    );
    let p = write(&dir, "glass.xml", &xml);
    let loaded = lustre_scene::load_file(&p).unwrap();
    let s = &loaded.scene;
    assert_eq!(s.objects.len(), 3);
    for o in &s.objects {
        assert!(s.materials[o.material].transmits(), "{:?}", o.material);
    }
}
