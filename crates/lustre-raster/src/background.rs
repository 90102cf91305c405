//! What the pixels that no triangle covers show: the scene's environment seen along the
//! camera ray through the pixel centre (sun disc included), unless the environment is hidden
//! from the camera (`visible = false`) or absent, when they show the background colour.
//!
//! The environment is looked up in linear sRGB, in either colour mode: the raster's spectral
//! mode integrates surface lighting over wavelengths, and a background texel has no surface
//! to integrate, so its RGB is the answer.

use lustre_core::camera::Camera;
use lustre_core::environment::Environment;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::scene::Scene;

pub(crate) struct Background<'a> {
    colour: [f32; 3],
    env: Option<(&'a Environment, Rays)>,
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

    /// The unit world direction through the centre of pixel (x, y), as
    /// [`Camera::ray_through`] computes it.
    fn direction(&self, x: i64, y: i64) -> Vec3 {
        let ndc_x = 2.0 * (x as f32 + 0.5) / self.width - 1.0;
        let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / self.height;
        let d = Vec3::new(
            ndc_x * self.tan_half * self.aspect,
            ndc_y * self.tan_half,
            -1.0,
        );
        self.camera_to_world.transform_vector3(d).normalize()
    }
}

impl<'a> Background<'a> {
    pub(crate) fn new(scene: &'a Scene) -> Background<'a> {
        let env = scene
            .environment
            .as_ref()
            .filter(|e| e.visible_to_camera)
            .map(|e| (e, Rays::new(&scene.camera)));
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
            Some((env, rays)) => {
                let c = env.radiance_rgb(rays.direction(x, y));
                if c.iter().all(|v| v.is_finite()) {
                    c
                } else {
                    self.colour
                }
            }
        }
    }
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
