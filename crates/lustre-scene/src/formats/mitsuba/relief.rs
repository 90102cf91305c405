//! Mitsuba 3's `normalmap` and `bumpmap` BSDF adapters as Lustre's `normal_map` and `bump`
//! (docs/textures.md, "Normal and bump maps"): the nested BSDF's material with the map
//! added to it.
//!
//! `normalmap` (Mitsuba 3 documentation, "Normal map BSDF"): the texture named `normalmap`
//! holds (n + 1) / 2 in the shading frame whose first axis is dp/du projected onto the
//! tangent plane and whose second is n x s. Lustre's `"opengl"` convention reads green
//! along B = N x T for UVs that are not mirrored, T the MikkTSpace tangent (dp/du on a
//! plane), so it is the same frame; Mitsuba's frame has no handedness sign, so on a mirrored
//! UV island the two differ in green. The image is decoded as the bitmap's `raw` says, as
//! Mitsuba decodes it (a normal map is meant to be `raw`; a warning says when it is not).
//!
//! `bumpmap` (Mitsuba 3 documentation, "Bump map BSDF adapter"): the one nested texture is
//! a height field h and `scale` (newer versions: `strength`) multiplies its gradient; the
//! shading normal is dp'/du x dp'/dv with dp'/du = dp/du + scale dh/du n. That is Lustre's
//! bump with `height` = scale (Lustre's dp'/du = dp/du + height dh/du N). Lustre's v is
//! Mitsuba's 1 - v (texture.rs): dh/dv and dp/dv both change sign, so the normal is the
//! same. Mitsuba takes the gradient of the texture's luminance, Lustre its red channel: the
//! same on grey height maps.
//!
//! Lustre gives a material one map, on the whole material: an adapter inside another is
//! refused, and the nested BSDF's material is written once more with the map (a nested BSDF
//! without an `id` is not written on its own).

use super::props::{Props, Src, Value};
use super::Importer;
use crate::limits::echo;
use roxmltree::Node;

impl Importer {
    /// A `normalmap` or `bumpmap` element as the name of the material it makes.
    pub(super) fn relief_adapter(
        &mut self,
        src: Src,
        node: Node,
        kind: &str,
    ) -> Result<String, String> {
        // A `<ref>` names the nested BSDF when it has no property name or its id is a BSDF's.
        let names_a_bsdf = |n: &Node| match n.tag_name().name() {
            "bsdf" => true,
            "ref" => {
                n.attribute("name").is_none()
                    || n.attribute("id")
                        .is_some_and(|id| self.bsdfs.contains_key(id))
            }
            _ => false,
        };
        let nested: Vec<Node> = node
            .children()
            .filter(|n| n.is_element() && names_a_bsdf(n))
            .collect();
        let inner = match nested.as_slice() {
            [one] => *one,
            [] => return Err(src.err(node, format!("a {kind} BSDF needs a nested <bsdf>"))),
            [_, second, ..] => {
                return Err(src.err(
                    *second,
                    format!("a {kind} BSDF takes one nested <bsdf>, not several"),
                ))
            }
        };
        let props = Props::read(src, node, &self.defaults)?;
        if let Some(name) = inner.attribute("name") {
            // A named `<ref>` to the BSDF is read as a property too: it is used.
            let _ = props.get(name);
        }
        let relief = if kind == "normalmap" {
            let table = self.relief_texture(src, node, &props, "normalmap")?;
            if raw_is_off(&props, "normalmap") {
                self.warnings.push(format!(
                    "{}: normalmap: its bitmap is not raw, so it is decoded from sRGB (as Mitsuba decodes it); a normal map is usually given <boolean name=\"raw\" value=\"true\"/>",
                    src.at(node)
                ));
            }
            format!(
                "normal_map = {}",
                with_fields(&table, "convention = \"opengl\"")
            )
        } else {
            let name = props
                .values
                .iter()
                .find(|(_, v, _)| match v {
                    Value::Texture => true,
                    Value::TextureRef(id) => !self.bsdfs.contains_key(id),
                    _ => false,
                })
                .map(|(n, _, _)| n.clone())
                .ok_or_else(|| src.err(node, "a bumpmap BSDF needs a nested <texture>"))?;
            let table = self.relief_texture(src, node, &props, &name)?;
            let scale = match (
                props.get("scale").is_some(),
                props.get("strength").is_some(),
            ) {
                (true, true) => {
                    return Err(src.err(node, "give either \"scale\" or \"strength\", not both"))
                }
                (false, true) => props.float(src, "strength", 1.0)?,
                _ => props.float(src, "scale", 1.0)?,
            };
            format!(
                "bump = {}",
                with_fields(&table, &format!("height = {scale:?}"))
            )
        };
        let before = (self.materials.len(), self.bsdfs.len());
        let inner_name = self.bsdf(src, inner)?;
        let body = self
            .material_bodies
            .get(&inner_name)
            .cloned()
            .ok_or_else(|| {
                src.err(
                    inner,
                    format!(
                        "the nested BSDF \"{}\" has no material to wrap",
                        echo(&inner_name)
                    ),
                )
            })?;
        if body.contains("\nnormal_map = ") || body.contains("\nbump = ") {
            return Err(src.err(
                node,
                format!(
                    "a {kind} around a BSDF that has a normal or bump map already: a Lustre material takes one map"
                ),
            ));
        }
        // A nested BSDF that nothing else can name is written only inside the adapter.
        if inner.tag_name().name() == "bsdf" && self.bsdfs.len() == before.1 {
            self.materials.truncate(before.0);
            self.material_bodies.remove(&inner_name);
        }
        self.note_unread(src, node, &props, kind);
        self.material_count += 1;
        let wanted = self
            .attr(src, node, "id")?
            .unwrap_or_else(|| format!("bsdf {}", self.material_count));
        let name = self.names.take(&wanted);
        self.add_material(src, node, name, format!("{body}{relief}\n"))
    }

    /// The adapter's texture `wanted` (nested or a `<ref>` to a top-level one) as a Lustre
    /// texture table.
    fn relief_texture(
        &mut self,
        src: Src,
        node: Node,
        props: &Props,
        wanted: &str,
    ) -> Result<String, String> {
        match props.get(wanted) {
            Some((_, Value::Texture, n)) => self.texture(src, *n),
            Some((_, Value::TextureRef(id), n)) => {
                self.textures.get(id).cloned().ok_or_else(|| {
                    src.err(
                        *n,
                        format!(
                            "no texture with id \"{}\" is defined before this reference",
                            echo(id)
                        ),
                    )
                })
            }
            Some((_, _, n)) => Err(src.err(*n, format!("\"{wanted}\" must be a <texture>"))),
            None => Err(src.err(
                node,
                format!("needs a <texture name=\"{wanted}\"> (the map)"),
            )),
        }
    }
}

/// Whether the nested bitmap `name` says `raw = false` or nothing (Mitsuba's default).
fn raw_is_off(props: &Props, name: &str) -> bool {
    let Some((_, Value::Texture, tex)) = props.get(name) else {
        return false;
    };
    if tex.attribute("type") != Some("bitmap") {
        return false;
    }
    !tex.children().any(|c| {
        c.is_element()
            && c.tag_name().name() == "boolean"
            && c.attribute("name") == Some("raw")
            && c.attribute("value") == Some("true")
    })
}

/// A texture table `{ ... }` with more fields added inside its braces.
fn with_fields(table: &str, fields: &str) -> String {
    let inner = table
        .trim()
        .trim_start_matches('{')
        .trim_end_matches('}')
        .trim();
    format!("{{ {inner}, {fields} }}")
}
