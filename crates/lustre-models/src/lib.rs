//! # lustre-models
//!
//! The reflection models, one per file; the file name is the scene key. Each file opens with
//! the model's manual page (intuition, reference with equation numbers, parameter table,
//! deviations, a TOML snippet) and ends with its tests: the shared conformance suite of
//! `conformance` plus values from its paper.
//!
//! Key design decision: a model is a plain struct implementing [`lustre_core::Brdf`] plus a
//! static [`ModelInfo`]; the [`REGISTRY`] is the one list the scene loader, `lustre models`,
//! the editor and the fitter read. Adding a model is adding a file and a line here.

// `!(x > 0.0)` is used on purpose throughout: it rejects NaN as well as non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use lustre_core::brdf::ModelInfo;

pub mod albedo;
pub mod ashikhmin_shirley;
pub mod blinn_phong;
pub mod bssrdf;
mod common;
pub mod conductor;
pub mod cook_torrance;
pub mod dielectric;
pub mod docs;
pub mod fresnel;
pub mod hanrahan_krueger;
pub mod htsg;
pub mod lambert;
pub mod measured;
pub mod microfacet;
pub mod oren_nayar;
pub mod params;
pub mod phong;
pub mod plastic;
pub mod principled;
pub mod refractive_index;
pub mod rough_dielectric;
pub mod special;
pub mod thin_dielectric;
pub mod torrance_sparrow;
pub mod ward;

#[cfg(test)]
pub mod conformance;
#[cfg(test)]
pub mod lane_conformance;
#[cfg(test)]
mod transmission_tests;

/// Every model, in the order `lustre models` lists them.
pub static REGISTRY: &[&ModelInfo] = &[
    &lambert::INFO,
    &phong::INFO,
    &blinn_phong::INFO,
    &cook_torrance::INFO,
    &conductor::INFO,
    &plastic::INFO,
    &oren_nayar::INFO,
    &ward::INFO,
    &ashikhmin_shirley::INFO,
    &torrance_sparrow::INFO,
    &principled::INFO,
    &htsg::INFO,
    &measured::INFO,
    &hanrahan_krueger::INFO,
    &dielectric::INFO,
    &rough_dielectric::INFO,
    &thin_dielectric::INFO,
];

/// The model with the given scene key.
pub fn find(key: &str) -> Option<&'static ModelInfo> {
    REGISTRY.iter().copied().find(|m| m.key == key)
}

/// What `lustre models KEY` prints after a model's parameters about the data it reads: for
/// the models that take a measured material, the shipped tables with the publication of
/// each measurement (and, for the conductor, the RGB-mode values fitted to each metal).
pub fn data_notes(key: &str) -> Option<String> {
    match key {
        "conductor" => Some(conductor::measured_tables_text()),
        "htsg" => Some(
            lustre_core::color::ior::catalogue()
                .iter()
                .map(|l| format!("      {l}\n"))
                .fold(
                    "    Measured tables (material = NAME):\n".to_string(),
                    |a, l| a + &l,
                ),
        ),
        _ => None,
    }
}

/// All scene keys, for "did you mean" messages.
pub fn keys() -> Vec<&'static str> {
    REGISTRY.iter().map(|m| m.key).collect()
}

#[cfg(test)]
mod registry_tests {
    use super::*;
    use crate::conformance::{self, Expect};
    use lustre_core::brdf::{LobeFlags, ParamSet};

    /// The expectation a model's own flags claim.
    fn expect_of(flags: LobeFlags) -> Expect {
        Expect {
            reciprocal: !flags.contains(LobeFlags::NON_RECIPROCAL),
            energy_conserving: !flags.contains(LobeFlags::NOT_ENERGY_CONSERVING),
            chi_square: true,
        }
    }

    #[test]
    fn every_model_builds_from_its_defaults_and_passes_conformance() {
        let mut seen = std::collections::HashSet::new();
        for info in REGISTRY {
            assert!(seen.insert(info.key), "duplicate key {}", info.key);
            assert_eq!(find(info.key).map(|m| m.key), Some(info.key));
            for p in info.params {
                assert!(!p.doc.is_empty(), "{}.{} has no doc", info.key, p.name);
                // The default itself must pass the parameter's own check.
                let v = match p.default {
                    lustre_core::brdf::ParamDefault::Float(v) => {
                        lustre_core::brdf::ParamValue::Float(v)
                    }
                    lustre_core::brdf::ParamDefault::Color(c) => {
                        lustre_core::brdf::ParamValue::Color(c)
                    }
                    lustre_core::brdf::ParamDefault::Bool(b) => {
                        lustre_core::brdf::ParamValue::Bool(b)
                    }
                    lustre_core::brdf::ParamDefault::Text(t) => {
                        lustre_core::brdf::ParamValue::Text(t.to_string())
                    }
                };
                if !matches!(p.kind, lustre_core::brdf::ParamKind::Text) {
                    p.check(&v)
                        .unwrap_or_else(|e| panic!("{}: default refused: {e}", info.key));
                }
            }
            if measured::needs_file(info) {
                continue; // built from generated files in its own tests
            }
            let built = info
                .instantiate(&ParamSet::new())
                .unwrap_or_else(|e| panic!("{}: {e}", info.key));
            let m = built.brdf.as_ref();
            if m.lobes().contains(LobeFlags::TRANSMISSION) {
                // Defined over the whole sphere: the transmission suite's checks instead.
                crate::transmission_tests::check_sphere(m, &lustre_core::brdf::EvalContext::RGB);
                continue;
            }
            let r = conformance::check_report(m, &expect_of(m.lobes()));
            eprintln!(
                "{:<18} defaults: albedo at normal incidence {:.4}, max {:.4}",
                info.key, r.normal_albedo, r.max_albedo
            );
        }
        assert_eq!(keys().len(), REGISTRY.len());
    }

    /// Every dependency names a choice parameter of the same model and values it offers,
    /// and every option of every choice builds from the defaults without reading a
    /// parameter the model does not declare (which `instantiate` refuses).
    #[test]
    fn every_dependency_and_every_choice_is_declared() {
        use lustre_core::brdf::{ParamKind, ParamValue};
        for info in REGISTRY.iter().filter(|i| !measured::needs_file(i)) {
            for p in info.params {
                if let Some(w) = p.active_when {
                    let on = info.param(w.param).unwrap_or_else(|| {
                        panic!("{}.{} depends on undeclared {}", info.key, p.name, w.param)
                    });
                    let ParamKind::Choice(options) = on.kind else {
                        panic!(
                            "{}.{} depends on {}, not a choice",
                            info.key, p.name, w.param
                        );
                    };
                    assert!(w.values.iter().all(|v| options.contains(v)), "{}", p.name);
                }
                if let ParamKind::Choice(options) = p.kind {
                    for o in options {
                        let set = ParamSet::new().with(p.name, ParamValue::Text(o.to_string()));
                        if let Err(e) = info.instantiate(&set) {
                            assert!(
                                !e.message.contains("does not declare"),
                                "{} {} = {o}: {e}",
                                info.key,
                                p.name
                            );
                        }
                    }
                }
            }
        }
    }

    /// A one-lobe material takes its sample's f and pdf from the lobe's sample instead of
    /// evaluating the model again (`Material::sample`). That is exact only because every
    /// model's non-delta sample carries its own eval and pdf at wi: checked bit for bit for
    /// every model, with a weight that is not 1.
    #[test]
    fn a_one_lobe_material_samples_exactly_its_own_eval_and_pdf() {
        use lustre_core::brdf::{Brdf, EvalContext};
        use lustre_core::material::Material;
        use lustre_core::sampling::Rng;
        let ctx = EvalContext::RGB;
        let mut rng = Rng::new(5, 9);
        for info in REGISTRY.iter().filter(|i| !measured::needs_file(i)) {
            let brdf = info.instantiate(&ParamSet::new()).unwrap().brdf;
            let f = brdf.lobes();
            if f.contains(LobeFlags::SPECULAR)
                && !f.contains(LobeFlags::GLOSSY)
                && !f.contains(LobeFlags::DIFFUSE)
            {
                continue; // delta lobes only: no non-delta sample to compare
            }
            let mut material = Material::single("m", info.key, brdf);
            material.lobes[0].weight = 0.7;
            let mut checked = 0;
            for &wo in &conformance::test_directions() {
                for _ in 0..16 {
                    let Some(s) = material.sample(wo, rng.uniform2(), &ctx) else {
                        continue;
                    };
                    if s.is_delta {
                        continue;
                    }
                    let f = material.eval(wo, s.wi, &ctx);
                    let pdf = material.pdf(wo, s.wi, &ctx);
                    assert_eq!(
                        s.f.0.map(f32::to_bits),
                        f.0.map(f32::to_bits),
                        "{}",
                        info.key
                    );
                    assert_eq!(s.pdf.to_bits(), pdf.to_bits(), "{}", info.key);
                    checked += 1;
                }
            }
            assert!(checked > 50, "{}: {checked} samples", info.key);
        }
    }

    #[test]
    fn every_model_is_finite_and_non_negative_in_spectral_mode() {
        use lustre_core::brdf::EvalContext;
        use lustre_core::spectrum::{ColorMode, Wavelengths};
        let ctx = EvalContext {
            mode: ColorMode::Spectral,
            lambdas: Wavelengths([420.0, 510.0, 590.0, 680.0]),
        };
        let dirs = conformance::test_directions();
        for info in REGISTRY.iter().filter(|i| !measured::needs_file(i)) {
            let m = info.instantiate(&ParamSet::new()).unwrap().brdf;
            for &wo in &dirs {
                for &wi in &dirs {
                    let f = m.eval(wo, wi, &ctx);
                    assert!(f.is_finite() && f.min_value() >= 0.0, "{}: {f:?}", info.key);
                }
                let u = lustre_core::math::Vec2::new(0.3, 0.6);
                if let Some(s) = m.sample(wo, u, &ctx) {
                    assert!(
                        s.f.is_finite() && s.pdf.is_finite() && s.pdf > 0.0,
                        "{}",
                        info.key
                    );
                }
            }
        }
    }
}

/// The measured-albedo table of docs/models.md. Its rows, a model and its parameters each,
/// are written once, in the table itself; `albedo_table` measures every row again and
/// prints the table: `cargo test -p lustre-models albedo_table -- --ignored --nocapture`.
#[cfg(test)]
mod albedo_table {
    use crate::conformance::measure_albedo;
    use lustre_core::brdf::{ParamSet, ParamValue};

    /// The table's rows: the model key and the parameters cell, as written.
    fn rows() -> Vec<(String, String)> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/models.md");
        let doc = std::fs::read_to_string(path).expect("docs/models.md");
        let (_, section) = doc
            .split_once("\n## Measured albedo\n")
            .expect("docs/models.md has a Measured albedo section");
        section
            .lines()
            .take_while(|l| !l.starts_with("## "))
            .filter_map(|l| l.strip_prefix("| `"))
            .map(|l| {
                let cells: Vec<&str> = l.split(" | ").collect();
                (cells[0].trim_end_matches('`').into(), cells[1].into())
            })
            .collect()
    }

    /// A parameters cell, `name = value, ...` with each value as [`ParamValue::describe`]
    /// writes it: a number, a colour `[r, g, b]`, a quoted text or a bool.
    fn parse(cell: &str) -> ParamSet {
        let mut set = ParamSet::new();
        let mut rest = cell;
        while !rest.is_empty() {
            let (name, after) = rest.split_once(" = ").unwrap_or_else(|| panic!("{cell}"));
            let end = match after.strip_prefix('[') {
                Some(colour) => colour.find(']').unwrap_or_else(|| panic!("{cell}")) + 2,
                None => after.find(", ").unwrap_or(after.len()),
            };
            set.set(name, value(&after[..end]));
            rest = after[end..].trim_start_matches(", ");
        }
        set
    }

    fn value(text: &str) -> ParamValue {
        let number = |t: &str| t.parse().unwrap_or_else(|_| panic!("not a number: {t}"));
        if let Some(t) = text.strip_prefix('"') {
            ParamValue::Text(t.trim_end_matches('"').into())
        } else if let Some(c) = text.strip_prefix('[') {
            let c: Vec<f64> = c.trim_end_matches(']').split(", ").map(number).collect();
            ParamValue::Color([c[0], c[1], c[2]])
        } else if let Ok(b) = text.parse::<bool>() {
            ParamValue::Bool(b)
        } else {
            ParamValue::Float(number(text))
        }
    }

    fn describe(set: &ParamSet) -> String {
        let desc: Vec<String> = set
            .values
            .iter()
            .map(|(n, v)| format!("{n} = {}", v.describe()))
            .collect();
        desc.join(", ")
    }

    /// Every row names a model and parameters it declares, and reads back as written.
    #[test]
    fn every_albedo_table_row_builds() {
        let rows = rows();
        assert!(rows.len() > 20, "{} rows", rows.len());
        for (key, cell) in rows {
            let info = crate::find(&key).unwrap_or_else(|| panic!("no model {key}"));
            let set = parse(&cell);
            assert_eq!(describe(&set), cell);
            info.instantiate(&set)
                .unwrap_or_else(|e| panic!("{key} {cell}: {e}"));
        }
    }

    #[test]
    #[ignore]
    fn albedo_table() {
        println!("| model | parameters | albedo at normal incidence | max albedo | at theta_o |");
        println!("|---|---|---|---|---|");
        for (key, cell) in rows() {
            let p = parse(&cell);
            let b = crate::find(&key).unwrap().instantiate(&p).unwrap();
            let r = measure_albedo(b.brdf.as_ref());
            println!(
                "| `{key}` | {} | {:.4} | {:.4} | {:.0} deg |",
                describe(&p),
                r.normal_albedo,
                r.max_albedo,
                r.worst_wo.z.clamp(-1.0, 1.0).acos().to_degrees()
            );
        }
    }
}
