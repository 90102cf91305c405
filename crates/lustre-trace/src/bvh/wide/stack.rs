//! The walks' traversal stack, shared by the 4-wide ([`super`]) and 8-wide
//! ([`super::super::wide8`]) trees: a fixed array on the machine stack, the entry of a node's
//! hit children (nearest visited next, the rest pushed far to near) and the pop that drops
//! entries beyond the closest hit so far.

use std::mem::MaybeUninit;

/// One stack entry: a child reference, its leaf count and its entry distance.
#[derive(Clone, Copy)]
pub(in crate::bvh) struct StackEntry {
    pub(in crate::bvh) child: u32,
    pub(in crate::bvh) count: u32,
    pub(in crate::bvh) t: f32,
}

/// Fixed traversal stack on the machine stack (uninitialised: zeroing it per ray costs more
/// than a small scene's whole traversal), spilling to the heap only for degenerate trees
/// deeper than 64 / 3 levels.
pub(in crate::bvh) struct Stack {
    fixed: [MaybeUninit<StackEntry>; 64],
    len: usize,
    spill: Vec<StackEntry>,
}

impl Stack {
    #[inline(always)]
    pub(in crate::bvh) fn new() -> Stack {
        Stack {
            fixed: [const { MaybeUninit::uninit() }; 64],
            len: 0,
            spill: Vec::new(),
        }
    }
    #[inline(always)]
    pub(in crate::bvh) fn push(&mut self, e: StackEntry) {
        if self.len < self.fixed.len() {
            self.fixed[self.len] = MaybeUninit::new(e);
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }
    #[inline(always)]
    pub(in crate::bvh) fn pop(&mut self) -> Option<StackEntry> {
        if !self.spill.is_empty() {
            return self.spill.pop();
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: entries below `len` were written by `push`.
        Some(unsafe { self.fixed[self.len].assume_init() })
    }
}

/// The children a node visit found (the bits of `mask`, at least one) as stack entries: all
/// but the nearest pushed (with `ordered`, far to near, so that the nearest is popped first),
/// and the nearest returned, to be visited next. `W` is the node's width.
#[inline(always)]
pub(in crate::bvh) fn enter_children<const W: usize>(
    mut mask: u32,
    child: &[u32; W],
    count: &[u32; W],
    t: &[f32; W],
    ordered: bool,
    stack: &mut Stack,
) -> StackEntry {
    debug_assert!(mask != 0);
    // Gather the hit children; sort them far to near (at most W: insertion).
    let mut hits = [MaybeUninit::<StackEntry>::uninit(); W];
    let mut k = 0;
    while mask != 0 {
        let slot = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let e = StackEntry {
            child: child[slot],
            count: count[slot],
            t: t[slot],
        };
        let mut j = k;
        if ordered {
            // SAFETY: 0..k are written.
            while j > 0 && unsafe { hits[j - 1].assume_init() }.t < e.t {
                hits[j] = hits[j - 1];
                j -= 1;
            }
        }
        hits[j] = MaybeUninit::new(e);
        k += 1;
    }
    for h in &hits[..k - 1] {
        // SAFETY: 0..k are written.
        stack.push(unsafe { h.assume_init() });
    }
    // SAFETY: k >= 1 because the mask was not empty.
    unsafe { hits[k - 1].assume_init() }
}

/// The next stack entry whose entry distance is within `tmax` (farther ones are dropped),
/// or `None` when the stack is empty.
#[inline(always)]
pub(in crate::bvh) fn pop_nearer(stack: &mut Stack, tmax: f32) -> Option<StackEntry> {
    loop {
        let e = stack.pop()?;
        if e.t <= tmax {
            return Some(e);
        }
    }
}
