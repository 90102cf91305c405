//! The command line's integration tests, one binary for the crate: each test binary is linked
//! on its own and instantiates its own copy of the generic code it uses, so one binary per
//! crate pays that once (docs/testing.md). Each module is one subject; `common` holds the
//! binary under test and the scratch folders.

mod agreement;
mod commands;
mod common;
mod formats;
mod golden;
mod hardening;
mod measured;
mod raster_flags;
mod sequence;
mod tutorial;

// The glTF writer of the scene crate's tests, shared so both build the same files.
#[path = "../../../lustre-scene/tests/scene/support/gltf_writer.rs"]
mod gltf_writer;
