//! A spectral scene whose every colour is known at load: constant model colours (Lambert,
//! plastic, Cook-Torrance with a coloured Schlick F0, Phong), coloured point and area
//! lights, a coloured background and ambient light, an image times a coloured factor, a mix
//! of two images (more texel spectra than one blend holds), a textured roughness beside a
//! constant colour, a textured Fresnel F0, a textured glass absorption colour, a textured
//! HTSG uniform-diffuse colour, and a measured (MERL) table of a coloured highlight. Both
//! renderers' tests render it and count the coefficient-table reads.

use lustre_core::film::Film;
use lustre_core::scene::Scene;
use std::path::Path;

/// Cells of the MERL table [`write_images`] writes: its bins' spectra are fitted on its
/// first spectral evaluation, at most one table read each.
pub const MEASURED_CELLS: usize = 12 * 12 * 24;

/// Two small colourful images, `a.exr` (7 x 5) and `b.exr` (6 x 4), and a small MERL table
/// of a Cook-Torrance highlight with a coloured F0 over a coloured body, `measured.binary`
/// ([`MEASURED_CELLS`] cells), written into `dir`.
pub fn write_images(dir: &Path) {
    for (name, w, h, seed) in [("a.exr", 7, 5, 1u32), ("b.exr", 6, 4, 2u32)] {
        let mut f = Film::new(w, h, [0.0; 3]);
        for (i, p) in f.pixels.iter_mut().enumerate() {
            let k = i as u32 * 7 + seed * 13;
            *p = [0, 1, 2].map(|c| ((k * (c + 3) + c * 5) % 17) as f32 / 17.0 * 0.9 + 0.05);
        }
        f.write_exr(&dir.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    use lustre_core::brdf::{ParamSet, ParamValue};
    let params = ParamSet::new()
        .with("fresnel", ParamValue::Text("schlick".into()))
        .with("f0", ParamValue::Color([0.95, 0.64, 0.3]))
        .with("color", ParamValue::Color([0.2, 0.5, 0.7]))
        .with("alpha", ParamValue::Float(0.3));
    let cook = lustre_models::find("cook_torrance")
        .and_then(|m| m.instantiate(&params).ok())
        .expect("a Cook-Torrance model");
    lustre_models::measured::MeasuredBrdf::from_brdf(cook.brdf.as_ref(), [12, 12, 24])
        .write_merl(&dir.join("measured.binary"))
        .unwrap_or_else(|e| panic!("measured.binary: {e}"));
}

/// The scene text (files against the folder of [`write_images`]), with `render` the body of
/// its `[render]` table after `color_mode = "spectral"`.
pub fn scene(render: &str) -> String {
    let balls = [
        "model = \"lambert\"\ncolor = [0.8, 0.3, 0.1]",
        "model = \"plastic\"\ncolor = [0.1, 0.6, 0.3]",
        "model = \"cook_torrance\"\nfresnel = \"schlick\"\nf0 = [0.95, 0.64, 0.54]\ncolor = [0.5, 0.2, 0.2]",
        "model = \"phong\"\ncolor = [0.2, 0.3, 0.9]",
        "model = \"lambert\"\ncolor = { texture = \"scale\", input = { image = \"a.exr\", encoding = \"linear\" }, by = [0.9, 0.5, 0.2] }",
        "model = \"lambert\"\ncolor = { texture = \"mix\", a = { image = \"a.exr\", encoding = \"linear\" }, b = { image = \"b.exr\", encoding = \"linear\" }, amount = 0.375 }",
        "model = \"cook_torrance\"\nfresnel = \"schlick\"\nf0 = { image = \"a.exr\", encoding = \"linear\" }\ncolor = [0.3, 0.2, 0.1]",
        "model = \"dielectric\"\nabsorption_color = { image = \"a.exr\", encoding = \"linear\" }\nabsorption_distance = 0.5",
        "model = \"htsg\"\nuniform_diffuse = { texture = \"scale\", input = { image = \"b.exr\", encoding = \"linear\" }, by = [0.3, 0.3, 0.3] }",
        "model = \"measured\"\nfile = \"measured.binary\"",
    ];
    let mut text = format!(
        r#"
background = [0.2, 0.4, 0.7]
ambient = [0.1, 0.05, 0.02]
[camera]
eye = [0, -7, 3]
look_at = [0, 0, 0.5]
up = [0, 0, 1]
fov = 50
width = 64
height = 24
[render]
color_mode = "spectral"
{render}
[[material]]
name = "floor"
model = "plastic"
color = [0.7, 0.6, 0.2]
alpha = {{ image = "b.exr", encoding = "linear", channel = 0 }}
[[light]]
name = "key"
type = "point"
position = [2, -3, 4]
intensity = 30
color = [1.0, 0.8, 0.5]
[[light]]
name = "panel"
type = "quad"
corner = [-1, -1, 3]
edge_u = [2, 0, 0]
edge_v = [0, 2, 0]
radiance = 2
color = [0.6, 0.7, 1.0]
[[object]]
name = "floor"
shape = "plane"
size = [12, 6]
material = "floor"
"#
    );
    for (i, ball) in balls.iter().enumerate() {
        let x = -4.8 + 1.2 * i as f32;
        text.push_str(&format!(
            "[[material]]\nname = \"ball{i}\"\n{ball}\n[[object]]\nname = \"ball{i}\"\nshape = \"sphere\"\nradius = 0.5\nmaterial = \"ball{i}\"\ntransform = [{{ translate = [{x}, 0, 0.5] }}]\n"
        ));
    }
    text
}

/// How many times `f` reads the coefficient table, run in a pool of one thread (so that
/// all its work is on the thread whose count is read).
pub fn table_reads<T: Send>(f: impl FnOnce() -> T + Send) -> (T, u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    pool.install(|| {
        let before = lustre_core::color::rgb_table::lookups_on_this_thread();
        let out = f();
        (
            out,
            lustre_core::color::rgb_table::lookups_on_this_thread() - before,
        )
    })
}

/// Loads [`scene`] with `render` from `dir` (images written there) and renders it twice
/// with `run`, failing the test (named by `what`) unless loading reads the table, the first
/// frame reads it at most once per texel of the images' pyramids (their spectra are made on
/// their first spectral lookup) and once per cell of the measured table (its bins' spectra,
/// fitted on its first spectral evaluation), the second frame not at all, and the frame is
/// lit.
pub fn check_frames_read_no_table(
    what: &str,
    render: &str,
    dir: &Path,
    run: impl Fn(&Scene) -> Film + Sync,
) {
    let text = scene(render);
    let (s, at_load) = table_reads(|| crate::load(&text, dir));
    assert!(at_load > 0, "{what}: loading fits the scene's colours");
    let (_, first) = table_reads(|| run(&s));
    let (film, reads) = table_reads(|| run(&s));
    // The two images' texels on all their levels (at most 60 an image), for each of their
    // six colour uses, and the measured table's cells.
    let bound = 6 * 60 + MEASURED_CELLS as u64;
    assert!(
        first <= bound,
        "{what}: {first} reads: more than once per texel and measured cell ({bound})"
    );
    assert_eq!(reads, 0, "{what}: the frame read the coefficient table");
    let lit = film
        .pixels
        .iter()
        .filter(|p| crate::mean_channel(p) > 0.05)
        .count();
    assert!(lit > film.pixels.len() / 2, "{what}: the frame is lit");
}
