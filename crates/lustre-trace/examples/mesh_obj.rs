//! Write one of Lustre's built-in meshes as an OBJ with vertex normals, so that another
//! renderer reads exactly the triangles Lustre traces (`compare/mitsuba_compare.py` uses
//! both: the teapot scene, and the sphere it places 100 times for `sphere_grid`):
//!
//! - `teapot LEVEL OUT.obj`: the tessellated Utah teapot (`lustre_scene::teapot::teapot`),
//!   smooth normals;
//! - `sphere RADIUS SEGMENTS_U SEGMENTS_V OUT.obj`: one sphere of the benchmark grid
//!   (`lustre_scene::shapes::uv_sphere`), exact vertex normals.
//!
//! `cargo run --release -p lustre-trace --example mesh_obj -- teapot 24 teapot.obj`

use std::io::Write;

const USAGE: &str =
    "usage: mesh_obj teapot LEVEL OUT.obj | mesh_obj sphere RADIUS SEGMENTS_U SEGMENTS_V OUT.obj";

fn fail(message: &str) -> ! {
    eprintln!("mesh_obj: {message}");
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize| -> f64 {
        let Some(text) = args.get(i) else { fail(USAGE) };
        text.parse()
            .unwrap_or_else(|_| fail(&format!("'{text}' is not a number\n{USAGE}")))
    };
    let (mesh, out) = match args.first().map(String::as_str) {
        Some("teapot") if args.len() == 3 => {
            let level = number(1);
            if !(1.0..=256.0).contains(&level) || level.fract() != 0.0 {
                fail("LEVEL must be a whole number in 1..=256");
            }
            (lustre_scene::teapot::teapot(level as u32), &args[2])
        }
        Some("sphere") if args.len() == 5 => {
            let (radius, nu, nv) = (number(1), number(2), number(3));
            let valid = radius > 0.0
                && radius.is_finite()
                && (3.0..=4096.0).contains(&nu)
                && (2.0..=4096.0).contains(&nv);
            if !valid {
                fail("the radius must be positive, SEGMENTS_U in 3..=4096 and SEGMENTS_V in 2..=4096");
            }
            let mesh = lustre_scene::shapes::uv_sphere(radius as f32, nu as u32, nv as u32);
            (mesh, &args[4])
        }
        _ => fail(USAGE),
    };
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
        eprintln!("mesh_obj: {out}: {e}");
        std::process::exit(1);
    }
    println!("{out}: {} triangles", mesh.indices.len());
}
