//! A small standalone renderer for the subsurface examples and the benchmark.
//!
//! One triangle mesh, point lights with shadows (the mesh against itself, through a BVH),
//! a pinhole camera, one ray per pixel (or n x n stratified). Surfaces are either the
//! dipole (Jensen et al. 2001) evaluated through a hierarchical irradiance point cloud
//! (Jensen and Buhler 2002) or Lambertian, for comparison.
//!
//! The dipole pass: (1) scatter `points` irradiance samples over the mesh by area
//! (deterministic: a seeded, shifted lattice per triangle, see
//! [`crate::pointcloud::place_samples`]); (2) at each, E_t = sum over lights of
//! F_t(cos) I cos / d^2 times visibility; (3) at each camera hit,
//! L_o = F_t(eta, w_o) / pi * integral of Rd(r) E_t dA (the diffusion term of the
//! BSSRDF). The single-scattering term and surface gloss are left out: under a light from
//! behind they are invisible, and the point of the images is the diffusion.

use crate::dipole::DipoleMaterial;
use crate::mesh::{Bvh, TriMesh};
use crate::pointcloud::{IrradianceSample, PointCloud, RadialProfile};
use lustre_core::film::Film;
use lustre_core::math::Vec3;
use lustre_core::spectrum::Spectrum;
use rayon::prelude::*;
use std::f32::consts::FRAC_1_PI;

/// An isotropic point light: intensity (W/sr per channel) at a position.
#[derive(Clone, Copy, Debug)]
pub struct PointLight {
    pub pos: Vec3,
    pub intensity: Spectrum,
}

#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_deg: f32,
}

/// A scene: one mesh (in scene units), lights, camera, background radiance.
pub struct Scene {
    pub mesh: TriMesh,
    pub bvh: Bvh,
    pub lights: Vec<PointLight>,
    pub camera: Camera,
    pub background: [f32; 3],
}

/// What the mesh is made of.
#[derive(Clone, Debug)]
pub enum Surface {
    /// Diffusion dipole through the irradiance point cloud.
    Dipole(DipoleMaterial),
    /// Lambertian reflectance (per channel).
    Lambert(Spectrum),
}

/// Settings of the dipole pass.
#[derive(Clone, Copy, Debug)]
pub struct CloudOptions {
    pub points: usize,
    pub max_solid_angle: f32,
    pub seed: u64,
}

impl Default for CloudOptions {
    fn default() -> Self {
        CloudOptions {
            points: 60_000,
            max_solid_angle: 0.1,
            seed: 2002,
        }
    }
}

impl Scene {
    pub fn new(mesh: TriMesh, lights: Vec<PointLight>, camera: Camera) -> Scene {
        let bvh = Bvh::new(&mesh);
        Scene {
            mesh,
            bvh,
            lights,
            camera,
            background: [0.0, 0.0, 0.0],
        }
    }

    /// Direct irradiance at p with normal n from every light, with shadows, each light's
    /// contribution weighted by `weight(cos)`.
    fn direct(&self, p: Vec3, n: Vec3, weight: impl Fn(f32) -> f32) -> Spectrum {
        let mut e = Spectrum::ZERO;
        for l in &self.lights {
            let d = l.pos - p;
            let dist2 = d.length_squared();
            let dist = dist2.sqrt();
            let wi = d / dist;
            let cos = n.dot(wi);
            if cos <= 0.0 {
                continue;
            }
            let o = p + n * 1e-3 * (1.0 + p.abs().max_element());
            if self.bvh.occluded(o, wi, 0.0, dist * (1.0 - 1e-4)) {
                continue;
            }
            e += l.intensity * (weight(cos) * cos / dist2);
        }
        e
    }

    /// Pass 1 of the dipole: the irradiance point cloud.
    pub fn irradiance_cloud(&self, m: &DipoleMaterial, o: &CloudOptions) -> PointCloud {
        let areas: Vec<f32> = (0..self.mesh.tris.len())
            .map(|t| self.mesh.area(t))
            .collect();
        let samples: Vec<IrradianceSample> =
            crate::pointcloud::place_samples(&areas, o.points, o.seed, |t, u, v| {
                self.mesh.point(t, u, v)
            })
            .into_par_iter()
            .map(|((p, n), area)| {
                let e = self.direct(p, n, |c| m.transmittance(c));
                IrradianceSample { p, n, area, e }
            })
            .collect();
        PointCloud::new(samples, o.max_solid_angle)
    }

    /// Render at `width` x `height` with `spp_side`^2 stratified rays per pixel. The point
    /// cloud is built inside, so the time is that of a whole frame.
    pub fn render(
        &self,
        surface: &Surface,
        width: u32,
        height: u32,
        spp_side: u32,
        cloud: &CloudOptions,
    ) -> Film {
        let pc = match surface {
            Surface::Dipole(m) => Some(self.irradiance_cloud(m, cloud)),
            Surface::Lambert(_) => None,
        };
        let cam = &self.camera;
        let fwd = (cam.target - cam.eye).normalize();
        let right = fwd.cross(cam.up).normalize();
        let up = right.cross(fwd);
        let tan = (cam.fov_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let profile = match surface {
            Surface::Dipole(m) => Some(ProfileTable::new(m, 4096)),
            _ => None,
        };
        let rows: Vec<Vec<[f32; 3]>> = (0..height)
            .into_par_iter()
            .map(|y| {
                (0..width)
                    .map(|x| {
                        let mut acc = [0.0f32; 3];
                        for sy in 0..spp_side {
                            for sx in 0..spp_side {
                                let px =
                                    (x as f32 + (sx as f32 + 0.5) / spp_side as f32) / width as f32;
                                let py = (y as f32 + (sy as f32 + 0.5) / spp_side as f32)
                                    / height as f32;
                                let d = (fwd
                                    + right * ((2.0 * px - 1.0) * tan * aspect)
                                    + up * ((1.0 - 2.0 * py) * tan))
                                    .normalize();
                                let c =
                                    self.shade(cam.eye, d, surface, pc.as_ref(), profile.as_ref());
                                for k in 0..3 {
                                    acc[k] += c[k];
                                }
                            }
                        }
                        let n = (spp_side * spp_side) as f32;
                        acc.map(|v| v / n)
                    })
                    .collect()
            })
            .collect();
        Film {
            width,
            height,
            pixels: rows.into_iter().flatten().collect(),
        }
    }

    fn shade(
        &self,
        o: Vec3,
        d: Vec3,
        surface: &Surface,
        pc: Option<&PointCloud>,
        prof: Option<&ProfileTable>,
    ) -> [f32; 3] {
        let Some(hit) = self.bvh.intersect(o, d, 1e-4, f32::INFINITY) else {
            return self.background;
        };
        let (p, mut n) = self.mesh.point(hit.tri, hit.b1, hit.b2);
        if n.dot(d) > 0.0 {
            n = -n;
        }
        let wo = -d;
        let l = match surface {
            Surface::Lambert(rho) => *rho * FRAC_1_PI * self.direct(p, n, |_| 1.0),
            Surface::Dipole(m) => {
                let (Some(pc), Some(prof)) = (pc, prof) else {
                    return self.background;
                };
                let mo = pc.integrate(p, prof);
                mo * (m.transmittance(n.dot(wo)) * FRAC_1_PI)
            }
        };
        [l[0], l[1], l[2]]
    }
}

/// Rd per lane tabulated in scene units on a grid uniform in sqrt(r) (dense near the peak),
/// linearly interpolated, with the disk means that [`RadialProfile::mean_within`] asks for on
/// the same grid: the renderer's inner loop reads a table instead of evaluating eight
/// exponentials per sample.
#[derive(Clone, Debug)]
pub struct ProfileTable {
    pub r_max: f32,
    values: Vec<Spectrum>,
    means: Vec<Spectrum>,
}

impl ProfileTable {
    pub fn new(m: &DipoleMaterial, n: usize) -> ProfileTable {
        let r_max = m.r_max_scene();
        let radius = |k: usize| {
            let x = k as f32 / n as f32;
            r_max * x * x
        };
        ProfileTable {
            r_max,
            values: (0..=n).map(|k| m.rd_scene(radius(k))).collect(),
            means: (0..=n).map(|k| m.mean_rd_within_scene(radius(k))).collect(),
        }
    }

    #[inline]
    fn lookup(table: &[Spectrum], r_max: f32, r: f32) -> Spectrum {
        let n = table.len() - 1;
        let x = (r / r_max).max(0.0).sqrt() * n as f32;
        let i = (x as usize).min(n - 1);
        let t = x - i as f32;
        table[i] * (1.0 - t) + table[i + 1] * t
    }

    /// Rd at distance r (scene units), zero beyond `r_max`.
    #[inline]
    pub fn at(&self, r: f32) -> Spectrum {
        if !(r < self.r_max) {
            return Spectrum::ZERO;
        }
        Self::lookup(&self.values, self.r_max, r)
    }
}

impl RadialProfile for ProfileTable {
    #[inline]
    fn rd(&self, r: f32) -> Spectrum {
        self.at(r)
    }
    #[inline]
    fn mean_within(&self, a: f32) -> Spectrum {
        if !(a < self.r_max) {
            // A disk wider than the profile: everything within it, spread over it.
            return self.means[self.means.len() - 1] * (self.r_max * self.r_max / (a * a));
        }
        Self::lookup(&self.means, self.r_max, a)
    }
    #[inline]
    fn r_max(&self) -> f32 {
        self.r_max
    }
}

/// The thin-fin test object: a block with a fin, in millimetres, lit from behind and above,
/// seen from the front. `fin_mm` is the fin's thickness.
pub fn fin_scene(fin_mm: f32) -> Scene {
    let mesh = TriMesh::block_with_fin(40.0, 14.0, 20.0, fin_mm, 16.0);
    let lights = vec![
        PointLight {
            pos: Vec3::new(-15.0, 40.0, -70.0),
            intensity: Spectrum::splat(6000.0),
        },
        PointLight {
            pos: Vec3::new(40.0, 30.0, 80.0),
            intensity: Spectrum::splat(400.0),
        },
    ];
    let camera = Camera {
        eye: Vec3::new(12.0, 16.0, 75.0),
        target: Vec3::new(0.0, 1.0, 0.0),
        up: Vec3::Y,
        fov_deg: 38.0,
    };
    Scene::new(mesh, lights, camera)
}

/// A sphere of radius `r_mm` lit from behind and to the left (the terminator crosses the
/// visible side, so the glow past it shows) and faintly from the front.
pub fn sphere_scene(r_mm: f32) -> Scene {
    let mesh = TriMesh::sphere(Vec3::ZERO, r_mm, 96, 48);
    let lights = vec![
        PointLight {
            pos: Vec3::new(-r_mm * 4.0, r_mm * 1.0, -r_mm * 2.5),
            intensity: Spectrum::splat(40.0 * r_mm * r_mm),
        },
        PointLight {
            pos: Vec3::new(r_mm * 4.0, r_mm * 2.0, r_mm * 6.0),
            intensity: Spectrum::splat(1.5 * r_mm * r_mm),
        },
    ];
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, r_mm * 4.2),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_deg: 34.0,
    };
    Scene::new(mesh, lights, camera)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_fin_bleeds_and_lambert_does_not() {
        // Light only from behind: the fin's front face is in shadow for a Lambertian surface
        // but glows through the dipole.
        let mut s = fin_scene(2.0);
        s.lights.truncate(1);
        let m = DipoleMaterial::measured("marble", 1.0).unwrap();
        let cloud = CloudOptions {
            points: 20_000,
            ..Default::default()
        };
        let pc = s.irradiance_cloud(&m, &cloud);
        // A point on the fin's front face (z = +1), above the block.
        let x = Vec3::new(0.0, 8.0, 1.0);
        let glow = pc.integrate(x, &m);
        let prof = ProfileTable::new(&m, 4096);
        let fast = pc.integrate(x, &prof);
        assert!(
            (fast[0] - glow[0]).abs() < 0.01 * glow[0],
            "{fast:?} vs {glow:?}"
        );
        assert!(glow[0] > 0.0);
        let lam = s.direct(x, Vec3::Z, |_| 1.0);
        assert!(lam.is_black());
        // Through the thick block (20 mm) much less light arrives than through the fin.
        let y = Vec3::new(15.0, -7.0, 10.0);
        let thick = pc.integrate(y, &m);
        assert!(thick[0] < 0.2 * glow[0], "{thick:?} vs {glow:?}");
    }

    #[test]
    fn renders_are_deterministic() {
        let s = sphere_scene(5.0);
        let m = Surface::Dipole(DipoleMaterial::measured("skimmilk", 1.0).unwrap());
        let c = CloudOptions {
            points: 4000,
            ..Default::default()
        };
        let a = s.render(&m, 32, 32, 1, &c);
        let b = s.render(&m, 32, 32, 1, &c);
        assert_eq!(a.pixels, b.pixels);
        assert!(a
            .pixels
            .iter()
            .all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
    }
}
