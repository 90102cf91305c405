//! Analytic scenes with exact answers.

use crate::common::*;
use lustre_core::light::AreaShape;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::shading::Convention;
use lustre_trace::{render, Integrator};
use std::f32::consts::PI;
use std::sync::Arc;

/// Inside a sphere of radius R = 1/sqrt(2), Lambertian albedo rho = 1/2, a point light of
/// intensity I = pi at the centre. Every point of the wall is at distance R, facing the light:
///
///   E = I / R^2 = 2 pi,   L_direct = (rho / pi) E = 1.
///
/// (pbrt's version of this test uses R = 1, where L_direct = 1/2 and the total is 1.)
///
/// Interreflection: by symmetry the radiance L leaving the wall is the same everywhere and in
/// every direction. The wall sees nothing but wall, so the irradiance it receives from the
/// wall is the cosine integral of a uniform radiance over the hemisphere, E_ind = pi L, and
///
///   L = L_direct + (rho / pi) pi L  =>  L = L_direct / (1 - rho) = 2,
///
/// the sum of the series L_direct (1 + rho + rho^2 + ...).
///
/// Tessellation: the UV sphere's vertices are on the sphere and its faces inside it. The
/// interpolated vertex normal at a face point p is normalize(sum b_i v_i) = p / |p|, exactly
/// the direction to the light, so only the distance errs: |p| >= R cos(delta / 2) with
/// delta the angular diagonal of a patch, sqrt(2) pi / 128 for 256 x 128 segments. Hence
/// 1 <= L_direct <= 1 / cos^2(delta / 2) = 1 + 3.0e-4; we allow 5e-4.
fn sphere_interior(convention: Convention) -> lustre_core::scene::Scene {
    let r = std::f32::consts::FRAC_1_SQRT_2;
    let mesh = Arc::new(uv_sphere(r, 256, 128));
    let cam = camera(Vec3::ZERO, Vec3::new(0.3, -0.2, 1.0), 100.0, 24, 24);
    let mut s = scene(
        cam,
        vec![object(mesh, Mat4::IDENTITY, 0)],
        vec![lambert(0.5)],
    );
    s.lights.push(point_light(Vec3::ZERO, PI));
    s.convention = convention;
    s
}

#[test]
fn sphere_interior_direct_radiance_is_one_everywhere() {
    let s = sphere_interior(Convention::Radiometric);
    let film = render(&s, &opts(Integrator::Direct, 1, 8));
    for p in &film.pixels {
        for &c in p {
            assert!((c - 1.0).abs() < 5e-4 && c > 1.0 - 1e-5, "pixel {c}");
        }
    }
}

#[test]
fn classic_convention_is_pi_times_radiometric() {
    let rad = render(
        &sphere_interior(Convention::Radiometric),
        &opts(Integrator::Path, 4, 6),
    );
    let cla = render(
        &sphere_interior(Convention::Classic),
        &opts(Integrator::Path, 4, 6),
    );
    for (a, b) in rad.pixels.iter().zip(&cla.pixels) {
        for c in 0..3 {
            assert!(
                (b[c] - PI * a[c]).abs() <= 1e-5 * b[c],
                "{} vs pi x {}",
                b[c],
                a[c]
            );
        }
    }
}

#[test]
fn sphere_interior_path_converges_to_the_series_sum() {
    let s = sphere_interior(Convention::Radiometric);
    // 40 bounces truncate the series at 2 (1 - 2^-41): far below the noise.
    let film = render(&s, &opts(Integrator::Path, 64, 40));
    // Russian roulette is the only noise (each vertex sees exactly L_direct = 1 and a
    // cosine-sampled Lambert bounce carries exactly rho): the per-pixel standard deviation
    // at 64 spp measures 0.076, so the 576-pixel mean has sigma 0.003. Bounds: 5 sigma for
    // the mean, 6.5 sigma for any pixel.
    let m = mean(&film);
    assert!((m - 2.0).abs() < 0.015, "mean {m}, expected 2");
    for p in &film.pixels {
        assert!((p[1] - 2.0).abs() < 0.5, "pixel {}", p[1]);
    }
}

/// A unit-albedo sphere and a cube (a concave pair: they light each other) inside a large
/// black enclosure that emits radiance 1 toward them. Each surface then leaves radiance
/// L = L_e = 1 in every direction: L = 1 solves L = 0 + (1/pi) pi L_in with L_in = 1
/// everywhere. Any energy gained or lost by the path tracer (MIS weights, roulette,
/// offsets) shows.
#[test]
fn white_furnace_converges_to_emitted_radiance() {
    let outer = Arc::new(uv_sphere(20.0, 64, 32));
    let ball = Arc::new(icosphere(1.0, 3));
    let cube = Arc::new(cube(Vec3::new(1.1, -1.0, -1.0), Vec3::new(2.6, 1.0, 1.0)));
    let cam = camera(
        Vec3::new(0.5, 0.3, 6.0),
        Vec3::new(0.8, 0.0, 0.0),
        40.0,
        20,
        20,
    );
    let mut s = scene(
        cam,
        vec![
            object(outer, Mat4::IDENTITY, 0),
            object(ball, Mat4::IDENTITY, 1),
            object(cube, Mat4::IDENTITY, 1),
        ],
        vec![lambert(0.0), lambert(1.0)],
    );
    s.area_lights
        .push(area(AreaShape::Mesh { object: 0 }, 1.0, true));
    let film = render(&s, &opts(Integrator::Path, 64, 64));
    let m = mean(&film);
    assert!((m - 1.0).abs() < 0.01, "mean {m}");
    for p in &film.pixels {
        assert!((p[1] - 1.0).abs() < 0.15, "pixel {}", p[1]);
    }
}

/// The point-to-polygon form factor (Lambert 1760; e.g. Baum, Rushmeier, Winget 1989):
/// F = 1/(2 pi) sum_i theta_i (n . g_i), g_i the unit normal of the plane through the point
/// and edge i, theta_i the angle the edge subtends. E = pi L_e F, and a unit-albedo Lambert
/// receiver shows L = E / pi = L_e F.
fn polygon_form_factor(x: [f64; 3], n: [f64; 3], poly: &[[f64; 3]]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let unit = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let mut sum = 0.0;
    for i in 0..poly.len() {
        let a = unit(sub(poly[i], x));
        let b = unit(sub(poly[(i + 1) % poly.len()], x));
        let theta = dot(a, b).clamp(-1.0, 1.0).acos();
        sum += theta * dot(n, unit(cross(a, b)));
    }
    (sum / (2.0 * std::f64::consts::PI)).abs()
}

/// A receiver plane z = 0 (albedo 1) seen at one point, the origin, by a 1x1 camera with a
/// tiny field of view (footprint ~1e-3: the irradiance is flat there to 1e-5).
fn receiver_scene() -> lustre_core::scene::Scene {
    let plane = Arc::new(square(20.0, 0.0));
    let cam = camera(Vec3::new(4.0, -3.0, 0.6), Vec3::ZERO, 0.01, 1, 1);
    scene(
        cam,
        vec![object(plane, Mat4::IDENTITY, 0)],
        vec![lambert(1.0)],
    )
}

fn receiver_value(s: &lustre_core::scene::Scene, integrator: Integrator) -> f64 {
    render(s, &opts(integrator, 40_000, 1)).pixels[0][1] as f64
}

#[test]
fn quad_light_irradiance_matches_the_form_factor() {
    let mut s = receiver_scene();
    let (x0, x1, y0, y1, h) = add_form_factor_quad(&mut s);
    let poly = [
        [x0 as f64, y0 as f64, h as f64],
        [x1 as f64, y0 as f64, h as f64],
        [x1 as f64, y1 as f64, h as f64],
        [x0 as f64, y1 as f64, h as f64],
    ];
    let expect = 2.0 * polygon_form_factor([0.0; 3], [0.0, 0.0, 1.0], &poly);
    for integ in [Integrator::Direct, Integrator::Path] {
        let got = receiver_value(&s, integ);
        assert!(
            (got / expect - 1.0).abs() < 0.01,
            "{integ:?}: {got} vs {expect}"
        );
    }

    // The same rectangle as an emissive two-triangle mesh gives the same irradiance.
    let mut m = receiver_scene();
    m.objects.push(object(
        Arc::new(quad(
            Vec3::new(x0, y0, h),
            Vec3::new(0.0, y1 - y0, 0.0),
            Vec3::new(x1 - x0, 0.0, 0.0),
        )),
        Mat4::IDENTITY,
        0,
    ));
    m.area_lights
        .push(area(AreaShape::Mesh { object: 1 }, 2.0, false));
    let got = receiver_value(&m, Integrator::Direct);
    assert!(
        (got / expect - 1.0).abs() < 0.01,
        "mesh light: {got} vs {expect}"
    );

    // A one-sided light facing away sends nothing.
    let mut away = receiver_scene();
    away.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::new(x0, y0, h),
            edge_u: Vec3::new(x1 - x0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, y1 - y0, 0.0),
        },
        2.0,
        false,
    ));
    assert_eq!(receiver_value(&away, Integrator::Direct), 0.0);
}

#[test]
fn disc_and_sphere_lights_match_closed_forms() {
    // Coaxial disc of radius r at height h: E = pi L r^2 / (h^2 + r^2).
    let (r, h) = (0.5f32, 1.2f32);
    let mut s = receiver_scene();
    s.area_lights.push(area(
        AreaShape::Disc {
            center: Vec3::new(0.0, 0.0, h),
            normal: -Vec3::Z,
            radius: r,
        },
        1.5,
        false,
    ));
    let expect = 1.5 * (r * r / (h * h + r * r)) as f64;
    let got = receiver_value(&s, Integrator::Direct);
    assert!((got / expect - 1.0).abs() < 0.01, "disc: {got} vs {expect}");

    // Sphere of radius r centred at height d > r above the point: E = pi L (r / d)^2.
    let (r, d) = (0.4f32, 1.5f32);
    let mut s = receiver_scene();
    s.area_lights.push(area(
        AreaShape::Sphere {
            center: Vec3::new(0.0, 0.0, d),
            radius: r,
        },
        3.0,
        false,
    ));
    let expect = 3.0 * ((r / d) * (r / d)) as f64;
    for integ in [Integrator::Direct, Integrator::Path] {
        let got = receiver_value(&s, integ);
        assert!(
            (got / expect - 1.0).abs() < 0.01,
            "sphere {integ:?}: {got} vs {expect}"
        );
    }
}

/// A plane under a point light and a square occluder: in the exact umbra the direct light is
/// exactly zero. Point light at height 2, occluder half-width 0.5 at height 1: the shadow
/// is |x|, |y| < 1. With a square light of half-width a = 0.2 instead, a point is in the
/// umbra when every light point is hidden: |x_i| (1 - t) + a t <= 0.5 on both axes with
/// t = 1/2, i.e. |x_i| <= 0.8.
#[test]
fn occluder_gives_zero_direct_light_in_its_umbra() {
    let plane = Arc::new(square(10.0, 0.0));
    let occluder = Arc::new(square(0.5, 1.0));
    // Camera below the occluder's height, looking down: no camera ray can reach it.
    let cam = camera(Vec3::new(0.0, -4.0, 0.5), Vec3::ZERO, 30.0, 64, 48);
    let base = scene(
        cam,
        vec![
            object(plane, Mat4::IDENTITY, 0),
            object(occluder, Mat4::IDENTITY, 0),
        ],
        vec![lambert(0.8)],
    );
    let mut point = base.clone();
    point
        .lights
        .push(point_light(Vec3::new(0.0, 0.0, 2.0), 10.0));
    let mut square = base.clone();
    square.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::new(-0.2, -0.2, 2.0),
            edge_u: Vec3::new(0.0, 0.4, 0.0),
            edge_v: Vec3::new(0.4, 0.0, 0.0),
        },
        10.0,
        false,
    ));
    for (s, umbra) in [(point, 1.0f32), (square, 0.8f32)] {
        let film = render(&s, &opts(Integrator::Direct, 8, 1));
        let (mut inside, mut lit) = (0, 0);
        for y in 0..film.height {
            for x in 0..film.width {
                // The tent filter's support: one pixel around the pixel centre.
                let corners = [(-0.5, -0.5), (1.5, -0.5), (-0.5, 1.5), (1.5, 1.5)];
                let mut hits = Vec::new();
                for (dx, dy) in corners {
                    let (o, d) = s
                        .camera
                        .ray_through(lustre_core::math::Vec2::new(x as f32 + dx, y as f32 + dy));
                    if d.z < 0.0 {
                        let t = -o.z / d.z;
                        hits.push(o + d * t);
                    }
                }
                if hits.len() < 4 {
                    continue;
                }
                let v = film.get(x, y)[1];
                let max = hits
                    .iter()
                    .map(|p| p.x.abs().max(p.y.abs()))
                    .fold(0.0f32, f32::max);
                let min = hits
                    .iter()
                    .map(|p| p.x.abs().max(p.y.abs()))
                    .fold(f32::INFINITY, f32::min);
                if max < umbra - 1e-3 {
                    inside += 1;
                    assert_eq!(v, 0.0, "pixel ({x},{y}) in the umbra is {v}");
                } else if min > 1.2 && max < 3.0 {
                    lit += 1;
                    assert!(v > 0.0, "pixel ({x},{y}) outside the shadow is dark");
                }
            }
        }
        assert!(
            inside > 50 && lit > 50,
            "tested {inside} umbra and {lit} lit pixels"
        );
    }
}

/// No indirect light can exist: a single convex object (it cannot see itself) under a point
/// light and a pure-emitter quad light. The path tracer's extra bounces all escape, so it
/// must give the direct integrator's picture.
#[test]
fn path_equals_direct_without_indirect_light() {
    let ball = Arc::new(uv_sphere(1.0, 48, 24));
    let cam = camera(Vec3::new(0.0, 0.5, 4.0), Vec3::ZERO, 40.0, 32, 32);
    let mut s = scene(
        cam,
        vec![object(ball, Mat4::IDENTITY, 0)],
        vec![lambert(0.7)],
    );
    s.lights.push(point_light(Vec3::new(2.0, 3.0, 2.0), 20.0));
    s.area_lights.push(area(
        AreaShape::Quad {
            corner: Vec3::new(-1.0, -2.5, 0.0),
            edge_u: Vec3::new(2.0, 0.0, 0.0),
            edge_v: Vec3::new(0.0, 0.0, 2.0),
        },
        3.0,
        true,
    ));
    let d = render(&s, &opts(Integrator::Direct, 16, 8));
    let p = render(&s, &opts(Integrator::Path, 16, 8));
    let mut nonzero = 0;
    for (a, b) in d.pixels.iter().zip(&p.pixels) {
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= 1e-6 * a[c].max(1.0),
                "{} vs {}",
                a[c],
                b[c]
            );
        }
        if a[1] > 0.0 {
            nonzero += 1;
        }
    }
    assert!(nonzero > 200);
}

/// Emitters seen directly show their radiance (radiometric), or pi times it (classic).
#[test]
fn emitters_seen_directly_show_their_radiance() {
    let cam = camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 20.0, 8, 8);
    let mut s = scene(cam, Vec::new(), Vec::new());
    s.area_lights.push(area(
        AreaShape::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        },
        2.5,
        false,
    ));
    let film = render(&s, &opts(Integrator::Direct, 4, 1));
    for p in &film.pixels {
        assert!((p[0] - 2.5).abs() < 1e-6, "{}", p[0]);
    }
    s.convention = Convention::Classic;
    let film = render(&s, &opts(Integrator::Path, 4, 3));
    for p in &film.pixels {
        assert!((p[0] - 2.5 * PI).abs() < 1e-5, "{}", p[0]);
    }
}
