//! Foreign formats through the CLI: a glTF hierarchy and a Mitsuba Cornell box render the
//! same bytes as their Lustre TOML equivalents, and `lustre convert` round-trips each
//! format to the same bytes.

use crate::common::{fails, lustre, scratch};
use crate::gltf_writer;

use lustre_scene::formats::{ply, scene_text::num};
use std::path::{Path, PathBuf};

/// Render `scene` (or an example) to PNG bytes with extra flags.
fn render(dir: &Path, scene: &[&str], extra: &[&str], out: &str) -> Vec<u8> {
    let png = dir.join(out);
    let o = lustre()
        .arg("render")
        .args(scene)
        .args(extra)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(png).unwrap()
}

fn convert(input: &Path, output: &Path) {
    let o = lustre()
        .arg("convert")
        .arg(input)
        .arg("-o")
        .arg(output)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn write_gltf(dir: &Path) -> PathBuf {
    let bin = gltf_writer::quad_buffer();
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    let p = dir.join("scene.gltf");
    std::fs::write(&p, gltf_writer::quad_json(Some("scene.bin"), bin.len())).unwrap();
    p
}

#[test]
fn gltf_hierarchy_renders_the_bytes_of_the_equivalent_toml_scene() {
    let dir = scratch("formats-gltf");
    let gltf = write_gltf(&dir);
    // The same quad, the same hierarchy written as transform steps, the same camera/lights.
    std::fs::write(
        dir.join("quad.ply"),
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n\
         element face 2\nproperty list uchar int vertex_indices\nend_header\n\
         -0.5 -0.5 0 0 0 1 0 1\n0.5 -0.5 0 0 0 1 1 1\n0.5 0.5 0 0 0 1 1 0\n-0.5 0.5 0 0 0 1 0 0\n\
         3 0 1 2\n3 0 2 3\n",
    )
    .unwrap();
    let toml = format!(
        "[camera]\neye = [0, 0, 10]\nlook_at = [0, 0, 9]\nup = [0, 1, 0]\nfov = {}\nwidth = 540\nheight = 360\nnear = 0.5\nfar = 50\n\
         [render]\nrenderer = \"raster\"\nshading = \"phong\"\nconvention = \"radiometric\"\n\
         [[material]]\nname = \"red\"\nmodel = \"principled\"\nbase_color = [0.8, 0.1, 0.1]\nmetallic = 0.25\nroughness = 0.5\nspecular = 0.5\n\
         [[light]]\nname = \"lamp\"\ntype = \"point\"\nposition = [0, 4, 4]\ncolor = [1, 0.5, 0.25]\nintensity = 10\n\
         [[light]]\nname = \"spot\"\ntype = \"spot\"\nposition = [0, 0, 6]\ndirection = [0, 0, -1]\ncutoff = {}\nprofile = \"gltf\"\ninner_angle = {}\nintensity = 2\n\
         [[object]]\nshape = \"mesh\"\nfile = \"quad.ply\"\nmaterial = \"red\"\n\
         transform = [{{ translate = [0, 1, 0] }}, {{ scale = 2 }}, {{ translate = [1, 0, 0] }}]\n\
         [[object]]\nshape = \"mesh\"\nfile = \"quad.ply\"\nmaterial = \"red\"\n\
         transform = [{{ translate = [0.5, -1, 0.25] }}, {{ scale = 2 }}, {{ translate = [1, 0, 0] }}]\n",
        num(0.75f32.to_degrees()),
        num(0.5f32.to_degrees()),
        num(0.2f32.to_degrees()),
    );
    std::fs::write(dir.join("same.toml"), toml).unwrap();
    let a = render(&dir, &[gltf.to_str().unwrap()], &[], "gltf.png");
    let b = render(
        &dir,
        &[dir.join("same.toml").to_str().unwrap()],
        &[],
        "toml.png",
    );
    assert!(a == b, "the glTF and its TOML equivalent differ");
    // The image is not empty: the quads are lit.
    let img = image::load_from_memory(&a).unwrap().to_rgb8();
    assert!(img.pixels().filter(|p| p[0] > 20).count() > 1000);
    // Round trip through lustre convert.
    let out = dir.join("converted.toml");
    convert(&gltf, &out);
    let c = render(&dir, &[out.to_str().unwrap()], &[], "converted.png");
    assert!(a == c, "the converted glTF renders differently");
}

#[test]
fn a_textured_gltf_converts_with_its_image_and_renders_the_same_bytes() {
    let dir = scratch("formats-gltf-textured");
    let plain = write_gltf(&dir);
    let untextured = render(&dir, &[plain.to_str().unwrap()], &[], "plain.png");
    // The same file with its embedded 2 x 2 image as the base colour.
    let bin = gltf_writer::quad_buffer();
    let json = gltf_writer::quad_json(Some("scene.bin"), bin.len()).replace(
        r#""roughnessFactor": 0.5}, "occlusionTexture": {"index": 0}"#,
        r#""roughnessFactor": 0.5, "baseColorTexture": {"index": 0}}"#,
    );
    assert!(
        json.contains(r#""baseColorTexture": {"index": 0}}}]"#),
        "{json}"
    );
    let gltf = dir.join("textured.gltf");
    std::fs::write(&gltf, json).unwrap();
    let a = render(&dir, &[gltf.to_str().unwrap()], &[], "textured.png");
    assert!(a != untextured, "the base-colour texture changed nothing");
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let out = out_dir.join("converted.toml");
    convert(&gltf, &out);
    let toml = std::fs::read_to_string(&out).unwrap();
    assert!(toml.contains("image = \"converted.image0.png\""), "{toml}");
    assert!(out_dir.join("converted.image0.png").is_file());
    let c = render(&dir, &[out.to_str().unwrap()], &[], "converted.png");
    assert!(a == c, "the converted textured glTF renders differently");
}

/// The Cornell box of the built-in example, as a Mitsuba 3 scene: one PLY per part of the
/// embedded OBJ, the same paints, camera and point light.
fn write_cornell_xml(dir: &Path) -> PathBuf {
    let obj = lustre_scene::obj::load(&lustre_scene::obj::locate(
        "data:cornell_box.obj",
        Path::new("."),
    ))
    .unwrap();
    let paint = |part: &str| match part {
        "left_wall" => "red",
        "right_wall" => "green",
        _ => "white",
    };
    let mut shapes = String::new();
    for part in &obj.parts {
        let file = format!("{}.ply", part.name);
        std::fs::write(
            dir.join(&file),
            ply::write(&part.mesh, false, ply::Encoding::BinaryLittleEndian),
        )
        .unwrap();
        shapes += &format!(
            "  <shape type=\"ply\" id=\"{}\">\n    <string name=\"filename\" value=\"{file}\"/>\n    <ref id=\"{}\"/>\n  </shape>\n",
            part.name,
            paint(&part.name)
        );
    }
    let xml = format!(
        r#"<scene version="3.0.0">
  <default name="spp" value="16"/>
  <sensor type="perspective">
    <float name="fov" value="37.5"/>
    <string name="fov_axis" value="y"/>
    <float name="near_clip" value="10"/>
    <float name="far_clip" value="3000"/>
    <transform name="to_world">
      <lookat origin="278, 273, -800" target="278, 273, 0" up="0, 1, 0"/>
    </transform>
    <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
    <film type="hdrfilm"><integer name="width" value="512"/><integer name="height" value="512"/></film>
  </sensor>
  <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="0.73, 0.73, 0.73"/></bsdf></bsdf>
  <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf>
  <bsdf type="diffuse" id="green"><rgb name="reflectance" value="0.14, 0.45, 0.09"/></bsdf>
  <emitter type="point">
    <point name="position" x="278" y="540" z="279.5"/>
    <rgb name="intensity" value="500000, 425000, 325000"/>
  </emitter>
{shapes}</scene>
"#
    );
    let p = dir.join("cornell.xml");
    std::fs::write(&p, xml).unwrap();
    p
}

#[test]
fn mitsuba_cornell_box_renders_the_bytes_of_the_toml_cornell_box() {
    let dir = scratch("formats-mitsuba");
    let xml = write_cornell_xml(&dir);
    let raster = ["--renderer", "raster"];
    let a = render(&dir, &[xml.to_str().unwrap()], &raster, "xml.png");
    let b = render(&dir, &["--example", "cornell_box"], &raster, "toml.png");
    assert!(a == b, "the Mitsuba Cornell box differs from the TOML one");
    let out = dir.join("converted.toml");
    convert(&xml, &out);
    let c = render(&dir, &[out.to_str().unwrap()], &raster, "converted.png");
    assert!(a == c, "the converted Mitsuba scene renders differently");
}

#[test]
fn a_converted_ply_renders_the_bytes_of_the_ply() {
    let dir = scratch("formats-ply");
    let mesh = lustre_scene::shapes::uv_sphere(1.0, 16, 8);
    let p = dir.join("ball.ply");
    std::fs::write(&p, ply::write(&mesh, true, ply::Encoding::Ascii)).unwrap();
    let a = render(
        &dir,
        &[p.to_str().unwrap()],
        &["--width", "96", "--height", "64"],
        "ply.png",
    );
    let out = dir.join("ball_scene.toml");
    convert(&p, &out);
    let b = render(
        &dir,
        &[out.to_str().unwrap()],
        &["--width", "96", "--height", "64"],
        "converted.png",
    );
    assert!(a == b, "the converted PLY renders differently");
}

#[test]
fn foreign_format_errors_are_located_and_exit_non_zero() {
    let dir = scratch("formats-errors");
    let p = dir.join("bad.xml");
    std::fs::write(
        &p,
        "<scene version=\"3.0.0\">\n  <shape type=\"bezier\"/>\n</scene>\n",
    )
    .unwrap();
    let e = fails(
        lustre()
            .arg("render")
            .arg(&p)
            .arg("-o")
            .arg(dir.join("x.png")),
    );
    assert!(e.contains("bad.xml:2:3") && e.contains("\"bezier\""), "{e}");
}
