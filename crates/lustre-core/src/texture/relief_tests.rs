use super::*;
use crate::texture::mip::MipMap;
use crate::texture::{Filter, ImageTexture, UvTransform, Wrap};
use std::sync::Arc;

/// The square z = 0, x and y in [0, 1], with UV = (x, y) (or u = 1 - x when `mirrored`).
fn square(mirrored: bool) -> ReliefTriangle {
    let p = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let uv = p.map(|q| Vec2::new(if mirrored { 1.0 - q.x } else { q.x }, q.y));
    ReliefTriangle {
        p,
        uv,
        tangents: None,
    }
}

fn constant_map(m: Vec3, convention: NormalConvention) -> Relief {
    Relief::NormalMap {
        texture: Texture::constant([
            (0.5 * (m.x + 1.0)) as f64,
            (0.5 * (m.y + 1.0)) as f64,
            (0.5 * (m.z + 1.0)) as f64,
        ]),
        strength: 1.0,
        convention,
    }
}

fn up_frame() -> Frame {
    Frame::from_normal(Vec3::Z)
}

fn point() -> (TexPoint, Vec3) {
    (
        TexPoint::at(Vec2::new(0.25, 0.25)),
        Vec3::new(0.25, 0.25, 0.0),
    )
}

#[test]
fn the_neutral_texel_leaves_the_frame_alone() {
    let (tp, p) = point();
    let r = constant_map(Vec3::Z, NormalConvention::OpenGl);
    assert!(r
        .shading_frame(&tp, &square(false), p, &up_frame(), Vec3::Z, Vec3::Z)
        .is_none());
    // A flat height likewise.
    let b = Relief::Bump {
        texture: Texture::constant([0.7; 3]),
        height: 3.0,
    };
    assert!(b
        .shading_frame(&tp, &square(false), p, &up_frame(), Vec3::Z, Vec3::Z)
        .is_none());
}

#[test]
fn a_constant_tilted_map_tilts_the_plane_analytically() {
    let (tp, p) = point();
    let theta = 0.4f32;
    let m = Vec3::new(theta.sin() * 0.6, theta.sin() * 0.8, theta.cos());
    for (convention, mirrored, expected) in [
        (NormalConvention::OpenGl, false, m),
        // DirectX reads green the other way: the same texel tilts toward -v.
        (NormalConvention::DirectX, false, Vec3::new(m.x, -m.y, m.z)),
        // A mirrored island (u = 1 - x): +u is -x, and +v is still +y.
        (NormalConvention::OpenGl, true, Vec3::new(-m.x, m.y, m.z)),
    ] {
        let f = constant_map(m, convention)
            .shading_frame(&tp, &square(mirrored), p, &up_frame(), Vec3::Z, Vec3::Z)
            .expect("a tilted texel perturbs");
        assert!(
            (f.n - expected).length() < 1e-6,
            "{convention:?} {mirrored}: {:?}",
            f.n
        );
        // The frame stays orthonormal.
        assert!(f.s.dot(f.n).abs() < 1e-6 && f.t.dot(f.n).abs() < 1e-6);
        assert!((f.s.length() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn the_strength_scales_the_tilt_and_vertex_tangents_orient_the_map() {
    let (tp, p) = point();
    let m = Vec3::new(0.6, 0.0, 0.8);
    let Relief::NormalMap { texture, .. } = constant_map(m, NormalConvention::OpenGl) else {
        unreachable!()
    };
    let half = Relief::NormalMap {
        texture,
        strength: 0.5,
        convention: NormalConvention::OpenGl,
    };
    // Tangents along +y: the map's x follows them, and the bitangent keeps +v's side.
    let mut tri = square(false);
    tri.tangents = Some([Vec3::Y; 3]);
    let f = half
        .shading_frame(&tp, &tri, p, &up_frame(), Vec3::Z, Vec3::Z)
        .unwrap();
    let expected = Vec3::new(0.0, 0.3, 0.8).normalize();
    assert!((f.n - expected).length() < 1e-6, "{:?}", f.n);
}

#[test]
fn the_bump_of_a_linear_ramp_is_the_ramp_s_tilted_normal() {
    // h = u on a 64-texel ramp (texel centres at (i + 0.5) / 64): bilinear lookups are
    // exactly linear between the centres, so central differences give the slope exactly.
    let n = 64;
    let texels: Vec<[f32; 3]> = (0..n).map(|i| [(i as f32 + 0.5) / n as f32; 3]).collect();
    for filter in [Filter::Bilinear, Filter::Trilinear] {
        let texture = Texture::Image(ImageTexture {
            map: Arc::new(MipMap::build(n, 1, texels.clone())),
            wrap: Wrap::Clamp,
            filter,
            transform: UvTransform::default(),
            source: "ramp".into(),
        });
        for height in [0.05f32, 0.5, 2.0] {
            let r = Relief::Bump {
                texture: texture.clone(),
                height,
            };
            for uv in [Vec2::new(0.3, 0.5), Vec2::new(0.61, 0.2)] {
                let tp = TexPoint {
                    uv,
                    duv_dx: Vec2::new(1e-3, 0.0),
                    duv_dy: Vec2::new(0.0, 1e-3),
                };
                let p = Vec3::new(uv.x, uv.y, 0.0);
                let f = r
                    .shading_frame(&tp, &square(false), p, &up_frame(), Vec3::Z, Vec3::Z)
                    .unwrap();
                // The surface z = height x has the normal (-height, 0, 1) / |.|.
                let expected = Vec3::new(-height, 0.0, 1.0).normalize();
                assert!(
                    (f.n - expected).length() < 1e-5,
                    "{filter:?} {height} {uv:?}: {:?} vs {expected:?}",
                    f.n
                );
            }
        }
    }
}

#[test]
fn the_bump_step_is_a_texel_or_the_footprint() {
    let map = |w: usize| {
        Texture::Image(ImageTexture {
            map: Arc::new(MipMap::build(w, 2, vec![[0.5; 3]; w * 2])),
            wrap: Wrap::Repeat,
            filter: Filter::Bilinear,
            transform: UvTransform {
                scale: Vec2::new(2.0, 2.0),
                ..UvTransform::default()
            },
            source: "m".into(),
        })
    };
    assert_eq!(finest_texel(&map(128)), Some(Vec2::new(1.0 / 256.0, 0.25)));
    let mix = Texture::Mix {
        a: Box::new(map(128)),
        b: Box::new(map(512)),
        amount: Box::new(Texture::constant([0.5; 3])),
    };
    assert_eq!(finest_texel(&mix).unwrap().x, 1.0 / 1024.0);
    assert_eq!(finest_texel(&Texture::constant([1.0; 3])), None);
}

#[test]
fn grazing_views_give_finite_normals_that_face_the_viewer() {
    let (tp, p) = point();
    let mut worst = 1.0f32;
    for i in 0..=40 {
        // The map tilts the normal by up to 85 degrees, toward and away from the viewer,
        // who looks from 0 to 89.9 degrees off the geometric normal.
        let tilt = (i as f32 / 40.0) * 85f32.to_radians();
        for sign in [-1.0f32, 1.0] {
            let m = Vec3::new(sign * tilt.sin(), 0.0, tilt.cos());
            let r = constant_map(m, NormalConvention::OpenGl);
            for j in 0..=20 {
                let view = (j as f32 / 20.0) * 89.9f32.to_radians();
                let wo = Vec3::new(view.sin(), 0.0, view.cos());
                for ng in [Vec3::Z, -Vec3::Z] {
                    let frame = Frame::from_normal(ng);
                    let Some(f) = r.shading_frame(&tp, &square(false), p, &frame, ng, wo) else {
                        assert!(tilt == 0.0);
                        continue;
                    };
                    assert!(f.n.is_finite() && f.s.is_finite() && f.t.is_finite());
                    assert!((f.n.length() - 1.0).abs() < 1e-5);
                    worst = worst.min(f.n.dot(wo));
                }
            }
        }
    }
    assert!(worst >= 0.9 * MIN_VIEW_COSINE, "{worst}");
}

#[test]
fn a_normal_facing_away_from_the_viewer_is_bent_to_just_face_it() {
    let wo = Vec3::new(1.0, 0.0, 1.0).normalize();
    let n = Vec3::new(-1.0, 0.0, 0.2).normalize();
    let bent = facing(n, wo);
    assert!((bent.length() - 1.0).abs() < 1e-6);
    assert!(bent.dot(wo) > 0.0 && bent.dot(wo) < 0.01, "{bent:?}");
    // In the plane of n and wo.
    assert!(bent.y.abs() < 1e-6);
    assert_eq!(facing(Vec3::Z, Vec3::Z), Vec3::Z);
    assert!((facing(-wo, wo) - wo).length() < 1e-5);
}
