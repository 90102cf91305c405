//! Area lights and emissive meshes in the raster, as fixed stratified point emitters.
//!
//! A diffuse emitter of radiance L_e and area A lights a point x with
//! E(x) = integral over the emitter of L_e cos(theta_l) cos(theta_i) / d^2 dA. Each emitter is
//! cut into [`SAMPLES`] cells of equal area (a stratified grid on a quad, in (r^2, phi) on a
//! disc, in (z, phi) on a sphere, by the area CDF over a mesh's triangles) and each cell
//! becomes a point emitter at its centre with radiant intensity I(w) = L_e (A / N) cos(theta_l)
//! on its emitting side: a spot light with a cosine profile (`exponent = 1`) and a 90 degree
//! cutoff, inverse-square falloff. The sum over the cells is the midpoint rule of the
//! integral above, evaluated by the same lighting function as every other light, with the
//! caller's shadow test per cell (the tracer's shadow rays when the CLI has `--shadows`).
//!
//! The samples are fixed, so the image is the same for every render and thread count and has
//! no noise; its error is the quadrature's: small where the emitter is far compared with a
//! cell, largest on surfaces that touch the emitter (the walls of a Cornell box next to its
//! ceiling light), where the cells show as overlapping highlights. docs/raster.md gives the
//! measured error against the tracer's direct integrator.

use lustre_core::light::{AreaLight, AreaShape, Falloff, Light, LightKind, SpotProfile};
use lustre_core::light_shape::LightShape;
use lustre_core::math::Vec3;
use lustre_core::scene::Scene;
use std::borrow::Cow;
use std::f32::consts::PI;

/// Cells per side of the stratified grid: [`SAMPLES`] = 16 x 16 point emitters per area
/// light (and per side of a two-sided one).
pub const SAMPLES_PER_SIDE: u32 = 16;
/// Point emitters per area light side.
pub const SAMPLES: u32 = SAMPLES_PER_SIDE * SAMPLES_PER_SIDE;

/// One cell: its centre, unit emitting normal and area.
struct Cell {
    p: Vec3,
    n: Vec3,
    area: f32,
}

/// The scene's lights followed by the point emitters of its area lights (borrowed unchanged
/// when it has none).
pub(crate) fn with_area_lights(scene: &Scene) -> Cow<'_, [Light]> {
    if scene.area_lights.is_empty() {
        return Cow::Borrowed(&scene.lights);
    }
    let mut lights = scene.lights.clone();
    for area in &scene.area_lights {
        if !(area.radiance > 0.0 && area.radiance.is_finite()) {
            continue;
        }
        for cell in cells(scene, area) {
            if !(cell.p.is_finite() && cell.area > 0.0 && cell.area.is_finite()) {
                continue;
            }
            let sides: &[f32] = if area.two_sided && !matches!(area.shape, AreaShape::Sphere { .. })
            {
                &[1.0, -1.0]
            } else {
                &[1.0]
            };
            for &side in sides {
                lights.push(point_emitter(area, &cell, side));
            }
        }
    }
    Cow::Owned(lights)
}

fn point_emitter(area: &AreaLight, cell: &Cell, side: f32) -> Light {
    let n = cell.n * side;
    // A hair off the surface toward the lit side, so a shadow ray toward the cell ends
    // before the emitter's own geometry.
    let lift = 1e-5 * (1.0 + cell.p.abs().max_element());
    Light {
        name: area.name.clone(),
        kind: LightKind::Spot {
            position: cell.p + n * lift,
            direction: n,
            cutoff: 0.5 * PI,
            profile: SpotProfile::OpenGl { exponent: 1.0 },
        },
        color: area.color.clone(),
        intensity: area.radiance * cell.area,
        falloff: Falloff::InverseSquare,
    }
}

/// The radiance each emissive-mesh object shows the camera (linear RGB, the light's colour
/// times its radiance) and whether both sides emit, indexed by scene object; empty when no
/// object emits, so the fragment stage can skip the lookup.
pub(crate) fn emission_by_object(scene: &Scene) -> Vec<Option<([f32; 3], bool)>> {
    if !scene
        .area_lights
        .iter()
        .any(|a| matches!(a.shape, AreaShape::Mesh { .. }))
    {
        return Vec::new();
    }
    let mut out = vec![None; scene.objects.len()];
    for area in &scene.area_lights {
        if let AreaShape::Mesh { object } = area.shape {
            if let Some(slot) = out.get_mut(object) {
                let rgb = area.color.light_rgb().0.map(|c| c * area.radiance);
                if rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
                    *slot = Some((rgb, area.two_sided));
                }
            }
        }
    }
    out
}

/// The (i, j) cell centres of the stratified grid in [0, 1]^2.
fn grid() -> impl Iterator<Item = (f32, f32)> {
    let k = SAMPLES_PER_SIDE;
    (0..k).flat_map(move |i| {
        (0..k).map(move |j| ((i as f32 + 0.5) / k as f32, (j as f32 + 0.5) / k as f32))
    })
}

/// A light's cells; none for a degenerate light (it emits nothing in the tracer either).
fn cells(scene: &Scene, area: &AreaLight) -> Vec<Cell> {
    let n = SAMPLES as f32;
    let Some(shape) = LightShape::of(&area.shape) else {
        return Vec::new();
    };
    match shape {
        LightShape::Quad {
            corner,
            eu: edge_u,
            ev: edge_v,
            cross,
            area,
        } => {
            let (normal, a) = (cross.normalize_or_zero(), area / n);
            grid()
                .map(|(s, t)| Cell {
                    p: corner + edge_u * s + edge_v * t,
                    n: normal,
                    area: a,
                })
                .collect()
        }
        LightShape::Disc {
            center,
            normal,
            radius,
            area,
        } => {
            let frame = lustre_core::math::Frame::from_normal(normal);
            let a = area / n;
            // Equal-area cells: r^2 and phi stratified.
            grid()
                .map(|(s, t)| {
                    let (r, phi) = (radius * s.sqrt(), 2.0 * PI * t);
                    Cell {
                        p: center + (frame.s * phi.cos() + frame.t * phi.sin()) * r,
                        n: normal,
                        area: a,
                    }
                })
                .collect()
        }
        LightShape::Sphere { center, radius } => {
            let a = 4.0 * PI * radius * radius / n;
            // Archimedes: z and phi stratified give cells of equal area.
            grid()
                .map(|(s, t)| {
                    let z = 1.0 - 2.0 * s;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let phi = 2.0 * PI * t;
                    let dir = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                    Cell {
                        p: center + dir * radius,
                        n: dir,
                        area: a,
                    }
                })
                .collect()
        }
        LightShape::Mesh { object } => mesh_cells(scene, object),
    }
}

/// An emissive mesh: the world triangles' area CDF cut into [`SAMPLES`] equal strata; each
/// stratum's middle picks a triangle, and a second, evenly spread coordinate (the golden
/// ratio sequence) the point in it.
fn mesh_cells(scene: &Scene, object: usize) -> Vec<Cell> {
    let Some(obj) = scene.objects.get(object) else {
        return Vec::new();
    };
    let mesh = &obj.mesh;
    let mut tris = Vec::new();
    let mut cdf = Vec::new();
    let mut total = 0.0f64;
    for idx in &mesh.indices {
        let Some(t) = idx
            .iter()
            .map(|&i| mesh.positions.get(i as usize))
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        let w = [0, 1, 2].map(|k| obj.transform.transform_point3(*t[k]));
        let cross = (w[1] - w[0]).cross(w[2] - w[0]);
        let a = 0.5 * cross.length() as f64;
        if a > 0.0 && a.is_finite() && w.iter().all(|p| p.is_finite()) {
            total += a;
            tris.push((w, cross.normalize()));
            cdf.push(total);
        }
    }
    if tris.is_empty() {
        return Vec::new();
    }
    let a = (total / SAMPLES as f64) as f32;
    const GOLDEN: f64 = 0.618_033_988_749_894_8;
    (0..SAMPLES)
        .map(|k| {
            let u = (k as f64 + 0.5) / SAMPLES as f64 * total;
            let t = cdf.partition_point(|&c| c < u).min(tris.len() - 1);
            let below = if t == 0 { 0.0 } else { cdf[t - 1] };
            // Where u falls within its triangle's share, and the second coordinate.
            let s1 = (((u - below) / (cdf[t] - below)) as f32).clamp(0.0, 1.0);
            let s2 = ((k as f64 + 0.5) * GOLDEN).fract() as f32;
            let ([p0, p1, p2], normal) = tris[t];
            // Uniform on the triangle: sqrt warps the first coordinate.
            let r = s1.sqrt();
            Cell {
                p: p0 * (1.0 - r) + p1 * (r * (1.0 - s2)) + p2 * (r * s2),
                n: normal,
                area: a,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_light(two_sided: bool) -> AreaLight {
        AreaLight {
            name: "panel".into(),
            shape: AreaShape::Quad {
                corner: Vec3::new(-0.5, -0.5, 2.0),
                edge_u: Vec3::new(0.0, 1.0, 0.0),
                edge_v: Vec3::new(1.0, 0.0, 0.0),
            },
            color: lustre_core::spectrum::Color::WHITE,
            radiance: 3.0,
            two_sided,
        }
    }

    fn irradiance(lights: &[Light], p: Vec3, n: Vec3) -> f32 {
        lights
            .iter()
            .filter_map(|l| l.incidence(p, lustre_core::spectrum::Spectrum::ONE))
            .map(|inc| inc.scale[0] * inc.wi.dot(n).max(0.0))
            .sum()
    }

    /// The irradiance at distance h below the centre of a unit square of radiance L, facing
    /// it: pi L times the form factor of four corner rectangles of side x = 1 / (2h),
    /// E = 4 L x / sqrt(1 + x^2) atan(x / sqrt(1 + x^2)).
    fn square_irradiance(l: f32, h: f32) -> f32 {
        let x = 0.5 / h;
        let c = x / (1.0 + x * x).sqrt();
        4.0 * l * c * c.atan()
    }

    fn scene_with(area: AreaLight) -> Scene {
        let mut scene = lustre_scene::default_scene().scene;
        scene.lights.clear();
        scene.area_lights = vec![area];
        scene
    }

    #[test]
    fn a_square_light_gives_the_analytic_irradiance_below_it() {
        let scene = scene_with(quad_light(false));
        let lights = with_area_lights(&scene);
        assert_eq!(lights.len(), SAMPLES as usize);
        for h in [0.5f32, 1.0, 2.0] {
            let p = Vec3::new(0.0, 0.0, 2.0 - h);
            let got = irradiance(&lights, p, Vec3::Z);
            let want = square_irradiance(3.0, h);
            assert!((got - want).abs() < 2e-3 * want, "h {h}: {got} vs {want}");
            // One-sided: nothing above it.
            let above = irradiance(&lights, Vec3::new(0.0, 0.0, 2.0 + h), -Vec3::Z);
            assert_eq!(above, 0.0);
        }
        let two = scene_with(quad_light(true));
        let lights = with_area_lights(&two);
        assert_eq!(lights.len(), 2 * SAMPLES as usize);
        let above = irradiance(&lights, Vec3::new(0.0, 0.0, 3.0), -Vec3::Z);
        let want = square_irradiance(3.0, 1.0);
        assert!((above - want).abs() < 2e-3 * want, "{above} vs {want}");
    }

    #[test]
    fn a_sphere_light_gives_the_inverse_square_law_outside_it() {
        // Outside a uniform spherical emitter, E = L pi (R / d)^2 on a surface facing it.
        let scene = scene_with(AreaLight {
            shape: AreaShape::Sphere {
                center: Vec3::ZERO,
                radius: 0.5,
            },
            ..quad_light(false)
        });
        let lights = with_area_lights(&scene);
        for d in [2.0f32, 4.0] {
            let got = irradiance(&lights, Vec3::new(d, 0.0, 0.0), -Vec3::X);
            let want = 3.0 * PI * (0.5 / d).powi(2);
            assert!((got - want).abs() < 5e-3 * want, "d {d}: {got} vs {want}");
        }
    }
}
