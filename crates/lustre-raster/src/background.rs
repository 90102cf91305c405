//! What the pixels that no triangle covers show: the scene's environment seen along the
//! camera ray through the pixel centre (sun disc included), unless the environment is hidden
//! from the camera (`visible = false`) or absent, when they show the background colour.
//!
//! The environment is looked up in linear sRGB, in either colour mode: the raster's spectral
//! mode integrates surface lighting over wavelengths, and a background texel has no surface
//! to integrate, so its RGB is the answer.
//!
//! The map is read at `lustre_core::environment::uv_of_direction`'s (u, v), the mapping the
//! tracer's camera ray uses too, so a pixel shows the texel the tracer sees along its
//! centre, except within 1/256 of a texel of a texel's edge: the (u, v) is computed exactly
//! at the corners of 8 x 8 pixel blocks (aligned to the image, so the tiling does not
//! change it) and interpolated bilinearly between them, the two polynomial arctangents per
//! pixel being most of a background pixel's cost. A block is looked up exactly, pixel by
//! pixel, where the interpolation would not hold: where its (u, v) at the centre pixel is
//! more than [`UV_TOLERANCE_TEXELS`] from the interpolated one (the error of a bilinear
//! interpolation of a smooth function is largest near the middle), where it straddles the
//! map's seam u = 0 or a pole (its corners' u more than half a turn apart), and where the
//! sun disc may lie in it.

use lustre_core::camera::Camera;
use lustre_core::environment::EnvMap;
use lustre_core::environment::{EnvSource, Environment};
use lustre_core::math::{Mat3, Mat4, Vec2, Vec3};
use lustre_core::scene::Scene;

pub(crate) struct Background<'a> {
    colour: [f32; 3],
    /// The environment, the camera's rays and camera space -> the map frame in one matrix.
    env: Option<(&'a Environment, Rays, Mat3)>,
}

/// Camera rays through pixel centres, with the camera's inverse view made once.
struct Rays {
    camera_to_world: Mat4,
    tan_half: f32,
    aspect: f32,
    width: f32,
    height: f32,
}

impl Rays {
    fn new(cam: &Camera) -> Rays {
        Rays {
            camera_to_world: cam.view_matrix().inverse(),
            // An orthographic camera looks along one direction from every pixel: a zero
            // slope makes every direction below the view direction itself.
            tan_half: match cam.projection {
                lustre_core::camera::Projection::Perspective => (0.5 * cam.fov_y).tan(),
                lustre_core::camera::Projection::Orthographic { .. } => 0.0,
            },
            aspect: cam.aspect(),
            width: cam.width as f32,
            height: cam.height as f32,
        }
    }

    /// The direction through the centre of pixel (x, y) in camera space (not unit).
    #[inline]
    fn camera_direction(&self, x: i64, y: i64) -> Vec3 {
        let ndc_x = 2.0 * (x as f32 + 0.5) / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / self.height;
        Vec3::new(
            ndc_x * self.tan_half * self.aspect,
            ndc_y * self.tan_half,
            -1.0,
        )
    }

    /// The unit world direction through the centre of pixel (x, y), as
    /// [`Camera::ray_through`] computes it.
    #[cfg(test)]
    fn direction(&self, x: i64, y: i64) -> Vec3 {
        self.camera_to_world
            .transform_vector3(self.camera_direction(x, y))
            .normalize()
    }
}

impl<'a> Background<'a> {
    pub(crate) fn new(scene: &'a Scene) -> Background<'a> {
        let env = scene
            .environment
            .as_ref()
            .filter(|e| e.visible_to_camera)
            .map(|e| {
                let rays = Rays::new(&scene.camera);
                let to_map = e.orientation.transpose() * Mat3::from_mat4(rays.camera_to_world);
                (e, rays, to_map)
            });
        Background {
            colour: scene.background.0,
            env,
        }
    }

    /// The colour of the pixels when no environment is in view.
    pub(crate) fn colour(&self) -> [f32; 3] {
        self.colour
    }

    /// True when every pixel shows the same colour (no environment in view).
    pub(crate) fn is_uniform(&self) -> bool {
        self.env.is_none()
    }

    /// The background of pixel (x, y).
    #[inline]
    pub(crate) fn at(&self, x: i64, y: i64) -> [f32; 3] {
        match &self.env {
            None => self.colour,
            Some((env, rays, to_map)) => {
                let c = radiance_rgb(env, (*to_map * rays.camera_direction(x, y)).normalize());
                if c.iter().all(|v| v.is_finite()) {
                    c
                } else {
                    self.colour
                }
            }
        }
    }
}

/// The environment's radiance along unit map-frame direction `d` in linear sRGB, scale and
/// sun included: [`Environment::radiance_rgb`] of the map-frame direction.
#[inline]
fn radiance_rgb(env: &Environment, d: Vec3) -> [f32; 3] {
    let mut l = match &env.source {
        EnvSource::Constant(rgb) => rgb.0,
        EnvSource::Map(m) => m.texels[m.texel_index(d)],
    };
    if let Some(sun) = env.sun.as_ref().filter(|s| s.covers(d)) {
        for (l, s) in l.iter_mut().zip(sun.radiance.0) {
            *l += s;
        }
    }
    l.map(|v| v * env.scale)
}

/// The side of the pixel blocks over which a map's (u, v) is interpolated.
const BLOCK: i64 = 8;

/// How far the interpolated (u, v) may be from the exact one at a block's centre pixel, in
/// texels of the map along each axis.
pub(crate) const UV_TOLERANCE_TEXELS: f32 = 1.0 / 256.0;

impl Background<'_> {
    /// The background of every pixel of `rect`, row-major.
    pub(crate) fn tile(&self, rect: crate::scan::PixelRect) -> Vec<[f32; 3]> {
        self.tile_where(rect, |_| true)
    }

    /// As [`Background::tile`], a map's blocks (the part of each inside `rect`) looked up
    /// only where `shown` says some pixel of the block shows the background; the others
    /// hold the background colour (they are covered, so never read).
    pub(crate) fn tile_where(
        &self,
        rect: crate::scan::PixelRect,
        shown: impl Fn(crate::scan::PixelRect) -> bool,
    ) -> Vec<[f32; 3]> {
        let Some((env, rays, to_map)) = &self.env else {
            return vec![self.colour; rect.width() * rect.height()];
        };
        let EnvSource::Map(map) = &env.source else {
            return (rect.y0..rect.y1)
                .flat_map(|y| (rect.x0..rect.x1).map(move |x| (x, y)))
                .map(|(x, y)| self.at(x, y))
                .collect();
        };
        let width = rect.width();
        let mut out = vec![self.colour; width * rect.height()];
        let dir = |x: i64, y: i64| *to_map * rays.camera_direction(x, y);
        let uv = |x: i64, y: i64| lustre_core::environment::uv_of_direction(dir(x, y));
        let first = |v: i64| v.div_euclid(BLOCK) * BLOCK;
        for by in (first(rect.y0)..rect.y1).step_by(BLOCK as usize) {
            for bx in (first(rect.x0)..rect.x1).step_by(BLOCK as usize) {
                let (ys, xs) = (
                    by.max(rect.y0)..(by + BLOCK).min(rect.y1),
                    bx.max(rect.x0)..(bx + BLOCK).min(rect.x1),
                );
                let part = crate::scan::PixelRect {
                    x0: xs.start,
                    y0: ys.start,
                    x1: xs.end,
                    y1: ys.end,
                };
                if !shown(part) {
                    continue;
                }
                let corners = [
                    uv(bx, by),
                    uv(bx + BLOCK, by),
                    uv(bx, by + BLOCK),
                    uv(bx + BLOCK, by + BLOCK),
                ];
                let smooth = self.interpolates(env, map, &corners, bx, by, &dir);
                for y in ys {
                    let row = (y - rect.y0) as usize * width;
                    if !smooth {
                        for x in xs.clone() {
                            out[row + (x - rect.x0) as usize] = self.at(x, y);
                        }
                        continue;
                    }
                    let fy = (y - by) as f32 * (1.0 / BLOCK as f32);
                    let left = corners[0] + (corners[2] - corners[0]) * fy;
                    let right = corners[1] + (corners[3] - corners[1]) * fy;
                    let step = (right - left) * (1.0 / BLOCK as f32);
                    let texel = |x: i64| map.texel_index_uv(left + step * (x - bx) as f32);
                    let colour = |i: usize| {
                        let c = map.texels[i].map(|v| v * env.scale);
                        if c.iter().all(|v| v.is_finite()) {
                            c
                        } else {
                            self.colour
                        }
                    };
                    let span =
                        row + (xs.start - rect.x0) as usize..row + (xs.end - rect.x0) as usize;
                    // The interpolated (u, v) is monotonic along the row (a product by an
                    // increasing integer, then a sum, each rounded once), and so is the
                    // texel index of each axis: when the row's two ends read one texel,
                    // every pixel between them reads it too (a texel spans many pixels).
                    let first = texel(xs.start);
                    if first == texel(xs.end - 1) {
                        out[span].fill(colour(first));
                    } else {
                        for (x, o) in xs.clone().zip(&mut out[span]) {
                            *o = colour(texel(x));
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether the block of pixels from (bx, by), whose corners' (u, v) are `corners`, may
    /// be interpolated (see the module page).
    fn interpolates(
        &self,
        env: &Environment,
        map: &EnvMap,
        corners: &[Vec2; 4],
        bx: i64,
        by: i64,
        dir: &impl Fn(i64, i64) -> Vec3,
    ) -> bool {
        let (lo, hi) = corners.iter().fold((f32::MAX, f32::MIN), |(lo, hi), c| {
            (lo.min(c.x), hi.max(c.x))
        });
        if hi - lo > 0.5 {
            return false;
        }
        let half = BLOCK / 2;
        let exact = lustre_core::environment::uv_of_direction(dir(bx + half, by + half));
        let mean = (corners[0] + corners[1] + corners[2] + corners[3]) * 0.25;
        let off = (exact - mean).abs();
        if !(off.x * map.width as f32 <= UV_TOLERANCE_TEXELS
            && off.y * map.height as f32 <= UV_TOLERANCE_TEXELS)
        {
            return false;
        }
        let Some(sun) = env.sun.as_ref() else {
            return true;
        };
        // A pixel's direction is a convex combination of the corners' (the ray direction is
        // linear in the pixel), so the block lies in the cone around its centre that holds
        // the corners; the sun may be seen in it if its disc meets that cone.
        let c = dir(bx + half, by + half).normalize();
        let cos_reach = [
            (bx, by),
            (bx + BLOCK, by),
            (bx, by + BLOCK),
            (bx + BLOCK, by + BLOCK),
        ]
        .iter()
        .map(|&(x, y)| c.dot(dir(x, y).normalize()))
        .fold(1.0f32, f32::min)
        .clamp(-1.0, 1.0);
        if cos_reach <= 0.0 {
            return false;
        }
        let sin_reach = (1.0 - cos_reach * cos_reach).sqrt();
        let (sin_r, cos_r) = sun.angular_radius.sin_cos();
        // cos(reach + radius), with a margin for the rounding of the normalised directions.
        let cos_limit = cos_reach * cos_r - sin_reach * sin_r - 1e-5;
        c.dot(sun.direction) < cos_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each pixel of `scene`'s background through `tile` against the exact `at`: the
    /// number that differ, and the number of pixels that see the sun.
    fn tile_against_exact(scene: &Scene) -> (usize, usize) {
        let bg = Background::new(scene);
        let (w, h) = (scene.camera.width as i64, scene.camera.height as i64);
        let whole = bg.tile(crate::scan::PixelRect {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        });
        // Another tiling, not aligned to the blocks, gives the same pixels.
        let rect = crate::scan::PixelRect {
            x0: 13,
            y0: 7,
            x1: 77,
            y1: 50,
        };
        let part = bg.tile(rect);
        for y in rect.y0..rect.y1 {
            for x in rect.x0..rect.x1 {
                let k = ((y - rect.y0) * (rect.x1 - rect.x0) + x - rect.x0) as usize;
                assert_eq!(part[k], whole[(y * w + x) as usize], "({x}, {y})");
            }
        }
        let (env, rays, to_map) = bg.env.as_ref().expect("an environment in view");
        let (mut differ, mut sun) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                let exact = bg.at(x, y);
                let d = (*to_map * rays.camera_direction(x, y)).normalize();
                let sees_sun = env.sun.as_ref().is_some_and(|s| s.covers(d));
                if sees_sun {
                    sun += 1;
                    assert_eq!(whole[(y * w + x) as usize], exact, "sun pixel ({x}, {y})");
                }
                if whole[(y * w + x) as usize] != exact {
                    differ += 1;
                }
            }
        }
        (differ, sun)
    }

    #[test]
    fn a_tile_shows_the_exact_texel_but_at_texel_edges_whatever_the_tiling() {
        let mut scene = lustre_scene::default_scene().scene;
        scene.camera.width = 320;
        scene.camera.height = 180;
        scene.environment = lustre_core::environment::named("studio");
        let (differ, _) = tile_against_exact(&scene);
        // Interpolated within 1/256 of a texel: at most that share of the pixels (those
        // within it of a texel edge, along either axis) may show the neighbouring texel.
        let pixels = (320 * 180) as f32;
        assert!(
            differ as f32 <= 2.0 * UV_TOLERANCE_TEXELS * pixels,
            "{differ} of {pixels}"
        );
    }

    #[test]
    fn the_sun_disc_is_looked_up_exactly() {
        let mut scene = lustre_scene::default_scene().scene;
        scene.camera.width = 160;
        scene.camera.height = 120;
        scene.camera.fov_y = 3f32.to_radians();
        let env = lustre_core::environment::named("sky").expect("sky");
        let to_sun = env.sun_direction().expect("a sun");
        scene.camera.look_at = scene.camera.eye + to_sun;
        scene.camera.up = if to_sun.y.abs() > 0.99 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        scene.environment = Some(env);
        let (differ, sun) = tile_against_exact(&scene);
        assert!(sun > 100, "the sun covers {sun} pixels");
        assert!(
            differ as f32 <= 2.0 * UV_TOLERANCE_TEXELS * (160 * 120) as f32,
            "{differ}"
        );
    }

    #[test]
    fn rays_match_the_cameras_own() {
        let mut scene = lustre_scene::default_scene().scene;
        scene.camera.width = 37;
        scene.camera.height = 23;
        let rays = Rays::new(&scene.camera);
        for (x, y) in [(0, 0), (36, 22), (18, 11), (5, 20)] {
            let (_, want) = scene
                .camera
                .ray_through(glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            assert!((rays.direction(x, y) - want).length() < 1e-5);
        }
    }
}
