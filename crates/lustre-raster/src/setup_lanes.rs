//! Triangle setup of eight triangles at a time, in AVX2 lanes: for the triangles of a dense
//! mesh (no clipping, a box of at most `small::MAX_SIDE` pixel centres on either axis, one
//! sample per pixel), everything `setup::bin` decides, computed with the same integers.
//!
//! Per lane: the corners gathered from the object's raster vertices, twice the signed area,
//! the face's side and back-face culling, the box of candidate centres cut to the image, the
//! three edge functions with the top-left rule at its 16 centres (the mask of
//! `small::coverage_mask`, bit for bit), the tile of the box's first centre and the packed
//! cells of `small::pack_cells`. Lanes that need anything else (an index past the mesh's
//! vertices, a vertex to clip or to reject, a larger box) are left to the one-triangle path,
//! which the caller runs for them in their place in submission order. A unit test compares
//! the lanes with that path on random triangles.

// Without x86_64 only `available` is called (it says no).
#![cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]

use crate::clip::{self, Classification};
use crate::scan::RasterVertex;
use crate::tile::TileGrid;

/// Triangles per block.
pub(crate) const LANES: usize = 8;

/// What the lanes found for a block of eight triangles.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Block {
    /// Bit k: lane k was set up here (else the one-triangle path must set it up).
    pub done: u32,
    /// Bit k: lane k was set up here and covers some centre (its mask is not 0).
    pub binned: u32,
    /// Bit k: lane k's covered centres lie in one tile.
    pub one_tile: u32,
    /// The centres each lane covers in its box (0: nothing to bin).
    pub mask: [u32; LANES],
    /// The packed cells in the tile of the box's first centre.
    pub cells: [u32; LANES],
    /// That tile's number.
    pub tile: [u32; LANES],
    /// The box of candidate centres, cut to the image: x0, x1, y0, y1 (pixels).
    pub x0: [i32; LANES],
    pub x1: [i32; LANES],
    pub y0: [i32; LANES],
    pub y1: [i32; LANES],
}

/// Whether this CPU runs [`setup_block`].
pub(crate) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The lanes' view of one object's run of triangles.
pub(crate) struct Run<'a> {
    pub rasters: &'a [RasterVertex],
    pub outcodes: &'a [u16],
    /// Back faces are culled.
    pub cull: bool,
    /// The object's transform mirrors space.
    pub mirrors: bool,
}

/// Indices and validity of the eight triangles, read one by one (for a run of fewer than
/// two vertices; [`gather_indices_lanes`] otherwise): a lane is taken only when its indices
/// are inside the mesh and its corners need neither clipping nor rejection.
#[inline(always)]
fn gather_indices(run: &Run, tris: &[[u32; 3]; LANES]) -> ([[i32; LANES]; 3], u32) {
    let n = run.rasters.len().min(run.outcodes.len());
    let mut idx = [[0i32; LANES]; 3];
    let mut ok = 0u32;
    for (k, t) in tris.iter().enumerate() {
        let [i0, i1, i2] = t.map(|i| i as usize);
        if i0.max(i1).max(i2) >= n {
            continue;
        }
        let codes = [run.outcodes[i0], run.outcodes[i1], run.outcodes[i2]];
        if clip::classify(codes) != Classification::Inside {
            continue;
        }
        ok |= 1 << k;
        idx[0][k] = i0 as i32;
        idx[1][k] = i1 as i32;
        idx[2][k] = i2 as i32;
    }
    (idx, ok)
}

/// [`gather_indices`] in lanes, for a run of two vertices or more: the indices gathered
/// from the block, each lane's three outcodes gathered as the 32-bit word that holds the
/// u16 in its low half (the last vertex's in its high half, so that no read passes the
/// array's end), only in the lanes whose indices are inside the run; indices 0 in the
/// lanes not taken.
///
/// # Safety
/// The CPU must have AVX2, and the run two vertices or more.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn gather_indices_lanes(
    run: &Run,
    tris: &[[u32; 3]; LANES],
) -> ([std::arch::x86_64::__m256i; 3], u32) {
    use crate::clip::{INVALID, MUST_CLIP, REJECT_ONLY};
    use std::arch::x86_64::*;
    let n = run.rasters.len().min(run.outcodes.len());
    debug_assert!((2..=1 << 27).contains(&n));
    let set1 = _mm256_set1_epi32;
    let block = tris.as_ptr() as *const i32;
    let rows = _mm256_setr_epi32(0, 12, 24, 36, 48, 60, 72, 84);
    let codes = run.outcodes.as_ptr() as *const i32;
    let last = set1(n as i32 - 1);
    let (mut inside, mut any, mut all) = (set1(-1), _mm256_setzero_si256(), set1(-1));
    let mut idx = [_mm256_setzero_si256(); 3];
    for (c, i) in idx.iter_mut().enumerate() {
        // SAFETY: the byte offsets 12 k + 4 c (k < 8, c < 3) are inside the block's 96 bytes.
        *i = unsafe { _mm256_i32gather_epi32::<1>(block.add(c), rows) };
        // Inside the run: 0 <= i <= n - 1 (as i32: indices of 2^31 or more are negative).
        let valid = _mm256_andnot_si256(
            _mm256_cmpgt_epi32(*i, last),
            _mm256_cmpgt_epi32(*i, set1(-1)),
        );
        inside = _mm256_and_si256(inside, valid);
        let at_last = _mm256_cmpeq_epi32(*i, last);
        // Byte 2 i, or 2 i - 2 for the last vertex (n >= 2, so never below 0).
        let offset = _mm256_add_epi32(
            _mm256_slli_epi32::<1>(*i),
            _mm256_add_epi32(at_last, at_last),
        );
        // SAFETY: only lanes in `valid` are read, each four bytes inside the run's outcodes.
        let word = unsafe {
            _mm256_mask_i32gather_epi32::<1>(_mm256_setzero_si256(), codes, offset, valid)
        };
        let code = _mm256_and_si256(
            _mm256_srlv_epi32(word, _mm256_and_si256(at_last, set1(16))),
            set1(0xffff),
        );
        any = _mm256_or_si256(any, code);
        all = _mm256_and_si256(all, code);
    }
    // `clip::classify` says Inside exactly when no corner is invalid or must be clipped and
    // the corners share no plane they are outside of.
    let flagged = _mm256_or_si256(
        _mm256_and_si256(any, set1((INVALID | MUST_CLIP) as i32)),
        _mm256_and_si256(all, set1(REJECT_ONLY as i32)),
    );
    let taken = _mm256_and_si256(inside, _mm256_cmpeq_epi32(flagged, _mm256_setzero_si256()));
    let ok = _mm256_movemask_ps(_mm256_castsi256_ps(taken)) as u32;
    (idx.map(|i| _mm256_and_si256(i, taken)), ok)
}

/// Set up eight triangles (see the module's notes). Runs of more than 2^27 vertices are
/// beyond the gathers' 32-bit byte offsets: the caller takes the one-triangle path there.
///
/// # Safety
/// The CPU must have AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn setup_block(grid: &TileGrid, run: &Run, tris: &[[u32; 3]; LANES]) -> Block {
    use crate::scan::small::MAX_SIDE;
    use crate::tile::TILE;
    use std::arch::x86_64::*;

    let mut out = Block::default();
    debug_assert!(run.rasters.len() <= 1 << 27);
    let (idx, ok) = if run.rasters.len().min(run.outcodes.len()) >= 2 {
        // SAFETY: the CPU has AVX2 (this function's contract), the run two vertices or more.
        unsafe { gather_indices_lanes(run, tris) }
    } else {
        let (idx, ok) = gather_indices(run, tris);
        // SAFETY: each array is eight 32-bit words.
        let load = |i: &[i32; LANES]| unsafe { _mm256_loadu_si256(i.as_ptr() as *const __m256i) };
        ([load(&idx[0]), load(&idx[1]), load(&idx[2])], ok)
    };
    if ok == 0 {
        return out;
    }
    let set1 = _mm256_set1_epi32;
    let (add, sub, mul) = (
        |a, b| _mm256_add_epi32(a, b),
        |a, b| _mm256_sub_epi32(a, b),
        |a, b| _mm256_mullo_epi32(a, b),
    );
    let (and, or, andnot) = (
        |a, b| _mm256_and_si256(a, b),
        |a, b| _mm256_or_si256(a, b),
        |a, b| _mm256_andnot_si256(a, b),
    );
    let gt = |a, b| _mm256_cmpgt_epi32(a, b);
    let eq = |a, b| _mm256_cmpeq_epi32(a, b);
    // Each RasterVertex is four 32-bit words (x, y, z, q): gather x and y by byte offsets.
    let base = run.rasters.as_ptr() as *const u8;
    let corner = |i: __m256i| {
        // SAFETY: `i` holds in-bounds indices (0 for lanes not taken), and the byte offsets
        // 16 i and 16 i + 4 fit an i32 for runs of at most 2^27 vertices.
        unsafe {
            let off = _mm256_slli_epi32(i, 4);
            (
                _mm256_i32gather_epi32::<1>(base as *const i32, off),
                _mm256_i32gather_epi32::<1>(base.add(4) as *const i32, off),
            )
        }
    };
    let (x0, y0) = corner(idx[0]);
    let (x1, y1) = corner(idx[1]);
    let (x2, y2) = corner(idx[2]);

    // Twice the signed area, exact where the box is small (the only lanes kept).
    let area = sub(mul(sub(x1, x0), sub(y2, y0)), mul(sub(x2, x0), sub(y1, y0)));
    let zero = _mm256_setzero_si256();
    let positive = gt(area, zero);
    let negative = gt(zero, area);
    // Front faces wind clockwise on screen (negative area) unless the transform mirrors.
    let front = if run.mirrors { positive } else { negative };
    let drawn = if run.cull {
        front
    } else {
        or(positive, negative)
    };

    // The box of candidate centres: first_centre_at_or_after(c) = (c + 127) >> 8.
    let centre = |c| _mm256_srai_epi32::<8>(add(c, set1(127)));
    let (min_x, max_x) = (
        _mm256_min_epi32(_mm256_min_epi32(x0, x1), x2),
        _mm256_max_epi32(_mm256_max_epi32(x0, x1), x2),
    );
    let (min_y, max_y) = (
        _mm256_min_epi32(_mm256_min_epi32(y0, y1), y2),
        _mm256_max_epi32(_mm256_max_epi32(y0, y1), y2),
    );
    let (cx0, cx1, cy0, cy1) = (centre(min_x), centre(max_x), centre(min_y), centre(max_y));
    let side = set1(MAX_SIDE as i32 + 1);
    let small = and(gt(side, sub(cx1, cx0)), gt(side, sub(cy1, cy0)));
    let bx0 = _mm256_max_epi32(cx0, zero);
    let by0 = _mm256_max_epi32(cy0, zero);
    let bx1 = _mm256_min_epi32(cx1, set1(grid.width as i32));
    let by1 = _mm256_min_epi32(cy1, set1(grid.height as i32));
    let (columns, rows) = (sub(bx1, bx0), sub(by1, by0));
    let not_empty = and(gt(columns, zero), gt(rows, zero));

    // The corners in an order of positive area (as `small::coverage_mask` takes them).
    let pick = |when, a, b| _mm256_blendv_epi8(b, a, when);
    let (p1x, p1y) = (pick(positive, x1, x2), pick(positive, y1, y2));
    let (p2x, p2y) = (pick(positive, x2, x1), pick(positive, y2, y1));
    let corners = [(x0, y0), (p1x, p1y), (p2x, p2y)];
    let first_x = add(_mm256_slli_epi32::<8>(bx0), set1(128));
    let first_y = add(_mm256_slli_epi32::<8>(by0), set1(128));
    let mut at = [zero; 3];
    let mut step_x = [zero; 3];
    let mut step_y = [zero; 3];
    for k in 0..3 {
        let ((px, py), (qx, qy)) = (corners[k], corners[(k + 1) % 3]);
        let (a, b) = (sub(py, qy), sub(qx, px));
        let g = add(mul(a, sub(first_x, px)), mul(b, sub(first_y, py)));
        // On the edge: inside for a left or a horizontal top edge (a < 0, or a == 0 and
        // b <= 0, is outside): subtract one there (the compares give -1).
        let outside = or(gt(zero, a), andnot(gt(b, zero), eq(a, zero)));
        at[k] = add(g, outside);
        step_x[k] = _mm256_slli_epi32::<8>(a);
        step_y[k] = _mm256_slli_epi32::<8>(b);
    }
    // Only the box's own columns and rows count, of the lanes kept.
    let column_bits = sub(_mm256_sllv_epi32(set1(1), columns), set1(1));
    let row_bits = sub(
        _mm256_sllv_epi32(set1(1), _mm256_slli_epi32::<2>(rows)),
        set1(1),
    );
    let box_bits = and(mul(column_bits, set1(0x1111)), row_bits);
    let taken = and(set1_ok(ok), small);
    let kept = and(and(taken, drawn), not_empty);
    // The candidate centres, bit 4 r + c for column c of row r, in the columns and rows of
    // the widest and tallest kept box (at most 4 each: a small box; a dense mesh's boxes
    // are mostly 1 or 2): a centre is inside when the OR of its three edge values is
    // non-negative. The bits of other centres would be cut by `box_bits` below.
    let widest = horizontal_max(and(columns, kept)).min(MAX_SIDE as i32);
    let tallest = horizontal_max(and(rows, kept)).min(MAX_SIDE as i32);
    let mut mask = zero;
    let mut row = at;
    for r in 0..tallest {
        let mut g = row;
        for c in 0..widest {
            let inside = gt(or(or(g[0], g[1]), g[2]), set1(-1));
            mask = or(mask, and(inside, set1(1 << (4 * r + c))));
            for k in 0..3 {
                g[k] = add(g[k], step_x[k]);
            }
        }
        for k in 0..3 {
            row[k] = add(row[k], step_y[k]);
        }
    }
    let mask = and(and(mask, box_bits), kept);

    // The tile of the first centre, and whether the last one shares it.
    let (tx, ty) = (_mm256_srai_epi32::<6>(bx0), _mm256_srai_epi32::<6>(by0));
    let one = set1(1);
    let one_tile = and(
        eq(tx, _mm256_srai_epi32::<6>(sub(bx1, one))),
        eq(ty, _mm256_srai_epi32::<6>(sub(by1, one))),
    );
    let tile = add(mul(ty, set1(grid.tiles_x as i32)), tx);
    let local = set1(TILE as i32 - 1);
    let cells = or(
        mask,
        or(
            _mm256_slli_epi32::<16>(and(bx0, local)),
            _mm256_slli_epi32::<22>(and(by0, local)),
        ),
    );

    let store = |dst: &mut [u32; LANES], v| {
        // SAFETY: `dst` is eight 32-bit words.
        unsafe { _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v) }
    };
    let store_i = |dst: &mut [i32; LANES], v| {
        // SAFETY: `dst` is eight 32-bit words.
        unsafe { _mm256_storeu_si256(dst.as_mut_ptr() as *mut __m256i, v) }
    };
    let bits = |v| _mm256_movemask_ps(_mm256_castsi256_ps(v)) as u32;
    out.done = bits(taken);
    out.binned = bits(gt(mask, zero));
    out.one_tile = bits(one_tile);
    store(&mut out.mask, mask);
    store(&mut out.cells, cells);
    store(&mut out.tile, tile);
    store_i(&mut out.x0, bx0);
    store_i(&mut out.x1, bx1);
    store_i(&mut out.y0, by0);
    store_i(&mut out.y1, by1);
    out
}

/// Lanes whose bit is set in `ok`, as all-ones lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn set1_ok(ok: u32) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(ok as i32), bits), bits)
}

/// The largest of the eight lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn horizontal_max(v: std::arch::x86_64::__m256i) -> i32 {
    use std::arch::x86_64::*;
    let m = _mm_max_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v));
    let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b01_00_11_10>(m));
    let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b10_11_00_01>(m));
    _mm_cvtsi128_si32(m)
}
