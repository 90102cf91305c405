//! Reading environment maps from files: OpenEXR ([`crate::exr_file`], the reader texture
//! images share) and Radiance RGBE `.hdr`
//! (the image crate's reader), with the checks that keep bad files out of pictures.
//!
//! - The file must exist and be a regular file; its format is chosen by extension
//!   (`.exr`, `.hdr`), anything else is refused by name.
//! - Its size is read from the header before any pixel is: a map must be equirectangular
//!   (width exactly twice the height) and at most [`MAX_MAP_WIDTH`] x [`MAX_MAP_WIDTH`] / 2
//!   texels (4096 x 2048: 96 MiB of RGB floats, plus the sampling tables), so that a huge
//!   or hostile header cannot ask for gigabytes.
//! - Texels that are NaN, infinite or negative are set to 0 and counted
//!   ([`LoadedMap::cleaned_texels`]) so that the loader can warn with the number.

use crate::environment::EnvMap;
use std::path::Path;

/// The widest map accepted (its height is half of it).
pub const MAX_MAP_WIDTH: u32 = 4096;

/// Why a map could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvFileError {
    #[error("{path}: no such file")]
    Missing { path: String },
    #[error("{path}: not a regular file")]
    NotAFile { path: String },
    #[error("{path}: unknown map format (use .exr or .hdr)")]
    Format { path: String },
    #[error("{path}: cannot read the map: {message}")]
    Unreadable { path: String, message: String },
    #[error("{path}: a {width} x {height} map is not equirectangular (the width must be exactly twice the height)")]
    NotEquirectangular {
        path: String,
        width: u32,
        height: u32,
    },
    #[error("{path}: a {width} x {height} map exceeds the limit of {max} x {} texels", max / 2)]
    TooLarge {
        path: String,
        width: u32,
        height: u32,
        max: u32,
    },
}

/// A map read from a file, and how many of its texels were cleaned.
#[derive(Debug)]
pub struct LoadedMap {
    pub map: EnvMap,
    /// Texels with a NaN, infinite or negative channel, set to black.
    pub cleaned_texels: usize,
}

fn check_size(path: &str, width: u32, height: u32) -> Result<(), EnvFileError> {
    if width > MAX_MAP_WIDTH || height > MAX_MAP_WIDTH / 2 {
        return Err(EnvFileError::TooLarge {
            path: path.into(),
            width,
            height,
            max: MAX_MAP_WIDTH,
        });
    }
    if height == 0 || width != 2 * height {
        return Err(EnvFileError::NotEquirectangular {
            path: path.into(),
            width,
            height,
        });
    }
    Ok(())
}

/// Read an equirectangular map (see the module page for the checks).
pub fn load_map(path: &Path) -> Result<LoadedMap, EnvFileError> {
    let name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|_| EnvFileError::Missing { path: name.clone() })?;
    if !meta.is_file() {
        return Err(EnvFileError::NotAFile { path: name });
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let unreadable = |message: String| EnvFileError::Unreadable {
        path: name.clone(),
        message,
    };
    let (width, height, texels) = match ext.as_deref() {
        Some("exr") => crate::exr_file::read_rgb(path, |w, h| check_size(&name, w, h), unreadable)?,
        Some("hdr") => {
            let reader = image::ImageReader::open(path)
                .map_err(|e| unreadable(e.to_string()))?
                .with_guessed_format()
                .map_err(|e| unreadable(e.to_string()))?;
            let (w, h) = reader
                .into_dimensions()
                .map_err(|e| unreadable(e.to_string()))?;
            check_size(&name, w, h)?;
            let img = image::ImageReader::open(path)
                .map_err(|e| unreadable(e.to_string()))?
                .with_guessed_format()
                .map_err(|e| unreadable(e.to_string()))?
                .decode()
                .map_err(|e| unreadable(e.to_string()))?
                .into_rgb32f();
            let texels = img.pixels().map(|p| p.0).collect();
            (img.width(), img.height(), texels)
        }
        _ => return Err(EnvFileError::Format { path: name }),
    };
    check_size(&name, width, height)?;
    let cleaned_texels = texels
        .iter()
        .filter(|t: &&[f32; 3]| t.iter().any(|v| !(v.is_finite() && *v >= 0.0)))
        .count();
    Ok(LoadedMap {
        map: EnvMap::new(width, height, texels),
        cleaned_texels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("lustre-envfile-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_exr_round_trips_and_bad_texels_are_counted() {
        let mut film = crate::film::Film::new(8, 4, [0.5, 0.25, 1.0]);
        film.set(1, 1, [f32::NAN, 1.0, 1.0]);
        film.set(2, 1, [f32::INFINITY, 1.0, 1.0]);
        film.set(3, 3, [-1.0, 1.0, 1.0]);
        let p = dir().join("m.exr");
        film.write_exr(&p).unwrap();
        let m = load_map(&p).unwrap();
        assert_eq!((m.map.width, m.map.height), (8, 4));
        assert_eq!(m.cleaned_texels, 3);
        assert_eq!(m.map.texel(1, 1), [0.0, 1.0, 1.0]);
        assert_eq!(m.map.texel(0, 0), [0.5, 0.25, 1.0]);
    }

    #[test]
    fn an_hdr_is_read() {
        let p = dir().join("m.hdr");
        let img = image::Rgb32FImage::from_fn(16, 8, |x, _| image::Rgb([x as f32, 1.0, 0.5]));
        image::DynamicImage::ImageRgb32F(img).save(&p).unwrap();
        let m = load_map(&p).unwrap();
        assert_eq!((m.map.width, m.map.height), (16, 8));
        assert!((m.map.texel(4, 2)[0] - 4.0).abs() < 0.05);
    }

    #[test]
    fn bad_files_are_refused_by_name() {
        let d = dir();
        let missing = d.join("nope.exr");
        assert!(matches!(
            load_map(&missing),
            Err(EnvFileError::Missing { .. })
        ));
        let square = d.join("square.exr");
        crate::film::Film::new(4, 4, [1.0; 3])
            .write_exr(&square)
            .unwrap();
        let e = load_map(&square).unwrap_err();
        assert!(
            matches!(
                e,
                EnvFileError::NotEquirectangular {
                    width: 4,
                    height: 4,
                    ..
                }
            ),
            "{e}"
        );
        let garbage = d.join("garbage.exr");
        std::fs::write(&garbage, b"not an exr at all").unwrap();
        assert!(matches!(
            load_map(&garbage),
            Err(EnvFileError::Unreadable { .. })
        ));
        let garbage_hdr = d.join("garbage.hdr");
        std::fs::write(&garbage_hdr, b"#?RADIANCE\nnonsense").unwrap();
        assert!(matches!(
            load_map(&garbage_hdr),
            Err(EnvFileError::Unreadable { .. })
        ));
        let png = d.join("m.png");
        std::fs::write(&png, b"x").unwrap();
        assert!(matches!(load_map(&png), Err(EnvFileError::Format { .. })));
        assert!(matches!(load_map(&d), Err(EnvFileError::NotAFile { .. })));
    }

    #[test]
    fn the_size_cap_is_checked_from_the_header() {
        assert!(matches!(
            check_size("x", 8192, 4096),
            Err(EnvFileError::TooLarge { .. })
        ));
        assert!(check_size("x", 4096, 2048).is_ok());
    }
}
