//! An MTL material's texture maps on its `phong` material (obj.rs maps Ka, Kd, Ks and Ns):
//!
//! - `map_Kd`: the colour, sRGB-decoded, times Kd's colour (MTL multiplies Kd by the map);
//! - `map_Ks`: `ks` times the map's red channel (linear);
//! - `map_Ns`: `n` times the map's red channel (linear);
//! - `norm`: a tangent-space normal map (OpenGL convention);
//! - `bump` / `map_Bump`: a bump map whose height is `-bm` (default 1) scene units per unit
//!   of the map (linear); with `norm` given too, `norm` wins;
//! - `map_d`: opacity is not rendered: a warning.
//!
//! The options `-s` (UV scale), `-o` (UV offset), `-clamp on` and `-bm` apply; any other
//! is named in a warning. Files are relative to the MTL file.

use super::{Ctx, Resolver, Result};
use crate::mtl_maps::{MtlMap, MtlMaps};
use lustre_core::brdf::{ModelInfo, ParamSet};
use lustre_core::texture::material::{MaterialTextures, TexturedLobe, TexturedParam};
use lustre_core::texture::relief::{NormalConvention, Relief};
use lustre_core::texture::Texture;
use std::ops::Range;

impl Resolver<'_> {
    /// The textured parameters and the relief of an MTL material `name`.
    pub(super) fn mtl_maps(
        &mut self,
        ctx: &Ctx,
        name: &str,
        maps: &MtlMaps,
        info: &'static ModelInfo,
        params: &ParamSet,
        span: Range<usize>,
    ) -> Result<(Option<MaterialTextures>, Option<Relief>)> {
        let mctx = Ctx(format!("{} MTL material \"{name}\"", ctx.0));
        let mut textured = Vec::new();
        let mut param = |r: &mut Self,
                         field: &str,
                         key: &str,
                         map: &Option<MtlMap>,
                         srgb: bool|
         -> Result<()> {
            let Some(map) = map else { return Ok(()) };
            let Some(p) = info.param(field) else {
                return Ok(());
            };
            let image = r.mtl_image(&mctx, key, map, srgb, span.clone())?;
            let base = match params.get(field) {
                Some(lustre_core::brdf::ParamValue::Color(c)) => *c,
                Some(lustre_core::brdf::ParamValue::Float(x)) => [*x; 3],
                _ => [1.0; 3],
            };
            textured.push(TexturedParam {
                name: field.to_string(),
                kind: p.kind,
                texture: Texture::Scale {
                    a: Box::new(image),
                    b: Box::new(Texture::constant(base)),
                },
            });
            Ok(())
        };
        param(self, "color", "map_Kd", &maps.kd, true)?;
        param(self, "ks", "map_Ks", &maps.ks, false)?;
        param(self, "n", "map_Ns", &maps.ns, false)?;
        if maps.d.is_some() {
            self.warn(
                span.clone(),
                format!(
                    "{}: map_d (opacity) is not rendered: the surface is opaque",
                    mctx.0
                ),
            );
        }
        let relief = match (&maps.norm, &maps.bump) {
            (Some(n), bump) => {
                if bump.is_some() {
                    self.warn(
                        span.clone(),
                        format!(
                            "{}: both norm and bump are given: the normal map (norm) is used",
                            mctx.0
                        ),
                    );
                }
                Some(Relief::NormalMap {
                    texture: self.mtl_image(&mctx, "norm", n, false, span.clone())?,
                    strength: 1.0,
                    convention: NormalConvention::OpenGl,
                })
            }
            (None, Some(b)) => Some(Relief::Bump {
                texture: self.mtl_image(&mctx, "bump", b, false, span.clone())?,
                height: b.bump_multiplier as f32,
            }),
            (None, None) => None,
        };
        let textures = (!textured.is_empty()).then(|| MaterialTextures {
            lobes: vec![TexturedLobe {
                lobe: 0,
                build: info.build,
                base: params
                    .with_fitted_colours(info, &super::materials::textured_names(&textured)),
                params: textured,
            }],
        });
        Ok((textures, relief))
    }

    /// One map's image with its options.
    fn mtl_image(
        &mut self,
        ctx: &Ctx,
        key: &str,
        map: &MtlMap,
        srgb: bool,
        span: Range<usize>,
    ) -> Result<Texture> {
        if !map.ignored.is_empty() {
            self.warn(
                span.clone(),
                format!(
                    "{} {key}: the options {} are not supported and are ignored",
                    ctx.0,
                    map.ignored.join(", ")
                ),
            );
        }
        let mut t = toml::Table::new();
        t.insert("image".into(), map.file.display().to_string().into());
        t.insert(
            "encoding".into(),
            if srgb { "srgb" } else { "linear" }.into(),
        );
        if map.clamp {
            t.insert("wrap".into(), "clamp".into());
        }
        if map.scale != [1.0, 1.0] {
            t.insert(
                "scale".into(),
                toml::Value::Array(map.scale.iter().map(|&x| x.into()).collect()),
            );
        }
        if map.offset != [0.0, 0.0] {
            t.insert(
                "offset".into(),
                toml::Value::Array(map.offset.iter().map(|&x| x.into()).collect()),
            );
        }
        self.data_texture(ctx, key, span, &t)
    }
}
