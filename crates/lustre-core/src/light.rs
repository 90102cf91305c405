//! Lights of direct illumination: directional, point ("omni") and spot.
//!
//! Each light has a colour and an intensity; what the intensity means follows the lighting
//! convention (see [`crate::shading`]). Distance falloff is explicit per light, because the
//! lecture and OpenGL use the classic 1/(kc + kl d + kq d^2) while physics wants 1/d^2.
//!
//! | light | intensity means (radiometric convention) |
//! |---|---|
//! | directional | irradiance on a surface facing the light, W/m^2 |
//! | point | radiant intensity, W/sr |
//! | spot | radiant intensity on the axis, W/sr, times the cone profile |
//!
//! A light's colour is a [`Color`]: an RGB triple or an emission spectrum (CIE D65 or A, a
//! blackbody, a table), read through [`crate::brdf::EvalContext::light`]. A spectrum is
//! normalised to unit luminance, so it sets the light's colour and `intensity` (or an area
//! light's `radiance`) its power, as for RGB white; in RGB mode the spectrum becomes its RGB
//! projection, with D65 giving (1, 1, 1).

use crate::lanes::Arith;
use crate::math::Vec3;
use crate::spectrum::{Color, Spectrum};

/// How a light's contribution falls off with distance d.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Falloff {
    /// 1 / d^2: the physical law, and the default.
    InverseSquare,
    /// 1 / (constant + linear d + quadratic d^2): OpenGL's fixed-function attenuation.
    Classic {
        constant: f32,
        linear: f32,
        quadratic: f32,
    },
    /// No falloff: the light's intensity reaches every distance unchanged.
    None,
}

impl Falloff {
    /// The attenuation factor at distance `d`: one distance (`f32`) or eight
    /// ([`crate::lanes::F8`]), with the same operations.
    #[inline]
    pub fn factor<R: Arith>(&self, d: R) -> R {
        let one = R::constant(1.0);
        match *self {
            Falloff::InverseSquare => one / (d * d),
            Falloff::Classic {
                constant,
                linear,
                quadratic,
            } => {
                let (c, l, q) = (
                    R::constant(constant),
                    R::constant(linear),
                    R::constant(quadratic),
                );
                one / (c + l * d + q * d * d)
            }
            Falloff::None => one,
        }
    }
}

/// How a spot light dims from its axis to its cutoff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpotProfile {
    /// OpenGL: cos(angle)^exponent inside the cutoff cone, 0 outside (a hard edge).
    OpenGl { exponent: f32 },
    /// Full intensity inside the inner cone, smoothstep in cos(angle) down to 0 at the
    /// cutoff (outer) cone, as pbrt and most production renderers do.
    Smooth { inner_angle: f32 },
    /// Mitsuba 3's `spot`: full intensity inside the inner cone (Mitsuba's `beam_width`),
    /// then linear in the *angle*, (cutoff - angle) / (cutoff - inner), down to 0 at the
    /// cutoff (`cutoff_angle`), so that an imported Mitsuba spot lights the same.
    LinearAngle { inner_angle: f32 },
    /// The falloff that KHR_lights_punctual recommends: t^2 with t linear in cos(angle),
    /// 0 at the cutoff (`outerConeAngle`) and 1 at the inner cone (`innerConeAngle`).
    Gltf { inner_angle: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light travelling along `direction` (unit; from the light toward the scene).
    Directional {
        direction: Vec3,
    },
    Point {
        position: Vec3,
    },
    Spot {
        position: Vec3,
        /// Unit axis, from the light toward what it lights.
        direction: Vec3,
        /// Half-angle of the cone, radians.
        cutoff: f32,
        profile: SpotProfile,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    pub name: String,
    pub kind: LightKind,
    /// Emission colour: RGB, or a spectrum normalised to unit luminance (see [`Color`]).
    pub color: Color,
    pub intensity: f32,
    pub falloff: Falloff,
}

/// What a light delivers to a point: the direction toward it and the scale of its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incidence {
    /// Unit direction from the point toward the light.
    pub wi: Vec3,
    /// Distance to the light (infinity for a directional light).
    pub distance: f32,
    /// Intensity x colour x falloff x cone profile, before the cosine and the BRDF.
    pub scale: Spectrum,
}

impl Light {
    /// The light's contribution arriving at point `p`, or None if it sends none there.
    pub fn incidence(&self, p: Vec3, color: Spectrum) -> Option<Incidence> {
        let base = color * self.intensity;
        match self.kind {
            LightKind::Directional { direction } => Some(Incidence {
                wi: -direction,
                distance: f32::INFINITY,
                scale: base,
            }),
            LightKind::Point { position } => {
                let d = position - p;
                let dist = d.length();
                if !(dist > 0.0) {
                    return None;
                }
                Some(Incidence {
                    wi: d / dist,
                    distance: dist,
                    scale: base * self.falloff.factor(dist),
                })
            }
            LightKind::Spot {
                position,
                direction,
                cutoff,
                profile,
            } => {
                let d = position - p;
                let dist = d.length();
                if !(dist > 0.0) {
                    return None;
                }
                let wi = d / dist;
                let cos_angle = (-wi).dot(direction);
                let cone = spot_factor(cos_angle, cutoff, profile);
                if cone <= 0.0 {
                    return None;
                }
                Some(Incidence {
                    wi,
                    distance: dist,
                    scale: base * (self.falloff.factor(dist) * cone),
                })
            }
        }
    }
}

/// The spot cone's factor for a direction at `cos_angle` from the axis.
pub fn spot_factor(cos_angle: f32, cutoff: f32, profile: SpotProfile) -> f32 {
    let cos_cutoff = cutoff.cos();
    if cos_angle < cos_cutoff {
        return 0.0;
    }
    match profile {
        SpotProfile::OpenGl { exponent } => cos_angle.max(0.0).powf(exponent),
        SpotProfile::Smooth { inner_angle } => {
            let cos_inner = inner_angle.cos();
            if cos_angle >= cos_inner {
                1.0
            } else {
                let t = ((cos_angle - cos_cutoff) / (cos_inner - cos_cutoff)).clamp(0.0, 1.0);
                t * t * (3.0 - 2.0 * t)
            }
        }
        SpotProfile::LinearAngle { inner_angle } => {
            if cos_angle > inner_angle.cos() {
                1.0
            } else {
                let angle = cos_angle.clamp(-1.0, 1.0).acos();
                ((cutoff - angle) / (cutoff - inner_angle)).clamp(0.0, 1.0)
            }
        }
        SpotProfile::Gltf { inner_angle } => {
            let scale = 1.0 / (inner_angle.cos() - cos_cutoff).max(0.001);
            let t = ((cos_angle - cos_cutoff) * scale).clamp(0.0, 1.0);
            t * t
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mitsuba 3's `SpotLight::falloff_curve` (src/emitters/spot.cpp), written out from its
    /// definition: 1 inside the beam width, (cutoff - theta) / (cutoff - beam) between the
    /// two, 0 outside the cutoff angle.
    fn mitsuba_falloff(theta: f64, beam: f64, cutoff: f64) -> f64 {
        if theta.cos() > beam.cos() {
            1.0
        } else if theta.cos() > cutoff.cos() {
            (cutoff - theta) / (cutoff - beam)
        } else {
            0.0
        }
    }

    #[test]
    fn linear_angle_profile_matches_mitsuba_at_twenty_angles() {
        let (beam, cutoff) = (15f64.to_radians(), 35f64.to_radians());
        let profile = SpotProfile::LinearAngle {
            inner_angle: beam as f32,
        };
        let mut inside_ramp = 0;
        for i in 0..20 {
            // 0 to 38 degrees: inside the beam, across the ramp, past the cutoff.
            let theta = (i as f64 * 2.0).to_radians();
            let ours = spot_factor(theta.cos() as f32, cutoff as f32, profile) as f64;
            let theirs = mitsuba_falloff(theta, beam, cutoff);
            assert!(
                (ours - theirs).abs() < 2e-5,
                "theta {theta}: {ours} vs {theirs}"
            );
            if theirs > 0.0 && theirs < 1.0 {
                inside_ramp += 1;
            }
        }
        assert!(
            inside_ramp >= 8,
            "the angles cross the ramp ({inside_ramp})"
        );
        // Halfway in angle is one half: linear in angle, not in cosine.
        let mid = 25f64.to_radians().cos() as f32;
        assert!((spot_factor(mid, cutoff as f32, profile) - 0.5).abs() < 1e-5);
    }

    #[test]
    fn gltf_profile_is_the_square_of_a_ramp_in_cosine() {
        let (inner, outer) = (10f32.to_radians(), 30f32.to_radians());
        let profile = SpotProfile::Gltf { inner_angle: inner };
        assert_eq!(spot_factor(1.0, outer, profile), 1.0);
        assert_eq!(spot_factor(outer.cos() - 1e-4, outer, profile), 0.0);
        let mid = 0.5 * (inner.cos() + outer.cos());
        assert!((spot_factor(mid, outer, profile) - 0.25).abs() < 1e-4);
    }

    fn point(falloff: Falloff) -> Light {
        Light {
            name: "p".into(),
            kind: LightKind::Point {
                position: Vec3::new(0.0, 0.0, 2.0),
            },
            color: Color::WHITE,
            intensity: 8.0,
            falloff,
        }
    }

    #[test]
    fn inverse_square_falloff() {
        let l = point(Falloff::InverseSquare);
        let inc = l.incidence(Vec3::ZERO, Spectrum::ONE).unwrap();
        assert!((inc.scale[0] - 8.0 / 4.0).abs() < 1e-6);
        assert!((inc.wi - Vec3::Z).length() < 1e-6);
        assert_eq!(inc.distance, 2.0);
    }

    #[test]
    fn classic_falloff_matches_formula() {
        let (kc, kl, kq) = (1.0, 0.5, 0.25);
        let l = point(Falloff::Classic {
            constant: kc,
            linear: kl,
            quadratic: kq,
        });
        let inc = l.incidence(Vec3::ZERO, Spectrum::ONE).unwrap();
        let expect = 8.0 / (kc + kl * 2.0 + kq * 4.0);
        assert!((inc.scale[0] - expect).abs() < 1e-6);
    }

    #[test]
    fn no_falloff_keeps_intensity() {
        let l = point(Falloff::None);
        let inc = l
            .incidence(Vec3::new(0.0, 0.0, -100.0), Spectrum::ONE)
            .unwrap();
        assert!((inc.scale[0] - 8.0).abs() < 1e-6);
    }

    #[test]
    fn directional_has_no_falloff() {
        let l = Light {
            name: "sun".into(),
            kind: LightKind::Directional {
                direction: -Vec3::Z,
            },
            color: crate::spectrum::Rgb([1.0, 0.5, 0.25]).into(),
            intensity: 2.0,
            falloff: Falloff::InverseSquare,
        };
        let inc = l
            .incidence(Vec3::new(5.0, 1.0, -7.0), Spectrum::rgb(1.0, 0.5, 0.25))
            .unwrap();
        assert_eq!(inc.wi, Vec3::Z);
        assert!((inc.scale[1] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn opengl_spot_is_cos_power_with_hard_cutoff() {
        let cutoff = 30f32.to_radians();
        let p = SpotProfile::OpenGl { exponent: 4.0 };
        let a = 20f32.to_radians();
        assert!((spot_factor(a.cos(), cutoff, p) - a.cos().powf(4.0)).abs() < 1e-6);
        assert_eq!(spot_factor(31f32.to_radians().cos(), cutoff, p), 0.0);
        assert!((spot_factor(1.0, cutoff, p) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn smooth_spot_blends_between_cones() {
        let cutoff = 40f32.to_radians();
        let p = SpotProfile::Smooth {
            inner_angle: 20f32.to_radians(),
        };
        assert_eq!(spot_factor(10f32.to_radians().cos(), cutoff, p), 1.0);
        assert_eq!(spot_factor(41f32.to_radians().cos(), cutoff, p), 0.0);
        let mid = spot_factor(30f32.to_radians().cos(), cutoff, p);
        assert!(mid > 0.0 && mid < 1.0);
        // Monotone from the axis outward.
        let mut last = 1.0;
        for deg in 20..=40 {
            let v = spot_factor((deg as f32).to_radians().cos(), cutoff, p);
            assert!(v <= last + 1e-6);
            last = v;
        }
    }

    #[test]
    fn spot_outside_cone_sends_nothing() {
        let l = Light {
            name: "s".into(),
            kind: LightKind::Spot {
                position: Vec3::new(0.0, 0.0, 1.0),
                direction: -Vec3::Z,
                cutoff: 10f32.to_radians(),
                profile: SpotProfile::OpenGl { exponent: 0.0 },
            },
            color: Color::WHITE,
            intensity: 1.0,
            falloff: Falloff::None,
        };
        assert!(l.incidence(Vec3::ZERO, Spectrum::ONE).is_some());
        assert!(l
            .incidence(Vec3::new(1.0, 0.0, 0.0), Spectrum::ONE)
            .is_none());
    }
}

/// The shape of an area light (the ray tracer samples these; the rasterizer, which has no
/// visibility, ignores them and says so).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AreaShape {
    /// The parallelogram corner + s edge_u + t edge_v, s, t in [0, 1]; emits on the side of
    /// edge_u x edge_v (and the other side too if the light is two-sided).
    Quad {
        corner: Vec3,
        edge_u: Vec3,
        edge_v: Vec3,
    },
    /// A disc emitting along `normal`.
    Disc {
        center: Vec3,
        normal: Vec3,
        radius: f32,
    },
    /// A sphere emitting outward.
    Sphere { center: Vec3, radius: f32 },
    /// Every triangle of the scene object with this index emits.
    Mesh { object: usize },
}

/// A diffuse emitter: constant radiance `color * radiance` (W/(m^2 sr) in the radiometric
/// convention) over its surface.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    pub name: String,
    pub shape: AreaShape,
    /// Emission colour, read as a light's (see [`Color`]).
    pub color: Color,
    pub radiance: f32,
    pub two_sided: bool,
}
