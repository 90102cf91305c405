//! The ray tracer's integration tests, one binary for the crate: every test binary links the
//! whole workspace, so one link instead of one per subject is most of the tests' build time.
//! Each module is one subject; `common` builds the scenes they share.

mod analytic;
mod common;
mod determinism;
mod environment;
mod glass;
mod htsg_mirror;
mod motion_blur;
mod robustness;
mod spectral;
mod subsurface;
mod textures;
