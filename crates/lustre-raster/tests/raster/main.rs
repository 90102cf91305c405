//! The rasterizer's integration tests, one binary for the crate: each test binary is linked on
//! its own and instantiates its own copy of the generic code it uses, so one binary per crate
//! pays that once (docs/testing.md). Each module is one subject; `common` builds the scenes
//! they share.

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
mod fitted_colours;
mod ibl;
mod lane_shading;
mod measured_metals;
mod orthographic;
mod relief;
mod render_target;
mod robustness;
mod shading_modes;
mod silhouettes;
mod spectral;
mod textures;
mod white_balance;
