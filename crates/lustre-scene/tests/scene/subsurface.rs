//! A material's `subsurface = { ... }` table (Jensen et al.'s dipole): what it builds and
//! how bad input is refused, with the line and the field.

use lustre_scene::load_str;
use std::path::Path;

const HEAD: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[object]]\nshape = \"sphere\"\nmaterial = \"m\"\n";

fn load(material: &str) -> Result<lustre_scene::LoadedScene, String> {
    let text = format!("{HEAD}[[material]]\nname = \"m\"\n{material}\n");
    load_str(&text, "scene.toml", Path::new(".")).map_err(|e| e.to_string())
}

#[test]
fn preset_with_unit_builds_the_papers_coefficients_and_a_single_scattering_lobe() {
    let s = load("subsurface = { preset = \"skin 1\", unit = \"cm\" }").unwrap();
    let m = &s.scene.materials[0];
    let d = m.subsurface.as_ref().expect("subsurface");
    assert_eq!(d.preset, "skin1");
    assert_eq!(d.sigma_s_prime, [0.74, 0.88, 1.01]);
    assert_eq!(d.sigma_a, [0.032, 0.17, 0.48]);
    assert_eq!(d.eta, 1.3);
    assert_eq!(d.mm_per_unit, 10.0);
    assert_eq!(d.points, 0);
    // No surface model: only the single-scattering lobe.
    assert_eq!(m.lobes.len(), 1);
    assert_eq!(m.lobes[0].model, "dipole_single_scattering");
}

#[test]
fn a_surface_model_stays_and_fields_override_the_preset() {
    let s = load(
        "model = \"lambert\"\ncolor = [0, 0, 0]\nsubsurface = { preset = \"marble\", sigma_a = [0.01, 0.01, 0.01], eta = 1.4, mm_per_unit = 2.5, points = 5000, max_solid_angle = 0.3, single_scattering = false }",
    )
    .unwrap();
    let m = &s.scene.materials[0];
    let d = m.subsurface.as_ref().unwrap();
    assert_eq!(d.sigma_s_prime, [2.19, 2.62, 3.0]);
    assert_eq!(d.sigma_a, [0.01, 0.01, 0.01]);
    assert_eq!((d.eta, d.mm_per_unit, d.points), (1.4, 2.5, 5000));
    assert_eq!(d.max_solid_angle, 0.3);
    assert_eq!(m.lobes.len(), 1);
    assert_eq!(m.lobes[0].model, "lambert");
}

#[test]
fn bad_subsurface_tables_are_refused_with_line_and_field() {
    for (table, needles) in [
        (
            "subsurface = { preset = \"marble\" }",
            vec!["scene.toml:9:", "subsurface", "unit"],
        ),
        (
            "subsurface = { preset = \"marbel\", unit = \"mm\" }",
            vec!["scene.toml:9:", "preset", "did you mean \"marble\""],
        ),
        (
            "subsurface = { sigma_a = [0.1, 0.1, 0.1], unit = \"mm\" }",
            vec!["scene.toml:9:", "sigma_s_prime"],
        ),
        (
            "subsurface = { preset = \"marble\", unit = \"inch\" }",
            vec!["scene.toml:9:", "unit", "\"cm\""],
        ),
        (
            "subsurface = { preset = \"marble\", mm_per_unit = -1 }",
            vec!["scene.toml:9:", "mm_per_unit"],
        ),
        (
            "subsurface = { preset = \"marble\", unit = \"mm\", eta = nan }",
            vec!["scene.toml:9:", "eta"],
        ),
        (
            "subsurface = { sigma_s_prime = [1, 1, -1], sigma_a = [0, 0, 0], unit = \"mm\" }",
            vec!["scene.toml:9:", "sigma_s_prime"],
        ),
        (
            "subsurface = { sigma_s_prime = [0, 0, 0], sigma_a = [0, 0, 0], unit = \"mm\" }",
            vec!["scene.toml:9:", "neither scatters nor absorbs"],
        ),
        (
            "subsurface = { preset = \"marble\", unit = \"mm\", colour = 1 }",
            vec!["scene.toml:9:", "unknown field"],
        ),
        (
            "lobes = [{ model = \"lambert\", subsurface = { preset = \"marble\", unit = \"mm\" } }]",
            vec!["scene.toml:9:", "not to one of its lobes"],
        ),
    ] {
        let msg = match load(table) {
            Ok(_) => panic!("accepted: {table}"),
            Err(e) => e,
        };
        for n in needles {
            assert!(msg.contains(n), "'{n}' not in: {msg}");
        }
    }
}
