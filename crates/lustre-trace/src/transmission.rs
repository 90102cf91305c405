//! What the path loop does at surfaces that let light through (`LobeFlags::TRANSMISSION`).
//!
//! * **Sides.** A transmitting material is shaded in the frame whose +z is the surface's
//!   outside (its geometric normal: a mesh's winding or normals, a sphere's outward
//!   normal), not in the viewer-facing frame of reflection models, so the model knows from
//!   which side the path arrives. A direction counts only where its shading side and its
//!   geometric side agree.
//! * **Media.** A refraction into the surface's inside (against the normal) enters the
//!   material's absorbing interior ([`lustre_core::brdf::Brdf::interior`]); a refraction out
//!   leaves it for the exterior, taken as clear. Every segment travelled inside is
//!   attenuated by Beer-Lambert, exp(-sigma_a t). Nested media work where each interface is
//!   modelled as its own surface with both indices (`ior`, `ext_ior`), as in a glass of
//!   water: glass/air, water/glass and water/air surfaces.
//! * **Dispersion.** In spectral mode a dispersive interface bends each wavelength its own
//!   way, so the path keeps one of its four wavelengths from there on, as pbrt-v4's
//!   `TerminateSecondary` does: the kept lane is chosen uniformly (the renderer stratifies
//!   lane i over the i-th quarter of 360-830 nm, so the chosen wavelength is uniform over
//!   the whole range), the other lanes are zeroed and it is weighted by 4, for the whole
//!   path's sums; from then on every model, light and emitter is evaluated at that
//!   wavelength in every lane (the models read their index at lane 0). The estimate stays
//!   unbiased; such paths carry more colour noise.
//! * **Shadow rays** treat every surface as opaque, dielectrics included: a light seen only
//!   through glass is reached by sampling the glass (the `path` integrator's caustics), not
//!   by a light sample. Lecture (point, spot, directional) lights reach a rough dielectric
//!   from the viewer's side only.

use glam::Vec3;
use lustre_core::math::Frame;
use lustre_core::spectrum::{Spectrum, LANES};

/// `base` turned so that its normal is on the geometric normal's side.
pub fn outward_frame(base: Frame, ng: Vec3) -> Frame {
    if base.n.dot(ng) < 0.0 {
        Frame {
            s: base.s,
            t: -base.t,
            n: -base.n,
        }
    } else {
        base
    }
}

/// True when a local direction with z = `local_z` and its world direction `w` lie on the
/// same side of the surface (shading and geometric normals may disagree near silhouettes).
pub fn sides_agree(local_z: f32, w: Vec3, ng: Vec3) -> bool {
    local_z != 0.0 && (local_z > 0.0) == (w.dot(ng) > 0.0)
}

/// Keep one wavelength alone: lane `lane` times the number of lanes, the others zero.
pub fn keep_lane(s: Spectrum, lane: usize) -> Spectrum {
    let mut out = Spectrum::ZERO;
    out.0[lane] = s.0[lane] * LANES as f32;
    out
}
