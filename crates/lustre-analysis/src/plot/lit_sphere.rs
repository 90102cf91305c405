//! A unit sphere seen orthographically, lit by one directional light and shaded with the
//! model, optionally tone mapped (ACES) for display.

use super::*;

/// Options of [`sphere`]: an orthographic view of a unit sphere lit by one directional light.
#[derive(Clone, Debug)]
pub struct SphereOptions {
    pub model: ModelSpec,
    /// Angle between the light and the viewing direction, degrees.
    pub light_theta_deg: f64,
    /// Where the light comes from on screen, degrees counter-clockwise from +x (right);
    /// 135 is the upper left.
    pub light_phi_deg: f64,
    /// Classic (the default): pixel = pi f_r cos theta_i, the radiance reflected under a
    /// light of irradiance pi at normal incidence, so a white Lambertian facing the light
    /// reads 1 and shows white; radiometric: f_r cos theta_i (unit irradiance).
    pub convention: Convention,
    pub exposure: f64,
    /// Edge of the square image in pixels (the disc is this less the caption band).
    pub size: u32,
    /// Samples per pixel along each axis (antialiasing).
    pub supersample: u32,
    /// Display mapping of the linear pixel values: clip at 1 and encode sRGB (false, the
    /// default: values are shown as they are), or the filmic curve [`aces`] first (true:
    /// highlights above 1 keep a gradient, everything else is darker).
    pub tonemap: bool,
    pub title: Option<String>,
    pub output: PathBuf,
    /// Light with a built-in environment (`lustre_core::environment::named`) instead of the
    /// directional light, through the raster's image-based lighting (`lustre_core::ibl`).
    pub environment: Option<lustre_core::environment::Environment>,
}

impl SphereOptions {
    pub fn new(model: ModelSpec, output: impl Into<PathBuf>) -> SphereOptions {
        SphereOptions {
            model,
            light_theta_deg: 45.0,
            light_phi_deg: 135.0,
            convention: Convention::Classic,
            exposure: 1.0,
            size: 360,
            supersample: 3,
            tonemap: false,
            title: None,
            output: output.into(),
            environment: None,
        }
    }
}

/// The caption band below the sphere: 60 pixels, less on small images.
fn sphere_caption_band(size: u32) -> u32 {
    (size / 6).min(60)
}

/// The linear RGB image of a sphere (row-major, top row first); None outside the disc.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereData {
    /// Edge of the disc in pixels.
    pub size: u32,
    pub pixels: Vec<Option<[f32; 3]>>,
}

/// Shade the sphere: for each pixel of the disc the normal n = (x, y, sqrt(1 - x^2 - y^2)),
/// a tangent frame following the sphere's latitude (for anisotropic models), and
/// scale f_r(w_o, w_i) cos theta_i with the viewer along +z.
pub fn sphere_data(subject: &Subject, opts: &SphereOptions) -> SphereData {
    let ctx = EvalContext::RGB;
    let n = (opts.size - sphere_caption_band(opts.size).min(opts.size)).max(8);
    let ss = opts.supersample.max(1);
    let lt = opts.light_theta_deg.to_radians();
    let lp = opts.light_phi_deg.to_radians();
    let light = Vec3::new(
        (lt.sin() * lp.cos()) as f32,
        (lt.sin() * lp.sin()) as f32,
        lt.cos() as f32,
    );
    let view = Vec3::Z;
    let scale = opts.convention.scale() * opts.exposure as f32;
    let lit_by_env = opts.environment.as_ref().map(|env| {
        let m = vec![lustre_core::material::Material::single(
            "subject",
            "subject",
            subject.brdf.clone(),
        )];
        (env, m)
    });
    let env_shading = lit_by_env
        .as_ref()
        .map(|(env, m)| lustre_core::ibl::EnvShading::new(env, m, &[ctx], opts.convention.scale()));
    let mut pixels = Vec::with_capacity((n * n) as usize);
    for py in 0..n {
        for px in 0..n {
            let mut sum = [0.0f32; 3];
            let mut hits = 0;
            for sy in 0..ss {
                for sx in 0..ss {
                    let x = 2.0 * (px as f32 + (sx as f32 + 0.5) / ss as f32) / n as f32 - 1.0;
                    let y = 1.0 - 2.0 * (py as f32 + (sy as f32 + 0.5) / ss as f32) / n as f32;
                    let r2 = x * x + y * y;
                    if r2 > 1.0 {
                        continue;
                    }
                    hits += 1;
                    let normal = Vec3::new(x, y, (1.0 - r2).sqrt());
                    let frame = Frame::from_normal_tangent(normal, Vec3::Y.cross(normal));
                    if let (Some(env), Some((_, m))) = (&env_shading, &lit_by_env) {
                        let l = env.shade(0, &m[0], &frame, view);
                        for c in 0..3 {
                            sum[c] += opts.exposure as f32 * l[c];
                        }
                        continue;
                    }
                    let wo = frame.to_local(view);
                    let wi = frame.to_local(light);
                    if wi.z <= 0.0 || wo.z <= 0.0 {
                        continue;
                    }
                    let f = subject.brdf.eval(wo, wi, &ctx).sanitized();
                    for c in 0..3 {
                        sum[c] += scale * f[c] * wi.z;
                    }
                }
            }
            pixels.push(if hits * 2 >= ss * ss {
                let k = 1.0 / (ss * ss) as f32;
                Some([sum[0] * k, sum[1] * k, sum[2] * k])
            } else {
                None
            });
        }
    }
    SphereData { size: n, pixels }
}

/// An 8-bit sRGB value; a value that is not finite (a model's failure) shows black.
fn srgb8(v: f32) -> u8 {
    lustre_core::film::encode_srgb8(if v.is_finite() { v } else { 0.0 })
}

/// Render the lit sphere (PNG recommended; SVG works but stores one rectangle per pixel).
pub fn sphere(opts: &SphereOptions) -> Result<SphereData> {
    let subject = opts.model.build()?;
    let data = sphere_data(&subject, opts);
    let caption = opts.title.clone().unwrap_or_else(|| subject.label.clone());
    let side = opts.size.max(data.size);
    save(
        &opts.output,
        (side, side),
        &SphereFigure {
            data: &data,
            caption,
            light_theta_deg: opts.light_theta_deg,
            tonemap: opts.tonemap,
        },
    )?;
    Ok(data)
}

pub(super) struct SphereFigure<'a> {
    pub(super) data: &'a SphereData,
    pub(super) caption: String,
    pub(super) light_theta_deg: f64,
    pub(super) tonemap: bool,
}

const SPHERE_BG: RGBColor = RGBColor(28, 29, 34);

impl Figure for SphereFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (w, h) = area.dim_in_pixel();
        area.fill(&SPHERE_BG)?;
        let k = scale().round().max(1.0) as i32;
        let n = self.data.size as i32;
        let ox = (w as i32 - n * k) / 2;
        let oy = ((h as i32 - n * k) / 2 - pxi(12.0)).max(0);
        for (idx, p) in self.data.pixels.iter().enumerate() {
            if let Some(c) = p {
                let (x, y) = ((idx as i32) % n, (idx as i32) / n);
                let c = if self.tonemap {
                    [aces(c[0]), aces(c[1]), aces(c[2])]
                } else {
                    *c
                };
                let color = RGBColor(srgb8(c[0]), srgb8(c[1]), srgb8(c[2]));
                let (x, y) = (ox + x * k, oy + y * k);
                if k == 1 {
                    area.draw_pixel((x, y), &color)?;
                } else {
                    area.draw(&Rectangle::new([(x, y), (x + k, y + k)], color.filled()))?;
                }
            }
        }
        // A line of text centred across the figure, `above` (unscaled) pixels over its foot.
        let centred_line = |text: String, above: f64, size: f64, color: RGBColor| {
            let style = anchored(font_color(size, color), HPos::Center, VPos::Center);
            let at = ((w / 2) as i32, h as i32 - pxi(above));
            area.draw(&Text::new(text, at, style))
        };
        centred_line(self.caption.clone(), 32.0, 15.0, RGBColor(225, 225, 230))?;
        let light = format!("light {}° from the view direction", self.light_theta_deg);
        centred_line(light, 13.0, 12.0, RGBColor(160, 160, 170))?;
        Ok(())
    }
}

/// The ACES filmic curve as fitted by K. Narkowicz ("ACES Filmic Tone Mapping Curve",
/// 2015): close to linear in the shadows, a soft shoulder instead of a hard clip.
pub fn aces(x: f32) -> f32 {
    let x = x.max(0.0) * 0.8;
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}
