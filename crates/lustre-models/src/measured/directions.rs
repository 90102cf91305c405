//! Directions as f64 triples: spherical angles, and the half / difference angles of
//! Rusinkiewicz (1998) in which MERL tables are indexed.

use super::*;

/// The unit direction of polar angle `theta` and azimuth `phi` (radians), z = normal.
#[inline]
pub fn sph(theta: f64, phi: f64) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    [st * cp, st * sp, ct]
}

#[inline]
pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(super) fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

/// Rotation of `v` about the z axis by `a` radians.
#[inline]
pub(super) fn rot_z(v: [f64; 3], a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [v[0] * c - v[1] * s, v[0] * s + v[1] * c, v[2]]
}

/// Rotation of `v` about the y axis by `a` radians.
#[inline]
pub(super) fn rot_y(v: [f64; 3], a: f64) -> [f64; 3] {
    let (s, c) = a.sin_cos();
    [v[0] * c + v[2] * s, v[1], v[2] * c - v[0] * s]
}

/// Rusinkiewicz's half / difference angles (theta_h, phi_h, theta_d, phi_d) of a pair of
/// unit directions: the half vector's polar angles, and the polar angles of `wi` in the
/// frame where the half vector is the pole.
pub fn half_diff(wi: [f64; 3], wo: [f64; 3]) -> (f64, f64, f64, f64) {
    let h = normalize([wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]]);
    let theta_h = h[2].clamp(-1.0, 1.0).acos();
    let phi_h = h[1].atan2(h[0]);
    let d = rot_y(rot_z(wi, -phi_h), -theta_h);
    let theta_d = d[2].clamp(-1.0, 1.0).acos();
    let phi_d = d[1].atan2(d[0]);
    (theta_h, phi_h, theta_d, phi_d)
}

/// The inverse of [`half_diff`]: (wi, wo) from the four angles.
pub fn from_half_diff(theta_h: f64, phi_h: f64, theta_d: f64, phi_d: f64) -> ([f64; 3], [f64; 3]) {
    let d = sph(theta_d, phi_d);
    let wi = rot_z(rot_y(d, theta_h), phi_h);
    let h = sph(theta_h, phi_h);
    let c = 2.0 * dot(wi, h);
    let wo = [c * h[0] - wi[0], c * h[1] - wi[1], c * h[2] - wi[2]];
    (wi, wo)
}

/// A direction's (theta, phi) in radians, phi in (-pi, pi].
pub fn angles(w: [f64; 3]) -> (f64, f64) {
    (w[2].clamp(-1.0, 1.0).acos(), w[1].atan2(w[0]))
}

#[inline]
pub fn to_vec3(w: [f64; 3]) -> Vec3 {
    Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)
}

#[inline]
pub fn to_f64(w: Vec3) -> [f64; 3] {
    [w.x as f64, w.y as f64, w.z as f64]
}
