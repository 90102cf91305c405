//! The reflection-model interface.
//!
//! A [`Brdf`] works in the local shading frame (z = normal, x/y = tangents) with both
//! directions pointing away from the surface. `eval` returns the *bare* f_r in 1/sr — no
//! cosine — because a laboratory that plots, measures and fits needs f_r itself. Sampling
//! returns a direction with f_r and the pdf per solid angle; the cosine-weighted defaults make
//! a simple model complete with `eval` alone.
//!
//! Each model also publishes its static side, a [`ModelInfo`]: scene key, title, citation and
//! its parameter list ([`ParamInfo`]). That one list is read by the scene loader, `lustre
//! models`, the editor's sliders, the fitter's bounds and the tables of docs/models.md. A
//! model declares the list with the typed handles of [`crate::schema`] and reads its values
//! through them; the string-keyed readers of [`ParamSet`] (`p.float(&INFO, "n")`) remain for
//! code that has no handle, and panic on a name the list lacks.

use crate::lanes::{M8, S8, V8};
use crate::math::{local, Vec2, Vec3};
use crate::sampling;
use crate::spectrum::{Color, FittedRgb, Rgb, SpectralColor, Spectrum};
use std::fmt::Debug;
use std::sync::Arc;

mod context;
mod lane_values;
pub use context::EvalContext;
pub use lane_values::LaneValues;

/// Lobe flags: what kinds of scattering a model has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct LobeFlags(pub u8);

impl LobeFlags {
    pub const DIFFUSE: LobeFlags = LobeFlags(1);
    pub const GLOSSY: LobeFlags = LobeFlags(2);
    /// A Dirac delta lobe (a perfect mirror): invisible under point lights.
    pub const SPECULAR: LobeFlags = LobeFlags(4);
    pub const ANISOTROPIC: LobeFlags = LobeFlags(8);
    /// f(wo, wi) != f(wi, wo) in general (classic Phong, for instance).
    pub const NON_RECIPROCAL: LobeFlags = LobeFlags(16);
    /// Known not to conserve energy for some parameters (albedo can exceed 1).
    pub const NOT_ENERGY_CONSERVING: LobeFlags = LobeFlags(32);
    /// Light passes through the surface: `eval` and `pdf` are defined over the whole sphere
    /// and the model is sampled with [`Brdf::sample_bsdf`] (see [`crate::bsdf`]).
    pub const TRANSMISSION: LobeFlags = LobeFlags(64);

    pub const fn union(self, o: LobeFlags) -> LobeFlags {
        LobeFlags(self.0 | o.0)
    }
    pub const fn contains(self, o: LobeFlags) -> bool {
        self.0 & o.0 == o.0
    }
}

impl std::ops::BitOr for LobeFlags {
    type Output = LobeFlags;
    fn bitor(self, o: LobeFlags) -> LobeFlags {
        self.union(o)
    }
}

/// A sampled incident direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrdfSample {
    /// Incident direction, local frame, pointing away from the surface.
    pub wi: Vec3,
    /// The bare f_r(wo, wi).
    pub f: Spectrum,
    /// Density per unit solid angle. For a delta lobe this is the discrete probability and
    /// `f` holds the delta's weight divided by |cos theta_i| (pbrt's convention).
    pub pdf: f32,
    /// True when the sample came from a Dirac delta lobe.
    pub is_delta: bool,
}

impl BrdfSample {
    /// The non-delta sample at a chosen direction `wi`, with f and the pdf from the model's
    /// own `eval` and `pdf` (so a mixture's pdf covers all its strategies): None below the
    /// horizon or where the density is zero or not finite. Every model's `sample` ends here.
    pub fn at(
        brdf: &(impl Brdf + ?Sized),
        wo: Vec3,
        wi: Vec3,
        ctx: &EvalContext,
    ) -> Option<BrdfSample> {
        if !(wi.z > 0.0) {
            return None;
        }
        let pdf = brdf.pdf(wo, wi, ctx);
        (pdf > 0.0 && pdf.is_finite()).then(|| BrdfSample {
            wi,
            f: brdf.eval(wo, wi, ctx),
            pdf,
            is_delta: false,
        })
    }
}

/// A reflection model.
pub trait Brdf: Send + Sync + Debug {
    /// The bare BRDF f_r(wo, wi) in 1/sr, without the cosine. Zero for delta lobes.
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum;

    /// [`Brdf::eval`] at eight pairs of directions at once (lane l: `wo.get(l)`,
    /// `wi.get(l)`) in the lanes of `active`, with each lane's bits equal to `eval`'s; zero
    /// in the other lanes. The default calls `eval` lane by lane; a model that overrides it
    /// writes its formula once against [`crate::lanes::Real`] and derives both from it, so
    /// the lanes perform `eval`'s operations in the same order.
    fn eval_lanes(&self, wo: &V8, wi: &V8, active: M8, ctx: &EvalContext) -> S8 {
        let mut f = S8::ZERO;
        for l in active.lanes() {
            f.set(l, self.eval(wo.get(l), wi.get(l), ctx));
        }
        f
    }

    /// Draw wi given wo and a uniform 2D sample. The default is cosine-weighted.
    fn sample(&self, wo: Vec3, u: Vec2, ctx: &EvalContext) -> Option<BrdfSample> {
        if wo.z <= 0.0 {
            return None;
        }
        BrdfSample::at(self, wo, sampling::cosine_hemisphere(u), ctx)
    }

    /// The density `sample` draws wi with, per unit solid angle.
    fn pdf(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> f32 {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            0.0
        } else {
            sampling::cosine_hemisphere_pdf(wi.z)
        }
    }

    fn lobes(&self) -> LobeFlags;

    /// True when the model is Lambertian in every context: `eval` returns one value for
    /// every pair of directions above the horizon (`z` not <= 0) and zero for the others,
    /// and `sample` and `pdf` are the trait's defaults (cosine-weighted). A renderer may
    /// then evaluate it from that one value without calling the model per direction.
    /// False, the default, promises nothing.
    fn is_lambertian(&self) -> bool {
        false
    }

    /// Directional albedo: the integral of f_r cos theta_i over the hemisphere for a given wo.
    /// The default estimates it with a fixed stratified set of importance samples, so the
    /// answer is deterministic.
    fn albedo(&self, wo: Vec3, ctx: &EvalContext) -> Spectrum {
        let n = 32;
        let mut sum = Spectrum::ZERO;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                if let Some(s) = self.sample(wo, u, ctx) {
                    if s.pdf > 0.0 {
                        sum += s.f * (local::cos_theta(s.wi).abs() / s.pdf);
                    }
                }
            }
        }
        sum / (n * n) as f32
    }

    /// Sample a model that may transmit ([`crate::bsdf`]): `uc` chooses between lobes
    /// (reflection or refraction), `u` draws the direction. The default is `sample` with a
    /// relative index of 1, so reflection models need nothing more.
    fn sample_bsdf(
        &self,
        wo: Vec3,
        _uc: f32,
        u: Vec2,
        ctx: &EvalContext,
    ) -> Option<crate::bsdf::BsdfSample> {
        self.sample(wo, u, ctx).map(Into::into)
    }

    /// The Beer-Lambert absorption coefficient (per scene unit, in the context's lanes) of
    /// the medium behind a transmitting surface, if it absorbs.
    fn interior(&self, _ctx: &EvalContext) -> Option<Spectrum> {
        None
    }

    /// True when the model's scattering directions depend on wavelength in this context (a
    /// dispersive index, read at lane 0's wavelength): a spectral tracer then keeps a single
    /// wavelength and evaluates the rest of the path at it in every lane (pbrt-v4's
    /// terminated secondary wavelengths).
    fn dispersive(&self, _ctx: &EvalContext) -> bool {
        false
    }

    /// The reflectance used by the classic convention's ambient term (ka times the colour
    /// for the lecture's models). Physically based models have none.
    fn ambient(&self, _ctx: &EvalContext) -> Spectrum {
        Spectrum::ZERO
    }

    /// Where a textured parameter goes in this model without a rebuild: a slot for
    /// [`Brdf::set_slot`], found once per material (`name` is one of the model's `Float` or
    /// `Color` parameters). `None`, the default, sends every new value of the parameter
    /// through the model's `build` instead.
    fn param_slot(&self, _name: &str) -> Option<u32> {
        None
    }

    /// Set a slot of [`Brdf::param_slot`] to `value` in place: afterwards the model must be
    /// exactly the one `build` makes from its parameters with that value (the same bytes in
    /// every render). False when it cannot take this value; the caller then rebuilds.
    fn set_slot(&mut self, _slot: u32, _value: &ParamValue) -> bool {
        false
    }

    /// Does [`Brdf::eval_lanes_with`] take per-lane values of every one of these slots (in
    /// RGB mode), and is [`Brdf::ambient`] the same whatever their values? False, the
    /// default, leaves a textured point to a model made for it (`set_slot` or `build`).
    fn takes_lane_values(&self, _slots: &[u32]) -> bool {
        false
    }

    /// [`Brdf::eval_lanes`] of the model with each slot of `values` at its lane's value, in
    /// RGB mode: lane l holds the bits of `eval` of the model that `set_slot` makes from
    /// lane l's values (a `Float` slot given `ParamValue::Float`, a `Color` slot
    /// `ParamValue::Fitted` of the value's `FittedRgb::rgb_mode`), with no model made.
    /// Only for slots [`Brdf::takes_lane_values`] accepts; the default, for a model that
    /// takes none, is `eval_lanes` of the model as it is.
    fn eval_lanes_with(
        &self,
        wo: &V8,
        wi: &V8,
        active: M8,
        values: &[LaneValues],
        ctx: &EvalContext,
    ) -> S8 {
        debug_assert!(values.is_empty(), "a model without lane values given some");
        self.eval_lanes(wo, wi, active, ctx)
    }
}

/// The kind and range of one model parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    /// A real number in [min, max].
    Float {
        min: f64,
        max: f64,
    },
    /// A linear sRGB colour, each channel in [min, max], or a sampled spectrum
    /// ([`ParamValue::Spectrum`]) whose every sample is in [min, max].
    Color {
        min: f64,
        max: f64,
    },
    Bool,
    /// One of a fixed set of names.
    Choice(&'static [&'static str]),
    /// The name of a measured material (optical constants) or any text.
    Text,
    /// A path to a data file (a measured BRDF table, `lustre_models::measured`). The scene
    /// loader resolves a relative path against the scene file's folder before the model is
    /// built, so the model always receives a path it can open.
    File,
}

/// A parameter's default value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamDefault {
    Float(f64),
    Color([f64; 3]),
    Bool(bool),
    Text(&'static str),
}

/// One entry of a model's parameter list. A model declares its entries through the typed
/// handles of [`crate::schema`], which fill the last two fields; a hand-written literal ends
/// with `..ParamInfo::BASE` to take their defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    pub name: &'static str,
    pub kind: ParamKind,
    pub default: ParamDefault,
    /// Unit, or "" for dimensionless.
    pub unit: &'static str,
    pub doc: &'static str,
    /// The parameter has an effect only while a choice parameter of the same model has one
    /// of the listed values (`ior` only with `fresnel = "dielectric"`); None: always.
    pub active_when: Option<ActiveWhen>,
    /// Whether a texture may drive this parameter over a surface. Only float and colour
    /// parameters can be textured; see [`ParamInfo::is_textureable`].
    pub textureable: bool,
}

/// A parameter's dependency on a choice parameter: active while `param` is one of `values`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveWhen {
    pub param: &'static str,
    pub values: &'static [&'static str],
}

impl ActiveWhen {
    /// Whether the dependency holds for the given value of the choice parameter.
    pub fn holds(&self, choice: &str) -> bool {
        self.values.contains(&choice)
    }
}

/// A value given for a parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    Float(f64),
    Color([f64; 3]),
    /// A sampled spectrum for a colour parameter. A model that reads it with
    /// [`ParamSet::color_value`] renders it as a spectrum; one that reads only
    /// [`ParamSet::color`] gets its RGB projection, and [`ModelInfo::instantiate`] warns.
    Spectrum(SpectralColor),
    /// A textured colour at one shading point (RGB value and spectral blend), written by
    /// [`crate::texture::material`] in spectral mode; RGB readers see its RGB value.
    Texel(Arc<crate::color::texel::TexelColor>),
    /// An RGB colour with its spectra already fitted ([`FittedRgb`]): the constant colours
    /// of a textured lobe's parameters, fitted once at load
    /// ([`ParamSet::with_fitted_colours`]) so that the lobe's build at a shading point reads
    /// no coefficient table. RGB readers see the triple.
    Fitted(FittedRgb),
    Bool(bool),
    Text(String),
}

impl ParamValue {
    pub fn describe(&self) -> String {
        match self {
            ParamValue::Float(v) => format!("{v}"),
            ParamValue::Color(c) => format!("[{}, {}, {}]", c[0], c[1], c[2]),
            ParamValue::Spectrum(s) => format!("spectrum ({})", s.label()),
            ParamValue::Texel(t) => {
                format!("[{}, {}, {}] (textured)", t.rgb[0], t.rgb[1], t.rgb[2])
            }
            ParamValue::Fitted(f) => Color::Rgb(*f).describe(),
            ParamValue::Bool(b) => format!("{b}"),
            ParamValue::Text(t) => format!("\"{t}\""),
        }
    }
}

/// Why a parameter set was refused. `param` names the field so the scene loader can point at it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{param}: {message}")]
pub struct ParamError {
    pub param: String,
    pub message: String,
}

impl ParamError {
    pub fn new(param: impl Into<String>, message: impl Into<String>) -> ParamError {
        ParamError {
            param: param.into(),
            message: message.into(),
        }
    }
}

/// Named values for a model, checked against its parameter list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamSet {
    pub values: Vec<(String, ParamValue)>,
}

impl ParamSet {
    pub fn new() -> ParamSet {
        ParamSet::default()
    }

    pub fn with(mut self, name: &str, v: ParamValue) -> ParamSet {
        self.set(name, v);
        self
    }

    pub fn set(&mut self, name: &str, v: ParamValue) {
        if let Some(slot) = self.values.iter_mut().find(|(n, _)| n == name) {
            slot.1 = v;
        } else {
            self.values.push((name.to_string(), v));
        }
    }

    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// Check every given value against the list: known name, right kind, finite, in range.
    /// Integer-looking TOML values are accepted for floats.
    pub fn validate(&self, info: &ModelInfo) -> Result<(), ParamError> {
        for (name, value) in &self.values {
            let Some(p) = info.params.iter().find(|p| p.name == name) else {
                let known: Vec<&str> = info.params.iter().map(|p| p.name).collect();
                return Err(ParamError::new(
                    name.clone(),
                    format!(
                        "unknown parameter for model '{}' (its parameters: {})",
                        info.key,
                        known.join(", ")
                    ),
                ));
            };
            p.check(value)?;
        }
        Ok(())
    }

    pub fn float(&self, info: &ModelInfo, name: &str) -> f64 {
        match self.get(name) {
            Some(ParamValue::Float(v)) => *v,
            _ => match info.param(name).map(|p| p.default) {
                Some(ParamDefault::Float(v)) => v,
                _ => panic!("model {} has no float parameter {name}", info.key),
            },
        }
    }

    pub fn f32(&self, info: &ModelInfo, name: &str) -> f32 {
        self.float(info, name) as f32
    }

    /// A colour parameter as RGB; a spectrum gives its reflectance projection (see
    /// [`Color::reflectance_rgb`]). Models that can render a spectrum read
    /// [`ParamSet::color_value`] instead.
    pub fn color(&self, info: &ModelInfo, name: &str) -> Rgb {
        let c = match self.get(name) {
            Some(ParamValue::Color(c)) => *c,
            Some(ParamValue::Texel(t)) => t.rgb,
            Some(ParamValue::Fitted(f)) => return f.rgb(),
            Some(ParamValue::Spectrum(s)) => return s.reflectance_rgb(),
            Some(ParamValue::Float(v)) => [*v; 3],
            _ => match info.param(name).map(|p| p.default) {
                Some(ParamDefault::Color(c)) => c,
                _ => panic!("model {} has no colour parameter {name}", info.key),
            },
        };
        Rgb([c[0] as f32, c[1] as f32, c[2] as f32])
    }

    /// A colour parameter as given: an RGB triple (or grey) or a spectrum. Reading a spectrum
    /// here tells [`ModelInfo::instantiate`] that the model renders it as one.
    pub fn color_value(&self, info: &ModelInfo, name: &str) -> Color {
        match self.get(name) {
            Some(ParamValue::Spectrum(s)) => {
                reads::note_spectral(name);
                Color::Spectral(s.clone())
            }
            Some(ParamValue::Texel(t)) => Color::Texel(t.clone()),
            Some(ParamValue::Fitted(f)) => Color::Rgb(*f),
            _ => Color::from(self.color(info, name)),
        }
    }

    /// A colour parameter as RGB with its spectra fitted, for a model that keeps a plain
    /// triple (a Fresnel F0): [`ParamSet::color`] fitted, or the value fitted already.
    pub fn fitted(&self, info: &ModelInfo, name: &str) -> FittedRgb {
        match self.get(name) {
            Some(ParamValue::Fitted(f)) => *f,
            _ => FittedRgb::new(self.color(info, name)),
        }
    }

    /// This set with every RGB colour parameter of `info` that `textured` does not name
    /// (given or left at its default) as a [`ParamValue::Fitted`]: the base of a textured
    /// lobe, whose model is built again at shading points. The fits are made here, once,
    /// so those builds read no coefficient table; the values are the ones the model would
    /// read from the plain set.
    pub fn with_fitted_colours(&self, info: &ModelInfo, textured: &[&str]) -> ParamSet {
        let mut out = self.clone();
        for p in info.params {
            if !matches!(p.kind, ParamKind::Color { .. }) || textured.contains(&p.name) {
                continue;
            }
            match self.get(p.name) {
                Some(ParamValue::Color(_) | ParamValue::Float(_)) | None => {
                    out.set(p.name, ParamValue::Fitted(self.fitted(info, p.name)));
                }
                _ => {}
            }
        }
        out
    }

    pub fn bool(&self, info: &ModelInfo, name: &str) -> bool {
        match self.get(name) {
            Some(ParamValue::Bool(b)) => *b,
            _ => match info.param(name).map(|p| p.default) {
                Some(ParamDefault::Bool(b)) => b,
                _ => panic!("model {} has no bool parameter {name}", info.key),
            },
        }
    }

    pub fn text(&self, info: &ModelInfo, name: &str) -> String {
        match self.get(name) {
            Some(ParamValue::Text(t)) => t.clone(),
            _ => match info.param(name).map(|p| p.default) {
                Some(ParamDefault::Text(t)) => t.to_string(),
                _ => panic!("model {} has no text parameter {name}", info.key),
            },
        }
    }
}

impl ParamInfo {
    /// The defaults of the schema's fields for a hand-written literal
    /// (`ParamInfo { name: "n", kind, default, unit, doc, ..ParamInfo::BASE }`): always
    /// active, textureable where the kind allows it.
    pub const BASE: ParamInfo = ParamInfo {
        name: "",
        kind: ParamKind::Text,
        default: ParamDefault::Text(""),
        unit: "",
        doc: "",
        active_when: None,
        textureable: true,
    };

    /// Whether `value` is this parameter's default.
    pub fn is_default(&self, value: &ParamValue) -> bool {
        match (self.default, value) {
            (ParamDefault::Float(d), ParamValue::Float(v)) => d == *v,
            (ParamDefault::Color(d), ParamValue::Color(c)) => d == *c,
            (ParamDefault::Color(d), ParamValue::Float(v)) => d.iter().all(|x| *x == *v),
            (ParamDefault::Bool(d), ParamValue::Bool(b)) => d == *b,
            (ParamDefault::Text(d), ParamValue::Text(t)) => d == t,
            _ => false,
        }
    }

    /// Whether a texture may drive this parameter: a float or colour declared textureable.
    pub fn is_textureable(&self) -> bool {
        self.textureable && matches!(self.kind, ParamKind::Float { .. } | ParamKind::Color { .. })
    }

    /// Whether the parameter has an effect under the given parameter set: its
    /// [`ActiveWhen`] choice (given, or that choice's default) is one of the listed values.
    pub fn is_active(&self, info: &ModelInfo, params: &ParamSet) -> bool {
        let Some(w) = self.active_when else {
            return true;
        };
        let choice = match params.get(w.param) {
            Some(ParamValue::Text(t)) => t.as_str(),
            _ => match info.param(w.param).map(|p| p.default) {
                Some(ParamDefault::Text(t)) => t,
                _ => return true,
            },
        };
        w.holds(choice)
    }

    /// Refuse a value of the wrong kind, NaN, or out of range, with the allowed range.
    pub fn check(&self, value: &ParamValue) -> Result<(), ParamError> {
        let bad = |m: String| Err(ParamError::new(self.name, m));
        match (self.kind, value) {
            (ParamKind::Float { min, max }, ParamValue::Float(v)) => {
                if !v.is_finite() {
                    return bad(format!("must be a finite number, got {v}"));
                }
                if *v < min || *v > max {
                    return bad(format!(
                        "{v} is out of range [{min}, {max}]{}",
                        unit_suffix(self.unit)
                    ));
                }
                Ok(())
            }
            (ParamKind::Color { .. }, ParamValue::Fitted(f)) => {
                self.check(&ParamValue::Color(f.rgb().0.map(|v| v as f64)))
            }
            (ParamKind::Color { min, max }, ParamValue::Color(c)) => {
                for v in c {
                    if !v.is_finite() || *v < min || *v > max {
                        return bad(format!("colour channel {v} is out of range [{min}, {max}]"));
                    }
                }
                Ok(())
            }
            (ParamKind::Color { min, max }, ParamValue::Spectrum(s)) => {
                let (l_lo, lo) = s.min_sample();
                let (l_hi, hi) = s.max_sample();
                for (l, v) in [(l_lo, lo as f64), (l_hi, hi as f64)] {
                    if !v.is_finite() || v < min || v > max {
                        return bad(format!(
                            "spectrum ({}): value {v} at {l} nm is out of range [{min}, {max}]{}",
                            s.label(),
                            if max == 1.0 {
                                " (a reflectance cannot exceed 1)"
                            } else {
                                ""
                            }
                        ));
                    }
                }
                Ok(())
            }
            (ParamKind::Color { min, max }, ParamValue::Float(v)) => {
                if !v.is_finite() || *v < min || *v > max {
                    return bad(format!("grey value {v} is out of range [{min}, {max}]"));
                }
                Ok(())
            }
            (ParamKind::Bool, ParamValue::Bool(_)) => Ok(()),
            (ParamKind::Choice(options), ParamValue::Text(t)) => {
                if options.contains(&t.as_str()) {
                    Ok(())
                } else {
                    bad(format!("'{t}' is not one of: {}", options.join(", ")))
                }
            }
            (ParamKind::Text, ParamValue::Text(_)) => Ok(()),
            (ParamKind::File, ParamValue::Text(_)) => Ok(()),
            (kind, v) => bad(format!(
                "expected {}, got {}",
                kind_name(kind),
                v.describe()
            )),
        }
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

pub fn kind_name(kind: ParamKind) -> &'static str {
    match kind {
        ParamKind::Float { .. } => "a number",
        ParamKind::Color { .. } => "a colour [r, g, b] (or one grey number, or a spectrum)",
        ParamKind::Bool => "true or false",
        ParamKind::Choice(_) => "one of the listed names",
        ParamKind::Text => "a string",
        ParamKind::File => "a file path (relative to the scene file)",
    }
}

/// A model's static side: what the registry, the loader, the docs and the UI know of it.
pub struct ModelInfo {
    /// The scene-file key (`model = "cook_torrance"`), also the file name of the model.
    pub key: &'static str,
    pub title: &'static str,
    /// Full citation of the paper the model implements.
    pub citation: &'static str,
    /// One sentence on what the model is for.
    pub summary: &'static str,
    pub params: &'static [ParamInfo],
    /// Build a model from validated parameters. Cross-parameter checks (ka + kd + ks <= 1)
    /// happen here and report through the returned warnings or an error.
    pub build: fn(&ParamSet) -> Result<Built, ParamError>,
}

impl ModelInfo {
    pub fn param(&self, name: &str) -> Option<&ParamInfo> {
        self.params.iter().find(|p| p.name == name)
    }

    /// Validate then build. A spectrum given for a parameter that the model read only as RGB
    /// (through [`ParamSet::color`], not [`ParamSet::color_value`]) adds a warning: it
    /// renders as its RGB projection, in both colour modes. A value given for a parameter
    /// that its [`ActiveWhen`] makes inactive adds a warning too, unless it is the default (a
    /// complete parameter list, as a fit report writes, warns of nothing). A constructor that reads,
    /// through a [`crate::schema::Param`] handle, a parameter its list does not declare is
    /// refused with that parameter's name (a model's own mistake, never a panic).
    pub fn instantiate(&self, params: &ParamSet) -> Result<Built, ParamError> {
        params.validate(self)?;
        let (built, reads) = reads::record(|| (self.build)(params));
        if let Some(name) = reads.declared.iter().find(|n| self.param(n).is_none()) {
            let known: Vec<&str> = self.params.iter().map(|p| p.name).collect();
            return Err(ParamError::new(
                *name,
                format!(
                    "model '{}' reads a parameter its list does not declare (its parameters: {})",
                    self.key,
                    known.join(", ")
                ),
            ));
        }
        let mut built = built?;
        for (name, value) in &params.values {
            if let Some(p) = self.param(name) {
                let inactive = !p.is_active(self, params) && !p.is_default(value);
                if let (true, Some(w)) = (inactive, p.active_when) {
                    built.warnings.push(format!(
                        "\"{name}\" has no effect on model '{}': it applies only when {} is {}",
                        self.key,
                        w.param,
                        w.values.join(" or ")
                    ));
                }
            }
            if let ParamValue::Spectrum(s) = value {
                if !reads.spectral.iter().any(|r| r == name) {
                    let c = s.reflectance_rgb().0;
                    built.warnings.push(format!(
                        "\"{name}\": model '{}' reads this colour as RGB only, so the spectrum ({}) \
                         renders as its RGB projection [{:.4}, {:.4}, {:.4}] in both colour modes",
                        self.key,
                        s.label(),
                        c[0],
                        c[1],
                        c[2]
                    ));
                }
            }
        }
        Ok(built)
    }
}

impl Debug for ModelInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelInfo").field("key", &self.key).finish()
    }
}

/// A built model and the notes its constructor has for the user (e.g. "ka + kd + ks = 1.2
/// exceeds 1: this material reflects more light than it receives").
#[derive(Clone, Debug)]
pub struct Built {
    pub brdf: Arc<dyn Brdf>,
    pub warnings: Vec<String>,
}

impl Built {
    pub fn new(brdf: impl Brdf + 'static) -> Built {
        Built {
            brdf: Arc::new(brdf),
            warnings: Vec::new(),
        }
    }
    pub fn warn(mut self, w: impl Into<String>) -> Built {
        self.warnings.push(w.into());
        self
    }
}

/// What a model's `build` read: the spectrum-valued parameters it read as spectra, and the
/// names it read through typed handles. A per-thread stack of records, one per
/// [`ModelInfo::instantiate`] in progress (a model may build another).
pub(crate) mod reads {
    use std::cell::RefCell;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// Records in progress on any thread: a model built outside `instantiate` (a textured
    /// lobe at a shading point) then skips the per-thread stack on every parameter read.
    static ACTIVE: AtomicUsize = AtomicUsize::new(0);

    #[derive(Default)]
    pub(crate) struct Reads {
        pub spectral: Vec<String>,
        pub declared: Vec<&'static str>,
    }

    thread_local! {
        static STACK: RefCell<Vec<Reads>> = const { RefCell::new(Vec::new()) };
    }

    pub(crate) fn note_spectral(name: &str) {
        if ACTIVE.load(Ordering::Relaxed) == 0 {
            return;
        }
        STACK.with(|s| {
            if let Some(top) = s.borrow_mut().last_mut() {
                top.spectral.push(name.to_string());
            }
        });
    }

    pub(crate) fn note_declared(name: &'static str) {
        if ACTIVE.load(Ordering::Relaxed) == 0 {
            return;
        }
        STACK.with(|s| {
            if let Some(top) = s.borrow_mut().last_mut() {
                if !top.declared.contains(&name) {
                    top.declared.push(name);
                }
            }
        });
    }

    pub(crate) fn record<T>(f: impl FnOnce() -> T) -> (T, Reads) {
        ACTIVE.fetch_add(1, Ordering::SeqCst);
        STACK.with(|s| s.borrow_mut().push(Reads::default()));
        let out = f();
        let read = STACK.with(|s| s.borrow_mut().pop().unwrap_or_default());
        ACTIVE.fetch_sub(1, Ordering::SeqCst);
        (out, read)
    }
}
