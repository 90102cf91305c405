//! Tests of the 4-wide tree: the collapse keeps every primitive once in nested boxes, the
//! box test agrees with the binary one, and every packet and pair test is bit-identical to
//! the scalar watertight test.

use super::super::{build, PrimRef};
use super::*;

fn refs(n: u32) -> Vec<PrimRef> {
    (0..n)
        .map(|i| {
            let p = Vec3::new(
                (i as f32 * 0.37).sin() * 10.0,
                (i as f32 * 0.11).cos() * 10.0,
                i as f32 * 0.01,
            );
            PrimRef::new(p - 0.05, p + 0.05, i).unwrap()
        })
        .collect()
}

/// Every primitive in exactly one leaf, every child box inside its parent's.
fn check(nodes: &[Node4], i: usize, order: &[u32], seen: &mut Vec<u32>, lo: Vec3, hi: Vec3) {
    let n = &nodes[i];
    let mut used = 0;
    for slot in 0..4 {
        let Some((a, b)) = n.child_box(slot) else {
            assert_eq!(n.kind(slot), Child::Unused);
            continue;
        };
        used += 1;
        assert!(a.cmpge(lo).all() && b.cmple(hi).all());
        match n.kind(slot) {
            Child::Leaf { first, count } => {
                seen.extend_from_slice(&order[first as usize..(first + count) as usize])
            }
            Child::Node(c) => check(nodes, c as usize, order, seen, a, b),
            Child::Unused => unreachable!(),
        }
    }
    assert!(used >= 1);
}

#[test]
fn collapse_keeps_every_primitive_once_and_boxes_nest() {
    for n in [1, 2, 3, 5, 17, 100, 10_000] {
        let bvh = build(refs(n));
        let wide = collapse(&bvh.nodes, |a, c| (a, c));
        // A 4-wide tree has about a third as many nodes as the binary one.
        assert!(wide.len() <= bvh.nodes.len().div_ceil(2).max(1));
        let mut seen = Vec::new();
        let inf = Vec3::splat(f32::INFINITY);
        check(&wide, 0, &bvh.order, &mut seen, -inf, inf);
        seen.sort();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
        if n >= 100 {
            // Interior nodes are full (the binary tree has enough interior nodes).
            let full = wide[0].child.iter().filter(|&&c| c != EMPTY).count();
            assert_eq!(full, 4);
        }
    }
}

#[test]
fn unused_slots_are_never_hit() {
    let node = Node4::UNUSED;
    for d in [
        Vec3::X,
        -Vec3::X,
        Vec3::new(0.0, -0.0, 1.0),
        Vec3::new(-0.0, 0.0, -1.0),
        Vec3::new(1.0, 2.0, -3.0),
    ] {
        for o in [Vec3::ZERO, Vec3::splat(1e30), Vec3::splat(-1e30)] {
            let (mask, _) = RayBox4::new(o, d).hit(&node, f32::INFINITY);
            assert_eq!(mask, 0, "o {o} d {d}");
        }
    }
}

#[test]
fn box_test_matches_the_binary_test() {
    let mut rng = lustre_core::sampling::Rng::new(7, 0);
    for _ in 0..20_000 {
        let mut node = Node4::UNUSED;
        let mut bins = Vec::new();
        for slot in 0..4 {
            let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
            let h = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5;
            // Some boxes flat in one axis, as the boxes of axis-aligned quads are.
            let h = if slot == 3 {
                h * Vec3::new(1.0, 0.0, 1.0)
            } else {
                h
            };
            let n = Node {
                min: (c - h).to_array(),
                a: 0,
                max: (c + h).to_array(),
                count: 1,
            };
            node.set_box(slot, &n);
            node.child[slot] = 0;
            bins.push(n);
        }
        let mut o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 6.0 - 3.0;
        let mut d = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
        // Zero components too (rays parallel to slabs), of either sign, and in half of
        // those the origin on a box's y plane (a NaN lane: that plane does not bound it).
        if rng.uniform() < 0.3 {
            d.y = if rng.uniform() < 0.5 { 0.0 } else { -0.0 };
            if rng.uniform() < 0.5 {
                let b = &bins[(rng.next_u32() % 4) as usize];
                o.y = if rng.uniform() < 0.5 {
                    b.min[1]
                } else {
                    b.max[1]
                };
            }
        }
        let tmax = if rng.uniform() < 0.5 {
            f32::INFINITY
        } else {
            3.0 * rng.uniform()
        };
        let (mask, tnear) = RayBox4::new(o, d).hit(&node, tmax);
        let rb = super::super::RayBox::new(o, d);
        for (slot, n) in bins.iter().enumerate() {
            let scalar = rb.hit(n, tmax);
            assert_eq!(mask & (1 << slot) != 0, scalar.is_some(), "o {o} d {d}");
            if let Some(t) = scalar {
                assert_eq!(tnear[slot], t);
            }
        }
    }
}

/// One random case of the packet tests: up to eight triangles (a fan around a shared
/// vertex, with shared edges, and random ones), a ray and its tmax. Rays aimed at the
/// shared vertex or an edge midpoint exercise the zero edge functions and the
/// double-precision path.
fn packet_case(round: usize, r: &mut impl FnMut() -> f32) -> PacketCase {
    let c = Vec3::new(r(), r(), r());
    let ring: Vec<Vec3> = (0..PACK_LANES)
        .map(|_| c + Vec3::new(r(), r(), r()))
        .collect();
    let n = 1 + round % PACK_LANES;
    let tris: Vec<([Vec3; 3], u32)> = (0..n)
        .map(|k| {
            let t = if k % 2 == 0 {
                [c, ring[k], ring[(k + 1) % PACK_LANES]]
            } else {
                [
                    Vec3::new(r(), r(), r()),
                    Vec3::new(r(), r(), r()),
                    Vec3::new(r(), r(), r()),
                ]
            };
            (t, k as u32)
        })
        .collect();
    let o = Vec3::new(r(), r(), r()) * 3.0;
    let target = match round % 3 {
        0 => c,
        1 => 0.5 * (c + ring[0]),
        _ => Vec3::new(r(), r(), r()),
    };
    let tmax = if round.is_multiple_of(5) {
        0.5 + r()
    } else {
        f32::INFINITY
    };
    PacketCase {
        tris,
        ring,
        o,
        d: target - o,
        tmax,
    }
}

struct PacketCase {
    tris: Vec<([Vec3; 3], u32)>,
    /// The fan's outer vertices (a second packet reuses them, to share edges).
    ring: Vec<Vec3>,
    o: Vec3,
    d: Vec3,
    tmax: f32,
}

#[test]
fn packet_test_is_bit_identical_to_the_scalar_test() {
    use crate::accel::WoopRay;
    let mut rng = lustre_core::sampling::Rng::new(9, 0);
    let mut r = || rng.uniform() * 2.0 - 1.0;
    let mut tested = [0usize; 2];
    let mut tested_avx2 = 0;
    for round in 0..20_000 {
        let PacketCase {
            tris, o, d, tmax, ..
        } = packet_case(round, &mut r);
        let Some(wr) = WoopRay::new(o, d) else {
            continue;
        };
        let w4 = WoopRayPack::new(wr.o, wr.k, wr.shear);
        assert_eq!(WoopRayPack::permuted(wr.k, wr.o_k, wr.shear), w4);
        let pack = TriPack::new(&tris);
        let mut want: Option<PackHit> = None;
        for (lane, (t, _)) in tris.iter().enumerate() {
            if let Some((t, b1, b2)) = wr.triangle(t, tmax) {
                if want.is_none_or(|w| t < w.t) {
                    want = Some(PackHit { lane, t, b1, b2 });
                }
            }
        }
        let got = w4.closest::<Portable<8>>(&pack, tmax);
        assert_eq!(got, want, "o {o} d {d} tmax {tmax} tris {tris:?}");
        assert_eq!(w4.any::<Portable<8>>(&pack, tmax), want.is_some());
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present.
            let (got, any) = unsafe { avx2_queries(&w4, &pack, tmax) };
            assert_eq!(got, want, "AVX2: o {o} d {d} tmax {tmax} tris {tris:?}");
            assert_eq!(any, want.is_some());
            tested_avx2 += 1;
        }
        tested[want.is_some() as usize] += 1;
    }
    assert!(tested[0] > 1000 && tested[1] > 1000, "{tested:?}");
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        assert_eq!(tested_avx2, tested[0] + tested[1]);
    }
}

/// The sixteen-lane pair test returns exactly what testing the two packets in turn
/// returns (the second with the first's hit distance as tmax), including the tie-break
/// between a triangle and its exact copy in the other packet, and between triangles
/// that share an edge across the two packets.
#[test]
fn pair_test_equals_testing_the_two_packets_in_turn() {
    use crate::accel::WoopRay;
    let mut rng = lustre_core::sampling::Rng::new(10, 0);
    let mut r = || rng.uniform() * 2.0 - 1.0;
    #[cfg(target_arch = "x86_64")]
    let avx512 = std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512dq");
    let mut outcomes = [0usize; 3]; // no hit, first packet's, second packet's
    for round in 0..20_000 {
        let case = packet_case(round, &mut r);
        let Some(wr) = WoopRay::new(case.o, case.d) else {
            continue;
        };
        // The second packet: exact copies of some of the first's triangles (equal t),
        // triangles sharing the fan's edges, and random ones.
        let c = case.tris[0].0[0];
        let n = 1 + (round / 3) % PACK_LANES;
        let second: Vec<([Vec3; 3], u32)> = (0..n)
            .map(|k| {
                let t = match k % 3 {
                    0 => case.tris[k % case.tris.len()].0,
                    1 => [case.ring[k], c, case.ring[(k + 7) % PACK_LANES]],
                    _ => [
                        Vec3::new(r(), r(), r()),
                        Vec3::new(r(), r(), r()),
                        Vec3::new(r(), r(), r()),
                    ],
                };
                (t, 100 + k as u32)
            })
            .collect();
        let w = WoopRayPack::new(wr.o, wr.k, wr.shear);
        let (a, b) = (TriPack::new(&case.tris), TriPack::new(&second));
        let tmax = case.tmax;
        let first = w.closest::<Portable<8>>(&a, tmax);
        let want = match w.closest::<Portable<8>>(&b, first.map_or(tmax, |h| h.t)) {
            Some(h) => Some(PackHit {
                lane: h.lane + PACK_LANES,
                ..h
            }),
            None => first,
        };
        let want_any = w.any::<Portable<8>>(&a, tmax) || w.any::<Portable<8>>(&b, tmax);
        let msg = || format!("o {} d {} tmax {tmax}", case.o, case.d);
        assert_eq!(
            w.closest_pair::<Portable<16>>(&a, &b, tmax),
            want,
            "{}",
            msg()
        );
        assert_eq!(
            w.any_pair::<Portable<16>>(&a, &b, tmax),
            want_any,
            "{}",
            msg()
        );
        #[cfg(target_arch = "x86_64")]
        if avx512 {
            // SAFETY: AVX-512 F and DQ are present.
            let (got, any) = unsafe { avx512_queries(&w, &a, &b, tmax) };
            assert_eq!(got, want, "AVX-512: {}", msg());
            assert_eq!(any, want_any, "AVX-512: {}", msg());
        }
        outcomes[want.map_or(0, |h| 1 + h.lane / PACK_LANES)] += 1;
    }
    assert!(outcomes.iter().all(|&n| n > 1000), "{outcomes:?}");
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx512f,avx512dq")]
unsafe fn avx512_queries(
    w: &WoopRayPack,
    a: &TriPack,
    b: &TriPack,
    tmax: f32,
) -> (Option<PackHit>, bool) {
    use super::super::lanes::Avx512;
    (
        w.closest_pair::<Avx512>(a, b, tmax),
        w.any_pair::<Avx512>(a, b, tmax),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2_queries(w: &WoopRayPack, p: &TriPack, tmax: f32) -> (Option<PackHit>, bool) {
    use super::super::lanes::Avx2;
    (w.closest::<Avx2>(p, tmax), w.any::<Avx2>(p, tmax))
}

/// Degenerate triangles (a repeated vertex, collinear vertices, a point), whose determinant
/// is zero or rounds near it, with back- and front-facing neighbours, an infinite and a
/// finite tmax: the lane test's combined range check and its mixed-sign test decide as the
/// scalar test does, in the portable lanes and in AVX2.
#[test]
fn degenerate_and_back_facing_triangles_decide_as_the_scalar_test() {
    use crate::accel::WoopRay;
    let mut rng = lustre_core::sampling::Rng::new(13, 0);
    let mut r = || rng.uniform() * 2.0 - 1.0;
    let mut hits = 0;
    for round in 0..20_000 {
        let a = Vec3::new(r(), r(), 0.0);
        let b = Vec3::new(r(), r(), r() * 0.1);
        let c = Vec3::new(r(), r(), r() * 0.1);
        let tris: Vec<([Vec3; 3], u32)> = [
            [a, a, b],
            [a, b, a + (b - a) * 0.5],
            [a, a, a],
            [a, b, c],
            [a, c, b],
            [b, a, b],
            [c, b, c * 1.0000001],
            [a, b, b],
        ]
        .into_iter()
        .enumerate()
        .map(|(k, t)| (t, k as u32))
        .collect();
        // Rays through a vertex, an edge's midpoint, or the triangle's inside, from
        // either side of the plane z = 0.
        let target = match round % 3 {
            0 => a,
            1 => (a + b) * 0.5,
            _ => (a + b + c) / 3.0,
        };
        let o = Vec3::new(r(), r(), if round % 2 == 0 { 2.0 } else { -2.0 });
        let d = target - o;
        let tmax = if round % 4 < 2 {
            f32::INFINITY
        } else {
            0.5 + r().abs()
        };
        let Some(wr) = WoopRay::new(o, d) else {
            continue;
        };
        let w4 = WoopRayPack::new(wr.o, wr.k, wr.shear);
        assert_eq!(WoopRayPack::permuted(wr.k, wr.o_k, wr.shear), w4);
        let pack = TriPack::new(&tris);
        let mut want: Option<PackHit> = None;
        for (lane, (t, _)) in tris.iter().enumerate() {
            if let Some((t, b1, b2)) = wr.triangle(t, tmax) {
                if want.is_none_or(|w| t < w.t) {
                    want = Some(PackHit { lane, t, b1, b2 });
                }
            }
        }
        hits += want.is_some() as usize;
        assert_eq!(
            w4.closest::<Portable<8>>(&pack, tmax),
            want,
            "round {round}"
        );
        assert_eq!(w4.any::<Portable<8>>(&pack, tmax), want.is_some());
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present.
            let (got, any) = unsafe { avx2_queries(&w4, &pack, tmax) };
            assert_eq!(got, want, "AVX2: round {round}");
            assert_eq!(any, want.is_some());
        }
    }
    assert!(hits > 1000, "{hits}");
}

/// The 4-wide test's accumulation steps skip a NaN lane of `t` on this target as the
/// portable comparison-and-select form does on every target, bit for bit.
#[test]
fn accumulation_steps_equal_their_portable_form() {
    let values = [
        f32::NAN,
        f32::NEG_INFINITY,
        -1.5,
        -0.0,
        0.0,
        2.0,
        f32::INFINITY,
    ];
    for &a in &values {
        for &b in &values {
            for &acc in &values[1..] {
                let t = Vec4::new(a, b, a, b);
                let acc = Vec4::new(acc, acc, 0.0, f32::INFINITY);
                let bits = |v: Vec4| v.to_array().map(f32::to_bits);
                assert_eq!(
                    bits(keep_max(t, acc)),
                    bits(keep_max_portable(t, acc)),
                    "{t} {acc}"
                );
                assert_eq!(
                    bits(keep_min(t, acc)),
                    bits(keep_min_portable(t, acc)),
                    "{t} {acc}"
                );
                for k in 0..4 {
                    if t[k].is_nan() {
                        assert_eq!(keep_max(t, acc)[k].to_bits(), acc[k].to_bits());
                        assert_eq!(keep_min(t, acc)[k].to_bits(), acc[k].to_bits());
                    }
                }
            }
        }
    }
}
