//! Golden images: a few built-in scenes rendered small and compared with reference PNGs in
//! `tests/golden/`.
//!
//! Tolerance: every channel of every pixel within 3/255 of the reference, and at most 0.5 %
//! of pixels differing at all. That absorbs last-bit differences between compilers or
//! CPUs (fused multiply-add, libm `powf`) and nothing a person could see; a change in
//! shading, coverage or colour fails it.
//!
//! Regenerate after an intended change (then look at the images before committing them):
//!
//! ```sh
//! LUSTRE_BLESS=1 cargo test -p lustre-cli --test cli golden::
//! ```

use std::path::PathBuf;

const CASES: &[(&str, &[&str])] = &[
    ("teapot_flat", &["--width", "160"]),
    ("teapot_gouraud", &["--width", "160"]),
    ("teapot_phong", &["--width", "160"]),
    ("cornell_box", &["--width", "128"]),
    ("lights", &["--width", "160"]),
];

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

#[test]
fn golden_images() {
    let bless = std::env::var_os("LUSTRE_BLESS").is_some();
    let tmp = std::env::temp_dir().join(format!("lustre-golden-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for (name, args) in CASES {
        let out = tmp.join(format!("{name}.png"));
        crate::common::succeeds(
            crate::common::lustre()
                .args(["render", "-q", "--example", name])
                .args(*args)
                .arg("-o")
                .arg(&out),
            name,
        );
        let reference = golden_dir().join(format!("{name}.png"));
        if bless {
            std::fs::copy(&out, &reference).unwrap();
            continue;
        }
        let got = image::open(&out).unwrap().to_rgb8();
        let want = image::open(&reference)
            .unwrap_or_else(|e| panic!("{}: {e} (run with LUSTRE_BLESS=1)", reference.display()))
            .to_rgb8();
        if got.dimensions() != want.dimensions() {
            failures.push(format!(
                "{name}: size {:?} vs {:?}",
                got.dimensions(),
                want.dimensions()
            ));
            continue;
        }
        let mut differing = 0usize;
        let mut worst = 0u8;
        for (a, b) in got.pixels().zip(want.pixels()) {
            let d =
                a.0.iter()
                    .zip(b.0.iter())
                    .map(|(x, y)| x.abs_diff(*y))
                    .max()
                    .unwrap();
            if d > 0 {
                differing += 1;
            }
            worst = worst.max(d);
        }
        let total = (got.width() * got.height()) as usize;
        if worst > 3 || differing * 200 > total {
            failures.push(format!(
                "{name}: worst channel difference {worst}/255, {differing} of {total} pixels differ (kept at {})",
                out.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden images differ:\n{}",
        failures.join("\n")
    );
}
