//! The wave-optical sum of HTSG's directional-diffuse term: g, the series D of Eq. (78) with
//! its proven truncation, and the rough-surface limit that replaces it for large g.

use super::{G_BLEND_END, G_ROUGH, SERIES_EPS};
use crate::special::ln_gamma;
use std::f64::consts::PI;

/// Size of the tables of ln m and ln m! (the series rarely needs m beyond ~1200).
pub(super) const LN_TABLE: usize = 2048;

pub(super) fn ln_tables() -> &'static (Vec<f64>, Vec<f64>) {
    static T: std::sync::OnceLock<(Vec<f64>, Vec<f64>)> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let ln: Vec<f64> = (0..LN_TABLE).map(|m| (m as f64).ln()).collect();
        let mut fact = vec![0.0; LN_TABLE];
        for m in 1..LN_TABLE {
            fact[m] = fact[m - 1] + ln[m];
        }
        (ln, fact)
    })
}

/// ln m for a positive integer m (tabulated below 2048).
#[inline]
pub(super) fn ln_int(m: f64) -> f64 {
    if m < LN_TABLE as f64 {
        ln_tables().0[m as usize]
    } else {
        m.ln()
    }
}

/// ln m! for a non-negative integer m (tabulated below 2048, else [`ln_gamma`]).
#[inline]
pub(super) fn ln_factorial(m: f64) -> f64 {
    if m < LN_TABLE as f64 {
        ln_tables().1[m as usize]
    } else {
        ln_gamma(m + 1.0)
    }
}

/// g = [2 pi sigma (cos theta_i + cos theta_r) / lambda]^2, Eq. (79): the surface's
/// roughness seen by the wave, in phase units squared.
#[inline]
pub fn g_of(sigma: f64, cos_i: f64, cos_r: f64, lambda_um: f64) -> f64 {
    let p = 2.0 * PI * sigma * (cos_i + cos_r) / lambda_um;
    p * p
}

/// How D's sum was evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Series {
    /// sum_{m>=1} g^m e^(-g) / (m! m) e^(-a/m), or its rough limit e^(-a/g)/g.
    pub value: f64,
    /// Terms of the series evaluated (0 when only the rough limit was used).
    pub terms: u32,
    /// Weight of the rough limit: 0 = series only, 1 = rough limit only, between: blend.
    pub rough_weight: f64,
}

/// The series of Eq. (78) without its prefactor, with a = v_xy^2 tau^2 / 4:
/// S(g, a) = sum_{m>=1} t_m, t_m = g^m e^(-g) / (m! m) e^(-a/m), to relative accuracy `eps`.
///
/// In log space, ln t_m = m ln g - g - ln Gamma(m+1) - ln m - a/m (ln m and ln m! from
/// tables below m = 2048, [`ln_gamma`] above). ln t_m is concave in m
/// (its second difference is ln[(m+1)^3 / (m (m+2)^2)] - 2a/(m(m+1)(m+2)) < 0), so the
/// terms rise to one peak (near m = g, later when a is large) and fall. The sum starts at
/// the peak (found by bisection on the sign of ln t_{m+1} - ln t_m), walks outward in both
/// directions, and stops on each side once the geometric bound on everything beyond,
/// t r / (1 - r) with r the current term ratio (the ratios only shrink away from the peak,
/// by concavity), is below eps times the sum so far. Cost: about 2 sqrt(2 g ln(1/eps)) + 2
/// terms, one exp each.
pub fn series(g: f64, a: f64, eps: f64) -> Series {
    let none = Series {
        value: 0.0,
        terms: 0,
        rough_weight: 0.0,
    };
    if !(g > 0.0) || !g.is_finite() || !(a >= 0.0) {
        return none;
    }
    let ln_g = g.ln();
    // ln t_{m+1} - ln t_m (m a positive integer).
    let step = |m: f64| -> f64 { ln_g - 2.0 * ln_int(m + 1.0) + ln_int(m) + a / (m * (m + 1.0)) };
    // The peak: the smallest m >= 1 with step(m) <= 0.
    let peak = if step(1.0) <= 0.0 {
        1.0
    } else {
        let mut lo = 1.0f64; // step(lo) > 0
        let mut hi = (2.0 * g).max(a.sqrt()).max(2.0).ceil();
        while step(hi) > 0.0 {
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 1.0 {
            let mid = (0.5 * (lo + hi)).floor();
            if step(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    };
    let ln_peak = peak * ln_g - g - ln_factorial(peak) - ln_int(peak) - a / peak; // Eq. (78)
    if ln_peak < -745.0 {
        // Every term underflows (far from the lobe): the sum is below 1e-300.
        return Series { terms: 1, ..none };
    }
    // Terms are summed relative to the peak term (t = t_m / t_peak), then scaled back; each
    // step multiplies by the ratio r = e^(step), one exp per term.
    let mut sum = 1.0;
    let mut terms = 1u32;
    // Upward.
    let (mut m, mut t) = (peak, 1.0f64);
    loop {
        let d = step(m);
        let r = d.exp();
        if r < 1.0 && t * r / (1.0 - r) <= eps * sum {
            break;
        }
        if !d.is_finite() || terms > 1_000_000 {
            break; // a guard: cannot happen for finite g and a
        }
        t *= r;
        m += 1.0;
        sum += t;
        terms += 1;
    }
    // Downward.
    let (mut m, mut t) = (peak, 1.0f64);
    while m > 1.0 {
        let r = (-step(m - 1.0)).exp(); // t_{m-1} / t_m
        if r < 1.0 && t * r / (1.0 - r) <= eps * sum {
            break;
        }
        t *= r;
        m -= 1.0;
        sum += t;
        terms += 1;
    }
    Series {
        value: sum * ln_peak.exp(),
        terms,
        rough_weight: 0.0,
    }
}

/// The rough-surface limit of the series (g >> 1): the Poisson weights g^m e^(-g)/m!
/// concentrate at m = g, so S(g, a) -> e^(-a/g) / g. With g = sigma^2 v_z^2 and
/// a = v_xy^2 tau^2 / 4 this is exp(-tau^2 tan^2(theta_h) / (4 sigma^2)) / g: Beckmann's
/// slope distribution with m = 2 sigma / tau (Beckmann and Spizzichino 1963, Sec. 5.3).
#[inline]
pub fn rough_limit(g: f64, a: f64) -> f64 {
    (-a / g).exp() / g
}

/// S(g, a) as the model evaluates it: the series below [`G_ROUGH`], the rough limit above
/// [`G_BLEND_END`], a linear blend in between (continuous in g).
pub fn d_sum(g: f64, a: f64) -> Series {
    if !(g > 0.0) {
        return Series {
            value: 0.0,
            terms: 0,
            rough_weight: 0.0,
        };
    }
    if g < G_ROUGH {
        return series(g, a, SERIES_EPS);
    }
    let rough = rough_limit(g, a);
    if g >= G_BLEND_END {
        return Series {
            value: rough,
            terms: 0,
            rough_weight: 1.0,
        };
    }
    let s = series(g, a, SERIES_EPS);
    let w = (g - G_ROUGH) / (G_BLEND_END - G_ROUGH);
    Series {
        value: (1.0 - w) * s.value + w * rough,
        terms: s.terms,
        rough_weight: w,
    }
}
