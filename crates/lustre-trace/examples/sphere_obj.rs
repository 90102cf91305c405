//! Write one sphere of the benchmark grid (`lustre_scene::shapes::uv_sphere`, exact vertex
//! normals) as an OBJ with vertex normals, so that another renderer reads exactly the
//! triangles Lustre traces: `compare/mitsuba_compare.py`'s `sphere_grid` places it 100 times.
//!
//! `cargo run --release -p lustre-trace --example sphere_obj -- RADIUS SEGMENTS_U SEGMENTS_V OUT.obj`

use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize| args.get(i).and_then(|s| s.parse::<f64>().ok());
    let (Some(radius), Some(nu), Some(nv), Some(out)) =
        (number(0), number(1), number(2), args.get(3))
    else {
        eprintln!("usage: sphere_obj RADIUS SEGMENTS_U SEGMENTS_V OUT.obj");
        std::process::exit(2);
    };
    let valid = radius > 0.0
        && radius.is_finite()
        && (3.0..=4096.0).contains(&nu)
        && (2.0..=4096.0).contains(&nv);
    if !valid {
        eprintln!("sphere_obj: the radius must be positive, SEGMENTS_U in 3..=4096 and SEGMENTS_V in 2..=4096");
        std::process::exit(2);
    }
    let mesh = lustre_scene::shapes::uv_sphere(radius as f32, nu as u32, nv as u32);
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
        eprintln!("sphere_obj: {out}: {e}");
        std::process::exit(1);
    }
    println!("{out}: {} triangles", mesh.indices.len());
}
