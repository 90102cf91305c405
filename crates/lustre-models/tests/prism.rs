//! A BK7 prism's deviation angles at the hydrogen F (486.1 nm), sodium D (589.3 nm) and
//! hydrogen C (656.3 nm) lines: a ray followed through the two faces of a 60-degree prism
//! with the `dielectric` model's own sampler (refraction chosen) must leave at the deviation
//! Snell's law gives with BK7's tabulated index, delta = theta_1 + theta_4 - A with
//! sin theta_2 = sin theta_1 / n, theta_3 = A - theta_2, sin theta_4 = n sin theta_3.

use lustre_core::brdf::{Brdf, EvalContext, ParamSet, ParamValue};
use lustre_core::math::{Frame, Vec2, Vec3};
use lustre_core::spectrum::Wavelengths;

/// Refract the world direction `d` (travelling) through a face with outward normal `n`.
fn through(m: &dyn Brdf, d: Vec3, n: Vec3, ctx: &EvalContext) -> Vec3 {
    let frame = Frame::from_normal(n);
    let wo = frame.to_local(-d);
    // uc just below 1 chooses refraction whenever Fresnel leaves any transmission.
    let s = m
        .sample_bsdf(wo, 0.999_999, Vec2::ZERO, ctx)
        .expect("a sample");
    assert!(s.is_transmission(wo), "reflected at the face");
    frame.to_world(s.wi).normalize()
}

#[test]
fn bk7_prism_deviation_follows_snells_law_at_three_lines() {
    let built = lustre_models::dielectric::INFO
        .instantiate(&ParamSet::new().with("ior_table", ParamValue::Text("BK7".into())))
        .unwrap();
    let glass = built.brdf.as_ref();
    let table = &lustre_core::color::ior::named("BK7").unwrap().n;
    let apex = 60f32.to_radians();
    // The prism in the x-y plane, apex up: the left face's outward normal points up-left,
    // the right face's up-right, each tilted by half the apex angle from the horizontal.
    let left = Vec3::new(-(apex / 2.0).cos(), (apex / 2.0).sin(), 0.0);
    let right = Vec3::new((apex / 2.0).cos(), (apex / 2.0).sin(), 0.0);
    let mut deviations = Vec::new();
    for lambda in [486.1f32, 589.3, 656.3] {
        let ctx = EvalContext::spectral(Wavelengths([lambda, 500.0, 600.0, 700.0]));
        for theta1_deg in [40.0f32, 48.0, 60.0] {
            // Incidence angle theta_1 on the left face: the inward normal (at -A/2 from the
            // horizontal) turned up by theta_1, so that the ray bends toward the base.
            let t1 = theta1_deg.to_radians();
            let a = t1 - apex / 2.0;
            let d0 = Vec3::new(a.cos(), a.sin(), 0.0);
            let d1 = through(glass, d0, left, &ctx);
            // Inside, the ray meets the right face from within: its outward normal is `right`.
            let d2 = through(glass, d1, right, &ctx);
            let measured = d0.dot(d2).clamp(-1.0, 1.0).acos().to_degrees();
            let n = table.at(lambda) as f64;
            let t1 = t1 as f64;
            let t2 = (t1.sin() / n).asin();
            let t3 = apex as f64 - t2;
            let t4 = (n * t3.sin()).asin();
            let expected = (t1 + t4 - apex as f64).to_degrees();
            assert!(
                (measured as f64 - expected).abs() < 0.1,
                "{lambda} nm, theta_1 {theta1_deg}: {measured} vs {expected} (n = {n})"
            );
            if theta1_deg == 48.0 {
                deviations.push(measured);
            }
        }
    }
    // Blue bends most: 486 > 589 > 656 nm.
    assert!(
        deviations[0] > deviations[1] && deviations[1] > deviations[2],
        "{deviations:?}"
    );
}
