//! The perspective camera of the lecture: eye, look-at, up, vertical field of view; and an
//! orthographic camera, whose rays are parallel and whose view is a box of a given height.
//!
//! World -> camera is a right-handed look-at (the camera looks down its -z axis); camera ->
//! clip is OpenGL's perspective matrix, so after the divide x, y, z are in [-1, 1]. The
//! viewport maps x to [0, width) left to right and y to [0, height) top to bottom (image
//! rows), and depth to [0, 1]. Primary rays of the tracer go through the same pixel
//! positions, so the two renderers see the same picture plane. The orthographic camera's
//! clip space is OpenGL's orthographic box (w = 1): a point's pixel does not depend on its
//! depth, every primary ray has the view direction, and they start on the plane through
//! the eye.

use crate::math::{Mat4, Vec2, Vec3, Vec4};

/// How the camera projects the scene onto its film.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Projection {
    /// Through the eye, with the vertical field of view `fov_y`.
    #[default]
    Perspective,
    /// Parallel to the view direction; the film spans `height` world units vertically
    /// and `height * aspect` horizontally, centred on the eye.
    Orthographic { height: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians, in (0, pi).
    pub fov_y: f32,
    pub width: u32,
    pub height: u32,
    pub near: f32,
    pub far: f32,
    pub projection: Projection,
}

impl Camera {
    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// World -> camera space.
    pub fn view_matrix(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye, self.look_at, self.up)
    }

    /// Camera -> clip space (OpenGL convention, z in [-w, w]).
    pub fn projection_matrix(&self) -> Mat4 {
        match self.projection {
            Projection::Perspective => {
                Mat4::perspective_rh_gl(self.fov_y, self.aspect(), self.near, self.far)
            }
            Projection::Orthographic { height } => {
                let (hw, hh) = (0.5 * height * self.aspect(), 0.5 * height);
                Mat4::orthographic_rh_gl(-hw, hw, -hh, hh, self.near, self.far)
            }
        }
    }

    /// The unit vector from world point `p` towards the camera, the view direction that
    /// shading uses: towards the eye, or for an orthographic camera against the view
    /// direction everywhere.
    #[inline]
    pub fn toward_camera(&self, p: Vec3) -> Vec3 {
        match self.projection {
            Projection::Perspective => (self.eye - p).normalize_or_zero(),
            Projection::Orthographic { .. } => (self.eye - self.look_at).normalize_or_zero(),
        }
    }

    /// World -> clip space.
    pub fn view_projection(&self) -> Mat4 {
        self.projection_matrix() * self.view_matrix()
    }

    /// Clip space -> screen: (pixel x, pixel y, depth in [0, 1], 1/w).
    #[inline]
    pub fn clip_to_screen(&self, c: Vec4) -> Vec4 {
        let inv_w = 1.0 / c.w;
        let ndc = c.truncate() * inv_w;
        Vec4::new(
            (ndc.x + 1.0) * 0.5 * self.width as f32,
            (1.0 - ndc.y) * 0.5 * self.height as f32,
            (ndc.z + 1.0) * 0.5,
            inv_w,
        )
    }

    /// The world-space ray through a point of the film, in pixel units (x right, y down).
    /// Returns (origin, unit direction).
    pub fn ray_through(&self, film: Vec2) -> (Vec3, Vec3) {
        let ndc_x = 2.0 * film.x / self.width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * film.y / self.height as f32;
        if let Projection::Orthographic { height } = self.projection {
            let inv_view = self.view_matrix().inverse();
            let on_film = Vec3::new(
                0.5 * height * self.aspect() * ndc_x,
                0.5 * height * ndc_y,
                0.0,
            );
            let dir = inv_view.transform_vector3(-Vec3::Z).normalize();
            return (inv_view.transform_point3(on_film), dir);
        }
        let tan_half = (0.5 * self.fov_y).tan();
        let dir_cam = Vec3::new(ndc_x * tan_half * self.aspect(), ndc_y * tan_half, -1.0);
        let inv_view = self.view_matrix().inverse();
        let dir = inv_view.transform_vector3(dir_cam).normalize();
        (self.eye, dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 90f32.to_radians(),
            width: 200,
            height: 100,
            near: 1.0,
            far: 100.0,
            projection: Projection::Perspective,
        }
    }

    fn ortho() -> Camera {
        Camera {
            projection: Projection::Orthographic { height: 4.0 },
            ..cam()
        }
    }

    #[test]
    fn orthographic_projection_by_hand() {
        // Height 4 over 100 rows, aspect 2: 25 pixels per unit, whatever the depth.
        let c = ortho();
        for z in [-1.5, -5.0, -60.0] {
            let s = c.clip_to_screen(c.projection_matrix() * Vec4::new(1.0, 1.0, z, 1.0));
            assert!(
                (s.x - 125.0).abs() < 1e-3 && (s.y - 25.0).abs() < 1e-3,
                "{s:?}"
            );
        }
        let n = c.clip_to_screen(c.projection_matrix() * Vec4::new(0.0, 0.0, -1.0, 1.0));
        let f = c.clip_to_screen(c.projection_matrix() * Vec4::new(0.0, 0.0, -100.0, 1.0));
        assert!(n.z.abs() < 1e-5 && (f.z - 1.0).abs() < 1e-4);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_start_where_the_point_projects() {
        let c = ortho();
        let world = Vec3::new(0.7, -1.3, -2.0);
        let s = c.clip_to_screen(c.view_projection() * world.extend(1.0));
        let (o, d) = c.ray_through(Vec2::new(s.x, s.y));
        assert_eq!(d, -Vec3::Z);
        // The ray from the film point reaches the world point along the view direction.
        let t = (world - o).dot(d);
        assert!((o + d * t - world).length() < 1e-5, "{o} {d}");
        assert!((o.z - 5.0).abs() < 1e-6);
        let (_, d2) = c.ray_through(Vec2::new(3.0, 97.0));
        assert_eq!(d, d2);
        assert_eq!(c.toward_camera(world), Vec3::Z);
    }

    #[test]
    fn view_matrix_by_hand() {
        // Camera at z = 5 looking at the origin: world (0,0,0) is 5 in front, i.e. z = -5.
        let v = cam().view_matrix();
        let p = v.transform_point3(Vec3::ZERO);
        assert!((p - Vec3::new(0.0, 0.0, -5.0)).length() < 1e-6);
        let q = v.transform_point3(Vec3::new(1.0, 2.0, 0.0));
        assert!((q - Vec3::new(1.0, 2.0, -5.0)).length() < 1e-6);
    }

    #[test]
    fn projection_by_hand() {
        // fov 90: tan(45) = 1. A point at camera z = -5 and y = 5 lies on the top edge.
        let c = cam();
        let clip = c.projection_matrix() * Vec4::new(0.0, 5.0, -5.0, 1.0);
        assert!((clip.w - 5.0).abs() < 1e-5);
        let s = c.clip_to_screen(clip);
        assert!((s.x - 100.0).abs() < 1e-4 && s.y.abs() < 1e-4);
        // x: aspect 2, so x = 10 at z = -5 is the right edge.
        let s = c.clip_to_screen(c.projection_matrix() * Vec4::new(10.0, 0.0, -5.0, 1.0));
        assert!((s.x - 200.0).abs() < 1e-3 && (s.y - 50.0).abs() < 1e-4);
        // Depth: near plane -> 0, far plane -> 1.
        let n = c.clip_to_screen(c.projection_matrix() * Vec4::new(0.0, 0.0, -1.0, 1.0));
        let f = c.clip_to_screen(c.projection_matrix() * Vec4::new(0.0, 0.0, -100.0, 1.0));
        assert!(n.z.abs() < 1e-5 && (f.z - 1.0).abs() < 1e-4);
    }

    #[test]
    fn rays_go_through_the_projected_pixel() {
        let c = cam();
        let world = Vec3::new(0.7, -1.3, -2.0);
        let s = c.clip_to_screen(c.view_projection() * world.extend(1.0));
        let (o, d) = c.ray_through(Vec2::new(s.x, s.y));
        let to = (world - o).normalize();
        assert!((to - d).length() < 1e-5);
    }
}
