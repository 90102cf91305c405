//! Measured BRDF data: the MERL binary format and the laboratory's plain CSV.
//!
//! The readers, writers and the interpolating [`MeasuredBrdf`] / [`GonioTable`] live in
//! `lustre_models::measured` (the `measured` reflection model), so that a scene file can use
//! measured data as a material without the scene crate depending on the laboratory; this
//! module re-exports them under their old path. The file layouts are documented there.

pub use lustre_models::measured::*;

use crate::AnalysisError;
use std::path::Path;

impl From<MeasuredError> for AnalysisError {
    fn from(e: MeasuredError) -> AnalysisError {
        match e {
            MeasuredError::Io { path, source } => AnalysisError::Io { path, source },
            MeasuredError::Format {
                path,
                line,
                message,
            } => AnalysisError::Format {
                path,
                line,
                message,
            },
        }
    }
}

/// Write `bytes` to `path`, creating its folder (the laboratory's error type).
pub(crate) fn write_lab_file(path: &Path, bytes: &[u8]) -> crate::Result<()> {
    lustre_models::measured::write_file(path, bytes).map_err(AnalysisError::from)
}
