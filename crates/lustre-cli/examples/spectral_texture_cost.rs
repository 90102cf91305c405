//! The cost of a textured colour in spectral mode: a Lambert plane whose colour is a
//! 512 x 512 image with a different colour at every texel, rendered by the rasterizer
//! (Phong shading, 160 x 120) and the direct-light tracer (128 x 96, 2 spp) in RGB mode
//! and in spectral mode, and in spectral mode once more with the colour upsampled the way
//! Lustre did before texels carried spectra: the texture's RGB value at the point through
//! a 64-entry per-thread cache in front of the Gauss-Newton fit, at every evaluation (the
//! model is swapped for one that does exactly that; everything else is the same run).
//! Also the one-time cost of the image pyramid's spectral form.
//!
//! `cargo run --release -p lustre-cli --example spectral_texture_cost [raster|direct]...`
//!
//! Prints the median of several runs of each (one run of the per-point fit, which takes
//! seconds), as wall time and as the CPU time of all threads (which a machine loaded by
//! other work inflates less). The frames are small because the per-point fit is slow.

use lustre_core::brdf::{Brdf, Built, EvalContext, LobeFlags, ParamError, ParamSet, ParamValue};
use lustre_core::color::upsample::{fit_reflectance, SigmoidSpectrum};
use lustre_core::math::Vec3;
use lustre_core::scene::Scene;
use lustre_core::spectrum::{ColorMode, Spectrum, LANES};
use lustre_core::texture::mip::MipMap;
use lustre_testkit::timing::time;
use std::cell::RefCell;
use std::sync::Arc;

fn scene(dir: &std::path::Path, renderer: &str, mode: &str) -> Scene {
    let (w, h, spp) = if renderer == "raster" {
        (160, 120, 1)
    } else {
        (128, 96, 2)
    };
    let text = format!(
        r#"
background = [0.05, 0.05, 0.05]
ambient = [0.1, 0.1, 0.1]
[camera]
eye = [0.0, -3.0, 2.2]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
fov = 50
width = {w}
height = {h}
[render]
renderer = "{renderer}"
shading = "phong"
spp = {spp}
color_mode = "{mode}"
convention = "radiometric"
[[material]]
name = "floor"
model = "lambert"
color = {{ image = "colours.png", scale = 2 }}
[[light]]
name = "key"
type = "point"
position = [-2.0, -2.0, 4.0]
intensity = 30
[[object]]
name = "floor"
shape = "plane"
size = [4, 4]
material = "floor"
"#
    );
    lustre_scene::load_str(&text, "spectral_texture_cost.toml", dir)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// Lambert with its colour upsampled at every evaluation through the former per-thread
/// cache of 64 fits (the colour's bit pattern hashed to a slot; a miss fits anew).
#[derive(Debug)]
struct FitPerPoint([f32; 3]);

type Slot = Option<([u32; 3], SigmoidSpectrum)>;

thread_local! {
    static FITS: RefCell<Vec<Slot>> = RefCell::new(vec![None; 64]);
}

fn cached_fit(c: [f32; 3]) -> SigmoidSpectrum {
    let key = c.map(f32::to_bits);
    let slot = (key[0].wrapping_mul(73_856_093)
        ^ key[1].wrapping_mul(19_349_663)
        ^ key[2].wrapping_mul(83_492_791)) as usize
        % 64;
    FITS.with(|f| {
        let mut f = f.borrow_mut();
        if let Some((k, s)) = f[slot] {
            if k == key {
                return s;
            }
        }
        let s = fit_reflectance(c);
        f[slot] = Some((key, s));
        s
    })
}

impl FitPerPoint {
    fn rho(&self, ctx: &EvalContext) -> Spectrum {
        match ctx.mode {
            ColorMode::Rgb => Spectrum::from(self.0),
            ColorMode::Spectral => {
                let s = cached_fit(self.0);
                let mut out = [0f32; LANES];
                for (o, &l) in out.iter_mut().zip(ctx.lambdas.0.iter()) {
                    *o = s.at(l);
                }
                Spectrum(out)
            }
        }
    }
}

impl Brdf for FitPerPoint {
    fn eval(&self, wo: Vec3, wi: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        self.rho(ctx) * std::f32::consts::FRAC_1_PI
    }
    fn lobes(&self) -> LobeFlags {
        LobeFlags::DIFFUSE
    }
    fn albedo(&self, wo: Vec3, ctx: &EvalContext) -> Spectrum {
        if wo.z <= 0.0 {
            Spectrum::ZERO
        } else {
            self.rho(ctx)
        }
    }
}

fn build_fit_per_point(p: &ParamSet) -> Result<Built, ParamError> {
    let c = match p.get("color") {
        Some(ParamValue::Color(c)) => *c,
        Some(ParamValue::Texel(t)) => t.rgb,
        _ => [0.5; 3],
    };
    Ok(Built::new(FitPerPoint(c.map(|v| v as f32))))
}

/// The scene with its textured lobe built by [`build_fit_per_point`].
fn fitting_per_point(mut s: Scene) -> Scene {
    for m in &mut s.materials {
        if let Some(t) = &m.textures {
            let mut t = (**t).clone();
            for l in &mut t.lobes {
                l.build = build_fit_per_point;
            }
            m.textures = Some(Arc::new(t));
        }
    }
    s
}

fn main() {
    let dir = std::env::temp_dir().join(format!(
        "lustre-spectral-texture-cost-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let n = 512u32;
    image::RgbImage::from_fn(n, n, |x, y| {
        image::Rgb([(x / 2) as u8, (y / 2) as u8, ((x * 7 + y * 13) % 251) as u8])
    })
    .save(dir.join("colours.png"))
    .unwrap();
    let only: Vec<String> = std::env::args().skip(1).collect();
    let wanted = |what: &str| only.is_empty() || only.iter().any(|a| a == what);
    for renderer in ["raster", "direct"] {
        if !wanted(renderer) {
            continue;
        }
        let rgb = scene(&dir, renderer, "rgb");
        let spectral = scene(&dir, renderer, "spectral");
        let before = fitting_per_point(scene(&dir, renderer, "spectral"));
        let runs = 5;
        let frame = |s: &Scene| {
            if renderer == "raster" {
                let _ = lustre_raster::render(s, &lustre_raster::RasterOptions::default());
            } else {
                let _ = lustre_trace::render(s, &lustre_trace::TraceOptions::from_scene(s));
            }
        };
        let (tr, ts, tb) = (
            time(runs, true, || frame(&rgb)),
            time(runs, true, || frame(&spectral)),
            time(1, false, || frame(&before)),
        );
        println!(
            "{renderer}: wall: rgb {:.1} ms, spectral {:.1} ms, spectral fitting per point \
             {:.1} ms (before / after {:.2}); CPU: rgb {:.1} ms, spectral {:.1} ms, spectral \
             fitting per point {:.1} ms (before / after {:.2})",
            tr.0,
            ts.0,
            tb.0,
            tb.0 / ts.0,
            tr.1,
            ts.1,
            tb.1,
            tb.1 / ts.1
        );
    }
    let img = lustre_core::texture::image_file::load(
        &dir.join("colours.png"),
        lustre_core::texture::image_file::Encoding::Srgb,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (t, c) = time(3, true, || {
        let m = MipMap::build(img.width, img.height, img.texels.clone());
        let _ = m.spectral_levels();
    });
    println!(
        "pyramid of {n} x {n} with its spectral form: wall {t:.1} ms, CPU {c:.1} ms \
         (the RGB pyramid alone below)"
    );
    let (t, c) = time(3, true, || {
        let _ = MipMap::build(img.width, img.height, img.texels.clone());
    });
    println!("pyramid of {n} x {n}: wall {t:.1} ms, CPU {c:.1} ms");
}
