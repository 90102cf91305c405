//! glTF material textures written as Lustre texture tables (docs/textures.md), so that the
//! scene loader checks and loads them like any other texture.
//!
//! - `baseColorTexture`: the image read as sRGB, times `baseColorFactor` (rgb), on
//!   `base_color`; `metallicRoughnessTexture`: linear, its blue channel times
//!   `metallicFactor` on `metallic` and its green channel times `roughnessFactor` on
//!   `roughness` (glTF 2.0 specification, 3.9.2 "Metallic-Roughness Material").
//! - `normalTexture`: Lustre's `normal_map` (linear, `strength` = its `scale`, OpenGL
//!   convention; see [`normal_map_table`]).
//! - `texCoord` (or `KHR_texture_transform`'s) picks the UV set the primitive's mesh keeps.
//! - Samplers: `REPEAT`, `CLAMP_TO_EDGE`, `MIRRORED_REPEAT` onto `repeat`, `clamp`,
//!   `mirror`; a minification filter with mip-maps (or none given) onto `trilinear`, one
//!   without onto `bilinear`. `NEAREST` has no Lustre counterpart: it is filtered
//!   linearly, with a warning, as is a `wrapT` that differs from `wrapS`.
//! - glTF puts v = 0 at the image's top row, Lustre at its bottom row: the mesh's UVs are
//!   stored as (u, 1 - v), and a `KHR_texture_transform` T is conjugated by that flip F,
//!   F T F, which is again a scale, a rotation and an offset (see [`uv_transform`]).
//! - Images come from files beside the `.gltf`, from `data:` URIs and from buffer views
//!   (`.glb`); all are carried in memory under a scene-relative file name, and `lustre
//!   convert` writes them beside the scene. PNG is read; JPEG is refused by name, since
//!   Lustre's image reader is built without a JPEG decoder.

use super::gltf_buffers::decode_data_uri;
use super::scene_text as text;
use crate::limits::echo;
use gltf::texture::{MagFilter, MinFilter, WrappingMode};
use std::collections::HashMap;

/// The texture slots Lustre applies, for a material: (slot name, texture, the UV set it
/// reads).
pub(super) fn applied_slots<'a>(
    m: &gltf::Material<'a>,
) -> Vec<(&'static str, gltf::texture::Texture<'a>, u32)> {
    let pbr = m.pbr_metallic_roughness();
    let mut slots: Vec<_> = [
        ("baseColorTexture", pbr.base_color_texture()),
        ("metallicRoughnessTexture", pbr.metallic_roughness_texture()),
    ]
    .into_iter()
    .filter_map(|(slot, info)| info.map(|i| (slot, i.texture(), tex_coord(&i))))
    .collect();
    if let Some(n) = m.normal_texture() {
        slots.push(("normalTexture", n.texture(), n.tex_coord()));
    }
    slots
}

/// The UV set a texture reads: `KHR_texture_transform`'s `texCoord` overrides the info's.
pub(super) fn tex_coord(info: &gltf::texture::Info) -> u32 {
    info.texture_transform()
        .and_then(|t| t.tex_coord())
        .unwrap_or(info.tex_coord())
}

/// The UV set a primitive's mesh keeps for its material's textures (0 without textures),
/// and a warning when the textures name different sets (the mesh holds one).
pub(super) fn uv_set(m: &gltf::Material, file: &str) -> (u32, Option<String>) {
    let slots = applied_slots(m);
    let Some((first_slot, _, first)) = slots.first() else {
        return (0, None);
    };
    let set = *first;
    let differing: Vec<String> = slots
        .iter()
        .filter(|(_, _, s)| *s != set)
        .map(|(slot, _, s)| format!("{slot} (TEXCOORD_{s})"))
        .collect();
    let warning = (!differing.is_empty()).then(|| {
        format!(
            "{file}: material \"{}\": its textures read different UV sets; a Lustre mesh has \
             one, so all read TEXCOORD_{set} (that of {first_slot}), not {}",
            echo(m.name().unwrap_or("?")),
            differing.join(", ")
        )
    });
    (set, warning)
}

/// The images of a file's applied textures, read and checked once each, by image index:
/// the file name the scene text gives each one, and its bytes.
#[derive(Default)]
pub(super) struct Images {
    pub names: HashMap<usize, String>,
    pub files: Vec<(String, Vec<u8>)>,
}

impl Images {
    /// Read every image an applied texture of `doc` uses. `buffer` gives a buffer's bytes
    /// and `read_uri` a file's, relative to the glTF file.
    pub(super) fn read(
        doc: &gltf::Document,
        name: &str,
        stem: &str,
        buffers: &[(Vec<u8>, super::gltf_buffers::BufferOrigin)],
        read_uri: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    ) -> Result<Images, String> {
        let mut out = Images::default();
        for m in doc.materials() {
            for (slot, texture, _) in applied_slots(&m) {
                let image = texture.source();
                let index = image.index();
                if out.names.contains_key(&index) {
                    continue;
                }
                let what = format!(
                    "{name}: material \"{}\" {slot}: image {index}",
                    echo(m.name().unwrap_or("?"))
                );
                let bytes = match image.source() {
                    gltf::image::Source::Uri { uri, .. } => match uri.strip_prefix("data:") {
                        Some(data) => decode_data_uri(data).map_err(|e| format!("{what}: {e}"))?,
                        None => read_uri(uri).map_err(|e| format!("{what}: {e}"))?,
                    },
                    gltf::image::Source::View { view, .. } => {
                        let (data, origin) = &buffers[view.buffer().index()];
                        let end = view.offset().checked_add(view.length());
                        match end {
                            Some(end) if end <= data.len() => data[view.offset()..end].to_vec(),
                            _ => {
                                return Err(format!(
                                "{what}: buffer view {} reads past the end of its buffer ({}, {} bytes)",
                                view.index(),
                                origin.describe(),
                                data.len()
                            ))
                            }
                        }
                    }
                };
                if bytes.len() as u64 > lustre_core::texture::image_file::MAX_TEXTURE_FILE_BYTES {
                    return Err(format!(
                        "{what}: {} bytes, more than the texture limit of {} bytes (docs/limits.md)",
                        bytes.len(),
                        lustre_core::texture::image_file::MAX_TEXTURE_FILE_BYTES
                    ));
                }
                if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
                    return Err(format!(
                        "{what}: a JPEG image; Lustre reads PNG textures only (its image reader \
                         is built without JPEG): convert the image to PNG"
                    ));
                }
                if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
                    return Err(format!(
                        "{what}: not a PNG image (Lustre reads PNG textures from glTF files)"
                    ));
                }
                let file = format!("{stem}.image{index}.png");
                out.names.insert(index, file.clone());
                out.files.push((file, bytes));
            }
        }
        Ok(out)
    }
}

/// One texture as an inline Lustre texture table: the image with its encoding, channel,
/// sampler and UV transform, scaled by `factor` (a number or a colour, as TOML).
pub(super) fn texture_table(
    info: &gltf::texture::Info,
    images: &Images,
    encoding: &str,
    channel: Option<u8>,
    factor: &str,
    warnings: &mut Vec<String>,
    what: &str,
) -> String {
    let image = image_table(
        &info.texture(),
        info.texture_transform(),
        images,
        encoding,
        channel,
        warnings,
        what,
    );
    format!("{{ texture = \"scale\", input = {{ {image} }}, by = {factor} }}")
}

/// A `normalTexture` as Lustre's `normal_map` table: the image read linear, its x and y
/// scaled by the texture's `scale` (glTF 2.0, 3.9.3: "scaledNormal = normalize((<sampled
/// normal texture value> * 2.0 - 1.0) * vec3(<normal scale>, <normal scale>, 1.0))", which
/// is Lustre's `strength`). glTF's tangent space is OpenGL's (+Y up in the image); with the
/// mesh's v flipped to Lustre's (v up), green lies along +v, Lustre's `"opengl"`.
pub(super) fn normal_map_table(
    info: &gltf::material::NormalTexture,
    images: &Images,
    warnings: &mut Vec<String>,
    what: &str,
) -> String {
    let image = image_table(
        &info.texture(),
        None,
        images,
        "linear",
        None,
        warnings,
        what,
    );
    format!(
        "{{ {image}, strength = {}, convention = \"opengl\" }}",
        text::num(info.scale())
    )
}

/// The fields of an image texture table (without braces): file, encoding, sampler, channel
/// and UV transform.
fn image_table(
    texture: &gltf::texture::Texture,
    transform: Option<gltf::texture::TextureTransform>,
    images: &Images,
    encoding: &str,
    channel: Option<u8>,
    warnings: &mut Vec<String>,
    what: &str,
) -> String {
    let file = images
        .names
        .get(&texture.source().index())
        .cloned()
        .unwrap_or_default();
    let sampler = texture.sampler();
    let wrap = |w: WrappingMode| match w {
        WrappingMode::ClampToEdge => "clamp",
        WrappingMode::MirroredRepeat => "mirror",
        WrappingMode::Repeat => "repeat",
    };
    if sampler.wrap_s() != sampler.wrap_t() {
        warnings.push(format!(
            "{what}: wrapS {:?} and wrapT {:?} differ; Lustre wraps both axes alike, by wrapS",
            sampler.wrap_s(),
            sampler.wrap_t()
        ));
    }
    let filter = match sampler.min_filter() {
        Some(MinFilter::Nearest | MinFilter::Linear) => "bilinear",
        _ => "trilinear",
    };
    let nearest = matches!(sampler.mag_filter(), Some(MagFilter::Nearest))
        || matches!(
            sampler.min_filter(),
            Some(
                MinFilter::Nearest
                    | MinFilter::NearestMipmapNearest
                    | MinFilter::NearestMipmapLinear
                    | MinFilter::LinearMipmapNearest
            )
        );
    if nearest {
        warnings.push(format!(
            "{what}: NEAREST filtering is drawn {filter} (Lustre filters texels linearly)"
        ));
    }
    let mut image = format!(
        "image = {}, encoding = \"{encoding}\", wrap = \"{}\", filter = \"{filter}\"",
        text::quote(&file),
        wrap(sampler.wrap_s())
    );
    if let Some(c) = channel {
        image.push_str(&format!(", channel = {c}"));
    }
    if let Some(t) = transform {
        let (scale, offset, degrees) = uv_transform(t.offset(), t.rotation(), t.scale());
        image.push_str(&format!(
            ", scale = [{}, {}], offset = [{}, {}], rotation_deg = {}",
            text::num(scale[0]),
            text::num(scale[1]),
            text::num(offset[0]),
            text::num(offset[1]),
            text::num(degrees)
        ));
    }
    image
}

/// `KHR_texture_transform` (offset o, rotation r, scale s: uv' = o + R(r) S uv, R
/// counter-clockwise) in Lustre's flipped UVs, F(u, v) = (u, 1 - v): F T F has the linear
/// part R(-r) S and the offset (o_u - s_v sin r, 1 - o_v - s_v cos r). Returns Lustre's
/// scale, offset and rotation in degrees.
pub(super) fn uv_transform(
    offset: [f32; 2],
    rotation: f32,
    scale: [f32; 2],
) -> ([f32; 2], [f32; 2], f32) {
    let (sin, cos) = (rotation as f64).sin_cos();
    let sv = scale[1] as f64;
    let lustre_offset = [
        (offset[0] as f64 - sv * sin) as f32,
        (1.0 - offset[1] as f64 - sv * cos) as f32,
    ];
    let degrees = -(rotation as f64).to_degrees() as f32;
    (
        scale,
        lustre_offset,
        if degrees == 0.0 { 0.0 } else { degrees },
    )
}
