//! # lustre-fuzz — fuzz targets for every loader
//!
//! One `pub fn` per loader, each taking arbitrary bytes. A target feeds the bytes to the
//! loader exactly as a file's contents would arrive and then touches what came back, so a
//! panic, a hang or a runaway allocation anywhere on that path shows up. Errors are the
//! expected outcome for most inputs and are dropped: only the loader's *crashes* matter here.
//!
//! Two drivers call these functions:
//!
//! - `tests/mutational.rs` (stable Rust, run by every `cargo test`): a seeded, deterministic
//!   mutator over the corpus committed in `fuzz/corpus/<target>/`, with a per-input time
//!   bound and an allocation cap (see docs/testing.md, "Fuzzing").
//! - `fuzz/` at the repository root: a `cargo fuzz` (libFuzzer, nightly) crate with one
//!   binary per target, for coverage-guided runs.
//!
//! [`TARGETS`] lists the targets with their names, which are also the corpus folder names.

use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::math::Vec3;
use lustre_models::measured::{GonioTable, Measured, MeasuredBrdf, MeasuredData, Measurements};
use std::path::Path;

/// A fuzz target: a loader fed arbitrary bytes.
pub struct Target {
    /// The target's name: its corpus folder `fuzz/corpus/NAME` and its `cargo fuzz` binary.
    pub name: &'static str,
    pub run: fn(&[u8]),
    /// Tokens of the format that the mutator splices in (keywords, punctuation, numbers
    /// at the edges of the loaders' ranges).
    pub dictionary: &'static [&'static [u8]],
}

/// Every target, in a fixed order.
pub const TARGETS: &[Target] = &[
    Target {
        name: "scene_toml",
        run: scene_toml,
        dictionary: SCENE_TOKENS,
    },
    Target {
        name: "obj_mtl",
        run: obj_mtl,
        dictionary: OBJ_TOKENS,
    },
    Target {
        name: "ply",
        run: ply,
        dictionary: PLY_TOKENS,
    },
    Target {
        name: "gltf",
        run: gltf,
        dictionary: GLTF_TOKENS,
    },
    Target {
        name: "mitsuba_xml",
        run: mitsuba_xml,
        dictionary: MITSUBA_TOKENS,
    },
    Target {
        name: "gonio_csv",
        run: gonio_csv,
        dictionary: CSV_TOKENS,
    },
    Target {
        name: "merl_binary",
        run: merl_binary,
        dictionary: MERL_TOKENS,
    },
];

/// The target with this name.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// Where a fuzzed scene's relative paths point: a folder that does not exist, so that the
/// loader's "cannot read" path is exercised and nothing on disk is read by accident.
const NO_FOLDER: &str = "/nonexistent-lustre-fuzz";

/// A scene file's text through [`lustre_scene::load_str`] (invalid UTF-8 is replaced, as the
/// bytes of a file that `load_file` would refuse still make a scene text worth parsing).
pub fn scene_toml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(loaded) = lustre_scene::load_str(&text, "fuzz.toml", Path::new(NO_FOLDER)) {
        let ctx = EvalContext::RGB;
        let (wo, wi) = directions();
        for m in &loaded.scene.materials {
            let _ = m.eval(wo, wi, &ctx);
        }
    }
}

/// The byte that separates the OBJ text from its MTL library in an [`obj_mtl`] input.
pub const OBJ_MTL_SEPARATOR: u8 = 0;

/// An OBJ file and its material library: the bytes before the first NUL are the OBJ text,
/// the bytes after it are the MTL text returned for every `mtllib` the OBJ names (no MTL
/// when there is no NUL).
pub fn obj_mtl(data: &[u8]) {
    let (obj, mtl) = match data.iter().position(|&b| b == OBJ_MTL_SEPARATOR) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let obj = String::from_utf8_lossy(obj);
    let mtl = mtl.map(|m| String::from_utf8_lossy(m).into_owned());
    let read_mtl = |name: &Path| {
        mtl.clone()
            .map(|text| (text, name.display().to_string()))
            .ok_or_else(|| format!("no material library '{}'", name.display()))
    };
    if let Ok(file) = lustre_scene::obj::parse(&obj, "fuzz.obj", read_mtl) {
        for m in &file.materials {
            let _ = lustre_scene::obj::phong_params(m);
        }
        for part in &file.parts {
            let n = part.mesh.positions.len();
            assert!(
                part.mesh
                    .indices
                    .iter()
                    .flatten()
                    .all(|&i| (i as usize) < n),
                "an OBJ part has an index past its {n} positions"
            );
        }
    }
}

/// A PLY file's bytes through the PLY reader; every index of the mesh must name a vertex.
pub fn ply(data: &[u8]) {
    if let Ok(read) = lustre_scene::formats::ply::parse(data, "fuzz.ply") {
        let n = read.mesh.positions.len();
        assert!(
            read.mesh
                .indices
                .iter()
                .flatten()
                .all(|&i| (i as usize) < n),
            "a PLY mesh has an index past its {n} positions"
        );
        assert_eq!(read.mesh.normals.len(), n);
    }
}

/// glTF bytes (JSON or GLB) through the importer and then the scene loader; external
/// buffers are not found (the loader's missing-file path).
pub fn gltf(data: &[u8]) {
    let imported = lustre_scene::formats::gltf::import_bytes(data, "fuzz.glb", "fuzz", |uri| {
        Err(format!("no file '{uri}' while fuzzing"))
    });
    if let Ok(imported) = imported {
        let _ = lustre_scene::load_imported(&imported, "fuzz.glb", Path::new(NO_FOLDER));
    }
}

/// Mitsuba XML text through the importer and then the scene loader; included and mesh
/// files are looked for in a folder that does not exist.
pub fn mitsuba_xml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new(NO_FOLDER).join("fuzz.xml");
    if let Ok(imported) = lustre_scene::formats::mitsuba::import_str(&text, &path) {
        let _ = lustre_scene::load_imported(&imported, "fuzz.xml", Path::new(NO_FOLDER));
    }
}

/// A gonioreflectometer CSV: parsed, tabulated and evaluated as the `measured` model.
pub fn gonio_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return; // `Measured::load` refuses a CSV that is not UTF-8 before parsing.
    };
    let path = Path::new("fuzz.csv");
    let Ok(m) = Measurements::parse_csv(text, path) else {
        return;
    };
    if let Ok(table) = GonioTable::from_measurements(&m, path) {
        evaluate(&Measured::new(MeasuredData::Gonio(table)));
    }
}

/// A MERL `.binary` table: parsed and evaluated as the `measured` model.
pub fn merl_binary(data: &[u8]) {
    if let Ok(table) = MeasuredBrdf::parse_merl(data, Path::new("fuzz.binary")) {
        evaluate(&Measured::new(MeasuredData::Merl(table)));
    }
}

/// A light and a viewer direction off the normal, in different planes.
fn directions() -> (Vec3, Vec3) {
    (
        Vec3::new(0.3, 0.2, 0.93).normalize(),
        Vec3::new(-0.5, 0.1, 0.86).normalize(),
    )
}

/// Evaluate and sample a measured model at a few directions; its values must be finite.
fn evaluate(m: &Measured) {
    let ctx = EvalContext::RGB;
    let (wo, wi) = directions();
    for (a, b) in [
        (wo, wi),
        (wi, wo),
        (Vec3::Z, wi),
        (wo, Vec3::new(0.99, 0.0, 0.141)),
    ] {
        let f = m.eval(a, b, &ctx);
        assert!(
            (0..3).all(|c| f[c].is_finite()),
            "measured eval is not finite"
        );
        let _ = m.pdf(a, b, &ctx);
    }
    let _ = m.sample(wo, lustre_core::math::Vec2::new(0.3, 0.7), &ctx);
}

const PLY_TOKENS: &[&[u8]] = &[
    b"ply\n",
    b"format ascii 1.0\n",
    b"format binary_little_endian 1.0\n",
    b"format binary_big_endian 1.0\n",
    b"element vertex ",
    b"element face ",
    b"property float ",
    b"property uchar ",
    b"property list uchar int vertex_indices\n",
    b"property list uint uint vertex_indices\n",
    b"end_header\n",
    b"4294967295",
    b"-1",
    b"nan",
    b"1e39",
    b"\xff\xff\xff\xff",
    b"\x00\x00\x80\x7f",
    b" ",
    b"\n",
];

const GLTF_TOKENS: &[&[u8]] = &[
    b"glTF",
    b"JSON",
    b"BIN\x00",
    b"\"accessors\"",
    b"\"bufferViews\"",
    b"\"byteOffset\": 4294967295",
    b"\"byteLength\": 0",
    b"\"byteStride\": 4",
    b"\"count\": 1000000000",
    b"\"componentType\": 5125",
    b"\"componentType\": 5121",
    b"\"type\": \"VEC4\"",
    b"\"mode\": 5",
    b"\"children\": [0]",
    b"\"matrix\": [0,0,0,0, 0,0,0,0, 0,0,0,0, 0,0,0,0]",
    b"\"KHR_lights_punctual\"",
    b"\"spot\": {\"innerConeAngle\": 1.5, \"outerConeAngle\": 0.1}",
    b"\"yfov\": 0",
    b"\"aspectRatio\": 1e-30",
    b"1e39",
    b"-1",
    b",",
    b"{",
    b"}",
    b"[",
    b"]",
];

const MITSUBA_TOKENS: &[&[u8]] = &[
    b"<scene version=\"3.0.0\">",
    b"</scene>",
    b"<shape type=\"sphere\">",
    b"<shape type=\"cylinder\">",
    b"</shape>",
    b"<bsdf type=\"roughplastic\" id=\"a\">",
    b"<bsdf type=\"twosided\">",
    b"</bsdf>",
    b"<ref id=\"a\"/>",
    b"<emitter type=\"spot\">",
    b"<emitter type=\"area\"><rgb name=\"radiance\" value=\"1\"/></emitter>",
    b"</emitter>",
    b"<default name=\"x\" value=\"$x\"/>",
    b"$x",
    b"<include filename=\"fuzz.xml\"/>",
    b"<transform name=\"to_world\">",
    b"<lookat origin=\"0,0,0\" target=\"0,0,0\"/>",
    b"<matrix value=\"0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\"/>",
    b"<scale value=\"0\"/>",
    b"<rotate x=\"1\" angle=\"1e308\"/>",
    b"</transform>",
    b"<float name=\"fov\" value=\"179.9\"/>",
    b"<integer name=\"width\" value=\"99999999999\"/>",
    b"<float name=\"radius\" value=\"-1\"/>",
    b"<point name=\"p1\" x=\"0\" y=\"0\" z=\"0\"/>",
    b"\"",
    b"<",
    b">",
    b"/>",
];

const SCENE_TOKENS: &[&[u8]] = &[
    b"[camera]\n",
    b"[render]\n",
    b"[[material]]\n",
    b"[[object]]\n",
    b"[[light]]\n",
    b"name = \"a\"\n",
    b"model = \"",
    b"material = \"a\"\n",
    b"shape = \"",
    b"sphere",
    b"plane",
    b"cube",
    b"mesh",
    b"teapot",
    b"revolution",
    b"file = \"data:cornell_box.obj\"\n",
    b"lobes = [",
    b"{ model = \"lambert\", weight = 0.5 }",
    b"color = [",
    b"segments",
    b"width",
    b"height",
    b"spp",
    b"position = [0, 0, 0]\n",
    b"transform",
    b"= ",
    b"[",
    b"]",
    b"{",
    b"}",
    b"\"",
    b",",
    b"\n",
    b"=",
    b".",
    b"0",
    b"-1",
    b"1e308",
    b"-1e308",
    b"nan",
    b"inf",
    b"-inf",
    b"4294967296",
    b"9223372036854775807",
    b"100000",
];

const OBJ_TOKENS: &[&[u8]] = &[
    b"v ",
    b"vn ",
    b"vt ",
    b"f ",
    b"o ",
    b"g ",
    b"s ",
    b"usemtl ",
    b"mtllib a.mtl\n",
    b"newmtl ",
    b"Kd ",
    b"Ka ",
    b"Ks ",
    b"Ke ",
    b"Ns ",
    b"d ",
    b"illum ",
    b"map_Kd ",
    b"/",
    b"//",
    b" ",
    b"\n",
    b"\0",
    b"0",
    b"1",
    b"-1",
    b"2",
    b"3",
    b"0.5",
    b"1e30",
    b"-1e30",
    b"nan",
    b"inf",
    b"4294967295",
    b"-2147483648",
];

const CSV_TOKENS: &[&[u8]] = &[
    b"theta_i_deg,phi_i_deg,theta_o_deg,phi_o_deg,r,g,b\n",
    b"# ",
    b",",
    b"\n",
    b"0",
    b"90",
    b"89.999",
    b"180",
    b"360",
    b"-0",
    b"0.5",
    b"1e-300",
    b"1e300",
    b"nan",
    b"inf",
    b"-1",
    b"1e9",
    b".",
];

const MERL_TOKENS: &[&[u8]] = &[
    &[0, 0, 0, 0],
    &[1, 0, 0, 0],
    &[2, 0, 0, 0],
    &[90, 0, 0, 0],
    &[180, 0, 0, 0],
    &[0, 16, 0, 0],
    &[255, 255, 255, 255],
    &[0, 0, 0, 0, 0, 0, 240, 63],              // 1.0
    &[0, 0, 0, 0, 0, 0, 240, 191],             // -1.0
    &[0, 0, 0, 0, 0, 0, 240, 127],             // +inf
    &[0, 0, 0, 0, 0, 0, 248, 127],             // NaN
    &[255, 255, 255, 255, 255, 255, 239, 127], // f64::MAX
    &[1, 0, 0, 0, 0, 0, 0, 0],                 // the smallest subnormal
];
