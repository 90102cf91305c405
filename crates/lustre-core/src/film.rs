//! The film: a linear RGB image, and its encodings.
//!
//! Renderers write linear values. PNG output applies exposure, the tone map and the sRGB
//! transfer function and quantises to 8 bits (the transfer function read from
//! [`Srgb8Table`], with the bytes of [`encode_srgb8`]); OpenEXR output keeps the linear
//! floats untouched (exposure and tone mapping are display choices, not data).

use crate::io;
use crate::scene::ToneMap;
use std::path::Path;

mod srgb8_table;
pub use srgb8_table::Srgb8Table;

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Row-major linear RGB, top row first.
    pub pixels: Vec<[f32; 3]>,
}

#[derive(Debug, thiserror::Error)]
pub enum FilmError {
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("unsupported image extension for {path} (use .png or .exr)")]
    Extension { path: String },
}

impl Film {
    pub fn new(width: u32, height: u32, fill: [f32; 3]) -> Film {
        Film {
            width,
            height,
            pixels: vec![fill; width as usize * height as usize],
        }
    }

    #[inline]
    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y * self.width + x) as usize]
    }

    #[inline]
    pub fn set(&mut self, x: u32, y: u32, v: [f32; 3]) {
        let i = (y * self.width + x) as usize;
        self.pixels[i] = v;
    }

    /// 8-bit sRGB bytes (RGB, row-major) after exposure (stops) and tone mapping.
    pub fn to_srgb8(&self, exposure: f32, tonemap: ToneMap) -> Vec<u8> {
        let gain = 2f32.powf(exposure);
        let mut out = Vec::with_capacity(self.pixels.len() * 3);
        let table = Srgb8Table::get();
        for p in &self.pixels {
            for &c in p {
                out.push(table.encode(display_value(c, gain, tonemap)));
            }
        }
        out
    }

    pub fn write_png(&self, path: &Path, exposure: f32, tonemap: ToneMap) -> Result<(), FilmError> {
        // Encoded in memory and written in one checked call: the image crate's file writer
        // drops its buffer unflushed, which loses the error of a small file on a full disk.
        let bytes = self
            .encode_png(exposure, tonemap)
            .map_err(|e| write_error(path, e))?;
        io::write_file(path, &bytes).map_err(|e| write_error(path, e.reason))
    }

    /// The bytes of the PNG file [`Film::write_png`] writes.
    pub fn encode_png(&self, exposure: f32, tonemap: ToneMap) -> Result<Vec<u8>, String> {
        use image::ImageEncoder;
        let pixels = self.to_srgb8(exposure, tonemap);
        let mut bytes = Vec::new();
        image::codecs::png::PngEncoder::new(&mut bytes)
            .write_image(
                &pixels,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(|e| e.to_string())?;
        Ok(bytes)
    }

    /// Write linear floats. The blocks are compressed and written in order on this thread:
    /// the exr crate's parallel writer stores them in the order its threads finish, so the
    /// same film would give different file bytes from run to run.
    pub fn write_exr(&self, path: &Path) -> Result<(), FilmError> {
        self.write_exr_placed(path, self.width, self.height, 0, 0)
    }

    /// Write this film as the window of a larger image: the EXR data window starts at
    /// (`x0`, `y0`) inside a display window of `full_width` x `full_height`, which is how
    /// OpenEXR records a crop and how `lustre merge` finds where each crop belongs.
    pub fn write_exr_placed(
        &self,
        path: &Path,
        full_width: u32,
        full_height: u32,
        x0: u32,
        y0: u32,
    ) -> Result<(), FilmError> {
        use exr::prelude::*;
        let w = self.width as usize;
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = self.pixels[y * w + x];
            (p[0], p[1], p[2])
        });
        let attributes = LayerAttributes {
            layer_position: Vec2(x0 as i32, y0 as i32),
            ..Default::default()
        };
        let layer = Layer::new(
            (w, self.height as usize),
            attributes,
            Encoding::default(),
            channels,
        );
        let display =
            IntegerBounds::new(Vec2(0, 0), Vec2(full_width as usize, full_height as usize));
        let image = Image::new(ImageAttributes::new(display), layer);
        let mut bytes = std::io::Cursor::new(Vec::new());
        image
            .write()
            .non_parallel()
            .to_buffered(&mut bytes)
            .map_err(|e| write_error(path, e))?;
        io::write_file(path, bytes.get_ref()).map_err(|e| write_error(path, e.reason))
    }

    /// Write by extension: `.png` (display-referred) or `.exr` (linear floats).
    pub fn write(&self, path: &Path, exposure: f32, tonemap: ToneMap) -> Result<(), FilmError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("png") => self.write_png(path, exposure, tonemap),
            Some("exr") => self.write_exr(path),
            _ => Err(FilmError::Extension {
                path: path.display().to_string(),
            }),
        }
    }

    /// Read a linear RGB OpenEXR file (for merging crops and comparing references).
    pub fn read_exr(path: &Path) -> Result<Film, FilmError> {
        Ok(Film::read_exr_placed(path)?.0)
    }

    /// Read a linear RGB OpenEXR file with where it sits: its data window inside its
    /// display window (a crop written by [`Film::write_exr_placed`]).
    pub fn read_exr_placed(path: &Path) -> Result<(Film, ExrPlacement), FilmError> {
        use exr::prelude::*;
        let read_error = |message: String| FilmError::Read {
            path: path.display().to_string(),
            message,
        };
        let bytes =
            io::read_bounded(path, io::MAX_IMAGE_FILE_BYTES).map_err(|e| read_error(e.reason))?;
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .rgba_channels(
                |resolution, _| {
                    let (w, h) = (resolution.width(), resolution.height());
                    (w, h, vec![[0f32; 3]; w * h])
                },
                |(w, _h, px): &mut (usize, usize, Vec<[f32; 3]>),
                 pos,
                 (r, g, b, _a): (f32, f32, f32, f32)| {
                    px[pos.y() * *w + pos.x()] = [r, g, b];
                },
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .map_err(|e| read_error(e.to_string()))?;
        let display = image.attributes.display_window;
        let origin = image.layer_data.attributes.layer_position;
        let (w, h, pixels) = image.layer_data.channel_data.pixels;
        let placement = ExrPlacement {
            x0: i64::from(origin.x()) - i64::from(display.position.x()),
            y0: i64::from(origin.y()) - i64::from(display.position.y()),
            full_width: display.size.width() as u64,
            full_height: display.size.height() as u64,
        };
        let film = Film {
            width: w as u32,
            height: h as u32,
            pixels,
        };
        Ok((film, placement))
    }
}

/// Where an EXR's pixels sit in the whole image: the data window's corner relative to the
/// display window's, and the display window's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExrPlacement {
    pub x0: i64,
    pub y0: i64,
    pub full_width: u64,
    pub full_height: u64,
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> FilmError {
    FilmError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in [0, 1].
#[inline]
pub fn srgb_encode(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[inline]
pub fn srgb_decode(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// One channel of a linear value ready for display, in [0, 1], as [`Film::to_srgb8`] makes
/// it before the sRGB encoding: scaled by `gain`
/// (2^exposure), non-finite and negative values taken as 0, tone mapped.
#[inline]
pub fn display_value(c: f32, gain: f32, tonemap: ToneMap) -> f32 {
    let v = c * gain;
    let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
    match tonemap {
        ToneMap::Clamp => v.min(1.0),
        ToneMap::Reinhard => v / (1.0 + v),
    }
}

#[inline]
pub fn encode_srgb8(linear: f32) -> u8 {
    (srgb_encode(linear.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip_and_known_values() {
        assert_eq!(encode_srgb8(0.0), 0);
        assert_eq!(encode_srgb8(1.0), 255);
        // 18% grey encodes to about 118.
        assert_eq!(encode_srgb8(0.18), 118);
        for i in 0..=100 {
            let v = i as f32 / 100.0;
            assert!((srgb_decode(srgb_encode(v)) - v).abs() < 1e-5);
        }
    }

    #[test]
    fn nan_and_negative_become_black() {
        let mut f = Film::new(2, 1, [0.0; 3]);
        f.set(0, 0, [f32::NAN, -1.0, f32::INFINITY]);
        let b = f.to_srgb8(0.0, ToneMap::Clamp);
        assert_eq!(&b[..3], &[0, 0, 0]);
    }

    #[test]
    fn exr_round_trip_is_exact() {
        let mut f = Film::new(3, 2, [0.0; 3]);
        f.set(2, 1, [1.5, 0.25, 1e-3]);
        f.set(0, 1, [7.0, 0.0, 0.5]);
        let dir = std::env::temp_dir().join(format!("lustre-film-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.exr");
        f.write_exr(&p).unwrap();
        let g = Film::read_exr(&p).unwrap();
        assert_eq!(f, g);
    }

    #[test]
    fn the_same_film_writes_the_same_exr_bytes() {
        // Many compressed blocks of varied content, so a writer that stored them in the
        // order parallel threads finish would (almost always) order them differently.
        let (w, h) = (64, 512);
        let mut f = Film::new(w, h, [0.0; 3]);
        for y in 0..h {
            for x in 0..w {
                let v = ((x * 7919 + y * 104729) % 1000) as f32 / 97.0;
                f.set(x, y, [v, v * 0.5, (y % 13) as f32]);
            }
        }
        let dir = std::env::temp_dir().join(format!("lustre-film-bytes-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = dir.join("a.exr");
        f.write_exr(&first).unwrap();
        let want = std::fs::read(&first).unwrap();
        for k in 0..4 {
            let p = dir.join(format!("b{k}.exr"));
            f.write_exr(&p).unwrap();
            assert!(std::fs::read(&p).unwrap() == want, "write {k} differs");
        }
        assert_eq!(Film::read_exr(&first).unwrap(), f);
    }

    #[test]
    fn a_placed_exr_records_its_window_and_full_size() {
        let mut f = Film::new(3, 2, [0.25; 3]);
        f.set(1, 1, [2.0, 3.0, 4.0]);
        let dir = std::env::temp_dir().join(format!("lustre-film-placed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.exr");
        f.write_exr_placed(&p, 10, 7, 5, 4).unwrap();
        let (g, at) = Film::read_exr_placed(&p).unwrap();
        assert_eq!(g, f);
        let want = ExrPlacement {
            x0: 5,
            y0: 4,
            full_width: 10,
            full_height: 7,
        };
        assert_eq!(at, want);
    }

    #[test]
    fn a_png_on_a_full_device_is_an_error() {
        let f = Film::new(64, 48, [0.5; 3]);
        let e = f
            .write_png(Path::new("/dev/full"), 0.0, ToneMap::Clamp)
            .unwrap_err();
        assert!(e.to_string().contains("No space"), "{e}");
        let e = f.write_exr(Path::new("/dev/full")).unwrap_err();
        assert!(e.to_string().contains("No space"), "{e}");
    }
}
