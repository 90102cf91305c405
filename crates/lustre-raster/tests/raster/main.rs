//! The rasterizer's integration tests, one binary for the crate: every test binary links the
//! whole workspace, so one link instead of one per subject is most of the tests' build time.
//! Each module is one subject; `common` builds the scenes they share.

mod antialiasing;
mod background;
mod clipping;
mod common;
mod culling;
mod depth_order;
mod determinism;
mod exact_normals;
mod fast_phong;
mod fill_rule;
mod ibl;
mod measured_metals;
mod robustness;
mod shading_modes;
mod silhouettes;
mod spectral;
mod textures;
mod white_balance;
