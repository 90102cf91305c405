//! The 4-wide BVH of the top level (instances and analytic shapes): the binary SAH tree of
//! [`super::build`] collapsed into nodes of four children whose boxes are stored
//! structure-of-arrays, so one node visit tests all four boxes with 4-lane SIMD; and the
//! triangle packets, tested eight at a time, that are the leaves of the bottom levels' 8-wide
//! trees ([`super::wide8`], which shares this traversal's stack and slab arithmetic).
//!
//! * **Collapse.** Each 4-wide node takes a binary node's two children and keeps replacing the
//!   interior child of largest surface area by its two children until it has four (Wald,
//!   Benthin and Boulos, *Getting Rid of Packets*, RT 2008, section 3.1; Dammertz, Hanika and
//!   Keller, *Shallow Bounding Volume Hierarchies*, HPG 2008). The binary tree's leaves become
//!   the wide tree's leaves, so the partition (and its SAH quality) is the binary builder's.
//! * **Box test.** The slab test of Williams et al. (*An Efficient and Robust Ray-Box
//!   Intersection Algorithm*, JGT 2005): the near and far planes of each axis are chosen once
//!   per ray from the sign of the inverse direction, so an unused child slot (min = +inf,
//!   max = -inf) can never be hit, and the far distance is enlarged by 1 + 2 gamma(3)
//!   (pbrt-v3 section 3.9.2) as in the binary test, so no box the watertight triangle test
//!   would hit is culled. The inverse direction is IEEE (±inf for a zero component); a lane
//!   is NaN only for an origin on a plane of such an axis, which does not bound the ray
//!   there, and the accumulations skip it (tested exact against rays on box faces).
//! * **Traversal.** Ordered: hit children go on a small fixed stack sorted by entry distance,
//!   the nearest is visited next, and popped entries farther than the closest hit so far are
//!   skipped. Any-hit queries (shadow rays) stop at the first hit.
//! * **Triangle packets.** [`TriPack`] holds eight triangles' vertices SoA; [`WoopRayPack`]
//!   runs the watertight test of Woop, Benthin and Wald (JCGT 2013) on all eight lanes, in
//!   either implementation of [`super::lanes`] (AVX2 or portable). Every lane
//!   performs exactly the floating-point operations of the scalar test
//!   (`accel::WoopRay::triangle`) in the same order, so the results are bit-identical to it
//!   (tested), including the double-precision recomputation of an edge function that is
//!   exactly zero.
//!
//! The box lanes are `glam::Vec4` (SSE2 on x86-64, NEON on aarch64, scalar elsewhere); the
//! triangle lanes are [`super::lanes::Lanes8`] for one packet and [`super::lanes::Lanes16`]
//! for a pair of packets ([`WoopRayPack::closest_pair`], which returns exactly what testing
//! the two one after the other returns), whose AVX2 and AVX-512 forms run only in the builds
//! of the ray queries that `accel::Accel` chooses at run time. No `target-cpu` flag is
//! needed, and no extra dependency.

#[cfg(test)]
use super::lanes::Portable;
use super::lanes::{Lanes, Lanes16, Lanes8};
use super::{gamma, Node};
use glam::{Vec3, Vec4};

mod stack;
pub(super) use stack::{enter_children, pop_nearer, Stack, StackEntry};

/// Marks a child reference as a leaf (the low bits are then the first item).
const LEAF_BIT: u32 = 1 << 31;
/// An unused child slot.
const EMPTY: u32 = u32::MAX;

/// A node of the wide tree: the boxes of up to four children, structure of arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Node4 {
    /// min x, min y, min z, max x, max y, max z; lane k is child k. Unused slots have
    /// min = +inf and max = -inf, which the ordered slab test never hits.
    pub bounds: [Vec4; 6],
    /// Interior: node index. Leaf: `LEAF_BIT | first item`. Unused: `u32::MAX`.
    pub child: [u32; 4],
    /// Leaf: number of items (>= 1). Interior and unused: 0.
    pub count: [u32; 4],
}

impl Node4 {
    pub(super) const UNUSED: Node4 = Node4 {
        bounds: [
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::NEG_INFINITY,
        ],
        child: [EMPTY; 4],
        count: [0; 4],
    };

    pub(super) fn set_box(&mut self, slot: usize, n: &Node) {
        for axis in 0..3 {
            self.bounds[axis][slot] = n.min[axis];
            self.bounds[3 + axis][slot] = n.max[axis];
        }
    }

    /// Child `slot`'s box, if the slot is used.
    pub fn child_box(&self, slot: usize) -> Option<(Vec3, Vec3)> {
        (self.child[slot] != EMPTY).then(|| {
            let b = &self.bounds;
            (
                Vec3::new(b[0][slot], b[1][slot], b[2][slot]),
                Vec3::new(b[3][slot], b[4][slot], b[5][slot]),
            )
        })
    }

    /// What child `slot` is.
    pub fn kind(&self, slot: usize) -> Child {
        match self.child[slot] {
            EMPTY => Child::Unused,
            c if c & LEAF_BIT != 0 => Child::Leaf {
                first: c & !LEAF_BIT,
                count: self.count[slot],
            },
            c => Child::Node(c),
        }
    }
}

/// A decoded child reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Child {
    Unused,
    Node(u32),
    Leaf { first: u32, count: u32 },
}

/// Collapse a binary tree (depth-first nodes as [`super::build`] makes them) into a wide one.
/// `leaf(first, count)` turns a binary leaf's primitive range (into the tree's `order`) into
/// the wide leaf's item range (identity for instances; packet indices for triangles).
/// The root is node 0; an empty binary tree gives an empty wide tree.
pub fn collapse(bin: &[Node], mut leaf: impl FnMut(u32, u32) -> (u32, u32)) -> Vec<Node4> {
    let mut out = Vec::with_capacity(bin.len() / 3 + 1);
    if !bin.is_empty() {
        collapse_node(bin, 0, &mut out, &mut leaf);
    }
    out
}

fn half_area(n: &Node) -> f32 {
    let d = Vec3::from_array(n.max) - Vec3::from_array(n.min);
    let d = d.max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// The binary subtrees (at most `W`) that one wide node over binary node `i` points to: a
/// leaf stands for itself; otherwise the interior subtree of largest surface area is opened
/// until there are `W` or none is left to open (ties: the first, so the tree depends only on
/// its input).
pub(super) fn subtrees<const W: usize>(bin: &[Node], i: usize) -> ([usize; W], usize) {
    let mut kids = [0usize; W];
    if bin[i].is_leaf() {
        kids[0] = i;
        return (kids, 1);
    }
    kids[0] = i + 1;
    kids[1] = bin[i].a as usize;
    let mut n_kids = 2;
    while n_kids < W {
        let mut best: Option<(usize, f32)> = None;
        for (k, &c) in kids[..n_kids].iter().enumerate() {
            if !bin[c].is_leaf() {
                let a = half_area(&bin[c]);
                if best.is_none_or(|(_, ba)| a > ba) {
                    best = Some((k, a));
                }
            }
        }
        let Some((k, _)) = best else { break };
        let c = kids[k];
        kids[k] = c + 1;
        kids[n_kids] = bin[c].a as usize;
        n_kids += 1;
    }
    (kids, n_kids)
}

fn collapse_node(
    bin: &[Node],
    i: usize,
    out: &mut Vec<Node4>,
    leaf: &mut impl FnMut(u32, u32) -> (u32, u32),
) -> u32 {
    // The four (or fewer) binary subtrees this wide node points to.
    let (kids, n_kids) = subtrees::<4>(bin, i);
    let me = out.len();
    out.push(Node4::UNUSED);
    for (slot, &c) in kids[..n_kids].iter().enumerate() {
        let n = bin[c];
        let (child, count) = if n.is_leaf() {
            let (first, count) = leaf(n.a, n.count);
            debug_assert!(first & LEAF_BIT == 0);
            (LEAF_BIT | first, count)
        } else {
            (collapse_node(bin, c, out, leaf), 0)
        };
        let node = &mut out[me];
        node.set_box(slot, &n);
        node.child[slot] = child;
        node.count[slot] = count;
    }
    me as u32
}

/// Per-ray constants of the 4-wide slab test.
#[derive(Clone, Copy, Debug)]
pub struct RayBox4 {
    o: [Vec4; 3],
    inv_d: [Vec4; 3],
    /// Index into `Node4::bounds` of each axis's near plane (min if the inverse direction is
    /// positive, max otherwise); the far plane is the other one.
    near: [usize; 3],
    far: [usize; 3],
}

impl RayBox4 {
    /// From the IEEE inverse direction, as the binary test ([`super::RayBox`]): ±inf for a
    /// zero component, whose near plane the zero's sign chooses (-0 gives -inf, near plane
    /// max).
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> RayBox4 {
        let inv = d.recip().to_array();
        let near: [usize; 3] = std::array::from_fn(|a| if inv[a] >= 0.0 { a } else { a + 3 });
        RayBox4 {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv_d: inv.map(Vec4::splat),
            near,
            far: near.map(|k| if k < 3 { k + 3 } else { k - 3 }),
        }
    }

    /// Entry distances of the four children and the mask (bit k: child k) of those the ray
    /// meets within (0, tmax).
    #[inline(always)]
    pub fn hit(&self, n: &Node4, tmax: f32) -> (u32, Vec4) {
        const GROW: f32 = 1.0 + 2.0 * gamma(3);
        let b = &n.bounds;
        // The planes are read without bounds checks: `new` makes every index below 6, and
        // the checks were a sixth of a node visit's instructions.
        #[inline(always)]
        fn plane(b: &[Vec4; 6], i: usize) -> Vec4 {
            debug_assert!(i < 6);
            // SAFETY: `RayBox4::new` sets `near` and `far` to indices in 0..6 only.
            unsafe { *b.get_unchecked(i) }
        }
        let tx0 = (plane(b, self.near[0]) - self.o[0]) * self.inv_d[0];
        let ty0 = (plane(b, self.near[1]) - self.o[1]) * self.inv_d[1];
        let tz0 = (plane(b, self.near[2]) - self.o[2]) * self.inv_d[2];
        let tx1 = (plane(b, self.far[0]) - self.o[0]) * self.inv_d[0];
        let ty1 = (plane(b, self.far[1]) - self.o[1]) * self.inv_d[1];
        let tz1 = (plane(b, self.far[2]) - self.o[2]) * self.inv_d[2];
        // A lane is NaN only where a zero direction component meets a plane the origin lies
        // on (0 * inf): that axis does not bound the ray, and the accumulators, never NaN,
        // skip it (see the binary test, [`super::RayBox::hit`]).
        let tnear = keep_max(tz0, keep_max(ty0, keep_max(tx0, Vec4::ZERO)));
        let tfar = keep_min(tz1, keep_min(ty1, keep_min(tx1, Vec4::splat(tmax)))) * GROW;
        (tnear.cmple(tfar).bitmask(), tnear)
    }
}

/// Lane by lane, `t` where it is above `acc`, else `acc`: a NaN lane of `t` leaves the
/// accumulator's lane as it is. On x86 this is `maxps t, acc` (glam's `Vec4::max`, SSE2 or
/// scalar `f32::max`, both give `acc` where `t` is NaN); elsewhere (NEON's `vmaxq_f32`
/// gives the NaN) the comparison and select say it explicitly.
#[inline(always)]
fn keep_max(t: Vec4, acc: Vec4) -> Vec4 {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        t.max(acc)
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        keep_max_portable(t, acc)
    }
}

/// Lane by lane, `t` where it is below `acc`, else `acc` (as [`keep_max`]).
#[inline(always)]
fn keep_min(t: Vec4, acc: Vec4) -> Vec4 {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        t.min(acc)
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        keep_min_portable(t, acc)
    }
}

/// [`keep_max`] by comparison and select, for every target (tested equal to it on this one).
#[cfg_attr(any(target_arch = "x86", target_arch = "x86_64"), allow(dead_code))]
#[inline(always)]
fn keep_max_portable(t: Vec4, acc: Vec4) -> Vec4 {
    Vec4::select(t.cmpgt(acc), t, acc)
}

/// [`keep_min`] by comparison and select.
#[cfg_attr(any(target_arch = "x86", target_arch = "x86_64"), allow(dead_code))]
#[inline(always)]
fn keep_min_portable(t: Vec4, acc: Vec4) -> Vec4 {
    Vec4::select(t.cmplt(acc), t, acc)
}

/// Visit the leaves the ray may hit, nearest box first. `leaf(first, count, tmax)` may
/// shrink `tmax` (closest hit) or return true to stop (any hit); subtrees entered beyond
/// `tmax` are skipped. With `ordered` false (any-hit queries) children are not sorted.
#[inline(always)]
pub fn traverse(
    nodes: &[Node4],
    ray: &RayBox4,
    tmax: &mut f32,
    ordered: bool,
    mut leaf: impl FnMut(u32, u32, &mut f32) -> bool,
) {
    if nodes.is_empty() {
        return;
    }
    let mut stack = Stack::new();
    let mut cur = StackEntry {
        child: 0,
        count: 0,
        t: 0.0,
    };
    loop {
        if cur.child & LEAF_BIT != 0 {
            if leaf(cur.child & !LEAF_BIT, cur.count, tmax) {
                return;
            }
        } else {
            let n = &nodes[cur.child as usize];
            let (mask, tnear) = ray.hit(n, *tmax);
            if mask != 0 {
                cur = enter_children(
                    mask,
                    &n.child,
                    &n.count,
                    &tnear.to_array(),
                    ordered,
                    &mut stack,
                );
                continue;
            }
        }
        // The next entry that is still nearer than the closest hit so far.
        match pop_nearer(&mut stack, *tmax) {
            Some(e) => cur = e,
            None => return,
        }
    }
}

/// Triangles per packet: the lanes of one packet test.
///
/// Eight, whatever the machine: the packets (and so the tree) are the same everywhere, and
/// every lane computes the scalar test's numbers, so a render is the same bytes on any x86-64
/// or aarch64 machine. Eight lanes are one AVX2 register (the test is compiled for AVX2 and
/// chosen at run time where the processor has it, see `accel::Accel`), two SSE2 or NEON
/// registers otherwise.
pub const PACK_LANES: usize = 8;
const _: () = assert!(
    PACK_LANES == 8,
    "the packet test is written in eight lanes (lanes.rs)"
);

/// One coordinate of a packet's triangles, a lane each.
type Row = [f32; PACK_LANES];

/// [`PACK_LANES`] triangles, structure of arrays: `v[vertex][axis][lane]`, lane k is
/// triangle k. Unused lanes repeat lane 0 (an empty packet has NaN vertices, which every
/// test rejects).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub struct TriPack {
    pub v: [[Row; 3]; 3],
    /// The caller's index of each lane's triangle (`u32::MAX` for unused lanes).
    pub id: [u32; PACK_LANES],
}

impl TriPack {
    /// Pack up to [`PACK_LANES`] triangles (more are an error of the caller: only the first
    /// ones are taken).
    pub fn new(tris: &[([Vec3; 3], u32)]) -> TriPack {
        let mut p = TriPack {
            v: [[[f32::NAN; PACK_LANES]; 3]; 3],
            id: [u32::MAX; PACK_LANES],
        };
        for lane in 0..PACK_LANES {
            // Unused lanes repeat the first triangle: a duplicate hit has the same t, and
            // ties go to the lowest lane, so it is never reported (NaN lanes would be
            // rejected too, but NaN arithmetic was measurably slower).
            let Some((t, id)) = tris.get(lane).or(tris.first()) else {
                break;
            };
            for (vertex, v) in t.iter().enumerate() {
                for axis in 0..3 {
                    p.v[vertex][axis][lane] = v[axis];
                }
            }
            p.id[lane] = *id;
        }
        p
    }
}

/// The watertight test's per-ray constants: the origin's coordinates in the permuted order
/// (kx, ky, kz) and the shear (Sx, Sy, Sz) (Woop et al. 2013, Fig. 4). The packet's
/// coordinate arrays are indexed by kx, ky, kz, so the permutation costs nothing per
/// triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WoopRayPack {
    k: [usize; 3],
    o: [f32; 3],
    s: [f32; 3],
}

/// A hit inside a packet: lane, distance and the barycentrics of the second and third vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PackHit {
    pub lane: usize,
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

/// What the lane test leaves for the two queries: whether each lane may hit, the second and
/// third edge functions, the unnormalised t and the determinant.
struct LaneResult<V> {
    /// Bit k: lane k passed every test that needs no division.
    ok: u32,
    v: V,
    w: V,
    t: V,
    det: V,
}

impl<V: Lanes> LaneResult<V> {
    /// The hit of lane `lane` at distance `t`, `inv` its 1 / det (barycentrics v / det and
    /// w / det).
    #[inline(always)]
    fn hit(&self, (lane, t, inv): (usize, f32, f32)) -> Option<PackHit> {
        Some(PackHit {
            lane,
            t,
            b1: self.v.to_array()[lane] * inv,
            b2: self.w.to_array()[lane] * inv,
        })
    }
}

/// Where the lane test reads a coordinate row (`v[vertex][axis]`, one value per lane): one
/// packet for eight lanes, two for sixteen.
trait PackRows<V> {
    fn row(&self, vertex: usize, axis: usize) -> V;
}

impl TriPack {
    /// Row `v[vertex][axis]` without bounds checks: the lane test asks only for vertices
    /// 0..3 and the axes of a [`WoopRayPack`], which `WoopRayPack::new` holds below 3 (the
    /// checks were six instructions of every packet test).
    #[inline(always)]
    fn row_unchecked(&self, vertex: usize, axis: usize) -> &Row {
        debug_assert!(vertex < 3 && axis < 3);
        // SAFETY: both indices are below 3 (the callers' invariant above).
        unsafe { self.v.get_unchecked(vertex).get_unchecked(axis) }
    }
}

impl<V: Lanes8> PackRows<V> for &TriPack {
    #[inline(always)]
    fn row(&self, vertex: usize, axis: usize) -> V {
        V::from_array(self.row_unchecked(vertex, axis))
    }
}

impl<V: Lanes16> PackRows<V> for (&TriPack, &TriPack) {
    #[inline(always)]
    fn row(&self, vertex: usize, axis: usize) -> V {
        V::load2(
            self.0.row_unchecked(vertex, axis),
            self.1.row_unchecked(vertex, axis),
        )
    }
}

impl WoopRayPack {
    /// From the scalar test's origin, axes `k = [kx, ky, kz]` and shear `[Sx, Sy, Sz]`.
    pub fn new(o: Vec3, k: [usize; 3], shear: [f32; 3]) -> WoopRayPack {
        WoopRayPack {
            k: k.map(|a| a.min(2)),
            o: k.map(|a| o[a.min(2)]),
            s: shear,
        }
    }

    /// [`WoopRayPack::new`] from the origin already in the order (kx, ky, kz), as the
    /// scalar ray's constants make it (without indexing the origin by run-time axes).
    #[inline(always)]
    pub fn permuted(k: [usize; 3], o_k: [f32; 3], shear: [f32; 3]) -> WoopRayPack {
        WoopRayPack {
            k: k.map(|a| a.min(2)),
            o: o_k,
            s: shear,
        }
    }

    /// The lane test: edge functions, the unnormalised t (u az + v bz + w cz), the
    /// determinant u+v+w, and the mask of lanes that may hit in (0, tmax), in the lanes `V`
    /// (any implementation of [`super::lanes`]: the same numbers).
    ///
    /// Per vertex: x = (v[kx] - o[kx]) - Sx (v[kz] - o[kz]), y likewise, z = Sz (v[kz] -
    /// o[kz]). The scalar test computes the same numbers as dot products with rows that
    /// have one or two non-zero entries (the other terms are exact zeros), so both give the
    /// same values.
    #[inline(always)]
    fn lanes<V: Lanes>(&self, p: impl PackRows<V>, tmax: f32) -> LaneResult<V> {
        // Splats written out: `array::map` was not always inlined into the SIMD builds.
        let [ox, oy, oz] = [
            V::splat(self.o[0]),
            V::splat(self.o[1]),
            V::splat(self.o[2]),
        ];
        let [sx, sy, sz] = [
            V::splat(self.s[0]),
            V::splat(self.s[1]),
            V::splat(self.s[2]),
        ];
        // (A closure here would not be inlined into the SIMD builds, and their intrinsics
        // would then be calls.)
        #[inline(always)]
        fn vertex<V: Lanes>(
            p: &impl PackRows<V>,
            vtx: usize,
            k: [usize; 3],
            o: [V; 3],
            s: [V; 3],
        ) -> [V; 3] {
            let z = p.row(vtx, k[2]).sub(o[2]);
            [
                p.row(vtx, k[0]).sub(o[0]).sub(s[0].mul(z)),
                p.row(vtx, k[1]).sub(o[1]).sub(s[1].mul(z)),
                s[2].mul(z),
            ]
        }
        let (o, s) = ([ox, oy, oz], [sx, sy, sz]);
        let [ax, ay, az] = vertex(&p, 0, self.k, o, s);
        let [bx, by, bz] = vertex(&p, 1, self.k, o, s);
        let [cx, cy, cz] = vertex(&p, 2, self.k, o, s);
        let mut u = cx.mul(by).sub(cy.mul(bx));
        let mut v = ax.mul(cy).sub(ay.mul(cx));
        let mut w = bx.mul(ay).sub(by.mul(ax));
        let zero = V::splat(0.0);
        let any_zero = V::bits(V::or(V::or(u.eq(zero), v.eq(zero)), w.eq(zero)));
        if any_zero != 0 {
            // Rare (a ray through an edge or vertex): redo those lanes in double precision,
            // where the products of f32 values are exact (section 4 of the paper).
            let [ax, ay, bx, by, cx, cy] = [ax, ay, bx, by, cx, cy].map(V::to_array);
            let (mut ua, mut va, mut wa) = (u.to_array(), v.to_array(), w.to_array());
            let mut m = any_zero;
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let (ax, ay, bx, by, cx, cy) = (
                    ax[k] as f64,
                    ay[k] as f64,
                    bx[k] as f64,
                    by[k] as f64,
                    cx[k] as f64,
                    cy[k] as f64,
                );
                ua[k] = (cx * by - cy * bx) as f32;
                va[k] = (ax * cy - ay * cx) as f32;
                wa[k] = (bx * ay - by * ax) as f32;
            }
            (u, v, w) = (V::from_array(&ua), V::from_array(&va), V::from_array(&wa));
        }
        // Edge functions of mixed signs miss: some below zero (their minimum is) and some
        // above (their maximum is), four operations fewer than asking each one's sign.
        // The two forms differ only where an edge function is NaN, and there det is NaN
        // too, so the finiteness test below rejects the lane either way.
        let mixed = V::and(u.min(v).min(w).lt(zero), u.max(v).max(w).gt(zero));
        let det = u.add(v).add(w);
        let t = u.mul(az).add(v.mul(bz)).add(w.mul(cz));
        let tmax_det = V::splat(tmax).mul(det);
        // det > 0: 0 < t <= tmax det; det < 0: tmax det <= t < 0 (the scalar test's
        // rejections). Both are 0 < t' <= tmax det' with t and tmax det negated where det
        // is negative (its sign bit flipped: exact, so the order is kept), five operations
        // fewer than testing the two cases; neither form holds where det is zero (t' > 0
        // and t' <= 0, or a NaN bound for an infinite tmax), and a NaN det fails
        // `finite`. det finite: det - det is 0 only for a finite det.
        let (t_signed, bound) = (t.xor_sign(det), tmax_det.xor_sign(det));
        let in_range = V::and(t_signed.gt(zero), t_signed.le(bound));
        let finite = det.sub(det).eq(zero);
        let ok = V::and(V::and_not(mixed, finite), in_range);
        LaneResult {
            ok: V::bits(ok),
            v,
            w,
            t,
            det,
        }
    }

    /// The nearest hit among the packet's triangles in (0, tmax); ties go to the lowest
    /// lane (as the scalar loop over the same triangles would choose).
    #[inline(always)]
    pub fn closest<V: Lanes8>(&self, p: &TriPack, tmax: f32) -> Option<PackHit> {
        let r = self.lanes::<V>(p, tmax);
        if r.ok == 0 {
            return None;
        }
        let (ts, dets) = (r.t.to_array(), r.det.to_array());
        let mut best = None;
        nearest_lane(r.ok, &ts, &dets, tmax, &mut best);
        r.hit(best?)
    }

    /// The hit that `closest(a, tmax)` and then `closest(b, t)` (t the first one's
    /// distance, if it found one) return, from one sixteen-lane test: lane k < 8 is `a`'s
    /// lane k, lane k >= 8 `b`'s lane k - 8.
    ///
    /// Bit for bit the same: the second packet's lanes must also pass the lane test's
    /// undivided range check against the first packet's hit distance, which is what testing
    /// `b` with that distance as tmax would have checked (every other check is the same).
    /// A lane could only fail it with a divided t below that distance by a rounding
    /// difference of an ulp; searches (3 million rays aimed at edges shared across the
    /// packets, 200 000 random values) found none, but the check keeps the equality from
    /// resting on that.
    #[inline(always)]
    pub fn closest_pair<V: Lanes16>(&self, a: &TriPack, b: &TriPack, tmax: f32) -> Option<PackHit> {
        let r = self.lanes::<V>((a, b), tmax);
        if r.ok == 0 {
            return None;
        }
        let (ts, dets) = (r.t.to_array(), r.det.to_array());
        let mut best = None;
        nearest_lane(r.ok & 0xff, &ts, &dets, tmax, &mut best);
        let mut second = r.ok >> 8 << 8;
        if let Some((_, t_first, _)) = best {
            // The lane test's range check with tmax = t_first: 0 < t <= tmax det for
            // det > 0, tmax det <= t < 0 for det < 0 (the signs passed already).
            let mut m = second;
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let bound = t_first * dets[k];
                let inside = if dets[k] > 0.0 {
                    ts[k] <= bound
                } else {
                    ts[k] >= bound
                };
                if !inside {
                    second &= !(1 << k);
                }
            }
        }
        nearest_lane(second, &ts, &dets, tmax, &mut best);
        r.hit(best?)
    }

    /// True if any of the packet's triangles is hit in (0, tmax).
    #[inline(always)]
    pub fn any<V: Lanes8>(&self, p: &TriPack, tmax: f32) -> bool {
        let r = self.lanes::<V>(p, tmax);
        r.ok != 0 && any_lane(r.ok, &r.t.to_array(), &r.det.to_array(), tmax)
    }

    /// True if any triangle of either packet is hit in (0, tmax): `any(a) || any(b)`.
    #[inline(always)]
    pub fn any_pair<V: Lanes16>(&self, a: &TriPack, b: &TriPack, tmax: f32) -> bool {
        let r = self.lanes::<V>((a, b), tmax);
        r.ok != 0 && any_lane(r.ok, &r.t.to_array(), &r.det.to_array(), tmax)
    }
}

/// Among the lanes of `mask`, in increasing order, the one with the smallest t = t / det in
/// (0, tmax) that is also nearer than `best` (lane, t, 1 / det): ties keep the earlier lane.
#[inline(always)]
fn nearest_lane(
    mask: u32,
    ts: &[f32],
    dets: &[f32],
    tmax: f32,
    best: &mut Option<(usize, f32, f32)>,
) {
    let mut m = mask;
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let inv = 1.0 / dets[k];
        let t = ts[k] * inv;
        if t > 0.0 && t < tmax && best.is_none_or(|b| t < b.1) {
            *best = Some((k, t, inv));
        }
    }
}

/// Whether a lane of `mask` has t / det in (0, tmax).
#[inline(always)]
fn any_lane(mask: u32, ts: &[f32], dets: &[f32], tmax: f32) -> bool {
    let mut m = mask;
    while m != 0 {
        let k = m.trailing_zeros() as usize;
        m &= m - 1;
        let t = ts[k] * (1.0 / dets[k]);
        if t > 0.0 && t < tmax {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests;
