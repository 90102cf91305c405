//! The scene loader's integration tests, one binary for the crate: every test binary links
//! the whole workspace, so one link instead of one per subject is most of the tests' build
//! time. Each module is one subject; `support` writes the glTF files they load.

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
mod never_panics;
mod ply;
mod spectra;
mod subsurface;
mod support;
mod textures;
