//! The ray tracer's integration tests, one binary for the crate: each test binary is linked on
//! its own and instantiates its own copy of the generic code it uses, so one binary per crate
//! pays that once (docs/testing.md). Each module is one subject; `common` builds the scenes
//! they share.

mod analytic;
mod common;
mod determinism;
mod environment;
mod fitted_colours;
mod glass;
mod htsg_mirror;
mod motion_blur;
mod orthographic;
mod relief;
mod robustness;
mod sampling;
mod spectral;
mod subsurface;
mod textures;
