//! # lustre-core
//!
//! The vocabulary every other Lustre crate speaks: vectors and shading frames, spectra,
//! deterministic sampling, the [`Brdf`] interface with its parameter lists, lights,
//! the perspective camera, the built runtime [`Scene`](scene::Scene) and the [`Film`](film::Film).
//!
//! Key design decision: *lighting is evaluated in one place* ([`shading`]). The rasterizer
//! (at vertices or pixels) and the ray tracer (at hit points) call the same function, so the
//! two renderers agree by construction wherever the physics says they must, and the two
//! lighting conventions (classic intensities and radiometric radiance) are defined once.

// `!(x > 0.0)` is how this code says "not positive, or NaN": keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![allow(clippy::needless_range_loop)]

pub mod brdf;
pub mod bsdf;
pub mod camera;
pub mod color;
pub mod distribution;
pub mod env_file;
pub mod environment;
pub mod exr_file;
pub mod film;
pub mod ibl;
pub mod io;
pub mod lanes;
pub mod light;
pub mod light_shape;
pub mod material;
pub mod math;
pub mod mesh;
pub mod sampling;
pub mod scene;
pub mod schema;
pub mod setting;
pub mod shading;
pub mod sky;
pub mod spectrum;
pub mod studio;
pub mod texture;
pub mod two_sided;

pub use brdf::{Brdf, BrdfSample, EvalContext, LobeFlags};
pub use math::{Frame, Mat4, Vec2, Vec3, Vec4};
pub use spectrum::Spectrum;
