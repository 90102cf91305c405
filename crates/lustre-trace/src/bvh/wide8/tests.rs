//! Tests of the 8-wide tree: the collapse keeps every primitive once in nested boxes, unused
//! slots are never hit, and the box test enters each child exactly where the 4-wide test
//! does, at the same distance, in every lane implementation.

use super::super::lanes::Lanes;
use super::super::lanes::Portable;
use super::super::wide::{Child, Node4, RayBox4};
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
fn check(nodes: &[Node8], i: usize, order: &[u32], seen: &mut Vec<u32>, lo: Vec3, hi: Vec3) {
    let n = &nodes[i];
    let mut used = 0;
    for slot in 0..WIDTH {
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
    for n in [1, 2, 3, 5, 9, 17, 100, 10_000] {
        let bvh = build(refs(n));
        let wide = collapse(&bvh.nodes, |a, c| (a, c));
        // Each wide node takes the place of at least one binary interior node (of up to
        // seven), and a big tree needs fewer than the 4-wide one (3790 against 5050 here:
        // nodes near the leaves have fewer than eight leaves below them to take).
        assert!(wide.len() <= bvh.nodes.len().div_ceil(2).max(1));
        if n >= 100 {
            let four = super::super::wide::collapse(&bvh.nodes, |a, c| (a, c));
            assert!(wide.len() < four.len(), "{} {}", wide.len(), four.len());
        }
        let mut seen = Vec::new();
        let inf = Vec3::splat(f32::INFINITY);
        check(&wide, 0, &bvh.order, &mut seen, -inf, inf);
        seen.sort();
        assert_eq!(seen, (0..n).collect::<Vec<_>>());
        if n >= 100 {
            let full = wide[0].child.iter().filter(|&&c| c != EMPTY).count();
            assert_eq!(full, WIDTH);
        }
    }
}

#[test]
fn unused_slots_are_never_hit() {
    let node = Node8::UNUSED;
    for d in [
        Vec3::X,
        -Vec3::X,
        Vec3::new(0.0, -0.0, 1.0),
        Vec3::new(-0.0, 0.0, -1.0),
        Vec3::new(1.0, 2.0, -3.0),
    ] {
        for o in [Vec3::ZERO, Vec3::splat(1e30), Vec3::splat(-1e30)] {
            let (mask, _) = RayBox8::new(o, d).hit::<Portable<8>>(&node, f32::INFINITY);
            assert_eq!(mask, 0, "o {o} d {d}");
        }
    }
}

/// The 8-wide test of eight random boxes (some flat, some rays parallel to a slab, some of
/// those from a box's plane, finite and infinite tmax) against the 4-wide test of the same boxes four at a time: the same
/// mask bits and entry distances, in the portable lanes and, where the machine has it, AVX2.
#[test]
fn box_test_matches_the_4_wide_test() {
    let mut rng = lustre_core::sampling::Rng::new(8, 0);
    for _ in 0..20_000 {
        let mut node = Node8::UNUSED;
        let mut quads = [Node4::UNUSED; 2];
        for slot in 0..WIDTH {
            let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0;
            let h = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.5;
            let h = if slot % 4 == 3 {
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
            // Slot 6 unused in half the cases.
            if slot == 6 && rng.uniform() < 0.5 {
                continue;
            }
            node.set_box(slot, &n);
            node.child[slot] = 0;
            quads[slot / 4].set_box(slot % 4, &n);
        }
        let mut o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 6.0 - 3.0;
        let mut d = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
        if rng.uniform() < 0.3 {
            d.y = if rng.uniform() < 0.5 { 0.0 } else { -0.0 };
            // The origin on a used box's y plane in half of those (NaN lanes).
            if rng.uniform() < 0.5 {
                let slot = [0, 1, 2, 3, 4, 5, 7][(rng.next_u32() % 7) as usize];
                let row = if rng.uniform() < 0.5 { 1 } else { 4 };
                o.y = node.bounds[row][slot];
            }
        }
        if rng.uniform() < 0.1 {
            d.x = -0.0;
        }
        let tmax = if rng.uniform() < 0.5 {
            f32::INFINITY
        } else {
            3.0 * rng.uniform()
        };
        let rb4 = RayBox4::new(o, d);
        let (m0, t0) = rb4.hit(&quads[0], tmax);
        let (m1, t1) = rb4.hit(&quads[1], tmax);
        let want_mask = m0 | (m1 << 4);
        let rb8 = RayBox8::new(o, d);
        let mut got = vec![rb8.hit::<Portable<8>>(&node, tmax)];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            got.push(avx2_hit(&rb8, &node, tmax));
        }
        for (mask, t) in got {
            assert_eq!(mask, want_mask, "o {o} d {d} tmax {tmax}");
            for slot in 0..WIDTH {
                if mask & (1 << slot) != 0 {
                    let want = if slot < 4 { t0[slot] } else { t1[slot - 4] };
                    assert_eq!(t[slot].to_bits(), want.to_bits(), "slot {slot}");
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
fn avx2_hit(rb: &RayBox8, node: &Node8, tmax: f32) -> (u32, [f32; WIDTH]) {
    #[target_feature(enable = "avx2")]
    unsafe fn run(rb: &RayBox8, node: &Node8, tmax: f32) -> (u32, [f32; WIDTH]) {
        rb.hit::<super::super::lanes::Avx2>(node, tmax)
    }
    // SAFETY: the caller checked that the processor has AVX2.
    unsafe { run(rb, node, tmax) }
}

/// Rays along an axis (either way, either sign of zero in the other two components) whose
/// origin lies exactly on a box's face planes, against the exact answer: the binary,
/// 4-wide and 8-wide tests (portable lanes and, where the machine has it, AVX2) hit the
/// box exactly when the origin's other two coordinates are in the closed slabs and the
/// axis's interval meets [0, tmax], and enter it at the exact distance. Coordinates are
/// multiples of 1/4, so every distance is exact and the enlargement never decides.
#[test]
fn axis_rays_on_box_faces_hit_exactly_the_boxes_they_meet() {
    let mut rng = lustre_core::sampling::Rng::new(24, 0);
    let mut quarter = |k: f32| (rng.uniform() * k).floor() * 0.25 - 2.0;
    let mut cases = 0;
    let mut hits = 0;
    for round in 0..4000 {
        let mut boxes = [Node {
            min: [0.0; 3],
            a: 0,
            max: [0.0; 3],
            count: 1,
        }; WIDTH];
        for b in boxes.iter_mut() {
            for k in 0..3 {
                let lo = quarter(16.0);
                // Flat in a quarter of the axes.
                let size = if round % 4 == k {
                    0.0
                } else {
                    0.25 + quarter(8.0) + 2.0
                };
                (b.min[k], b.max[k]) = (lo, lo + size);
            }
        }
        // The origin's coordinates taken from the first box's faces, inside it or outside.
        let first = boxes[0];
        let a = round % 3;
        let o: [f32; 3] = std::array::from_fn(|k| match (round / 3 + k) % 4 {
            0 => first.min[k],
            1 => first.max[k],
            2 => (first.min[k] + first.max[k]) * 0.5,
            _ => quarter(16.0),
        });
        let sign = if round % 2 == 0 { 1.0 } else { -1.0 };
        let d: [f32; 3] = std::array::from_fn(|k| {
            if k == a {
                sign
            } else if (round >> (3 + k)) & 1 == 0 {
                0.0
            } else {
                -0.0
            }
        });
        let tmax = if round % 5 == 0 { 1.5 } else { f32::INFINITY };
        let want: Vec<Option<f32>> = boxes
            .iter()
            .map(|b| {
                let inside = (0..3)
                    .filter(|&k| k != a)
                    .all(|k| b.min[k] <= o[k] && o[k] <= b.max[k]);
                let (near, far) = if sign > 0.0 {
                    (b.min[a], b.max[a])
                } else {
                    (b.max[a], b.min[a])
                };
                let (t0, t1) = ((near - o[a]) * sign, (far - o[a]) * sign);
                let t0 = t0.max(0.0);
                (inside && t0 <= t1.min(tmax)).then_some(t0)
            })
            .collect();
        let (o, d) = (Vec3::from_array(o), Vec3::from_array(d));
        let mut node = Node8::UNUSED;
        let mut quads = [Node4::UNUSED; 2];
        for (slot, b) in boxes.iter().enumerate() {
            node.set_box(slot, b);
            node.child[slot] = 0;
            quads[slot / 4].set_box(slot % 4, b);
        }
        let binary = super::super::RayBox::new(o, d);
        let rb4 = RayBox4::new(o, d);
        let (m0, t0) = rb4.hit(&quads[0], tmax);
        let (m1, t1) = rb4.hit(&quads[1], tmax);
        let four = (
            m0 | (m1 << 4),
            std::array::from_fn(|s| if s < 4 { t0[s] } else { t1[s - 4] }),
        );
        let rb8 = RayBox8::new(o, d);
        let mut got = vec![
            ("4-wide", four),
            ("portable", rb8.hit::<Portable<8>>(&node, tmax)),
        ];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            got.push(("avx2", avx2_hit(&rb8, &node, tmax)));
        }
        for (slot, b) in boxes.iter().enumerate() {
            let w = want[slot];
            cases += 1;
            hits += w.is_some() as usize;
            assert_eq!(binary.hit(b, tmax), w, "binary: o {o} d {d:?} box {b:?}");
            for (form, (mask, t)) in &got {
                let got = (mask & (1 << slot) != 0).then_some(t[slot]);
                assert_eq!(got, w, "{form}: o {o} d {d:?} box {b:?}");
            }
        }
    }
    assert!(hits > 2000 && cases - hits > 2000, "{hits} of {cases}");
}

/// The slab tests' accumulations rely on every lane implementation giving `o` where only
/// `self` is NaN.
#[test]
fn a_nan_self_lane_gives_the_other_operand() {
    let t: [f32; WIDTH] = [f32::NAN, 1.0, f32::NAN, -0.0, f32::NAN, 3.0, f32::NAN, 0.0];
    let acc: [f32; WIDTH] = [0.0, 2.0, f32::INFINITY, 0.0, -1.0, 1.0, 5.0, -0.0];
    let want_max: [f32; WIDTH] = std::array::from_fn(|k| if t[k] > acc[k] { t[k] } else { acc[k] });
    let want_min: [f32; WIDTH] = std::array::from_fn(|k| if t[k] < acc[k] { t[k] } else { acc[k] });
    let bits = |a: [f32; WIDTH]| a.map(f32::to_bits);
    let (pt, pa) = (
        Portable::<8>::from_array(&t),
        Portable::<8>::from_array(&acc),
    );
    // f32::max gives either zero for (-0, +0); the slab tests' accumulators start at +0
    // and tmax, and only the NaN lanes matter here.
    let nan_lanes = |a: [f32; WIDTH], w: [f32; WIDTH]| {
        (0..WIDTH)
            .filter(|&k| t[k].is_nan())
            .all(|k| a[k].to_bits() == w[k].to_bits())
    };
    assert!(nan_lanes(pt.max(pa).to_array(), want_max));
    assert!(nan_lanes(pt.min(pa).to_array(), want_min));
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        unsafe fn run(t: &[f32; WIDTH], acc: &[f32; WIDTH]) -> ([f32; WIDTH], [f32; WIDTH]) {
            use super::super::lanes::Avx2;
            let (t, acc) = (Avx2::from_array(t), Avx2::from_array(acc));
            (t.max(acc).to_array(), t.min(acc).to_array())
        }
        // SAFETY: the processor has AVX2.
        let (max, min) = unsafe { run(&t, &acc) };
        assert_eq!(bits(max), bits(want_max));
        assert_eq!(bits(min), bits(want_min));
    }
}
