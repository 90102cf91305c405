//! # The daylight sky of Preetham, Shirley and Smits, with its sun
//!
//! A clear sky's radiance depends on where one looks (theta from the zenith) and how far
//! that is from the sun (gamma). Perez et al. (1993) fitted that dependence with five
//! coefficients; Preetham, Shirley and Smits fitted those coefficients, and the colour and
//! brightness of the zenith, to simulations of the atmosphere as functions of one number,
//! the turbidity T (1 = pure air, 2-3 a clear day, 6 a hazy one, 10 a thin fog).
//!
//! **Reference.** A. J. Preetham, P. Shirley and B. Smits, "A Practical Analytic Model for
//! Daylight", SIGGRAPH 1999. Implemented: the Perez function (their Eq. 3)
//! F(theta, gamma) = (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma); a value
//! Y, x or y of the sky is its zenith value times F(theta, gamma) / F(0, theta_s) (Eq. 4);
//! the zenith luminance Y_z = (4.0453 T - 4.9710) tan chi - 0.2155 T + 2.4192 with
//! chi = (4/9 - T/120)(pi - 2 theta_s) (kcd/m^2) and the zenith chromaticities x_z, y_z as
//! cubic polynomials in theta_s and quadratics in T, and the coefficients A..E of Y, x, y
//! as linear functions of T (all from their Appendix A.2). The CIE xyY colour is converted
//! to linear sRGB.
//!
//! **The sun** is a disc of angular radius 0.2666 degrees (the real sun's) and constant
//! radiance, sampled by the ray tracer as a light of its own. Its colour is a 5778 K
//! blackbody seen through the atmosphere's Rayleigh and aerosol (Angstrom) transmittance,
//! tau_R = exp(-0.008735 lambda^-4.08 m) and tau_a = exp(-beta lambda^-1.3 m) with
//! beta = 0.04608 T - 0.04586 (lambda in micrometres; Preetham's Appendix A.1 after
//! Iqbal 1983), m = 1 / (cos theta_s + 0.15 (93.885 - theta_s\[deg\])^-1.253) the relative
//! air mass (Kasten 1966). Outside the atmosphere the sun gives 128 klx.
//!
//! **Deviations.** Ozone and water-vapour absorption of the sunlight are left out (they
//! shift its colour by a few percent). Preetham's model has no ground: below the horizon
//! the map shows a grey ground of radiance `ground_albedo` x (sky and sun irradiance on it)
//! / pi, i.e. a Lambertian ground lit by this sky, without the ground's light reflected back
//! into the sky. The whole environment is normalised so that the horizontal irradiance of
//! sky and sun is pi: a white Lambertian floor has radiance 1 at every sun elevation, so a
//! picture needs no exposure change when the sun moves (`scale` restores any other level:
//! scale = E_h / pi converts to kcd/m^2).
//!
//! | parameter | default | range | meaning |
//! |---|---|---|---|
//! | `turbidity` | 3 | [2, 10] | haze, T |
//! | `ground_albedo` | 0.3 | [0, 1] | reflectance of the ground below the horizon |
//! | `sun_elevation` | 35 | (0, 90] degrees | the sun's height above the horizon |
//! | `sun_azimuth` | 40 | degrees | the sun's bearing: 0 = toward map -Z (in front of a default camera), 90 = +X |
//!
//! ```toml
//! [environment]
//! name = "sky"
//! turbidity = 3
//! sun_elevation = 35
//! sun_azimuth = 40
//! ```

use crate::environment::{EnvMap, EnvSource, Environment, SunDisc};
use crate::math::Vec3;
use crate::spectrum::Rgb;
use std::f32::consts::PI;
use std::sync::Arc;

/// The real sun's angular radius, radians (0.2666 degrees).
pub const SUN_ANGULAR_RADIUS: f32 = 0.004_653;
/// Default width of the sky's map (height half).
pub const SKY_WIDTH: u32 = 1024;

/// Parameters of the sky (angles in radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyParams {
    pub turbidity: f32,
    pub ground_albedo: f32,
    pub sun_elevation: f32,
    pub sun_azimuth: f32,
}

impl Default for SkyParams {
    fn default() -> Self {
        SkyParams {
            turbidity: 3.0,
            ground_albedo: 0.3,
            sun_elevation: 35f32.to_radians(),
            sun_azimuth: 40f32.to_radians(),
        }
    }
}

/// The map-frame direction toward the sun.
pub fn sun_direction(p: &SkyParams) -> Vec3 {
    let (a, e) = (p.sun_azimuth, p.sun_elevation);
    Vec3::new(e.cos() * a.sin(), e.sin(), -e.cos() * a.cos())
}

/// Perez coefficients A..E (Appendix A.2) of Y, x and y at turbidity `t`.
fn perez_coefficients(t: f32) -> [[f32; 5]; 3] {
    [
        [
            0.1787 * t - 1.4630,
            -0.3554 * t + 0.4275,
            -0.0227 * t + 5.3251,
            0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703,
        ],
        [
            -0.0193 * t - 0.2592,
            -0.0665 * t + 0.0008,
            -0.0004 * t + 0.2125,
            -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452,
        ],
        [
            -0.0167 * t - 0.2608,
            -0.0950 * t + 0.0092,
            -0.0079 * t + 0.2102,
            -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529,
        ],
    ]
}

/// The Perez function, Eq. (3). `cos_theta` is kept above 0.01 so that the horizon
/// stays finite (the formula divides by it).
fn perez(k: &[f32; 5], cos_theta: f32, gamma: f32) -> f32 {
    let c = cos_theta.max(0.01);
    (1.0 + k[0] * (k[1] / c).exp())
        * (1.0 + k[2] * (k[3] * gamma).exp() + k[4] * gamma.cos().powi(2))
}

/// Zenith Y (kcd/m^2), x and y (Appendix A.2) for turbidity `t` and sun zenith angle `ts`.
fn zenith(t: f32, ts: f32) -> [f32; 3] {
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * ts);
    let y_lum = (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192;
    let th = [ts * ts * ts, ts * ts, ts, 1.0];
    let poly = |m: [[f32; 4]; 3]| {
        let row = |r: [f32; 4]| r.iter().zip(th).map(|(a, b)| a * b).sum::<f32>();
        t * t * row(m[0]) + t * row(m[1]) + row(m[2])
    };
    let x = poly([
        [0.00166, -0.00375, 0.00209, 0.0],
        [-0.02903, 0.06377, -0.03202, 0.00394],
        [0.11693, -0.21196, 0.06052, 0.25886],
    ]);
    let y = poly([
        [0.00275, -0.00610, 0.00317, 0.0],
        [-0.04214, 0.08970, -0.04153, 0.00516],
        [0.15346, -0.26756, 0.06670, 0.26688],
    ]);
    [y_lum, x, y]
}

fn xyy_to_rgb(x: f32, y: f32, lum: f32) -> [f32; 3] {
    if !(y > 0.0) || !(lum > 0.0) {
        return [0.0; 3];
    }
    let xyz = [
        (x / y * lum) as f64,
        lum as f64,
        ((1.0 - x - y) / y * lum) as f64,
    ];
    crate::color::xyz_to_linear_srgb(xyz).map(|v| (v as f32).max(0.0))
}

/// Check the parameters; the message names the one out of range.
pub fn validate(p: &SkyParams) -> Result<(), String> {
    if !(p.turbidity >= 2.0 && p.turbidity <= 10.0) {
        return Err(format!("turbidity {} is out of range [2, 10]", p.turbidity));
    }
    if !(p.ground_albedo >= 0.0 && p.ground_albedo <= 1.0) {
        return Err(format!(
            "ground_albedo {} is out of range [0, 1]",
            p.ground_albedo
        ));
    }
    if !(p.sun_elevation > 0.0 && p.sun_elevation <= PI / 2.0 + 1e-6) {
        return Err(format!(
            "sun_elevation {} degrees is out of range (0, 90] (the model describes daylight)",
            p.sun_elevation.to_degrees()
        ));
    }
    if !p.sun_azimuth.is_finite() {
        return Err("sun_azimuth must be a finite number".into());
    }
    Ok(())
}

/// The sky's radiance (kcd/m^2 as luminance, linear sRGB) toward map direction `d`, upper
/// hemisphere only.
fn sky_radiance(
    d: Vec3,
    sun: Vec3,
    coeffs: &[[f32; 5]; 3],
    zen: [f32; 3],
    f0: [f32; 3],
) -> [f32; 3] {
    let cos_theta = d.y;
    let gamma = d.dot(sun).clamp(-1.0, 1.0).acos();
    let v: [f32; 3] = std::array::from_fn(|i| zen[i] * perez(&coeffs[i], cos_theta, gamma) / f0[i]);
    xyy_to_rgb(v[1], v[2], v[0])
}

/// The sun's radiance (linear sRGB, kcd/m^2 as luminance) for sun zenith angle `ts`.
fn sun_radiance(t: f32, ts: f32, solid_angle: f32) -> [f32; 3] {
    let ts_deg = ts.to_degrees();
    let m = 1.0 / (ts.cos() + 0.15 * (93.885 - ts_deg).max(1e-3).powf(-1.253));
    let beta = 0.04608 * t - 0.04586;
    let tau = |l_nm: f32| {
        let l = (l_nm / 1000.0) as f64;
        let r = (-0.008735 * l.powf(-4.08) * m as f64).exp();
        let a = (-(beta as f64) * l.powf(-1.3) * m as f64).exp();
        r * a
    };
    let bb = |l: f32| crate::color::blackbody_normalized(l, 5778.0) as f64;
    let outside = crate::color::emission_to_srgb(bb);
    let through = crate::color::emission_to_srgb(|l| bb(l) * tau(l));
    let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    // 128 klx outside the atmosphere, spread over the disc: luminance in kcd/m^2.
    let l_outside = 128.0 / solid_angle as f64;
    let k = l_outside / lum(outside);
    through.map(|v| (v * k).max(0.0) as f32)
}

/// The sky as an environment: a `width` x `width / 2` map of the sky (without the sun) and
/// the ground, and the sun as a [`SunDisc`], normalised as the module page says.
pub fn sky(p: &SkyParams, width: u32) -> Result<Environment, String> {
    validate(p)?;
    let width = (width.max(8) / 2) * 2;
    let t = p.turbidity;
    let sun = sun_direction(p);
    let ts = PI / 2.0 - p.sun_elevation;
    let coeffs = perez_coefficients(t);
    let zen = zenith(t, ts);
    let f0: [f32; 3] = std::array::from_fn(|i| perez(&coeffs[i], 1.0, ts));
    let mut disc = SunDisc {
        direction: sun,
        angular_radius: SUN_ANGULAR_RADIUS,
        radiance: Rgb([0.0; 3]),
    };
    let sun_rgb = sun_radiance(t, ts, disc.solid_angle());
    // The upper hemisphere of the map (the ground is filled in after normalisation).
    let sky_map = EnvMap::from_fn(width, width / 2, 2, |d| {
        if d.y > 0.0 {
            sky_radiance(d, sun, &coeffs, zen, f0)
        } else {
            [0.0; 3]
        }
    });
    // Horizontal irradiance (as illuminance) of sky and sun.
    let mut e_sky = 0.0f64;
    for y in 0..sky_map.height {
        let omega = sky_map.texel_solid_angle(y) as f64;
        let v = (y as f32 + 0.5) / sky_map.height as f32;
        let cos_theta = (PI * v).cos() as f64;
        if cos_theta <= 0.0 {
            continue;
        }
        for x in 0..sky_map.width {
            let c = sky_map.texel(x, y);
            e_sky += Rgb(c).luminance() as f64 * cos_theta * omega;
        }
    }
    let sun_lum = Rgb(sun_rgb).luminance() as f64;
    let e_sun = sun_lum * disc.solid_angle() as f64 * sun.y as f64;
    let e = e_sky + e_sun;
    if !(e > 0.0 && e.is_finite()) {
        return Err("the sky has no light at these parameters".into());
    }
    let k = (PI as f64 / e) as f32;
    let ground = p.ground_albedo; // albedo x (E / pi) x k = albedo
    let texels = sky_map
        .texels
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let y = i as u32 / sky_map.width;
            if (y as f32 + 0.5) / (sky_map.height as f32) < 0.5 {
                c.map(|v| v * k)
            } else {
                [ground; 3]
            }
        })
        .collect();
    disc.radiance = Rgb(sun_rgb.map(|v| v * k));
    let mut env = Environment::new(
        "sky",
        EnvSource::Map(Arc::new(EnvMap::new(width, width / 2, texels))),
    );
    env.sun = Some(disc);
    Ok(env)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brdf::EvalContext;

    /// The map's horizontal irradiance plus the sun's is pi, the ground is the albedo, the
    /// zenith is bluer than the sun, the sky brighter near the sun than opposite it.
    #[test]
    fn the_sky_is_normalised_blue_and_brightest_near_the_sun() {
        let p = SkyParams::default();
        let env = sky(&p, 256).unwrap();
        let m = env.map().unwrap();
        let mut e = 0.0f64;
        for y in 0..m.height / 2 {
            let cos_t = (PI * (y as f32 + 0.5) / m.height as f32).cos() as f64;
            for x in 0..m.width {
                e += Rgb(m.texel(x, y)).luminance() as f64 * cos_t * m.texel_solid_angle(y) as f64;
            }
        }
        let sun = env.sun.unwrap();
        e += sun.radiance.luminance() as f64 * sun.solid_angle() as f64 * sun.direction.y as f64;
        assert!((e - PI as f64).abs() < 1e-3, "{e}");
        let ctx = EvalContext::RGB;
        let zen = env.radiance(Vec3::Y, &ctx);
        assert!(zen[2] > zen[0], "the zenith is blue: {zen:?}");
        let s = sun.radiance.0;
        assert!(s[0] > s[2], "the sun is yellowish: {s:?}");
        let near = env.radiance(
            (sun.direction + Vec3::new(0.0, 0.15, 0.0)).normalize(),
            &ctx,
        );
        let d = sun.direction;
        let opposite = env.radiance(Vec3::new(-d.x, d.y + 0.15, -d.z).normalize(), &ctx);
        assert!(near[1] > 2.0 * opposite[1], "{near:?} vs {opposite:?}");
        let ground = env.radiance(-Vec3::Y, &ctx);
        assert!((ground[0] - 0.3).abs() < 1e-6);
        assert!(env.radiance(sun.direction, &ctx)[1] > 1e3);
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = SkyParams {
            turbidity: 1.0,
            ..Default::default()
        };
        assert!(sky(&p, 64).unwrap_err().contains("turbidity"));
        let p = SkyParams {
            sun_elevation: -0.1,
            ..Default::default()
        };
        assert!(sky(&p, 64).unwrap_err().contains("sun_elevation"));
    }
}
