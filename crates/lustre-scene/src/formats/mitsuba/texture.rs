//! Mitsuba 3 textures as Lustre texture tables (docs/textures.md): `bitmap` (`filename`,
//! `filter_type`, `wrap_mode`, `raw`, `to_uv`) and `checkerboard` (`color0`, `color1`,
//! `to_uv`), nested in a BSDF parameter or defined at the top level with an `id` and
//! named by `<ref id="..." name="reflectance"/>`.
//!
//! UVs. Mitsuba reads an image with v = 0 at its top row and flips the v of an OBJ mesh
//! (its `flip_tex_coords`, on by default); Lustre reads v = 0 at the bottom row and keeps
//! an OBJ's v. Lustre's (u, v) is therefore Mitsuba's F(u, v) = (u, 1 - v), and a texture
//! Mitsuba evaluates at T(uv) (its `to_uv`, and for the checkerboard the two cells per
//! unit of its definition) is written as the Lustre transform that gives the same texel:
//! F T F for an image, T F for the checkerboard, each a rotation, a scale (possibly
//! negative) and an offset. A `to_uv` that shears is refused.
//!
//! The checkerboard: Mitsuba's `color0` where the fractional parts of u and v are both
//! above or both below one half (Mitsuba 3 source, `src/textures/checkerboard.cpp`), which
//! is Lustre's checker `a` on the cells floor(2u) + floor(2v) even.

use super::props::{Props, Src, Value};
use super::Importer;
use crate::limits::echo;
use glam::{DMat2, DMat4, DVec2};
use roxmltree::Node;

impl Importer {
    /// A BSDF parameter as TOML: the constant (`default` when absent) or the texture that
    /// drives it. `is_color` picks `[r, g, b]` or a number for constants.
    pub(super) fn param_or_texture(
        &mut self,
        src: Src,
        props: &Props,
        name: &str,
        default: [f64; 3],
        is_color: bool,
    ) -> Result<String, String> {
        let constant = |v: [f64; 3]| {
            if is_color {
                format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
            } else {
                format!("{:?}", v[0])
            }
        };
        match props.get(name) {
            Some((_, Value::Texture, node)) => self.texture(src, *node),
            Some((_, Value::TextureRef(id), node)) => {
                self.textures.get(id).cloned().ok_or_else(|| {
                    src.err(
                        *node,
                        format!(
                            "no texture with id \"{}\" is defined before this reference",
                            echo(id)
                        ),
                    )
                })
            }
            _ if is_color => Ok(constant(props.color(
                src,
                name,
                default,
                &mut self.warnings,
            )?)),
            _ => Ok(constant([props.float(src, name, default[0])?; 3])),
        }
    }

    /// A top-level `<texture id="...">`, kept for the `<ref>`s that follow it.
    pub(super) fn top_level_texture(&mut self, src: Src, node: Node) -> Result<(), String> {
        let id = self
            .attr(src, node, "id")?
            .ok_or_else(|| src.err(node, "a top-level texture needs an \"id\""))?;
        let table = self.texture(src, node)?;
        self.textures.insert(id, table);
        Ok(())
    }

    /// A `<texture>` element as a Lustre texture table.
    pub(super) fn texture(&mut self, src: Src, node: Node) -> Result<String, String> {
        let kind = self.kind(src, node)?;
        let props = Props::read(src, node, &self.defaults)?;
        let to_uv = props.transform(src, "to_uv")?.unwrap_or(DMat4::IDENTITY);
        let (m, t) = (
            DMat2::from_cols(
                to_uv.x_axis.truncate().truncate(),
                to_uv.y_axis.truncate().truncate(),
            ),
            to_uv.w_axis.truncate().truncate(),
        );
        let flip = DMat2::from_diagonal(DVec2::new(1.0, -1.0));
        let e = DVec2::new(0.0, 1.0);
        let table = match kind.as_str() {
            "bitmap" => {
                let file = props
                    .text(src, "filename")?
                    .ok_or_else(|| src.err(node, "a bitmap needs a <string name=\"filename\">"))?;
                let path = self.base.join(&file);
                let path = src.readable(node, &path)?;
                let raw = match props.get("raw") {
                    None => false,
                    Some((_, Value::Boolean(b), _)) => *b,
                    Some((_, _, n)) => return Err(src.err(*n, "raw must be a <boolean>")),
                };
                let wrap = match props.text(src, "wrap_mode")?.as_deref() {
                    None | Some("repeat") => "repeat",
                    Some("mirror") => "mirror",
                    Some("clamp") => "clamp",
                    Some(other) => {
                        return Err(src.err(
                            node,
                            format!("wrap_mode \"{}\" (repeat, mirror or clamp)", echo(other)),
                        ))
                    }
                };
                match props.text(src, "filter_type")?.as_deref() {
                    None | Some("bilinear") => {}
                    Some("nearest") => self.warnings.push(format!(
                        "{}: bitmap: filter_type \"nearest\" is drawn bilinear (Lustre filters texels linearly)",
                        src.at(node)
                    )),
                    Some(other) => {
                        return Err(src.err(
                            node,
                            format!("filter_type \"{}\" (bilinear or nearest)", echo(other)),
                        ))
                    }
                }
                // Mitsuba's bitmap has no mip-maps: Lustre's bilinear is the same lookup.
                let (scale, offset, degrees) = similarity(flip * m * flip, flip * (m * e) + flip * t + e)
                    .ok_or_else(|| src.err(node, "to_uv shears the texture (only rotation, scale and translation map onto Lustre's UV transform)"))?;
                format!(
                    "{{ image = {}, encoding = \"{}\", wrap = \"{wrap}\", filter = \"bilinear\"{} }}",
                    super::text::quote(&path.display().to_string()),
                    if raw { "linear" } else { "srgb" },
                    transform_fields(scale, offset, degrees)
                )
            }
            "checkerboard" => {
                let a = self.param_or_texture(src, &props, "color0", [0.4; 3], true)?;
                let b = self.param_or_texture(src, &props, "color1", [0.2; 3], true)?;
                let (scale, offset, degrees) = similarity(2.0 * m * flip, 2.0 * (m * e + t))
                    .ok_or_else(|| src.err(node, "to_uv shears the texture (only rotation, scale and translation map onto Lustre's UV transform)"))?;
                format!(
                    "{{ texture = \"checker\", a = {a}, b = {b}{} }}",
                    transform_fields(scale, offset, degrees)
                )
            }
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "unknown or unsupported texture \"{}\" (Lustre reads bitmap, checkerboard)",
                        echo(other)
                    ),
                ))
            }
        };
        self.note_unread(src, node, &props, &kind);
        Ok(table)
    }
}

/// `uv' = A uv + b` as Lustre's UV transform `R(rotation) (scale * uv) + offset`: scale,
/// offset and rotation in degrees; None when A is not a rotation times a diagonal.
fn similarity(a: DMat2, b: DVec2) -> Option<([f64; 2], [f64; 2], f64)> {
    let theta = a.x_axis.y.atan2(a.x_axis.x);
    let (sin, cos) = theta.sin_cos();
    let su = a.x_axis.length();
    let sv = -a.y_axis.x * sin + a.y_axis.y * cos;
    let residual = (a.y_axis.x + sin * sv).abs() + (a.y_axis.y - cos * sv).abs();
    let size = a.x_axis.length() + a.y_axis.length();
    if !(su > 0.0) || sv == 0.0 || residual > 1e-9 * size || !b.is_finite() {
        return None;
    }
    Some(([su, sv], [b.x, b.y], theta.to_degrees()))
}

/// The `scale`, `offset` and `rotation_deg` fields of a texture table (none when identity).
fn transform_fields(scale: [f64; 2], offset: [f64; 2], degrees: f64) -> String {
    let mut s = String::new();
    if scale != [1.0, 1.0] {
        s.push_str(&format!(", scale = [{:?}, {:?}]", scale[0], scale[1]));
    }
    if offset != [0.0, 0.0] {
        s.push_str(&format!(", offset = [{:?}, {:?}]", offset[0], offset[1]));
    }
    if degrees != 0.0 {
        s.push_str(&format!(", rotation_deg = {degrees:?}"));
    }
    s
}
