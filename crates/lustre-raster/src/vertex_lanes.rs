//! The vertex stage's transform over eight vertices at a time: position to clip space and
//! world space, normal through the normal matrix and normalised, the outcode, and for
//! vertices that need no clipping the perspective divide, viewport and fixed-point snap.
//!
//! Each lane does exactly the arithmetic of the one-vertex path (`transform_one`: glam's
//! matrix products summed column by column, `normalize_or_zero`, `clip::outcode`,
//! `Camera::clip_to_screen`, `RasterVertex::from_screen`), operation for operation and in
//! the same order, so the results are the same bits, in AVX2 instructions over eight lanes
//! (about 70 instructions a vertex where the one-vertex path takes about 195). A test
//! compares the two on random and edge-case vertices. Without AVX2 every vertex takes the
//! one-vertex path.

use crate::clip::{self, INVALID, MUST_CLIP};
use crate::scan::{RasterVertex, SUBPIXEL};
use lustre_core::camera::Camera;
use lustre_core::math::{Mat3, Mat4, Vec3};

pub(crate) const LANES: usize = 8;

/// What the transform of one object's vertices needs.
#[derive(Clone, Copy)]
pub(crate) struct VertexTransform<'a> {
    pub mvp: &'a Mat4,
    pub model: &'a Mat4,
    pub normal_matrix: &'a Mat3,
    pub camera: &'a Camera,
    pub guard: f32,
    pub perspective: bool,
}

/// One transformed vertex. `raster` is None for a vertex whose triangles must be clipped
/// (or one that is not a number): the stage writes the default raster vertex there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Transformed {
    pub raster: Option<RasterVertex>,
    pub code: u16,
    pub world: Vec3,
    pub normal: Vec3,
}

/// The one-vertex path.
#[inline(always)]
pub(crate) fn transform_one(t: &VertexTransform, p: Vec3, n_object: Vec3) -> Transformed {
    // Model -> clip in one matrix; model -> world for lighting.
    let clip = crate::vertex::clip_position(t.mvp, p);
    let world = t.model.transform_point3(p);
    // Normals are covectors: the inverse transpose carries them.
    let normal = (*t.normal_matrix * n_object).normalize_or_zero();
    // Classify against the clip planes; divide and map to the viewport only vertices that
    // no triangle will need to clip.
    let mut code = clip::outcode(clip, t.guard);
    let mut raster = None;
    if code & (MUST_CLIP | INVALID) == 0 {
        match RasterVertex::from_screen(t.camera.clip_to_screen(clip), t.perspective) {
            Some(r) => raster = Some(r),
            None => code |= INVALID,
        }
    }
    Transformed {
        raster,
        code,
        world,
        normal,
    }
}

/// Transform `positions` (with their object-space `normals`, as many) into the outputs,
/// eight at a time where the CPU has AVX2, the rest one by one. Raster slots of vertices
/// that need clipping get the default raster vertex.
pub(crate) fn transform_all(
    t: &VertexTransform,
    positions: &[Vec3],
    normals: &[Vec3],
    raster: &mut [RasterVertex],
    code: &mut [u16],
    world: &mut [Vec3],
    normal: &mut [Vec3],
) {
    let n = positions.len();
    let (normals, raster, code) = (&normals[..n], &mut raster[..n], &mut code[..n]);
    let (world, normal) = (&mut world[..n], &mut normal[..n]);
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        done = n / LANES * LANES;
        for j in (0..done).step_by(LANES) {
            let r = j..j + LANES;
            // SAFETY: the CPU reports AVX2.
            unsafe {
                avx2::transform_block(
                    t,
                    positions[r.clone()].try_into().unwrap(),
                    normals[r.clone()].try_into().unwrap(),
                    (&mut raster[r.clone()]).try_into().unwrap(),
                    (&mut code[r.clone()]).try_into().unwrap(),
                    (&mut world[r.clone()]).try_into().unwrap(),
                    (&mut normal[r]).try_into().unwrap(),
                )
            };
        }
    }
    for j in done..n {
        let v = transform_one(t, positions[j], normals[j]);
        raster[j] = v.raster.unwrap_or_default();
        code[j] = v.code;
        world[j] = v.world;
        normal[j] = v.normal;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// `transform_one` on eight vertices, one lane each.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn transform_block(
        t: &VertexTransform,
        positions: &[Vec3; LANES],
        normals: &[Vec3; LANES],
        raster: &mut [RasterVertex; LANES],
        code: &mut [u16; LANES],
        world: &mut [Vec3; LANES],
        normal: &mut [Vec3; LANES],
    ) {
        let gather = |v: &[Vec3; LANES], k: usize| {
            _mm256_setr_ps(
                v[0][k], v[1][k], v[2][k], v[3][k], v[4][k], v[5][k], v[6][k], v[7][k],
            )
        };
        let (px, py, pz) = (
            gather(positions, 0),
            gather(positions, 1),
            gather(positions, 2),
        );
        let splat = _mm256_set1_ps;
        let (mul, add, sub) = (
            |a, b| _mm256_mul_ps(a, b),
            |a, b| _mm256_add_ps(a, b),
            |a, b| _mm256_sub_ps(a, b),
        );
        // Row k of a column-major 4x4 matrix applied to (x, y, z, 1): ((c0 x + c1 y) + c2 z)
        // + c3, as glam sums it (the last column times 1 is the column itself).
        let affine = |m: &[[f32; 4]; 4], k: usize| {
            let xy = add(mul(splat(m[0][k]), px), mul(splat(m[1][k]), py));
            add(add(xy, mul(splat(m[2][k]), pz)), splat(m[3][k]))
        };
        let m = t.mvp.to_cols_array_2d();
        let (cx, cy, cz, cw) = (affine(&m, 0), affine(&m, 1), affine(&m, 2), affine(&m, 3));
        let m = t.model.to_cols_array_2d();
        let (wx, wy, wz) = (affine(&m, 0), affine(&m, 1), affine(&m, 2));

        let (nx, ny, nz) = (gather(normals, 0), gather(normals, 1), gather(normals, 2));
        let m = t.normal_matrix.to_cols_array_2d();
        let linear = |k: usize| {
            let xy = add(mul(splat(m[0][k]), nx), mul(splat(m[1][k]), ny));
            add(xy, mul(splat(m[2][k]), nz))
        };
        let (mx, my, mz) = (linear(0), linear(1), linear(2));
        // glam's normalize_or_zero: the reciprocal length, kept where finite and positive.
        let dot = add(add(mul(mx, mx), mul(my, my)), mul(mz, mz));
        let rcp = _mm256_div_ps(splat(1.0), _mm256_sqrt_ps(dot));
        let abs = |v| _mm256_andnot_ps(splat(-0.0), v);
        let finite = |v| _mm256_cmp_ps::<_CMP_LT_OQ>(abs(v), splat(f32::INFINITY));
        let keep = _mm256_and_ps(
            finite(rcp),
            _mm256_cmp_ps::<_CMP_GT_OQ>(rcp, _mm256_setzero_ps()),
        );
        let unit = |v| _mm256_and_ps(mul(v, rcp), keep);
        let (ux, uy, uz) = (unit(mx), unit(my), unit(mz));

        // The outcode's ten plane tests: a compare of all lanes each, its mask ANDed with
        // the plane's bit (as the bits of a float lane) and ORed into the code.
        let gw = mul(splat(t.guard), cw);
        let zero = _mm256_setzero_ps();
        let bit = |v, b: u16| {
            let mask = _mm256_cmp_ps::<_CMP_LT_OQ>(v, zero);
            _mm256_and_ps(mask, _mm256_castsi256_ps(_mm256_set1_epi32(b as i32)))
        };
        let or = |a, b| _mm256_or_ps(a, b);
        let planes = or(
            or(
                or(bit(add(cz, cw), clip::NEAR), bit(sub(cw, cz), clip::FAR)),
                or(
                    bit(add(cx, gw), clip::GUARD_LEFT),
                    bit(sub(gw, cx), clip::GUARD_RIGHT),
                ),
            ),
            or(
                or(
                    or(
                        bit(add(cy, gw), clip::GUARD_BOTTOM),
                        bit(sub(gw, cy), clip::GUARD_TOP),
                    ),
                    or(
                        bit(add(cx, cw), clip::VIEW_LEFT),
                        bit(sub(cw, cx), clip::VIEW_RIGHT),
                    ),
                ),
                or(
                    bit(add(cy, cw), clip::VIEW_BOTTOM),
                    bit(sub(cw, cy), clip::VIEW_TOP),
                ),
            ),
        );
        let all_finite = _mm256_and_ps(
            _mm256_and_ps(finite(cx), finite(cy)),
            _mm256_and_ps(finite(cz), finite(cw)),
        );
        let invalid = _mm256_castsi256_ps(_mm256_set1_epi32(INVALID as i32));
        let codes = _mm256_blendv_ps(invalid, planes, all_finite);

        // Camera::clip_to_screen in every lane (a lane that needs clipping discards it).
        let (width, height) = (t.camera.width as f32, t.camera.height as f32);
        let (one, half) = (splat(1.0), splat(0.5));
        let inv_w = _mm256_div_ps(one, cw);
        let sx = mul(mul(add(mul(cx, inv_w), one), half), splat(width));
        let sy = mul(mul(sub(one, mul(cy, inv_w)), half), splat(height));
        let sz = mul(add(mul(cz, inv_w), one), half);
        let screen_finite = _mm256_and_ps(
            _mm256_and_ps(finite(sx), finite(sy)),
            _mm256_and_ps(finite(sz), finite(inv_w)),
        );
        // RasterVertex::from_screen's snap: clamp, add a half with the value's sign,
        // truncate. maxps and minps return their second operand for NaN, so a lane that is
        // not a number (and is not kept) converts a limit.
        let limit = crate::scan::FIXED_LIMIT;
        let snap = |s| {
            let scaled = mul(s, splat(SUBPIXEL as f32));
            let f = _mm256_min_ps(_mm256_max_ps(scaled, splat(-limit)), splat(limit));
            let signed_half = _mm256_or_ps(_mm256_and_ps(f, splat(-0.0)), half);
            _mm256_cvttps_epi32(add(f, signed_half))
        };
        let (fx, fy) = (snap(sx), snap(sy));

        let lanes = |v: __m256| {
            let mut a = [0f32; LANES];
            _mm256_storeu_ps(a.as_mut_ptr(), v);
            a
        };
        let ints = |v: __m256i| {
            let mut a = [0i32; LANES];
            _mm256_storeu_si256(a.as_mut_ptr().cast(), v);
            a
        };
        let (wx, wy, wz, ux, uy, uz) = (
            lanes(wx),
            lanes(wy),
            lanes(wz),
            lanes(ux),
            lanes(uy),
            lanes(uz),
        );
        let (sz, inv_w, fx, fy) = (lanes(sz), lanes(inv_w), ints(fx), ints(fy));
        let codes = ints(_mm256_castps_si256(codes));
        let screen_ok = _mm256_movemask_ps(screen_finite);
        for l in 0..LANES {
            let mut c = codes[l] as u16;
            let mut r = RasterVertex::default();
            if c & (MUST_CLIP | INVALID) == 0 {
                if screen_ok & (1 << l) != 0 {
                    r = RasterVertex {
                        x: fx[l],
                        y: fy[l],
                        z: sz[l],
                        q: if t.perspective { inv_w[l] } else { 1.0 },
                    };
                } else {
                    c |= INVALID;
                }
            }
            raster[l] = r;
            code[l] = c;
            world[l] = Vec3::new(wx[l], wy[l], wz[l]);
            normal[l] = Vec3::new(ux[l], uy[l], uz[l]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lustre_core::camera::Projection;

    /// A small deterministic generator of floats in [-1, 1).
    struct Numbers(u64);
    impl Numbers {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            ((self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0) as f32
        }
    }

    /// On a CPU without AVX2 both sides are the one-vertex path and the test says nothing.
    #[test]
    fn lanes_equal_the_one_vertex_path_bit_for_bit() {
        let camera = Camera {
            eye: Vec3::new(0.5, 1.0, 6.0),
            look_at: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 0.9,
            width: 317,
            height: 203,
            near: 0.1,
            far: 100.0,
            projection: Projection::Perspective,
        };
        let mut rng = Numbers(0x2545_f491_4f6c_dd1d);
        let specials = [0.0, -0.0, 1.0e30, -1.0e30, f32::INFINITY, f32::NAN, 1.0e-30];
        let mut seen_codes = 0u16;
        let (mut kept, mut lanes_run) = (0, 0);
        for round in 0..400 {
            // A different object transform each round: rotation, scale (some mirrored),
            // translation, with the normal matrix of a general (not orthogonal) map.
            let scale = Vec3::new(1.0 + rng.next(), 1.0 + rng.next(), 1.0 + rng.next());
            let scale = if round % 3 == 0 { -scale } else { scale };
            let rotation = lustre_core::math::Mat4::from_axis_angle(
                Vec3::new(rng.next(), rng.next(), 1.0).normalize(),
                rng.next() * 3.0,
            );
            let translation = Vec3::new(rng.next(), rng.next(), rng.next()) * 4.0;
            let model = Mat4::from_translation(translation) * rotation * Mat4::from_scale(scale);
            let normal_matrix = Mat3::from_mat4(model).inverse().transpose();
            let mvp = camera.view_projection() * model;
            let t = VertexTransform {
                mvp: &mvp,
                model: &model,
                normal_matrix: &normal_matrix,
                camera: &camera,
                guard: if round % 2 == 0 { 10.0 } else { 1.5 },
                perspective: round % 5 != 0,
            };
            // 8 * 5 + 3 vertices: five blocks and a tail; some far outside, behind the
            // camera, huge, not a number, zero normals.
            let n = LANES * 5 + 3;
            let mut positions = Vec::with_capacity(n);
            let mut normals = Vec::with_capacity(n);
            for k in 0..n {
                let reach = [1.0, 3.0, 20.0, 200.0][k % 4];
                let mut p = Vec3::new(rng.next(), rng.next(), rng.next()) * reach;
                let mut nrm = Vec3::new(rng.next(), rng.next(), rng.next());
                if k % 11 == 3 {
                    p[k % 3] = specials[(k + round) % specials.len()];
                }
                if k % 13 == 5 {
                    nrm = if k % 2 == 0 {
                        Vec3::ZERO
                    } else {
                        Vec3::splat(specials[(k + round) % specials.len()])
                    };
                }
                positions.push(p);
                normals.push(nrm);
            }
            let marker = RasterVertex {
                x: -7,
                y: -7,
                z: 0.5,
                q: 0.5,
            };
            let mut raster = vec![marker; n];
            let (mut code, mut world, mut normal) =
                (vec![0u16; n], vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
            transform_all(
                &t,
                &positions,
                &normals,
                &mut raster,
                &mut code,
                &mut world,
                &mut normal,
            );
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            for k in 0..n {
                let one = transform_one(&t, positions[k], normals[k]);
                // The marker is overwritten in every slot, by the default where there is no raster.
                let want = one.raster.unwrap_or_default();
                let got = raster[k];
                assert_eq!(
                    (got.x, got.y, got.z.to_bits(), got.q.to_bits()),
                    (want.x, want.y, want.z.to_bits(), want.q.to_bits()),
                    "raster of vertex {k}, round {round}"
                );
                assert_eq!(code[k], one.code, "outcode of vertex {k}, round {round}");
                assert_eq!(bits(world[k]), bits(one.world), "world of vertex {k}");
                assert_eq!(bits(normal[k]), bits(one.normal), "normal of vertex {k}");
                seen_codes |= one.code;
                kept += usize::from(one.raster.is_some());
            }
            lanes_run += n / LANES * LANES;
        }
        // The cases the comparison is meant to cover all occurred.
        assert_eq!(
            seen_codes,
            MUST_CLIP
                | clip::VIEW_LEFT
                | clip::VIEW_RIGHT
                | clip::VIEW_BOTTOM
                | clip::VIEW_TOP
                | INVALID
        );
        assert!(kept > 1000, "{kept} vertices inside");
        assert!(lanes_run > 0);
    }
}
