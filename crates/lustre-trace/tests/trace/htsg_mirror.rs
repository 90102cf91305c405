//! HTSG's specular term reflects the scene in the ray tracer (issue 7): He et al.'s
//! rho_sp = |F|^2 e^(-g) S is a Dirac delta, which `Htsg::sample` returns as an `is_delta`
//! sample; the tracer follows delta samples (in `direct` too), so an HTSG aluminium plate
//! seen at 85 degrees from its normal shows the emitter in its mirror direction with
//! radiance w Le, w the delta lobe's weight, plus the directional-diffuse lobe's
//! integral over the emitter (computed here by quadrature). Tolerance: 3% (the estimator
//! picks the mirror lobe with probability ~w per sample; 8 x 8 pixels x 512 samples).

use lustre_core::brdf::{EvalContext, ParamSet, ParamValue};
use lustre_core::math::{Vec2, Vec3};

const THETA_DEG: f32 = 85.0;
const CARD: f32 = 0.5; // emitter edge
const DIST: f32 = 10.0; // plate centre to camera and to emitter
const RADIANCE: f32 = 3.0;

fn scene_text() -> String {
    let t = THETA_DEG.to_radians();
    let (s, c) = (t.sin(), t.cos());
    // Camera on the -x side looking at the origin; the emitter in the mirror direction.
    let eye = [-DIST * s, 0.0, DIST * c];
    let centre = [DIST * s, 0.0, DIST * c];
    // edge_u x edge_v = (-s, 0, -c) * CARD^2: the card faces the plate.
    let u = [0.0, CARD, 0.0];
    let v = [CARD * c, 0.0, -CARD * s];
    let corner = [
        centre[0] - 0.5 * (u[0] + v[0]),
        centre[1] - 0.5 * (u[1] + v[1]),
        centre[2] - 0.5 * (u[2] + v[2]),
    ];
    format!(
        r#"background = [0, 0, 0]
[camera]
eye = {eye:?}
look_at = [0, 0, 0]
up = [0, 0, 1]
fov = 0.4
width = 8
height = 8

[render]
convention = "radiometric"

[[material]]
name = "al"
model = "htsg"
sigma0 = 0.28
tau = 1.77
material = "Al"

[[object]]
name = "plate"
shape = "quad"
size = [40, 40]
material = "al"

[[light]]
type = "quad"
corner = {corner:?}
edge_u = {u:?}
edge_v = {v:?}
radiance = {RADIANCE}
"#
    )
}

#[test]
fn an_htsg_plate_at_grazing_incidence_mirrors_the_emitter() {
    let loaded = lustre_scene::load_str(&scene_text(), "htsg_mirror", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"));
    let scene = loaded.scene;
    let mut opts = lustre_trace::TraceOptions::from_scene(&scene);
    opts.integrator = lustre_trace::Integrator::Direct;
    opts.spp = 512;
    let film = lustre_trace::render(&scene, &opts);

    // The expectation, in the plate's local frame (z = normal, camera on the -x side).
    let model = lustre_models::find("htsg")
        .unwrap()
        .instantiate(
            &ParamSet::new()
                .with("sigma0", ParamValue::Float(0.28))
                .with("tau", ParamValue::Float(1.77))
                .with("material", ParamValue::Text("Al".into())),
        )
        .unwrap()
        .brdf;
    let ctx = EvalContext::RGB;
    let t = THETA_DEG.to_radians();
    let wo = Vec3::new(-t.sin(), 0.0, t.cos());
    let mirror = model.sample(wo, Vec2::new(0.0, 0.5), &ctx).unwrap();
    assert!(mirror.is_delta);
    assert!((mirror.wi - Vec3::new(t.sin(), 0.0, t.cos())).length() < 1e-5);
    // The directional-diffuse lobe over the card: f cos dw on a 16 x 16 grid.
    let centre = Vec3::new(DIST * t.sin(), 0.0, DIST * t.cos());
    let (u, v) = (
        Vec3::new(0.0, CARD, 0.0),
        Vec3::new(CARD * t.cos(), 0.0, -CARD * t.sin()),
    );
    let n_card = -centre.normalize();
    let mut dd = [0f64; 3];
    let n = 16;
    for a in 0..n {
        for b in 0..n {
            let p = centre
                + u * ((a as f32 + 0.5) / n as f32 - 0.5)
                + v * ((b as f32 + 0.5) / n as f32 - 0.5);
            let r2 = p.length_squared();
            let wi = p / r2.sqrt();
            let dw = (CARD * CARD / (n * n) as f32) * (-wi).dot(n_card).abs() / r2;
            let f = model.eval(wo, wi, &ctx);
            for (c, d) in dd.iter_mut().enumerate() {
                *d += (f[c] * wi.z * dw) as f64;
            }
        }
    }
    let w = mirror.f * mirror.wi.z; // the delta lobe's weight |F|^2 e^(-g) S per lane
    for c in 0..3 {
        let expect = (w[c] as f64 + dd[c]) * RADIANCE as f64;
        let mean = film.pixels.iter().map(|p| p[c] as f64).sum::<f64>() / film.pixels.len() as f64;
        eprintln!(
            "lane {c}: mirror weight {:.4}, dd over the card {:.4}, expected {expect:.4}, rendered {mean:.4}",
            w[c], dd[c]
        );
        // The mirror term dominates: this is a reflection of the scene, not glossy light.
        assert!(w[c] as f64 > 5.0 * dd[c]);
        assert!(
            (mean - expect).abs() < 0.03 * expect,
            "lane {c}: {mean} vs {expect}"
        );
    }
}
