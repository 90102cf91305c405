//! Direct illumination at one surface point: the single place where lighting is evaluated.
//!
//! # The two lighting conventions
//!
//! **Classic** (the lecture, OpenGL's fixed pipeline): values are *intensities*,
//!
//! ```text
//! I = ambient_reflectance * I_ambient + sum_lights C_light * falloff * pi * f_r(wo, wi) * cos(theta_i)
//! ```
//!
//! The factor pi makes a Lambertian f_r = kd C / pi give the familiar kd C (N.L), and the
//! classic Phong f_r = kd C / pi + ks (R.V)^n / (pi cos theta_i) give exactly the lecture's
//! I = [ka + kd (N.L)] C + ks (R.V)^n. Falloff is whatever each light says.
//!
//! **Radiometric**: values are radiance,
//!
//! ```text
//! L = sum_lights f_r(wo, wi) * E_light,   E = I cos(theta_i) / d^2 (point, spot),  E = E_perp cos(theta_i) (directional)
//! ```
//!
//! with I in W/sr, so physically based models mean what their papers say. Lights that ask
//! for a non-physical falloff keep it (the loader warns). The ambient term is non-physical;
//! it applies in both conventions when the scene sets an ambient light, and is zero by default.

use crate::brdf::{Brdf, EvalContext};
use crate::light::{Incidence, Light};
use crate::math::{Frame, Vec3};
use crate::spectrum::{FittedRgb, Spectrum};
use std::f32::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Convention {
    #[default]
    Classic,
    Radiometric,
}

impl Convention {
    /// The factor between pi f_r cos and f_r cos for the two conventions.
    #[inline]
    pub fn scale(self) -> f32 {
        match self {
            Convention::Classic => PI,
            Convention::Radiometric => 1.0,
        }
    }
}

/// The lights' colours read in the current mode, computed once per render (not per pixel).
#[derive(Clone, Debug)]
pub struct LightSet<'a> {
    pub lights: &'a [Light],
    pub colors: Vec<Spectrum>,
    pub ambient: Spectrum,
    pub convention: Convention,
    pub ctx: EvalContext,
}

impl<'a> LightSet<'a> {
    pub fn new(
        lights: &'a [Light],
        ambient: FittedRgb,
        convention: Convention,
        ctx: EvalContext,
    ) -> LightSet<'a> {
        LightSet {
            lights,
            colors: lights.iter().map(|l| light_color(l, &ctx)).collect(),
            ambient: light_rgb(&ambient, &ctx),
            convention,
            ctx,
        }
    }
}

impl LightSet<'_> {
    /// The term a point's lighting sum starts from: the model's ambient reflectance times
    /// the ambient light (zero under an environment, which replaces the ambient).
    #[inline]
    pub fn ambient_term(&self, brdf: &dyn Brdf) -> Spectrum {
        brdf.ambient(&self.ctx) * self.ambient
    }
}

impl<'a> LightSet<'a> {
    /// The lights at the spectral wavelengths `lambdas`, each divided by D65 there: the
    /// radiance they give is relative to the working space's white, for a quadrature with
    /// [`crate::color::FixedWavelengths::relative_weights`]. RGB white is exactly 1 in every
    /// lane (the same numbers as in RGB mode), an RGB light its upsampled ratio
    /// ([`crate::color::upsample::illuminant_over_d65`]), a spectrum its normalised values
    /// over D65.
    pub fn relative_to_white(
        lights: &'a [Light],
        ambient: FittedRgb,
        convention: Convention,
        lambdas: crate::spectrum::Wavelengths,
    ) -> LightSet<'a> {
        let ctx = EvalContext::spectral(lambdas);
        let white = lambdas.0.map(crate::color::d65);
        let relative = |c: &crate::spectrum::Color| match c {
            crate::spectrum::Color::Rgb(rgb) => rgb.illuminant_over_d65_at(&lambdas),
            crate::spectrum::Color::Spectral(_) | crate::spectrum::Color::Texel(_) => {
                let s = ctx.light(c);
                Spectrum(std::array::from_fn(|i| s.0[i] / white[i]))
            }
        };
        LightSet {
            lights,
            colors: lights.iter().map(|l| relative(&l.color)).collect(),
            ambient: ambient.illuminant_over_d65_at(&lambdas),
            convention,
            ctx,
        }
    }
}

/// A light colour in the current mode ([`EvalContext::light`]): in spectral mode an RGB light
/// colour is upsampled as an illuminant (RGB white is D65) and a spectrum is read normalised
/// to unit luminance; in RGB mode a spectrum is its RGB projection.
fn light_color(l: &Light, ctx: &EvalContext) -> Spectrum {
    ctx.light(&l.color)
}

fn light_rgb(c: &FittedRgb, ctx: &EvalContext) -> Spectrum {
    ctx.illuminant(c)
}

/// The lights' emission spectra tabulated at 1 nm, for a renderer that draws new wavelengths
/// for every sample (the ray tracer): [`LightSpectra::light_set`] then reads each light at
/// four wavelengths by table lookup instead of upsampling or interpolating again. Values are
/// those of [`EvalContext::light`] (and [`EvalContext::illuminant`] for the ambient colour)
/// at the same wavelengths, to the 1 nm linear interpolation.
#[derive(Clone, Debug)]
pub struct LightSpectra {
    lights: Vec<crate::color::DenseSpectrum>,
    ambient: crate::color::DenseSpectrum,
}

impl LightSpectra {
    pub fn new(lights: &[Light], ambient: FittedRgb) -> LightSpectra {
        let at = |f: &dyn Fn(&EvalContext) -> Spectrum| {
            crate::color::DenseSpectrum::from_fn(|l| {
                f(&EvalContext::spectral(crate::spectrum::Wavelengths([l; 4])))[0]
            })
        };
        LightSpectra {
            lights: lights
                .iter()
                .map(|light| at(&|ctx| light_color(light, ctx)))
                .collect(),
            ambient: at(&|ctx| light_rgb(&ambient, ctx)),
        }
    }

    /// The light set of one spectral sample: `ctx` must be spectral, `lights` the slice
    /// these spectra were made from.
    pub fn light_set<'a>(
        &self,
        lights: &'a [Light],
        convention: Convention,
        ctx: EvalContext,
    ) -> LightSet<'a> {
        LightSet {
            lights,
            colors: self.lights.iter().map(|d| d.sample(&ctx.lambdas)).collect(),
            ambient: self.ambient.sample(&ctx.lambdas),
            convention,
            ctx,
        }
    }
}

/// Outgoing value (intensity or radiance, per the convention) at a surface point.
///
/// `p` is the world position, `frame` the shading frame (its `n` the shading normal), `wo`
/// the unit world direction toward the viewer. Surfaces are two-sided: a frame facing away
/// from the viewer is flipped ([`crate::two_sided::frame_facing`]), so a single polygon is
/// lit from whichever side it is seen.
/// `visible(p, incidence)` says whether the light reaches the point (always true for the
/// lecture's model; shadow rays or shadow maps plug in here).
pub fn direct_lighting(
    set: &LightSet,
    brdf: &dyn Brdf,
    p: Vec3,
    frame: &Frame,
    wo: Vec3,
    mut visible: impl FnMut(Vec3, &Incidence) -> bool,
) -> Spectrum {
    if set.lights.is_empty() && set.ambient.is_black() {
        // Nothing to add (the sum below would be sanitised to exactly this); a scene lit
        // only by area lights calls this at every path vertex.
        return Spectrum::ZERO;
    }
    let frame = crate::two_sided::frame_facing(frame, wo);
    let wo_local = frame.to_local(wo);
    let mut out = set.ambient_term(brdf);
    let scale = set.convention.scale();
    for (light, color) in set.lights.iter().zip(&set.colors) {
        let Some(inc) = light.incidence(p, *color) else {
            continue;
        };
        let wi_local = frame.to_local(inc.wi);
        let cos_i = wi_local.z;
        if cos_i <= 0.0 {
            continue;
        }
        if !visible(p, &inc) {
            continue;
        }
        let f = brdf.eval(wo_local, wi_local, &set.ctx);
        out += f * inc.scale * (cos_i * scale);
    }
    out.sanitized()
}

/// Lighting in either colour mode, returning linear sRGB lanes.
///
/// In RGB mode this is one call of [`direct_lighting`]. In spectral mode the point is lit
/// once per wavelength group of [`crate::color::wavelength_groups`] — the same stratified set
/// at every point, so a raster image has no colour noise — and the spectral values are
/// integrated against the CIE observer into linear sRGB with the white-balanced weights of
/// [`crate::color::FixedWavelengths`] (a grey surface under a white light is grey). Renderers that store intensities
/// per vertex (Gouraud) may keep these RGB values: the conversion is linear, so
/// interpolating RGB equals converting interpolated spectra.
#[derive(Clone, Debug)]
pub struct Shader<'a> {
    sets: Vec<LightSet<'a>>,
    mode: crate::spectrum::ColorMode,
    /// Spectral mode: the wavelengths of `sets` and their weights.
    quadrature: Option<std::sync::Arc<crate::color::FixedWavelengths>>,
    /// Image-based lighting from the scene's environment ([`crate::ibl`]), if any.
    env: Option<crate::ibl::EnvShading<'a>>,
}

/// Wavelength groups of four used by the raster renderer in spectral mode: 32 wavelengths,
/// one per 14.7 nm of 360-830 nm. Tested: a spectrally flat surface under white light gives
/// the RGB-mode answer to the last bit, an upsampled colour its 1 nm integral within 1e-3.
pub const RASTER_WAVELENGTH_GROUPS: usize = 8;

/// The raster's wavelengths and weights, computed once.
pub fn raster_wavelengths() -> std::sync::Arc<crate::color::FixedWavelengths> {
    static Q: std::sync::OnceLock<std::sync::Arc<crate::color::FixedWavelengths>> =
        std::sync::OnceLock::new();
    Q.get_or_init(|| {
        std::sync::Arc::new(crate::color::FixedWavelengths::stratified(
            RASTER_WAVELENGTH_GROUPS,
        ))
    })
    .clone()
}

impl<'a> Shader<'a> {
    pub fn new(
        lights: &'a [Light],
        ambient: FittedRgb,
        convention: Convention,
        mode: crate::spectrum::ColorMode,
    ) -> Shader<'a> {
        let (sets, quadrature) = match mode {
            crate::spectrum::ColorMode::Rgb => (
                vec![LightSet::new(lights, ambient, convention, EvalContext::RGB)],
                None,
            ),
            crate::spectrum::ColorMode::Spectral => {
                let q = raster_wavelengths();
                let sets = q
                    .groups()
                    .iter()
                    .map(|&w| LightSet::relative_to_white(lights, ambient, convention, w))
                    .collect();
                (sets, Some(q))
            }
        };
        Shader {
            sets,
            mode,
            quadrature,
            env: None,
        }
    }

    /// Light also with `environment` ([`crate::ibl`]): its tables and each of `materials`'
    /// responses are made here, once. The environment replaces the ambient light (see the
    /// `ibl` module page), so the sets' ambient colour is dropped. `shade` then adds the
    /// environment's light to points whose BRDF is one of `materials`.
    pub fn with_environment(
        self,
        environment: Option<&'a crate::environment::Environment>,
        materials: &'a [crate::material::Material],
    ) -> Shader<'a> {
        self.with_environment_fitted(
            environment,
            materials,
            crate::ibl::split_sum::Quadrature::Full,
        )
    }

    /// As [`Shader::with_environment`], the materials' responses fitted with `quadrature`.
    pub fn with_environment_fitted(
        mut self,
        environment: Option<&'a crate::environment::Environment>,
        materials: &'a [crate::material::Material],
        quadrature: crate::ibl::split_sum::Quadrature,
    ) -> Shader<'a> {
        let Some(env) = environment else {
            return self;
        };
        let contexts: Vec<EvalContext> = self.sets.iter().map(|s| s.ctx).collect();
        let convention = self.sets[0].convention;
        for set in &mut self.sets {
            set.ambient = Spectrum::ZERO;
        }
        self.env = Some(crate::ibl::EnvShading::with_quadrature(
            env,
            materials,
            &contexts,
            convention.scale(),
            quadrature,
        ));
        self
    }

    /// The lit colour of a point (linear sRGB in lanes 0..3), as [`direct_lighting`]. The
    /// environment, if any, lights `brdf` when it is one of the materials given to
    /// [`Shader::with_environment`] (found by address); see [`Shader::shade_material`] for a
    /// material's value at a textured point.
    pub fn shade(
        &self,
        brdf: &dyn Brdf,
        p: Vec3,
        frame: &Frame,
        wo: Vec3,
        visible: impl FnMut(Vec3, &Incidence) -> bool,
    ) -> Spectrum {
        self.shade_material(None, brdf, p, frame, wo, visible)
    }

    /// The lights as an RGB-mode render reads them (the ambient already dropped where an
    /// environment replaces it); None in spectral mode, which reads several sets.
    pub fn rgb_set(&self) -> Option<&LightSet<'a>> {
        (self.mode == crate::spectrum::ColorMode::Rgb).then(|| &self.sets[0])
    }

    /// Does the shader light with an environment?
    pub fn has_environment(&self) -> bool {
        self.env.is_some()
    }

    /// The environment's term alone at a point lit in RGB mode with nothing in the way
    /// (the sun visible), as [`Shader::shade_material`] adds it to the lights' sum: a
    /// renderer that computes that sum itself adds this to it. Zero without an environment.
    pub fn environment_rgb(
        &self,
        material: Option<usize>,
        brdf: &dyn Brdf,
        frame: &Frame,
        wo: Vec3,
    ) -> Spectrum {
        match &self.env {
            Some(env) => env.shade_material(0, material, brdf, frame, wo, true),
            None => Spectrum::ZERO,
        }
    }

    /// [`Shader::environment_rgb`] at eight points at once ([`crate::ibl::lanes`]): lane l
    /// (of `0..len`) is the point with frame and view `frame`'s and `wo`'s lane l, of scene
    /// material `material[l]` with model `brdf(l)`; each lane has `environment_rgb`'s bits.
    #[inline(always)]
    pub fn environment_rgb_lanes<'b>(
        &self,
        len: usize,
        material: &[usize; crate::ibl::lanes::LANES],
        brdf: impl Fn(usize) -> &'b dyn Brdf,
        frame: &crate::ibl::lanes::FrameLanes,
        wo: &crate::ibl::lanes::V8,
    ) -> [Spectrum; crate::ibl::lanes::LANES] {
        match &self.env {
            Some(env) => env.shade_rgb_lanes(len, material, brdf, frame, wo),
            None => [Spectrum::ZERO; crate::ibl::lanes::LANES],
        }
    }

    /// As [`Shader::shade`], for `brdf` standing for the environment's material number
    /// `material` at this point (a textured material rebuilt at its texture lookups): the
    /// environment reads that material's response, the lights and the sun `brdf` itself.
    pub fn shade_material(
        &self,
        material: Option<usize>,
        brdf: &dyn Brdf,
        p: Vec3,
        frame: &Frame,
        wo: Vec3,
        mut visible: impl FnMut(Vec3, &Incidence) -> bool,
    ) -> Spectrum {
        // The sun of an environment is a directional light: the caller's shadow test
        // applies to it as to the others, once per point.
        let sun_visible = match self.env.as_ref().and_then(|e| e.sun_direction()) {
            None => true,
            Some(wi) => visible(
                p,
                &Incidence {
                    wi,
                    distance: f32::INFINITY,
                    scale: Spectrum::ONE,
                },
            ),
        };
        match self.mode {
            crate::spectrum::ColorMode::Rgb => {
                let l = direct_lighting(&self.sets[0], brdf, p, frame, wo, visible);
                match &self.env {
                    None => l,
                    Some(env) => l + env.shade_material(0, material, brdf, frame, wo, sun_visible),
                }
            }
            crate::spectrum::ColorMode::Spectral => {
                let q = self
                    .quadrature
                    .as_deref()
                    .expect("spectral shader has weights");
                let mut sum = crate::color::SpectralSum::default();
                for (g, set) in self.sets.iter().enumerate() {
                    let mut l = direct_lighting(set, brdf, p, frame, wo, &mut visible);
                    if let Some(env) = &self.env {
                        // The environment's spectra are absolute (RGB white is D65); the
                        // sets' lights are relative to D65, as the weights expect.
                        let mut e = env.shade_material(g, material, brdf, frame, wo, sun_visible);
                        for (c, lambda) in e.0.iter_mut().zip(set.ctx.lambdas.0) {
                            *c /= crate::color::d65(lambda);
                        }
                        l += e;
                    }
                    sum.add_weighted(l, q.relative_weights(g));
                }
                let rgb = sum.to_rgb_weighted();
                Spectrum::rgb(rgb[0], rgb[1], rgb[2]).sanitized()
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::brdf::LobeFlags;
    use crate::color::{self, Tabulated};
    use crate::light::{Falloff, LightKind};
    use crate::spectrum::{Color, ColorMode, Rgb, SpectralColor, Wavelengths};

    /// A grey diffuse reflector: spectrally flat (the image-based lighting tests use it too).
    #[derive(Debug)]
    pub(crate) struct Grey(pub(crate) f32);
    impl Brdf for Grey {
        fn eval(&self, wo: Vec3, wi: Vec3, _ctx: &EvalContext) -> Spectrum {
            if wo.z > 0.0 && wi.z > 0.0 {
                Spectrum::splat(self.0 / PI)
            } else {
                Spectrum::ZERO
            }
        }
        fn lobes(&self) -> LobeFlags {
            LobeFlags::DIFFUSE
        }
    }

    #[derive(Debug)]
    struct Coloured(Color);
    impl Brdf for Coloured {
        fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
            if wo.z > 0.0 && wi.z > 0.0 {
                ctx.reflectance(&self.0) * (1.0 / PI)
            } else {
                Spectrum::ZERO
            }
        }
        fn lobes(&self) -> LobeFlags {
            LobeFlags::DIFFUSE
        }
    }

    fn lights(color: Color) -> Vec<Light> {
        vec![Light {
            name: "l".into(),
            kind: LightKind::Point {
                position: Vec3::new(0.3, 0.2, 2.0),
            },
            color,
            intensity: 3.0,
            falloff: Falloff::InverseSquare,
        }]
    }

    fn shade(brdf: &dyn Brdf, light: Color, mode: ColorMode) -> Spectrum {
        let ls = lights(light);
        let shader = Shader::new(&ls, FittedRgb::BLACK, Convention::Radiometric, mode);
        shader.shade(
            brdf,
            Vec3::ZERO,
            &Frame::from_normal(Vec3::Z),
            Vec3::new(0.0, 0.6, 0.8),
            |_, _| true,
        )
    }

    #[test]
    fn grey_under_white_light_is_the_rgb_answer_to_the_bit() {
        // A grey surface under a white or grey light: the raster's spectral mode keeps its
        // lights relative to D65 and weights the 32 wavelengths so that D65 integrates to
        // white exactly, so every lane carries the number RGB mode computes and the sum is
        // that number times 1 (to 1e-15): the same f32, at many points, for greys given as a
        // flat BRDF and as an RGB grey read through the upsampler (the constant spectrum).
        // Equal weights would make red 0.33 % low.
        for (i, light) in [
            Color::WHITE,
            Rgb([0.9, 0.9, 0.9]).into(),
            Rgb([2.5; 3]).into(),
        ]
        .into_iter()
        .enumerate()
        {
            let ls = lights(light);
            let rgb = Shader::new(
                &ls,
                FittedRgb::BLACK,
                Convention::Radiometric,
                ColorMode::Rgb,
            );
            let spec = Shader::new(
                &ls,
                FittedRgb::BLACK,
                Convention::Radiometric,
                ColorMode::Spectral,
            );
            for g in [0.02f32, 0.18, 0.5, 0.7, 1.0] {
                let flat = Grey(g);
                let upsampled = Coloured(Rgb([g; 3]).into());
                for brdf in [&flat as &dyn Brdf, &upsampled] {
                    for k in 0..20 {
                        let p = Vec3::new(0.1 * k as f32 - 1.0, 0.05 * (k + i) as f32, 0.0);
                        let wo = Vec3::new(0.0, 0.6, 0.8);
                        let f = Frame::from_normal(Vec3::Z);
                        let a = rgb.shade(brdf, p, &f, wo, |_, _| true);
                        let b = spec.shade(brdf, p, &f, wo, |_, _| true);
                        assert!(a[0] > 0.0);
                        for c in 0..3 {
                            assert_eq!(
                                a[c].to_bits(),
                                b[c].to_bits(),
                                "grey {g}, lane {c}: rgb {} vs spectral {}",
                                a[c],
                                b[c]
                            );
                        }
                    }
                }
            }
        }
    }

    /// Linear sRGB of the 24 colours of a colour chart: the sRGB values commonly published
    /// for the X-Rite ColorChecker Classic (8-bit, e.g. in Wikipedia's "ColorChecker"),
    /// decoded by the sRGB transfer function. Only a spread of natural test colours.
    pub(crate) fn colour_chart() -> Vec<Rgb> {
        const CHART: [[u8; 3]; 24] = [
            [115, 82, 68],
            [194, 150, 130],
            [98, 122, 157],
            [87, 108, 67],
            [133, 128, 177],
            [103, 189, 170],
            [214, 126, 44],
            [80, 91, 166],
            [193, 90, 99],
            [94, 60, 108],
            [157, 188, 64],
            [224, 163, 46],
            [56, 61, 150],
            [70, 148, 73],
            [175, 54, 60],
            [231, 199, 31],
            [187, 86, 149],
            [8, 133, 161],
            [243, 243, 242],
            [200, 200, 200],
            [160, 160, 160],
            [122, 122, 121],
            [85, 85, 85],
            [52, 52, 52],
        ];
        let decode = |v: u8| crate::film::srgb_decode(v as f32 / 255.0);
        CHART.iter().map(|c| Rgb(c.map(decode))).collect()
    }

    /// What the ray tracer's spectral estimator converges to for direct light at one point:
    /// its own pieces — [`color::sample_wavelengths`], the lights tabulated by
    /// [`LightSpectra`], [`color::SpectralSum`] with the uniform density — averaged over
    /// `n` stratified offsets (4n wavelengths, so converged far below 1e-3).
    fn traced_converged(brdf: &dyn Brdf, ls: &[Light], n: usize) -> [f64; 3] {
        let spectra = LightSpectra::new(ls, FittedRgb::BLACK);
        let mut mean = [0f64; 3];
        for s in 0..n {
            let u = (s as f32 + 0.5) / (4 * n) as f32;
            let lambdas = color::sample_wavelengths(u);
            let set =
                spectra.light_set(ls, Convention::Radiometric, EvalContext::spectral(lambdas));
            let l = direct_lighting(
                &set,
                brdf,
                Vec3::ZERO,
                &Frame::from_normal(Vec3::Z),
                Vec3::new(0.0, 0.6, 0.8),
                |_, _| true,
            );
            let mut sum = color::SpectralSum::default();
            sum.add(l, &lambdas, color::UNIFORM_LAMBDA_PDF);
            let rgb = sum.to_rgb(LANES_PER_SAMPLE);
            for c in 0..3 {
                mean[c] += rgb[c] as f64 / n as f64;
            }
        }
        mean
    }
    const LANES_PER_SAMPLE: usize = crate::spectrum::LANES;

    #[test]
    fn a_colour_chart_agrees_between_the_raster_and_the_converged_tracer() {
        // Every chart colour (upsampled), diffuse under white light: the raster's 32
        // weighted wavelengths and the tracer's estimator, converged, give the same linear
        // sRGB within 1e-3 of a white surface's value (both divided by it, so the numbers
        // are reflectances seen under D65). Measured: 2.8e-4 at worst (3.0e-3 with equal
        // weights). The tracer side with 2048 x 4 wavelengths is itself within 1e-5 of its
        // limit (checked against 4096 x 4 below).
        let ls = lights(Color::WHITE);
        let raster = Shader::new(
            &ls,
            FittedRgb::BLACK,
            Convention::Radiometric,
            ColorMode::Spectral,
        );
        let at = |shader: &Shader, m: &dyn Brdf| {
            shader.shade(
                m,
                Vec3::ZERO,
                &Frame::from_normal(Vec3::Z),
                Vec3::new(0.0, 0.6, 0.8),
                |_, _| true,
            )
        };
        let white = at(&raster, &Grey(1.0))[1] as f64;
        let mut worst = 0f64;
        for c in colour_chart() {
            let m = Coloured(c.into());
            let a = at(&raster, &m);
            let b = traced_converged(&m, &ls, 2048);
            for k in 0..3 {
                let e = (a[k] as f64 - b[k]).abs() / white;
                worst = worst.max(e);
                assert!(
                    e < 1e-3,
                    "{c:?} channel {k}: raster {a:?} vs traced {b:?} (white {white})"
                );
            }
        }
        assert!(worst > 1e-5, "the two are different computations: {worst}");
        let m = Coloured(colour_chart()[14].into());
        let (b1, b2) = (
            traced_converged(&m, &ls, 2048),
            traced_converged(&m, &ls, 4096),
        );
        for k in 0..3 {
            assert!((b1[k] - b2[k]).abs() < 1e-5, "{b1:?} vs {b2:?}");
        }
        // And the converged tracer's grey under white is RGB mode's within 1e-4 relative:
        // its estimator converges to the continuous integral of D65 x CMF, which the 1 nm
        // normalisation matches to that accuracy.
        let grey = Grey(0.5);
        let rgb = Shader::new(
            &ls,
            FittedRgb::BLACK,
            Convention::Radiometric,
            ColorMode::Rgb,
        )
        .shade(
            &grey,
            Vec3::ZERO,
            &Frame::from_normal(Vec3::Z),
            Vec3::new(0.0, 0.6, 0.8),
            |_, _| true,
        );
        let traced = traced_converged(&grey, &ls, 2048);
        for k in 0..3 {
            assert!(
                (traced[k] / rgb[k] as f64 - 1.0).abs() < 1e-4,
                "{traced:?} vs {rgb:?}"
            );
        }
    }

    #[test]
    fn coloured_material_keeps_its_colour_in_spectral_mode() {
        // An upsampled colour under white light comes back to its RGB within 2%.
        let c: Color = Rgb([0.7, 0.3, 0.15]).into();
        let rgb = shade(&Coloured(c.clone()), Color::WHITE, ColorMode::Rgb);
        let spec = shade(&Coloured(c), Color::WHITE, ColorMode::Spectral);
        for k in 0..3 {
            assert!(
                (rgb[k] - spec[k]).abs() <= 0.02 * rgb[0],
                "{rgb:?} vs {spec:?}"
            );
        }
    }

    fn d65_table(scale: f32) -> Tabulated {
        let t = color::named_illuminant("D65").unwrap();
        Tabulated::new(t.lambda, t.value.iter().map(|v| v * scale).collect(), true)
    }

    #[test]
    fn a_tabulated_d65_light_is_rgb_white() {
        // Any scale of the D65 table is normalised to unit luminance: the same light as RGB
        // white, in both modes. Tolerance 1e-4 relative (float rounding of the normalisation).
        let d65: Color = SpectralColor::new("D65 x 0.37", d65_table(0.37), 1.0)
            .unwrap()
            .into();
        assert!(
            d65.light_rgb().0.iter().all(|c| (c - 1.0).abs() < 1e-5),
            "{:?}",
            d65.light_rgb()
        );
        let m = Coloured(Rgb([0.6, 0.4, 0.2]).into());
        for mode in [ColorMode::Rgb, ColorMode::Spectral] {
            let white = shade(&m, Color::WHITE, mode);
            let table = shade(&m, d65.clone(), mode);
            for k in 0..3 {
                assert!(
                    (white[k] - table[k]).abs() <= 1e-4 * white[k].max(1e-3),
                    "{mode:?}: {white:?} vs {table:?}"
                );
            }
        }
    }

    #[test]
    fn a_spectral_reflectance_renders_as_its_projection_in_rgb_mode() {
        // A reflectance rising from 0.1 (blue) to 0.8 (red) under white light: the raster
        // spectral answer (32 wavelengths) agrees with the RGB-mode projection within 2% of
        // the largest channel, and the picture is red.
        let t = Tabulated::new(vec![400.0, 700.0], vec![0.1, 0.8], true);
        let c: Color = SpectralColor::new("ramp", t, 1.0).unwrap().into();
        let rgb = shade(&Coloured(c.clone()), Color::WHITE, ColorMode::Rgb);
        let spec = shade(&Coloured(c), Color::WHITE, ColorMode::Spectral);
        assert!(rgb[0] > 2.0 * rgb[2], "{rgb:?}");
        for k in 0..3 {
            assert!(
                (rgb[k] - spec[k]).abs() <= 0.02 * rgb[0],
                "{rgb:?} vs {spec:?}"
            );
        }
    }

    #[test]
    fn light_spectra_match_the_context_reads() {
        let bb: Color = SpectralColor::new("3200 K", color::blackbody_table(3200.0), 2.0)
            .unwrap()
            .into();
        let ls = vec![
            lights(bb).remove(0),
            lights(Rgb([0.2, 0.5, 0.9]).into()).remove(0),
        ];
        let spectra = LightSpectra::new(&ls, Rgb([0.1, 0.1, 0.3]).into());
        let w = Wavelengths([401.3, 517.9, 612.25, 790.5]);
        let ctx = EvalContext::spectral(w);
        let set = spectra.light_set(&ls, Convention::Radiometric, ctx);
        let direct = LightSet::new(
            &ls,
            Rgb([0.1, 0.1, 0.3]).into(),
            Convention::Radiometric,
            ctx,
        );
        for (a, b) in set
            .colors
            .iter()
            .zip(&direct.colors)
            .chain([(&set.ambient, &direct.ambient)])
        {
            for k in 0..4 {
                assert!(
                    (a[k] - b[k]).abs() <= 2e-3 * b[k].abs().max(1.0),
                    "{a:?} vs {b:?}"
                );
            }
        }
    }
}
