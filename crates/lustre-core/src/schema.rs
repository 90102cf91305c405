//! A model's parameters declared once, as typed handles.
//!
//! Each parameter is one `const` [`Param`]: its name, kind, range, default, unit, doc, the
//! choice it depends on ([`ActiveWhen`]) and whether a texture may drive it. The model's
//! [`ParamInfo`] list, which the scene loader, `lustre models`, the editor, the fitter and
//! the generated table of docs/models.md read, is made of the handles' `info`; its
//! constructor reads each value through the same handle, so a misspelt parameter is an
//! unknown identifier (a compile error), and a handle missing from the list is refused by
//! [`ModelInfo::instantiate`](crate::brdf::ModelInfo::instantiate) with its name.
//!
//! ```
//! use lustre_core::schema::{Choice, Colour, Float, Param};
//! use lustre_core::brdf::{ParamInfo, ParamSet};
//!
//! const KD: Param<Float> = Param::float("kd", 0.0, 1.0, 0.5, "diffuse weight");
//! const COLOR: Param<Colour> = Param::colour("color", 0.0, 1.0, [0.8; 3], "diffuse colour");
//! const FORM: Param<Choice> = Param::choice("form", &["full", "qualitative"], "full", "which form");
//! const SIGMA: Param<Float> = Param::float("sigma", 0.0, 1.6, 0.3, "slope deviation")
//!     .unit("rad")
//!     .active_when(&FORM, &["full"]);
//! static PARAMS: &[ParamInfo] = &[KD.info, COLOR.info, FORM.info, SIGMA.info];
//!
//! let p = ParamSet::new();
//! assert_eq!(KD.read(&p), 0.5);
//! assert_eq!(FORM.read(&p), "full");
//! assert_eq!(SIGMA.info.active_when.unwrap().param, "form");
//! # let _ = PARAMS;
//! ```
//!
//! A dependency on a value the choice does not offer, or a default outside its choices, is a
//! compile error (a panic in const evaluation).

use crate::brdf::{reads, ActiveWhen, ParamDefault, ParamInfo, ParamKind, ParamSet, ParamValue};
use crate::spectrum::{Color, FittedRgb, Rgb};
use std::marker::PhantomData;

/// A real number in a range.
#[derive(Clone, Copy, Debug)]
pub struct Float;
/// A colour: an RGB triple, a grey number or a sampled spectrum.
#[derive(Clone, Copy, Debug)]
pub struct Colour;
/// true or false.
#[derive(Clone, Copy, Debug)]
pub struct Flag;
/// One of a fixed set of names.
#[derive(Clone, Copy, Debug)]
pub struct Choice;
/// Free text (the name of a measured material).
#[derive(Clone, Copy, Debug)]
pub struct Text;
/// A path to a data file, resolved against the scene file's folder by the loader.
#[derive(Clone, Copy, Debug)]
pub struct FilePath;

/// One declared parameter of kind `K` (one of the marker types of this module).
#[derive(Clone, Copy, Debug)]
pub struct Param<K> {
    pub info: ParamInfo,
    kind: PhantomData<fn() -> K>,
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const fn offers(options: &[&str], s: &str) -> bool {
    let mut i = 0;
    while i < options.len() {
        if str_eq(options[i], s) {
            return true;
        }
        i += 1;
    }
    false
}

const fn declared<K>(
    name: &'static str,
    kind: ParamKind,
    default: ParamDefault,
    doc: &'static str,
    textureable: bool,
) -> Param<K> {
    Param {
        info: ParamInfo {
            name,
            kind,
            default,
            unit: "",
            doc,
            active_when: None,
            textureable,
        },
        kind: PhantomData,
    }
}

impl<K> Param<K> {
    /// The parameter's unit ("" for dimensionless, the default).
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.info.unit = unit;
        self
    }

    /// Active only while the choice parameter `on` is one of `values`; every value must be
    /// one that `on` offers.
    pub const fn active_when(
        mut self,
        on: &Param<Choice>,
        values: &'static [&'static str],
    ) -> Self {
        let ParamKind::Choice(options) = on.info.kind else {
            panic!("active_when names a parameter that is not a choice");
        };
        let mut i = 0;
        while i < values.len() {
            if !offers(options, values[i]) {
                panic!("active_when lists a value its choice parameter does not offer");
            }
            i += 1;
        }
        self.info.active_when = Some(ActiveWhen {
            param: on.info.name,
            values,
        });
        self
    }

    /// A parameter that no texture may drive (a count, an index, a switch-like number).
    pub const fn not_textureable(mut self) -> Self {
        self.info.textureable = false;
        self
    }

    /// The given value, recording the read so that `instantiate` can check the parameter is
    /// declared.
    fn given<'a>(&self, set: &'a ParamSet) -> Option<&'a ParamValue> {
        reads::note_declared(self.info.name);
        set.get(self.info.name)
    }
}

impl Param<Float> {
    pub const fn float(
        name: &'static str,
        min: f64,
        max: f64,
        default: f64,
        doc: &'static str,
    ) -> Self {
        if !(default >= min && default <= max) {
            panic!("a float parameter's default is outside its range");
        }
        declared(
            name,
            ParamKind::Float { min, max },
            ParamDefault::Float(default),
            doc,
            true,
        )
    }

    fn default_value(&self) -> f64 {
        match self.info.default {
            ParamDefault::Float(v) => v,
            _ => f64::NAN, // not made by `Param::float`, which always sets a float default
        }
    }

    /// The value given, or the default.
    pub fn read(&self, set: &ParamSet) -> f64 {
        match self.given(set) {
            Some(ParamValue::Float(v)) => *v,
            _ => self.default_value(),
        }
    }

    pub fn f32(&self, set: &ParamSet) -> f32 {
        self.read(set) as f32
    }
}

impl Param<Colour> {
    pub const fn colour(
        name: &'static str,
        min: f64,
        max: f64,
        default: [f64; 3],
        doc: &'static str,
    ) -> Self {
        declared(
            name,
            ParamKind::Color { min, max },
            ParamDefault::Color(default),
            doc,
            true,
        )
    }

    /// The colour as given: an RGB triple (a grey number as three equal channels) or a
    /// spectrum, which the model then renders as a spectrum.
    pub fn read(&self, set: &ParamSet) -> Color {
        match self.given(set) {
            Some(ParamValue::Spectrum(s)) => {
                reads::note_spectral(self.info.name);
                Color::Spectral(s.clone())
            }
            Some(ParamValue::Texel(t)) => Color::Texel(t.clone()),
            Some(ParamValue::Fitted(f)) => Color::Rgb(*f),
            _ => Color::from(self.rgb(set)),
        }
    }

    /// The colour as RGB with its spectra fitted ([`FittedRgb`]), for a model that keeps a
    /// plain triple: a spectrum gives its reflectance projection (as [`Param::rgb`]), a
    /// textured value the fit of its RGB value.
    pub fn fitted(&self, set: &ParamSet) -> FittedRgb {
        match self.given(set) {
            Some(ParamValue::Fitted(f)) => *f,
            _ => FittedRgb::new(self.rgb(set)),
        }
    }

    /// The colour as RGB with its spectra fitted ([`Param::fitted`]), or a textured value with
    /// its texels' spectra, for a model that reads a plain triple in RGB mode and the
    /// colour's spectrum in spectral mode: a textured colour's shading-point build reads no
    /// coefficient table.
    pub fn fitted_or_texel(&self, set: &ParamSet) -> Color {
        match self.given(set) {
            Some(ParamValue::Texel(t)) => Color::Texel(t.clone()),
            _ => Color::Rgb(self.fitted(set)),
        }
    }

    /// The colour as RGB; a spectrum gives its reflectance projection, and `instantiate`
    /// warns that the model reads it as RGB only.
    pub fn rgb(&self, set: &ParamSet) -> Rgb {
        let c = match self.given(set) {
            Some(ParamValue::Color(c)) => *c,
            Some(ParamValue::Texel(t)) => t.rgb,
            Some(ParamValue::Fitted(f)) => return f.rgb(),
            Some(ParamValue::Spectrum(s)) => return s.reflectance_rgb(),
            Some(ParamValue::Float(v)) => [*v; 3],
            _ => match self.info.default {
                ParamDefault::Color(c) => c,
                _ => [f64::NAN; 3], // not made by `Param::colour`
            },
        };
        Rgb([c[0] as f32, c[1] as f32, c[2] as f32])
    }
}

impl Param<Flag> {
    pub const fn flag(name: &'static str, default: bool, doc: &'static str) -> Self {
        declared(
            name,
            ParamKind::Bool,
            ParamDefault::Bool(default),
            doc,
            false,
        )
    }

    pub fn read(&self, set: &ParamSet) -> bool {
        match (self.given(set), self.info.default) {
            (Some(ParamValue::Bool(b)), _) => *b,
            (_, ParamDefault::Bool(b)) => b,
            _ => false,
        }
    }
}

impl Param<Choice> {
    pub const fn choice(
        name: &'static str,
        options: &'static [&'static str],
        default: &'static str,
        doc: &'static str,
    ) -> Self {
        if !offers(options, default) {
            panic!("a choice parameter's default is not one of its options");
        }
        declared(
            name,
            ParamKind::Choice(options),
            ParamDefault::Text(default),
            doc,
            false,
        )
    }

    /// The options this choice offers.
    pub fn options(&self) -> &'static [&'static str] {
        match self.info.kind {
            ParamKind::Choice(o) => o,
            _ => &[],
        }
    }

    /// The chosen option (validated values are always one of them), or the default.
    pub fn read(&self, set: &ParamSet) -> &'static str {
        let default = match self.info.default {
            ParamDefault::Text(t) => t,
            _ => "",
        };
        match self.given(set) {
            Some(ParamValue::Text(t)) => self
                .options()
                .iter()
                .copied()
                .find(|o| o == t)
                .unwrap_or(default),
            _ => default,
        }
    }
}

impl Param<Text> {
    pub const fn text(name: &'static str, default: &'static str, doc: &'static str) -> Self {
        declared(
            name,
            ParamKind::Text,
            ParamDefault::Text(default),
            doc,
            false,
        )
    }

    pub fn read(&self, set: &ParamSet) -> String {
        match (self.given(set), self.info.default) {
            (Some(ParamValue::Text(t)), _) => t.clone(),
            (_, ParamDefault::Text(t)) => t.to_string(),
            _ => String::new(),
        }
    }
}

impl Param<FilePath> {
    pub const fn file(name: &'static str, doc: &'static str) -> Self {
        declared(name, ParamKind::File, ParamDefault::Text(""), doc, false)
    }

    /// The path given ("" when none).
    pub fn read(&self, set: &ParamSet) -> String {
        match self.given(set) {
            Some(ParamValue::Text(t)) => t.clone(),
            _ => String::new(),
        }
    }
}

/// A parameter's range as the manual writes it.
pub fn range_text(kind: ParamKind) -> String {
    match kind {
        ParamKind::Float { min, max } => format!("[{min}, {max}]"),
        ParamKind::Color { min, max } => format!("[{min}, {max}] per channel"),
        ParamKind::Bool => "true / false".into(),
        ParamKind::Choice(c) => c.join(", "),
        ParamKind::Text => "text".into(),
        ParamKind::File => "file path (relative to the scene)".into(),
    }
}

/// A parameter's default as a scene file writes it.
pub fn default_text(default: ParamDefault) -> String {
    match default {
        ParamDefault::Float(v) => format!("{v}"),
        ParamDefault::Color(c) => format!("[{}, {}, {}]", c[0], c[1], c[2]),
        ParamDefault::Bool(b) => format!("{b}"),
        ParamDefault::Text(t) => format!("\"{t}\""),
    }
}

/// When a parameter applies, as the manual writes it: "always" or "`fresnel` = a, b".
pub fn active_text(active: Option<ActiveWhen>) -> String {
    match active {
        None => "always".into(),
        Some(w) => format!("`{}` = {}", w.param, w.values.join(", ")),
    }
}

/// The markdown table of a parameter list (the one docs/models.md shows for each model).
pub fn markdown_table(params: &[ParamInfo]) -> String {
    let mut s = String::from(
        "| parameter | default | range | unit | applies when | meaning |\n|---|---|---|---|---|---|\n",
    );
    for p in params {
        s += &format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            p.name,
            default_text(p.default),
            range_text(p.kind),
            if p.unit.is_empty() { "-" } else { p.unit },
            active_text(p.active_when),
            p.doc
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::{Built, ModelInfo, ParamError};

    const FORM: Param<Choice> = Param::choice("form", &["a", "b", "c"], "a", "which form");
    const X: Param<Float> = Param::float("x", 0.0, 2.0, 1.0, "a number").active_when(&FORM, &["b"]);
    const TINT: Param<Colour> = Param::colour("tint", 0.0, 1.0, [0.25, 0.5, 0.75], "a colour");
    const ON: Param<Flag> = Param::flag("on", true, "a switch");
    const UNDECLARED: Param<Float> = Param::float("y", 0.0, 1.0, 0.5, "not in the list");
    static PARAMS: &[ParamInfo] = &[FORM.info, X.info, TINT.info, ON.info];

    #[derive(Debug)]
    struct Nothing;
    impl crate::brdf::Brdf for Nothing {
        fn eval(
            &self,
            _: crate::math::Vec3,
            _: crate::math::Vec3,
            _: &crate::brdf::EvalContext,
        ) -> crate::spectrum::Spectrum {
            crate::spectrum::Spectrum::ZERO
        }
        fn lobes(&self) -> crate::brdf::LobeFlags {
            crate::brdf::LobeFlags::DIFFUSE
        }
    }

    fn build_declared(p: &ParamSet) -> Result<Built, ParamError> {
        let _ = (FORM.read(p), X.read(p), TINT.rgb(p), ON.read(p));
        Ok(Built::new(Nothing))
    }
    fn build_undeclared(p: &ParamSet) -> Result<Built, ParamError> {
        let _ = UNDECLARED.read(p);
        Ok(Built::new(Nothing))
    }
    static GOOD: ModelInfo = ModelInfo {
        key: "good",
        title: "",
        citation: "",
        summary: "",
        params: PARAMS,
        build: build_declared,
    };
    static BAD: ModelInfo = ModelInfo {
        key: "bad",
        title: "",
        citation: "",
        summary: "",
        params: PARAMS,
        build: build_undeclared,
    };

    #[test]
    fn handles_read_given_values_and_fall_back_to_their_defaults() {
        let empty = ParamSet::new();
        assert_eq!(X.read(&empty), 1.0);
        assert_eq!(FORM.read(&empty), "a");
        assert_eq!(TINT.rgb(&empty).0, [0.25, 0.5, 0.75]);
        assert!(ON.read(&empty));
        let p = ParamSet::new()
            .with("x", ParamValue::Float(1.5))
            .with("form", ParamValue::Text("c".into()))
            .with("tint", ParamValue::Float(0.5))
            .with("on", ParamValue::Bool(false));
        assert_eq!(X.read(&p), 1.5);
        assert_eq!(FORM.read(&p), "c");
        assert_eq!(TINT.rgb(&p).0, [0.5; 3]);
        assert!(!ON.read(&p));
    }

    #[test]
    fn a_constructor_reading_an_undeclared_parameter_is_refused_with_its_name() {
        assert!(GOOD.instantiate(&ParamSet::new()).is_ok());
        let e = BAD.instantiate(&ParamSet::new()).unwrap_err();
        assert_eq!(e.param, "y");
        assert!(e.message.contains("does not declare"), "{e}");
    }

    #[test]
    fn a_value_for_an_inactive_parameter_is_a_warning() {
        let inactive = ParamSet::new().with("x", ParamValue::Float(0.5));
        let w = GOOD.instantiate(&inactive).unwrap().warnings;
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("\"x\"") && w[0].contains("form is b"),
            "{w:?}"
        );
        let at_default = ParamSet::new().with("x", ParamValue::Float(1.0));
        assert!(GOOD.instantiate(&at_default).unwrap().warnings.is_empty());
        let active = inactive.with("form", ParamValue::Text("b".into()));
        assert!(GOOD.instantiate(&active).unwrap().warnings.is_empty());
        assert!(!X.info.is_active(&GOOD, &ParamSet::new()));
    }

    #[test]
    fn only_floats_and_colours_are_textureable() {
        assert!(X.info.is_textureable() && TINT.info.is_textureable());
        assert!(!FORM.info.is_textureable() && !ON.info.is_textureable());
        assert!(!X.not_textureable().info.is_textureable());
    }

    #[test]
    fn the_markdown_table_has_a_row_per_parameter_with_its_dependency() {
        let t = markdown_table(PARAMS);
        assert_eq!(t.lines().count(), 2 + PARAMS.len());
        assert!(
            t.contains("| `x` | 1 | [0, 2] | - | `form` = b | a number |"),
            "{t}"
        );
        assert!(
            t.contains("| `form` | \"a\" | a, b, c | - | always | which form |"),
            "{t}"
        );
    }
}
