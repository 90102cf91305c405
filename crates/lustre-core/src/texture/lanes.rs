//! A texture looked up at several points at once (the lanes of a renderer's batch): the
//! texture's kind, a uniform image and a pattern's inputs found once for all of them, then
//! each point's value by the operations of [`Texture::eval`], so each has its bits. Where
//! the processor has AVX2, an image ([`super::lane_image`]) and a checker or a grid
//! ([`super::lane_patterns`]) compute their lanes in SIMD registers; the other kinds, and
//! every kind elsewhere, go lane by lane.

#[cfg(target_arch = "x86_64")]
use super::lane_patterns;
use super::{blend, procedural, TexPoint, Texture};
use crate::lanes::{LANES, M8};

impl Texture {
    /// [`Texture::eval`]'s first `N` channels (`N` <= 3; `N` = 1 is
    /// [`Texture::eval_scalar`]) at `points[l]` for each lane `l` of `active`, into
    /// `out[l]`; the other lanes of `out` are left as they are.
    #[inline]
    pub fn eval_lanes<const N: usize>(
        &self,
        points: &[TexPoint; LANES],
        active: M8,
        out: &mut [[f64; N]; LANES],
    ) {
        match self {
            Texture::Constant(c) => {
                let v = std::array::from_fn(|k| c.rgb[k]);
                active.lanes().for_each(|l| out[l] = v);
            }
            Texture::Image(img) => match img.map.uniform() {
                Some(t) => {
                    let v = std::array::from_fn(|k| t[k] as f64);
                    active.lanes().for_each(|l| out[l] = v);
                }
                None => img.read_lanes::<N>(points, active, out),
            },
            Texture::Checker {
                a,
                b,
                transform,
                filter,
            } => {
                #[cfg(target_arch = "x86_64")]
                if super::simd::avx2() {
                    let pattern = lane_patterns::Pattern::Checker(*filter);
                    let one_point = |p: &TexPoint| self.eval_channels::<N>(p);
                    // SAFETY: the processor has AVX2.
                    unsafe {
                        lane_patterns::eval::<N>(
                            pattern,
                            transform,
                            [a, b],
                            points,
                            active,
                            out,
                            one_point,
                        )
                    };
                    return;
                }
                for l in active.lanes() {
                    let w = procedural::checker_weight(&transform.apply(&points[l]), *filter);
                    out[l] = blend::<N>(a, b, w, &points[l]);
                }
            }
            Texture::Grid {
                line,
                fill,
                width,
                transform,
                filter,
            } => {
                #[cfg(target_arch = "x86_64")]
                if super::simd::avx2() {
                    let pattern = lane_patterns::Pattern::Grid {
                        width: *width,
                        filter: *filter,
                    };
                    let one_point = |p: &TexPoint| self.eval_channels::<N>(p);
                    // SAFETY: the processor has AVX2.
                    unsafe {
                        lane_patterns::eval::<N>(
                            pattern,
                            transform,
                            [fill, line],
                            points,
                            active,
                            out,
                            one_point,
                        )
                    };
                    return;
                }
                for l in active.lanes() {
                    let q = transform.apply(&points[l]);
                    let w = procedural::grid_line_weight(&q, *width, *filter);
                    out[l] = blend::<N>(fill, line, w, &points[l]);
                }
            }
            _ => active
                .lanes()
                .for_each(|l| out[l] = self.eval_channels::<N>(&points[l])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::mip::MipMap;
    use super::super::{Filter, ImageTexture, UvTransform, Wrap};
    use super::*;
    use crate::math::Vec2;
    use std::sync::Arc;

    /// Every kind of texture (a constant, a uniform and a varying image, checkers and grids
    /// filtered and point-sampled with constant and textured inputs, a scale, a mix, a
    /// clamp) at random points and footprints, random lane masks: each chosen lane has
    /// `eval`'s and `eval_scalar`'s bits, the others are left as they were.
    #[test]
    fn the_lanes_lookups_have_the_one_point_bits() {
        let mut seed = 4711u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let texels = (0..37 * 20)
            .map(|i| {
                [
                    0.1 + 0.8 * (i % 37) as f32 / 36.0,
                    (i % 7) as f32 / 7.0,
                    0.3,
                ]
            })
            .collect();
        let rotated = UvTransform {
            scale: Vec2::new(3.0, 2.0),
            rotation: 0.3,
            ..UvTransform::default()
        };
        let image_with = |map: MipMap, filter, wrap, transform| {
            Texture::Image(ImageTexture {
                map: Arc::new(map),
                wrap,
                filter,
                transform,
                source: "test".into(),
            })
        };
        let image = |map, filter| image_with(map, filter, Wrap::Mirror, rotated);
        let varying = image(MipMap::build(37, 20, texels), Filter::Trilinear);
        let uniform = image(
            MipMap::build(4, 4, vec![[0.25, 0.5, 0.75]; 16]),
            Filter::Trilinear,
        );
        // Power-of-two and thin images in every wrap mode, filtered and not, with the
        // identity, a scale alone and a rotation.
        let random_texels = |n: usize, rnd: &mut dyn FnMut() -> f32| {
            (0..n).map(|_| [rnd(), rnd(), rnd()]).collect::<Vec<_>>()
        };
        let mut images = Vec::new();
        for (w, h) in [(64, 32), (1, 5), (16, 16)] {
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                for (filter, transform) in [
                    (Filter::Trilinear, UvTransform::default()),
                    (
                        Filter::Trilinear,
                        UvTransform {
                            scale: Vec2::new(2.0, 0.5),
                            ..UvTransform::default()
                        },
                    ),
                    (Filter::Bilinear, rotated),
                ] {
                    let map = MipMap::build(w, h, random_texels(w * h, &mut rnd));
                    images.push(image_with(map, filter, wrap, transform));
                }
            }
        }
        // A single level read trilinearly, a clamped image of odd sides, far repeats of a
        // power-of-two image, and texels of -0, subnormals and huge values.
        images.push(image(
            MipMap::single(16, 8, random_texels(128, &mut rnd)),
            Filter::Trilinear,
        ));
        images.push(image_with(
            MipMap::build(37, 20, random_texels(740, &mut rnd)),
            Filter::Trilinear,
            Wrap::Clamp,
            rotated,
        ));
        images.push(image_with(
            MipMap::build(32, 32, random_texels(1024, &mut rnd)),
            Filter::Trilinear,
            Wrap::Repeat,
            UvTransform {
                scale: Vec2::splat(3.0e5),
                offset: Vec2::new(-1.0e6, 2.5e5),
                rotation: 0.0,
            },
        ));
        let odd_texels: Vec<[f32; 3]> = (0..256)
            .map(|i| match i % 4 {
                0 => [-0.0, 0.0, 1.0e-40],
                1 => [3.0e38, -0.0, 0.5],
                2 => [rnd(), -1.0e-39, -0.0],
                _ => [rnd(), rnd(), rnd()],
            })
            .collect();
        for wrap in [Wrap::Repeat, Wrap::Mirror] {
            images.push(image_with(
                MipMap::build(16, 16, odd_texels.clone()),
                Filter::Trilinear,
                wrap,
                UvTransform::default(),
            ));
        }
        let k = |c: f64| Box::new(Texture::constant([c, 0.5 * c, 0.25]));
        let uv = |s: f32| UvTransform {
            scale: Vec2::splat(s),
            ..UvTransform::default()
        };
        let mut textures = vec![*k(0.4), varying.clone(), uniform.clone()];
        textures.extend(images);
        for filter in [Filter::Trilinear, Filter::Bilinear] {
            textures.push(Texture::Checker {
                a: k(0.8),
                b: Box::new(varying.clone()),
                transform: uv(4.0),
                filter,
            });
            textures.push(Texture::Checker {
                a: k(0.8),
                b: k(0.3),
                transform: rotated,
                filter,
            });
            textures.push(Texture::Grid {
                line: k(0.2),
                fill: k(0.6),
                width: 0.1,
                transform: uv(8.0),
                filter,
            });
            textures.push(Texture::Grid {
                line: Box::new(varying.clone()),
                fill: k(0.6),
                width: 0.3,
                transform: rotated,
                filter,
            });
            // Cells beyond 2^50 (read point by point) and between 2^40 and 2^50.
            for s in [1.0e15, 3.0e12] {
                textures.push(Texture::Checker {
                    a: k(0.8),
                    b: k(0.3),
                    transform: uv(s),
                    filter,
                });
                textures.push(Texture::Grid {
                    line: k(0.2),
                    fill: k(0.6),
                    width: 0.25,
                    transform: uv(s),
                    filter,
                });
            }
        }
        textures.push(Texture::Scale {
            a: Box::new(varying.clone()),
            b: k(0.5),
        });
        textures.push(Texture::Mix {
            a: k(0.1),
            b: Box::new(uniform),
            amount: Box::new(textures[3].clone()),
        });
        textures.push(Texture::Clamp {
            input: Box::new(varying),
            min: 0.2,
            max: 0.6,
        });
        for t in &textures {
            for i in 0..200 {
                // Footprints from under a texel to past the image, and now and then a
                // non-finite coordinate or footprint.
                // Some rounds without footprints, some on the grid of eighths (points on
                // cell edges and lines).
                let scale = [0.3, 0.003, 3.0, 0.0][i % 4];
                let thin = if i % 4 == 3 { 0.0 } else { 0.01 };
                let mut points: [TexPoint; LANES] = std::array::from_fn(|_| TexPoint {
                    uv: Vec2::new(rnd() * 6.0 - 3.0, rnd() * 6.0 - 3.0),
                    duv_dx: Vec2::new(rnd() * rnd() * scale, rnd() * thin),
                    duv_dy: Vec2::new(rnd() * thin, -rnd() * rnd() * scale),
                });
                if i % 7 == 0 {
                    for p in &mut points {
                        p.uv = (p.uv * 8.0).round() / 8.0;
                    }
                }
                if i % 17 == 0 {
                    points[i % LANES].uv.x = f32::NAN;
                    points[(i + 3) % LANES].duv_dx.y = f32::INFINITY;
                    points[(i + 5) % LANES].uv.y = 3.0e30;
                }
                let on: [bool; LANES] = std::array::from_fn(|_| rnd() < 0.7);
                let active = M8::from_fn(|l| on[l]);
                let mut colour = [[-1.0; 3]; LANES];
                let mut scalar = [[-1.0; 1]; LANES];
                t.eval_lanes::<3>(&points, active, &mut colour);
                t.eval_lanes::<1>(&points, active, &mut scalar);
                for l in 0..LANES {
                    let (want, want_scalar) = if on[l] {
                        (t.eval(&points[l]), t.eval_scalar(&points[l]))
                    } else {
                        ([-1.0; 3], -1.0)
                    };
                    let p = &points[l];
                    assert_eq!(
                        colour[l].map(f64::to_bits),
                        want.map(f64::to_bits),
                        "{t:?} {p:?}"
                    );
                    assert_eq!(scalar[l][0].to_bits(), want_scalar.to_bits(), "{t:?} {p:?}");
                }
            }
        }
    }
}
