//! The scene loader's integration tests, one binary for the crate: each test binary is linked
//! on its own and instantiates its own copy of the generic code it uses, so one binary per
//! crate pays that once (docs/testing.md). Each module is one subject; `support` writes the
//! glTF files they load.

mod animation_examples;
mod environment;
mod errors;
mod exact_normals;
mod examples;
mod glass_errors;
mod gltf;
mod hardening;
mod loading;
mod mitsuba;
mod mitsuba_relief;
mod never_panics;
mod ply;
mod relief;
mod spectra;
mod subsurface;
mod support;
mod textures;
