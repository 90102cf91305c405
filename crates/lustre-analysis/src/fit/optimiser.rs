//! The optimiser: Levenberg-Marquardt with Marquardt's scaling, box projection and an active
//! set, plus the Halton points that seed the deterministic restarts (see the module page of
//! [`super`]).

use super::*;

/// The Halton sequence's coordinate: the radical inverse of `i` in a prime base.
pub(super) use lustre_core::sampling::radical_inverse;

/// The bases of the Halton coordinates, one per fitted parameter.
pub(super) const PRIMES: [u64; 24] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89,
];

/// Solve the symmetric system `a x = b` (n x n, row-major) by Gaussian elimination with
/// partial pivoting. None when singular.
pub(super) fn solve(mut a: Vec<f64>, mut b: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    for col in 0..n {
        let piv =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[piv * n + col].abs() < 1e-300 {
            return None;
        }
        if piv != col {
            for k in 0..n {
                a.swap(piv * n + k, col * n + k);
            }
            b.swap(piv, col);
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            if f != 0.0 {
                for k in col..n {
                    a[row * n + k] -= f * a[col * n + k];
                }
                b[row] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let mut s = b[row];
        for k in row + 1..n {
            s -= a[row * n + k] * x[k];
        }
        x[row] = s / a[row * n + row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

pub(super) struct Descent {
    pub(super) t: Vec<f64>,
    pub(super) cost: f64,
    pub(super) sensitive: Vec<bool>,
}

/// Forward-difference Jacobian (columns), stepping backwards at the upper bound.
pub(super) fn jacobian(p: &Problem, t: &[f64], r: &[f64]) -> Vec<Vec<f64>> {
    const H: f64 = 1e-5;
    (0..t.len())
        .map(|j| {
            let mut tt = t.to_vec();
            let h = if t[j] + H <= 1.0 { H } else { -H };
            tt[j] += h;
            let r2 = p.residuals(&tt);
            r2.iter().zip(r).map(|(a, b)| (a - b) / h).collect()
        })
        .collect()
}

pub(super) fn levenberg_marquardt(p: &Problem, t0: Vec<f64>, max_iterations: usize) -> Descent {
    let k = t0.len();
    let mut t = t0;
    let mut r = p.residuals(&t);
    let mut cost = half_sq(&r);
    let mut lambda = 1e-3;
    let mut sensitive = vec![true; k];
    for _ in 0..max_iterations {
        let jac = jacobian(p, &t, &r);
        let mut a = vec![0.0; k * k];
        let mut g = vec![0.0; k];
        for i in 0..k {
            g[i] = jac[i].iter().zip(&r).map(|(x, y)| x * y).sum();
            for j in i..k {
                let v: f64 = jac[i].iter().zip(&jac[j]).map(|(x, y)| x * y).sum();
                a[i * k + j] = v;
                a[j * k + i] = v;
            }
        }
        for i in 0..k {
            sensitive[i] = a[i * k + i] > 0.0;
        }
        // The active set: unknowns free to move this iteration.
        let free: Vec<usize> = (0..k)
            .filter(|&i| {
                sensitive[i] && !((t[i] <= 0.0 && g[i] > 0.0) || (t[i] >= 1.0 && g[i] < 0.0))
            })
            .collect();
        if free.is_empty() {
            break;
        }
        let m = free.len();
        let mut improved = false;
        let mut converged = false;
        for _ in 0..12 {
            let mut aa = vec![0.0; m * m];
            let mut bb = vec![0.0; m];
            for (ii, &i) in free.iter().enumerate() {
                bb[ii] = -g[i];
                for (jj, &j) in free.iter().enumerate() {
                    aa[ii * m + jj] = a[i * k + j];
                }
                aa[ii * m + ii] += lambda * a[i * k + i] + 1e-12;
            }
            let Some(delta) = solve(aa, bb, m) else {
                lambda *= 10.0;
                continue;
            };
            let mut tn = t.clone();
            for (ii, &i) in free.iter().enumerate() {
                tn[i] = (t[i] + delta[ii]).clamp(0.0, 1.0);
            }
            let step: f64 = tn
                .iter()
                .zip(&t)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let rn = p.residuals(&tn);
            let cn = half_sq(&rn);
            if cn < cost {
                let rel = (cost - cn) / cost.max(1e-300);
                t = tn;
                r = rn;
                cost = cn;
                lambda = (lambda / 3.0).max(1e-12);
                improved = true;
                if rel < 1e-9 || step < 1e-10 || cost < 1e-24 * r.len() as f64 {
                    converged = true;
                }
                break;
            }
            if step < 1e-12 {
                converged = true;
                break;
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                converged = true;
                break;
            }
        }
        if converged || !improved || cost == 0.0 {
            break;
        }
    }
    Descent { t, cost, sensitive }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    pub(super) fn solver_solves() {
        let x = solve(vec![4.0, 1.0, 1.0, 3.0], vec![1.0, 2.0], 2).unwrap();
        assert!((4.0 * x[0] + x[1] - 1.0).abs() < 1e-12);
        assert!((x[0] + 3.0 * x[1] - 2.0).abs() < 1e-12);
    }
}
