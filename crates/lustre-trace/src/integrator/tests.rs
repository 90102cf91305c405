//! The batch schedule against single samples, and the sample clamp.

use super::*;
use lustre_core::scene::SamplerKind;

/// A batch gives every sample the value it gets alone, bit for bit, in RGB and spectral
/// mode, with lecture lights, area lights, mirrors, measured and subsurface materials,
/// for both integrators: interleaving the paths' steps must change no draw and no sum.
#[test]
fn a_batch_traces_each_sample_as_it_is_traced_alone() {
    let names = [
        "cornell_box",
        "cornell_box_area",
        "cornell_box_measured",
        "goblet",
        "lights",
        "subsurface_marble",
        "glass_cornell",
    ];
    let mut compared = 0;
    for name in names {
        let mut scene = lustre_scene::example(name)
            .unwrap_or_else(|| panic!("example {name}"))
            .load()
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .scene;
        scene.camera.width = 24;
        scene.camera.height = 18;
        let accel = Accel::new(&scene);
        let tracer = Tracer::new(&scene, &accel);
        let cam = &scene.camera;
        for (integrator, kind) in [
            (Integrator::Direct, SamplerKind::Sobol),
            (Integrator::Path, SamplerKind::Sobol),
            (Integrator::Path, SamplerKind::Independent),
        ] {
            // Camera samples through every pixel, in a batch larger than the renderer's.
            let mut samples: Vec<CameraSample> = Vec::new();
            for y in 0..cam.height {
                for x in 0..cam.width {
                    let key = lustre_core::sampling::Rng::pixel_key(x, y, 11);
                    let mut rng = PathSampler::for_pixel_sample(kind, key, 3);
                    let film = glam::Vec2::new(x as f32 + rng.uniform(), y as f32 + rng.uniform());
                    let (origin, dir) = cam.ray_through(film);
                    let u_lambda = rng.uniform();
                    samples.push(CameraSample {
                        origin,
                        dir,
                        rng,
                        u_lambda,
                    });
                }
            }
            let mut batch = samples.clone();
            let mut together = vec![Spectrum::ZERO; batch.len()];
            tracer.radiance_batch(&mut batch, integrator, 6, &mut together);
            let mut lit = 0;
            for (cs, got) in samples.iter().zip(&together) {
                let mut rng = cs.rng.clone();
                let alone =
                    tracer.radiance(cs.origin, cs.dir, &mut rng, integrator, 6, cs.u_lambda);
                assert_eq!(
                    alone.0.map(f32::to_bits),
                    got.0.map(f32::to_bits),
                    "{name} {integrator:?}: {alone:?} alone, {got:?} in the batch"
                );
                lit += !alone.is_black() as usize;
            }
            assert!(lit > samples.len() / 4, "{name} {integrator:?}: {lit} lit");
            compared += samples.len();
        }
    }
    assert!(compared > 4000);
}

/// One RGB sample's direct and indirect light apart, as a tracer with a sample clamp
/// keeps them before it clamps the second.
fn parts(tracer: &Tracer, cs: &CameraSample, max_depth: u32) -> (Spectrum, Spectrum) {
    assert!(tracer.split());
    let mut chunk = [cs.clone()];
    let mut paths = [PathState::UNSTARTED];
    paths[0].start(cs.origin, cs.dir);
    tracer.advance(
        &mut paths,
        &mut VertexDraws::new(),
        &mut chunk,
        |_| tracer.rgb_wave(),
        true,
        max_depth,
    );
    let p = &paths[0];
    let direct = tracer.sample_rgb(p.fixed + p.phys * tracer.scale, p.escaped, None);
    (
        direct,
        tracer.sample_rgb(p.indirect * tracer.scale, false, None),
    )
}

/// With a sample clamp a sample is its direct light plus its indirect light scaled so
/// that its largest component is at most the limit (hue kept), bit for bit; the two
/// parts sum to the unclamped sample (to rounding: they are summed apart); the
/// `direct` integrator, which has no indirect light, gives the same bytes. The glass
/// box's caustic paths exceed the limit, so the clamp is exercised.
#[test]
fn the_sample_clamp_cuts_only_indirect_light() {
    let mut scene = lustre_scene::example("glass_cornell")
        .expect("example glass_cornell")
        .load()
        .expect("glass_cornell loads")
        .scene;
    scene.camera.width = 20;
    scene.camera.height = 20;
    scene.settings.sample_clamp = None;
    let accel = Accel::new(&scene);
    let limit = 1.5;
    let with_clamp = |c: f32| {
        let mut s = scene.clone();
        s.settings.sample_clamp = Some(c);
        s
    };
    let (clamped_scene, split_scene) = (with_clamp(limit), with_clamp(f32::MAX));
    let free = Tracer::new(&scene, &accel);
    let clamped = Tracer::new(&clamped_scene, &accel);
    let split = Tracer::new(&split_scene, &accel);
    let bits = |v: Spectrum| v.0.map(f32::to_bits);
    let (mut over, mut under) = (0, 0);
    for y in 0..20 {
        for x in 0..20 {
            for s in 0..16 {
                let key = lustre_core::sampling::Rng::pixel_key(x, y, 5);
                let mut rng = PathSampler::for_pixel_sample(SamplerKind::Sobol, key, s);
                let film = glam::Vec2::new(x as f32 + rng.uniform(), y as f32 + rng.uniform());
                let (origin, dir) = scene.camera.ray_through(film);
                let cs = CameraSample {
                    origin,
                    dir,
                    rng,
                    u_lambda: 0.5,
                };
                let trace = |t: &Tracer, integrator| {
                    let mut r = cs.rng.clone();
                    t.radiance(origin, dir, &mut r, integrator, 12, 0.5)
                };
                assert_eq!(
                    bits(trace(&free, Integrator::Direct)),
                    bits(trace(&clamped, Integrator::Direct))
                );
                let (a, b) = (
                    trace(&free, Integrator::Path),
                    trace(&clamped, Integrator::Path),
                );
                let (direct, indirect) = parts(&split, &cs, 12);
                assert_eq!(bits(b), bits(direct + clamp_sample(indirect, limit)));
                let sum = direct + indirect;
                let close = |u: f32, v: f32| (u - v).abs() <= 1e-5 * u.abs().max(1.0);
                assert!((0..3).all(|c| close(a[c], sum[c])), "{a:?} != {sum:?}");
                let peak = indirect[0].max(indirect[1]).max(indirect[2]);
                let kept = b - direct;
                if peak > limit {
                    assert!(kept[0].max(kept[1]).max(kept[2]) <= limit * (1.0 + 1e-6));
                    for c in 0..3 {
                        let expected = indirect[c] * (limit / peak);
                        assert!((kept[c] - expected).abs() <= 1e-6 * limit, "{kept:?}");
                    }
                    over += 1;
                } else {
                    assert_eq!(bits(clamp_sample(indirect, limit)), bits(indirect));
                    under += 1;
                }
            }
        }
    }
    assert!(
        over > 0 && under > over,
        "{over} samples clamped, {under} not"
    );
}

#[test]
fn sanitized_lanes_are_sanitized_bit_for_bit() {
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f32::MIN_POSITIVE,
        f32::MIN_POSITIVE / 4.0,
        -f32::MIN_POSITIVE / 4.0,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
        3.5e-3,
    ];
    let mut rng = lustre_core::sampling::Rng::new(24, 9);
    for _ in 0..2000 {
        let pick = |rng: &mut lustre_core::sampling::Rng| {
            specials[((rng.uniform() * specials.len() as f32) as usize).min(specials.len() - 1)]
        };
        let l = Spectrum([
            pick(&mut rng),
            pick(&mut rng),
            pick(&mut rng),
            pick(&mut rng),
        ]);
        assert_eq!(
            sanitized_lanes(l).0.map(f32::to_bits),
            l.sanitized().0.map(f32::to_bits),
            "{l:?}"
        );
    }
}
