//! The emissive meshes' triangles packed on their own, so that a path's last ray can be
//! tested against the emitters alone ([`Accel::visible_emitter`]) when some emitters are
//! meshes (an imported rectangle light is a two-triangle mesh).
//!
//! The packets hold the same world-space vertices as the scene's tree and are tested with
//! the same ray constants and packet test, lane by lane the same IEEE operations, so an
//! emitter triangle's hit here has the bits of its hit in a closest-hit query. Triangles
//! keep the order of their slots in the tree's leaves, so two emitter triangles of one
//! packet there keep their order (ties go to the lower lane in both).

use super::*;
use glam::Vec3A;

/// The most emitter triangles tested alone: every such ray tests them all, so a large
/// emissive mesh keeps the closest-hit query, whose tree skips most of them.
const MAX_TRIANGLES: usize = 8 * PACK_LANES;

/// How far the emitters' box reaches past their triangles, as a fraction of its scale
/// (its largest coordinate's magnitude): far above the packet test's rounding (a few ulps
/// of the coordinates, about 1e-7 of them), so no ray the test would hit misses the box.
const BOX_PAD: f32 = 1e-3;
/// Rays from farther than this many scales skip the box test: the box's own rounding
/// grows with the origin's magnitude and must stay under [`BOX_PAD`].
const BOX_REACH: f32 = 100.0;

/// The emitter triangles of the world tree, eight to a packet, and for each packet lane
/// the hit's top-level item and slot in its bottom level.
#[derive(Default)]
pub(super) struct EmitterPacks {
    pub(super) packs: Vec<TriPack>,
    /// `(instance, slot)` per lane id of `packs`.
    pub(super) slots: Vec<(u32, u32)>,
    /// The triangles' box padded by [`BOX_PAD`] of its scale: most last rays of a path miss
    /// it, and then the packet tests are skipped.
    lo: Vec3,
    hi: Vec3,
    /// [`BOX_REACH`] times the box's largest coordinate magnitude (its scale): rays from
    /// farther out in any coordinate skip the box test. -1 where the scale is zero or not
    /// finite, so that every ray skips it.
    reach: f32,
}

impl EmitterPacks {
    /// The emissive triangles of `accel`'s flattened meshes; None when an emissive object
    /// is an instanced mesh (its triangles are in object space, tested with a transformed
    /// ray: not packed here), when there are more than [`MAX_TRIANGLES`], or when there is
    /// none.
    pub(super) fn new(accel: &Accel) -> Option<EmitterPacks> {
        let mut tris = Vec::new();
        let mut slots = Vec::new();
        for (i, inst) in accel.instances.iter().enumerate() {
            let Shape::Mesh { blas } = inst.shape else {
                continue;
            };
            let bl = &accel.blas[blas as usize];
            for (slot, &(o, _)) in bl.ids.iter().enumerate() {
                let object = if o == NO_OBJECT { inst.object } else { o } as usize;
                if accel.object_light.get(object).copied().flatten().is_none() {
                    continue;
                }
                if inst.to_obj.is_some() {
                    return None;
                }
                if tris.len() == MAX_TRIANGLES {
                    return None;
                }
                tris.push((bl.tris[slot], slots.len() as u32));
                slots.push((i as u32, slot as u32));
            }
        }
        if tris.is_empty() {
            return None;
        }
        let (lo, hi) = tris.iter().flat_map(|(t, _)| t.iter()).fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        );
        let scale = lo.abs().max(hi.abs()).max_element();
        let pad = Vec3::splat(BOX_PAD * scale);
        Some(EmitterPacks {
            packs: tris.chunks(PACK_LANES).map(TriPack::new).collect(),
            slots,
            lo: lo - pad,
            hi: hi + pad,
            reach: if scale > 0.0 && scale.is_finite() {
                BOX_REACH * scale
            } else {
                -1.0
            },
        })
    }

    /// False only where the ray from `o` along `d` (both finite) cannot meet the padded box
    /// in [0, `tmax`], so no emitter triangle can be hit: a slab test over three lanes. A
    /// zero direction component gives infinite slab ends, which keep or reject the ray by
    /// the origin alone; a NaN end (the origin exactly on a padded face, moving in its
    /// plane, where no triangle can be met) may reject either way.
    #[inline(always)]
    fn may_hit(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
        // (One lane comparison, with the scale's test made once: for a finite origin the
        // same answer as asking whether the usable scale's reach is below |o|'s largest
        // component, in a fifth of the instructions.)
        if Vec3A::from(o).abs().cmpgt(Vec3A::splat(self.reach)).any() {
            return true;
        }
        let (o, inv) = (Vec3A::from(o), Vec3A::from(d).recip());
        let t0 = (Vec3A::from(self.lo) - o) * inv;
        let t1 = (Vec3A::from(self.hi) - o) * inv;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(tmax);
        near <= far
    }
}

impl Accel {
    /// The closest emitter triangle along the ray in (0, tmax), as [`Accel::intersect`]
    /// would report it (top-level item, slot, t and barycentrics), and dispatched as it is.
    #[inline(always)]
    pub(super) fn closest_emitter_triangle(&self, ray: &Ray, tmax: f32) -> Option<Hit> {
        // The box first, before the dispatch: most rays end here.
        if self.emitter_packs.packs.is_empty() || !self.emitter_packs.may_hit(ray.o, ray.d, tmax) {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // SAFETY: each level is chosen only where the processor reports its features.
            SimdLevel::Avx512 | SimdLevel::Avx2 => {
                return unsafe { self.closest_emitter_avx2(ray, tmax) }
            }
            SimdLevel::Baseline => {}
        }
        self.closest_emitter_impl::<BaselineBuild>(ray, tmax)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_emitter_avx2(&self, ray: &Ray, tmax: f32) -> Option<Hit> {
        self.closest_emitter_impl::<Avx2Build>(ray, tmax)
    }

    #[inline(always)]
    fn closest_emitter_impl<B: Build>(&self, ray: &Ray, tmax: f32) -> Option<Hit> {
        let packs = &self.emitter_packs.packs;
        let world = primitive::RayConsts::new(ray.o, ray.d)?;
        let mut tmax = tmax;
        let mut best: Option<Hit> = None;
        for pack in packs {
            if let Some(h) = world.wr.closest::<B::L8>(pack, tmax) {
                tmax = h.t;
                best = Some(Hit {
                    t: h.t,
                    inst: 0,
                    slot: pack.id[h.lane],
                    b1: h.b1,
                    b2: h.b2,
                });
            }
        }
        best.map(|h| {
            let (inst, slot) = self.emitter_packs.slots[h.slot as usize];
            Hit { inst, slot, ..h }
        })
    }
}
