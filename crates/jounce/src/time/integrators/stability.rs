//! Stability limits of the explicit methods: the largest step for which the one-step map of the
//! linearisation is not expanding.

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use faer::{c64, Mat};

/// The largest `h` with `|R(h·λ)| ≤ 1` for every eigenvalue, for a stability function `R`.
fn limit_from_eigenvalues(lambdas: &[c64], r: impl Fn(c64) -> f64) -> f64 {
    let lmax = lambdas.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if lmax == 0.0 {
        return f64::INFINITY;
    }
    largest_stable_step(
        |h| lambdas.iter().all(|l| r(*l * h) <= 1.0 + 1e-10),
        4.0 / lmax,
        400,
        60,
    )
}

/// Scan `h = unit·i/100` for i = 1…`scan` until `stable(h)` fails, then bisect `bisect` times
/// between the last stable and the first unstable step; infinity if every scanned step is stable.
fn largest_stable_step(stable: impl Fn(f64) -> bool, unit: f64, scan: usize, bisect: usize) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.0);
    for i in 1..=scan {
        let h = unit * i as f64 / 100.0;
        if !stable(h) {
            hi = h;
            break;
        }
        lo = h;
    }
    if hi == 0.0 {
        return f64::INFINITY;
    }
    for _ in 0..bisect {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Stability limit of classical RK4 for the linear system `ẋ = A x`.
pub fn rk4_limit(a: &Mat<f64>) -> f64 {
    let Ok(ev) = a.eigenvalues() else {
        return f64::INFINITY;
    };
    limit_from_eigenvalues(&ev, |z| {
        let one = c64::new(1.0, 0.0);
        let z2 = z * z;
        (one + z + z2 * 0.5 + z2 * z / 6.0 + z2 * z2 / 24.0).norm()
    })
}

/// Stability limit of the explicit central-difference scheme used here, for the linear system
/// `q̈ = −A_k q − A_c q̇` (row-major `n×n` blocks of `a`): the largest `h` for which the spectral
/// radius of the scheme's one-step map is at most 1.
pub fn central_limit(a: &Mat<f64>) -> f64 {
    let s = a.nrows();
    let n = s / 2;
    let ak = Mat::<f64>::from_fn(n, n, |i, j| -a[(n + i, j)]);
    let ac = Mat::<f64>::from_fn(n, n, |i, j| -a[(n + i, n + j)]);
    let radius = |h: f64| -> f64 {
        // state [q, v½, a_prev]; v_est = v½ + h/2·a_prev; a = −Ak q − Ac v_est;
        // v½' = v½ + h·a; q' = q + h·v½'; a_prev' = a
        let mut t = Mat::<f64>::zeros(3 * n, 3 * n);
        for i in 0..n {
            for j in 0..n {
                // a row i
                let aq = -ak[(i, j)];
                let av = -ac[(i, j)];
                let aa = -ac[(i, j)] * h / 2.0;
                // a_prev'
                t[(2 * n + i, j)] = aq;
                t[(2 * n + i, n + j)] = av;
                t[(2 * n + i, 2 * n + j)] = aa;
                // v½'
                t[(n + i, j)] = h * aq;
                t[(n + i, n + j)] = (i == j) as u8 as f64 + h * av;
                t[(n + i, 2 * n + j)] = h * aa;
                // q'
                t[(i, j)] = (i == j) as u8 as f64 + h * h * aq;
                t[(i, n + j)] = h * ((i == j) as u8 as f64 + h * av);
                t[(i, 2 * n + j)] = h * h * aa;
            }
        }
        match t.eigenvalues() {
            Ok(ev) => ev.iter().map(|l| l.norm()).fold(0.0, f64::max),
            Err(_) => f64::INFINITY,
        }
    };
    let Ok(ev) = a.eigenvalues() else {
        return f64::INFINITY;
    };
    let wmax = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if wmax == 0.0 {
        return f64::INFINITY;
    }
    // Scan in steps of 3/(60·ω_max): the limit 2/ω of the undamped case is at i = 40.
    largest_stable_step(
        |h| radius(h) <= 1.0 + 1e-7,
        3.0 / wmax * 100.0 / 60.0,
        120,
        40,
    )
}
