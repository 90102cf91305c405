//! Special functions the models need, in `f64`: the error function, its complement and its
//! inverse, ln Gamma and the chi-square distribution, and a small complex type for Fresnel's
//! equations with an absorbing medium. They live once, here, for every crate above the
//! models (the tracer's environment sampler tests read `chi2_cdf` too).
//!
//! `ln_gamma` is Stirling's series shifted up by the recurrence (HTSG's series reads it for
//! ln m!); `chi2_cdf` is the regularised incomplete gamma P(k/2, x/2), by its series or its
//! continued fraction, which the samplers' chi-square tests turn into p-values.
//!
//! `erfc` sums erf's series near 0 and Laplace's continued fraction beyond (relative error
//! below 1e-13, tested against reference values); HTSG's shadowing and Beckmann's Smith
//! Lambda both read it. `erf_inv` starts from M. Giles'
//! single-precision approximation ("Approximating the erfinv function", GPU Computing Gems
//! Jade, 2011) and polishes it with two Newton steps on `erf`, so that `erf(erf_inv(x)) = x`
//! to the accuracy of `erf` itself (the Beckmann visible-normal sampler relies on that
//! consistency).

use std::f64::consts::PI;

const SQRT_PI: f64 = 1.772_453_850_905_516;

/// The complementary error function, relative error below 1e-13 for every x (tested against
/// reference values to 17 digits).
///
/// For 0 <= x < 1.5: erf from its series with positive terms (Abramowitz and Stegun 7.1.6),
/// erf(x) = 2/sqrt(pi) e^(-x^2) sum_n 2^n x^(2n+1) / (1 3 5 ... (2n+1)), at most 25 terms,
/// and erfc = 1 - erf. For x >= 1.5: Laplace's continued fraction (A&S 7.1.14),
/// erfc(x) = e^(-x^2)/sqrt(pi) / (x + (1/2)/(x + 1/(x + (3/2)/(x + ...)))), evaluated by
/// the modified Lentz method, at most ~90 levels (fewer as x grows: 33 at x = 3). Negative x: erfc(x) = 2 - erfc(-x).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 1.5 {
        let x2 = x * x;
        let (mut term, mut sum, mut n) = (x, x, 0.0);
        loop {
            n += 1.0;
            term *= 2.0 * x2 / (2.0 * n + 1.0);
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        return 1.0 - 2.0 / SQRT_PI * (-x2).exp() * sum;
    }
    if x > 27.3 {
        return 0.0; // below the smallest f64
    }
    let tiny = 1e-300;
    let (mut f, mut c, mut d) = (x, x, 0.0f64);
    for n in 1..200 {
        let a = 0.5 * n as f64;
        d = x + a * d;
        if d.abs() < tiny {
            d = tiny;
        }
        d = 1.0 / d;
        c = x + a / c;
        if c.abs() < tiny {
            c = tiny;
        }
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (-x * x).exp() / (SQRT_PI * f)
}

/// Error function.
pub fn erf(x: f64) -> f64 {
    1.0 - erfc(x)
}

/// Inverse error function on (-1, 1); clamps to +-6 at the ends.
pub fn erf_inv(x: f64) -> f64 {
    if x <= -1.0 {
        return -6.0;
    }
    if x >= 1.0 {
        return 6.0;
    }
    let mut w = -((1.0 - x) * (1.0 + x)).ln();
    let mut p;
    if w < 5.0 {
        w -= 2.5;
        p = 2.810_226_36e-08;
        p = 3.432_739_39e-07 + p * w;
        p = -3.523_387_7e-06 + p * w;
        p = -4.391_506_54e-06 + p * w;
        p = 0.000_218_580_87 + p * w;
        p = -0.001_253_725_03 + p * w;
        p = -0.004_177_681_64 + p * w;
        p = 0.246_640_727 + p * w;
        p = 1.501_409_41 + p * w;
    } else {
        w = w.sqrt() - 3.0;
        p = -0.000_200_214_257;
        p = 0.000_100_950_558 + p * w;
        p = 0.001_349_343_22 + p * w;
        p = -0.003_673_428_44 + p * w;
        p = 0.005_739_507_73 + p * w;
        p = -0.007_622_461_3 + p * w;
        p = 0.009_438_870_47 + p * w;
        p = 1.001_674_06 + p * w;
        p = 2.832_976_82 + p * w;
    }
    let mut y = p * x;
    // Newton on erf(y) - x; d erf / dy = 2/sqrt(pi) exp(-y^2).
    for _ in 0..2 {
        let d = 2.0 / PI.sqrt() * (-y * y).exp();
        if d <= 1e-300 {
            break;
        }
        y -= (erf(y) - x) / d;
    }
    y.clamp(-6.0, 6.0)
}

/// ln Gamma(x) for x > 0: Stirling's series to the x^-9 term for x >= 15 (truncation error
/// below 3e-16 there), shifted up by the recurrence Gamma(x + 1) = x Gamma(x) below.
pub fn ln_gamma(x: f64) -> f64 {
    let mut x = x;
    let mut shift = 0.0;
    while x < 15.0 {
        shift += x.ln();
        x += 1.0;
    }
    let r = 1.0 / x;
    let r2 = r * r;
    let series = r
        * (1.0 / 12.0
            - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 * (1.0 / 1680.0 - r2 / 1188.0))));
    (x - 0.5) * x.ln() - x + 0.5 * (2.0 * PI).ln() + series - shift
}

/// The chi-square distribution function with `k` degrees of freedom at `x`: P(k/2, x/2).
pub fn chi2_cdf(x: f64, k: f64) -> f64 {
    lower_gamma_regularized(k / 2.0, x / 2.0)
}

/// The regularised lower incomplete gamma function P(a, x) = gamma(a, x) / Gamma(a): its
/// series below x = a + 1, the continued fraction of the upper function (Lentz) above.
pub fn lower_gamma_regularized(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x < a + 1.0 {
        // Series.
        let mut sum = 1.0 / a;
        let mut term = sum;
        let mut n = a;
        for _ in 0..10_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        sum * (-x + a * x.ln() - ln_gamma(a)).exp()
    } else {
        // Continued fraction (Lentz) for the upper function.
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        1.0 - (-x + a * x.ln() - ln_gamma(a)).exp() * h
    }
}

/// A complex number, only as much of one as Fresnel's equations need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Complex {
        Complex { re, im }
    }
    pub fn real(re: f64) -> Complex {
        Complex { re, im: 0.0 }
    }
    pub fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    /// Principal square root (non-negative real part).
    pub fn sqrt(self) -> Complex {
        let r = self.norm2().sqrt();
        if r == 0.0 {
            return Complex::real(0.0);
        }
        let re = (0.5 * (r + self.re)).max(0.0).sqrt();
        let im = (0.5 * (r - self.re)).max(0.0).sqrt();
        Complex::new(re, if self.im < 0.0 { -im } else { im })
    }
}

impl std::ops::Add for Complex {
    type Output = Complex;
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
}

impl std::ops::Sub for Complex {
    type Output = Complex;
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
}

impl std::ops::Mul for Complex {
    type Output = Complex;
    fn mul(self, o: Complex) -> Complex {
        Complex::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl std::ops::Div for Complex {
    type Output = Complex;
    fn div(self, o: Complex) -> Complex {
        let d = o.norm2();
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_cdf_known_values() {
        // chi2 with 1 dof at 3.841 is the 95% point; with 10 dof at 18.307.
        assert!((chi2_cdf(3.841, 1.0) - 0.95).abs() < 1e-3);
        assert!((chi2_cdf(18.307, 10.0) - 0.95).abs() < 1e-3);
        assert!((chi2_cdf(2.0, 2.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn erfc_matches_reference_values() {
        // Reference: CPython's math.erfc (correctly rounded to ~1 ulp), 17 digits.
        for (x, e) in [
            (-1.0, 1.842700792949715),
            (0.0, 1.0),
            (0.1, 0.8875370839817152),
            (0.5, 0.4795001221869535),
            (1.0, 0.15729920705028513),
            (1.5, 0.033894853524689274),
            (1.999, 0.004698443348629488),
            (2.0, 0.004677734981047265),
            (2.5, 0.0004069520174449589),
            (3.0, 2.2090496998585438e-05),
            (4.0, 1.541725790028002e-08),
            (6.0, 2.1519736712498916e-17),
            (10.0, 2.088487583762545e-45),
            (20.0, 5.3958656116079005e-176),
            (26.0, 5.663192408856143e-296),
        ] {
            let v = erfc(x);
            assert!(
                ((v - e) / e).abs() < 1e-13,
                "erfc({x}) = {v:e}, expected {e:e}"
            );
        }
        assert_eq!(erfc(30.0), 0.0);
        assert!(erfc(f64::NAN).is_nan());
    }

    #[test]
    fn erf_known_values() {
        // Abramowitz & Stegun Table 7.1.
        for (x, e) in [
            (0.0, 0.0),
            (0.5, 0.520_499_877_8),
            (1.0, 0.842_700_792_9),
            (2.0, 0.995_322_265_0),
            (-1.0, -0.842_700_792_9),
        ] {
            assert!((erf(x) - e).abs() < 2e-7, "erf({x}) = {}", erf(x));
        }
    }

    #[test]
    fn erf_inv_round_trip() {
        for i in 1..200 {
            let x = -1.0 + i as f64 / 100.0;
            let y = erf_inv(x);
            assert!((erf(y) - x).abs() < 1e-9, "x = {x}");
        }
    }

    #[test]
    fn complex_sqrt_squares_back() {
        for z in [
            Complex::new(-3.0, 0.5),
            Complex::new(2.0, -1.0),
            Complex::new(-1.0, 0.0),
        ] {
            let s = z.sqrt();
            let b = s * s;
            assert!((b.re - z.re).abs() < 1e-12 && (b.im - z.im).abs() < 1e-12);
        }
    }
}
