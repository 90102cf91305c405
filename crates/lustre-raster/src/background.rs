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
//! centre.

use lustre_core::camera::Camera;
use lustre_core::environment::{EnvSource, Environment};
use lustre_core::math::{Mat3, Mat4, Vec3};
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

impl Background<'_> {
    /// The background of every pixel of `rect`, row-major.
    pub(crate) fn tile(&self, rect: crate::scan::PixelRect) -> Vec<[f32; 3]> {
        (rect.y0..rect.y1)
            .flat_map(|y| (rect.x0..rect.x1).map(move |x| (x, y)))
            .map(|(x, y)| self.at(x, y))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
