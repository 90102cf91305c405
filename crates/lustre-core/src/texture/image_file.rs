//! Reading texture images: PNG (8 or 16 bits per channel, grey or colour, with or without
//! alpha) through the image crate, OpenEXR through the one EXR reader
//! ([`crate::exr_file`]) that environment maps use too.
//!
//! - The file must be a regular file of at most [`MAX_TEXTURE_FILE_BYTES`]; it is read once
//!   with a bounded read ([`crate::io::read_bounded`]) for PNG, and its header is read
//!   before its pixels for EXR.
//! - Its size comes from the header before any pixel is decoded: each side at most
//!   [`MAX_TEXTURE_SIDE`], at most [`MAX_TEXTURE_TEXELS`] texels in all, and not empty.
//! - PNG values are decoded from sRGB to linear for colour data and read as they are
//!   (divided by 255 or 65535) for scalar data, unless the scene says otherwise; EXR values
//!   are linear already. Non-finite EXR texels become 0 and are counted for a warning.
//! - The image's alpha channel is dropped; grey images fill all three channels.

use crate::io::read_bounded;
use std::path::Path;

/// The longest side accepted.
pub const MAX_TEXTURE_SIDE: u32 = 16_384;
/// The most texels accepted (4096 x 4096): 192 MiB of RGB floats, 256 MiB with its pyramid.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 24;
/// The largest texture file read.
pub const MAX_TEXTURE_FILE_BYTES: u64 = 512 << 20;

/// How stored values become linear ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// The sRGB transfer curve (IEC 61966-2-1): colour images.
    Srgb,
    /// Values as stored: scalar data (roughness, height), normal maps, EXR.
    Linear,
}

impl Encoding {
    pub const NAMES: [&'static str; 2] = ["srgb", "linear"];
    pub fn parse(s: &str) -> Option<Encoding> {
        match s {
            "srgb" => Some(Encoding::Srgb),
            "linear" => Some(Encoding::Linear),
            _ => None,
        }
    }
}

/// Why an image could not be used; every message starts with the file's path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextureError {
    #[error("{path}: {reason}")]
    File { path: String, reason: String },
    #[error("{path}: unsupported image format (use .png or .exr)")]
    Format { path: String },
    #[error("{path}: cannot read the image: {message}")]
    Unreadable { path: String, message: String },
    #[error("{path}: the image is empty ({width} x {height})")]
    Empty {
        path: String,
        width: u32,
        height: u32,
    },
    #[error("{path}: a {width} x {height} image exceeds the limit of {MAX_TEXTURE_SIDE} texels per side and {MAX_TEXTURE_TEXELS} texels in all (see docs/limits.md)")]
    TooLarge {
        path: String,
        width: u32,
        height: u32,
    },
}

/// An image read from a file, linear.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedImage {
    pub width: usize,
    pub height: usize,
    /// Row-major, top row first.
    pub texels: Vec<[f32; 3]>,
    /// Texels with a non-finite channel, set to 0.
    pub cleaned_texels: usize,
}

/// Check an image's size against the caps before its pixels are decoded.
pub fn check_size(path: &str, width: u32, height: u32) -> Result<(), TextureError> {
    if width == 0 || height == 0 {
        return Err(TextureError::Empty {
            path: path.into(),
            width,
            height,
        });
    }
    if width > MAX_TEXTURE_SIDE
        || height > MAX_TEXTURE_SIDE
        || width as u64 * height as u64 > MAX_TEXTURE_TEXELS
    {
        return Err(TextureError::TooLarge {
            path: path.into(),
            width,
            height,
        });
    }
    Ok(())
}

/// Read a texture image (see the module page for the checks).
pub fn load(path: &Path, encoding: Encoding) -> Result<LoadedImage, TextureError> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let unreadable = |message: String| TextureError::Unreadable {
        path: name.clone(),
        message,
    };
    let file_error = |e: crate::io::FileError| TextureError::File {
        path: name.clone(),
        reason: e.reason,
    };
    match ext.as_deref() {
        Some("png") => {
            let bytes = read_bounded(path, MAX_TEXTURE_FILE_BYTES).map_err(file_error)?;
            decode_png(&name, &bytes, encoding)
        }
        Some("exr") => {
            // The file-size and regular-file checks, without reading the pixels twice.
            let meta = std::fs::metadata(path).map_err(|e| TextureError::File {
                path: name.clone(),
                reason: crate::io::os_reason(&e),
            })?;
            if !meta.is_file() {
                return Err(TextureError::File {
                    path: name.clone(),
                    reason: "it is not a regular file".into(),
                });
            }
            if meta.len() > MAX_TEXTURE_FILE_BYTES {
                return Err(TextureError::File {
                    path: name.clone(),
                    reason: format!(
                        "the file is {} bytes, more than the limit of {MAX_TEXTURE_FILE_BYTES} bytes (see docs/limits.md)",
                        meta.len()
                    ),
                });
            }
            let (width, height, texels) =
                crate::exr_file::read_rgb(path, |w, h| check_size(&name, w, h), unreadable)?;
            let mut cleaned_texels = 0;
            let texels = texels
                .into_iter()
                .map(|t| {
                    if t.iter().all(|v| v.is_finite()) {
                        t
                    } else {
                        cleaned_texels += 1;
                        t.map(|v| if v.is_finite() { v } else { 0.0 })
                    }
                })
                .collect();
            Ok(LoadedImage {
                width: width as usize,
                height: height as usize,
                texels,
                cleaned_texels,
            })
        }
        _ => Err(TextureError::Format { path: name }),
    }
}

/// A PNG image's bytes, held in memory (an image embedded in a glTF file), decoded with
/// the same checks as a PNG file; `name` names it in messages.
pub fn decode_png(
    name: &str,
    bytes: &[u8],
    encoding: Encoding,
) -> Result<LoadedImage, TextureError> {
    let unreadable = |message: String| TextureError::Unreadable {
        path: name.to_string(),
        message,
    };
    let reader =
        || image::ImageReader::with_format(std::io::Cursor::new(bytes), image::ImageFormat::Png);
    let (w, h) = reader()
        .into_dimensions()
        .map_err(|e| unreadable(e.to_string()))?;
    check_size(name, w, h)?;
    let img = reader()
        .decode()
        .map_err(|e| unreadable(e.to_string()))?
        .into_rgb32f();
    let decode = |v: f32| match encoding {
        Encoding::Srgb => crate::film::srgb_decode(v),
        Encoding::Linear => v,
    };
    let texels = img.pixels().map(|p| p.0.map(decode)).collect();
    Ok(LoadedImage {
        width: img.width() as usize,
        height: img.height() as usize,
        texels,
        cleaned_texels: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("lustre-texfile-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn png_8_and_16_bit_read_with_the_chosen_encoding() {
        let d = dir();
        let p8 = d.join("a8.png");
        image::RgbImage::from_fn(3, 2, |x, _| image::Rgb([(x * 100) as u8, 255, 0]))
            .save(&p8)
            .unwrap();
        let lin = load(&p8, Encoding::Linear).unwrap();
        assert_eq!((lin.width, lin.height), (3, 2));
        assert_eq!(lin.texels[1], [100.0 / 255.0, 1.0, 0.0]);
        let srgb = load(&p8, Encoding::Srgb).unwrap();
        assert_eq!(srgb.texels[1][0], crate::film::srgb_decode(100.0 / 255.0));
        assert_eq!(srgb.texels[1][1], 1.0);
        let p16 = d.join("a16.png");
        image::ImageBuffer::<image::Luma<u16>, _>::from_fn(5, 3, |x, _| {
            image::Luma([x as u16 * 1000])
        })
        .save(&p16)
        .unwrap();
        let g = load(&p16, Encoding::Linear).unwrap();
        assert_eq!((g.width, g.height), (5, 3));
        let want = 3000.0 / 65535.0;
        assert!(
            g.texels[3].iter().all(|v| (v - want).abs() < 1e-6),
            "{:?}",
            g.texels[3]
        );
    }

    #[test]
    fn exr_reads_linear_and_cleans_non_finite_texels() {
        let p = dir().join("t.exr");
        let mut film = crate::film::Film::new(3, 5, [0.25, 2.0, 0.5]);
        film.set(1, 1, [f32::NAN, 1.0, 1.0]);
        film.write_exr(&p).unwrap();
        let m = load(&p, Encoding::Linear).unwrap();
        assert_eq!((m.width, m.height, m.cleaned_texels), (3, 5, 1));
        assert_eq!(m.texels[0], [0.25, 2.0, 0.5]);
        assert_eq!(m.texels[3 + 1], [0.0, 1.0, 1.0]);
    }

    #[test]
    fn bad_images_are_refused_naming_the_file() {
        let d = dir();
        let missing = d.join("missing.png");
        let e = load(&missing, Encoding::Srgb).unwrap_err().to_string();
        assert!(e.starts_with(&missing.display().to_string()), "{e}");
        let jpg = d.join("photo.jpg");
        std::fs::write(&jpg, b"\xff\xd8\xff").unwrap();
        let e = load(&jpg, Encoding::Srgb).unwrap_err();
        assert!(matches!(e, TextureError::Format { .. }), "{e}");
        assert!(e.to_string().contains("photo.jpg"));
        let garbage = d.join("garbage.png");
        std::fs::write(&garbage, b"not a png").unwrap();
        let e = load(&garbage, Encoding::Srgb).unwrap_err();
        assert!(matches!(e, TextureError::Unreadable { .. }), "{e}");
        assert!(e.to_string().contains("garbage.png"));
        let folder = d.join("folder.png");
        std::fs::create_dir_all(&folder).unwrap();
        assert!(load(&folder, Encoding::Srgb)
            .unwrap_err()
            .to_string()
            .contains("folder.png"));
        // A PNG whose header claims 0 x 0 (the decoder or the size check refuses it).
        let zero = d.join("zero.png");
        std::fs::write(&zero, png_header(0, 0)).unwrap();
        let e = load(&zero, Encoding::Srgb).unwrap_err().to_string();
        assert!(e.contains("zero.png"), "{e}");
        // A header claiming 100000 x 100000: refused from the header, nothing allocated.
        let huge = d.join("huge.png");
        std::fs::write(&huge, png_header(100_000, 100_000)).unwrap();
        let e = load(&huge, Encoding::Srgb).unwrap_err();
        assert!(matches!(e, TextureError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("huge.png"));
    }

    #[test]
    fn the_size_caps() {
        assert!(check_size("x", 4096, 4096).is_ok());
        assert!(check_size("x", 16_384, 1024).is_ok());
        assert!(matches!(
            check_size("x", 4097, 4096),
            Err(TextureError::TooLarge { .. })
        ));
        assert!(matches!(
            check_size("x", 16_385, 1),
            Err(TextureError::TooLarge { .. })
        ));
        assert!(matches!(
            check_size("x", 0, 4),
            Err(TextureError::Empty { .. })
        ));
    }

    /// The signature, an IHDR chunk (8-bit RGB) claiming `w` x `h`, an empty IDAT and IEND,
    /// all with correct CRCs.
    fn png_header(w: u32, h: u32) -> Vec<u8> {
        let mut v = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&w.to_be_bytes());
        ihdr.extend_from_slice(&h.to_be_bytes());
        ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
        for (kind, data) in [
            (b"IHDR", ihdr),
            (b"IDAT", Vec::new()),
            (b"IEND", Vec::new()),
        ] {
            let mut chunk = kind.to_vec();
            chunk.extend_from_slice(&data);
            v.extend_from_slice(&(data.len() as u32).to_be_bytes());
            v.extend_from_slice(&chunk);
            v.extend_from_slice(&crc32(&chunk).to_be_bytes());
        }
        v
    }

    fn crc32(data: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in data {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
}
