//! A bounding volume hierarchy over anything with a box: binned SAH build, flat node array.
//!
//! The same builder makes the per-mesh bottom level (triangles) and the top level (instances
//! and analytic shapes). Nodes are stored depth first: an interior node's left child follows
//! it, its right child index is stored. The build is multi-threaded (`rayon::join` on nodes
//! above `PAR_THRESHOLD` primitives) and deterministic: the partition of each node depends
//! only on the primitives, so the tree is the same bytes for any thread count.
//!
//! Rays do not traverse this binary tree: [`wide::collapse`] turns it into the 4-wide top
//! level and [`wide8::collapse`] into the 8-wide bottom levels, with SIMD box tests and
//! 8-triangle packets, that `accel` uses; [`Leaves`] lets the SAH cost a leaf by packets
//! rather than by triangles.

pub mod lanes;
pub mod wide;
pub mod wide8;

use glam::{BVec3A, Vec3, Vec3A};

/// Binned SAH with this many bins per axis (Wald 2007 found 8-32 as good as a full sweep).
const BINS: usize = 16;
/// Leaves of [`build`] never hold more than this many primitives.
pub const MAX_LEAF: usize = 4;
/// Nodes with more primitives than this build their two children in parallel.
const PAR_THRESHOLD: usize = 4096;
/// Trees of at most this many triangles take [`Leaves::PACKET_PAIRS`].
pub const SMALL_TREE: usize = 64;
/// SAH cost of one traversal step relative to one primitive test.
const TRAVERSAL_COST: f32 = 1.0;

/// One node: 32 bytes, two per cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Node {
    pub min: [f32; 3],
    /// Leaf: index of the first primitive. Interior: index of the right child.
    pub a: u32,
    pub max: [f32; 3],
    /// Leaf: number of primitives (>= 1). Interior: 0.
    pub count: u32,
}

impl Node {
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A primitive as the builder sees it.
#[derive(Clone, Copy, Debug)]
pub struct PrimRef {
    // SIMD lanes: the binning loop's min/max are most of a big build.
    pub min: Vec3A,
    pub max: Vec3A,
    pub centroid: Vec3A,
    /// The caller's index of the primitive.
    pub id: u32,
}

impl PrimRef {
    /// A reference from a box, or None if the box is not finite (NaN or infinite
    /// coordinates): such primitives are left out of the tree rather than poisoning it.
    pub fn new(min: Vec3, max: Vec3, id: u32) -> Option<PrimRef> {
        if !(min.is_finite() && max.is_finite()) || min.cmpgt(max).any() {
            return None;
        }
        let (min, max) = (Vec3A::from(min), Vec3A::from(max));
        Some(PrimRef {
            min,
            max,
            centroid: 0.5 * (min + max),
            id,
        })
    }
}

#[derive(Clone, Copy)]
struct Aabb {
    min: Vec3A,
    max: Vec3A,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: Vec3A::splat(f32::INFINITY),
        max: Vec3A::splat(f32::NEG_INFINITY),
    };
    #[inline]
    fn grow(&mut self, min: Vec3A, max: Vec3A) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }
    #[inline]
    fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// How leaves are costed and sized: a leaf of n primitives costs ceil(n / lanes) tests
/// (primitives tested `lanes` at a time) and holds at most `max` primitives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Leaves {
    pub lanes: usize,
    pub max: usize,
}

impl Leaves {
    /// One primitive per test (instances, analytic shapes), up to [`MAX_LEAF`] per leaf.
    pub const SINGLE: Leaves = Leaves {
        lanes: 1,
        max: MAX_LEAF,
    };
    /// Triangles tested [`wide::PACK_LANES`] at a time ([`wide::TriPack`]), one packet per
    /// leaf: a full packet costs what one triangle does, so the SAH should not split it,
    /// and one-packet leaves have the tightest boxes (the 36 754-triangle teapot scene in
    /// the 8-wide tree: 5 % fewer instructions a closest hit and 17 % fewer an any hit than
    /// two-packet leaves).
    pub const PACKETS: Leaves = Leaves {
        lanes: wide::PACK_LANES,
        max: wide::PACK_LANES,
    };
    /// [`Leaves::PACKETS`] with up to two packets per leaf, for trees of at most
    /// [`SMALL_TREE`] triangles: in a small tree most rays enter most leaves whatever their
    /// size (the Cornell box's walls each span the room), so fewer, fuller leaves save
    /// visits.
    pub const PACKET_PAIRS: Leaves = Leaves {
        lanes: wide::PACK_LANES,
        max: 2 * wide::PACK_LANES,
    };

    #[inline]
    fn cost(&self, n: usize) -> f32 {
        n.div_ceil(self.lanes) as f32
    }
}

/// The built tree: nodes, and the primitive ids in leaf order (leaf `a..a+count` indexes it).
pub struct Bvh {
    pub nodes: Vec<Node>,
    pub order: Vec<u32>,
}

/// Build a tree over `refs` with [`Leaves::SINGLE`]. An empty input gives an empty tree.
pub fn build(refs: Vec<PrimRef>) -> Bvh {
    build_with(refs, Leaves::SINGLE)
}

/// Build a tree over `refs` whose leaves are costed and sized by `leaves`.
pub fn build_with(mut refs: Vec<PrimRef>, leaves: Leaves) -> Bvh {
    if refs.is_empty() {
        return Bvh {
            nodes: Vec::new(),
            order: Vec::new(),
        };
    }
    let leaves = Leaves {
        lanes: leaves.lanes.max(1),
        max: leaves.max.max(1),
    };
    let nodes = build_par(&mut refs, 0, leaves);
    Bvh {
        nodes,
        order: refs.iter().map(|r| r.id).collect(),
    }
}

fn bounds_of(refs: &[PrimRef]) -> (Aabb, Aabb) {
    let mut b = Aabb::EMPTY;
    let mut c = Aabb::EMPTY;
    for r in refs {
        b.grow(r.min, r.max);
        c.grow(r.centroid, r.centroid);
    }
    (b, c)
}

fn leaf(b: &Aabb, first: u32, count: usize) -> Node {
    Node {
        min: b.min.to_array(),
        a: first,
        max: b.max.to_array(),
        count: count as u32,
    }
}

/// Decide how to split `refs` (whose bounds are `b`, centroid bounds `c`): Some(number of
/// primitives going left, after partitioning `refs` in place), or None for a leaf.
fn split(refs: &mut [PrimRef], b: &Aabb, c: &Aabb, leaves: Leaves) -> Option<usize> {
    let n = refs.len();
    if n <= 1 {
        return None;
    }
    let extent = c.max - c.min;
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bins left of the plane)
                                                      // Bin all three axes in one pass over the primitives (memory traffic, not arithmetic,
                                                      // bounds a big build).
    let active: [bool; 3] = std::array::from_fn(|a| extent[a] > 0.0);
    let ks: [f32; 3] = std::array::from_fn(|a| {
        if active[a] {
            BINS as f32 / extent[a]
        } else {
            0.0
        }
    });
    let lo = c.min;
    let mut all_bins = [[(Aabb::EMPTY, 0usize); BINS]; 3];
    for r in refs.iter() {
        for axis in 0..3 {
            if active[axis] {
                let i = (((r.centroid[axis] - lo[axis]) * ks[axis]) as usize).min(BINS - 1);
                all_bins[axis][i].0.grow(r.min, r.max);
                all_bins[axis][i].1 += 1;
            }
        }
    }
    for axis in 0..3 {
        if !active[axis] {
            continue;
        }
        let bins = &all_bins[axis];
        // Sweep from the right to get suffix areas and counts, then from the left.
        let mut right_area = [0f32; BINS];
        let mut right_count = [0usize; BINS];
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for i in (1..BINS).rev() {
            acc.grow(bins[i].0.min, bins[i].0.max);
            cnt += bins[i].1;
            right_area[i] = acc.half_area();
            right_count[i] = cnt;
        }
        let mut acc = Aabb::EMPTY;
        let mut cnt = 0;
        for i in 0..BINS - 1 {
            acc.grow(bins[i].0.min, bins[i].0.max);
            cnt += bins[i].1;
            let rc = right_count[i + 1];
            if cnt == 0 || rc == 0 {
                continue;
            }
            let cost = acc.half_area() * leaves.cost(cnt) + right_area[i + 1] * leaves.cost(rc);
            if best.is_none() || matches!(best, Some((bc, _, _)) if cost < bc) {
                best = Some((cost, axis, i + 1));
            }
        }
    }
    let parent_area = b.half_area();
    match best {
        Some((cost, axis, bins_left)) => {
            let split_cost = if parent_area > 0.0 {
                TRAVERSAL_COST + cost / parent_area
            } else {
                f32::INFINITY
            };
            if n <= leaves.max && split_cost >= leaves.cost(n) {
                return None;
            }
            let lo = c.min[axis];
            let k = BINS as f32 / extent[axis];
            let mid = partition(refs, |r| {
                ((((r.centroid[axis] - lo) * k) as usize).min(BINS - 1)) < bins_left
            });
            if mid == 0 || mid == n {
                Some(median(refs))
            } else {
                Some(mid)
            }
        }
        // All centroids coincide: no plane separates them. Keep small sets as a leaf and
        // halve big ones by index so the tree stays balanced.
        None if n <= leaves.max => None,
        None => Some(median(refs)),
    }
}

fn median(refs: &[PrimRef]) -> usize {
    refs.len() / 2
}

/// Stable-enough in-place partition (Hoare style); deterministic for a given input.
fn partition(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let mut i = 0;
    let mut j = refs.len();
    while i < j {
        if left(&refs[i]) {
            i += 1;
        } else {
            j -= 1;
            refs.swap(i, j);
        }
    }
    i
}

/// Parallel top of the build: each child subtree comes back as its own node vector with
/// local indices and is spliced in after the parent.
fn build_par(refs: &mut [PrimRef], base: u32, leaves: Leaves) -> Vec<Node> {
    let (b, c) = bounds_of(refs);
    if refs.len() <= PAR_THRESHOLD {
        let mut nodes = Vec::with_capacity(2 * refs.len() / leaves.max + 1);
        build_seq(refs, base, &b, &c, &mut nodes, leaves);
        return nodes;
    }
    let Some(mid) = split(refs, &b, &c, leaves) else {
        return vec![leaf(&b, base, refs.len())];
    };
    let (l, r) = refs.split_at_mut(mid);
    let (left, right) = rayon::join(
        || build_par(l, base, leaves),
        || build_par(r, base + mid as u32, leaves),
    );
    let mut nodes = Vec::with_capacity(1 + left.len() + right.len());
    nodes.push(Node {
        min: b.min.to_array(),
        a: 1 + left.len() as u32,
        max: b.max.to_array(),
        count: 0,
    });
    let shift = |sub: Vec<Node>, by: u32, nodes: &mut Vec<Node>| {
        for mut n in sub {
            if !n.is_leaf() {
                n.a += by;
            }
            nodes.push(n);
        }
    };
    let left_len = left.len() as u32;
    shift(left, 1, &mut nodes);
    shift(right, 1 + left_len, &mut nodes);
    nodes
}

fn build_seq(
    refs: &mut [PrimRef],
    base: u32,
    b: &Aabb,
    c: &Aabb,
    nodes: &mut Vec<Node>,
    leaves: Leaves,
) {
    let Some(mid) = split(refs, b, c, leaves) else {
        nodes.push(leaf(b, base, refs.len()));
        return;
    };
    let me = nodes.len();
    nodes.push(Node {
        min: b.min.to_array(),
        a: 0,
        max: b.max.to_array(),
        count: 0,
    });
    let (l, r) = refs.split_at_mut(mid);
    let (lb, lc) = bounds_of(l);
    build_seq(l, base, &lb, &lc, nodes, leaves);
    nodes[me].a = nodes.len() as u32;
    let (rb, rc) = bounds_of(r);
    build_seq(r, base + mid as u32, &rb, &rc, nodes, leaves);
}

/// Ray data precomputed once per ray for the slab test (SSE lanes via `Vec3A`).
#[derive(Clone, Copy, Debug)]
pub struct RayBox {
    pub o: Vec3A,
    /// The IEEE inverse direction: ±inf for a zero component, by the sign of the zero.
    pub inv_d: Vec3A,
    /// Lanes whose inverse direction is negative: their near plane is the box's max.
    pub negative: BVec3A,
}

impl RayBox {
    #[inline]
    pub fn new(o: Vec3, d: Vec3) -> RayBox {
        let inv_d = Vec3A::from(d.recip());
        RayBox {
            o: Vec3A::from(o),
            inv_d,
            negative: inv_d.cmplt(Vec3A::ZERO),
        }
    }

    /// Entry distance into the node's box if the ray meets it within (0, tmax).
    ///
    /// Each axis's near and far planes are chosen by the inverse direction's sign (Williams
    /// et al., JGT 2005). A zero direction component gives ±inf at both planes for an
    /// origin outside the slab, which culls the box, and NaN (0 * inf) at a plane the
    /// origin lies on: the axis does not bound the ray there, and the accumulations below
    /// ([`keep_max`], [`keep_min`]) skip a NaN lane, so the box is kept and entered where
    /// the other axes say, exactly.
    ///
    /// The far distance is enlarged by 1 + 2 gamma(3) (pbrt-v3, section 3.9.2) so that
    /// rounding never culls a box the ray really touches: the triangle test is watertight,
    /// and a too-eager box test would punch the holes back in.
    #[inline(always)]
    pub fn hit(&self, n: &Node, tmax: f32) -> Option<f32> {
        const GROW: f32 = 1.0 + 2.0 * gamma(3);
        let (min, max) = (Vec3A::from_array(n.min), Vec3A::from_array(n.max));
        let near = ((Vec3A::select(self.negative, max, min) - self.o) * self.inv_d).to_array();
        let far = ((Vec3A::select(self.negative, min, max) - self.o) * self.inv_d).to_array();
        let tnear = near.iter().fold(0.0, |acc, &t| keep_max(t, acc));
        let tfar = far.iter().fold(tmax, |acc, &t| keep_min(t, acc)) * GROW;
        if tnear <= tfar {
            Some(tnear)
        } else {
            None
        }
    }
}

/// `t` where it is above `acc`, else `acc`: a NaN `t` leaves the accumulator as it is. The
/// scalar form of what the SIMD slab tests do with `maxps`-like lanes (which give their
/// second operand where either is NaN) and the accumulator second.
#[inline(always)]
pub fn keep_max(t: f32, acc: f32) -> f32 {
    if t > acc {
        t
    } else {
        acc
    }
}

/// `t` where it is below `acc`, else `acc`: a NaN `t` leaves the accumulator as it is.
#[inline(always)]
pub fn keep_min(t: f32, acc: f32) -> f32 {
    if t < acc {
        t
    } else {
        acc
    }
}

/// pbrt's gamma(n) = n eps / (1 - n eps), eps = 2^-24 (half an ulp).
pub const fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5;
    (n as f32 * e) / (1.0 - n as f32 * e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs(n: u32) -> Vec<PrimRef> {
        (0..n)
            .map(|i| {
                let x = (i as f32 * 0.37).sin() * 10.0;
                let y = (i as f32 * 0.11).cos() * 10.0;
                let p = Vec3::new(x, y, i as f32 * 0.01);
                PrimRef::new(p - 0.05, p + 0.05, i).unwrap()
            })
            .collect()
    }

    fn check(nodes: &[Node], i: usize, order: &[u32], seen: &mut Vec<u32>) -> (Vec3, Vec3) {
        let n = nodes[i];
        if n.is_leaf() {
            seen.extend_from_slice(&order[n.a as usize..(n.a + n.count) as usize]);
            return (Vec3::from_array(n.min), Vec3::from_array(n.max));
        }
        for c in [i + 1, n.a as usize] {
            let (lo, hi) = check(nodes, c, order, seen);
            assert!(lo.cmpge(Vec3::from_array(n.min)).all());
            assert!(hi.cmple(Vec3::from_array(n.max)).all());
        }
        (Vec3::from_array(n.min), Vec3::from_array(n.max))
    }

    #[test]
    fn every_primitive_once_and_boxes_nest() {
        for n in [1, 2, 3, 7, 100, 10_000] {
            let bvh = build(refs(n));
            let mut seen = Vec::new();
            check(&bvh.nodes, 0, &bvh.order, &mut seen);
            seen.sort();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
        }
    }

    #[test]
    fn packet_leaves_hold_at_most_their_maximum() {
        for n in [1, 5, 9, 100, 10_000] {
            let bvh = build_with(refs(n), Leaves::PACKETS);
            let mut seen = Vec::new();
            check(&bvh.nodes, 0, &bvh.order, &mut seen);
            seen.sort();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
            for node in bvh.nodes.iter().filter(|n| n.is_leaf()) {
                assert!(node.count as usize <= Leaves::PACKETS.max);
            }
        }
    }

    /// The box of every node, interior or leaf, is exactly the union of its primitives'
    /// boxes: neither loose (slower rays) nor short (missed hits).
    fn tight(nodes: &[Node], i: usize, order: &[u32], prims: &[PrimRef]) -> (Vec3, Vec3) {
        let n = nodes[i];
        let (lo, hi) = if n.is_leaf() {
            order[n.a as usize..(n.a + n.count) as usize].iter().fold(
                (Vec3::INFINITY, Vec3::NEG_INFINITY),
                |(lo, hi), &id| {
                    let r = &prims[id as usize];
                    (lo.min(r.min.into()), hi.max(r.max.into()))
                },
            )
        } else {
            let (a, b) = tight(nodes, i + 1, order, prims);
            let (c, d) = tight(nodes, n.a as usize, order, prims);
            (a.min(c), b.max(d))
        };
        assert_eq!((lo.to_array(), hi.to_array()), (n.min, n.max), "node {i}");
        (lo, hi)
    }

    #[test]
    fn every_box_is_the_union_of_its_primitives() {
        // 10 000 is above PAR_THRESHOLD: both the parallel and the sequential build.
        for n in [2, 7, 100, 10_000] {
            for leaves in [Leaves::SINGLE, Leaves::PACKETS] {
                let bvh = build_with(refs(n), leaves);
                tight(&bvh.nodes, 0, &bvh.order, &refs(n));
            }
        }
    }

    #[test]
    fn identical_centroids_still_terminate() {
        let r: Vec<PrimRef> = (0..1000)
            .map(|i| PrimRef::new(Vec3::ZERO, Vec3::ONE, i).unwrap())
            .collect();
        let bvh = build(r);
        let mut seen = Vec::new();
        check(&bvh.nodes, 0, &bvh.order, &mut seen);
        assert_eq!(seen.len(), 1000);
    }

    #[test]
    fn build_is_the_same_for_any_thread_count() {
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| build(refs(20_000)));
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| build(refs(20_000)));
        assert_eq!(one.nodes, two.nodes);
        assert_eq!(one.order, two.order);
    }

    #[test]
    fn nan_boxes_are_refused() {
        assert!(PrimRef::new(Vec3::splat(f32::NAN), Vec3::ONE, 0).is_none());
        assert!(build(Vec::new()).nodes.is_empty());
    }
}
