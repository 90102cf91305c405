//! Tiles: the screen is cut into TILE x TILE squares that are rasterised in parallel, each
//! with its own slice of the z-buffer, so no two threads ever touch the same pixel and a
//! tile's result never depends on which thread drew it.
//!
//! Shading is deferred per tile: first every binned triangle is scan-converted against the
//! tile's z-buffer, keeping per pixel only the nearest triangle's number and its
//! interpolated weights; then each visible pixel is shaded once. Overdrawn fragments (half
//! of a closed mesh, and most of a dense one) cost a depth test instead of a lighting
//! evaluation.

use crate::scan::{self, PixelRect, RasterVertex};
use crate::setup::Binned;
use crate::Context;
use crate::Geometry;
use lustre_core::math::Vec4;
use rayon::prelude::*;

/// Tile edge in pixels.
pub(crate) const TILE: i64 = 64;

/// No triangle covers this pixel.
pub(crate) const NO_TRIANGLE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug)]
pub(crate) struct TileGrid {
    pub width: i64,
    pub height: i64,
    pub tiles_x: i64,
    pub tiles_y: i64,
}

impl TileGrid {
    pub fn new(width: u32, height: u32) -> TileGrid {
        let (w, h) = (width as i64, height as i64);
        TileGrid {
            width: w,
            height: h,
            tiles_x: (w + TILE - 1) / TILE,
            tiles_y: (h + TILE - 1) / TILE,
        }
    }

    pub fn count(&self) -> usize {
        (self.tiles_x * self.tiles_y) as usize
    }

    pub fn rect(&self, tile: usize) -> PixelRect {
        let (tx, ty) = (tile as i64 % self.tiles_x, tile as i64 / self.tiles_x);
        PixelRect {
            x0: tx * TILE,
            y0: ty * TILE,
            x1: ((tx + 1) * TILE).min(self.width),
            y1: ((ty + 1) * TILE).min(self.height),
        }
    }
}

/// Visit every triangle binned to `tile`, in submission order, with its global number, its
/// screen corners and its binned cells (`setup::Binned::cells`).
pub(crate) fn for_each_binned(
    ctx: &Context,
    geo: &Geometry,
    tile: usize,
    mut visit: impl FnMut(u32, &[RasterVertex; 3], u32),
) {
    let total = geo.total_tris;
    let raster = &geo.vertices.raster;
    // Original triangles arrive in increasing order, so the object only moves forward.
    let mut obj_index = 0usize;
    let mut obj_end = 0u32;
    let mut indices: &[[u32; 3]] = &[];
    let mut tri_base = 0u32;
    let mut vertex_base = 0usize;
    for (c, chunk) in geo.chunks.iter().enumerate() {
        let bin = chunk.tile_starts[tile] as usize..chunk.tile_starts[tile + 1] as usize;
        for &Binned { entry, cells } in &chunk.entries[bin] {
            let mut gid = entry;
            let v = if entry < total {
                if entry >= obj_end {
                    while entry
                        >= geo.objects[obj_index].tri_base + geo.objects[obj_index].tri_count
                    {
                        obj_index += 1;
                    }
                    let o = &geo.objects[obj_index];
                    obj_end = o.tri_base + o.tri_count;
                    indices = &ctx.scene.objects[o.index].mesh.indices;
                    tri_base = o.tri_base;
                    vertex_base = o.vertex_base as usize;
                }
                let [i0, i1, i2] = indices[(entry - tri_base) as usize];
                [
                    raster[vertex_base + i0 as usize],
                    raster[vertex_base + i1 as usize],
                    raster[vertex_base + i2 as usize],
                ]
            } else {
                let local = (entry - total) as usize;
                let t = &chunk.clipped_tris[local];
                let r = &chunk.clipped_verts.raster;
                gid = total + geo.clip_bases[c] + local as u32;
                [r[t.v[0] as usize], r[t.v[1] as usize], r[t.v[2] as usize]]
            };
            // One call site, so that the compiler inlines `visit` into this loop (from two it
            // stays a call a triangle, whose prologue is a fifth of the scan's work).
            visit(gid, &v, cells);
        }
    }
}

/// True when no triangle is binned to the tile (it shows only the background).
pub(crate) fn is_empty(geo: &Geometry, tile: usize) -> bool {
    geo.chunks
        .iter()
        .all(|c| c.tile_starts[tile] == c.tile_starts[tile + 1])
}

/// Per tile of a grid of `count` tiles: no triangle is binned to it ([`is_empty`] of every
/// tile, read chunk by chunk).
pub(crate) fn empty_tiles(geo: &Geometry, count: usize) -> Vec<bool> {
    let mut empty = vec![true; count];
    for chunk in &geo.chunks {
        for (e, starts) in empty.iter_mut().zip(chunk.tile_starts.windows(2)) {
            *e &= starts[0] == starts[1];
        }
    }
    empty
}

/// The result of the visibility pass over one tile: per sample (pixel-major, then the
/// sample's number within the pixel; one sample per pixel without antialiasing).
pub(crate) struct Visibility {
    /// The tile's pixels.
    pub rect: PixelRect,
    /// Samples per pixel.
    pub samples: usize,
    /// Depth of the nearest fragment.
    pub depth: Vec<f32>,
    /// Its triangle's global number, or NO_TRIANGLE.
    pub id: Vec<u32>,
    /// Its interpolated (depth, q, q*b1, q*b2).
    pub attrs: Vec<Vec4>,
}

thread_local! {
    /// The arrays of the last tile this thread finished with ([`Visibility::recycle`]),
    /// for its next tile: a tile's arrays (96 KB at one sample per pixel) are then neither
    /// allocated nor all cleared again.
    static KEPT_ARRAYS: std::cell::Cell<(Vec<f32>, Vec<u32>, Vec<Vec4>)> =
        const { std::cell::Cell::new((Vec::new(), Vec::new(), Vec::new())) };
}

impl Visibility {
    /// The arrays for `n` samples, in the memory this thread's last tile left: every depth
    /// +infinity and every id NO_TRIANGLE; the attributes are whatever they were (any value:
    /// a sample's attributes are read only where its id names a triangle, which wrote them).
    fn in_kept_arrays(rect: PixelRect, samples: usize, n: usize) -> Visibility {
        let (mut depth, mut id, mut attrs) = KEPT_ARRAYS.take();
        depth.clear();
        depth.resize(n, f32::INFINITY);
        id.clear();
        id.resize(n, NO_TRIANGLE);
        attrs.resize(n, Vec4::ZERO);
        Visibility {
            rect,
            samples,
            depth,
            id,
            attrs,
        }
    }

    /// Hand the arrays back to this thread for its next tile.
    pub(crate) fn recycle(self) {
        KEPT_ARRAYS.set((self.depth, self.id, self.attrs));
    }
}

/// How many triangles a tile scan-converts between two looks at the cancel flag.
const CANCEL_CHECK_TRIANGLES: u32 = 64;

/// The triangle moved by minus a sample's offset: its pixel centres are then the original
/// triangle's sample positions, so one exact scan converter serves every sample.
#[inline]
fn shifted(v: &[RasterVertex; 3], offset: [i64; 2]) -> [RasterVertex; 3] {
    v.map(|mut r| {
        r.x -= offset[0] as i32;
        r.y -= offset[1] as i32;
        r
    })
}

/// Scan-convert every triangle of the tile against the tile's z-buffer (one depth per
/// sample); None when the render was cancelled meanwhile.
pub(crate) fn resolve_visibility(ctx: &Context, geo: &Geometry, tile: usize) -> Option<Visibility> {
    let rect = ctx.grid.rect(tile);
    let samples = ctx.samples.len();
    let (w, n) = (rect.width(), rect.width() * rect.height() * samples);
    let mut vis = Visibility::in_kept_arrays(rect, samples, n);
    // All three cut to one length, so that one bounds test a sample serves them all.
    let (depth, id, attrs) = (&mut vis.depth[..n], &mut vis.id[..n], &mut vis.attrs[..n]);
    let (mut scanned, mut stopped) = (0u32, false);
    if ctx.samples == [[0, 0]] {
        // One sample at each pixel centre: the common case, without the loop over samples.
        for_each_binned(ctx, geo, tile, |gid, v, cells| {
            scanned += 1;
            if stopped || (scanned % CANCEL_CHECK_TRIANGLES == 0 && ctx.cancelled()) {
                stopped = true;
                return;
            }
            scan::scan_binned(v, cells, rect, |x, y, a| {
                let i = (y - rect.y0) as usize * w + (x - rect.x0) as usize;
                // Strictly nearer wins, so on a tie the triangle submitted first stays.
                if a.x < depth[i] {
                    depth[i] = a.x;
                    id[i] = gid;
                    attrs[i] = a;
                }
            });
        });
        return (!stopped).then_some(vis);
    }
    for_each_binned(ctx, geo, tile, |gid, v, cells| {
        // Setup packs cells only for renders of one sample at each pixel centre.
        debug_assert_eq!(cells, 0);
        scanned += 1;
        if stopped || (scanned % CANCEL_CHECK_TRIANGLES == 0 && ctx.cancelled()) {
            stopped = true;
            return;
        }
        for (s, &offset) in ctx.samples.iter().enumerate() {
            let moved;
            let v = if offset == [0, 0] {
                v
            } else {
                moved = shifted(v, offset);
                &moved
            };
            scan::scan_triangle(v, rect, |x, y, a| {
                let i = ((y - rect.y0) as usize * w + (x - rect.x0) as usize) * samples + s;
                // Strictly nearer wins, so on a tie the triangle submitted first stays.
                if a.x < depth[i] {
                    depth[i] = a.x;
                    id[i] = gid;
                    attrs[i] = a;
                }
            });
        }
    });
    (!stopped).then_some(vis)
}

/// How many times the scan conversion covers each pixel of the tile (no depth test).
pub(crate) fn coverage(ctx: &Context, geo: &Geometry, tile: usize) -> Vec<u32> {
    let rect = ctx.grid.rect(tile);
    let w = rect.width();
    let mut counts = vec![0u32; w * rect.height()];
    for_each_binned(ctx, geo, tile, |_, v, cells| {
        scan::scan_binned(v, cells, rect, |x, y, _| {
            counts[(y - rect.y0) as usize * w + (x - rect.x0) as usize] += 1;
        });
    });
    counts
}

/// Fill an image (row-major, grid-sized) tile by tile in parallel: `per_tile(tile)` returns
/// the tile's pixels row-major, which are copied into place, or None to leave the tile as
/// the image was. `done(n)` is told after each
/// band of tiles.
pub(crate) fn assemble<T: Copy + Send + Sync>(
    grid: &TileGrid,
    image: &mut [T],
    per_tile: impl Fn(usize) -> Option<Vec<T>> + Sync,
    done: impl Fn(usize) + Sync,
) {
    let width = grid.width as usize;
    if width == 0 || grid.height == 0 {
        return;
    }
    let band_len = width * TILE as usize;
    image
        .par_chunks_mut(band_len)
        .enumerate()
        .for_each(|(ty, band)| {
            let tiles: Vec<Option<Vec<T>>> = (0..grid.tiles_x as usize)
                .into_par_iter()
                .map(|tx| per_tile(ty * grid.tiles_x as usize + tx))
                .collect();
            for (tx, pixels) in tiles.iter().enumerate() {
                let Some(pixels) = pixels else { continue };
                let rect = grid.rect(ty * grid.tiles_x as usize + tx);
                let w = rect.width();
                for (row, src) in pixels.chunks_exact(w).enumerate() {
                    let start = row * width + rect.x0 as usize;
                    band[start..start + w].copy_from_slice(src);
                }
            }
            done(grid.tiles_x as usize);
        });
}
