//! # Environment emitters: light arriving from infinitely far away
//!
//! An environment is the radiance L(w) that reaches the scene from every direction w where
//! no surface is in the way: a photographed (or generated) panorama, a constant "white
//! furnace", or a physically based sky with its sun. A ray that leaves the scene sees it;
//! a camera ray that leaves the scene shows it as the background unless it is hidden from
//! the camera. This is pbrt-v4's `ImageInfiniteLight` / `UniformInfiniteLight` and
//! Mitsuba 3's `envmap` / `constant` emitters.
//!
//! **Conventions** (written once here; docs/environment.md repeats them).
//!
//! - Directions point *from the scene toward the environment* (the direction a ray travels
//!   when it escapes), in world space, unit length.
//! - The map has its own frame in which +Y is up. `orientation` takes map directions to
//!   world directions: the up axis (`Up::Y` keeps +Y, `Up::Z` sends map +Y to world +Z)
//!   after a turn of `rotation` radians about the map's up axis.
//! - Equirectangular (latitude-longitude) texels: texel (x, y) of a `width` x `height` map
//!   (width = 2 height) covers u in [x/w, (x+1)/w), v in [y/h, (y+1)/h); row 0 is at the
//!   top (toward up). With phi = 2 pi u and theta = pi v (theta from up),
//!   `d = (-sin(theta) sin(phi), cos(theta), sin(theta) cos(phi))`: the centre of the image
//!   (u = 0.5) looks along -Z, u = 0.75 along +X, u = 0 (the left and right edges) along +Z.
//!   So a default camera (at +Z looking toward -Z, +X to its right) sees the middle of the
//!   panorama the right way round. A texel's solid angle is
//!   (2 pi / w)(cos theta_top - cos theta_bottom).
//! - Lookup is nearest-texel (piecewise constant): exactly the function the importance
//!   sampler's distribution describes.
//! - Texels are linear sRGB radiance (W/(m^2 sr) in the radiometric convention), read as a
//!   light's colour: in spectral mode each texel becomes scale x s(lambda) x D65(lambda)
//!   with s the Jakob-Hanika sigmoid of its chromaticity (as an RGB light's colour does, see
//!   [`crate::color::upsample::illuminant`]), so (1, 1, 1) is exactly D65. The sigmoid
//!   coefficients of every texel are computed once per map ([`EnvMap::spectral`]), never
//!   per evaluation.
//! - `scale` multiplies everything, the sun included.
//!
//! | field | meaning |
//! |---|---|
//! | `source` | [`EnvSource::Constant`] radiance, or an equirectangular [`EnvMap`] |
//! | `sun` | an optional [`SunDisc`]: a small disc of constant radiance, sampled as a light of its own |
//! | `scale` | multiplies the radiance |
//! | `orientation` | map frame -> world ([`Environment::orient`]) |
//! | `visible_to_camera` | false: camera rays that leave the scene see the scene's background colour instead |
//!
//! ```toml
//! [environment]
//! name = "studio"     # or file = "hall.exr", or radiance = [1, 1, 1], or name = "sky"
//! scale = 1.0
//! rotation = 30       # degrees about the up axis
//! up = "y"
//! visible = true
//! ```

use crate::brdf::EvalContext;
use crate::math::{Mat3, Vec2, Vec3};
use crate::spectrum::{ColorMode, Rgb, Spectrum, Wavelengths};
use std::f32::consts::PI;
use std::sync::{Arc, OnceLock};

/// Which world axis the map's up (+Y of the map frame) points along.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Up {
    /// World +Y is up (the scene format's default, as the camera's `up`).
    #[default]
    Y,
    /// World +Z is up (the usual convention of CAD and of pbrt's scenes).
    Z,
}

impl Up {
    pub const NAMES: [&'static str; 2] = ["y", "z"];
    pub fn parse(s: &str) -> Option<Up> {
        match s {
            "y" | "Y" | "+y" => Some(Up::Y),
            "z" | "Z" | "+z" => Some(Up::Z),
            _ => None,
        }
    }
}

/// An equirectangular radiance map: `width` = 2 `height` linear sRGB texels, row-major,
/// row 0 at the top (see the module's conventions).
#[derive(Debug)]
pub struct EnvMap {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 3]>,
    /// Per texel: the spectral form (see [`EnvMap::spectral`]), made on first request.
    spectral: OnceLock<Vec<[f32; 4]>>,
}

impl Clone for EnvMap {
    fn clone(&self) -> EnvMap {
        EnvMap::new(self.width, self.height, self.texels.clone())
    }
}

impl EnvMap {
    /// A map from texels (`texels.len()` must be `width * height`; a shorter vector is
    /// padded with black). Negative or non-finite channels become 0 (the loader counts and
    /// reports them before this).
    pub fn new(width: u32, height: u32, mut texels: Vec<[f32; 3]>) -> EnvMap {
        let (width, height) = (width.max(1), height.max(1));
        texels.resize(width as usize * height as usize, [0.0; 3]);
        for t in texels.iter_mut() {
            for c in t.iter_mut() {
                if !(c.is_finite() && *c > 0.0) {
                    *c = 0.0;
                }
            }
        }
        EnvMap {
            width,
            height,
            texels,
            spectral: OnceLock::new(),
        }
    }

    /// A map filled by evaluating `f` at each texel's centre direction (map frame),
    /// averaged over `ss` x `ss` stratified points per texel (anti-aliased edges).
    pub fn from_fn(width: u32, height: u32, ss: u32, f: impl Fn(Vec3) -> [f32; 3]) -> EnvMap {
        let ss = ss.max(1);
        let inv = 1.0 / (ss * ss) as f32;
        let texels = stratified_sums(width, height, ss, |sum, uv| {
            let c = f(direction_of_uv(uv));
            for k in 0..3 {
                sum[k] += c[k] * inv;
            }
        });
        EnvMap::new(width, height, texels)
    }

    /// The texel index holding map-frame direction `d` (unit).
    #[inline]
    pub fn texel_index(&self, d: Vec3) -> usize {
        let uv = uv_of_direction(d);
        self.texel_index_uv(uv)
    }

    /// The texel index holding (u, v) in [0, 1]^2 (u wraps).
    #[inline]
    pub fn texel_index_uv(&self, uv: Vec2) -> usize {
        let (w, h) = (self.width as usize, self.height as usize);
        let x = ((uv.x * w as f32) as usize).min(w - 1);
        let y = ((uv.y * h as f32) as usize).min(h - 1);
        y * w + x
    }

    /// Texel (x, y) as linear sRGB.
    #[inline]
    pub fn texel(&self, x: u32, y: u32) -> [f32; 3] {
        self.texels[(y.min(self.height - 1) * self.width + x.min(self.width - 1)) as usize]
    }

    /// The solid angle of any texel of row `y` (sr).
    pub fn texel_solid_angle(&self, y: u32) -> f32 {
        let h = self.height as f32;
        let c0 = (PI * y as f32 / h).cos();
        let c1 = (PI * (y + 1) as f32 / h).cos();
        2.0 * PI / self.width as f32 * (c0 - c1)
    }

    /// Every texel's spectral form `[c0, c1, c2, scale]`: radiance at wavelength l is
    /// scale x S(c0 x^2 + c1 x + c2) x D65(l), x = (l - 360) / 470, S the Jakob-Hanika
    /// sigmoid. Computed on the first call (one fit per distinct chromaticity, quantised to
    /// 1/255 of the largest channel), then kept.
    pub fn spectral(&self) -> &[[f32; 4]] {
        self.spectral.get_or_init(|| {
            let mut cache = std::collections::HashMap::new();
            self.texels
                .iter()
                .map(|t| illuminant_coefficients(Rgb(*t), &mut cache))
                .collect()
        })
    }
}

/// The spectral form of an RGB light colour (see [`EnvMap::spectral`]); `cache` holds the
/// fits of quantised chromaticities already seen.
pub fn illuminant_coefficients(
    c: Rgb,
    cache: &mut std::collections::HashMap<[u8; 3], [f32; 3]>,
) -> [f32; 4] {
    let m = c.0.iter().copied().fold(0f32, f32::max);
    if !(m > 0.0 && m.is_finite()) {
        return [0.0; 4];
    }
    let q = c.0.map(|v| ((v / m).clamp(0.0, 1.0) * 255.0).round() as u8);
    if q[0] == q[1] && q[1] == q[2] {
        // Grey: the constant spectrum, exactly (upsample::illuminant's own rule).
        return [0.0, 0.0, f32::INFINITY, m];
    }
    let coeffs = *cache.entry(q).or_insert_with(|| {
        // upsample::illuminant: scale = 2 max, the reflectance fitted to c / scale.
        let target = q.map(|v| v as f32 / 255.0 * 0.5);
        match crate::color::upsample::reflectance_spectrum(target) {
            crate::color::upsample::SigmoidSpectrum::Sigmoid(k) => k.map(|v| v as f32),
            crate::color::upsample::SigmoidSpectrum::Constant(v) => [0.0, 0.0, inverse_sigmoid(v)],
        }
    });
    [coeffs[0], coeffs[1], coeffs[2], 2.0 * m]
}

fn inverse_sigmoid(s: f32) -> f32 {
    // S(z) = 1/2 + z / (2 sqrt(1 + z^2)) solved for z.
    let a = 2.0 * s - 1.0;
    if a >= 1.0 {
        f32::INFINITY
    } else if a <= -1.0 {
        f32::NEG_INFINITY
    } else {
        a / (1.0 - a * a).sqrt()
    }
}

/// A spectral form `[c0, c1, c2, scale]` read at four wavelengths.
#[inline]
pub fn eval_illuminant(k: [f32; 4], lambdas: &Wavelengths) -> Spectrum {
    if k[3] == 0.0 {
        return Spectrum::ZERO;
    }
    Spectrum(lambdas.0.map(|l| {
        let x =
            (l - crate::color::LAMBDA_MIN) / (crate::color::LAMBDA_MAX - crate::color::LAMBDA_MIN);
        let z = k[0] * x * x + k[1] * x + k[2];
        let s = if z.is_infinite() {
            if z > 0.0 {
                1.0
            } else {
                0.0
            }
        } else {
            0.5 + z / (2.0 * (1.0 + z * z).sqrt())
        };
        k[3] * s * crate::color::d65(l)
    }))
}

/// Where the environment's radiance comes from (besides the sun).
#[derive(Clone, Debug)]
pub enum EnvSource {
    /// The same radiance from every direction (linear sRGB, read as a light colour).
    Constant(Rgb),
    /// An equirectangular map, shared (a scene clone does not copy its texels).
    Map(Arc<EnvMap>),
}

/// A sun: a disc of constant radiance `radiance` (linear sRGB) seen under the angular
/// radius `angular_radius` (radians) around `direction` (map frame, unit, toward the sun).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunDisc {
    pub direction: Vec3,
    pub angular_radius: f32,
    pub radiance: Rgb,
}

impl SunDisc {
    /// cos of the angular radius.
    #[inline]
    pub fn cos_radius(&self) -> f32 {
        self.angular_radius.cos()
    }

    /// 1 - cos(angular radius), without cancellation.
    #[inline]
    pub fn one_minus_cos(&self) -> f32 {
        let s = self.angular_radius.sin();
        s * s / (1.0 + self.angular_radius.cos())
    }

    /// The disc's solid angle, sr.
    pub fn solid_angle(&self) -> f32 {
        2.0 * PI * self.one_minus_cos()
    }

    /// Does map-frame direction `d` (unit) see the disc?
    #[inline]
    pub fn covers(&self, d: Vec3) -> bool {
        // 1 - cos(angle) compared in the form that keeps precision for a 0.27 degree disc.
        let diff = (d - self.direction).length_squared();
        0.5 * diff <= self.one_minus_cos()
    }
}

/// An environment emitter (see the module's page).
#[derive(Clone, Debug)]
pub struct Environment {
    /// What the scene file called it ("studio", "sky", a file name, "constant").
    pub label: String,
    pub source: EnvSource,
    pub sun: Option<SunDisc>,
    pub scale: f32,
    /// Map frame -> world (orthonormal). See [`Environment::orient`].
    pub orientation: Mat3,
    pub visible_to_camera: bool,
    /// Spectral forms of the constant radiance and the sun (made once, on request).
    spectral_consts: OnceLock<([f32; 4], [f32; 4])>,
}

impl Environment {
    /// An environment from its source: scale 1, map up along world +Y, no rotation,
    /// visible to the camera, no sun.
    pub fn new(label: impl Into<String>, source: EnvSource) -> Environment {
        Environment {
            label: label.into(),
            source,
            sun: None,
            scale: 1.0,
            orientation: Mat3::IDENTITY,
            visible_to_camera: true,
            spectral_consts: OnceLock::new(),
        }
    }

    /// A constant environment of radiance `rgb`.
    pub fn constant(rgb: Rgb) -> Environment {
        Environment::new("constant", EnvSource::Constant(rgb))
    }

    /// The orientation for an up axis and a turn of `rotation` radians about the map's up
    /// axis (counter-clockwise seen from above: a positive turn moves what was in front,
    /// -Z, toward -X).
    pub fn orientation_for(up: Up, rotation: f32) -> Mat3 {
        let turn = Mat3::from_rotation_y(rotation);
        let axis = match up {
            Up::Y => Mat3::IDENTITY,
            // Map +Y -> world +Z, map -Z (the panorama's centre) -> world +Y.
            Up::Z => Mat3::from_cols(Vec3::X, Vec3::Z, -Vec3::Y),
        };
        axis * turn
    }

    /// Set the orientation from an up axis and a rotation about it (radians).
    pub fn orient(&mut self, up: Up, rotation: f32) {
        self.orientation = Environment::orientation_for(up, rotation);
    }

    /// World direction -> map frame.
    #[inline]
    pub fn to_map(&self, world: Vec3) -> Vec3 {
        self.orientation.transpose() * world
    }

    /// Map frame -> world direction.
    #[inline]
    pub fn to_world(&self, map: Vec3) -> Vec3 {
        self.orientation * map
    }

    /// The sun's direction in world space, if there is a sun.
    pub fn sun_direction(&self) -> Option<Vec3> {
        self.sun.map(|s| self.to_world(s.direction))
    }

    /// The map, if the source is one.
    pub fn map(&self) -> Option<&EnvMap> {
        match &self.source {
            EnvSource::Map(m) => Some(m),
            EnvSource::Constant(_) => None,
        }
    }

    /// Prepare what evaluations in `mode` need (the spectral forms of the texels, the
    /// constant and the sun), so that no evaluation fits a spectrum. Renderers call this
    /// once before they start; calling it again is free.
    pub fn prepare(&self, mode: ColorMode) {
        if mode == ColorMode::Spectral {
            self.spectral_consts();
            if let Some(m) = self.map() {
                m.spectral();
            }
        }
    }

    fn spectral_consts(&self) -> &([f32; 4], [f32; 4]) {
        self.spectral_consts.get_or_init(|| {
            let mut cache = std::collections::HashMap::new();
            let c = match &self.source {
                EnvSource::Constant(rgb) => illuminant_coefficients(*rgb, &mut cache),
                EnvSource::Map(_) => [0.0; 4],
            };
            let s = self.sun.map_or([0.0; 4], |s| {
                illuminant_coefficients(s.radiance, &mut cache)
            });
            (c, s)
        })
    }

    /// Radiance arriving from world direction `dir` (unit, pointing away from the scene),
    /// in the lanes of `ctx`, scale and sun included.
    #[inline]
    pub fn radiance(&self, dir: Vec3, ctx: &EvalContext) -> Spectrum {
        self.radiance_parts(dir, ctx, true)
    }

    /// As [`Environment::radiance`] without the sun's disc (what the map's distribution
    /// samples; the sun is sampled on its own).
    #[inline]
    pub fn radiance_without_sun(&self, dir: Vec3, ctx: &EvalContext) -> Spectrum {
        self.radiance_parts(dir, ctx, false)
    }

    fn radiance_parts(&self, dir: Vec3, ctx: &EvalContext, with_sun: bool) -> Spectrum {
        let d = self.to_map(dir);
        let spectral = ctx.mode == ColorMode::Spectral;
        let mut l = match &self.source {
            EnvSource::Constant(rgb) => {
                if spectral {
                    eval_illuminant(self.spectral_consts().0, &ctx.lambdas)
                } else {
                    rgb.to_spectrum()
                }
            }
            EnvSource::Map(m) => {
                let i = m.texel_index(d);
                if spectral {
                    eval_illuminant(m.spectral()[i], &ctx.lambdas)
                } else {
                    Spectrum::from(m.texels[i])
                }
            }
        };
        if with_sun {
            if let Some(sun) = &self.sun {
                if sun.covers(d) {
                    l += if spectral {
                        eval_illuminant(self.spectral_consts().1, &ctx.lambdas)
                    } else {
                        sun.radiance.to_spectrum()
                    };
                }
            }
        }
        l * self.scale
    }

    /// The sun's radiance in the lanes of `ctx`, scale included (zero without a sun).
    pub fn sun_radiance(&self, ctx: &EvalContext) -> Spectrum {
        match &self.sun {
            None => Spectrum::ZERO,
            Some(s) => {
                let l = if ctx.mode == ColorMode::Spectral {
                    eval_illuminant(self.spectral_consts().1, &ctx.lambdas)
                } else {
                    s.radiance.to_spectrum()
                };
                l * self.scale
            }
        }
    }

    /// Radiance from world direction `dir` in linear sRGB (RGB mode), scale and sun included.
    pub fn radiance_rgb(&self, dir: Vec3) -> [f32; 3] {
        let s = self.radiance(dir, &EvalContext::RGB);
        [s[0], s[1], s[2]]
    }
}

/// The names of the built-in environments ([`named`]).
pub const BUILTIN_NAMES: [&str; 2] = ["studio", "sky"];

/// A built-in environment with its default parameters: `"studio"`
/// ([`crate::studio::studio_map`]) or `"sky"` ([`crate::sky::sky`] with
/// [`crate::sky::SkyParams::default`]).
pub fn named(name: &str) -> Option<Environment> {
    match name {
        "studio" => Some(Environment::new(
            "studio",
            EnvSource::Map(Arc::new(crate::studio::studio_map(
                crate::studio::STUDIO_WIDTH,
            ))),
        )),
        "sky" => crate::sky::sky(&crate::sky::SkyParams::default(), crate::sky::SKY_WIDTH).ok(),
        _ => None,
    }
}

/// The largest difference, in radians, between an angle of [`uv_of_direction`] and the exact
/// angle of the same f32 direction (tested below on a dense set of directions).
pub const MAX_ANGLE_ERROR: f32 = 1e-6;

/// A `width` x `height` map's texels, row by row, each the sum that `add` accumulates over
/// the centres of the texel's `ss` x `ss` strata, given as (u, v) in [0, 1]^2: the box
/// filter of [`EnvMap::from_fn`] and of the image-based lighting's resampling.
pub(crate) fn stratified_sums(
    width: u32,
    height: u32,
    ss: u32,
    mut add: impl FnMut(&mut [f32; 3], Vec2),
) -> Vec<[f32; 3]> {
    let mut texels = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0.0f32; 3];
            for j in 0..ss {
                for i in 0..ss {
                    let u = (x as f32 + (i as f32 + 0.5) / ss as f32) / width as f32;
                    let v = (y as f32 + (j as f32 + 0.5) / ss as f32) / height as f32;
                    add(&mut sum, Vec2::new(u, v));
                }
            }
            texels.push(sum);
        }
    }
    texels
}

/// (u, v) of a map-frame direction (not necessarily unit), in [0, 1) x [0, 1]: the inverse of
/// [`direction_of_uv`], with both angles within [`MAX_ANGLE_ERROR`] of the exact ones.
///
/// Every environment lookup of both renderers goes through here (each glossy part of each
/// lit raster pixel, every background pixel, every escaped path and every pdf of the map's
/// sampler), so the angles come from one polynomial arctangent rather than the C library's
/// `acos` and `atan2`, whose calls were the largest single cost of the raster's
/// environment frame (docs/bench-log.md): `theta = atan2(sqrt(x^2 + z^2), y)` (the angle of
/// `acos(y)` for a unit direction, and better conditioned near the poles) and
/// `phi = atan2(-x, z)`. The error bound is 1/3000 of a texel of a 2048-wide map (0.003 rad
/// per texel), so a direction reads the texel of its exact angles except within that
/// distance of a texel's edge, where it may read the neighbour; the f32 library functions
/// have the same kind of edge (near the poles a larger one). The map's sampler stays
/// consistent with the lookup because both use this function: a sampled direction's pdf is
/// the pdf of the texel that [`EnvMap::texel_index`] reads for it.
#[inline]
pub fn uv_of_direction(d: Vec3) -> Vec2 {
    let theta = polynomial_atan2((d.x * d.x + d.z * d.z).sqrt(), d.y);
    // phi with sin(phi) = -x / sin(theta), cos(phi) = z / sin(theta).
    let mut phi = polynomial_atan2(-d.x, d.z);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let u = phi * (0.5 / PI);
    Vec2::new(if u >= 1.0 { 0.0 } else { u }, theta * (1.0 / PI))
}

/// Coefficients of `atan(a) ~ a (c0 + c1 a^2 + ... + c6 a^12)` on [0, 1]: a minimax fit to
/// atan made for this module (Lawson's iteration on least squares over 2000 Chebyshev
/// nodes), 2.5e-7 rad from atan in exact arithmetic.
const ATAN: [f32; 7] = [
    0.999_996_1,
    -0.333_173_7,
    0.198_078_2,
    -0.132_333_5,
    0.079_623_74,
    -0.033_604_235,
    0.006_811_788,
];

/// atan2(y, x) in (-pi, pi], within [`MAX_ANGLE_ERROR`]; 0 at the origin. The polynomial
/// covers [0, 1]; the whole circle follows from the octant symmetries
/// `atan(1/a) = pi/2 - atan(a)`, `atan2(y, -x) = pi - atan2(y, x)` and oddness.
#[inline]
fn polynomial_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::FRAC_PI_2;
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ay > ax { (ax, ay) } else { (ay, ax) };
    let a = if hi > 0.0 { lo / hi } else { 0.0 };
    let s = a * a;
    let p = ATAN[0]
        + s * (ATAN[1]
            + s * (ATAN[2] + s * (ATAN[3] + s * (ATAN[4] + s * (ATAN[5] + s * ATAN[6])))));
    let mut r = a * p;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// The map-frame direction at (u, v) (see the module's conventions).
#[inline]
pub fn direction_of_uv(uv: Vec2) -> Vec3 {
    let phi = 2.0 * PI * uv.x;
    let theta = PI * uv.y;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vec3::new(-st * sp, ct, st * cp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_and_direction_are_inverse_and_the_centre_looks_along_minus_z() {
        assert!((direction_of_uv(Vec2::new(0.5, 0.5)) - (-Vec3::Z)).length() < 1e-6);
        assert!((direction_of_uv(Vec2::new(0.75, 0.5)) - Vec3::X).length() < 1e-6);
        assert!((direction_of_uv(Vec2::new(0.0, 0.5)) - Vec3::Z).length() < 1e-6);
        assert!((direction_of_uv(Vec2::new(0.3, 0.0)) - Vec3::Y).length() < 1e-6);
        for i in 1..40 {
            for j in 0..40 {
                let uv = Vec2::new(j as f32 / 40.0 + 0.01, i as f32 / 40.0);
                let back = uv_of_direction(direction_of_uv(uv));
                assert!((back - uv).length() < 1e-4, "{uv} -> {back}");
            }
        }
    }

    /// Directions from a fine spiral over the sphere, plus the axes and the seams.
    fn spiral_directions() -> Vec<Vec3> {
        let n = 200_000;
        let golden = PI * (3.0 - 5f32.sqrt());
        let mut out: Vec<Vec3> = (0..n)
            .map(|i| {
                let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
                let r = (1.0 - y * y).sqrt();
                let phi = golden * i as f32;
                Vec3::new(r * phi.cos(), y, r * phi.sin())
            })
            .collect();
        out.extend([Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]);
        out.extend([Vec3::new(1e-7, 0.0, 1.0), Vec3::new(-1e-7, 0.0, 1.0)]);
        out
    }

    #[test]
    fn the_angles_are_exact_within_the_bound() {
        // Against the angles of the same f32 direction computed in f64 (the library's f32
        // acos near the poles is itself off by more than this bound).
        use std::f64::consts::PI as PI64;
        let mut worst: f64 = 0.0;
        for d in spiral_directions() {
            let d = d.normalize();
            let (x, y, z) = (d.x as f64, d.y as f64, d.z as f64);
            let theta = (x * x + z * z).sqrt().atan2(y);
            let phi = (-x).atan2(z).rem_euclid(2.0 * PI64);
            let uv = uv_of_direction(d);
            let dv = (uv.y as f64 * PI64 - theta).abs();
            // u wraps at 1: compare on the circle; an error in phi moves the direction by
            // sin(theta) times as much (nothing at a pole, where phi is arbitrary).
            let du = (uv.x as f64 * 2.0 * PI64 - phi).abs();
            let du = du.min(2.0 * PI64 - du) * theta.sin();
            worst = worst.max(dv).max(du);
            assert!(
                (0.0..1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y),
                "{d}"
            );
        }
        let worst = worst as f32;
        assert!(worst <= MAX_ANGLE_ERROR, "worst angle error {worst} rad");
        // The bound is tight enough to mean something: the polynomial is not exact.
        assert!(worst > 1e-8, "{worst}");
    }

    #[test]
    fn a_direction_of_any_length_maps_as_its_unit_direction() {
        for d in spiral_directions().into_iter().step_by(997) {
            let (a, b) = (uv_of_direction(d), uv_of_direction(d * 37.5));
            assert!((a - b).abs().max_element() < 1e-6, "{d}: {a} vs {b}");
        }
    }

    #[test]
    fn polynomial_atan2_keeps_the_quadrants() {
        for (y, x) in [
            (1.0, 1.0),
            (1.0, -1.0),
            (-1.0, -1.0),
            (-1.0, 1.0),
            (0.0, -1.0),
            (0.3, 2.0),
            (-2.0, 0.1),
        ] {
            let (f, e) = (polynomial_atan2(y, x), f32::atan2(y, x));
            assert!((f - e).abs() < 1e-6, "atan2({y}, {x}) = {f}, not {e}");
        }
        assert_eq!(polynomial_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn orientation_up_z_and_rotation() {
        let m = Environment::orientation_for(Up::Z, 0.0);
        assert!((m * Vec3::Y - Vec3::Z).length() < 1e-6);
        assert!((m * -Vec3::Z - Vec3::Y).length() < 1e-6);
        assert!((m.determinant() - 1.0).abs() < 1e-6);
        let r = Environment::orientation_for(Up::Y, PI / 2.0);
        // A quarter turn moves the front (-Z) to -X.
        assert!((r * -Vec3::Z - (-Vec3::X)).length() < 1e-6);
        let mut e = Environment::constant(Rgb::WHITE);
        e.orient(Up::Z, 0.3);
        let w = Vec3::new(0.3, -0.5, 0.8).normalize();
        assert!((e.to_world(e.to_map(w)) - w).length() < 1e-6);
    }

    #[test]
    fn map_lookup_is_the_texel_holding_the_direction() {
        let (w, h) = (8u32, 4u32);
        let texels = (0..w * h).map(|i| [i as f32, 0.0, 0.0]).collect();
        let env = Environment::new("t", EnvSource::Map(Arc::new(EnvMap::new(w, h, texels))));
        for y in 0..h {
            for x in 0..w {
                let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let l = env.radiance(direction_of_uv(uv), &EvalContext::RGB);
                assert_eq!(l[0], (y * w + x) as f32);
            }
        }
        let total: f32 = (0..h)
            .map(|y| env.map().unwrap().texel_solid_angle(y) * w as f32)
            .sum();
        assert!((total - 4.0 * PI).abs() < 1e-4);
    }

    #[test]
    fn spectral_texels_integrate_back_to_their_rgb() {
        // A coloured texel read as spectra at 1 nm and integrated against the observer gives
        // back (nearly) its RGB, as an RGB light colour does.
        let map = EnvMap::new(2, 1, vec![[0.8, 0.3, 0.1], [2.0, 2.0, 2.0]]);
        let k = map.spectral();
        for (t, k) in map.texels.iter().zip(k) {
            let rgb = crate::color::emission_to_srgb(|l| {
                eval_illuminant(*k, &Wavelengths([l; 4]))[0] as f64
            });
            for c in 0..3 {
                assert!(
                    (rgb[c] as f32 - t[c]).abs() < 0.02 * t[0].max(1.0),
                    "{t:?} -> {rgb:?}"
                );
            }
        }
    }

    #[test]
    fn the_sun_disc_adds_its_radiance_inside_its_radius_only() {
        let mut env = Environment::constant(Rgb([0.1, 0.1, 0.1]));
        let dir = Vec3::new(0.0, 1.0, -1.0).normalize();
        env.sun = Some(SunDisc {
            direction: dir,
            angular_radius: 0.01,
            radiance: Rgb([100.0, 100.0, 100.0]),
        });
        env.scale = 2.0;
        let ctx = EvalContext::RGB;
        assert!((env.radiance(dir, &ctx)[1] - 200.2).abs() < 1e-3);
        let off = Frame::from_normal(dir);
        let inside = (dir + off.s * 0.009).normalize();
        let outside = (dir + off.s * 0.011).normalize();
        assert!(env.radiance(inside, &ctx)[0] > 100.0);
        assert!((env.radiance(outside, &ctx)[0] - 0.2).abs() < 1e-6);
        assert!((env.radiance_without_sun(dir, &ctx)[0] - 0.2).abs() < 1e-6);
    }

    use crate::math::Frame;
}
