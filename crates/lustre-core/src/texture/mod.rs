//! Textures: values that vary over a surface, looked up at a shading point's UV with the
//! footprint of the pixel there.
//!
//! A [`Texture`] is a small tree: constants, images (a [`mip::MipMap`], read from PNG or
//! OpenEXR by [`image_file`]), a checkerboard, a grid, and the product or the mix of two
//! inputs; image and pattern nodes carry a [`UvTransform`] and image nodes a [`Wrap`] mode.
//! Every lookup returns three channels in f64; a scalar parameter reads channel 0.
//!
//! **Spectral mode.** A colour lookup there ([`Texture::eval_spectral`]) also returns the
//! value's spectrum as a blend of precomputed texel spectra (see [`crate::color::texel`]):
//! an image's taps with the filter's weights (its pyramid holds every texel's
//! coefficients, made once), a constant's spectrum made when the constant is, a checker's,
//! grid's or mix's two inputs blended with the pattern's weight, a scale by a grey as the
//! blend's weights times the grey. A scale of two colours is the product of their spectra,
//! a blend of more than [`crate::color::texel::BLEND_TERMS`] distinct texel spectra the mix
//! of two blends, and a clamp inside [0, 1] the spectrum clamped at each wavelength (see
//! [`crate::color::texel::TexelSpectrum`]): no lookup reads the coefficient table.
//!
//! Textures are model-agnostic: [`material::MaterialTextures`] names the parameters of a
//! material's lobes that a texture drives and, at a shading point whose looked-up values
//! changed, gives the lobe's model the new values: in place through the model's typed
//! slots ([`crate::brdf::Brdf::set_slot`]), or, for a parameter without a slot, by building
//! the model again from its base parameters with the values in their place. No model knows
//! that it is textured. See docs/textures.md for the scene syntax and the filtering rules.

pub mod footprint;
pub mod image_file;
mod lane_image;
pub mod lane_material;
#[cfg(target_arch = "x86_64")]
mod lane_patterns;
mod lanes;
pub mod material;
pub mod mip;
pub mod procedural;
pub mod relief;
#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(test)]
mod spectral_tests;

use crate::color::texel::{SpectralBlend, TexelCoeffs, TexelColor, TexelSpectrum};
use crate::math::Vec2;
use mip::MipMap;
use std::sync::Arc;

/// A shading point in texture space: UV and its screen-space derivatives (the footprint of
/// one pixel there). Zero derivatives ask for the finest level.
/// `repr(C)`: the lane lookups gather the eight points' fields by their offsets.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexPoint {
    pub uv: Vec2,
    pub duv_dx: Vec2,
    pub duv_dy: Vec2,
}

impl TexPoint {
    pub fn at(uv: Vec2) -> TexPoint {
        TexPoint {
            uv,
            ..TexPoint::default()
        }
    }

    /// A footprint covering the whole unit square of UV: a lookup reads the texture's
    /// mean (an image's coarsest mip level).
    pub fn whole() -> TexPoint {
        TexPoint {
            uv: Vec2::splat(0.5),
            duv_dx: Vec2::X,
            duv_dy: Vec2::Y,
        }
    }
}

/// What a lookup outside [0, 1] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// The image tiles the plane.
    #[default]
    Repeat,
    /// The edge texels extend outward.
    Clamp,
    /// Every other tile is mirrored, so tiles meet without a seam.
    Mirror,
}

impl Wrap {
    pub const NAMES: [&'static str; 3] = ["repeat", "clamp", "mirror"];
    pub fn parse(s: &str) -> Option<Wrap> {
        match s {
            "repeat" => Some(Wrap::Repeat),
            "clamp" => Some(Wrap::Clamp),
            "mirror" => Some(Wrap::Mirror),
            _ => None,
        }
    }

    /// The texel index in [0, n) that index `i` reads (n >= 1).
    #[inline(always)]
    pub fn index(self, i: i64, n: usize) -> usize {
        // Inside the image every mode reads the texel itself (no division on that path).
        if (i as u64) < n as u64 {
            return i as usize;
        }
        let n = n as i64;
        (match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n {
                    2 * n - 1 - m
                } else {
                    m
                }
            }
        }) as usize
    }
}

/// How an image is filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Filter {
    /// Bilinear on the image itself, whatever the footprint: aliases when minified.
    Bilinear,
    /// Trilinear on the mip pyramid from the footprint (patterns: their box-filtered
    /// integral over the footprint).
    #[default]
    Trilinear,
}

impl Filter {
    pub const NAMES: [&'static str; 2] = ["bilinear", "trilinear"];
    pub fn parse(s: &str) -> Option<Filter> {
        match s {
            "bilinear" | "none" => Some(Filter::Bilinear),
            "trilinear" | "mip" => Some(Filter::Trilinear),
            _ => None,
        }
    }
}

/// `uv' = R(rotation) (scale * uv) + offset`, applied to the derivatives' linear part too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub scale: Vec2,
    pub offset: Vec2,
    /// Radians, counter-clockwise in UV.
    pub rotation: f32,
}

impl Default for UvTransform {
    fn default() -> Self {
        UvTransform {
            scale: Vec2::ONE,
            offset: Vec2::ZERO,
            rotation: 0.0,
        }
    }
}

impl UvTransform {
    pub fn is_identity(&self) -> bool {
        *self == UvTransform::default()
    }

    #[inline]
    fn linear(&self, d: Vec2) -> Vec2 {
        let d = d * self.scale;
        if self.rotation == 0.0 {
            return d;
        }
        let (s, c) = self.rotation.sin_cos();
        Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y)
    }

    #[inline]
    pub fn apply(&self, p: &TexPoint) -> TexPoint {
        if self.is_identity() {
            return *p;
        }
        TexPoint {
            uv: self.linear(p.uv) + self.offset,
            duv_dx: self.linear(p.duv_dx),
            duv_dy: self.linear(p.duv_dy),
        }
    }
}

/// An image on a surface.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    pub map: Arc<MipMap>,
    pub wrap: Wrap,
    pub filter: Filter,
    pub transform: UvTransform,
    /// The file it came from, for messages.
    pub source: String,
}

impl ImageTexture {
    /// The first `N` channels of a lookup of an image that is not uniform.
    #[inline(always)]
    fn read<const N: usize>(&self, p: &TexPoint) -> [f64; N] {
        // v = 0 is the image's bottom row (OBJ, OpenGL and pbrt-v4 alike), and the rows are
        // stored top first.
        let mut q = self.transform.apply(p);
        q.uv.y = 1.0 - q.uv.y;
        match self.filter {
            Filter::Bilinear => self
                .map
                .level(0)
                .bilinear_channels::<N>(q.uv.x, q.uv.y, self.wrap),
            Filter::Trilinear => self.map.trilinear_channels::<N>(
                q.uv.x,
                q.uv.y,
                q.duv_dx.to_array(),
                q.duv_dy.to_array(),
                self.wrap,
            ),
        }
    }
}

/// A constant input: its value and the coefficients of its spectrum (made with it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantValue {
    pub rgb: [f64; 3],
    pub spectrum: TexelCoeffs,
}

/// A texture tree.
#[derive(Clone, Debug)]
pub enum Texture {
    /// Made with [`Texture::constant`].
    Constant(ConstantValue),
    Image(ImageTexture),
    /// Unit squares of `a` and `b` (a where floor(u) + floor(v) is even).
    Checker {
        a: Box<Texture>,
        b: Box<Texture>,
        transform: UvTransform,
        filter: Filter,
    },
    /// Lines of `line` of width `width` (a fraction of the unit cell) on `fill`, along the
    /// integer u and v.
    Grid {
        line: Box<Texture>,
        fill: Box<Texture>,
        width: f64,
        transform: UvTransform,
        filter: Filter,
    },
    /// The channel-wise product of two inputs.
    Scale {
        a: Box<Texture>,
        b: Box<Texture>,
    },
    /// `a + amount (b - a)` channel-wise.
    Mix {
        a: Box<Texture>,
        b: Box<Texture>,
        amount: Box<Texture>,
    },
    /// The input clamped to [min, max] (the loader adds it when a texture's range exceeds
    /// its parameter's).
    Clamp {
        input: Box<Texture>,
        min: f64,
        max: f64,
    },
}

impl Texture {
    /// A constant, with its spectrum's coefficients (one table lookup, here, once).
    pub fn constant(rgb: [f64; 3]) -> Texture {
        Texture::Constant(ConstantValue {
            rgb,
            spectrum: TexelCoeffs::of_rgb(rgb.map(|v| v as f32)),
        })
    }

    /// The value at a shading point with its spectrum (spectral mode): `rgb` is
    /// [`Texture::eval`]'s value bit for bit.
    pub fn eval_spectral(&self, p: &TexPoint) -> TexelColor {
        let (rgb, spectrum) = self.spectral(p);
        TexelColor { rgb, spectrum }
    }

    /// [`Texture::eval`] with the spectrum.
    fn spectral(&self, p: &TexPoint) -> ([f64; 3], TexelSpectrum) {
        match self {
            Texture::Constant(c) => (c.rgb, SpectralBlend::single(c.spectrum).into()),
            Texture::Image(img) => {
                let mut q = img.transform.apply(p);
                q.uv.y = 1.0 - q.uv.y;
                let (rgb, blend) = match img.filter {
                    Filter::Bilinear => img.map.bilinear_spectral(q.uv.x, q.uv.y, img.wrap),
                    Filter::Trilinear => img.map.trilinear_spectral(
                        q.uv.x,
                        q.uv.y,
                        q.duv_dx.to_array(),
                        q.duv_dy.to_array(),
                        img.wrap,
                    ),
                };
                // A lookup blends at most the eight taps of two levels, which one blend
                // holds (BLEND_TERMS >= 8, checked below).
                let blend = blend.expect("a trilinear lookup's taps fit one blend");
                (rgb, blend.into())
            }
            Texture::Checker {
                a,
                b,
                transform,
                filter,
            } => {
                let q = transform.apply(p);
                blend_spectral(a, b, procedural::checker_weight(&q, *filter), p)
            }
            Texture::Grid {
                line,
                fill,
                width,
                transform,
                filter,
            } => {
                let q = transform.apply(p);
                let w = procedural::grid_line_weight(&q, *width, *filter);
                blend_spectral(fill, line, w, p)
            }
            Texture::Scale { a, b } => {
                let ((x, sx), (y, sy)) = (a.spectral(p), b.spectral(p));
                let rgb = std::array::from_fn(|k| x[k] * y[k]);
                (rgb, TexelSpectrum::product(sx, sy))
            }
            Texture::Mix { a, b, amount } => {
                let t = amount.eval(p)[0];
                let ((x, sx), (y, sy)) = (a.spectral(p), b.spectral(p));
                let rgb = std::array::from_fn(|k| mip::lerp(x[k], y[k], t));
                (rgb, TexelSpectrum::lerp(sx, sy, t))
            }
            Texture::Clamp { input, min, max } => {
                let (v, s) = input.spectral(p);
                let clamped = v.map(|x| x.max(*min).min(*max));
                // Texel spectra are reflectances in [0, 1] already, and so is any convex
                // blend of them: a clamp to [0, 1] or wider keeps the spectrum; a narrower
                // one clamps it at every wavelength.
                let keeps = clamped == v || (*min <= 0.0 && *max >= 1.0);
                let s = if keeps {
                    s
                } else {
                    TexelSpectrum::Clamp(Arc::new(s), *min, *max)
                };
                (clamped, s)
            }
        }
    }

    /// The value at a shading point.
    pub fn eval(&self, p: &TexPoint) -> [f64; 3] {
        self.eval_channels::<3>(p)
    }

    /// Channel 0 of [`Texture::eval`] bit for bit (a scalar parameter's value), with only
    /// that channel computed: an image blends one channel of its taps, a pattern, scale or
    /// mix reads one channel of its inputs.
    pub fn eval_scalar(&self, p: &TexPoint) -> f64 {
        self.eval_channels::<1>(p)[0]
    }

    /// The first `N` channels (`N` <= 3) of the value at a shading point, each channel
    /// computed by the same operations whatever `N` is, so a scalar lookup has the bits of
    /// the colour lookup's channel 0.
    #[inline]
    pub(super) fn eval_channels<const N: usize>(&self, p: &TexPoint) -> [f64; N] {
        match self {
            Texture::Constant(c) => std::array::from_fn(|k| c.rgb[k]),
            Texture::Image(img) => {
                // A uniform image's every lookup is its texel, bit for bit.
                if let Some(t) = img.map.uniform() {
                    return std::array::from_fn(|k| t[k] as f64);
                }
                img.read::<N>(p)
            }
            Texture::Checker {
                a,
                b,
                transform,
                filter,
            } => {
                let q = transform.apply(p);
                let w = procedural::checker_weight(&q, *filter);
                blend::<N>(a, b, w, p)
            }
            Texture::Grid {
                line,
                fill,
                width,
                transform,
                filter,
            } => {
                let q = transform.apply(p);
                let w = procedural::grid_line_weight(&q, *width, *filter);
                blend::<N>(fill, line, w, p)
            }
            Texture::Scale { a, b } => {
                let (x, y) = (a.eval_channels::<N>(p), b.eval_channels::<N>(p));
                std::array::from_fn(|k| x[k] * y[k])
            }
            Texture::Mix { a, b, amount } => {
                let t = amount.eval_scalar(p);
                let (x, y) = (a.eval_channels::<N>(p), b.eval_channels::<N>(p));
                std::array::from_fn(|k| mip::lerp(x[k], y[k], t))
            }
            Texture::Clamp { input, min, max } => {
                let v = input.eval_channels::<N>(p);
                // `max(min)` then `min(max)` also maps a NaN to `min`.
                v.map(|x| x.max(*min).min(*max))
            }
        }
    }

    /// Bounds of every value the texture can return, per channel (for the range check at
    /// load time).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match self {
            Texture::Constant(c) => (c.rgb, c.rgb),
            Texture::Image(img) => img.map.channel_bounds(),
            Texture::Checker { a, b, .. } => union(a.bounds(), b.bounds()),
            Texture::Grid { line, fill, .. } => union(line.bounds(), fill.bounds()),
            Texture::Scale { a, b } => {
                let ((alo, ahi), (blo, bhi)) = (a.bounds(), b.bounds());
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for k in 0..3 {
                    let c = [
                        alo[k] * blo[k],
                        alo[k] * bhi[k],
                        ahi[k] * blo[k],
                        ahi[k] * bhi[k],
                    ];
                    lo[k] = c.iter().cloned().fold(f64::INFINITY, f64::min);
                    hi[k] = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                }
                (lo, hi)
            }
            // With the amount in [0, 1] the mix stays between its inputs; an amount outside
            // widens the range, which the bounds below cover by extrapolating both ends.
            Texture::Mix { a, b, amount } => {
                let (alo, ahi) = a.bounds();
                let (blo, bhi) = b.bounds();
                let (tlo, thi) = amount.bounds();
                let (t0, t1) = (tlo[0].min(0.0), thi[0].max(1.0));
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for k in 0..3 {
                    let c = [
                        mip::lerp(alo[k], blo[k], t0),
                        mip::lerp(alo[k], blo[k], t1),
                        mip::lerp(ahi[k], bhi[k], t0),
                        mip::lerp(ahi[k], bhi[k], t1),
                        mip::lerp(alo[k], bhi[k], t0),
                        mip::lerp(alo[k], bhi[k], t1),
                        mip::lerp(ahi[k], blo[k], t0),
                        mip::lerp(ahi[k], blo[k], t1),
                    ];
                    lo[k] = c.iter().cloned().fold(f64::INFINITY, f64::min);
                    hi[k] = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                }
                (lo, hi)
            }
            Texture::Clamp { input, min, max } => {
                let (lo, hi) = input.bounds();
                (
                    lo.map(|v| v.clamp(*min, *max)),
                    hi.map(|v| v.clamp(*min, *max)),
                )
            }
        }
    }
}

/// A pattern's blend of its two inputs by the weight `w` of `b`, first `N` channels; an
/// input is read only where its weight is not zero, and a constant input is read here (a
/// pattern's inputs mostly are).
#[inline(always)]
fn blend<const N: usize>(a: &Texture, b: &Texture, w: f64, p: &TexPoint) -> [f64; N] {
    let input = |t: &Texture| match t {
        Texture::Constant(c) => std::array::from_fn(|k| c.rgb[k]),
        other => other.eval_channels::<N>(p),
    };
    if w <= 0.0 {
        input(a)
    } else if w >= 1.0 {
        input(b)
    } else {
        let (x, y) = (input(a), input(b));
        std::array::from_fn(|k| mip::lerp(x[k], y[k], w))
    }
}

/// [`blend`] with the spectra.
#[inline]
fn blend_spectral(a: &Texture, b: &Texture, w: f64, p: &TexPoint) -> ([f64; 3], TexelSpectrum) {
    if w <= 0.0 {
        a.spectral(p)
    } else if w >= 1.0 {
        b.spectral(p)
    } else {
        let ((x, sx), (y, sy)) = (a.spectral(p), b.spectral(p));
        let rgb = std::array::from_fn(|k| mip::lerp(x[k], y[k], w));
        (rgb, TexelSpectrum::lerp(sx, sy, w))
    }
}

/// A trilinear lookup's eight taps fit one flat blend (`expect` in [`Texture::spectral`]).
const _: () = assert!(crate::color::texel::BLEND_TERMS >= 8);

fn union(a: ([f64; 3], [f64; 3]), b: ([f64; 3], [f64; 3])) -> ([f64; 3], [f64; 3]) {
    (
        std::array::from_fn(|k| a.0[k].min(b.0[k])),
        std::array::from_fn(|k| a.1[k].max(b.1[k])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_modes_index_as_documented() {
        let idx = |w: Wrap| (-5..9).map(|i| w.index(i, 4)).collect::<Vec<_>>();
        assert_eq!(
            idx(Wrap::Repeat),
            vec![3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]
        );
        assert_eq!(
            idx(Wrap::Clamp),
            vec![0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]
        );
        assert_eq!(
            idx(Wrap::Mirror),
            vec![3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]
        );
    }

    #[test]
    fn the_uv_transform_scales_rotates_and_offsets() {
        let t = UvTransform {
            scale: Vec2::new(2.0, 3.0),
            offset: Vec2::new(0.5, 0.0),
            rotation: std::f32::consts::FRAC_PI_2,
        };
        let p = t.apply(&TexPoint {
            uv: Vec2::new(1.0, 1.0),
            duv_dx: Vec2::new(1.0, 0.0),
            duv_dy: Vec2::ZERO,
        });
        // (2, 3) rotated a quarter turn is (-3, 2), plus the offset.
        assert!((p.uv - Vec2::new(-2.5, 2.0)).length() < 1e-6, "{p:?}");
        assert!((p.duv_dx - Vec2::new(0.0, 2.0)).length() < 1e-6, "{p:?}");
    }

    #[test]
    fn a_uniform_tree_equals_its_constant_exactly() {
        let c = [0.3, 0.55, 0.125];
        let k = || Box::new(Texture::constant(c));
        let trees = [
            Texture::Checker {
                a: k(),
                b: k(),
                transform: UvTransform::default(),
                filter: Filter::Trilinear,
            },
            Texture::Mix {
                a: k(),
                b: k(),
                amount: Box::new(Texture::constant([0.37; 3])),
            },
            Texture::Scale {
                a: k(),
                b: Box::new(Texture::constant([1.0; 3])),
            },
        ];
        for t in &trees {
            for i in 0..50 {
                let p = TexPoint {
                    uv: Vec2::new(i as f32 * 0.137 - 2.0, i as f32 * 0.071),
                    duv_dx: Vec2::new(0.01 * i as f32, 0.0),
                    duv_dy: Vec2::new(0.0, 0.3),
                };
                assert_eq!(t.eval(&p), c, "{t:?}");
            }
            assert_eq!(t.bounds(), (c, c));
        }
    }

    #[test]
    fn a_scalar_lookup_is_channel_0_of_the_colour_lookup_bit_for_bit() {
        // A 13 x 6 image whose channels differ at every texel, in each wrap mode and
        // filter, alone and under a checker, a grid, a scale, a mix and a clamp.
        let texels = (0..78)
            .map(|i| {
                let x = (i * 37 % 78) as f32 / 77.0;
                [x, 1.0 - x * x, 0.25 + 0.5 * x]
            })
            .collect();
        let map = Arc::new(MipMap::build(13, 6, texels));
        let image = |wrap, filter| {
            Box::new(Texture::Image(ImageTexture {
                map: map.clone(),
                wrap,
                filter,
                transform: UvTransform {
                    scale: Vec2::new(1.7, 2.3),
                    offset: Vec2::new(0.1, -0.2),
                    rotation: 0.3,
                },
                source: String::new(),
            }))
        };
        let k = |v: f64| Box::new(Texture::constant([v, 0.9 - v, 0.5]));
        let mut trees = Vec::new();
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            for filter in [Filter::Bilinear, Filter::Trilinear] {
                trees.push(*image(wrap, filter));
                trees.push(Texture::Checker {
                    a: image(wrap, filter),
                    b: k(0.3),
                    transform: UvTransform::default(),
                    filter,
                });
                trees.push(Texture::Grid {
                    line: k(0.7),
                    fill: image(wrap, filter),
                    width: 0.2,
                    transform: UvTransform::default(),
                    filter,
                });
                trees.push(Texture::Scale {
                    a: image(wrap, filter),
                    b: k(0.6),
                });
                trees.push(Texture::Mix {
                    a: k(0.1),
                    b: image(wrap, filter),
                    amount: image(wrap, filter),
                });
                trees.push(Texture::Clamp {
                    input: image(wrap, filter),
                    min: 0.2,
                    max: 0.6,
                });
            }
        }
        for t in &trees {
            for i in 0..400 {
                let p = TexPoint {
                    uv: Vec2::new(i as f32 * 0.0137 - 2.0, i as f32 * 0.0291 - 3.0),
                    duv_dx: Vec2::new(0.001 * (i % 23) as f32, 0.0003 * (i % 5) as f32),
                    duv_dy: Vec2::new(0.0, 0.002 * (i % 31) as f32),
                };
                assert_eq!(
                    t.eval_scalar(&p).to_bits(),
                    t.eval(&p)[0].to_bits(),
                    "{i} {t:?}"
                );
            }
        }
    }

    #[test]
    fn clamp_bounds_and_values_stay_in_range_and_nan_free() {
        let t = Texture::Clamp {
            input: Box::new(Texture::constant([-1.0, 0.5, f64::NAN])),
            min: 0.0,
            max: 1.0,
        };
        assert_eq!(t.eval(&TexPoint::default()), [0.0, 0.5, 0.0]);
    }
}
