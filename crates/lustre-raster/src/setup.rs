//! Stage 3: triangle setup and binning. Clipping (stage 2) is applied here to the triangles
//! that need it, then the perspective divide and viewport, back-face culling and the
//! zero-area test; each surviving triangle is appended to the bins of the screen tiles its
//! bounding box touches.
//!
//! Triangles are cut into fixed-size chunks (the size does not depend on the thread count)
//! that are set up in parallel. Each chunk sorts its own (tile, triangle) pairs by tile with
//! a stable counting sort, so a tile that reads chunk 0, then chunk 1, ... sees its
//! triangles in submission order. This is what makes depth ties, and so the image,
//! independent of scheduling.

use crate::clip::{self, Classification, Polygon};
use crate::scan::{self, small, PixelRect, RasterVertex};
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
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Binned {
    /// Below the scene's triangle count, an original triangle's global number; `total + k`
    /// is the chunk's clipped triangle k.
    pub entry: u32,
    /// The centres it covers in the tile, packed by `scan::small::pack_cells` for a
    /// triangle whose box holds at most `small::MAX_SIDE` centres on either axis in a
    /// render of one sample per pixel; 0 for a triangle that the tile scan-converts.
    pub cells: u32,
}

/// The output of setting up one chunk of triangles.
#[derive(Debug, Default)]
pub(crate) struct Chunk {
    /// Bin of tile t is `entries[tile_starts[t]..tile_starts[t + 1]]`.
    pub tile_starts: Vec<u32>,
    pub entries: Vec<Binned>,
    pub clipped_tris: Vec<ClippedTri>,
    pub clipped_verts: Vertices,
}

/// Set up and bin every triangle of the scene.
pub(crate) fn run(
    ctx: &Context,
    objects: &[ObjectInfo],
    verts: &Vertices,
    total_tris: u32,
) -> Vec<Chunk> {
    let n_chunks = (total_tris as usize).div_ceil(CHUNK_TRIANGLES);
    (0..n_chunks)
        .into_par_iter()
        .map(|c| setup_chunk(ctx, objects, verts, total_tris, c))
        .collect()
}

fn setup_chunk(
    ctx: &Context,
    objects: &[ObjectInfo],
    verts: &Vertices,
    total_tris: u32,
    chunk_index: usize,
) -> Chunk {
    let scene = ctx.scene;
    let start = (chunk_index * CHUNK_TRIANGLES) as u32;
    let end = (start + CHUNK_TRIANGLES as u32).min(total_tris);
    let mut chunk = Chunk::default();
    // (tile, entry) in submission order.
    let mut pairs: Vec<(u32, Binned)> = Vec::with_capacity(CHUNK_TRIANGLES + CHUNK_TRIANGLES / 4);
    let centres = ctx.samples == [[0, 0]];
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
        for (t, &[i0, i1, i2]) in (lo..hi).zip(triangles) {
            if i0.max(i1).max(i2) >= obj.vertex_count {
                continue; // an index past the mesh's vertices: skip the triangle
            }
            let (l0, l1, l2) = (i0 as usize, i1 as usize, i2 as usize);
            let codes = [outcodes[l0], outcodes[l1], outcodes[l2]];
            match clip::classify(codes) {
                Classification::Rejected => {}
                Classification::Inside => {
                    let v = [rasters[l0], rasters[l1], rasters[l2]];
                    bin(ctx, &v, obj.mirrors, centres, t, &mut pairs);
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
                        continue;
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
                        continue;
                    }
                    let base = chunk.clipped_verts.len() as u32;
                    for (r, c) in raster.iter().zip(poly.corners()) {
                        chunk.clipped_verts.push_clipped(*r, c, ctx);
                    }
                    for k in 1..poly.len - 1 {
                        let entry = total_tris + chunk.clipped_tris.len() as u32;
                        let v = [raster[0], raster[k], raster[k + 1]];
                        if bin(ctx, &v, obj.mirrors, centres, entry, &mut pairs) {
                            chunk.clipped_tris.push(ClippedTri {
                                v: [base, base + k as u32, base + k as u32 + 1],
                                object: obj_index as u32,
                                original: t,
                            });
                        }
                    }
                }
            }
        }
    }

    // Stable counting sort by tile: each bin keeps submission order.
    let n_tiles = ctx.grid.count();
    let mut starts = vec![0u32; n_tiles + 1];
    for &(tile, _) in &pairs {
        starts[tile as usize + 1] += 1;
    }
    for i in 0..n_tiles {
        starts[i + 1] += starts[i];
    }
    let mut cursor = starts.clone();
    let mut entries = vec![Binned::default(); pairs.len()];
    for &(tile, entry) in &pairs {
        let slot = &mut cursor[tile as usize];
        entries[*slot as usize] = entry;
        *slot += 1;
    }
    chunk.tile_starts = starts;
    chunk.entries = entries;
    chunk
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
    let area = scan::signed_area2(v);
    if area == 0 {
        return false; // degenerate: nothing to draw
    }
    // Front faces wind clockwise on screen (y down); a mirroring transform reverses that.
    let front = (area < 0) != mirrors;
    if ctx.cull_backfaces && !front {
        return false;
    }
    let grid = &ctx.grid;
    if centres {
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
        if x1 - x0 <= small::MAX_SIDE && y1 - y0 <= small::MAX_SIDE {
            let cells = PixelRect {
                x0: x0.max(0),
                x1: x1.min(grid.width),
                y0: y0.max(0),
                y1: y1.min(grid.height),
            };
            if cells.x0 >= cells.x1 || cells.y0 >= cells.y1 {
                return false;
            }
            let mask = small::coverage_mask(v, area, cells);
            if mask == 0 {
                return false;
            }
            bin_cells(grid, cells, mask, entry, pairs);
            return true;
        }
    }
    let Some(px) = scan::pixel_bounds(v, grid.width, grid.height, ctx.sample_reach) else {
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
