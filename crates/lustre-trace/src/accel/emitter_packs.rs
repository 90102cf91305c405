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

/// The most emitter triangles tested alone: every such ray tests them all, so a large
/// emissive mesh keeps the closest-hit query, whose tree skips most of them.
const MAX_TRIANGLES: usize = 8 * PACK_LANES;

/// The emitter triangles of the world tree, eight to a packet, and for each packet lane
/// the hit's top-level item and slot in its bottom level.
#[derive(Default)]
pub(super) struct EmitterPacks {
    pub(super) packs: Vec<TriPack>,
    /// `(instance, slot)` per lane id of `packs`.
    pub(super) slots: Vec<(u32, u32)>,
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
        Some(EmitterPacks {
            packs: tris.chunks(PACK_LANES).map(TriPack::new).collect(),
            slots,
        })
    }
}

impl Accel {
    /// The closest emitter triangle along the ray in (0, tmax), as [`Accel::intersect`]
    /// would report it (top-level item, slot, t and barycentrics), and dispatched as it is.
    pub(super) fn closest_emitter_triangle(&self, ray: &Ray, tmax: f32) -> Option<Hit> {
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
        if packs.is_empty() {
            return None;
        }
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
