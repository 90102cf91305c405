//! Torrance and Sparrow's Gaussian in the slope *angle*, isotropic and anisotropic.
//!
//! * D(m) = c exp(-(theta_m / m)^2) — K. E. Torrance and E. M. Sparrow, "Theory for
//!   Off-Specular Reflection from Roughened Surfaces", *JOSA* 57(9), 1105-1114, 1967
//!   (their P(alpha) = b exp(-c^2 alpha^2)); Cook and Torrance 1982 write exp(-(alpha/m)^2)
//!   with m the RMS slope. Lustre's anisotropic extension: exp(-theta_m^2 (cos^2 phi_m /
//!   m_x^2 + sin^2 phi_m / m_y^2)).                                                (T1)
//! * **Normalisation constant.** The papers leave the constant free; Lustre fixes it so that
//!   the integral of D(m) cos theta_m over the hemisphere is 1:
//!   c = 1 / I, I = int_0^{2 pi} int_0^{pi/2} exp(-theta^2 A(phi)) cos theta sin theta dtheta dphi,
//!   A(phi) = cos^2 phi / m_x^2 + sin^2 phi / m_y^2. The theta integral has no elementary
//!   closed form (it is an error function of complex argument), so it is computed at
//!   construction by composite Simpson's rule (800 panels on [0, min(pi/2, 9/sqrt A)]) and,
//!   when anisotropic, the trapezoidal rule in phi (96 nodes, spectrally accurate for a smooth
//!   periodic integrand). For small m, I -> pi m_x m_y (so c -> 1/(pi m^2), the Beckmann
//!   constant, since theta ~ tan theta).                                            (T2)
//! * **Smith masking.** No closed form exists either. Smith's Lambda follows from the
//!   projected-area identity cos theta_o (1 + Lambda(wo)) = int <wo, m> D(m) dm (Heitz 2014,
//!   the projected-area constraint with Smith's G1 = 1/(1 + Lambda)); Lustre tabulates that integral at
//!   construction as Lambda nu on 65 nodes of s = nu/(1 + nu), nu = cot theta_o / m(phi_o)
//!   with the projected roughness m(phi) = sqrt(cos^2 phi m_x^2 + sin^2 phi m_y^2) (Lambda
//!   varies on the scale of m near grazing; Lambda nu is bounded), times 9 nodes of phi_o on
//!   [0, pi/2] when anisotropic (by symmetry), and interpolates bilinearly.                       (T3)
//! * **Sampling.** No visible-normal sampler exists for this distribution; Lustre samples
//!   D(m) cos theta_m from a tabulated piecewise-constant density (96 cells in theta up to
//!   min(pi/2, 6 m), times 32 in phi when anisotropic, each uniform in cos theta and phi), and
//!   reports exactly that density as the pdf, so sampling is unbiased whatever the table's
//!   resolution.                                                                    (T4)

use super::Ndf;
use glam::{DVec2, DVec3};
use std::f64::consts::{FRAC_PI_2, PI};

const LT_THETA: usize = 65;
const LT_PHI: usize = 9;
const S_THETA: usize = 96;
const S_PHI: usize = 32;

#[derive(Clone, Debug)]
pub struct Gaussian {
    pub m_x: f64,
    pub m_y: f64,
    /// The normalisation constant c of Eq. (T2).
    pub norm: f64,
    isotropic: bool,
    /// Projected areas int <w, m> D(m) dm on the (theta_o, phi_o) grid, Eq. (T3).
    projected: Vec<f64>,
    /// Sampler cells, Eq. (T4).
    cell_theta_max: f64,
    cell_cdf: Vec<f64>,
    cell_pdf: Vec<f64>,
}

impl Gaussian {
    pub fn new(m_x: f64, m_y: f64) -> Gaussian {
        let m_x = m_x.max(super::MIN_ALPHA);
        let m_y = m_y.max(super::MIN_ALPHA);
        let isotropic = (m_x - m_y).abs() <= 1e-12 * m_x;
        let mut g = Gaussian {
            m_x,
            m_y,
            norm: 1.0,
            isotropic,
            projected: Vec::new(),
            cell_theta_max: 0.0,
            cell_cdf: Vec::new(),
            cell_pdf: Vec::new(),
        };
        g.norm = 1.0 / g.integral_d_cos();
        g.tabulate_projected_area();
        g.tabulate_sampler();
        g
    }

    /// The exponent's A(phi) of Eq. (T1) for a direction (x, y) (any length).
    #[inline]
    fn a_of(&self, x: f64, y: f64) -> f64 {
        let r2 = x * x + y * y;
        if r2 <= 0.0 {
            return 1.0 / (self.m_x * self.m_x);
        }
        (x * x / (self.m_x * self.m_x) + y * y / (self.m_y * self.m_y)) / r2
    }

    /// Eq. (T2), unnormalised: int D cos over the hemisphere with c = 1.
    fn integral_d_cos(&self) -> f64 {
        let theta_integral = |a: f64| {
            let hi = FRAC_PI_2.min(9.0 / a.sqrt());
            let n = 800;
            let h = hi / n as f64;
            let f = |t: f64| (-t * t * a).exp() * t.cos() * t.sin();
            let mut s = f(0.0) + f(hi);
            for i in 1..n {
                s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            s * h / 3.0
        };
        if self.isotropic {
            2.0 * PI * theta_integral(1.0 / (self.m_x * self.m_x))
        } else {
            let n = 96;
            let mut s = 0.0;
            for j in 0..n {
                let phi = 2.0 * PI * j as f64 / n as f64;
                s += theta_integral(self.a_of(phi.cos(), phi.sin()));
            }
            s * 2.0 * PI / n as f64
        }
    }

    /// Projected roughness m(phi) = sqrt(cos^2 phi m_x^2 + sin^2 phi m_y^2).
    #[inline]
    fn projected_m(&self, cos_phi: f64, sin_phi: f64) -> f64 {
        (cos_phi * cos_phi * self.m_x * self.m_x + sin_phi * sin_phi * self.m_y * self.m_y).sqrt()
    }

    /// Eq. (T3). The table holds Lambda * nu on a grid of s = nu / (1 + nu), where
    /// nu = cot theta_o / m(phi_o): Lambda varies on the scale of m near grazing and
    /// Lambda * nu is bounded on [0, 1], so a uniform grid in s resolves it for any m.
    fn tabulate_projected_area(&mut self) {
        // Quadrature nodes over the microfacet normals: midpoint in theta up to where D is
        // negligible (exp(-49)), midpoint in phi.
        let m_max = self.m_x.max(self.m_y);
        let theta_cut = FRAC_PI_2.min(7.0 * m_max);
        let (nt, np) = (96, 128);
        let (dt, dp) = (theta_cut / nt as f64, 2.0 * PI / np as f64);
        let mut nodes = Vec::with_capacity(nt * np);
        let mut total = 0.0;
        for i in 0..nt {
            let t = (i as f64 + 0.5) * dt;
            for j in 0..np {
                let p = (j as f64 + 0.5) * dp;
                let m = DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                let w = self.d(m) * t.sin() * dt * dp;
                total += w * m.z;
                nodes.push((m, w));
            }
        }
        let phis = if self.isotropic { 1 } else { LT_PHI };
        self.projected = Vec::with_capacity(LT_THETA * phis);
        for i in 0..LT_THETA {
            let s = i as f64 / (LT_THETA - 1) as f64;
            for j in 0..phis {
                if i == LT_THETA - 1 {
                    self.projected.push(0.0); // nu = infinity: normal incidence, Lambda = 0
                    continue;
                }
                let po = if phis == 1 {
                    0.0
                } else {
                    FRAC_PI_2 * j as f64 / (LT_PHI - 1) as f64
                };
                let nu = s / (1.0 - s);
                let cot = nu * self.projected_m(po.cos(), po.sin());
                let to = (1.0 / cot).atan(); // cot = 0 gives pi/2
                let wo = DVec3::new(to.sin() * po.cos(), to.sin() * po.sin(), to.cos());
                // Divide by the quadrature's own int D cos so that Lambda(normal) = 0 exactly.
                let area: f64 = nodes
                    .iter()
                    .map(|(m, w)| w * wo.dot(*m).max(0.0))
                    .sum::<f64>()
                    / total;
                // Lambda nu = (area - cos)/cos * cot/m = (area - cos)/(sin m).
                let m_phi = self.projected_m(po.cos(), po.sin());
                self.projected
                    .push(((area - wo.z) / (to.sin() * m_phi)).max(0.0));
            }
        }
    }

    fn tabulate_sampler(&mut self) {
        let m_max = self.m_x.max(self.m_y);
        self.cell_theta_max = FRAC_PI_2.min(6.0 * m_max);
        let np = if self.isotropic { 1 } else { S_PHI };
        let dt = self.cell_theta_max / S_THETA as f64;
        let dp = 2.0 * PI / np as f64;
        let gl = [0.5 - 0.5 / 3f64.sqrt(), 0.5 + 0.5 / 3f64.sqrt()];
        let mut weights = Vec::with_capacity(S_THETA * np);
        for i in 0..S_THETA {
            for j in 0..np {
                // 2x2 Gauss-Legendre estimate of int_cell D cos dw (in theta, phi).
                let mut w = 0.0;
                for a in gl {
                    for b in gl {
                        let t = (i as f64 + a) * dt;
                        let p = (j as f64 + b) * dp;
                        let m = DVec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos());
                        w += self.d(m) * m.z * t.sin();
                    }
                }
                weights.push(w * 0.25 * dt * dp);
            }
        }
        let total: f64 = weights.iter().sum();
        self.cell_cdf = Vec::with_capacity(weights.len() + 1);
        self.cell_pdf = Vec::with_capacity(weights.len());
        let mut acc = 0.0;
        self.cell_cdf.push(0.0);
        for (k, w) in weights.iter().enumerate() {
            let i = k / np;
            let t0 = i as f64 * dt;
            let t1 = t0 + dt;
            let solid = (t0.cos() - t1.cos()) * dp;
            let p = w / total;
            acc += p;
            self.cell_cdf.push(acc);
            self.cell_pdf.push(p / solid);
        }
        let last = self.cell_cdf.len() - 1;
        self.cell_cdf[last] = 1.0;
    }

    /// Smith's Lambda from the table of Eq. (T3).
    fn lambda_tabulated(&self, w: DVec3) -> f64 {
        let r = (w.x * w.x + w.y * w.y).sqrt();
        if r <= 0.0 {
            return 0.0;
        }
        let (cp, sp) = (w.x.abs() / r, w.y.abs() / r);
        let nu = w.z / r / self.projected_m(cp, sp);
        let s = nu / (1.0 + nu);
        let fs = s * (LT_THETA - 1) as f64;
        let i0 = (fs.floor() as usize).min(LT_THETA - 2);
        let ts = fs - i0 as f64;
        let lambda_nu = if self.isotropic {
            self.projected[i0] * (1.0 - ts) + self.projected[i0 + 1] * ts
        } else {
            let phi = sp.atan2(cp);
            let fp = phi / FRAC_PI_2 * (LT_PHI - 1) as f64;
            let j0 = (fp.floor() as usize).min(LT_PHI - 2);
            let tp = fp - j0 as f64;
            let at = |i: usize, j: usize| self.projected[i * LT_PHI + j];
            let a = at(i0, j0) * (1.0 - tp) + at(i0, j0 + 1) * tp;
            let b = at(i0 + 1, j0) * (1.0 - tp) + at(i0 + 1, j0 + 1) * tp;
            a * (1.0 - ts) + b * ts
        };
        if nu > 0.0 {
            lambda_nu / nu
        } else {
            f64::INFINITY
        }
    }

    fn cell_of(&self, m: DVec3) -> Option<usize> {
        let r = (m.x * m.x + m.y * m.y).sqrt();
        let theta = r.atan2(m.z);
        if !(theta >= 0.0 && theta < self.cell_theta_max) || m.z <= 0.0 {
            return None;
        }
        let i = ((theta / self.cell_theta_max * S_THETA as f64) as usize).min(S_THETA - 1);
        let np = if self.isotropic { 1 } else { S_PHI };
        let mut phi = m.y.atan2(m.x);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let j = ((phi / (2.0 * PI) * np as f64) as usize).min(np - 1);
        Some(i * np + j)
    }
}

impl Ndf for Gaussian {
    fn set_alphas(&mut self, alpha_x: f64, alpha_y: f64) -> bool {
        *self = Gaussian::new(alpha_x, alpha_y);
        true
    }
    fn d(&self, m: DVec3) -> f64 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let r = (m.x * m.x + m.y * m.y).sqrt();
        let theta = r.atan2(m.z);
        self.norm * (-theta * theta * self.a_of(m.x, m.y)).exp() // Eq. (T1)
    }

    fn lambda(&self, w: DVec3) -> f64 {
        if w.z <= 0.0 {
            return f64::INFINITY;
        }
        self.lambda_tabulated(w) // Eq. (T3)
    }

    fn sample_wm(&self, _wo: DVec3, u: DVec2) -> DVec3 {
        // Eq. (T4): pick a cell by its probability, then uniform in cos theta and phi.
        let k = match self
            .cell_cdf
            .binary_search_by(|c| c.partial_cmp(&u.x).unwrap())
        {
            Ok(i) => i.min(self.cell_pdf.len() - 1),
            Err(i) => i.saturating_sub(1).min(self.cell_pdf.len() - 1),
        };
        let (c0, c1) = (self.cell_cdf[k], self.cell_cdf[k + 1]);
        let v = if c1 > c0 {
            ((u.x - c0) / (c1 - c0)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let np = if self.isotropic { 1 } else { S_PHI };
        let (i, j) = (k / np, k % np);
        let dt = self.cell_theta_max / S_THETA as f64;
        let (z0, z1) = ((i as f64 * dt).cos(), ((i + 1) as f64 * dt).cos());
        let z = z0 + (z1 - z0) * v;
        let phi = 2.0 * PI * (j as f64 + u.y) / np as f64;
        let s = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    fn pdf_wm(&self, _wo: DVec3, wm: DVec3) -> f64 {
        self.cell_of(wm).map_or(0.0, |k| self.cell_pdf[k])
    }

    fn alpha(&self) -> (f64, f64) {
        (self.m_x, self.m_y)
    }

    fn samples_visible_normals(&self) -> bool {
        false
    }
}
