//! The 8-wide tree of the bottom levels (the triangle trees): the binary SAH tree of
//! [`super::build`] collapsed into nodes of up to eight children, whose boxes one pass of
//! eight-lane arithmetic tests ([`super::lanes::Lanes8`]: one AVX2 register in the ray
//! queries' AVX2 build, two SSE2 or NEON registers otherwise).
//!
//! * **Collapse.** As [`super::wide::collapse`], opening the interior child of largest surface
//!   area until there are eight; the binary tree's leaves stay the leaves.
//! * **Box test.** The 4-wide test's arithmetic lane for lane (the same near and far planes
//!   chosen from the inverse direction's sign, the same IEEE operations in the same order and
//!   the same 1 + 2 gamma(3) enlargement), so a child is entered exactly where the 4-wide and
//!   the binary tests enter it, at the same distance (tested). Unused slots have min = +inf
//!   and max = -inf, which the ordered test never hits.
//! * **Traversal.** Ordered as the 4-wide one: hit children sorted by entry distance on a
//!   fixed stack, nearest first, entries beyond the closest hit skipped; any-hit queries do not
//!   sort and stop at the first hit.
//!
//! A node visit costs about what a 4-wide one does (one 8-lane pass instead of one 4-lane
//! pass), and the tree has fewer levels, so a ray visits fewer nodes: in the 36 754-triangle
//! teapot scene a closest hit costs 740 instructions against 782 in the 4-wide tree of the
//! same leaves (docs/trace.md).

use super::lanes::Lanes8;
use super::wide::{enter_children, pop_nearer, subtrees, Stack, StackEntry};
use super::{gamma, Node};
use glam::Vec3;

/// Children per node.
pub const WIDTH: usize = 8;
/// Marks a child reference as a leaf (the low bits are then the first item).
const LEAF_BIT: u32 = 1 << 31;
/// An unused child slot.
const EMPTY: u32 = u32::MAX;

/// A node of the 8-wide tree: the boxes of up to eight children, structure of arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Node8 {
    /// min x, min y, min z, max x, max y, max z; lane k is child k. Unused slots have
    /// min = +inf and max = -inf.
    pub bounds: [[f32; WIDTH]; 6],
    /// Interior: node index. Leaf: `LEAF_BIT | first item`. Unused: `u32::MAX`.
    pub child: [u32; WIDTH],
    /// Leaf: number of items (>= 1). Interior and unused: 0.
    pub count: [u32; WIDTH],
}

impl Node8 {
    const UNUSED: Node8 = Node8 {
        bounds: [
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
        ],
        child: [EMPTY; WIDTH],
        count: [0; WIDTH],
    };

    fn set_box(&mut self, slot: usize, n: &Node) {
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
    pub fn kind(&self, slot: usize) -> super::wide::Child {
        use super::wide::Child;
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

/// Collapse a binary tree (depth-first nodes as [`super::build`] makes them) into an 8-wide
/// one; `leaf(first, count)` maps a binary leaf's primitive range to the wide leaf's item
/// range, as in [`super::wide::collapse`]. The root is node 0; an empty binary tree gives an
/// empty wide tree.
pub fn collapse(bin: &[Node], mut leaf: impl FnMut(u32, u32) -> (u32, u32)) -> Vec<Node8> {
    let mut out = Vec::with_capacity(bin.len() / 7 + 1);
    if !bin.is_empty() {
        collapse_node(bin, 0, &mut out, &mut leaf);
    }
    out
}

fn collapse_node(
    bin: &[Node],
    i: usize,
    out: &mut Vec<Node8>,
    leaf: &mut impl FnMut(u32, u32) -> (u32, u32),
) -> u32 {
    let (kids, n_kids) = subtrees::<WIDTH>(bin, i);
    let me = out.len();
    out.push(Node8::UNUSED);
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

/// Per-ray constants of the 8-wide slab test: the origin, the IEEE inverse direction (±inf
/// for a zero component, as in the 4-wide and binary tests) and each axis's near and far
/// plane (rows of [`Node8::bounds`]).
#[derive(Clone, Copy, Debug)]
pub struct RayBox8 {
    o: [f32; 3],
    inv_d: [f32; 3],
    near: [usize; 3],
    far: [usize; 3],
}

impl RayBox8 {
    #[inline(always)]
    pub fn new(o: Vec3, d: Vec3) -> RayBox8 {
        let inv = d.recip().to_array();
        let near: [usize; 3] = std::array::from_fn(|a| if inv[a] >= 0.0 { a } else { a + 3 });
        RayBox8 {
            o: o.to_array(),
            inv_d: inv,
            near,
            far: near.map(|k| if k < 3 { k + 3 } else { k - 3 }),
        }
    }

    /// Entry distances of the eight children and the mask (bit k: child k) of those the ray
    /// meets within (0, tmax), in the lanes `V`: the 4-wide test's operations lane for lane.
    #[inline(always)]
    pub fn hit<V: Lanes8>(&self, n: &Node8, tmax: f32) -> (u32, [f32; WIDTH]) {
        const GROW: f32 = 1.0 + 2.0 * gamma(3);
        #[inline(always)]
        fn plane<V: Lanes8>(b: &[[f32; WIDTH]; 6], i: usize) -> V {
            debug_assert!(i < 6);
            // SAFETY: `RayBox8::new` sets `near` and `far` to indices in 0..6 only.
            V::from_array(unsafe { b.get_unchecked(i) })
        }
        let b = &n.bounds;
        let (ox, oy, oz) = (
            V::splat(self.o[0]),
            V::splat(self.o[1]),
            V::splat(self.o[2]),
        );
        let (ix, iy, iz) = (
            V::splat(self.inv_d[0]),
            V::splat(self.inv_d[1]),
            V::splat(self.inv_d[2]),
        );
        let tx0 = plane::<V>(b, self.near[0]).sub(ox).mul(ix);
        let ty0 = plane::<V>(b, self.near[1]).sub(oy).mul(iy);
        let tz0 = plane::<V>(b, self.near[2]).sub(oz).mul(iz);
        let tx1 = plane::<V>(b, self.far[0]).sub(ox).mul(ix);
        let ty1 = plane::<V>(b, self.far[1]).sub(oy).mul(iy);
        let tz1 = plane::<V>(b, self.far[2]).sub(oz).mul(iz);
        // The accumulator second: every `Lanes` gives `o` where only `self` is NaN, so a NaN
        // lane (an axis that does not bound the ray, see `super::RayBox::hit`) is skipped.
        let tnear = tz0.max(ty0.max(tx0.max(V::splat(0.0))));
        let tfar = tz1
            .min(ty1.min(tx1.min(V::splat(tmax))))
            .mul(V::splat(GROW));
        (V::bits(tnear.le(tfar)), tnear.to_array())
    }
}

/// Visit the leaves the ray may hit, nearest box first, as [`super::wide::traverse`] does in
/// the 4-wide tree: `leaf(first, count, tmax)` may shrink `tmax` (closest hit) or return true
/// to stop (any hit); subtrees entered beyond `tmax` are skipped; with `ordered` false
/// (any-hit queries) children are not sorted. `V` are the box test's lanes.
#[inline(always)]
pub fn traverse<V: Lanes8>(
    nodes: &[Node8],
    ray: &RayBox8,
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
            debug_assert!((cur.child as usize) < nodes.len());
            // SAFETY: interior references are node indices that `collapse` made.
            let n = unsafe { nodes.get_unchecked(cur.child as usize) };
            let (mask, t) = ray.hit::<V>(n, *tmax);
            if mask != 0 {
                cur = enter_children(mask, &n.child, &n.count, &t, ordered, &mut stack);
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

#[cfg(test)]
mod tests;
