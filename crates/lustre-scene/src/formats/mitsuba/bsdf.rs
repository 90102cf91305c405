//! Mitsuba BSDF elements as Lustre materials: `diffuse`, `conductor`/`roughconductor`,
//! `plastic`/`roughplastic`, the dielectrics and `twosided` (the table in
//! `docs/formats.md` says what maps to what); `normalmap` and `bumpmap` are in relief.rs.

use super::iors::MITSUBA_IORS;
use super::props::{Props, Src, Value};
use super::{Importer, BSDFS, MAX_NESTING};
use crate::formats::scene_text as text;
use crate::limits::echo;
use roxmltree::Node;
use std::fmt::Write;

impl Importer {
    /// A BSDF element (or a `<ref>` to one) as a scene material's name.
    pub(super) fn bsdf(&mut self, src: Src, node: Node) -> Result<String, String> {
        if node.tag_name().name() == "ref" {
            let id = self
                .attr(src, node, "id")?
                .ok_or_else(|| src.err(node, "needs an \"id\""))?;
            return self.bsdfs.get(&id).cloned().ok_or_else(|| {
                src.err(
                    node,
                    format!(
                        "no BSDF with id \"{}\" is defined before this reference",
                        echo(&id)
                    ),
                )
            });
        }
        if node.ancestors().count() > MAX_NESTING {
            return Err(src.err(
                node,
                format!("BSDFs nested deeper than {MAX_NESTING} levels"),
            ));
        }
        let kind = self.kind(src, node)?;
        if kind == "twosided" {
            // Lustre shades both sides of every surface, so the wrapper adds nothing.
            let inner = node
                .children()
                .find(|n| n.is_element() && matches!(n.tag_name().name(), "bsdf" | "ref"))
                .ok_or_else(|| src.err(node, "a twosided BSDF needs a nested <bsdf>"))?;
            let name = self.bsdf(src, inner)?;
            if let Some(id) = self.attr(src, node, "id")? {
                self.bsdfs.insert(id, name.clone());
            }
            return Ok(name);
        }
        if kind == "normalmap" || kind == "bumpmap" {
            return self.relief_adapter(src, node, &kind);
        }
        let props = Props::read(src, node, &self.defaults)?;
        self.material_count += 1;
        let wanted = self
            .attr(src, node, "id")?
            .unwrap_or_else(|| format!("bsdf {}", self.material_count));
        let name = self.names.take(&wanted);
        let mut body = String::new();
        let c = |v: [f64; 3]| format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2]);
        match kind.as_str() {
            "diffuse" => {
                let rho = self.param_or_texture(src, &props, "reflectance", [0.5; 3], true)?;
                let _ = write!(body, "model = \"lambert\"\ncolor = {rho}\n");
            }
            "conductor" | "roughconductor" => {
                body.push_str("model = \"conductor\"\n");
                match (props.get("eta").is_some(), props.text(src, "material")?) {
                    (true, _) => {
                        let eta = props.color(src, "eta", [0.2; 3], &mut self.warnings)?;
                        let k = props.color(src, "k", [3.0; 3], &mut self.warnings)?;
                        let _ = write!(body, "eta = {}\nk = {}\n", c(eta), c(k));
                    }
                    (false, Some(m)) if m != "none" => {
                        let _ = writeln!(body, "material = {}", text::quote(&m));
                    }
                    _ => {
                        self.warnings.push(format!(
                            "{}: conductor \"none\" (a perfect mirror) is approximated by eta = 0.01, k = 20 (reflectance 0.9999)",
                            src.at(node)
                        ));
                        let _ = write!(body, "eta = [0.01, 0.01, 0.01]\nk = [20.0, 20.0, 20.0]\n");
                    }
                }
                self.roughness(src, &props, &kind, &mut body)?;
                if props.get("specular_reflectance").is_some() {
                    self.warnings.push(format!(
                        "{}: conductor: specular_reflectance is not applied",
                        src.at(node)
                    ));
                }
            }
            "plastic" | "roughplastic" => {
                let rho =
                    self.param_or_texture(src, &props, "diffuse_reflectance", [0.5; 3], true)?;
                let int_ior = props.float(src, "int_ior", 1.49)?;
                let ext_ior = props.float(src, "ext_ior", 1.000277)?;
                let _ = write!(
                    body,
                    "model = \"plastic\"\ncolor = {rho}\nior = {:?}\n",
                    int_ior / ext_ior
                );
                self.roughness(src, &props, &kind, &mut body)?;
                for unread in ["specular_reflectance", "nonlinear"] {
                    if props.get(unread).is_some() {
                        self.warnings
                            .push(format!("{}: {kind}: {unread} is not applied", src.at(node)));
                    }
                }
                self.warnings.push(format!(
                    "{}: {kind} \"{}\": Lustre's plastic body is the energy-coupled diffuse of Kelemen and \
                     Szirmay-Kalos, not Mitsuba's internal-scattering body term (docs/formats.md); \
                     the highlight is the same, the body differs slightly in brightness",
                    src.at(node),
                    echo(&name)
                ));
            }
            "dielectric" | "roughdielectric" | "thindielectric" => {
                let int_ior = self.named_ior(src, &props, "int_ior", 1.5046)?;
                let ext_ior = self.named_ior(src, &props, "ext_ior", 1.000277)?;
                let model = match kind.as_str() {
                    "dielectric" => "dielectric",
                    "roughdielectric" => "rough_dielectric",
                    _ => "thin_dielectric",
                };
                let _ = write!(
                    body,
                    "model = \"{model}\"\nior = {int_ior:?}\next_ior = {ext_ior:?}\n"
                );
                if kind == "roughdielectric" {
                    let mut rough = String::new();
                    self.roughness(src, &props, &kind, &mut rough)?;
                    body.push_str(&rough);
                }
                for unread in ["specular_reflectance", "specular_transmittance"] {
                    if props.get(unread).is_some() {
                        self.warnings
                            .push(format!("{}: {kind}: {unread} is not applied", src.at(node)));
                    }
                }
            }
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "unknown or unsupported BSDF \"{}\" (Lustre reads {BSDFS})",
                        echo(other)
                    ),
                ))
            }
        }
        self.note_unread(src, node, &props, &kind);
        self.add_material(src, node, name, body)
    }

    /// Writes a material and keeps its body, so that an adapter (relief.rs) can wrap it.
    pub(super) fn add_material(
        &mut self,
        src: Src,
        node: Node,
        name: String,
        body: String,
    ) -> Result<String, String> {
        let _ = write!(
            self.materials,
            "\n[[material]]\nname = {}\n{body}",
            text::quote(&name)
        );
        self.material_bodies.insert(name.clone(), body);
        if let Some(id) = self.attr(src, node, "id")? {
            self.bsdfs.insert(id, name.clone());
        }
        Ok(name)
    }

    /// `alpha` (or `alpha_u`/`alpha_v`) and `distribution` of a rough BSDF; 0 for a smooth one.
    fn roughness(
        &mut self,
        src: Src,
        props: &Props,
        kind: &str,
        body: &mut String,
    ) -> Result<(), String> {
        if !kind.starts_with("rough") {
            body.push_str("alpha = 0.0\n");
            return Ok(());
        }
        let distribution = props
            .text(src, "distribution")?
            .unwrap_or_else(|| "beckmann".into());
        if !matches!(distribution.as_str(), "beckmann" | "ggx") {
            return Err(format!(
                "{kind}: distribution \"{}\" (beckmann or ggx)",
                echo(&distribution)
            ));
        }
        let _ = writeln!(body, "distribution = \"{distribution}\"");
        if props.get("alpha_u").is_some() || props.get("alpha_v").is_some() {
            let alpha_u = self.param_or_texture(src, props, "alpha_u", [0.1; 3], false)?;
            let alpha_v = self.param_or_texture(src, props, "alpha_v", [0.1; 3], false)?;
            let _ = write!(body, "alpha_x = {alpha_u}\nalpha_y = {alpha_v}\n");
        } else {
            let alpha = self.param_or_texture(src, props, "alpha", [0.1; 3], false)?;
            let _ = writeln!(body, "alpha = {alpha}");
        }
        Ok(())
    }

    /// An index of refraction given as a number or by one of Mitsuba's names (its table of
    /// constant indices: Mitsuba 3 documentation, "Dielectric"), so that an imported glass
    /// has the index Mitsuba renders it with.
    fn named_ior(
        &mut self,
        src: Src,
        props: &Props,
        name: &str,
        default: f64,
    ) -> Result<f64, String> {
        let Some((_, value, node)) = props.get(name) else {
            return Ok(default);
        };
        let eta = match value {
            Value::Float(x) => *x,
            Value::Integer(x) => *x as f64,
            Value::Text(t) => MITSUBA_IORS
                .iter()
                .find(|(n, _)| *n == t.as_str())
                .map(|&(_, v)| v)
                .ok_or_else(|| {
                    let names: Vec<&str> = MITSUBA_IORS.iter().map(|(n, _)| *n).collect();
                    src.err(
                        *node,
                        format!(
                            "{name}: unknown material \"{}\" (known: {})",
                            echo(t),
                            names.join(", ")
                        ),
                    )
                })?,
            _ => return Err(src.err(*node, format!("{name} must be a number or a material name"))),
        };
        if !(eta > 0.0) || !eta.is_finite() {
            return Err(src.err(
                *node,
                format!("{name} must be a positive number, not {eta}"),
            ));
        }
        Ok(eta)
    }
}
