//! The parameter reference of docs/models.md, rendered from the registry: one section per
//! model with its title, summary, citation, lobe flags with the defaults and the table of
//! [`lustre_core::schema::markdown_table`]. A test compares it with the committed file;
//! `LUSTRE_BLESS=1 cargo test -p lustre-models parameter_docs` rewrites the file's
//! generated part.

use lustre_core::brdf::{LobeFlags, ModelInfo, ParamSet};
use lustre_core::schema::markdown_table;

/// The line that opens the generated part of docs/models.md.
pub const BEGIN: &str =
    "<!-- generated from the registry: LUSTRE_BLESS=1 cargo test -p lustre-models parameter_docs -->";
/// The line that closes it.
pub const END: &str = "<!-- end of the generated part -->";

const FLAG_NAMES: [(LobeFlags, &str); 6] = [
    (LobeFlags::DIFFUSE, "diffuse"),
    (LobeFlags::GLOSSY, "glossy"),
    (LobeFlags::SPECULAR, "specular"),
    (LobeFlags::ANISOTROPIC, "anisotropic"),
    (LobeFlags::NON_RECIPROCAL, "non-reciprocal"),
    (LobeFlags::NOT_ENERGY_CONSERVING, "not energy conserving"),
];

/// One model's section.
pub fn model_section(info: &ModelInfo) -> String {
    // A measured table's lobes are those of whatever file it reads.
    let lobes = if crate::measured::needs_file(info) {
        Some(LobeFlags::DIFFUSE | LobeFlags::GLOSSY)
    } else {
        info.instantiate(&ParamSet::new())
            .ok()
            .map(|b| b.brdf.lobes())
    };
    let flags = match lobes {
        Some(l) => FLAG_NAMES
            .iter()
            .filter(|(f, _)| l.contains(*f))
            .map(|(_, n)| *n)
            .collect::<Vec<_>>()
            .join(", "),
        None => "(its defaults do not build)".into(),
    };
    format!(
        "### `{}` — {}\n\n{}\n\n*Citation.* {}\n\n*Flags with the defaults:* {}\n\n{}",
        info.key,
        info.title,
        info.summary,
        info.citation,
        flags,
        markdown_table(info.params)
    )
}

/// The generated part of docs/models.md, between [`BEGIN`] and [`END`] inclusive.
pub fn parameters_markdown() -> String {
    let mut s = format!("{BEGIN}\n\n");
    for info in crate::REGISTRY {
        s += &model_section(info);
        s.push('\n');
    }
    s + END
}

/// `doc` with its generated part replaced by [`parameters_markdown`]; None when the markers
/// are missing.
pub fn regenerate(doc: &str) -> Option<String> {
    let a = doc.find(BEGIN)?;
    let b = doc[a..].find(END)? + a + END.len();
    Some(format!(
        "{}{}{}",
        &doc[..a],
        parameters_markdown(),
        &doc[b..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/models.md's parameter tables are exactly what the registry declares.
    #[test]
    fn parameter_docs_match_the_registry() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/models.md");
        let doc = std::fs::read_to_string(path).expect("docs/models.md");
        let fresh = regenerate(&doc).expect("docs/models.md lacks the generated-part markers");
        if std::env::var_os("LUSTRE_BLESS").is_some() {
            std::fs::write(path, &fresh).expect("write docs/models.md");
            return;
        }
        assert!(
            fresh == doc,
            "docs/models.md differs from the registry's parameters; regenerate it with \
             LUSTRE_BLESS=1 cargo test -p lustre-models parameter_docs"
        );
    }

    #[test]
    fn every_parameter_has_a_row_in_the_generated_part() {
        let md = parameters_markdown();
        for info in crate::REGISTRY {
            for p in info.params {
                assert!(
                    md.contains(&format!("| `{}` |", p.name)),
                    "{}.{}",
                    info.key,
                    p.name
                );
            }
        }
    }
}
