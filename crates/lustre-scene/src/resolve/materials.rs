//! `[[material]]`: a model from the registry with its free-form parameters checked against
//! the model's own list, or a weighted list of `lobes`; MTL materials become `phong` ones.

use super::{did_you_mean, limits, number, quoted_list, span_of, Ctx, Resolver, Result};

use crate::raw::FreeTable;
use lustre_core::brdf::{ModelInfo, ParamKind, ParamSet, ParamValue};
use lustre_core::material::{Lobe, Material, Subsurface};
use lustre_core::math::Vec2;
use lustre_core::texture::material::{MaterialTextures, TexturedLobe, TexturedParam};
use lustre_core::texture::TexPoint;
use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;
use toml::Spanned;

impl Resolver<'_> {
    pub(super) fn material(&mut self, raw: &Spanned<FreeTable>) -> Result<()> {
        let t = raw.get_ref();
        let Some((_, name_value)) = t.get("name") else {
            return Err(self.err(span_of(raw), "material: missing field \"name\""));
        };
        let name = match name_value.get_ref() {
            toml::Value::String(s) => s.clone(),
            _ => {
                return Err(self.err(
                    span_of(name_value),
                    "material field \"name\": must be a string",
                ))
            }
        };
        let ctx = Ctx::named("material", &name);
        if self.material_index.contains_key(&name) {
            return Err(self.err(
                span_of(name_value),
                format!(
                    "{}: a material with this name is already defined",
                    ctx.field("name")
                ),
            ));
        }
        let subsurface = match &t.subsurface {
            Some((_, raw_sss)) => Some(self.subsurface(&ctx, raw_sss)?),
            None => None,
        };
        let relief = self.material_relief(&ctx, t)?;
        let mut textures = MaterialTextures::default();
        let mut lobes = match &t.lobes {
            Some((key, list)) => {
                if let Some((model_key, _)) = t.get("model") {
                    return Err(self.err(
                        span_of(model_key),
                        format!(
                            "{}: give either \"model\" with its parameters or \"lobes\", not both",
                            ctx.0
                        ),
                    ));
                }
                if let Some((k, _)) = t.entries.iter().find(|(k, _)| {
                    k.get_ref() != "name"
                        && !super::relief::RELIEF_KEYS.contains(&k.get_ref().as_str())
                }) {
                    return Err(self.err(
                        span_of(k),
                        format!(
                            "{}: parameters go inside each lobe when \"lobes\" is given",
                            ctx.field(k.get_ref())
                        ),
                    ));
                }
                if list.get_ref().is_empty() {
                    return Err(self.err(
                        span_of(key),
                        format!("{}: needs at least one lobe", ctx.field("lobes")),
                    ));
                }
                let mut lobes = Vec::new();
                for (i, lobe) in list.get_ref().iter().enumerate() {
                    let lctx = Ctx(format!("{} lobe {}", ctx.0, i + 1));
                    lobes.push(self.lobe(&lctx, lobe, true)?);
                    self.collect_lobe_textures(&mut textures, i);
                }
                lobes
            }
            // A subsurface material may have no surface model: only the medium shows.
            None if subsurface.is_some() && t.get("model").is_none() => Vec::new(),
            None => {
                let lobe = self.lobe(&ctx, raw, false)?;
                self.collect_lobe_textures(&mut textures, 0);
                vec![lobe]
            }
        };
        let subsurface = subsurface.map(|(description, single)| {
            lobes.extend(single);
            description
        });
        self.material_index
            .insert(name.clone(), self.materials.len());
        self.materials.push(Material {
            name,
            lobes,
            subsurface,
            textures: (!textures.lobes.is_empty()).then(|| Arc::new(textures)),
            relief: relief.map(Arc::new),
        });
        Ok(())
    }

    fn collect_lobe_textures(&mut self, textures: &mut MaterialTextures, lobe: usize) {
        if let Some(mut tl) = self.lobe_textures.take() {
            tl.lobe = lobe;
            textures.lobes.push(tl);
        }
    }

    /// One model with its parameters: the whole material, or one entry of `lobes`.
    pub(super) fn lobe(
        &mut self,
        ctx: &Ctx,
        raw: &Spanned<FreeTable>,
        in_lobes: bool,
    ) -> Result<Lobe> {
        let t = raw.get_ref();
        if in_lobes {
            if let Some((_, inner)) = &t.lobes {
                return Err(self.err(
                    span_of(inner),
                    format!("{}: lobes cannot be nested", ctx.field("lobes")),
                ));
            }
        }
        if let (true, Some((key, _))) = (in_lobes, &t.subsurface) {
            return Err(self.err(
                span_of(key),
                format!(
                    "{}: belongs to the material, not to one of its lobes",
                    ctx.field("subsurface")
                ),
            ));
        }
        let Some((_, model_value)) = t.get("model") else {
            return Err(self.err(span_of(raw), format!("{}: missing field \"model\"", ctx.0)));
        };
        let key = match model_value.get_ref() {
            toml::Value::String(s) => s.as_str(),
            _ => {
                return Err(self.err(
                    span_of(model_value),
                    format!("{}: must be a string", ctx.field("model")),
                ))
            }
        };
        let info = self.model(ctx, key, span_of(model_value))?;
        let mut weight = 1.0f32;
        let mut params = ParamSet::new();
        let mut spans: HashMap<String, Range<usize>> = HashMap::new();
        let mut textured: Vec<TexturedParam> = Vec::new();
        for (k, v) in &t.entries {
            let field = k.get_ref().as_str();
            match field {
                "model" => continue,
                "name" if !in_lobes => continue,
                f if super::relief::RELIEF_KEYS.contains(&f) => {
                    if in_lobes {
                        return Err(self.err(
                            span_of(k),
                            format!(
                                "{}: belongs to the material, not to one of its lobes",
                                ctx.field(f)
                            ),
                        ));
                    }
                    continue;
                }
                "weight" if in_lobes => {
                    let w = match v.get_ref() {
                        toml::Value::Float(f) => *f,
                        toml::Value::Integer(i) => *i as f64,
                        _ => {
                            return Err(self.err(
                                span_of(v),
                                format!("{}: must be a number", ctx.field("weight")),
                            ))
                        }
                    };
                    if !(w.is_finite() && w >= 0.0) {
                        return Err(self.err(
                            span_of(v),
                            format!(
                                "{}: must be a finite number >= 0, got {w}",
                                ctx.field("weight")
                            ),
                        ));
                    }
                    weight = w as f32;
                    continue;
                }
                _ => {}
            }
            // A table is a spectrum for a colour parameter (resolve/spectra.rs); the model's
            // parameter check then refuses it for a non-colour parameter, or a reflectance
            // above 1.
            let value = match v.get_ref() {
                toml::Value::Table(table) if super::texture::is_texture(table) => {
                    let kind = info.param(field).map(|p| p.kind);
                    let Some(kind @ (ParamKind::Float { .. } | ParamKind::Color { .. })) = kind
                    else {
                        let why = match kind {
                            None => format!("unknown parameter for model '{}'", info.key),
                            Some(_) => "only number and colour parameters take a texture".into(),
                        };
                        return Err(self.err(span_of(v), format!("{}: {why}", ctx.field(field))));
                    };
                    let texture = self.texture_param(ctx, field, span_of(v), table, kind)?;
                    // The load-time model (for flat and Gouraud shading and every
                    // listing) sees the texture's value at the centre of UV space.
                    let centre = texture.eval(&TexPoint::at(Vec2::splat(0.5)));
                    textured.push(TexturedParam {
                        name: field.to_string(),
                        kind,
                        texture,
                    });
                    match kind {
                        ParamKind::Color { .. } => ParamValue::Color(centre),
                        _ => ParamValue::Float(centre[0]),
                    }
                }
                toml::Value::Table(table) => ParamValue::Spectrum(self.spectrum(
                    ctx,
                    field,
                    span_of(v),
                    table,
                    super::spectra::Role::Reflectance,
                )?),
                other => param_value(other).ok_or_else(|| {
                    self.err(
                        span_of(v),
                        format!(
                            "{}: expected a number, a colour [r, g, b], a spectrum {{ file | wavelengths + values }}, true/false or a string",
                            ctx.field(field)
                        ),
                    )
                })?,
            };
            // A data file is named relative to the scene file: resolve it before the model
            // opens it (the model's own errors then name the file it could not read).
            let value = match (info.param(field).map(|p| p.kind), value) {
                (Some(ParamKind::File), ParamValue::Text(t)) if !t.trim().is_empty() => {
                    ParamValue::Text(self.base_dir.join(t.trim()).display().to_string())
                }
                (_, v) => v,
            };
            spans.insert(field.to_string(), span_of(k));
            params.set(field, value);
        }
        let built = info.instantiate(&params).map_err(|e| {
            let span = spans
                .get(&e.param)
                .cloned()
                .unwrap_or_else(|| span_of(model_value));
            let message = match info.param(&e.param) {
                Some(_) | None if spans.contains_key(&e.param) => {
                    format!("{}: {}", ctx.field(&e.param), e.message)
                }
                _ => format!("{} (model \"{}\"): {}", ctx.0, info.key, e),
            };
            self.err(span, message)
        })?;
        for w in &built.warnings {
            self.warn(span_of(raw), format!("{}: {w}", ctx.0));
        }
        self.lobe_textures = (!textured.is_empty()).then(|| TexturedLobe {
            lobe: 0,
            build: info.build,
            base: params.with_fitted_colours(info, &textured_names(&textured)),
            params: textured,
        });
        Ok(Lobe {
            weight,
            brdf: built.brdf,
            model: info.key.to_string(),
        })
    }

    pub(super) fn model(
        &self,
        ctx: &Ctx,
        key: &str,
        span: Range<usize>,
    ) -> Result<&'static ModelInfo> {
        lustre_models::find(key).ok_or_else(|| {
            let keys = lustre_models::keys();
            let hint = did_you_mean(key, &keys);
            self.err(
                span,
                format!(
                    "{}: unknown model \"{}\"{hint}; known models: {}",
                    ctx.field("model"),
                    limits::echo(key),
                    keys.join(", ")
                ),
            )
        })
    }

    /// The default material for objects that name none (grey Phong), added on first use.
    pub(super) fn default_material(&mut self) -> usize {
        const NAME: &str = "default";
        if let Some(&i) = self.material_index.get(NAME) {
            return i;
        }
        let info = lustre_models::find("phong").unwrap_or(lustre_models::REGISTRY[0]);
        let built = info
            .instantiate(&ParamSet::new())
            .expect("a model's defaults are valid");
        self.material_index
            .insert(NAME.to_string(), self.materials.len());
        self.materials
            .push(Material::single(NAME, info.key, built.brdf));
        self.materials.len() - 1
    }

    pub(super) fn material_ref(
        &mut self,
        ctx: &Ctx,
        field: &str,
        name: &Spanned<String>,
    ) -> Result<usize> {
        if let Some(&i) = self.material_index.get(name.get_ref()) {
            return Ok(i);
        }
        let names: Vec<&str> = self.material_index.keys().map(String::as_str).collect();
        let mut names_sorted = names.clone();
        names_sorted.sort_unstable();
        let hint = did_you_mean(name.get_ref(), &names);
        let known = if names_sorted.is_empty() {
            "no materials are defined".to_string()
        } else {
            format!("defined: {}", quoted_list(&names_sorted))
        };
        Err(self.field_err(
            ctx,
            field,
            name,
            format!(
                "no material named \"{}\"{hint}; {known}",
                limits::echo(name.get_ref())
            ),
        ))
    }
}

fn param_value(v: &toml::Value) -> Option<ParamValue> {
    match v {
        toml::Value::Float(_) | toml::Value::Integer(_) => number(v).map(ParamValue::Float),
        toml::Value::Boolean(b) => Some(ParamValue::Bool(*b)),
        toml::Value::String(s) => Some(ParamValue::Text(s.clone())),
        toml::Value::Array(a) if a.len() == 3 => {
            let n: Option<Vec<f64>> = a.iter().map(number).collect();
            n.map(|n| ParamValue::Color([n[0], n[1], n[2]]))
        }
        _ => None,
    }
}

// ---- subsurface = { ... } -------------------------------------------------------------

/// Units a `subsurface` table may name, in millimetres per scene unit.
const SUBSURFACE_UNITS: [(&str, f64); 4] =
    [("mm", 1.0), ("cm", 10.0), ("dm", 100.0), ("m", 1000.0)];

impl Resolver<'_> {
    /// A material's `subsurface` table: the dipole description, and the single-scattering
    /// lobe to add to the material's lobes (unless `single_scattering = false`).
    fn subsurface(
        &mut self,
        material: &Ctx,
        raw: &Spanned<crate::raw::RawSubsurface>,
    ) -> Result<(Subsurface, Option<Lobe>)> {
        use lustre_models::bssrdf::dipole::{
            measured, DipoleMaterial, SingleScatterLobe, MEASURED,
        };
        let r = raw.get_ref();
        let ctx = Ctx(format!("{} subsurface", material.0));
        let preset = match &r.preset {
            Some(name) => Some(measured(name.get_ref()).ok_or_else(|| {
                let names: Vec<&str> = MEASURED.iter().map(|m| m.name).collect();
                let hint = did_you_mean(name.get_ref(), &names);
                self.field_err(
                    &ctx,
                    "preset",
                    name,
                    format!(
                        "unknown measured material \"{}\"{hint}; Jensen et al. 2001 measured: {}",
                        limits::echo(name.get_ref()),
                        quoted_list(&names)
                    ),
                )
            })?),
            None => None,
        };
        let coefficients = |field: &str,
                            v: &Option<Spanned<[f64; 3]>>,
                            from_preset: Option<[f64; 3]>|
         -> Result<[f32; 3]> {
            match (v, from_preset) {
                (Some(v), _) => {
                    let c = *v.get_ref();
                    if c.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                        return Err(self.field_err(
                            &ctx,
                            field,
                            v,
                            format!("must be three finite numbers >= 0 (mm^-1), got {c:?}"),
                        ));
                    }
                    Ok(c.map(|x| x as f32))
                }
                (None, Some(c)) => Ok(c.map(|x| x as f32)),
                (None, None) => Err(self.err(
                    span_of(raw),
                    format!(
                        "{}: missing field \"{field}\" (give a \"preset\" or both \"sigma_s_prime\" and \"sigma_a\", in mm^-1)",
                        ctx.0
                    ),
                )),
            }
        };
        let sigma_s_prime = coefficients(
            "sigma_s_prime",
            &r.sigma_s_prime,
            preset.map(|m| m.sigma_s_prime),
        )?;
        let sigma_a = coefficients("sigma_a", &r.sigma_a, preset.map(|m| m.sigma_a))?;
        let eta = match &r.eta {
            Some(v) => {
                let e = *v.get_ref();
                if !(1.0..=3.0).contains(&e) {
                    return Err(self.field_err(
                        &ctx,
                        "eta",
                        v,
                        format!("must be a relative index of refraction in [1, 3], got {e}"),
                    ));
                }
                e
            }
            None => preset.map_or(1.3, |m| m.eta),
        };
        let mm_per_unit = match (&r.mm_per_unit, &r.unit) {
            (Some(_), Some(u)) => {
                return Err(self.field_err(
                    &ctx,
                    "unit",
                    u,
                    "give either \"unit\" or \"mm_per_unit\", not both",
                ))
            }
            (Some(v), None) => {
                let m = *v.get_ref();
                if !(m.is_finite() && m > 0.0) {
                    return Err(self.field_err(
                        &ctx,
                        "mm_per_unit",
                        v,
                        format!("must be a finite number of millimetres > 0, got {m}"),
                    ));
                }
                m
            }
            (None, Some(u)) => SUBSURFACE_UNITS
                .iter()
                .find(|(name, _)| name == u.get_ref())
                .map(|(_, mm)| *mm)
                .ok_or_else(|| {
                    let names: Vec<&str> = SUBSURFACE_UNITS.iter().map(|(n, _)| *n).collect();
                    self.field_err(
                        &ctx,
                        "unit",
                        u,
                        format!(
                            "unknown unit \"{}\"; one of {} (what one scene unit is)",
                            u.get_ref(),
                            quoted_list(&names)
                        ),
                    )
                })?,
            (None, None) => {
                return Err(self.err(
                    span_of(raw),
                    format!(
                        "{}: say how large a scene unit is, with unit = \"mm\" | \"cm\" | \"m\" or mm_per_unit = <number>: the coefficients are in mm^-1, so scale decides how translucent the object looks",
                        ctx.0
                    ),
                ))
            }
        };
        let points = match &r.points {
            Some(v) => {
                let n = *v.get_ref();
                if !(0..=10_000_000).contains(&n) {
                    return Err(self.field_err(
                        &ctx,
                        "points",
                        v,
                        format!(
                            "must be in [0, 10000000] (0: chosen from the mean free path), got {n}"
                        ),
                    ));
                }
                n as u32
            }
            None => 0,
        };
        let max_solid_angle = match &r.max_solid_angle {
            Some(v) => {
                let a = *v.get_ref();
                if !(a.is_finite() && a > 0.0 && a <= 4.0) {
                    return Err(self.field_err(
                        &ctx,
                        "max_solid_angle",
                        v,
                        format!("must be in (0, 4] sr, got {a}"),
                    ));
                }
                a as f32
            }
            None => DEFAULT_MAX_SOLID_ANGLE,
        };
        let description = Subsurface {
            preset: r
                .preset
                .as_ref()
                .and(preset)
                .map_or_else(|| "custom".to_string(), |m| m.name.to_string()),
            sigma_s_prime,
            sigma_a,
            eta: eta as f32,
            mm_per_unit: mm_per_unit as f32,
            points,
            max_solid_angle,
        };
        let dipole = DipoleMaterial::from_description(&description)
            .map_err(|e| self.err(span_of(raw), format!("{}: {e}", ctx.0)))?;
        let single = r.single_scattering.as_ref().is_none_or(|b| *b.get_ref());
        let lobe = single.then(|| Lobe {
            weight: 1.0,
            brdf: std::sync::Arc::new(SingleScatterLobe { material: dipole }),
            model: "dipole_single_scattering".to_string(),
        });
        Ok((description, lobe))
    }
}

/// Jensen and Buhler's error criterion when the scene gives none (sr): about 1% mean
/// error against a ten times finer criterion (docs/subsurface.md, `eps_probe`).
pub(super) const DEFAULT_MAX_SOLID_ANGLE: f32 = 0.2;

/// The names of a lobe's textured parameters (the ones its base keeps unfitted).
pub(super) fn textured_names(textured: &[TexturedParam]) -> Vec<&str> {
    textured.iter().map(|t| t.name.as_str()).collect()
}
