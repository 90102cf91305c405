//! Mitsuba 3's `normalmap` and `bumpmap` BSDF adapters: the nested BSDF's material with
//! Lustre's `normal_map` or `bump` added; located errors for what Lustre cannot hold.

use lustre_core::material::Material;
use lustre_core::texture::relief::{NormalConvention, Relief};
use lustre_core::texture::TexPoint;
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "lustre-mitsuba-relief-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A 2 x 1 EXR: left texel `a`, right texel `b` (linear, exact).
fn two_texels(path: &Path, a: [f32; 3], b: [f32; 3]) {
    let mut film = lustre_core::film::Film::new(2, 1, a);
    film.pixels[1] = b;
    film.write_exr(path).unwrap();
}

fn material<'a>(materials: &'a [Material], name: &str) -> &'a Material {
    materials
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no material {name}"))
}

#[test]
fn normalmap_and_bumpmap_wrap_their_nested_bsdf() {
    let dir = temp_dir("map");
    two_texels(&dir.join("normal.exr"), [0.5, 0.5, 1.0], [0.75, 0.25, 0.9]);
    two_texels(&dir.join("height.exr"), [0.2, 0.2, 0.2], [0.6, 0.6, 0.6]);
    let xml = r#"<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <bsdf type="roughconductor" id="steel"><string name="material" value="Cr"/></bsdf>
  <bsdf type="normalmap" id="tiles">
    <texture name="normalmap" type="bitmap">
      <boolean name="raw" value="true"/><string name="filename" value="normal.exr"/>
    </texture>
    <bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.6"/></bsdf>
  </bsdf>
  <bsdf type="bumpmap" id="dents">
    <texture name="arbitrary" type="bitmap">
      <boolean name="raw" value="true"/><string name="filename" value="height.exr"/>
    </texture>
    <float name="scale" value="0.25"/>
    <ref name="bsdf" id="steel"/>
  </bsdf>
  <shape type="rectangle"><ref id="tiles"/></shape>
  <shape type="sphere"><ref id="dents"/></shape>
  <shape type="cube"><ref id="steel"/></shape>
</scene>"#;
    let p = write(&dir, "relief.xml", xml);
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let w = loaded.warnings.join("\n");
    assert!(!w.contains("not read") && !w.contains("not raw"), "{w}");
    let s = &loaded.scene;
    // The plastic inside `tiles` has no id: it is written only as the adapter's material.
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names.len(), 3, "{names:?}");

    let tiles = material(&s.materials, "tiles");
    let Some(Relief::NormalMap {
        texture,
        strength,
        convention,
    }) = tiles.relief.as_deref()
    else {
        panic!("{:?}", tiles.relief)
    };
    assert_eq!(*convention, NormalConvention::OpenGl);
    assert_eq!(*strength, 1.0);
    // Raw: read linear, texel for texel (Lustre's u is Mitsuba's; one row, so v is moot).
    let right = texture.eval(&TexPoint::at([0.75, 0.5].into()));
    for (got, want) in right.iter().zip([0.75, 0.25, 0.9]) {
        assert!((got - want).abs() < 1e-6, "{right:?}");
    }
    // The nested BSDF's own parameters are kept.
    let text = lustre_scene::formats::import_file(&p).unwrap().toml;
    let tiles_text = text.split("name = \"tiles\"").nth(1).unwrap();
    let tiles_text = tiles_text.split("[[").next().unwrap();
    assert!(
        tiles_text.contains("model = \"plastic\"")
            && tiles_text.contains("color = [0.2, 0.4, 0.6]"),
        "{tiles_text}"
    );

    let dents = material(&s.materials, "dents");
    let Some(Relief::Bump { texture, height }) = dents.relief.as_deref() else {
        panic!("{:?}", dents.relief)
    };
    assert_eq!(*height, 0.25);
    let left = texture.eval(&TexPoint::at([0.25, 0.5].into()));
    assert!((left[0] - 0.2).abs() < 1e-6, "{left:?}");
    // The wrapped BSDF, named by reference, stays a material of its own without the map.
    assert!(material(&s.materials, "steel").relief.is_none());
}

#[test]
fn a_bumpmap_reads_strength_and_a_referenced_texture() {
    let dir = temp_dir("strength");
    two_texels(&dir.join("h.exr"), [0.0; 3], [1.0; 3]);
    let xml = r#"<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <texture type="bitmap" id="h"><boolean name="raw" value="true"/><string name="filename" value="h.exr"/></texture>
  <bsdf type="bumpmap" id="b">
    <ref name="bumpmap" id="h"/>
    <float name="strength" value="0.05"/>
    <bsdf type="diffuse"/>
  </bsdf>
  <shape type="rectangle"><ref id="b"/></shape>
</scene>"#;
    let p = write(&dir, "strength.xml", xml);
    let loaded = lustre_scene::load_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let b = material(&loaded.scene.materials, "b");
    let Some(Relief::Bump { height, .. }) = b.relief.as_deref() else {
        panic!("{:?}", b.relief)
    };
    assert!((height - 0.05).abs() < 1e-7, "{height}");
}

#[test]
fn a_normalmap_that_is_not_raw_is_decoded_from_srgb_with_a_warning() {
    let dir = temp_dir("srgb");
    two_texels(&dir.join("n.exr"), [0.5, 0.5, 1.0], [0.5, 0.5, 1.0]);
    let xml = r#"<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <bsdf type="normalmap" id="n">
    <texture name="normalmap" type="bitmap"><string name="filename" value="n.exr"/></texture>
    <bsdf type="diffuse"/>
  </bsdf>
  <shape type="rectangle"><ref id="n"/></shape>
</scene>"#;
    let p = write(&dir, "srgb.xml", xml);
    let imported = lustre_scene::formats::import_file(&p).unwrap_or_else(|e| panic!("{e}"));
    let w = imported.warnings.join("\n");
    assert!(w.contains("srgb.xml:3:") && w.contains("not raw"), "{w}");
    assert!(
        imported.toml.contains("encoding = \"srgb\""),
        "{}",
        imported.toml
    );
}

#[test]
fn bad_relief_adapters_give_located_errors() {
    let dir = temp_dir("bad");
    two_texels(&dir.join("n.exr"), [0.5, 0.5, 1.0], [0.5, 0.5, 1.0]);
    let map = r#"<texture name="normalmap" type="bitmap"><boolean name="raw" value="true"/><string name="filename" value="n.exr"/></texture>"#;
    for (body, wanted) in [
        (
            format!(r#"<bsdf type="normalmap">{map}</bsdf>"#),
            "needs a nested <bsdf>",
        ),
        (
            r#"<bsdf type="normalmap"><bsdf type="diffuse"/></bsdf>"#.to_string(),
            "needs a <texture name=\"normalmap\">",
        ),
        (
            r#"<bsdf type="bumpmap"><bsdf type="diffuse"/></bsdf>"#.to_string(),
            "needs a nested <texture>",
        ),
        (
            format!(
                r#"<bsdf type="normalmap">{map}<bsdf type="diffuse"/><bsdf type="diffuse"/></bsdf>"#
            ),
            "one nested <bsdf>, not several",
        ),
        (
            format!(
                r#"<bsdf type="normalmap">{map}<bsdf type="normalmap">{map}<bsdf type="diffuse"/></bsdf></bsdf>"#
            ),
            "one map",
        ),
        (
            r#"<bsdf type="normalmap"><texture name="normalmap" type="bitmap"><string name="filename" value="missing.png"/></texture><bsdf type="diffuse"/></bsdf>"#.to_string(),
            "missing.png",
        ),
    ] {
        let xml = format!("<scene version=\"3.0.0\">\n  {body}\n</scene>");
        let p = write(&dir, "bad.xml", &xml);
        let e = lustre_scene::formats::import_file(&p).unwrap_err();
        assert!(e.contains("bad.xml:2:") && e.contains(wanted), "{wanted}: {e}");
    }
}
