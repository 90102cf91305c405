//! Mitsuba 3 XML import: mapping of sensors, BSDFs and emitters; located errors.

use crate::support::spot;
use lustre_core::light::SpotProfile;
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
    let (position, direction, cutoff, profile) = spot(&s.lights[0].kind);
    assert_eq!(position.y, 3.0);
    assert!((direction.y + 1.0).abs() < 1e-6);
    assert!((cutoff - 30f32.to_radians()).abs() < 1e-6);
    assert_eq!(
        profile,
        SpotProfile::LinearAngle {
            inner_angle: 10f32.to_radians()
        }
    );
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

fn textured(m: &lustre_core::material::Material, name: &str) -> lustre_core::texture::Texture {
    m.textures.as_ref().expect("textured").lobes[0]
        .params
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no texture on {name}"))
        .texture
        .clone()
}

#[test]
fn bitmap_and_checkerboard_textures_drive_the_bsdf_parameters() {
    use lustre_core::texture::{Filter, TexPoint, Texture, Wrap};
    let dir = temp_dir("textures");
    // 2 x 1 texels: left 0.25, right 0.75 (linear), written as EXR so the values are exact.
    let mut film = lustre_core::film::Film::new(2, 1, [0.25, 0.25, 0.25]);
    film.pixels[1] = [0.75, 0.75, 0.75];
    film.write_exr(&dir.join("rough.exr")).unwrap();
    let xml = format!(
        r#"<scene version="3.0.0">
  <default name="fov" value="60"/>
  {SENSOR}
  <texture type="checkerboard" id="checks">
    <rgb name="color0" value="1, 0, 0"/><rgb name="color1" value="0, 0, 1"/>
    <transform name="to_uv"><scale x="2" y="2"/></transform>
  </texture>
  <bsdf type="diffuse" id="floor"><ref name="reflectance" id="checks"/></bsdf>
  <bsdf type="roughplastic" id="shiny">
    <texture type="checkerboard" name="diffuse_reflectance"/>
    <texture type="bitmap" name="alpha">
      <string name="filename" value="rough.exr"/><boolean name="raw" value="true"/>
      <string name="wrap_mode" value="clamp"/>
    </texture>
  </bsdf>
  <shape type="rectangle"><ref id="floor"/></shape>
  <shape type="cube"><ref id="shiny"/></shape>
</scene>"#
    );
    let p = write(&dir, "textures.xml", &xml);
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("not applied") && !w.contains("not read"), "{w}");
    let floor = loaded
        .scene
        .materials
        .iter()
        .find(|m| m.name == "floor")
        .unwrap();
    let shiny = loaded
        .scene
        .materials
        .iter()
        .find(|m| m.name == "shiny")
        .unwrap();
    // Mitsuba's checkerboard at its uv_M = (u, 1 - v), to_uv 2x: color0 where the
    // fractional parts of 2 uv_M are on the same side of one half.
    let checks = textured(floor, "color");
    for (i, j) in (0..8).flat_map(|i| (0..8).map(move |j| (i, j))) {
        let (u, v) = ((i as f64 + 0.5) / 8.0, (j as f64 + 0.5) / 8.0);
        let (mu, mv) = (2.0 * u, 2.0 * (1.0 - v));
        let same = ((mu - mu.floor()) > 0.5) == ((mv - mv.floor()) > 0.5);
        let want = if same {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 0.0, 1.0]
        };
        let got = checks.eval(&TexPoint::at([u as f32, v as f32].into()));
        assert_eq!(got, want, "at ({u}, {v})");
    }
    // Mitsuba's defaults: color0 0.4, color1 0.2.
    let plain = textured(shiny, "color");
    let got = plain.eval(&TexPoint::at([0.1, 0.9].into()));
    assert_eq!(got, [0.4; 3]);
    // The bitmap: raw (linear), clamped, bilinear (Mitsuba's bitmap has no mip-maps).
    let alpha = textured(shiny, "alpha");
    let Texture::Image(image) = &alpha else {
        panic!("{alpha:?}")
    };
    assert_eq!(image.wrap, Wrap::Clamp);
    assert_eq!(image.filter, Filter::Bilinear);
    assert!((alpha.eval(&TexPoint::at([0.25, 0.5].into()))[0] - 0.25).abs() < 1e-6);
    assert!((alpha.eval(&TexPoint::at([0.75, 0.5].into()))[0] - 0.75).abs() < 1e-6);
    assert!((alpha.eval(&TexPoint::at([3.0, 0.5].into()))[0] - 0.75).abs() < 1e-6);
}

#[test]
fn bad_textures_give_located_errors() {
    let dir = temp_dir("bad-textures");
    for (body, wanted) in [
        (
            r#"<bsdf type="diffuse"><texture type="bitmap" name="reflectance"><string name="filename" value="missing.png"/></texture></bsdf>"#,
            "missing.png",
        ),
        (
            r#"<bsdf type="diffuse"><texture type="noise" name="reflectance"/></bsdf>"#,
            "unknown or unsupported texture \"noise\"",
        ),
        (
            r#"<bsdf type="diffuse"><ref name="reflectance" id="nope"/></bsdf>"#,
            "no texture with id \"nope\"",
        ),
        (
            r#"<bsdf type="diffuse"><texture type="checkerboard" name="reflectance"><transform name="to_uv"><matrix value="1 1 0 0  0 1 0 0  0 0 1 0  0 0 0 1"/></transform></texture></bsdf>"#,
            "to_uv shears",
        ),
    ] {
        let xml = format!("<scene version=\"3.0.0\">\n  {body}\n</scene>");
        let p = write(&dir, "bad.xml", &xml);
        let e = lustre_scene::formats::import_file(&p).unwrap_err();
        assert!(e.contains("bad.xml:2:") && e.contains(wanted), "{e}");
    }
}

#[test]
fn an_orthographic_sensor_maps_onto_an_orthographic_camera() {
    let dir = temp_dir("ortho");
    // Mitsuba's film spans y in [-1/aspect, 1/aspect], scaled by to_world: aspect 2 and a
    // scale of 3 give a view 3 units high.
    let xml = r#"<scene version="3.0.0">
  <sensor type="orthographic">
    <transform name="to_world"><scale x="3" y="3" z="1"/><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="200"/><integer name="height" value="100"/></film>
  </sensor>
  <shape type="rectangle"/>
  <emitter type="constant"/>
</scene>"#;
    let p = write(&dir, "ortho.xml", xml);
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let c = loaded.scene.camera;
    match c.projection {
        lustre_core::camera::Projection::Orthographic { height } => {
            assert!((height - 3.0).abs() < 1e-6, "{height}")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!((c.width, c.height), (200, 100));
    assert_eq!(c.eye, lustre_core::math::Vec3::new(0.0, 0.0, 5.0));
}
