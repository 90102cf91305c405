//! Write the tessellated Utah teapot (`lustre_scene::teapot`, z up, smooth normals) as an OBJ
//! with vertex normals, so that another renderer reads exactly the triangles Lustre traces.
//!
//! `cargo run --release -p lustre-trace --example teapot_obj -- LEVEL OUT.obj`

use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(level), Some(out)) = (
        args.first().and_then(|s| s.parse::<u32>().ok()),
        args.get(1),
    ) else {
        eprintln!("usage: teapot_obj LEVEL OUT.obj");
        std::process::exit(2);
    };
    let mesh = lustre_scene::teapot::teapot(level.clamp(1, 256));
    let mut text = String::new();
    for p in &mesh.positions {
        text += &format!("v {:?} {:?} {:?}\n", p.x, p.y, p.z);
    }
    for n in &mesh.normals {
        text += &format!("vn {:?} {:?} {:?}\n", n.x, n.y, n.z);
    }
    for t in &mesh.indices {
        let [a, b, c] = t.map(|i| i + 1);
        text += &format!("f {a}//{a} {b}//{b} {c}//{c}\n");
    }
    let written = std::fs::File::create(out).and_then(|mut f| f.write_all(text.as_bytes()));
    if let Err(e) = written {
        eprintln!("teapot_obj: {out}: {e}");
        std::process::exit(1);
    }
    println!("{out}: {} triangles", mesh.indices.len());
}
