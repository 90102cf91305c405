//! `[[material]]`: a model from the registry with its free-form parameters checked against
//! the model's own list, or a weighted list of `lobes`; MTL materials become `phong` ones.

use super::{closest, number, quoted_list, span_of, Ctx, Resolver, Result};

use crate::raw::FreeTable;
use lustre_core::brdf::{ModelInfo, ParamKind, ParamSet, ParamValue};
use lustre_core::material::{Lobe, Material};
use std::collections::HashMap;
use std::ops::Range;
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
        let ctx = Ctx(format!("material \"{name}\""));
        if self.material_index.contains_key(&name) {
            return Err(self.err(
                span_of(name_value),
                format!(
                    "{}: a material with this name is already defined",
                    ctx.field("name")
                ),
            ));
        }
        let lobes = match &t.lobes {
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
                if let Some((k, _)) = t.entries.iter().find(|(k, _)| k.get_ref() != "name") {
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
                }
                lobes
            }
            None => vec![self.lobe(&ctx, raw, false)?],
        };
        self.material_index
            .insert(name.clone(), self.materials.len());
        self.materials.push(Material { name, lobes });
        Ok(())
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
        for (k, v) in &t.entries {
            let field = k.get_ref().as_str();
            match field {
                "model" => continue,
                "name" if !in_lobes => continue,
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
            let value = param_value(v.get_ref()).ok_or_else(|| {
                self.err(
                    span_of(v),
                    format!(
                        "{}: expected a number, a colour [r, g, b], true/false or a string",
                        ctx.field(field)
                    ),
                )
            })?;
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
            let hint = closest(key, &keys)
                .map(|c| format!(" (did you mean \"{c}\"?)"))
                .unwrap_or_default();
            self.err(
                span,
                format!(
                    "{}: unknown model \"{key}\"{hint}; known models: {}",
                    ctx.field("model"),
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
        let hint = closest(name.get_ref(), &names)
            .map(|c| format!(" (did you mean \"{c}\"?)"))
            .unwrap_or_default();
        let known = if names_sorted.is_empty() {
            "no materials are defined".to_string()
        } else {
            format!("defined: {}", quoted_list(&names_sorted))
        };
        Err(self.field_err(
            ctx,
            field,
            name,
            format!("no material named \"{}\"{hint}; {known}", name.get_ref()),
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
