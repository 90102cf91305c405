//! Render targets: the image a render writes, which the caller may keep from frame to frame
//! as an OpenGL program keeps its framebuffer.
//!
//! Every render leaves each pixel of its target holding the frame's value, band of tiles by
//! band (the bands and each band's tiles in parallel): a tile that holds triangles gets its
//! shaded pixels, a tile that holds none its background (the background colour, or the
//! environment in view). No pass clears the image first. A kept target skips writing what it
//! already holds: it records which of its tiles hold nothing but the background colour's
//! encoded value, written by a frame (`HeldTiles`), and a frame of the same size that leaves
//! such a tile empty with the same encoded background bits leaves the tile as it is (as a
//! GPU's fast clear or ARM Mali's transaction elimination skips unchanged tiles). Every other
//! pixel is written each frame, and nothing else of what the target held is read, so a kept
//! target gives the same bytes as a fresh one. Whatever may change the pixels otherwise
//! drops the record: a resize, a cancelled frame, and the mutable views
//! ([`RenderTarget::film_pixels_mut`], [`RenderTarget::rgba8_mut`]); a target's format
//! never changes, and another background colour fails the comparison of bits (unless it
//! encodes to the same bytes, which the frame would write).
//! Keeping a target keeps its allocation: its pixels are not allocated again each frame,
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
    /// Which tiles hold only the background, for the next frame to skip.
    held: HeldTiles,
    /// The working arrays of the vertex stage and setup, kept for the next frame.
    pub(crate) buffers: crate::FrameBuffers,
}

/// The record of which tiles of a target's image hold nothing but one background value, as
/// a frame wrote them: a later frame that leaves such a tile empty, with the same encoded
/// background bit for bit, would write the bytes the tile already holds, and skips it.
/// Empty whenever the image is not the last frame's as written (see the module page).
#[derive(Default)]
struct HeldTiles {
    /// The encoded background of the marked tiles, as bits ([`Encoder::bits`]).
    value: Option<[u32; 3]>,
    /// Per tile of the image's grid: every pixel holds `value`.
    tiles: Vec<bool>,
}

impl HeldTiles {
    fn clear(&mut self) {
        self.value = None;
        self.tiles.clear();
    }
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
            held: HeldTiles::default(),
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

    /// The pixels of a `Linear` target, to change in place (e.g. to draw over the frame);
    /// None for an `Srgb8` target. The next render writes every pixel again.
    pub fn film_pixels_mut(&mut self) -> Option<&mut [[f32; 3]]> {
        self.held.clear();
        (self.format == TargetFormat::Linear).then_some(&mut self.film.pixels[..])
    }

    /// The pixels of an `Srgb8` target, to change in place; None for a `Linear` target. The
    /// next render writes every pixel again.
    pub fn rgba8_mut(&mut self) -> Option<&mut [[u8; 4]]> {
        self.held.clear();
        matches!(self.format, TargetFormat::Srgb8 { .. }).then_some(&mut self.rgba[..])
    }

    /// Forget the image (0 x 0), keeping the memory for the next render.
    pub(crate) fn forget(&mut self) {
        self.film.width = 0;
        self.film.height = 0;
        self.film.pixels.clear();
        self.rgba.clear();
        self.held.clear();
    }

    /// Size the target for `width` x `height` and have `frame` write every pixel that does
    /// not already hold its value (the image kept at the same size: see `HeldTiles`); when
    /// it stops early (returns false) the target holds no image.
    pub(crate) fn write(&mut self, width: u32, height: u32, frame: &impl WriteFrame) -> bool {
        let n = width as usize * height as usize;
        let image_len = match self.format {
            TargetFormat::Linear => self.film.pixels.len(),
            TargetFormat::Srgb8 { .. } => self.rgba.len(),
        };
        // The pixels are the last frame's only at the same size (the same tiles); otherwise
        // the image and its record go, so that `write_all` gets an empty image to write
        // whole.
        if (self.film.width, self.film.height) != (width, height) || image_len != n {
            self.forget();
        }
        let held = &mut self.held;
        let written = match self.format {
            TargetFormat::Linear => write_all(&mut self.film.pixels, n, |image| {
                frame.write(TargetImage {
                    slots: image.0,
                    written: image.1,
                    encoder: LinearEncoder,
                    held,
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
                        held,
                    })
                })
            }
        };
        if written {
            self.film.width = width;
            self.film.height = height;
        } else {
            self.forget();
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

    /// The pixel's bits: equal exactly when the stored bytes are.
    fn bits(pixel: Self::Pixel) -> [u32; 3];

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

    fn bits(pixel: [f32; 3]) -> [u32; 3] {
        pixel.map(f32::to_bits)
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
    // Inlined into each tile's loop: a call a pixel costs about a third of the encoding.
    #[inline(always)]
    fn encode(&self, linear: [f32; 3]) -> [u8; 4] {
        let channel = |c: f32| match self.tonemap {
            // `display_value`'s clamp to [0, 1] left to the table, which gives 0 at or below
            // 0 and for NaN, and 255 at or above 1, itself: the same code for every value.
            ToneMap::Clamp => {
                let v = c * self.gain;
                // On the bits: +infinity is not finite (0), the rest of [1, inf) is 255.
                if v.to_bits() == f32::INFINITY.to_bits() {
                    0
                } else {
                    self.table.encode(v)
                }
            }
            ToneMap::Reinhard => self.table.encode(display_value(c, self.gain, self.tonemap)),
        };
        [
            channel(linear[0]),
            channel(linear[1]),
            channel(linear[2]),
            255,
        ]
    }

    fn bits(pixel: [u8; 4]) -> [u32; 3] {
        [u32::from_ne_bytes(pixel), 0, 0]
    }

    /// A loop of 4-byte stores, which the compiler vectorises.
    fn fill(dst: &mut [MaybeUninit<[u8; 4]>], value: [u8; 4]) {
        for p in dst {
            p.write(value);
        }
    }
}

/// Make `v` hold `n` elements, all written by `write` except those it finds already
/// holding their value. `write` receives the n elements and a count of the elements it has
/// written or found holding their value, and returns whether it reached them all; on false
/// `v` is left empty. `v` holds either n elements (the image kept from the last frame, each
/// element as that frame wrote it) or none (every element to be written).
fn write_all<T>(
    v: &mut Vec<T>,
    n: usize,
    write: impl FnOnce((&mut [MaybeUninit<T>], &AtomicUsize)) -> bool,
) -> bool {
    let kept = v.len() == n;
    if !kept {
        v.clear();
        v.reserve(n);
    }
    let slots: &mut [MaybeUninit<T>] = if kept {
        // SAFETY: `MaybeUninit<T>` has the layout of `T`, and the writers store only
        // initialised values (`MaybeUninit::write`, copies of encoded pixels), so every
        // element stays initialised, whether it is written or skipped.
        unsafe { &mut *(v.as_mut_slice() as *mut [T] as *mut [MaybeUninit<T>]) }
    } else {
        &mut v.spare_capacity_mut()[..n]
    };
    let written = AtomicUsize::new(0);
    if !write((slots, &written)) {
        v.clear();
        return false;
    }
    assert_eq!(
        written.into_inner(),
        n,
        "a render left pixels of its target unwritten"
    );
    if !kept {
        // SAFETY: the capacity is at least n and every element 0..n was written: the
        // elements are written only by `TargetImage::write_tiles`, which cuts them into
        // disjoint bands and adds a band's length to `written` after writing the whole band,
        // and skips no element of an image that is not kept (its `HeldTiles` are empty), so
        // a count of n means every band was written.
        unsafe { v.set_len(n) };
    }
    true
}

/// A target's image while a render writes it: its pixels (uninitialised, or the last
/// frame's where the image is kept), how to encode them, and which tiles already hold the
/// background.
pub(crate) struct TargetImage<'a, E: Encoder> {
    slots: &'a mut [MaybeUninit<E::Pixel>],
    written: &'a AtomicUsize,
    encoder: E,
    held: &'a mut HeldTiles,
}

/// A tile's pixels in the target's format.
enum Encoded<P> {
    /// To be filled with the background.
    Background,
    /// Holding the background already: left as it is.
    Held,
    Pixels(Vec<P>),
}

impl<E: Encoder> TargetImage<'_, E> {
    /// Write every tile of the grid: the tiles that `background_tiles` marks show the
    /// background colour `background` in every pixel; any other tile's linear pixels
    /// (row-major) are `per_tile(tile)`, called in parallel, whose None stops the render
    /// (the tiles not yet written are then skipped). `done(n, b)` is told after each band
    /// of `n` tiles, `b` of them background tiles. Returns whether every tile was written.
    ///
    /// The image is written band by band (a row of tiles): each band's tiles are made in
    /// parallel, then its rows are written with each run of background tiles filled in one
    /// piece (the whole band at once where it is all background), since long fills run at
    /// several times the speed of a tile's short rows. A background tile that the image
    /// holds already (its `HeldTiles`, with the same encoded background) is not written,
    /// and a band of such tiles alone costs no work.
    pub(crate) fn write_tiles(
        self,
        grid: &TileGrid,
        background: [f32; 3],
        background_tiles: &[bool],
        per_tile: impl Fn(usize) -> Option<Vec<[f32; 3]>> + Sync,
        done: impl Fn(usize, usize) + Sync,
    ) -> bool {
        let width = grid.width as usize;
        // The bands and tiles cut from the grid cover the image exactly (the count of
        // written pixels that `write_all` checks rests on it).
        assert_eq!(self.slots.len(), width * grid.height as usize);
        assert_eq!(background_tiles.len(), grid.count());
        let TargetImage {
            slots,
            written,
            encoder,
            held,
        } = self;
        if width == 0 || grid.height == 0 {
            held.clear();
            return true;
        }
        let tiles_x = grid.tiles_x as usize;
        let band_len = width * TILE as usize;
        let background_pixel = encoder.encode(background);
        let value = E::bits(background_pixel);
        // The tiles holding this frame's background already (none unless the record is
        // of this grid and this value).
        let holding: &[bool] = if held.value == Some(value) && held.tiles.len() == grid.count() {
            &held.tiles
        } else {
            &[]
        };
        let holds = |tile: usize| holding.get(tile).copied().unwrap_or(false);
        let complete = slots
            .par_chunks_mut(band_len)
            .enumerate()
            .map(|(ty, band)| {
                let first = ty * tiles_x;
                let band_tiles = first..first + tiles_x;
                let empty = background_tiles[band_tiles.clone()]
                    .iter()
                    .filter(|&&b| b)
                    .count();
                let all_held = empty == tiles_x && band_tiles.clone().all(holds);
                if !all_held {
                    let kind = |tile: usize| match (background_tiles[tile], holds(tile)) {
                        (true, true) => Some(Encoded::Held),
                        (true, false) => Some(Encoded::Background),
                        (false, _) => {
                            let linear = per_tile(tile)?;
                            Some(Encoded::Pixels(encoder.encode_tile(linear, background)))
                        }
                    };
                    let tiles: Option<Vec<Encoded<E::Pixel>>> = if empty == tiles_x {
                        band_tiles.map(kind).collect()
                    } else {
                        band_tiles.into_par_iter().map(kind).collect()
                    };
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
                }
                written.fetch_add(band.len(), Ordering::Relaxed);
                done(tiles_x, empty);
                true
            })
            .reduce(|| true, |a, b| a && b);
        // What the image holds now: the background in this frame's background tiles.
        held.clear();
        if complete {
            held.value = Some(value);
            held.tiles.extend_from_slice(background_tiles);
        }
        complete
    }
}

/// Row `y` (within its band) of a band of tiles: each run of background tiles to write in
/// one fill, the tiles that hold it already left as they are.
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
            Encoded::Held => {
                if let Some(start) = run_start.take() {
                    E::fill(&mut row[start..x0], background);
                }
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
                let grid = TileGrid::new(130, 70);
                image.write_tiles(
                    &grid,
                    [0.5; 3],
                    &vec![false; grid.count()],
                    |t| {
                        (t < 2)
                            .then(|| vec![[0.5; 3]; grid.rect(t).width() * grid.rect(t).height()])
                    },
                    |_, _| {},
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

    /// A frame of uniform background `background` whose tiles marked in `shaded` show
    /// `colour` instead.
    struct Tiles {
        width: u32,
        height: u32,
        shaded: Vec<bool>,
        colour: [f32; 3],
        background: [f32; 3],
    }

    impl WriteFrame for Tiles {
        fn write<E: Encoder>(&self, image: TargetImage<'_, E>) -> bool {
            let grid = TileGrid::new(self.width, self.height);
            let empty: Vec<bool> = self.shaded.iter().map(|s| !s).collect();
            image.write_tiles(
                &grid,
                self.background,
                &empty,
                |t| {
                    assert!(self.shaded[t], "asked for the pixels of an empty tile");
                    let r = grid.rect(t);
                    Some(vec![self.colour; r.width() * r.height()])
                },
                |_, _| {},
            )
        }
    }

    #[test]
    fn a_kept_target_leaves_the_background_tiles_it_holds_and_writes_the_rest() {
        // 130 x 70: tiles 0-2 in the first band, 3-5 in the second.
        let frame = |shaded: &[usize], background: f32, (width, height): (u32, u32)| {
            let grid = TileGrid::new(width, height);
            Tiles {
                width,
                height,
                shaded: (0..grid.count()).map(|t| shaded.contains(&t)).collect(),
                colour: [0.9, 0.1, 0.1],
                background: [background; 3],
            }
        };
        let at = |x: usize, y: usize| y * 130 + x;
        let marker = [-3.0; 3];
        let mut target = RenderTarget::new(TargetFormat::Linear);
        assert!(target.write(130, 70, &frame(&[0], 0.5, (130, 70))));
        // Pixels no render wrote, changed behind the target's back: in tile 1 (held
        // background), tile 0 (shaded) and tile 4 (held background, second band).
        let poke = |target: &mut RenderTarget| {
            for p in [at(70, 3), at(5, 5), at(80, 66)] {
                target.film.pixels[p] = marker;
            }
        };
        poke(&mut target);
        assert!(target.write(130, 70, &frame(&[], 0.5, (130, 70))));
        let px = |target: &RenderTarget, x, y| target.film.pixels[at(x, y)];
        // The held tiles were skipped: the change behind the target's back stays.
        assert_eq!(px(&target, 70, 3), marker);
        assert_eq!(px(&target, 80, 66), marker);
        // Tile 0 held shaded pixels: written with the background.
        assert_eq!(px(&target, 5, 5), [0.5; 3]);
        assert_eq!(px(&target, 6, 5), [0.5; 3]);
        // Another background value: every tile written.
        poke(&mut target);
        assert!(target.write(130, 70, &frame(&[2], 0.25, (130, 70))));
        assert_eq!(px(&target, 70, 3), [0.25; 3]);
        assert_eq!(px(&target, 80, 66), [0.25; 3]);
        assert_eq!(px(&target, 5, 5), [0.25; 3]);
        assert_eq!(px(&target, 129, 0), [0.9, 0.1, 0.1]);
        // A mutable view drops the record.
        poke(&mut target);
        target.film_pixels_mut();
        assert!(target.write(130, 70, &frame(&[2], 0.25, (130, 70))));
        assert_eq!(px(&target, 70, 3), [0.25; 3]);
        assert_eq!(px(&target, 80, 66), [0.25; 3]);
        // So does a resize, to the same number of pixels in another shape.
        assert!(target.write(70, 130, &frame(&[], 0.25, (70, 130))));
        target.film.pixels[0] = marker;
        assert!(target.write(130, 70, &frame(&[], 0.25, (130, 70))));
        assert_eq!(px(&target, 0, 0), [0.25; 3]);
        // And a frame that stops early.
        struct Stops;
        impl WriteFrame for Stops {
            fn write<E: Encoder>(&self, _: TargetImage<'_, E>) -> bool {
                false
            }
        }
        assert!(!target.write(130, 70, &Stops));
        assert!(target.held.value.is_none() && target.held.tiles.is_empty());
    }
}
