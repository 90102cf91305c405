//! The two ray queries, closest hit and any hit, over the top level, the instances and
//! the bottom-level trees, compiled once per SIMD level and dispatched at run time.

use super::primitive::{analytic_hit, RayConsts};
use super::*;

impl Accel {
    /// The closest hit along the ray in (0, tmax), if any.
    ///
    /// The queries are compiled twice: for the baseline of the target (SSE2 on x86-64) and,
    /// on x86-64, for AVX2, chosen at run time once per ray from the [`SimdLevel`] found
    /// when the structure is built. The packet test's lanes are portable loops in the first
    /// and AVX2 intrinsics in the second; at the AVX-512 level the AVX2 build calls one
    /// AVX-512 function that tests a small bottom level's packets two at a time. All perform
    /// the same IEEE operations in the same order (no fused multiply-add), and the pair test
    /// returns what testing the two packets in turn returns, so every level returns the
    /// same hits bit for bit (tested).
    ///
    /// A scene of one world tree takes its own function in each build
    /// (`Accel::world_tree`), so that neither path's code is compiled around the other's.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        match (self.simd, self.world_tree) {
            // SAFETY: each level is chosen only where the processor reports its features.
            (SimdLevel::Avx512 | SimdLevel::Avx2, Some(b)) => {
                return unsafe { self.intersect_world_avx2(b, ray) }
            }
            (SimdLevel::Avx512 | SimdLevel::Avx2, None) => {
                return unsafe { self.intersect_avx2(ray) }
            }
            (SimdLevel::Baseline, _) => {}
        }
        match self.world_tree {
            Some(b) => self.closest_world::<BaselineBuild>(b, ray),
            None => self.intersect_impl::<BaselineBuild>(ray),
        }
    }

    /// True if anything blocks the ray in (0, tmax). Dispatched as [`Accel::intersect`].
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        #[cfg(target_arch = "x86_64")]
        match (self.simd, self.world_tree) {
            // SAFETY: each level is chosen only where the processor reports its features.
            (SimdLevel::Avx512 | SimdLevel::Avx2, Some(b)) => {
                return unsafe { self.occluded_world_avx2(b, ray) }
            }
            (SimdLevel::Avx512 | SimdLevel::Avx2, None) => {
                return unsafe { self.occluded_avx2(ray) }
            }
            (SimdLevel::Baseline, _) => {}
        }
        match self.world_tree {
            Some(b) => self.any_world::<BaselineBuild>(b, ray),
            None => self.occluded_impl::<BaselineBuild>(ray),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn intersect_avx2(&self, ray: &Ray) -> Option<Hit> {
        self.intersect_impl::<Avx2Build>(ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn occluded_avx2(&self, ray: &Ray) -> bool {
        self.occluded_impl::<Avx2Build>(ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn intersect_world_avx2(&self, blas: u32, ray: &Ray) -> Option<Hit> {
        self.closest_world::<Avx2Build>(blas, ray)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn occluded_world_avx2(&self, blas: u32, ray: &Ray) -> bool {
        self.any_world::<Avx2Build>(blas, ray)
    }

    /// The closest hit in the one world tree `blas`: what the top level's loop finds for its
    /// one item (top-level index 0).
    #[inline(always)]
    fn closest_world<B: Build>(&self, blas: u32, ray: &Ray) -> Option<Hit> {
        let world = RayConsts::new(ray.o, ray.d)?;
        let mut tmax = ray.tmax;
        let mut best: Option<Hit> = None;
        Self::closest_in_tree::<B>(&self.blas[blas as usize], &world, &mut tmax, &mut best);
        best
    }

    /// Whether anything in the one world tree `blas` blocks the ray.
    #[inline(always)]
    fn any_world<B: Build>(&self, blas: u32, ray: &Ray) -> bool {
        let Some(world) = RayConsts::new(ray.o, ray.d) else {
            return false;
        };
        Self::any_in_tree::<B>(&self.blas[blas as usize], &world, ray.tmax)
    }

    /// The closest hit in the triangle tree `bl` (walked) for the ray constants `rc`,
    /// shrinking `tmax` and `best`: the one walk of the world tree and of an instance's.
    #[inline(always)]
    fn closest_in_tree<B: Build>(
        bl: &Blas,
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        wide8::traverse::<B::L8>(
            &bl.nodes,
            &rc.rb8,
            tmax,
            true,
            #[inline(always)]
            |first, count, tmax| {
                Self::closest_packs::<B>(bl.leaf_packs(first, count), rc, tmax, best);
                false
            },
        );
    }

    /// Whether anything in the triangle tree `bl` (walked) blocks the ray of `rc` within
    /// `tmax`, stopping at the first hit.
    #[inline(always)]
    fn any_in_tree<B: Build>(bl: &Blas, rc: &RayConsts, tmax: f32) -> bool {
        let mut tmax = tmax;
        let mut hit = false;
        wide8::traverse::<B::L8>(
            &bl.nodes,
            &rc.rb8,
            &mut tmax,
            false,
            #[inline(always)]
            |first, count, tmax| {
                hit = Self::any_packs::<B>(bl.leaf_packs(first, count), rc, *tmax);
                hit
            },
        );
        hit
    }

    /// A small bottom level's closest hit with its packets tested in pairs, in AVX-512: the
    /// one part of the queries compiled for AVX-512, called from the AVX2 build. (Compiling
    /// the whole query for AVX-512 made the instanced sphere grid 5-10 % slower than the
    /// AVX2 build, with or without pairs.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512dq")]
    unsafe fn closest_pairs_avx512(
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        Self::closest_packs::<Avx512Build>(packs, rc, tmax, best)
    }

    /// Any hit of a small bottom level, its packets tested in pairs in AVX-512 (as
    /// [`Accel::closest_pairs_avx512`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx512f,avx512dq")]
    unsafe fn any_pairs_avx512(packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        Self::any_packs::<Avx512Build>(packs, rc, tmax)
    }

    /// A small bottom level's packets, tested without its tree: in pairs where the machine
    /// has AVX-512, one by one otherwise (the same hit).
    #[inline(always)]
    fn closest_small<B: Build>(
        &self,
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.simd == SimdLevel::Avx512 {
            // SAFETY: the level is Avx512 only where the processor reports AVX-512 F and DQ.
            return unsafe { Self::closest_pairs_avx512(packs, rc, tmax, best) };
        }
        Self::closest_packs::<B>(packs, rc, tmax, best)
    }

    /// Any hit among a small bottom level's packets, as [`Accel::closest_small`].
    #[inline(always)]
    fn any_small<B: Build>(&self, packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.simd == SimdLevel::Avx512 {
            // SAFETY: as in `closest_small`.
            return unsafe { Self::any_pairs_avx512(packs, rc, tmax) };
        }
        Self::any_packs::<B>(packs, rc, tmax)
    }

    /// The SIMD build the ray queries run (see [`Accel::intersect`]).
    pub fn simd_level(&self) -> SimdLevel {
        self.simd
    }

    // Everything below the two entry points is `inline(always)`, so that it is compiled
    // into each build (a call out of the AVX2 build would run baseline code).
    #[inline(always)]
    fn intersect_impl<B: Build>(&self, ray: &Ray) -> Option<Hit> {
        // (`RayConsts::new` rejects a ray with a non-finite origin or direction.)
        if self.tlas.is_empty() {
            return None;
        }
        let world = RayConsts::new(ray.o, ray.d)?;
        let mut tmax = ray.tmax;
        let mut best: Option<Hit> = None;
        if self.linear_top {
            // The same tests the tree's one leaf would make, in the same (leaf) order.
            let all = self.instances.len() as u32;
            self.closest_instances::<B>(0, all, ray, &world, &mut tmax, &mut best);
            return best;
        }
        wide::traverse(
            &self.tlas,
            &RayBox4::new(ray.o, ray.d),
            &mut tmax,
            true,
            #[inline(always)]
            |first, count, tmax| {
                self.closest_instances::<B>(first, count, ray, &world, tmax, &mut best);
                false
            },
        );
        best
    }

    #[inline(always)]
    fn occluded_impl<B: Build>(&self, ray: &Ray) -> bool {
        if self.tlas.is_empty() {
            return false;
        }
        let Some(world) = RayConsts::new(ray.o, ray.d) else {
            return false;
        };
        let mut tmax = ray.tmax;
        if self.linear_top {
            let all = self.instances.len() as u32;
            return self.any_instance::<B>(0, all, ray, &world, tmax);
        }
        let mut hit = false;
        // Unordered: any occluder will do, so sorting the children by distance buys nothing.
        wide::traverse(
            &self.tlas,
            &RayBox4::new(ray.o, ray.d),
            &mut tmax,
            false,
            #[inline(always)]
            |first, count, tmax| {
                hit = self.any_instance::<B>(first, count, ray, &world, *tmax);
                hit
            },
        );
        hit
    }

    /// Closest hit among top-level items `first..first + count`, shrinking `tmax`.
    #[inline(always)]
    fn closest_instances<B: Build>(
        &self,
        first: u32,
        count: u32,
        ray: &Ray,
        world: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        for i in first..first + count {
            let inst = &self.instances[i as usize];
            if let Some(h) = self.intersect_instance::<B>(inst, ray, world, *tmax) {
                *tmax = h.t;
                *best = Some(Hit { inst: i, ..h });
            }
        }
    }

    /// Whether any of the top-level items `first..first + count` blocks the ray in (0, tmax).
    /// (A loop, not `any` with a closure: a closure would not be compiled into the AVX2
    /// build.)
    #[inline(always)]
    fn any_instance<B: Build>(
        &self,
        first: u32,
        count: u32,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> bool {
        for i in first..first + count {
            if self.occluded_instance::<B>(&self.instances[i as usize], ray, world, tmax) {
                return true;
            }
        }
        false
    }

    /// Closest hit among triangle packets, shrinking `tmax` (the hit's `inst` is left 0):
    /// in pairs where the lanes `B` test pairs, one by one otherwise (the same hit).
    ///
    /// Only the AVX-512 loop of a small bottom level ([`Accel::closest_small`]) has pair
    /// lanes; the queries' own builds, which walk the trees, test packets one by one (tree
    /// leaves hold at most two packets, the second often part-filled).
    #[inline(always)]
    fn closest_packs<B: Build>(
        packs: &[TriPack],
        rc: &RayConsts,
        tmax: &mut f32,
        best: &mut Option<Hit>,
    ) {
        #[inline(always)]
        fn found(h: PackHit, pack: &TriPack, lane: usize, tmax: &mut f32, best: &mut Option<Hit>) {
            *tmax = h.t;
            *best = Some(Hit {
                t: h.t,
                inst: 0,
                slot: pack.id[lane],
                b1: h.b1,
                b2: h.b2,
            });
        }
        let singles = if B::PAIRS {
            let mut pairs = packs.chunks_exact(2);
            for pair in &mut pairs {
                if let Some(h) = rc.wr.closest_pair::<B::L16>(&pair[0], &pair[1], *tmax) {
                    let (pack, lane) = (&pair[h.lane / PACK_LANES], h.lane % PACK_LANES);
                    found(h, pack, lane, tmax, best);
                }
            }
            pairs.remainder()
        } else {
            packs
        };
        for pack in singles {
            if let Some(h) = rc.wr.closest::<B::L8>(pack, *tmax) {
                found(h, pack, h.lane, tmax, best);
            }
        }
    }

    /// Whether any of the triangle packets is hit in (0, tmax), in pairs as
    /// [`Accel::closest_packs`].
    #[inline(always)]
    fn any_packs<B: Build>(packs: &[TriPack], rc: &RayConsts, tmax: f32) -> bool {
        let singles = if B::PAIRS {
            let mut pairs = packs.chunks_exact(2);
            for pair in &mut pairs {
                if rc.wr.any_pair::<B::L16>(&pair[0], &pair[1], tmax) {
                    return true;
                }
            }
            pairs.remainder()
        } else {
            packs
        };
        for pack in singles {
            if rc.wr.any::<B::L8>(pack, tmax) {
                return true;
            }
        }
        false
    }

    /// The ray's constants in an instance's object space: `world` for a flattened mesh,
    /// else the transformed ray's, kept in `local` (None if that ray is degenerate).
    #[inline(always)]
    fn instance_ray<'r>(
        inst: &Instance,
        ray: &Ray,
        world: &'r RayConsts,
        local: &'r mut Option<RayConsts>,
    ) -> Option<&'r RayConsts> {
        match inst.to_obj {
            None => Some(world),
            Some(m) => {
                *local = RayConsts::new(m.transform_point3(ray.o), m.transform_vector3(ray.d));
                local.as_ref()
            }
        }
    }

    #[inline(always)]
    fn intersect_instance<B: Build>(
        &self,
        inst: &Instance,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> Option<Hit> {
        match inst.shape {
            Shape::Mesh { blas } => {
                let bl = &self.blas[blas as usize];
                let mut local = None;
                let rc = Self::instance_ray(inst, ray, world, &mut local)?;
                let mut tmax = tmax;
                let mut best = None;
                if bl.brute {
                    self.closest_small::<B>(&bl.packs, rc, &mut tmax, &mut best);
                    return best;
                }
                Self::closest_in_tree::<B>(bl, rc, &mut tmax, &mut best);
                best
            }
            _ => {
                let t = analytic_hit(&inst.shape, ray.o, ray.d, tmax)?;
                Some(Hit {
                    t,
                    inst: 0,
                    slot: 0,
                    b1: 0.0,
                    b2: 0.0,
                })
            }
        }
    }

    #[inline(always)]
    fn occluded_instance<B: Build>(
        &self,
        inst: &Instance,
        ray: &Ray,
        world: &RayConsts,
        tmax: f32,
    ) -> bool {
        match inst.shape {
            Shape::Mesh { blas } => {
                let bl = &self.blas[blas as usize];
                let mut local = None;
                let Some(rc) = Self::instance_ray(inst, ray, world, &mut local) else {
                    return false;
                };
                if bl.brute && self.simd == SimdLevel::Avx512 {
                    // Two pair tests beat the tree walk here (measured); one by one, the
                    // tree's boxes let short shadow rays skip packets, so it stays.
                    return self.any_small::<B>(&bl.packs, rc, tmax);
                }
                Self::any_in_tree::<B>(bl, rc, tmax)
            }
            _ => analytic_hit(&inst.shape, ray.o, ray.d, tmax).is_some(),
        }
    }
}
