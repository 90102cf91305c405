//! Render targets: the image a render writes, which the caller may keep from frame to frame
//! as an OpenGL program keeps its framebuffer.
//!
//! Every render writes each pixel of its target exactly once, band of tiles by band (the
//! bands and each band's tiles in parallel): a tile that holds triangles gets its shaded
//! pixels, a tile that holds none its background (the background colour, or the
//! environment in view). No pass clears the image first, and nothing of what the target
//! held before the render is read or kept, so a kept target gives the same bytes as a fresh
//! one. Keeping a target keeps its allocation: its pixels are not allocated again each frame,
//! nor, where the allocator would hand a fresh image's memory back to the kernel (glibc does
//! above 32 MB), zeroed and page-faulted in again by the kernel.
//! The target keeps the frame's working arrays too (the vertex stage's and the setup's: see
//! `crate::FrameBuffers`), which every frame clears and rewrites in place, so that a kept
//! target's frames make no large allocations; it holds the largest of them any of its frames
//! needed until it is dropped.
//!
//! Two formats:
//!
//! - [`TargetFormat::Linear`]: linear RGB floats, a [`Film`] (12 bytes per pixel), what
//!   [`crate::render`] returns;
//! - [`TargetFormat::Srgb8`]: 8-bit sRGB RGBA (4 bytes per pixel, alpha 255), each channel
//!   the byte [`Film::to_srgb8`] gives the linear value with the same exposure and tone map
//!   (the bytes a PNG of the linear image holds), encoded as each tile is finished: the
//!   format of a GPU's usual framebuffer (RGBA8), a third of the linear image's bytes.

use crate::tile::{TileGrid, TILE};
use lustre_core::film::{display_value, Film, Srgb8Table};
use lustre_core::scene::ToneMap;
use rayon::prelude::*;
use std::mem::MaybeUninit;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What a [`RenderTarget`] stores per pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetFormat {
    /// Linear RGB floats (a [`Film`]).
    Linear,
    /// 8-bit sRGB RGBA, alpha 255: the bytes of [`Film::to_srgb8`] with this exposure (in
    /// stops) and tone map.
    Srgb8 { exposure: f32, tonemap: ToneMap },
}

/// The image a render writes into, kept across frames by the caller (see the module page).
/// A render resizes it to the scene's camera and writes every pixel; a cancelled render
/// leaves it holding no image (0 x 0).
pub struct RenderTarget {
    format: TargetFormat,
    /// The linear image (`Linear`); its pixels are empty for the other format.
    film: Film,
    /// The display image (`Srgb8`), row-major; empty for the other format.
    rgba: Vec<[u8; 4]>,
    /// The working arrays of the vertex stage and setup, kept for the next frame.
    pub(crate) buffers: crate::FrameBuffers,
}

impl RenderTarget {
    /// An empty target (0 x 0) of the given format; the first render sizes it.
    pub fn new(format: TargetFormat) -> RenderTarget {
        RenderTarget {
            format,
            film: Film {
                width: 0,
                height: 0,
                pixels: Vec::new(),
            },
            rgba: Vec::new(),
            buffers: crate::FrameBuffers::default(),
        }
    }

    pub fn format(&self) -> TargetFormat {
        self.format
    }

    /// The image's width in pixels (0 before the first render and after a cancelled one).
    pub fn width(&self) -> u32 {
        self.film.width
    }

    /// The image's height in pixels (0 before the first render and after a cancelled one).
    pub fn height(&self) -> u32 {
        self.film.height
    }

    /// The linear image of a `Linear` target; None for an `Srgb8` target.
    pub fn film(&self) -> Option<&Film> {
        (self.format == TargetFormat::Linear).then_some(&self.film)
    }

    /// The linear image of a `Linear` target, taking the target's memory with it.
    pub fn into_film(self) -> Option<Film> {
        (self.format == TargetFormat::Linear).then_some(self.film)
    }

    /// The pixels of an `Srgb8` target, RGBA row-major, top row first; None for a `Linear`
    /// target.
    pub fn rgba8(&self) -> Option<&[[u8; 4]]> {
        matches!(self.format, TargetFormat::Srgb8 { .. }).then_some(&self.rgba[..])
    }

    /// Forget the image (0 x 0), keeping the memory for the next render.
    pub(crate) fn forget(&mut self) {
        self.film.width = 0;
        self.film.height = 0;
        self.film.pixels.clear();
        self.rgba.clear();
    }

    /// Size the target for `width` x `height` and have `frame` write every pixel; when it
    /// stops early (returns false) the target holds no image.
    pub(crate) fn write(&mut self, width: u32, height: u32, frame: &impl WriteFrame) -> bool {
        self.forget();
        let n = width as usize * height as usize;
        let written = match self.format {
            TargetFormat::Linear => write_all(&mut self.film.pixels, n, |image| {
                frame.write(TargetImage {
                    slots: image.0,
                    written: image.1,
                    encoder: LinearEncoder,
                })
            }),
            TargetFormat::Srgb8 { exposure, tonemap } => {
                let encoder = Srgb8Encoder {
                    gain: 2f32.powf(exposure),
                    tonemap,
                    table: Srgb8Table::get(),
                };
                write_all(&mut self.rgba, n, |image| {
                    frame.write(TargetImage {
                        slots: image.0,
                        written: image.1,
                        encoder,
                    })
                })
            }
        };
        if written {
            self.film.width = width;
            self.film.height = height;
        }
        written
    }
}

/// The work that fills a target's image, in whichever format the target has.
pub(crate) trait WriteFrame {
    /// Write every pixel of `image`, or return false having stopped early.
    fn write<E: Encoder>(&self, image: TargetImage<'_, E>) -> bool;
}

/// How a target stores a linear colour.
pub(crate) trait Encoder: Copy + Send + Sync {
    type Pixel: Copy + Send + Sync;
    fn encode(&self, linear: [f32; 3]) -> Self::Pixel;

    /// Write `value` to every element of `dst`.
    fn fill(dst: &mut [MaybeUninit<Self::Pixel>], value: Self::Pixel);

    /// Encode a tile's pixels. Pixels equal to `common` (bit for bit: the background, most
    /// of a tile's pixels) take its encoding, made once.
    fn encode_tile(&self, linear: Vec<[f32; 3]>, common: [f32; 3]) -> Vec<Self::Pixel> {
        let common_bits = common.map(f32::to_bits);
        let common_value = self.encode(common);
        linear
            .iter()
            .map(|&c| {
                if c.map(f32::to_bits) == common_bits {
                    common_value
                } else {
                    self.encode(c)
                }
            })
            .collect()
    }
}

/// Linear floats, stored as they are.
#[derive(Clone, Copy)]
pub(crate) struct LinearEncoder;

impl Encoder for LinearEncoder {
    type Pixel = [f32; 3];
    #[inline]
    fn encode(&self, linear: [f32; 3]) -> [f32; 3] {
        linear
    }

    /// By `memset` when the value's bytes are all one (black: all zero), else by copies of
    /// a short run of it: both several times faster than storing 12-byte pixels one by one.
    fn fill(dst: &mut [MaybeUninit<[f32; 3]>], value: [f32; 3]) {
        let mut bytes = [0u8; 12];
        for (b, c) in bytes.chunks_exact_mut(4).zip(value) {
            b.copy_from_slice(&c.to_ne_bytes());
        }
        if bytes.iter().all(|&b| b == bytes[0]) {
            // SAFETY: `dst` is `dst.len()` writable elements of three f32, for which any
            // bytes are a valid value, and every byte of `value` is this one.
            unsafe { std::ptr::write_bytes(dst.as_mut_ptr(), bytes[0], dst.len()) };
            return;
        }
        const PATTERN: usize = 1024;
        let pattern = [MaybeUninit::new(value); PATTERN];
        for piece in dst.chunks_mut(PATTERN) {
            piece.copy_from_slice(&pattern[..piece.len()]);
        }
    }

    fn encode_tile(&self, linear: Vec<[f32; 3]>, _: [f32; 3]) -> Vec<[f32; 3]> {
        linear
    }
}

/// 8-bit sRGB, as [`Film::to_srgb8`] encodes each channel (its sRGB curve by table, with
/// the same bytes: see `lustre_core::film::Srgb8Table`).
#[derive(Clone, Copy)]
pub(crate) struct Srgb8Encoder {
    /// 2^exposure, computed as `to_srgb8` computes it.
    gain: f32,
    tonemap: ToneMap,
    table: &'static Srgb8Table,
}

impl Encoder for Srgb8Encoder {
    type Pixel = [u8; 4];
    #[inline]
    fn encode(&self, linear: [f32; 3]) -> [u8; 4] {
        let channel = |c: f32| self.table.encode(display_value(c, self.gain, self.tonemap));
        [
            channel(linear[0]),
            channel(linear[1]),
            channel(linear[2]),
            255,
        ]
    }

    /// A loop of 4-byte stores, which the compiler vectorises.
    fn fill(dst: &mut [MaybeUninit<[u8; 4]>], value: [u8; 4]) {
        for p in dst {
            p.write(value);
        }
    }
}

/// Make `v` hold `n` elements, all written by `write`, which receives the n uninitialised
/// elements and a count of the elements it has written, and returns whether it wrote them
/// all; on false `v` stays empty.
fn write_all<T>(
    v: &mut Vec<T>,
    n: usize,
    write: impl FnOnce((&mut [MaybeUninit<T>], &AtomicUsize)) -> bool,
) -> bool {
    v.clear();
    v.reserve(n);
    let written = AtomicUsize::new(0);
    if !write((&mut v.spare_capacity_mut()[..n], &written)) {
        return false;
    }
    assert_eq!(
        written.into_inner(),
        n,
        "a render left pixels of its target unwritten"
    );
    // SAFETY: the capacity is at least n and every element 0..n was written: the elements
    // are written only by `TargetImage::write_tiles`, which cuts them into disjoint bands
    // and adds a band's length to `written` after writing the whole band, so a count of n
    // means every band was written.
    unsafe { v.set_len(n) };
    true
}

/// A target's image while a render writes it: uninitialised pixels and how to encode them.
pub(crate) struct TargetImage<'a, E: Encoder> {
    slots: &'a mut [MaybeUninit<E::Pixel>],
    written: &'a AtomicUsize,
    encoder: E,
}

/// What `per_tile` gives [`TargetImage::write_tiles`] for a tile.
pub(crate) enum TileContent {
    /// Every pixel shows the background colour.
    Background,
    /// The tile's linear pixels, row-major.
    Pixels(Vec<[f32; 3]>),
}

/// A tile's pixels in the target's format.
enum Encoded<P> {
    Background,
    Pixels(Vec<P>),
}

impl<E: Encoder> TargetImage<'_, E> {
    /// Write every tile of the grid: `per_tile(tile)` says what the tile shows (None stops
    /// the render: the tiles not yet written are then skipped), called in parallel; the
    /// background colour is `background`. `done(n)` is told after each band of `n` tiles.
    /// Returns whether every tile was written.
    ///
    /// The image is written band by band (a row of tiles): each band's tiles are made in
    /// parallel, then its rows are written with each run of background tiles filled in one
    /// piece (the whole band at once where it is all background), since long fills run at
    /// several times the speed of a tile's short rows.
    pub(crate) fn write_tiles(
        self,
        grid: &TileGrid,
        background: [f32; 3],
        per_tile: impl Fn(usize) -> Option<TileContent> + Sync,
        done: impl Fn(usize) + Sync,
    ) -> bool {
        let width = grid.width as usize;
        // The bands and tiles cut from the grid cover the image exactly (the count of
        // written pixels that `write_all` checks rests on it).
        assert_eq!(self.slots.len(), width * grid.height as usize);
        if width == 0 || grid.height == 0 {
            return true;
        }
        let tiles_x = grid.tiles_x as usize;
        let band_len = width * TILE as usize;
        let (encoder, written) = (self.encoder, self.written);
        let background_pixel = encoder.encode(background);
        self.slots
            .par_chunks_mut(band_len)
            .enumerate()
            .map(|(ty, band)| {
                let tiles: Option<Vec<Encoded<E::Pixel>>> = (0..tiles_x)
                    .into_par_iter()
                    .map(|tx| {
                        let tile = ty * tiles_x + tx;
                        Some(match per_tile(tile)? {
                            TileContent::Background => Encoded::Background,
                            TileContent::Pixels(linear) => {
                                Encoded::Pixels(encoder.encode_tile(linear, background))
                            }
                        })
                    })
                    .collect();
                let Some(tiles) = tiles else {
                    return false;
                };
                if tiles.iter().all(|t| matches!(t, Encoded::Background)) {
                    E::fill(band, background_pixel);
                } else {
                    for (y, row) in band.chunks_mut(width).enumerate() {
                        write_row::<E>(row, y, &tiles, background_pixel);
                    }
                }
                written.fetch_add(band.len(), Ordering::Relaxed);
                done(tiles_x);
                true
            })
            .reduce(|| true, |a, b| a && b)
    }
}

/// Row `y` (within its band) of a band of tiles: each run of background tiles in one fill.
fn write_row<E: Encoder>(
    row: &mut [MaybeUninit<E::Pixel>],
    y: usize,
    tiles: &[Encoded<E::Pixel>],
    background: E::Pixel,
) {
    let tile = TILE as usize;
    let mut run_start = None;
    for (tx, t) in tiles.iter().enumerate() {
        let x0 = tx * tile;
        let x1 = (x0 + tile).min(row.len());
        match t {
            Encoded::Background => {
                run_start.get_or_insert(x0);
            }
            Encoded::Pixels(pixels) => {
                if let Some(start) = run_start.take() {
                    E::fill(&mut row[start..x0], background);
                }
                let w = x1 - x0;
                row[x0..x1].write_copy_of_slice(&pixels[y * w..(y + 1) * w]);
            }
        }
    }
    if let Some(start) = run_start {
        E::fill(&mut row[start..], background);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes nothing and claims to have written everything.
    struct Lazy;

    impl WriteFrame for Lazy {
        fn write<E: Encoder>(&self, _: TargetImage<'_, E>) -> bool {
            true
        }
    }

    #[test]
    #[should_panic(expected = "left pixels of its target unwritten")]
    fn a_writer_that_skips_pixels_is_caught_before_they_are_read() {
        RenderTarget::new(TargetFormat::Linear).write(4, 3, &Lazy);
    }

    #[test]
    fn a_writer_that_stops_leaves_no_image() {
        struct Stops;
        impl WriteFrame for Stops {
            fn write<E: Encoder>(&self, image: TargetImage<'_, E>) -> bool {
                image.write_tiles(
                    &TileGrid::new(130, 70),
                    [0.5; 3],
                    |t| (t < 2).then_some(TileContent::Background),
                    |_| {},
                )
            }
        }
        let mut target = RenderTarget::new(TargetFormat::Srgb8 {
            exposure: 0.0,
            tonemap: ToneMap::Clamp,
        });
        assert!(!target.write(130, 70, &Stops));
        assert_eq!((target.width(), target.height()), (0, 0));
        assert!(target.rgba8().is_some_and(|p| p.is_empty()));
    }
}
