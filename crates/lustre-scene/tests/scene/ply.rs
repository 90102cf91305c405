//! PLY meshes: the three encodings give the mesh of the same OBJ, and bad files give
//! located errors.

use lustre_scene::formats::ply;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lustre-ply-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A unit cube of six quads (the OBJ loader and the PLY loader both cut them into fans),
/// with one triangle on top so that polygons of two sizes are mixed.
const POSITIONS: [[f32; 3]; 9] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 1.0, 1.0],
    [0.0, 1.0, 1.0],
    [0.5, 0.5, 1.75],
];
const FACES: [&[u32]; 7] = [
    &[0, 3, 2, 1],
    &[4, 5, 6, 7],
    &[0, 1, 5, 4],
    &[1, 2, 6, 5],
    &[2, 3, 7, 6],
    &[3, 0, 4, 7],
    &[4, 5, 8],
];

fn obj_text() -> String {
    let mut s = String::new();
    for p in POSITIONS {
        s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for f in FACES {
        let ids: Vec<String> = f.iter().map(|i| (i + 1).to_string()).collect();
        s += &format!("f {}\n", ids.join(" "));
    }
    s
}

/// The cube as PLY in `format`, with a vertex colour and an extra element to read past.
fn ply_bytes(format: &str) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment test cube\nelement vertex {}\nproperty float x\n\
         property float y\nproperty double z\nproperty uchar red\nproperty uchar green\n\
         property uchar blue\nelement face {}\nproperty list uchar int vertex_indices\n\
         element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n",
        POSITIONS.len(),
        FACES.len()
    )
    .into_bytes();
    let big = format == "binary_big_endian";
    let f32b = |x: f32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let f64b = |x: f64| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let i32b = |x: i32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for p in POSITIONS {
        if format == "ascii" {
            out.extend(format!("{} {} {} 255 128 0\n", p[0], p[1], p[2]).bytes());
        } else {
            out.extend(f32b(p[0]));
            out.extend(f32b(p[1]));
            out.extend(f64b(p[2] as f64));
            out.extend([255, 128, 0]);
        }
    }
    for f in FACES {
        if format == "ascii" {
            let ids: Vec<String> = f.iter().map(|i| i.to_string()).collect();
            out.extend(format!("{} {}\n", f.len(), ids.join(" ")).bytes());
        } else {
            out.push(f.len() as u8);
            for &i in f {
                out.extend(i32b(i as i32));
            }
        }
    }
    if format == "ascii" {
        out.extend(b"0 1\n");
    } else {
        out.extend(i32b(0));
        out.extend(i32b(1));
    }
    out
}

/// Every triangle of a loaded scene's meshes, as its three world positions.
fn triangles(scene: &lustre_core::scene::Scene) -> Vec<[[f32; 3]; 3]> {
    let mut out = Vec::new();
    for o in &scene.objects {
        for t in &o.mesh.indices {
            out.push(t.map(|i| o.mesh.positions[i as usize].to_array()));
        }
    }
    out
}

fn scene_with(file: &str) -> String {
    format!(
        "[camera]\neye = [3, 2, 4]\nlook_at = [0.5, 0.5, 0.5]\n\
         [[object]]\nname = \"cube\"\nshape = \"mesh\"\nfile = \"{file}\"\n"
    )
}

#[test]
fn ply_in_every_encoding_gives_the_mesh_of_the_same_obj() {
    let dir = temp_dir("encodings");
    std::fs::write(dir.join("cube.obj"), obj_text()).unwrap();
    let from_obj = lustre_scene::load_str(&scene_with("cube.obj"), "obj.toml", &dir).unwrap();
    let expected = triangles(&from_obj.scene);
    assert_eq!(expected.len(), 13);
    let obj_mesh = &from_obj.scene.objects[0].mesh;
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let file = format!("cube_{format}.ply");
        std::fs::write(dir.join(&file), ply_bytes(format)).unwrap();
        let loaded = lustre_scene::load_str(&scene_with(&file), "ply.toml", &dir).unwrap();
        assert_eq!(triangles(&loaded.scene), expected, "{format}");
        // The computed normals agree too: the same triangles in the same order.
        let mesh = &loaded.scene.objects[0].mesh;
        assert_eq!(mesh.normals.len(), obj_mesh.normals.len(), "{format}");
        for (a, b) in mesh.normals.iter().zip(&obj_mesh.normals) {
            assert!((*a - *b).length() < 1e-6, "{format}: {a} vs {b}");
        }
        assert!(
            loaded.warnings.iter().any(|w| w.contains("vertex colours")),
            "{:?}",
            loaded.warnings
        );
        let raw = ply::parse(&ply_bytes(format), &file).unwrap();
        assert_eq!(raw.colors.unwrap()[0], [1.0, 128.0 / 255.0, 0.0]);
    }
}

#[test]
fn written_ply_reads_back_bit_for_bit() {
    let mut mesh = lustre_scene::shapes::uv_sphere(1.0, 12, 6);
    mesh.uvs = Some(
        (0..mesh.positions.len())
            .map(|i| lustre_core::math::Vec2::new(i as f32 * 0.1, 1.0 / (i as f32 + 3.0)))
            .collect(),
    );
    for encoding in [
        ply::Encoding::Ascii,
        ply::Encoding::BinaryLittleEndian,
        ply::Encoding::BinaryBigEndian,
    ] {
        let bytes = ply::write(&mesh, true, encoding);
        let back = ply::parse(&bytes, "sphere.ply").unwrap();
        assert!(back.has_normals);
        assert_eq!(back.mesh.positions, mesh.positions, "{encoding:?}");
        assert_eq!(back.mesh.indices, mesh.indices, "{encoding:?}");
        assert_eq!(back.mesh.uvs, mesh.uvs, "{encoding:?}");
        for (a, b) in back.mesh.normals.iter().zip(&mesh.normals) {
            assert!((*a - *b).length() < 1e-6);
        }
    }
}

#[test]
fn bad_ply_files_give_located_errors() {
    // Truncated binary: the byte offset where the data ran out.
    let full = ply_bytes("binary_little_endian");
    let cut = &full[..full.len() - 20];
    let e = ply::parse(cut, "cut.ply").unwrap_err();
    assert!(e.starts_with("cut.ply: byte "), "{e}");
    assert!(e.contains("truncated") || e.contains("ends inside"), "{e}");
    // An index past the vertex count, ASCII: the line of the face.
    let text = String::from_utf8(ply_bytes("ascii")).unwrap();
    let bad = text.replace("3 4 5 8\n", "3 4 5 9\n");
    let e = ply::parse(bad.as_bytes(), "bad.ply").unwrap_err();
    let line = bad.lines().position(|l| l == "3 4 5 9").unwrap() + 1;
    assert!(e.starts_with(&format!("bad.ply:{line}: ")), "{e}");
    assert!(e.contains("vertex index 9 is out of range"), "{e}");
    // The same in binary: a byte offset.
    let mut bin = ply_bytes("binary_little_endian");
    let at = bin.len() - 8 - 4;
    bin[at..at + 4].copy_from_slice(&1000i32.to_le_bytes());
    let e = ply::parse(&bin, "bad.ply").unwrap_err();
    assert!(
        e.contains("bad.ply: byte ") && e.contains("vertex index 1000"),
        "{e}"
    );
    // A count larger than the file: refused before anything is allocated.
    let huge = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let e = ply::parse(huge, "huge.ply").unwrap_err();
    assert!(e.contains("declares 4000000000 rows"), "{e}");
    // A header error names its line.
    let e = ply::parse(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\nend_header\n",
        "h.ply",
    )
    .unwrap_err();
    assert!(e.starts_with("h.ply:4: unknown type \"quux\""), "{e}");
    // A missing file, through a scene: the scene's line and the path looked for.
    let dir = temp_dir("missing");
    let e = lustre_scene::load_str(&scene_with("nothere.ply"), "s.toml", &dir).unwrap_err();
    let e = e.to_string();
    assert!(e.starts_with("s.toml:") && e.contains("nothere.ply"), "{e}");
}
