//! Stage 3: triangle setup and binning. Clipping (stage 2) is applied here to the triangles
//! that need it, then the perspective divide and viewport, back-face culling and the
//! zero-area test; each surviving triangle is appended to the bins of the screen tiles its
//! bounding box touches. With one sample per pixel a small triangle (a box of at most
//! `small::MAX_SIDE` centres on either axis) is tested here against its candidate centres
//! and binned, with the centres it covers, only to the tiles where it covers one; eight
//! such triangles are set up at a time in AVX2 lanes (`setup_lanes`) where the CPU has it.
//!
//! Triangles are cut into fixed-size chunks (the size does not depend on the thread count)
//! that are set up in parallel. Each chunk sorts its own (tile, triangle) pairs by tile with
//! a stable counting sort, so a tile that reads chunk 0, then chunk 1, ... sees its
//! triangles in submission order. This is what makes depth ties, and so the image,
//! independent of scheduling.

use crate::clip::{self, Classification, Polygon};
use crate::scan::{self, small, PixelRect, RasterVertex};
use crate::setup_lanes;
use crate::tile::{TileGrid, TILE};
use crate::vertex::{clip_position, ObjectInfo, Vertices};
use crate::Context;
use rayon::prelude::*;

/// Triangles per setup chunk.
pub(crate) const CHUNK_TRIANGLES: usize = 4096;

/// A triangle made by the clipper: its corners index the chunk's `clipped_verts`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClippedTri {
    pub v: [u32; 3],
    /// Index into the object table.
    pub object: u32,
    /// The global number of the triangle it was cut from (flat shading lights that one).
    pub original: u32,
}

/// One triangle in one tile's bin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Binned {
    /// Below the scene's triangle count, an original triangle's global number; `total + k`
    /// is the chunk's clipped triangle k.
    pub entry: u32,
    /// The centres it covers in the tile, packed by `scan::small::pack_cells` for a
    /// triangle whose box holds at most `small::MAX_SIDE` centres on either axis in a
    /// render of one sample per pixel; 0 for a triangle that the tile scan-converts.
    pub cells: u32,
}

/// The output of setting up one chunk of triangles. A chunk kept from frame to frame keeps
/// its arrays' memory; setting it up again clears every one of them first.
#[derive(Debug, Default)]
pub(crate) struct Chunk {
    /// Bin of tile t is `entries[tile_starts[t]..tile_starts[t + 1]]`.
    pub tile_starts: Vec<u32>,
    pub entries: Vec<Binned>,
    pub clipped_tris: Vec<ClippedTri>,
    pub clipped_verts: Vertices,
}

/// The (tile, entry) arrays the chunks are binned into before their sort by tile: one per
/// chunk being set up at a time (about one per thread), taken and given back by each chunk
/// and kept from frame to frame for their memory.
#[derive(Debug, Default)]
pub(crate) struct PairArrays(std::sync::Mutex<Vec<Vec<(u32, Binned)>>>);

impl PairArrays {
    fn take(&self) -> Vec<(u32, Binned)> {
        let mut free = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let mut pairs = free.pop().unwrap_or_default();
        pairs.clear();
        pairs
    }

    fn give_back(&self, pairs: Vec<(u32, Binned)>) {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).push(pairs);
    }
}

/// Set up and bin every triangle of the scene into `chunks`, one per CHUNK_TRIANGLES
/// triangles; chunks beyond those the scene needs go to `spare`, and are taken from it
/// first when it needs more, so that a kept frame's chunks are set up in the memory of the
/// frame before.
pub(crate) fn run(
    ctx: &Context,
    objects: &[ObjectInfo],
    verts: &Vertices,
    total_tris: u32,
    chunks: &mut Vec<Chunk>,
    spare: &mut Vec<Chunk>,
    pair_arrays: &PairArrays,
) {
    let n_chunks = (total_tris as usize).div_ceil(CHUNK_TRIANGLES);
    while chunks.len() > n_chunks {
        spare.extend(chunks.pop());
    }
    while chunks.len() < n_chunks {
        chunks.push(spare.pop().unwrap_or_default());
    }
    chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
        let mut pairs = pair_arrays.take();
        setup_chunk(ctx, objects, verts, total_tris, c, chunk, &mut pairs);
        pair_arrays.give_back(pairs);
    });
}

fn setup_chunk(
    ctx: &Context,
    objects: &[ObjectInfo],
    verts: &Vertices,
    total_tris: u32,
    chunk_index: usize,
    chunk: &mut Chunk,
    pairs: &mut Vec<(u32, Binned)>,
) {
    let scene = ctx.scene;
    let start = (chunk_index * CHUNK_TRIANGLES) as u32;
    let end = (start + CHUNK_TRIANGLES as u32).min(total_tris);
    pairs.clear();
    pairs.reserve(CHUNK_TRIANGLES + CHUNK_TRIANGLES / 4);
    chunk.clipped_tris.clear();
    chunk.clipped_verts.clear();
    let centres = ctx.samples == [[0, 0]];
    // Eight triangles at a time where the CPU can and the render samples pixel centres.
    let lanes = centres && setup_lanes::available();
    let first = objects
        .partition_point(|o| o.tri_base <= start)
        .saturating_sub(1);

    // The chunk as runs of consecutive triangles of one object, each read through slices of
    // its indices and its vertices' outcodes and raster positions.
    for (obj_index, obj) in objects.iter().enumerate().skip(first) {
        if obj.tri_base >= end {
            break;
        }
        let (lo, hi) = (
            start.max(obj.tri_base),
            end.min(obj.tri_base + obj.tri_count),
        );
        if lo >= hi || !obj.drawable {
            continue;
        }
        let mesh = &scene.objects[obj.index].mesh;
        let vertices = obj.vertex_base as usize..(obj.vertex_base + obj.vertex_count) as usize;
        let (outcodes, rasters) = (&verts.outcode[vertices.clone()], &verts.raster[vertices]);
        let triangles = &mesh.indices[(lo - obj.tri_base) as usize..(hi - obj.tri_base) as usize];
        // One triangle, with everything it may need (clipping included).
        let one = |t: u32, [i0, i1, i2]: [u32; 3], chunk: &mut Chunk, pairs: &mut Vec<_>| {
            if i0.max(i1).max(i2) >= obj.vertex_count {
                return; // an index past the mesh's vertices: skip the triangle
            }
            let (l0, l1, l2) = (i0 as usize, i1 as usize, i2 as usize);
            let codes = [outcodes[l0], outcodes[l1], outcodes[l2]];
            match clip::classify(codes) {
                Classification::Rejected => {}
                Classification::Inside => {
                    let v = [rasters[l0], rasters[l1], rasters[l2]];
                    bin(ctx, &v, obj.mirrors, centres, t, pairs);
                }
                Classification::Clip(planes) => {
                    let g = [
                        (obj.vertex_base + i0) as usize,
                        (obj.vertex_base + i1) as usize,
                        (obj.vertex_base + i2) as usize,
                    ];
                    // Rebuild the clip-space corners exactly as the vertex stage computed them.
                    let corner = |k: usize, i: u32| {
                        let clip = clip_position(&obj.mvp, mesh.positions[i as usize]);
                        verts.clip_vertex(g[k], clip)
                    };
                    let mut poly = Polygon::triangle(corner(0, i0), corner(1, i1), corner(2, i2));
                    clip::clip_polygon(&mut poly, planes, ctx.guard);
                    if poly.len < 3 {
                        return;
                    }
                    // Divide and map the polygon's corners, then cut it into a fan.
                    let mut raster = [RasterVertex::default(); clip::MAX_CORNERS];
                    let mut ok = true;
                    for (r, c) in raster.iter_mut().zip(poly.corners()) {
                        match RasterVertex::from_screen(
                            scene.camera.clip_to_screen(c.clip),
                            ctx.perspective,
                        ) {
                            Some(v) => *r = v,
                            None => ok = false,
                        }
                    }
                    if !ok {
                        return;
                    }
                    let base = chunk.clipped_verts.len() as u32;
                    for (r, c) in raster.iter().zip(poly.corners()) {
                        chunk.clipped_verts.push_clipped(*r, c, ctx);
                    }
                    for k in 1..poly.len - 1 {
                        let entry = total_tris + chunk.clipped_tris.len() as u32;
                        let v = [raster[0], raster[k], raster[k + 1]];
                        if bin(ctx, &v, obj.mirrors, centres, entry, pairs) {
                            chunk.clipped_tris.push(ClippedTri {
                                v: [base, base + k as u32, base + k as u32 + 1],
                                object: obj_index as u32,
                                original: t,
                            });
                        }
                    }
                }
            }
        };
        let mut done = 0;
        if lanes && rasters.len() <= 1 << 27 {
            #[cfg(target_arch = "x86_64")]
            {
                let run = setup_lanes::Run {
                    rasters,
                    outcodes,
                    cull: ctx.cull_backfaces,
                    mirrors: obj.mirrors,
                };
                for (b, block) in triangles.chunks_exact(setup_lanes::LANES).enumerate() {
                    let first = lo + (b * setup_lanes::LANES) as u32;
                    // SAFETY: `lanes` says the CPU has AVX2.
                    let found = unsafe {
                        setup_lanes::setup_block(&ctx.grid, &run, block.try_into().unwrap())
                    };
                    // In lane order, only the lanes with something to bin or left to the
                    // one-triangle path (a dense mesh's other lanes cover no centre).
                    let mut lanes = found.binned | !found.done & 0xff;
                    while lanes != 0 {
                        let k = lanes.trailing_zeros() as usize;
                        lanes &= lanes - 1;
                        let t = first + k as u32;
                        if !bin_lane(&ctx.grid, &found, k, t, pairs) {
                            one(t, block[k], chunk, pairs);
                        }
                    }
                }
                done = triangles.len() / setup_lanes::LANES * setup_lanes::LANES;
            }
        }
        for (t, &tri) in (lo + done as u32..hi).zip(&triangles[done..]) {
            one(t, tri, chunk, pairs);
        }
    }

    // Stable counting sort by tile: each bin keeps submission order. Tile t's count goes to
    // starts[t + 1]; after the prefix sum, starts[t] serves as tile t's cursor, which ends
    // at tile t + 1's start, so the array is then shifted up by one place.
    let n_tiles = ctx.grid.count();
    let starts = &mut chunk.tile_starts;
    starts.clear();
    starts.resize(n_tiles + 1, 0);
    for &(tile, _) in pairs.iter() {
        starts[tile as usize + 1] += 1;
    }
    for i in 0..n_tiles {
        starts[i + 1] += starts[i];
    }
    let entries = &mut chunk.entries;
    entries.clear();
    entries.resize(pairs.len(), Binned::default());
    for &(tile, entry) in pairs.iter() {
        let slot = &mut starts[tile as usize];
        entries[*slot as usize] = entry;
        *slot += 1;
    }
    starts.copy_within(0..n_tiles, 1);
    starts[0] = 0;
}

/// Cull, reject zero-area and sample-free triangles, and append the rest to the bins of the
/// tiles they touch. Returns whether the triangle was binned. Inlined into both callers: a
/// call would cost a sixth of its work (saving registers, the corners copied to the stack).
///
/// With one sample at each pixel centre (`centres`), a triangle whose box holds at most
/// `small::MAX_SIDE` centres on either axis (nearly every triangle of a dense mesh) is
/// tested here, centre by centre, and binned with the centres it covers in each tile, only
/// to the tiles where it covers one: the tile then emits them without a test of its own,
/// and a triangle that falls between centres costs the tiles nothing.
#[inline(always)]
fn bin(
    ctx: &Context,
    v: &[RasterVertex; 3],
    mirrors: bool,
    centres: bool,
    entry: u32,
    pairs: &mut Vec<(u32, Binned)>,
) -> bool {
    let (grid, cull, reach) = (&ctx.grid, ctx.cull_backfaces, ctx.sample_reach);
    bin_with(grid, cull, reach, v, mirrors, centres, entry, pairs)
}

/// [`bin`] with the context's parts it reads: the tiles, back-face culling and the samples'
/// reach.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn bin_with(
    grid: &TileGrid,
    cull: bool,
    reach: i64,
    v: &[RasterVertex; 3],
    mirrors: bool,
    centres: bool,
    entry: u32,
    pairs: &mut Vec<(u32, Binned)>,
) -> bool {
    let area = scan::signed_area2(v);
    if area == 0 {
        return false; // degenerate: nothing to draw
    }
    // Front faces wind clockwise on screen (y down); a mirroring transform reverses that.
    let front = (area < 0) != mirrors;
    if cull && !front {
        return false;
    }
    if centres {
        if let Some(binned) = bin_small(grid, v, area, entry, pairs) {
            return binned;
        }
    }
    let Some(px) = scan::pixel_bounds(v, grid.width, grid.height, reach) else {
        return false;
    };
    let (tx0, tx1) = (px.x0 / TILE, (px.x1 - 1) / TILE);
    let (ty0, ty1) = (px.y0 / TILE, (px.y1 - 1) / TILE);
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            let tile = (ty * grid.tiles_x + tx) as u32;
            pairs.push((tile, Binned { entry, cells: 0 }));
        }
    }
    true
}

/// Bin lane `k` of a block the lanes set up (triangle `t`); false when the lanes left it to
/// the one-triangle path.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn bin_lane(
    grid: &TileGrid,
    found: &setup_lanes::Block,
    k: usize,
    t: u32,
    pairs: &mut Vec<(u32, Binned)>,
) -> bool {
    if found.done >> k & 1 == 0 {
        return false;
    }
    let mask = found.mask[k];
    if mask == 0 {
        return true; // between centres, off screen, culled or of zero area
    }
    if found.one_tile >> k & 1 != 0 {
        let cells = found.cells[k];
        pairs.push((found.tile[k], Binned { entry: t, cells }));
    } else {
        let cells = PixelRect {
            x0: found.x0[k] as i64,
            x1: found.x1[k] as i64,
            y0: found.y0[k] as i64,
            y1: found.y1[k] as i64,
        };
        bin_cells(grid, cells, mask, t, pairs);
    }
    true
}

/// For a triangle (of twice the signed area `area`, not zero) whose box holds at most
/// `small::MAX_SIDE` centres on either axis: find the centres it covers and bin them, and
/// say whether any was binned. None for a larger triangle, which this leaves alone.
#[inline(always)]
fn bin_small(
    grid: &TileGrid,
    v: &[RasterVertex; 3],
    area: i64,
    entry: u32,
    pairs: &mut Vec<(u32, Binned)>,
) -> Option<bool> {
    let min_x = v[0].x.min(v[1].x).min(v[2].x) as i64;
    let max_x = v[0].x.max(v[1].x).max(v[2].x) as i64;
    let min_y = v[0].y.min(v[1].y).min(v[2].y) as i64;
    let max_y = v[0].y.max(v[1].y).max(v[2].y) as i64;
    let (x0, x1) = (
        scan::first_centre_at_or_after(min_x),
        scan::first_centre_at_or_after(max_x),
    );
    let (y0, y1) = (
        scan::first_centre_at_or_after(min_y),
        scan::first_centre_at_or_after(max_y),
    );
    if x1 - x0 > small::MAX_SIDE || y1 - y0 > small::MAX_SIDE {
        return None;
    }
    let cells = PixelRect {
        x0: x0.max(0),
        x1: x1.min(grid.width),
        y0: y0.max(0),
        y1: y1.min(grid.height),
    };
    if cells.x0 >= cells.x1 || cells.y0 >= cells.y1 {
        return Some(false);
    }
    let mask = small::coverage_mask(v, area, cells);
    if mask == 0 {
        return Some(false);
    }
    bin_cells(grid, cells, mask, entry, pairs);
    Some(true)
}

/// Bin a small triangle's covered centres `mask` (of the box `cells`, inside the image) to
/// each tile where some of them lie, with that tile's part of the mask.
#[inline(always)]
fn bin_cells(
    grid: &TileGrid,
    cells: PixelRect,
    mask: u32,
    entry: u32,
    pairs: &mut Vec<(u32, Binned)>,
) {
    let (tx0, tx1) = (cells.x0 / TILE, (cells.x1 - 1) / TILE);
    let (ty0, ty1) = (cells.y0 / TILE, (cells.y1 - 1) / TILE);
    if tx0 == tx1 && ty0 == ty1 {
        // The common case: the whole box in one tile.
        let cells = small::pack_cells(mask, cells.x0 - tx0 * TILE, cells.y0 - ty0 * TILE);
        pairs.push(((ty0 * grid.tiles_x + tx0) as u32, Binned { entry, cells }));
        return;
    }
    for ty in ty0..=ty1 {
        for tx in tx0..=tx1 {
            let (left, top) = (tx * TILE, ty * TILE);
            let part = PixelRect {
                x0: cells.x0.max(left),
                x1: cells.x1.min(left + TILE),
                y0: cells.y0.max(top),
                y1: cells.y1.min(top + TILE),
            };
            let sub = small::sub_mask(
                mask,
                (part.x0 - cells.x0) as u32,
                (part.x1 - cells.x0) as u32,
                (part.y0 - cells.y0) as u32,
                (part.y1 - cells.y0) as u32,
            );
            if sub != 0 {
                let cells = small::pack_cells(sub, part.x0 - left, part.y0 - top);
                pairs.push(((ty * grid.tiles_x + tx) as u32, Binned { entry, cells }));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::{record, scan_binned, scan_triangle, Lcg};

    #[test]
    fn binned_cells_scan_as_the_tiles_scan_the_triangle() {
        // A 3 x 2 tile image whose right and bottom tiles are cut by its edges.
        let grid = TileGrid::new(150, 100);
        let mut rng = Lcg(11);
        let mut next = |n: i64| rng.range(0, n);
        let (mut small_binned, mut multi_tile, mut pixels) = (0, 0, 0);
        for i in 0..100_000 {
            // Near a tile corner or the image's edges, on grids of 1/256 to 1 pixel so that
            // many corners and edges pass through centres.
            let grid_step = [1, 16, 64, 128, 256][i % 5];
            let extent = [96, 300, 640, 1400][(i / 5) % 4];
            let (cx, cy) = [(64, 64), (128, 64), (150, 100), (0, 0), (64, 100)][(i / 20) % 5];
            let (cx, cy) = (cx * 256 + next(800) - 400, cy * 256 + next(800) - 400);
            let v: [RasterVertex; 3] = std::array::from_fn(|_| {
                let snap = |c: i64| c.div_euclid(grid_step) * grid_step;
                RasterVertex {
                    x: snap(cx + next(2 * extent + 1) - extent) as i32,
                    y: snap(cy + next(2 * extent + 1) - extent) as i32,
                    z: next(1 << 20) as f32 / (1 << 20) as f32,
                    q: 0.25 + next(1 << 20) as f32 / (1 << 20) as f32,
                }
            });
            let area = scan::signed_area2(&v);
            if area == 0 {
                continue;
            }
            let mut pairs = Vec::new();
            let Some(binned) = bin_small(&grid, &v, area, 7, &mut pairs) else {
                continue;
            };
            assert_eq!(binned, !pairs.is_empty());
            small_binned += binned as usize;
            multi_tile += (pairs.len() > 1) as usize;
            for tile in 0..grid.count() {
                let rect = grid.rect(tile);
                let expected = record(|e| scan_triangle(&v, rect, e));
                let mine: Vec<_> = pairs.iter().filter(|p| p.0 == tile as u32).collect();
                assert!(mine.len() <= 1);
                let got = record(|e| {
                    for (_, b) in &mine {
                        assert_eq!(b.entry, 7);
                        assert_ne!(b.cells, 0);
                        scan_binned(&v, b.cells, rect, &mut *e);
                    }
                });
                // A tile where the triangle covers no centre gets no record.
                assert_eq!(expected.is_empty(), mine.is_empty(), "{v:?} tile {tile}");
                assert_eq!(got, expected, "triangle {v:?} in tile {tile}");
                pixels += expected.len();
            }
        }
        // The test means something: many triangles are binned, some across tiles.
        assert!(small_binned > 15_000, "{small_binned}");
        assert!(multi_tile > 2_000, "{multi_tile}");
        assert!(pixels > 30_000, "{pixels}");
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn lanes_bin_as_the_one_triangle_path() {
        use crate::clip::{Classification, GUARD_LEFT, INVALID, NEAR, VIEW_LEFT, VIEW_TOP};
        if !setup_lanes::available() {
            return; // nothing to compare on this CPU
        }
        let grid = TileGrid::new(150, 100);
        let mut rng = Lcg(5);
        let mut next = |n: i64| rng.range(0, n);
        let (mut taken, mut binned, mut compared) = (0, 0, 0);
        for round in 0..6000 {
            // A run of 24 vertices near a tile corner or the image's edges: mostly small
            // triangles, some large, huge or flat ones, a few vertices outside some plane
            // and a few indices past the run.
            let grid_step = [1, 16, 64, 128, 256][round % 5];
            let extent = [200, 500, 1200, 30_000, 1 << 26][(round / 5) % 5];
            let (cx, cy) = [(64, 64), (128, 64), (150, 100), (0, 0), (64, 100)][(round / 25) % 5];
            let (cx, cy) = (cx * 256 + next(800) - 400, cy * 256 + next(800) - 400);
            let rasters: Vec<RasterVertex> = (0..24)
                .map(|_| {
                    let snap = |c: i64| c.div_euclid(grid_step) * grid_step;
                    RasterVertex {
                        x: snap(cx + next(2 * extent + 1) - extent) as i32,
                        y: snap(cy + next(2 * extent + 1) - extent) as i32,
                        z: next(1 << 20) as f32 / (1 << 20) as f32,
                        q: 1.0,
                    }
                })
                .collect();
            let outcodes: Vec<u16> = (0..24)
                .map(|_| match next(40) {
                    0 => NEAR,
                    1 => VIEW_LEFT,
                    2 => VIEW_TOP | GUARD_LEFT,
                    3 => INVALID,
                    _ => 0,
                })
                .collect();
            let tris: [[u32; 3]; setup_lanes::LANES] = std::array::from_fn(|_| {
                let mut t = [0; 3].map(|_| next(25) as u32);
                if next(20) == 0 {
                    t[1] = t[0]; // two corners the same: zero area
                }
                t
            });
            for (cull, mirrors) in [(false, false), (true, false), (true, true)] {
                let run = setup_lanes::Run {
                    rasters: &rasters,
                    outcodes: &outcodes,
                    cull,
                    mirrors,
                };
                // SAFETY: the CPU has AVX2 (checked above).
                let found = unsafe { setup_lanes::setup_block(&grid, &run, &tris) };
                for (k, t) in tris.iter().enumerate() {
                    let (mut lanes, mut one) = (Vec::new(), Vec::new());
                    let done = bin_lane(&grid, &found, k, 9, &mut lanes);
                    let inside = t.iter().all(|&i| i < 24)
                        && clip::classify(t.map(|i| outcodes[i as usize]))
                            == Classification::Inside;
                    let v = t.map(|i| rasters[(i as usize).min(23)]);
                    let small = inside && {
                        let mut scratch = Vec::new();
                        let area = scan::signed_area2(&v);
                        area == 0 || bin_small(&grid, &v, area, 9, &mut scratch).is_some()
                    };
                    if inside {
                        bin_with(&grid, cull, 0, &v, mirrors, true, 9, &mut one);
                    }
                    if done {
                        assert!(inside, "{t:?} {v:?}");
                        assert_eq!(lanes, one, "lane {k}: {v:?} cull {cull} mirrors {mirrors}");
                        taken += 1;
                        binned += !one.is_empty() as usize;
                    } else {
                        // Left to the one-triangle path: only what the lanes do not take.
                        assert!(lanes.is_empty());
                        assert!(!small || scan::signed_area2(&v) == 0 || !inside, "{v:?}");
                    }
                    compared += 1;
                }
            }
        }
        // The test means something: many lanes are taken, many binned, many not.
        assert!(taken > compared / 4, "{taken} of {compared}");
        assert!(binned > 5_000, "{binned}");
        assert!(compared - taken > 10_000, "{taken} of {compared}");
    }
}
