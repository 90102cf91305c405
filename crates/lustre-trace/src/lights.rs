//! Area lights as the integrators see them: sampling a point toward a shading point, and the
//! density of that strategy for a point that BRDF sampling found (the other half of MIS).
//!
//! One light is picked per light sample with probability proportional to its power
//! (radiance x area, x2 when two-sided), then a point on it: uniformly by area for quads,
//! discs and emissive meshes (a triangle chosen by area), and uniformly in the cone of
//! directions a sphere subtends when the shading point is outside it (pbrt-v3 section
//! 14.2.2), which removes the sphere's back half from the estimator.
//!
//! Colour: each emitter keeps its radiance in RGB (its colour's RGB projection times its
//! radiance) and, for spectral renders, its emission spectrum tabulated at 1 nm, so that
//! reading it at a camera sample's four wavelengths ([`Emitters::le_at`],
//! [`Emitters::sample_at`]) is four table lookups. The choice of light is by RGB power, the
//! same for every wavelength.

use crate::accel::Accel;
use glam::{Vec2, Vec3};
use lustre_core::brdf::EvalContext;
use lustre_core::color::DenseSpectrum;
use lustre_core::light_shape::LightShape;
use lustre_core::math::Frame;
use lustre_core::sampling::{concentric_disk, uniform_sphere};
use lustre_core::scene::Scene;
use lustre_core::spectrum::{ColorMode, Spectrum};
use std::f32::consts::PI;

#[derive(Debug)]
enum EmShape {
    Quad {
        corner: Vec3,
        eu: Vec3,
        ev: Vec3,
        n: Vec3,
        area: f32,
    },
    Disc {
        center: Vec3,
        frame: Frame,
        radius: f32,
        area: f32,
    },
    Sphere {
        center: Vec3,
        radius: f32,
    },
    Mesh {
        object: usize,
        prims: Vec<u32>,
        /// Cumulative world areas, last = total.
        cdf: Vec<f32>,
        area: f32,
        /// `prims[k]` in world space, made once here rather than at every sample.
        tris: Vec<EmTriangle>,
    },
    /// Degenerate (zero area, bad object index): emits nothing and is never chosen.
    Nothing,
}

/// One triangle of an emissive mesh as its samples need it: [`Accel::world_triangle`] and,
/// where it is the same at every point of the triangle, the geometric normal
/// [`Accel::shading`] gives there (see [`Accel::constant_geometric_normal`]).
#[derive(Clone, Copy, Debug)]
struct EmTriangle {
    p: [Vec3; 3],
    /// The world face normal `world_triangle` returns (twice the area in length).
    n_world: Vec3,
    /// None: the normal depends on the point (a smooth mesh whose vertex normals lean
    /// across the face), and `Accel::shading` computes it per sample.
    ng: Option<Vec3>,
}

#[derive(Debug)]
struct Emitter {
    /// Radiance in RGB mode.
    le: Spectrum,
    /// Radiance against wavelength (spectral renders only).
    spd: Option<DenseSpectrum>,
    two_sided: bool,
    shape: EmShape,
}

/// A point sampled on a light, seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point toward the light point.
    pub wi: Vec3,
    pub p: Vec3,
    /// Front normal of the light at `p`.
    pub n: Vec3,
    /// Emitted radiance toward the shading point (zero from a one-sided light's back).
    pub le: Spectrum,
    /// Density per unit solid angle at the shading point, light selection included.
    pub pdf: f32,
}

#[derive(Debug)]
pub struct Emitters {
    list: Vec<Emitter>,
    /// Selection probabilities and their running sum.
    pmf: Vec<f32>,
    cdf: Vec<f32>,
    /// Whether any light can be sampled (the running sum ends above zero), asked at every
    /// path vertex and so answered once here.
    sampleable: bool,
}

impl Emitter {
    /// Radiance in the lanes of `ctx`.
    #[inline]
    fn radiance(&self, ctx: &EvalContext) -> Spectrum {
        match (&self.spd, ctx.mode) {
            (Some(spd), ColorMode::Spectral) => spd.sample(&ctx.lambdas),
            _ => self.le,
        }
    }
}

fn pick(cdf: &[f32], u: f32) -> usize {
    let total = *cdf.last().unwrap_or(&0.0);
    let target = u * total;
    cdf.partition_point(|&c| c <= target)
        .min(cdf.len().saturating_sub(1))
}

/// The triangle of a mesh light that `u.x` picks by area from the cumulative areas `cdf`
/// (whose last is `area`), with `u.x` stretched back to [0, 1) within that triangle's share.
fn pick_triangle(cdf: &[f32], area: f32, u: Vec2) -> (usize, Vec2) {
    let k = pick(cdf, u.x);
    let lo = if k == 0 { 0.0 } else { cdf[k - 1] };
    let width = cdf[k] - lo;
    let ux = if width > 0.0 {
        ((u.x * area - lo) / width).clamp(0.0, 0.999_999_94)
    } else {
        0.5
    };
    (k, Vec2::new(ux, u.y))
}

/// The point of triangle `t` that the uniform sample `u` maps to with the area-preserving
/// warp of pbrt-v3 eq. 13.14, with its barycentric coordinates b1 and b2.
fn point_on_triangle(t: [Vec3; 3], u: Vec2) -> (Vec3, f32, f32) {
    let su = u.x.sqrt();
    let (b1, b2) = (1.0 - su, u.y * su);
    (t[0] * (1.0 - b1 - b2) + t[1] * b1 + t[2] * b2, b1, b2)
}

/// From `x` to the point `p` of a light whose normal there is `n`: the unit direction, the
/// squared distance and the light's |cos| toward `x`, with which an area density becomes a
/// solid-angle one. None when `p` is `x` or the light is seen edge-on.
fn toward(x: Vec3, p: Vec3, n: Vec3) -> Option<(Vec3, f32, f32)> {
    let d = p - x;
    let dist2 = d.length_squared();
    if !(dist2 > 0.0) {
        return None;
    }
    let wi = d / dist2.sqrt();
    let cos_l = n.dot(-wi).abs();
    if !(cos_l > 0.0) {
        return None;
    }
    Some((wi, dist2, cos_l))
}

impl Emitters {
    /// The scene's area lights. A spectral `ctx` also tabulates each light's emission
    /// spectrum for [`Emitters::le_at`] and [`Emitters::sample_at`] (its wavelengths are not
    /// used); the plain [`Emitters::le`] and [`Emitters::sample`] answer in RGB.
    pub fn new(scene: &Scene, accel: &Accel, ctx: &EvalContext) -> Emitters {
        let mut list = Vec::with_capacity(scene.area_lights.len());
        for l in &scene.area_lights {
            let lit = l.radiance.is_finite() && l.radiance > 0.0;
            let le = if lit {
                (EvalContext::RGB.light(&l.color) * l.radiance).sanitized()
            } else {
                Spectrum::ZERO
            };
            let spd = (ctx.mode == ColorMode::Spectral).then(|| {
                DenseSpectrum::from_fn(|lambda| {
                    let c = EvalContext::spectral(lustre_core::spectrum::Wavelengths([lambda; 4]));
                    let v = c.light(&l.color)[0] * l.radiance;
                    if lit && v.is_finite() && v > 0.0 {
                        v
                    } else {
                        0.0
                    }
                })
            });
            let shape = match LightShape::of(&l.shape) {
                None => EmShape::Nothing,
                Some(LightShape::Quad {
                    corner,
                    eu,
                    ev,
                    cross,
                    area,
                }) => EmShape::Quad {
                    corner,
                    eu,
                    ev,
                    n: cross / area,
                    area,
                },
                Some(LightShape::Disc {
                    center,
                    normal,
                    radius,
                    area,
                }) => EmShape::Disc {
                    center,
                    frame: Frame::from_normal(normal),
                    radius,
                    area,
                },
                Some(LightShape::Sphere { center, radius }) => EmShape::Sphere { center, radius },
                Some(LightShape::Mesh { object }) => {
                    let mut prims = Vec::new();
                    let mut cdf = Vec::new();
                    let mut tris = Vec::new();
                    let mut sum = 0.0f64;
                    if let Some(mesh) = accel.mesh_of(object) {
                        for k in 0..mesh.indices.len() {
                            if let Some((p, n)) = accel.world_triangle(object, k) {
                                let a = 0.5 * n.length() as f64;
                                if a > 0.0 && a.is_finite() {
                                    sum += a;
                                    prims.push(k as u32);
                                    cdf.push(sum as f32);
                                    tris.push(EmTriangle {
                                        p,
                                        n_world: n,
                                        ng: accel.constant_geometric_normal(object, k, n),
                                    });
                                }
                            }
                        }
                    }
                    if sum > 0.0 {
                        EmShape::Mesh {
                            object,
                            prims,
                            cdf,
                            area: sum as f32,
                            tris,
                        }
                    } else {
                        EmShape::Nothing
                    }
                }
            };
            list.push(Emitter {
                le,
                spd,
                two_sided: l.two_sided,
                shape,
            });
        }
        let power: Vec<f32> = list
            .iter()
            .map(|e| {
                let area = match &e.shape {
                    EmShape::Quad { area, .. } | EmShape::Disc { area, .. } => *area,
                    EmShape::Mesh { area, .. } => *area,
                    EmShape::Sphere { radius, .. } => 4.0 * PI * radius * radius,
                    EmShape::Nothing => 0.0,
                };
                let sides = if e.two_sided { 2.0 } else { 1.0 };
                let p =
                    e.le.average(ColorMode::Spectral)
                        .max(e.le.average(ColorMode::Rgb))
                        * area
                        * sides;
                if p.is_finite() && p > 0.0 {
                    p
                } else {
                    0.0
                }
            })
            .collect();
        let total: f32 = power.iter().sum();
        let (pmf, cdf) = if total > 0.0 && total.is_finite() {
            let pmf: Vec<f32> = power.iter().map(|p| p / total).collect();
            let mut acc = 0.0;
            let cdf = power
                .iter()
                .map(|p| {
                    acc += p;
                    acc
                })
                .collect();
            (pmf, cdf)
        } else {
            (vec![0.0; power.len()], vec![0.0; power.len()])
        };
        let sampleable = matches!(cdf.last(), Some(&t) if t > 0.0);
        Emitters {
            list,
            pmf,
            cdf,
            sampleable,
        }
    }

    /// True when no light can be sampled (none, or all dark).
    #[inline]
    pub fn is_empty(&self) -> bool {
        !self.sampleable
    }

    /// Radiance (RGB) that light `i` emits from a point with front normal `n` toward `w`.
    #[inline]
    pub fn le(&self, i: usize, n: Vec3, w: Vec3) -> Spectrum {
        self.le_at(i, n, w, &EvalContext::RGB)
    }

    /// As [`Emitters::le`], in the lanes of `ctx`: RGB, or the light's spectrum at the
    /// context's wavelengths (the emitters must have been made with a spectral context).
    #[inline]
    pub fn le_at(&self, i: usize, n: Vec3, w: Vec3, ctx: &EvalContext) -> Spectrum {
        let e = &self.list[i];
        if e.two_sided || n.dot(w) > 0.0 {
            e.radiance(ctx)
        } else {
            Spectrum::ZERO
        }
    }

    /// Sample a point on a light as seen from `x`. `u_sel` picks the light, `u` the point.
    /// The sample's radiance is in RGB.
    pub fn sample(&self, accel: &Accel, x: Vec3, u_sel: f32, u: Vec2) -> Option<LightSample> {
        self.sample_at(accel, x, u_sel, u, &EvalContext::RGB)
    }

    /// As [`Emitters::sample`], with the radiance in the lanes of `ctx`.
    pub fn sample_at(
        &self,
        accel: &Accel,
        x: Vec3,
        u_sel: f32,
        u: Vec2,
        ctx: &EvalContext,
    ) -> Option<LightSample> {
        if self.is_empty() {
            return None;
        }
        // One light is the usual case (and what `pick` returns for it).
        let i = if self.list.len() == 1 {
            0
        } else {
            pick(&self.cdf, u_sel)
        };
        let sel = self.pmf[i];
        if !(sel > 0.0) {
            return None;
        }
        let e = &self.list[i];
        let (p, n, pdf_area) = match &e.shape {
            EmShape::Quad {
                corner,
                eu,
                ev,
                n,
                area,
            } => (*corner + *eu * u.x + *ev * u.y, *n, 1.0 / area),
            EmShape::Disc {
                center,
                frame,
                radius,
                area,
            } => {
                let d = concentric_disk(u) * *radius;
                (*center + frame.s * d.x + frame.t * d.y, frame.n, 1.0 / area)
            }
            EmShape::Sphere { center, radius } => {
                return self.sample_sphere(e, sel, x, *center, *radius, u, ctx);
            }
            EmShape::Mesh {
                object,
                prims,
                cdf,
                area,
                tris,
            } => {
                let (k, u) = pick_triangle(cdf, *area, u);
                let tri = &tris[k];
                let (p, b1, b2) = point_on_triangle(tri.p, u);
                let ng = match tri.ng {
                    Some(ng) => ng,
                    None => {
                        accel
                            .shading(*object, prims[k] as usize, b1, b2, tri.n_world)
                            .0
                    }
                };
                (p, ng, 1.0 / area)
            }
            EmShape::Nothing => return None,
        };
        let (wi, dist2, cos_l) = toward(x, p, n)?;
        let pdf = sel * pdf_area * dist2 / cos_l;
        Some(LightSample {
            wi,
            p,
            n,
            le: self.le_at(i, n, -wi, ctx),
            pdf,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn sample_sphere(
        &self,
        e: &Emitter,
        sel: f32,
        x: Vec3,
        c: Vec3,
        r: f32,
        u: Vec2,
        ctx: &EvalContext,
    ) -> Option<LightSample> {
        let to_c = c - x;
        let dc2 = to_c.length_squared();
        if dc2 <= r * r {
            // Inside: uniform by area.
            let n = uniform_sphere(u);
            let p = c + n * r;
            let (wi, dist2, cos_l) = toward(x, p, n)?;
            let pdf = sel * dist2 / (cos_l * 4.0 * PI * r * r);
            let le = if e.two_sided || n.dot(-wi) > 0.0 {
                e.radiance(ctx)
            } else {
                Spectrum::ZERO
            };
            return Some(LightSample { wi, p, n, le, pdf });
        }
        let dc = dc2.sqrt();
        let axis = to_c / dc;
        let sin2_max = (r * r / dc2).min(1.0);
        let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
        // 1 - cos_max without cancellation for small, distant spheres.
        let one_minus = sin2_max / (1.0 + cos_max);
        let cos_t = 1.0 - u.x * one_minus;
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        let f = Frame::from_normal(axis);
        let wi = f.to_world(Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t));
        // Where that direction meets the sphere (the near root); grazing rounding falls
        // back to the point of closest approach, which is on the silhouette.
        let b = wi.dot(to_c);
        let disc = r * r - (to_c - wi * b).length_squared();
        let t = b - disc.max(0.0).sqrt();
        let p = x + wi * t.max(0.0);
        let n = (p - c).normalize_or_zero();
        let pdf = sel / (2.0 * PI * one_minus);
        if !(pdf.is_finite() && pdf > 0.0) {
            return None;
        }
        Some(LightSample {
            wi,
            p: c + n * r,
            n,
            le: e.radiance(ctx),
            pdf,
        })
    }

    /// The solid-angle density with which [`Emitters::sample`] would have produced the
    /// point `y` (front normal `n`) on light `i` from `x`.
    pub fn pdf(&self, i: usize, x: Vec3, y: Vec3, n: Vec3) -> f32 {
        let sel = self.pmf[i];
        if !(sel > 0.0) {
            return 0.0;
        }
        let area = match &self.list[i].shape {
            EmShape::Quad { area, .. } | EmShape::Disc { area, .. } => *area,
            EmShape::Mesh { area, .. } => *area,
            EmShape::Sphere { center, radius } => {
                let dc2 = (*center - x).length_squared();
                let r2 = radius * radius;
                if dc2 > r2 {
                    let sin2_max = (r2 / dc2).min(1.0);
                    let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
                    return sel / (2.0 * PI * sin2_max / (1.0 + cos_max));
                }
                4.0 * PI * r2
            }
            EmShape::Nothing => return 0.0,
        };
        let d = y - x;
        let dist2 = d.length_squared();
        let cos_l = n.dot(d).abs() / dist2.sqrt();
        if !(cos_l > 0.0) {
            return 0.0;
        }
        sel * dist2 / (cos_l * area)
    }
}

#[cfg(test)]
mod tests;
