//! Directional albedo by adaptive cubature, independent of the model's sampler.
//!
//! rho(wo) = int f_r(wo, wi) cos theta_i dwi over the hemisphere of light directions, in
//! (theta, phi) with the sin theta weight. The hemisphere starts as 32 x 64 cells; each
//! cell is estimated with the 2 x 2 Gauss-Legendre rule and split in four while the split
//! changes its estimate by more than its share of the tolerance and by more than 0.01% of
//! itself, down to 8 levels (a glossy lobe at grazing incidence is a few sub-cells wide at
//! the deepest level). Delta lobes are added from their sampler weights, which are exact.

use lustre_core::brdf::{Brdf, EvalContext};
use lustre_core::math::Vec3;
use lustre_core::LobeFlags;
use lustre_models::albedo::delta_albedo;
use std::f64::consts::PI;

/// Absolute tolerance of the smooth part, shared out over the starting cells.
const TOLERANCE: f64 = 1e-4;
const RELATIVE: f64 = 1e-4;
const MAX_DEPTH: u32 = 8;
const CELLS: (usize, usize) = (32, 64);
/// The 2-point Gauss-Legendre nodes on [0, 1].
const GL: [f64; 2] = [0.211_324_865_405_187_1, 0.788_675_134_594_812_9];

/// Directional albedo per channel: the adaptive cubature of the smooth lobes plus the delta
/// lobes' reflectance. Deterministic; its error is below 2e-3 up to 89 degrees, where a
/// glossy lobe is a fraction of a degree wide in azimuth (tested against a stratified
/// reference with a million directions).
pub fn accurate_albedo(brdf: &dyn Brdf, wo: Vec3, ctx: &EvalContext) -> [f64; 3] {
    let f = projected(brdf, wo, ctx);
    let mut total = integrate(&f, [0.0, 0.5 * PI], [0.0, 2.0 * PI], CELLS, TOLERANCE);
    if brdf.lobes().contains(LobeFlags::SPECULAR) {
        let d = delta_albedo(brdf, wo, ctx);
        for c in 0..3 {
            total[c] += d[c];
        }
    }
    total
}

/// f_r(wo, wi) cos theta_i sin theta_i as a function of wi's (theta, phi).
pub(crate) fn projected<'a>(
    brdf: &'a dyn Brdf,
    wo: Vec3,
    ctx: &'a EvalContext,
) -> impl Fn(f64, f64) -> [f64; 3] + 'a {
    move |theta: f64, phi: f64| -> [f64; 3] {
        let (st, ct) = theta.sin_cos();
        let wi = Vec3::new((st * phi.cos()) as f32, (st * phi.sin()) as f32, ct as f32);
        let v = brdf.eval(wo, wi, ctx);
        let w = ct.max(0.0) * st;
        [v[0] as f64 * w, v[1] as f64 * w, v[2] as f64 * w]
    }
}

/// The adaptive cubature of `f(theta, phi)` over a rectangle, starting from `cells` and
/// sharing the absolute tolerance `tol` among them.
pub(crate) fn integrate(
    f: &impl Fn(f64, f64) -> [f64; 3],
    theta: [f64; 2],
    phi: [f64; 2],
    cells: (usize, usize),
    tol: f64,
) -> [f64; 3] {
    let (nt, np) = cells;
    let (dt, dp) = (
        (theta[1] - theta[0]) / nt as f64,
        (phi[1] - phi[0]) / np as f64,
    );
    let cell_tol = tol / (nt * np) as f64;
    let mut total = [0.0; 3];
    for i in 0..nt {
        for j in 0..np {
            let cell = Cell {
                t0: theta[0] + i as f64 * dt,
                t1: theta[0] + (i + 1) as f64 * dt,
                p0: phi[0] + j as f64 * dp,
                p1: phi[0] + (j + 1) as f64 * dp,
            };
            let coarse = cell.rule(f);
            let r = cell.refine(f, coarse, cell_tol, MAX_DEPTH);
            for c in 0..3 {
                total[c] += r[c];
            }
        }
    }
    total
}

#[derive(Clone, Copy)]
struct Cell {
    t0: f64,
    t1: f64,
    p0: f64,
    p1: f64,
}

impl Cell {
    fn rule(&self, f: &impl Fn(f64, f64) -> [f64; 3]) -> [f64; 3] {
        let area = (self.t1 - self.t0) * (self.p1 - self.p0) / 4.0;
        let mut s = [0.0; 3];
        for a in GL {
            for b in GL {
                let v = f(
                    self.t0 + a * (self.t1 - self.t0),
                    self.p0 + b * (self.p1 - self.p0),
                );
                for c in 0..3 {
                    s[c] += v[c] * area;
                }
            }
        }
        s
    }

    fn quarters(&self) -> [Cell; 4] {
        let (tm, pm) = (0.5 * (self.t0 + self.t1), 0.5 * (self.p0 + self.p1));
        [
            Cell {
                t1: tm,
                p1: pm,
                ..*self
            },
            Cell {
                t0: tm,
                p1: pm,
                ..*self
            },
            Cell {
                t1: tm,
                p0: pm,
                ..*self
            },
            Cell {
                t0: tm,
                p0: pm,
                ..*self
            },
        ]
    }

    fn refine(
        &self,
        f: &impl Fn(f64, f64) -> [f64; 3],
        coarse: [f64; 3],
        tol: f64,
        depth: u32,
    ) -> [f64; 3] {
        let parts = self.quarters().map(|q| (q, q.rule(f)));
        let mut fine = [0.0; 3];
        for (_, r) in &parts {
            for c in 0..3 {
                fine[c] += r[c];
            }
        }
        let change = (0..3)
            .map(|c| (fine[c] - coarse[c]).abs())
            .fold(0.0, f64::max);
        let size = fine.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if depth == 0 || change <= tol || change <= RELATIVE * size {
            return fine;
        }
        let mut out = [0.0; 3];
        for (q, r) in parts {
            let v = q.refine(f, r, tol / 4.0, depth - 1);
            for c in 0..3 {
                out[c] += v[c];
            }
        }
        out
    }
}
