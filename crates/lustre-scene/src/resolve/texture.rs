//! A texture in place of a constant: `color = { texture = "checker", ... }` or
//! `roughness = { image = "rough.png", ... }` for any number or colour parameter of any
//! model (docs/textures.md has the syntax). The texture's range is checked against the
//! parameter's: values outside it are clamped, with a warning that says by how much.

use super::{did_you_mean, limits, number, quoted_list, Ctx, Resolver, Result};
use lustre_core::brdf::ParamKind;
use lustre_core::math::Vec2;
use lustre_core::texture::image_file::{self, Encoding};
use lustre_core::texture::mip::MipMap;
use lustre_core::texture::{Filter, ImageTexture, Texture, UvTransform, Wrap};
use std::ops::Range;
use std::sync::Arc;

/// The texture kinds of `texture = "..."`.
const KINDS: [&str; 4] = ["checker", "grid", "scale", "mix"];
/// Textures nest (a mix of a checker and an image); deeper than this is refused.
const MAX_DEPTH: usize = 8;

/// A texture's image, cached by file and how it is read, so a map used twice loads once.
pub(super) type ImageKey = (String, Encoding, Option<usize>);

/// True for a table that describes a texture rather than a spectrum.
pub(super) fn is_texture(table: &toml::Table) -> bool {
    table.contains_key("texture") || table.contains_key("image")
}

/// Where inside a parameter's texture a message is about: `material "m" field "color"
/// (texture a.b)`.
struct Place<'c> {
    ctx: &'c Ctx,
    field: &'c str,
    path: String,
    span: Range<usize>,
}

impl Place<'_> {
    fn at(&self, key: &str) -> String {
        if self.path.is_empty() {
            format!(
                "{} texture field \"{}\"",
                self.ctx.field(self.field),
                limits::echo(key)
            )
        } else {
            format!(
                "{} texture field \"{}.{}\"",
                self.ctx.field(self.field),
                self.path,
                limits::echo(key)
            )
        }
    }
    fn inner(&self, key: &str) -> Place<'_> {
        Place {
            ctx: self.ctx,
            field: self.field,
            path: if self.path.is_empty() {
                key.to_string()
            } else {
                format!("{}.{key}", self.path)
            },
            span: self.span.clone(),
        }
    }
}

impl Resolver<'_> {
    /// The texture for parameter `field` of kind `kind` (Float or Color), clamped to the
    /// parameter's range with a warning where its values exceed it.
    pub(super) fn texture_param(
        &mut self,
        ctx: &Ctx,
        field: &str,
        span: Range<usize>,
        table: &toml::Table,
        kind: ParamKind,
    ) -> Result<Texture> {
        let place = Place {
            ctx,
            field,
            path: String::new(),
            span: span.clone(),
        };
        let is_color = matches!(kind, ParamKind::Color { .. });
        let texture = self.texture_table(&place, table, is_color, 0)?;
        let (min, max) = match kind {
            ParamKind::Float { min, max } | ParamKind::Color { min, max } => (min, max),
            _ => return Ok(texture),
        };
        let (lo, hi) = texture.bounds();
        let channels = if is_color { 3 } else { 1 };
        let lo = lo[..channels].iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = hi[..channels]
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        if lo >= min && hi <= max {
            return Ok(texture);
        }
        self.warn(
            span,
            format!(
                "{}: the texture's values span [{lo}, {hi}], outside the parameter's range [{min}, {max}]; they are clamped to it",
                ctx.field(field)
            ),
        );
        Ok(Texture::Clamp {
            input: Box::new(texture),
            min,
            max,
        })
    }

    /// A texture read as plain data (linear unless its `encoding` says otherwise, three
    /// channels), for material field `field` whose value spans `span`: what a normal or
    /// bump map holds (resolve/relief.rs).
    pub(super) fn data_texture(
        &mut self,
        ctx: &Ctx,
        field: &str,
        span: Range<usize>,
        table: &toml::Table,
    ) -> Result<Texture> {
        let place = Place {
            ctx,
            field,
            path: String::new(),
            span,
        };
        self.texture_table(&place, table, false, 0)
    }

    fn texture_table(
        &mut self,
        place: &Place,
        t: &toml::Table,
        is_color: bool,
        depth: usize,
    ) -> Result<Texture> {
        if depth > MAX_DEPTH {
            return Err(self.err(
                place.span.clone(),
                format!(
                    "{}: textures nest at most {MAX_DEPTH} deep",
                    place.at("texture")
                ),
            ));
        }
        if let Some(file) = t.get("image") {
            if t.contains_key("texture") {
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: give \"image\" or \"texture\", not both",
                        place.at("image")
                    ),
                ));
            }
            return self.image_texture(place, t, file, is_color);
        }
        let kind = match t.get("texture") {
            Some(toml::Value::String(s)) => s.as_str(),
            _ => {
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: must be one of {}",
                        place.at("texture"),
                        quoted_list(&KINDS)
                    ),
                ))
            }
        };
        let allowed: &[&str] = match kind {
            "checker" => &[
                "texture",
                "a",
                "b",
                "scale",
                "offset",
                "rotation_deg",
                "filter",
            ],
            "grid" => &[
                "texture",
                "line",
                "fill",
                "width",
                "scale",
                "offset",
                "rotation_deg",
                "filter",
            ],
            "scale" => &["texture", "input", "by"],
            "mix" => &["texture", "a", "b", "amount"],
            other => {
                let hint = did_you_mean(other, &KINDS);
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: unknown texture \"{}\"{hint}; known: {}, or {{ image = \"file.png\" }}",
                        place.at("texture"),
                        limits::echo(other),
                        quoted_list(&KINDS)
                    ),
                ));
            }
        };
        self.known_fields(place, t, allowed)?;
        let input = |r: &mut Self, key: &str, default: Option<f64>| -> Result<Box<Texture>> {
            match t.get(key) {
                Some(v) => r
                    .input(&place.inner(key), place, key, v, is_color, depth)
                    .map(Box::new),
                None => match default {
                    Some(d) => Ok(Box::new(Texture::constant([d; 3]))),
                    None => Err(r.err(
                        place.span.clone(),
                        format!(
                            "{}: missing (a number, a colour or a texture)",
                            place.at(key)
                        ),
                    )),
                },
            }
        };
        Ok(match kind {
            "checker" => Texture::Checker {
                a: input(self, "a", None)?,
                b: input(self, "b", None)?,
                transform: self.uv_transform(place, t)?,
                filter: self.filter(place, t)?,
            },
            "grid" => Texture::Grid {
                line: input(self, "line", None)?,
                fill: input(self, "fill", None)?,
                width: match t.get("width") {
                    None => 0.05,
                    Some(v) => match number(v) {
                        Some(w) if (0.0..=1.0).contains(&w) => w,
                        _ => {
                            return Err(self.err(
                                place.span.clone(),
                                format!(
                                    "{}: must be a number in [0, 1] (a fraction of a cell)",
                                    place.at("width")
                                ),
                            ))
                        }
                    },
                },
                transform: self.uv_transform(place, t)?,
                filter: self.filter(place, t)?,
            },
            "scale" => Texture::Scale {
                a: input(self, "input", None)?,
                b: input(self, "by", None)?,
            },
            _ => Texture::Mix {
                a: input(self, "a", None)?,
                b: input(self, "b", None)?,
                amount: input(self, "amount", Some(0.5))?,
            },
        })
    }

    /// An input of a pattern: a number, a colour [r, g, b] or a nested texture table.
    fn input(
        &mut self,
        inner: &Place,
        outer: &Place,
        key: &str,
        v: &toml::Value,
        is_color: bool,
        depth: usize,
    ) -> Result<Texture> {
        let finite = |x: f64| x.is_finite() && (x as f32).is_finite();
        match v {
            toml::Value::Table(t) if is_texture(t) => self.texture_table(inner, t, is_color, depth + 1),
            toml::Value::Array(a) if a.len() == 3 => {
                let n: Option<Vec<f64>> = a.iter().map(number).collect();
                match n {
                    Some(n) if n.iter().all(|x| finite(*x)) => Ok(Texture::constant([n[0], n[1], n[2]])),
                    _ => Err(self.err(
                        outer.span.clone(),
                        format!("{}: a colour needs three finite numbers", outer.at(key)),
                    )),
                }
            }
            other => match number(other) {
                Some(x) if finite(x) => Ok(Texture::constant([x; 3])),
                _ => Err(self.err(
                    outer.span.clone(),
                    format!(
                        "{}: expected a finite number, a colour [r, g, b] or a texture {{ texture = ... }} / {{ image = ... }}",
                        outer.at(key)
                    ),
                )),
            },
        }
    }

    fn image_texture(
        &mut self,
        place: &Place,
        t: &toml::Table,
        file: &toml::Value,
        is_color: bool,
    ) -> Result<Texture> {
        self.known_fields(
            place,
            t,
            &[
                "image",
                "encoding",
                "wrap",
                "filter",
                "channel",
                "scale",
                "offset",
                "rotation_deg",
            ],
        )?;
        let toml::Value::String(name) = file else {
            return Err(self.err(
                place.span.clone(),
                format!("{}: must be a file name (a string)", place.at("image")),
            ));
        };
        let encoding = match t.get("encoding") {
            None if is_color => Encoding::Srgb,
            None => Encoding::Linear,
            Some(toml::Value::String(s)) if Encoding::parse(s).is_some() => {
                Encoding::parse(s).unwrap_or(Encoding::Linear)
            }
            Some(_) => {
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: must be one of {}",
                        place.at("encoding"),
                        quoted_list(&Encoding::NAMES)
                    ),
                ))
            }
        };
        let wrap = match t.get("wrap") {
            None => Wrap::Repeat,
            Some(toml::Value::String(s)) if Wrap::parse(s).is_some() => {
                Wrap::parse(s).unwrap_or_default()
            }
            Some(_) => {
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: must be one of {}",
                        place.at("wrap"),
                        quoted_list(&Wrap::NAMES)
                    ),
                ))
            }
        };
        let channel = match t.get("channel") {
            None => None,
            Some(toml::Value::Integer(c)) if (0..=2).contains(c) => Some(*c as usize),
            Some(_) => {
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: must be 0, 1 or 2 (red, green, blue)",
                        place.at("channel")
                    ),
                ))
            }
        };
        let filter = self.filter(place, t)?;
        let transform = self.uv_transform(place, t)?;
        let path = self.base_dir.join(name.trim());
        let map = self.image_map(place, name.trim(), &path, encoding, channel)?;
        Ok(Texture::Image(ImageTexture {
            map,
            wrap,
            filter,
            transform,
            source: path.display().to_string(),
        }))
    }

    /// The image's pyramid, loaded once per file, encoding and channel.
    fn image_map(
        &mut self,
        place_span: &Place,
        name: &str,
        path: &std::path::Path,
        encoding: Encoding,
        channel: Option<usize>,
    ) -> Result<Arc<MipMap>> {
        let key: ImageKey = (path.display().to_string(), encoding, channel);
        if let Some(m) = self.texture_images.get(&key) {
            return Ok(m.clone());
        }
        let loaded = match self.provided_images.get(name) {
            Some(bytes) => image_file::decode_png(&path.display().to_string(), bytes, encoding),
            None => image_file::load(path, encoding),
        };
        let mut img = loaded.map_err(|e| {
            self.err(
                place_span.span.clone(),
                format!("{}: {e}", place_span.at("image")),
            )
        })?;
        if img.cleaned_texels > 0 {
            self.warn(
                place_span.span.clone(),
                format!(
                    "{}: {} texels with a non-finite value were set to 0",
                    place_span.at("image"),
                    img.cleaned_texels
                ),
            );
        }
        if let Some(c) = channel {
            for t in &mut img.texels {
                *t = [t[c]; 3];
            }
        }
        let map = Arc::new(MipMap::build(img.width, img.height, img.texels));
        self.texture_images.insert(key, map.clone());
        Ok(map)
    }

    fn known_fields(&self, place: &Place, t: &toml::Table, allowed: &[&str]) -> Result<()> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                let hint = did_you_mean(k, allowed);
                return Err(self.err(
                    place.span.clone(),
                    format!(
                        "{}: unknown field{hint}; known fields: {}",
                        place.at(k),
                        quoted_list(allowed)
                    ),
                ));
            }
        }
        Ok(())
    }

    fn filter(&self, place: &Place, t: &toml::Table) -> Result<Filter> {
        match t.get("filter") {
            None => Ok(Filter::Trilinear),
            Some(toml::Value::String(s)) if Filter::parse(s).is_some() => {
                Ok(Filter::parse(s).unwrap_or_default())
            }
            Some(_) => Err(self.err(
                place.span.clone(),
                format!(
                    "{}: must be one of {}",
                    place.at("filter"),
                    quoted_list(&Filter::NAMES)
                ),
            )),
        }
    }

    fn uv_transform(&self, place: &Place, t: &toml::Table) -> Result<UvTransform> {
        let pair = |key: &str, default: f32, nonzero: bool| -> Result<Vec2> {
            let bad = || {
                self.err(
                    place.span.clone(),
                    format!(
                        "{}: must be a finite number{} or a pair [u, v] of them",
                        place.at(key),
                        if nonzero { " other than 0" } else { "" }
                    ),
                )
            };
            let ok = |x: f64| x.is_finite() && (x as f32).is_finite() && !(nonzero && x == 0.0);
            match t.get(key) {
                None => Ok(Vec2::splat(default)),
                Some(toml::Value::Array(a)) if a.len() == 2 => {
                    let n: Option<Vec<f64>> = a.iter().map(number).collect();
                    match n {
                        Some(n) if n.iter().all(|x| ok(*x)) => {
                            Ok(Vec2::new(n[0] as f32, n[1] as f32))
                        }
                        _ => Err(bad()),
                    }
                }
                Some(v) => match number(v) {
                    Some(x) if ok(x) => Ok(Vec2::splat(x as f32)),
                    _ => Err(bad()),
                },
            }
        };
        let rotation = match t.get("rotation_deg") {
            None => 0.0,
            Some(v) => match number(v) {
                Some(x) if x.is_finite() && x.abs() <= 3600.0 => (x as f32).to_radians(),
                _ => {
                    return Err(self.err(
                        place.span.clone(),
                        format!(
                            "{}: must be a number of degrees in [-3600, 3600]",
                            place.at("rotation_deg")
                        ),
                    ))
                }
            },
        };
        Ok(UvTransform {
            scale: pair("scale", 1.0, true)?,
            offset: pair("offset", 0.0, false)?,
            rotation,
        })
    }
}
