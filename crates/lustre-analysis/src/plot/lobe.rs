//! The 3D lobe: f_r (or the chosen quantity) over the outgoing hemisphere for one incident
//! direction, as a surface of quads seen by an orthographic camera and shaded by a headlight.

use super::*;

/// Options of [`lobe3d`].
#[derive(Clone, Debug)]
pub struct LobeOptions {
    pub model: ModelSpec,
    /// Light direction: polar angle and azimuth, degrees. The default azimuth 180 puts the
    /// light on the -x side, so the specular lobe leans towards +x.
    pub theta_i_deg: f64,
    pub phi_i_deg: f64,
    /// Camera azimuth and elevation (degrees) of an orthographic view.
    pub view_azimuth_deg: f64,
    pub view_elevation_deg: f64,
    pub quantity: Quantity,
    pub channel: Channel,
    pub theta_steps: usize,
    pub phi_steps: usize,
    pub title: Option<String>,
    pub output: PathBuf,
    pub size: (u32, u32),
}

impl LobeOptions {
    pub fn new(model: ModelSpec, output: impl Into<PathBuf>) -> LobeOptions {
        LobeOptions {
            model,
            theta_i_deg: 45.0,
            phi_i_deg: 180.0,
            view_azimuth_deg: -60.0,
            view_elevation_deg: 25.0,
            quantity: Quantity::Fr,
            channel: Channel::Mean,
            theta_steps: 45,
            phi_steps: 96,
            title: None,
            output: output.into(),
            size: (820, 680),
        }
    }
}

/// The lobe surface stops this far from the normal (degrees): at the horizon some models'
/// f_r grows without bound (1 / cos theta_o), which would draw as thin spikes along the
/// surface.
pub const LOBE_MAX_THETA_DEG: f64 = 87.0;

/// What a lobe plot drew: r(theta_o, phi_o) on the grid (vertices, inclusive ends).
#[derive(Clone, Debug, PartialEq)]
pub struct LobeData {
    pub theta_o_deg: Vec<f64>,
    pub phi_o_deg: Vec<f64>,
    /// `value[a][b]` at (theta_o_deg\[a\], phi_o_deg\[b\]).
    pub value: Vec<Vec<f64>>,
    pub max: f64,
}

/// The lobe's numbers without drawing.
pub fn lobe_data(subject: &Subject, opts: &LobeOptions) -> LobeData {
    let ctx = EvalContext::RGB;
    let wi = to_vec3(sph(
        opts.theta_i_deg.to_radians(),
        opts.phi_i_deg.to_radians(),
    ));
    let k = opts.quantity.factor(opts.theta_i_deg.to_radians().cos());
    let nt = opts.theta_steps.max(4);
    let np = opts.phi_steps.max(8);
    let theta_o_deg: Vec<f64> = (0..=nt).map(|a| 90.0 * a as f64 / nt as f64).collect();
    let phi_o_deg: Vec<f64> = (0..=np).map(|b| 360.0 * b as f64 / np as f64).collect();
    let mut max = 0.0f64;
    let value: Vec<Vec<f64>> = theta_o_deg
        .iter()
        .map(|&t| {
            phi_o_deg
                .iter()
                .map(|&p| {
                    // The last ring stops short of the horizon (see LOBE_MAX_THETA_DEG).
                    let tt = t.min(LOBE_MAX_THETA_DEG).to_radians();
                    let wo = to_vec3(sph(tt, p.to_radians()));
                    let f = subject.brdf.eval(wo, wi, &ctx);
                    let v = k * opts.channel.pick([f[0] as f64, f[1] as f64, f[2] as f64]);
                    let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
                    max = max.max(v);
                    v
                })
                .collect()
        })
        .collect();
    LobeData {
        theta_o_deg,
        phi_o_deg,
        value,
        max,
    }
}

/// Draw the surface r(w_o) = f_r(w_o, w_i) (normalised to its maximum) over the hemisphere,
/// seen from the chosen direction, coloured by r, with the surface disc, the normal and the
/// light direction.
pub fn lobe3d(opts: &LobeOptions) -> Result<LobeData> {
    let subject = opts.model.build()?;
    let data = lobe_data(&subject, opts);
    let title = opts.title.clone().unwrap_or_else(|| {
        format!(
            "Lobe of {} (light at θi = {}°)",
            subject.label, opts.theta_i_deg
        )
    });
    save(
        &opts.output,
        opts.size,
        &LobeFigure {
            data: &data,
            opts,
            title,
        },
    )?;
    Ok(data)
}

struct LobeFigure<'a> {
    data: &'a LobeData,
    opts: &'a LobeOptions,
    title: String,
}

type V3 = [f64; 3];

fn v_sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn v_cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn v_dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn v_norm(a: V3) -> V3 {
    let l = v_dot(a, a).sqrt().max(1e-30);
    [a[0] / l, a[1] / l, a[2] / l]
}

impl Figure for LobeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DResult<DB> {
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (w as f64, h as f64);
        area.draw(&Text::new(
            self.title.clone(),
            ((w / 2.0) as i32, pxi(16.0)),
            anchored(font(20.0), HPos::Center, VPos::Top),
        ))?;
        let d = self.data;
        let o = self.opts;
        let (az, el) = (
            o.view_azimuth_deg.to_radians(),
            o.view_elevation_deg.to_radians(),
        );
        let cam = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
        let right = v_norm(v_cross([0.0, 0.0, 1.0], cam));
        let up = v_cross(cam, right);
        let scale_max = if d.max > 0.0 { d.max } else { 1.0 };
        // Vertices.
        let pos: Vec<Vec<V3>> = d
            .theta_o_deg
            .iter()
            .zip(&d.value)
            .map(|(&t, row)| {
                d.phi_o_deg
                    .iter()
                    .zip(row)
                    .map(|(&p, &v)| {
                        let dir = sph(t.min(LOBE_MAX_THETA_DEG).to_radians(), p.to_radians());
                        let r = v / scale_max;
                        [dir[0] * r, dir[1] * r, dir[2] * r]
                    })
                    .collect()
            })
            .collect();
        let wi = sph(o.theta_i_deg.to_radians(), o.phi_i_deg.to_radians());
        // Fit the scene (lobe, disc of radius 1.1, light arrow to 1.35) in the plot box.
        let mut pts2: Vec<(f64, f64)> = Vec::new();
        for row in &pos {
            for p in row {
                pts2.push((v_dot(*p, right), v_dot(*p, up)));
            }
        }
        for k in 0..64 {
            let a = k as f64 / 64.0 * 2.0 * PI;
            let p = [1.1 * a.cos(), 1.1 * a.sin(), 0.0];
            pts2.push((v_dot(p, right), v_dot(p, up)));
        }
        let lp = [1.35 * wi[0], 1.35 * wi[1], 1.35 * wi[2]];
        pts2.push((v_dot(lp, right), v_dot(lp, up)));
        pts2.push((0.0, 1.2 * up[2]));
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in &pts2 {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let bar_w = px(110.0);
        let (bx0, bx1, by0, by1) = (px(30.0), w - bar_w - px(20.0), px(60.0), h - px(30.0));
        let s = ((bx1 - bx0) / (x1 - x0)).min((by1 - by0) / (y1 - y0));
        let ox = (bx0 + bx1) / 2.0 - s * (x0 + x1) / 2.0;
        let oy = (by0 + by1) / 2.0 + s * (y0 + y1) / 2.0;
        let proj = |p: V3| -> (i32, i32) {
            (
                (ox + s * v_dot(p, right)).round() as i32,
                (oy - s * v_dot(p, up)).round() as i32,
            )
        };
        // The surface disc and the normal.
        let disc: Vec<(i32, i32)> = (0..96)
            .map(|k| {
                let a = k as f64 / 96.0 * 2.0 * PI;
                proj([1.1 * a.cos(), 1.1 * a.sin(), 0.0])
            })
            .collect();
        area.draw(&Polygon::new(
            disc.clone(),
            RGBColor(232, 232, 236).filled(),
        ))?;
        let mut ring = disc.clone();
        ring.push(disc[0]);
        area.draw(&PathElement::new(
            ring,
            RGBColor(170, 170, 180).stroke_width(sw(1)),
        ))?;
        for ax in [[1.1, 0.0, 0.0], [0.0, 1.1, 0.0]] {
            area.draw(&PathElement::new(
                vec![proj([-ax[0], -ax[1], 0.0]), proj(ax)],
                RGBColor(200, 200, 205).stroke_width(sw(1)),
            ))?;
        }
        area.draw(&PathElement::new(
            vec![proj([0.0, 0.0, 0.0]), proj([0.0, 0.0, 1.2])],
            MUTED.stroke_width(sw(1)),
        ))?;
        area.draw(&Text::new(
            "n",
            {
                let (x, y) = proj([0.0, 0.0, 1.24]);
                (x, y - pxi(4.0))
            },
            anchored(font_color(15.0, MUTED), HPos::Center, VPos::Bottom),
        ))?;
        // The light direction, drawn before the lobe so that the lobe hides what it covers.
        let light = RGBColor(213, 94, 0);
        let a = proj([1.35 * wi[0], 1.35 * wi[1], 1.35 * wi[2]]);
        let b = proj([0.0, 0.0, 0.0]);
        area.draw(&DashedPathElement::new(
            vec![a, b],
            pxi(8.0),
            pxi(5.0),
            light.stroke_width(sw(2)),
        ))?;
        // Quads, far to near (painter's algorithm), shaded by a headlight.
        let mut quads: Vec<(f64, [V3; 4], f64)> = Vec::new();
        for a in 0..pos.len() - 1 {
            for b in 0..pos[a].len() - 1 {
                let vals = [
                    d.value[a][b],
                    d.value[a + 1][b],
                    d.value[a + 1][b + 1],
                    d.value[a][b + 1],
                ];
                let (vmin, vmax) = vals
                    .iter()
                    .fold((f64::MAX, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
                // Skip quads collapsed onto the origin, and slivers between a lit vertex and
                // one where f_r drops to zero (at the horizon): they draw as stray lines.
                if vmax < 1e-4 * scale_max || (vmin < 1e-4 * scale_max && vmax > 0.05 * scale_max) {
                    continue;
                }
                let q = [pos[a][b], pos[a + 1][b], pos[a + 1][b + 1], pos[a][b + 1]];
                let depth = q.iter().map(|p| v_dot(*p, cam)).sum::<f64>() / 4.0;
                let val =
                    (d.value[a][b] + d.value[a + 1][b] + d.value[a + 1][b + 1] + d.value[a][b + 1])
                        / (4.0 * scale_max);
                quads.push((depth, q, val));
            }
        }
        quads.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, q, val) in &quads {
            let n = v_norm(v_cross(v_sub(q[2], q[0]), v_sub(q[3], q[1])));
            let shade = 0.5 + 0.5 * v_dot(n, cam).abs();
            let c = colormap(*val);
            let c = RGBColor(
                (c.0 as f64 * shade) as u8,
                (c.1 as f64 * shade) as u8,
                (c.2 as f64 * shade) as u8,
            );
            let poly: Vec<(i32, i32)> = q.iter().map(|p| proj(*p)).collect();
            // Two filled triangles (a quad seen edge-on may fold into a bow-tie), each skipped
            // when it covers less than a pixel, and no outlines: plotters draws stray lines
            // for such slivers. The 3x supersampling hides the seams.
            for tri in [[poly[0], poly[1], poly[2]], [poly[0], poly[2], poly[3]]] {
                let area2 = ((tri[1].0 - tri[0].0) as i64 * (tri[2].1 - tri[0].1) as i64
                    - (tri[2].0 - tri[0].0) as i64 * (tri[1].1 - tri[0].1) as i64)
                    .abs() as f64;
                if area2 < 2.0 * px(1.0) * px(1.0) {
                    continue;
                }
                area.draw(&Polygon::new(tri.to_vec(), c.filled()))?;
            }
        }
        area.draw(&Circle::new(a, pxi(6.0), light.filled()))?;
        area.draw(&Text::new(
            format!("light θi = {}°", o.theta_i_deg),
            (a.0, a.1 - pxi(10.0)),
            anchored(font_color(14.0, light), HPos::Center, VPos::Bottom),
        ))?;
        // Colour bar.
        let (cx0, cy0, cy1) = (
            (w - bar_w + px(10.0)) as i32,
            pxi(90.0),
            (h - px(60.0)) as i32,
        );
        let steps = (cy1 - cy0).max(1);
        for k in 0..steps {
            let t = 1.0 - k as f64 / steps as f64;
            area.draw(&Rectangle::new(
                [(cx0, cy0 + k), (cx0 + pxi(22.0), cy0 + k + 1)],
                colormap(t).filled(),
            ))?;
        }
        area.draw(&Rectangle::new(
            [(cx0, cy0), (cx0 + pxi(22.0), cy1)],
            INK.stroke_width(sw(1)),
        ))?;
        for k in 0..=4 {
            let t = k as f64 / 4.0;
            let y = cy1 - ((cy1 - cy0) as f64 * t) as i32;
            area.draw(&Text::new(
                fmt_tick(t * d.max),
                (cx0 + pxi(28.0), y),
                anchored(font(12.0), HPos::Left, VPos::Center),
            ))?;
        }
        area.draw(&Text::new(
            o.quantity.label().to_string(),
            (cx0 + pxi(11.0), cy0 - pxi(12.0)),
            anchored(font(12.0), HPos::Center, VPos::Bottom),
        ))?;
        area.draw(&Text::new(
            format!(
                "radius ∝ value; view az {}°, el {}°",
                o.view_azimuth_deg, o.view_elevation_deg
            ),
            (pxi(30.0), (h - px(14.0)) as i32),
            anchored(font_color(12.0, MUTED), HPos::Left, VPos::Center),
        ))?;
        Ok(())
    }
}
