//! The rarer path vertices, out of line so that their locals (a wavelength's light sets, a
//! material built at the hit) take no room in [`Tracer::shade`]'s common vertex (an RGB
//! path at an untextured material) and its values stay in registers there.

use super::{MaterialKind, PathState, Tracer, Vertex, Wave};
use crate::sampler::PathSampler;
use crate::transmission::keep_lane;
use lustre_core::math::Frame;
use lustre_core::sampling::power_heuristic;
use lustre_core::spectrum::LANES;

impl Tracer<'_> {
    /// The ray left the scene: the environment it sees, or the background at the camera.
    #[inline(never)]
    pub(super) fn shade_escaped(&self, wave: &Wave, p: &mut PathState) {
        match &self.env {
            Some(env) if p.bounce > 0 || env.env.visible_to_camera => {
                // The environment seen by the ray, MIS-weighted against its own
                // sampling unless the ray came from a delta lobe (or the camera).
                let le = env.env.radiance(p.ray.d, &wave.ctx);
                if !le.is_black() {
                    let w = if p.specular {
                        1.0
                    } else {
                        power_heuristic(1.0, p.prev_pdf, 1.0, self.p_env * env.pdf(p.ray.d))
                    };
                    p.add_light(p.beta * le * w, p.emission_direct, self.split());
                }
            }
            _ => {
                if p.bounce == 0 {
                    p.fixed += wave.background;
                    p.escaped = true;
                }
            }
        }
        p.done = true;
    }

    /// A textured material is built at the hit's UV, with the camera's pixel footprint
    /// there; a hit without UVs reads the textures at UV (0, 0).
    #[inline(never)]
    pub(super) fn scatter_textured(
        &self,
        wave: &Wave,
        at: &Vertex,
        p: &mut PathState,
        rng: &mut PathSampler,
        path: bool,
    ) {
        let tp = match self.accel.uv_triangle(at.hit) {
            Some(tri) => self.footprint.at(&tri, at.s.p),
            None => lustre_core::texture::TexPoint::default(),
        };
        let at_hit = at.material.at_point_in(&tp, wave.ctx.mode).into_owned();
        let textured = Vertex {
            material: &at_hit,
            kind: MaterialKind::of(&at_hit, wave.ctx.mode),
            ..*at
        };
        self.scatter(wave, &textured, p, rng, path);
    }

    /// Keep one of the four wavelengths, chosen uniformly (each lane's wavelength is
    /// uniform over a quarter of the range), and evaluate the rest of the path at it.
    #[inline(never)]
    pub(super) fn scatter_dispersive(
        &self,
        wave: &Wave,
        at: &Vertex,
        frames: (Frame, Frame),
        p: &mut PathState,
        rng: &mut PathSampler,
        path: bool,
    ) {
        let lane = ((rng.uniform() * LANES as f32) as usize).min(LANES - 1);
        p.beta = keep_lane(p.beta, lane);
        p.phys = keep_lane(p.phys, lane);
        p.indirect = keep_lane(p.indirect, lane);
        p.fixed = keep_lane(p.fixed, lane);
        let lambda = wave.ctx.lambdas.0[lane];
        p.hero = Some(lambda);
        let hero_wave = self.single_wavelength(lambda);
        self.scatter_at(&hero_wave, at, frames, p, rng, path);
    }
}
