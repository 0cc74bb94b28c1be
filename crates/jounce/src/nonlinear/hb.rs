//! Harmonic balance with pseudo-arclength continuation and Floquet stability.
//!
//! The periodic response to a [`Forcing`] at angular frequency ω is sought as
//! `q(t) = a₀ + Σ_{k=1..H} (a_k cos kωt + b_k sin kωt)` (file coordinates, every DOF). The
//! residual of the equations of motion in their compiled form `q̈ = a(t, q, q̇)`
//! ([`crate::time::system::System::accel`], every element law as the time domain evaluates it)
//! is balanced harmonic by harmonic, alternating frequency–time (AFT): the coefficients give
//! `q`, `q̇`, `q̈` at N equally spaced phases, the laws are evaluated there, and the residual
//! `r = q̈ − a` is projected back on 1, cos kωt, sin kωt by the N-point quadrature (exact for
//! trigonometric polynomials below degree N, so the aliasing of non-smooth laws is the only
//! error, controlled by N). The Jacobian comes from the time-domain tangents `∂a/∂q`, `∂a/∂q̇`
//! at the N phases (differenced, so lift-off and stops need no special code), projected the same
//! way; its ω column is differenced on the whole residual (a road's wheelbase delays depend on ω).
//!
//! Continuation: the branch `(X(s), ω(s))` is followed in pseudo-arclength `s` of scaled
//! variables (X over the start amplitude scale, ω over the range), predictor along the tangent,
//! Newton corrector on the residual plus the arclength condition; the step adapts to the Newton
//! count and to the turning of the tangent, so folds are passed and resolved. A fold is where the
//! ω component of the tangent changes sign; it is located at the vertex of the parabola ω(s)
//! through the three points around it.
//!
//! Stability (Floquet): the monodromy matrix of the variational equation `δẋ = A(t)·δx`,
//! `A = [[0, I], [∂a/∂q, ∂a/∂q̇]]` from the same N tangents (each held over its sample's
//! interval, `e^{A·Δt}` by scaling and squaring), its eigenvalues the Floquet multipliers; the solution is stable when all
//! lie inside the unit circle (to a tolerance). A real multiplier crossing +1 at a fold is the
//! fold; without a fold it is a branch point; crossing −1, a period doubling; a complex pair, a
//! Neimark–Sacker (torus) bifurcation.

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::Mat;
use serde::{Deserialize, Serialize};

use super::{Forcing, NonlinearError, Probe};
use crate::model::Model;
use crate::time::system::System;

/// Settings of a harmonic-balance continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct HbParams {
    /// Number of harmonics H (≥ 1).
    pub harmonics: usize,
    /// Time samples per period of the AFT (0: automatic, `max(64, 8H)` rounded up to even).
    pub samples: usize,
    /// Newton tolerance on the residual's norm relative to the forcing's, and on the update.
    pub tolerance: f64,
    /// Largest Newton iterations per point.
    pub max_iterations: usize,
    /// Largest continuation step in scaled arclength (the frequency range is 1).
    pub max_step: f64,
    /// Most continuation points.
    pub max_points: usize,
    /// Floquet multipliers above `1 + stability_tolerance` in modulus mark an unstable point.
    pub stability_tolerance: f64,
    /// Compute stability (Floquet multipliers).
    pub stability: bool,
}

impl Default for HbParams {
    /// H = 5, automatic samples, tolerance 1e-10, 20 iterations, steps ≤ 0.01 of the range,
    /// 20,000 points, multipliers 1e-6 outside the unit circle counted as unstable.
    fn default() -> Self {
        HbParams {
            harmonics: 5,
            samples: 0,
            tolerance: 1e-10,
            max_iterations: 20,
            max_step: 0.01,
            max_points: 20_000,
            stability_tolerance: 1e-6,
            stability: true,
        }
    }
}

/// A bifurcation found along the branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bifurcation {
    /// `fold`, `branch`, `period_doubling` or `neimark_sacker`.
    pub kind: String,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Index of the continuation point before it.
    pub index: usize,
}

/// The continued branch.
#[derive(Debug, Clone, PartialEq)]
pub struct HbBranch {
    /// Frequency of each point, Hz.
    pub frequency_hz: Vec<f64>,
    /// Fourier coefficients per point: `[a₀; a₁; b₁; …; a_H; b_H]`, each block one value per
    /// DOF (file coordinates).
    pub coefficients: Vec<Vec<f64>>,
    /// Stable per point (true when stability was not computed).
    pub stable: Vec<bool>,
    /// Largest Floquet multiplier modulus per point (0 when not computed).
    pub max_multiplier: Vec<f64>,
    /// Folds (turning points in frequency), located between points.
    pub folds: Vec<Bifurcation>,
    /// Other bifurcations (branch points, period doubling, Neimark–Sacker).
    pub bifurcations: Vec<Bifurcation>,
    /// Harmonics H.
    pub harmonics: usize,
    /// AFT samples per period.
    pub samples: usize,
    /// Newton iterations in total.
    pub iterations: usize,
}

/// The AFT machinery at one frequency: the compiled system, the phase tables.
struct Aft<'a> {
    model: &'a Model,
    forcing: &'a Forcing,
    n: usize,
    h: usize,
    ns: usize,
    /// cos kθ_j, sin kθ_j for k = 0..=H, j < N (θ_j = 2πj/N): `cs[k * ns + j]`.
    cos: Vec<f64>,
    sin: Vec<f64>,
}

impl<'a> Aft<'a> {
    fn new(model: &'a Model, forcing: &'a Forcing, h: usize, ns: usize) -> Self {
        let mut cos = vec![0.0; (h + 1) * ns];
        let mut sin = vec![0.0; (h + 1) * ns];
        for k in 0..=h {
            for j in 0..ns {
                let th = 2.0 * PI * (k * j) as f64 / ns as f64;
                cos[k * ns + j] = th.cos();
                sin[k * ns + j] = th.sin();
            }
        }
        Aft {
            model,
            forcing,
            n: model.n_dofs(),
            h,
            ns,
            cos,
            sin,
        }
    }

    fn size(&self) -> usize {
        self.n * (2 * self.h + 1)
    }

    fn system(&self, omega: f64) -> Result<System, NonlinearError> {
        self.forcing.system(self.model, omega / (2.0 * PI))
    }

    /// q, q̇, q̈ at sample j from coefficients X.
    fn state_at(
        &self,
        x: &[f64],
        omega: f64,
        j: usize,
        q: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
    ) {
        let n = self.n;
        q.copy_from_slice(&x[..n]);
        v.fill(0.0);
        a.fill(0.0);
        for k in 1..=self.h {
            let (c, s) = (self.cos[k * self.ns + j], self.sin[k * self.ns + j]);
            let kw = k as f64 * omega;
            let ac = &x[(2 * k - 1) * n..2 * k * n];
            let bs = &x[2 * k * n..(2 * k + 1) * n];
            for i in 0..n {
                q[i] += ac[i] * c + bs[i] * s;
                v[i] += kw * (-ac[i] * s + bs[i] * c);
                a[i] -= kw * kw * (ac[i] * c + bs[i] * s);
            }
        }
    }

    /// Residual R(X) at ω with `sys` built for ω.
    fn residual(&self, sys: &mut System, x: &[f64], omega: f64, r: &mut [f64]) {
        let n = self.n;
        let (mut q, mut v, mut a, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        r.fill(0.0);
        let period = 2.0 * PI / omega;
        for j in 0..self.ns {
            self.state_at(x, omega, j, &mut q, &mut v, &mut a);
            let t = period * j as f64 / self.ns as f64;
            sys.accel(t, &q, &v, &mut f);
            for i in 0..n {
                let e = a[i] - f[i];
                r[i] += e / self.ns as f64;
                for k in 1..=self.h {
                    let w = 2.0 / self.ns as f64;
                    r[(2 * k - 1) * n + i] += w * e * self.cos[k * self.ns + j];
                    r[2 * k * n + i] += w * e * self.sin[k * self.ns + j];
                }
            }
        }
    }

    /// Tangents ∂a/∂q, ∂a/∂q̇ (n×n each, row-major) at every sample.
    fn tangents(&self, sys: &mut System, x: &[f64], omega: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let mut kq = vec![0.0; self.ns * n * n];
        let mut kv = vec![0.0; self.ns * n * n];
        let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut f0, mut f1) = (vec![0.0; n], vec![0.0; n]);
        let period = 2.0 * PI / omega;
        let scale_q = x[..n].iter().fold(0.0f64, |m, y| m.max(y.abs())).max(1e-3);
        for j in 0..self.ns {
            self.state_at(x, omega, j, &mut q, &mut v, &mut a);
            let t = period * j as f64 / self.ns as f64;
            sys.accel(t, &q, &v, &mut f0);
            for l in 0..n {
                let dq = 1e-7 * scale_q.max(q[l].abs());
                let keep = q[l];
                q[l] += dq;
                sys.accel(t, &q, &v, &mut f1);
                q[l] = keep;
                for i in 0..n {
                    kq[j * n * n + i * n + l] = (f1[i] - f0[i]) / dq;
                }
                let dv = 1e-7 * (scale_q * omega).max(v[l].abs()).max(1e-6);
                let keep = v[l];
                v[l] += dv;
                sys.accel(t, &q, &v, &mut f1);
                v[l] = keep;
                for i in 0..n {
                    kv[j * n * n + i * n + l] = (f1[i] - f0[i]) / dv;
                }
            }
        }
        (kq, kv)
    }

    /// Jacobian dR/dX (size × size) from the tangents.
    fn jacobian_x(&self, kq: &[f64], kv: &[f64], omega: f64) -> Mat<f64> {
        let n = self.n;
        let m = self.size();
        let nb = 2 * self.h + 1;
        let mut jac = Mat::<f64>::zeros(m, m);
        // Basis φ_s and φ̇_s at sample j; projection weights P_p at sample j.
        let phi = |s: usize, j: usize| -> (f64, f64) {
            if s == 0 {
                return (1.0, 0.0);
            }
            let k = s.div_ceil(2);
            let kw = k as f64 * omega;
            let (c, sn) = (self.cos[k * self.ns + j], self.sin[k * self.ns + j]);
            if s % 2 == 1 {
                (c, -kw * sn)
            } else {
                (sn, kw * c)
            }
        };
        let weight = |p: usize, j: usize| -> f64 {
            if p == 0 {
                1.0 / self.ns as f64
            } else {
                phi(p, j).0 * 2.0 / self.ns as f64
            }
        };
        for j in 0..self.ns {
            let kqj = &kq[j * n * n..(j + 1) * n * n];
            let kvj = &kv[j * n * n..(j + 1) * n * n];
            for s in 0..nb {
                let (ph, dph) = phi(s, j);
                for p in 0..nb {
                    let w = weight(p, j);
                    if w == 0.0 {
                        continue;
                    }
                    for i in 0..n {
                        for l in 0..n {
                            let d = kqj[i * n + l] * ph + kvj[i * n + l] * dph;
                            if d != 0.0 {
                                jac[(p * n + i, s * n + l)] -= w * d;
                            }
                        }
                    }
                }
            }
        }
        for s in 1..nb {
            let k = s.div_ceil(2) as f64;
            for i in 0..n {
                jac[(s * n + i, s * n + i)] -= k * k * omega * omega;
            }
        }
        jac
    }

    /// Floquet multipliers of the solution with tangents `kq`, `kv` at ω.
    fn multipliers(&self, kq: &[f64], kv: &[f64], omega: f64) -> Vec<faer::c64> {
        let n = self.n;
        let d = 2 * n;
        let period = 2.0 * PI / omega;
        let dt = period / self.ns as f64;
        let mut phi = Mat::<f64>::identity(d, d);
        let mut amat = Mat::<f64>::zeros(d, d);
        for j in 0..self.ns {
            for i in 0..n {
                amat[(i, n + i)] = 1.0;
                for l in 0..n {
                    amat[(n + i, l)] = kq[j * n * n + i * n + l];
                    amat[(n + i, n + l)] = kv[j * n * n + i * n + l];
                }
            }
            // Sample j is the midpoint of its interval [t_j − dt/2, t_j + dt/2]; the period is
            // covered once. e^{A·dt} by scaling and squaring (the tires make ‖A‖·dt large at
            // low frequency).
            let step = expm_pade7(&(&amat * dt));
            phi = &step * &phi;
        }
        phi.eigenvalues().unwrap_or_default()
    }
}

/// `e^A` by the [7/7] Padé approximant with scaling and squaring (Higham 2005: ‖A‖₁ ≤ 0.95
/// after scaling gives a backward error at rounding level): four products and one LU solve
/// before the squarings, against ≈ 18 products for the Taylor series of
/// [`crate::linalg::expm`], which the Floquet multipliers call N times per point.
fn expm_pade7(a: &Mat<f64>) -> Mat<f64> {
    const B: [f64; 8] = [
        17_297_280.0,
        8_648_640.0,
        1_995_840.0,
        277_200.0,
        25_200.0,
        1_512.0,
        56.0,
        1.0,
    ];
    let n = a.nrows();
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0i32;
    while norm1 / 2f64.powi(s) > 0.95 {
        s += 1;
    }
    let x = a * 2f64.powi(-s);
    let id = Mat::<f64>::identity(n, n);
    let x2 = &x * &x;
    let x4 = &x2 * &x2;
    let x6 = &x4 * &x2;
    let u = &x * &(&x6 * B[7] + &x4 * B[5] + &x2 * B[3] + &id * B[1]);
    let v = &x6 * B[6] + &x4 * B[4] + &x2 * B[2] + &id * B[0];
    let mut r = (&v - &u).partial_piv_lu().solve(&(&v + &u));
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

/// Where Newton stagnates on a piecewise-smooth residual (an AFT sample on a law's kink), a
/// point whose residual is below this fraction of the forcing's is accepted: 10⁻⁷, orders of
/// magnitude below the aliasing error of a kinked law sampled at N points (≈ 1/N² of the kink's
/// force jump), so the discretisation loses nothing the point had.
const KINK_FLOOR: f64 = 1e-7;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn solve(a: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let rhs = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&rhs);
    let out: Vec<f64> = (0..b.len()).map(|i| x[(i, 0)]).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// A point on the branch with its derivatives.
struct Point {
    x: Vec<f64>,
    omega: f64,
    jx: Mat<f64>,
    jw: Vec<f64>,
    kq: Vec<f64>,
    kv: Vec<f64>,
}

/// Continue the periodic response from `f_from` to `f_to` (Hz; either order).
pub fn continuation(
    model: &Model,
    forcing: &Forcing,
    f_from: f64,
    f_to: f64,
    params: &HbParams,
) -> Result<HbBranch, NonlinearError> {
    let h = params.harmonics.max(1);
    let ns = if params.samples == 0 {
        (8 * h).max(64)
    } else {
        params.samples.max(2 * h + 2)
    };
    let aft = Aft::new(model, forcing, h, ns);
    let n = aft.n;
    let m = aft.size();
    let (w0, w1) = (2.0 * PI * f_from, 2.0 * PI * f_to);
    let wspan = (w1 - w0).abs().max(1e-12);
    let dir = (w1 - w0).signum();
    // The forcing's size in the residual's units (accelerations): from the residual at rest.
    let mut x = vec![0.0; m];
    x[..n].copy_from_slice(&super::rest_state(model)[..n]);
    let mut sys = aft.system(w0)?;
    let mut r = vec![0.0; m];
    aft.residual(&mut sys, &x, w0, &mut r);
    let rscale = norm(&r).max(1e-300);
    if h > 1 {
        // Start from the one-harmonic solution: rest is a poor guess when the excitation is
        // strong (a tire that stays put on a 2 cm road lifts off), and Newton with more
        // harmonics can diverge from it.
        let one = HbParams {
            harmonics: 1,
            max_points: 1,
            stability: false,
            ..params.clone()
        };
        let b = continuation(model, forcing, f_from, f_to, &one)?;
        x[..3 * n].copy_from_slice(&b.coefficients[0]);
    }
    let mut iterations = 0usize;
    // Evaluate residual, tangents, Jacobians at (x, ω).
    let eval = |x: &[f64], omega: f64, r: &mut [f64]| -> Result<Point, NonlinearError> {
        let mut sys = aft.system(omega)?;
        aft.residual(&mut sys, x, omega, r);
        let (kq, kv) = aft.tangents(&mut sys, x, omega);
        let jx = aft.jacobian_x(&kq, &kv, omega);
        let dw = 1e-7 * omega.abs().max(1e-3);
        let mut sys2 = aft.system(omega + dw)?;
        let mut r2 = vec![0.0; x.len()];
        aft.residual(&mut sys2, x, omega + dw, &mut r2);
        let jw = r2.iter().zip(r.iter()).map(|(a, b)| (a - b) / dw).collect();
        Ok(Point {
            x: x.to_vec(),
            omega,
            jx,
            jw,
            kq,
            kv,
        })
    };
    // First point: Newton at fixed ω0.
    let mut converged = false;
    let mut p = eval(&x, w0, &mut r)?;
    let mut prev_res = f64::INFINITY;
    for _ in 0..params.max_iterations {
        iterations += 1;
        let dx = solve(&p.jx, &r).ok_or_else(|| {
            NonlinearError::new(
                format!("harmonic balance: singular Jacobian at {f_from} Hz"),
                "start the continuation at another frequency",
            )
        })?;
        // Damped Newton: from rest the full step is the linear response, which on a strongly
        // driven model runs into stops and lift-off, and undamped Newton diverged from there (the
        // S3-style car at 2.2 Hz). Halve the step (up to 10 times) until the residual decreases.
        let res0 = norm(&r);
        let mut alpha = 1.0;
        let mut trial = vec![0.0; m];
        for _ in 0..10 {
            for l in 0..m {
                trial[l] = x[l] - alpha * dx[l];
            }
            aft.residual(&mut sys, &trial, w0, &mut r);
            if norm(&r) < res0 {
                break;
            }
            alpha *= 0.5;
        }
        for (a, b) in x.iter_mut().zip(&dx) {
            *a -= alpha * b;
        }
        p = eval(&x, w0, &mut r)?;
        let xs = norm(&x).max(1e-300);
        // Converged; or stalled at the rounding floor of the residual (a small residual and an
        // update at rounding level).
        let res = norm(&r);
        // Or stagnated below the kink floor (an AFT sample on a stop's gap or a lift-off).
        if (res <= params.tolerance * rscale && norm(&dx) <= 1e-8 * xs)
            || (res <= 1e-6 * rscale && norm(&dx) <= 1e-12 * xs)
            || (res <= KINK_FLOOR * rscale && res > 0.5 * prev_res)
        {
            converged = true;
            break;
        }
        prev_res = res;
    }
    if !converged {
        return Err(NonlinearError::new(
            format!("harmonic balance did not converge at the start frequency {f_from} Hz"),
            "start further from a resonance, or use a smaller forcing",
        ));
    }
    // Scales: X by the size of its oscillating part (at least 1e-6 of the static), ω by the range.
    let osc = norm(&x[n..]);
    let xscale = osc.max(1e-9 * norm(&x[..n])).max(1e-12);
    let scale = |v: &[f64], dw: f64| -> Vec<f64> {
        let mut s: Vec<f64> = v.iter().map(|y| y / xscale).collect();
        s.push(dw / wspan);
        s
    };
    // Initial tangent: dX/dω = −Jx⁻¹ Jω, in direction of increasing |ω − ω0| towards ω1.
    let dxdw = solve(&p.jx, &p.jw).unwrap_or_else(|| vec![0.0; m]);
    let mut tangent = scale(&dxdw.iter().map(|v| -v * dir).collect::<Vec<_>>(), dir);
    let tn = norm(&tangent);
    tangent.iter_mut().for_each(|v| *v /= tn);
    let mut branch = HbBranch {
        frequency_hz: vec![],
        coefficients: vec![],
        stable: vec![],
        max_multiplier: vec![],
        folds: vec![],
        bifurcations: vec![],
        harmonics: h,
        samples: ns,
        iterations: 0,
    };
    let mut arclength: Vec<f64> = vec![];
    let mut s_acc = 0.0;
    let mut counts: Vec<(usize, usize, usize)> = vec![];
    let mut tangents_w: Vec<f64> = vec![];
    let mut record = |p: &Point, t_w: f64, s: f64, branch: &mut HbBranch| {
        branch.frequency_hz.push(p.omega / (2.0 * PI));
        branch.coefficients.push(p.x.clone());
        if params.stability {
            let mu = aft.multipliers(&p.kq, &p.kv, p.omega);
            let maxmu = mu.iter().map(|z| z.norm()).fold(0.0f64, f64::max);
            let out = |pred: &dyn Fn(&faer::c64) -> bool| {
                mu.iter()
                    .filter(|z| z.norm() > 1.0 + params.stability_tolerance && pred(z))
                    .count()
            };
            let real = |z: &faer::c64| z.im.abs() <= 1e-6 * z.norm().max(1.0);
            counts.push((
                out(&|z| real(z) && z.re > 0.0),
                out(&|z| real(z) && z.re < 0.0),
                out(&|z| !real(z)),
            ));
            branch.max_multiplier.push(maxmu);
            branch
                .stable
                .push(maxmu <= 1.0 + params.stability_tolerance);
        } else {
            counts.push((0, 0, 0));
            branch.max_multiplier.push(0.0);
            branch.stable.push(true);
        }
        tangents_w.push(t_w);
        arclength.push(s);
    };
    record(&p, tangent[m], 0.0, &mut branch);
    let mut ds = params.max_step * 0.1;
    let min_ds = params.max_step * 1e-7;
    let mut current = p;
    // The last step refused for turning too fast: its length and the tangent's turn.
    let mut rejected: Option<(f64, f64)> = None;
    while branch.frequency_hz.len() < params.max_points {
        // Predictor.
        let t_x: Vec<f64> = tangent[..m].iter().map(|v| v * xscale).collect();
        let t_w = tangent[m] * wspan;
        let mut y: Vec<f64> = current
            .x
            .iter()
            .zip(&t_x)
            .map(|(a, b)| a + ds * b)
            .collect();
        let mut omega = current.omega + ds * t_w;
        let (y_pred, w_pred) = (y.clone(), omega);
        let mut ok = false;
        let mut its = 0;
        let mut pt = None;
        // Chord corrector: the Jacobian of the last converged point (close to the predictor's)
        // with the residual evaluated afresh each iteration; when the residual does not at least
        // halve, the Jacobian is re-evaluated at every further iteration (Newton). The tangents,
        // the Jacobian and the Floquet multipliers of the converged point are evaluated once.
        let mut jx = current.jx.clone();
        let mut jw = current.jw.clone();
        let mut newton = false;
        let mut last_res = f64::INFINITY;
        for _ in 0..params.max_iterations {
            its += 1;
            let mut sys = aft.system(omega)?;
            aft.residual(&mut sys, &y, omega, &mut r);
            let res = norm(&r);
            // The residual no longer halves: the chord Jacobian is too far off (switch to
            // Newton), or, with Newton, the iteration has reached what the piecewise-smooth
            // residual allows (below).
            let stagnated = res > 0.5 * last_res;
            if !newton && stagnated {
                newton = true;
            }
            if newton {
                let p = eval(&y, omega, &mut r)?;
                jx = p.jx;
                jw = p.jw;
            }
            last_res = res;
            // Bordered system [Jx Jω; tᵀ] [dx; dω] = [R; g] (g the arclength condition).
            let mut big = Mat::<f64>::zeros(m + 1, m + 1);
            for i in 0..m {
                for l in 0..m {
                    big[(i, l)] = jx[(i, l)];
                }
                big[(i, m)] = jw[i];
            }
            let mut g = 0.0;
            for l in 0..m {
                big[(m, l)] = tangent[l] / xscale;
                g += tangent[l] * (y[l] - y_pred[l]) / xscale;
            }
            big[(m, m)] = tangent[m] / wspan;
            g += tangent[m] * (omega - w_pred) / wspan;
            let mut rhs = r.clone();
            rhs.push(g);
            let Some(d) = solve(&big, &rhs) else {
                break;
            };
            let dnorm = norm(&d[..m]) / xscale + d[m].abs() / wspan;
            // Converged: a small residual and update; or stalled at the rounding floor; or,
            // where an AFT sample sits on a law's kink (a stop's gap, a lift-off), Newton's
            // one-sided linearisation alternates between the two sides and neither the residual
            // nor the update shrinks further: accept there below [`KINK_FLOOR`]. Without this
            // the continuation stalled on the S3-style car (a stop contact at 1.330 Hz).
            if (res <= params.tolerance * rscale && dnorm <= 1e-9)
                || (res <= 1e-6 * rscale && dnorm <= 1e-12)
                || (newton && stagnated && res <= KINK_FLOOR * rscale && dnorm <= 1e-4)
            {
                ok = true;
                pt = Some(eval(&y, omega, &mut r)?);
                break;
            }
            // Newton with a backtracking line search on the residual: the residual is only
            // piecewise smooth (kinks of stops and lift-off at the AFT samples), and a full step
            // computed with one side's Jacobian can overshoot onto the other side and cycle.
            // Halve the step (up to 5 times) until the residual decreases; the arclength
            // condition is linear, so any fraction of the step keeps reducing it. Only once the
            // residual stopped halving above the kink floor: on a smooth stretch Newton
            // converges without it, and near the rounding floor no trial can lower the residual,
            // while each trial costs a linear system and a residual (the W3 car's H = 3 curve
            // took about twice as long with the search on every Newton step).
            let mut alpha = 1.0;
            if newton && stagnated && res > KINK_FLOOR * rscale {
                let mut trial = vec![0.0; m];
                let mut rt = vec![0.0; m];
                for _ in 0..5 {
                    for l in 0..m {
                        trial[l] = y[l] - alpha * d[l];
                    }
                    let wt = omega - alpha * d[m];
                    if wt.is_finite() && wt > 0.0 {
                        let mut st = aft.system(wt)?;
                        aft.residual(&mut st, &trial, wt, &mut rt);
                        if norm(&rt) < res {
                            break;
                        }
                    }
                    alpha *= 0.5;
                }
            }
            for l in 0..m {
                y[l] -= alpha * d[l];
            }
            omega -= alpha * d[m];
            if !(omega.is_finite() && omega > 0.0) {
                break;
            }
        }
        iterations += its;
        let Some(p) = pt.filter(|_| ok) else {
            ds *= 0.5;
            if ds < min_ds {
                return Err(NonlinearError::new(
                    format!(
                        "harmonic balance continuation stalled at {:.6} Hz",
                        current.omega / (2.0 * PI)
                    ),
                    "start from the other end of the range (above a resonance the branch is often easier to follow into its folds), or use more harmonics or samples, or a smaller forcing",
                ));
            }
            continue;
        };
        // New tangent: [Jx Jω; t_oldᵀ] t = [0; 1].
        let mut big = Mat::<f64>::zeros(m + 1, m + 1);
        for i in 0..m {
            for l in 0..m {
                big[(i, l)] = p.jx[(i, l)] * xscale;
            }
            big[(i, m)] = p.jw[i] * wspan;
        }
        for l in 0..=m {
            big[(m, l)] = tangent[l];
        }
        let mut e = vec![0.0; m + 1];
        e[m] = 1.0;
        let Some(mut tnew) = solve(&big, &e) else {
            ds *= 0.5;
            continue;
        };
        let tn = norm(&tnew);
        tnew.iter_mut().for_each(|v| *v /= tn);
        let cosang: f64 = tnew.iter().zip(&tangent).map(|(a, b)| a * b).sum();
        let angle = cosang.clamp(-1.0, 1.0).acos();
        // A corner, not a bend: the AFT residual is piecewise smooth (its Jacobian jumps when a
        // sample crosses a stop's gap or a tire lifts off), so the branch has corners where the
        // tangent turns by a finite angle however short the step. A bend's turn shrinks with the
        // step (halving the step halves it); a corner's does not. Accept a corner once a shorter
        // step turned by at least 3/4 of the longer one's angle, instead of halving down to the
        // smallest step at every sample crossing.
        let corner = rejected.is_some_and(|(d0, a0)| ds < d0 && angle >= 0.75 * a0);
        if cosang < 0.99 && ds > min_ds * 10.0 && !corner {
            // The branch turns too fast for this step: retry shorter.
            rejected = Some((ds, angle));
            ds *= 0.5;
            continue;
        }
        rejected = None;
        s_acc += ds;
        tangent = tnew;
        record(&p, tangent[m], s_acc, &mut branch);
        current = p;
        if its <= 4 && cosang > 0.999 {
            ds = (ds * 1.5).min(params.max_step);
        }
        let w = current.omega;
        if (w - w1) * dir >= 0.0 || (w - w0) * dir < -0.05 * wspan {
            break;
        }
    }
    branch.iterations = iterations;
    // Folds: sign changes of dω/ds, located at the vertex of the parabola through three points.
    let np = branch.frequency_hz.len();
    for i in 1..np {
        if tangents_w[i - 1] * tangents_w[i] < 0.0 {
            let k = if i + 1 < np { i } else { i - 1 };
            let (s0, s1, s2) = (
                arclength[k - 1],
                arclength[k],
                arclength[k + 1.min(np - 1 - k)],
            );
            let (f0, f1, f2) = (
                branch.frequency_hz[k - 1],
                branch.frequency_hz[k],
                branch.frequency_hz[(k + 1).min(np - 1)],
            );
            let fv = parabola_vertex((s0, f0), (s1, f1), (s2, f2)).unwrap_or(f1);
            branch.folds.push(Bifurcation {
                kind: "fold".into(),
                frequency_hz: fv,
                index: i - 1,
            });
        }
    }
    if params.stability {
        for i in 1..np {
            let (a, b) = (counts[i - 1], counts[i]);
            let f = 0.5 * (branch.frequency_hz[i - 1] + branch.frequency_hz[i]);
            let near_fold = branch
                .folds
                .iter()
                .any(|fo| fo.index + 2 >= i && fo.index <= i + 1);
            if a.0 != b.0 && !near_fold {
                branch.bifurcations.push(Bifurcation {
                    kind: "branch".into(),
                    frequency_hz: f,
                    index: i - 1,
                });
            }
            if a.1 != b.1 {
                branch.bifurcations.push(Bifurcation {
                    kind: "period_doubling".into(),
                    frequency_hz: f,
                    index: i - 1,
                });
            }
            if a.2 != b.2 {
                branch.bifurcations.push(Bifurcation {
                    kind: "neimark_sacker".into(),
                    frequency_hz: f,
                    index: i - 1,
                });
            }
        }
    }
    Ok(branch)
}

/// The extreme value of the parabola through three points `(s, f)`.
fn parabola_vertex(p0: (f64, f64), p1: (f64, f64), p2: (f64, f64)) -> Option<f64> {
    let (x0, y0) = p0;
    let (x1, y1) = p1;
    let (x2, y2) = p2;
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    if d == 0.0 {
        return None;
    }
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    let c = y0 - a * x0 * x0 - b * x0;
    if a == 0.0 {
        return None;
    }
    let xv = -b / (2.0 * a);
    Some(c - b * b / (4.0 * a) + 0.0 * xv)
}

/// max |y| over a period of each probe for the solution with coefficients `x` at `f` Hz,
/// evaluated at `samples` phases.
pub fn output_amplitudes(
    model: &Model,
    forcing: &Forcing,
    probes: &[Probe],
    x: &[f64],
    f: f64,
    harmonics: usize,
    samples: usize,
) -> Result<Vec<f64>, NonlinearError> {
    let n = model.n_dofs();
    let omega = 2.0 * PI * f;
    let aft = Aft::new(model, forcing, harmonics, samples);
    let mut sys = aft.system(omega)?;
    let (mut q, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut state = vec![0.0; 2 * n];
    let mut out = vec![0.0f64; probes.len()];
    let period = 1.0 / f;
    for j in 0..samples {
        aft.state_at(x, omega, j, &mut q, &mut v, &mut a);
        state[..n].copy_from_slice(&q);
        state[n..].copy_from_slice(&v);
        let t = period * j as f64 / samples as f64;
        let (w, wd) = {
            let (w, wd) = sys.road(t);
            (w.to_vec(), wd.to_vec())
        };
        for (o, p) in probes.iter().enumerate() {
            out[o] = out[o].max(p.value(model, &state, &a, &w, &wd).abs());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod pade_tests {
    use super::*;

    /// The Padé exponential equals the Taylor one of `crate::linalg::expm` (a different
    /// algorithm) on a stiff quarter-car-like `[[0, I], [K, C]]` at step lengths from 0.1 ms to
    /// 50 ms (‖A·dt‖ from 0.1 to ≈ 600), and the closed form of a rotation.
    #[test]
    fn pade_exponential_equals_taylor_and_closed_form() {
        let a = Mat::<f64>::from_fn(4, 4, |i, j| match (i, j) {
            (0, 2) | (1, 3) => 1.0,
            (2, 0) => -40.0,
            (2, 1) => 40.0,
            (3, 0) => 600.0,
            (3, 1) => -11_000.0,
            (2, 2) => -4.0,
            (2, 3) => 4.0,
            (3, 2) => 60.0,
            (3, 3) => -60.0,
            _ => 0.0,
        });
        for dt in [1e-4, 1e-3, 1e-2, 5e-2] {
            let m = &a * dt;
            let (p, t) = (expm_pade7(&m), crate::linalg::expm(&m));
            let scale = (0..4)
                .flat_map(|i| (0..4).map(move |j| (i, j)))
                .map(|ij| t[ij].abs())
                .fold(0.0f64, f64::max);
            for i in 0..4 {
                for j in 0..4 {
                    assert!(
                        (p[(i, j)] - t[(i, j)]).abs() < 1e-11 * scale,
                        "dt {dt}: {} vs {}",
                        p[(i, j)],
                        t[(i, j)]
                    );
                }
            }
        }
        let w = 7.3;
        let r = expm_pade7(&Mat::<f64>::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => w,
            (1, 0) => -w,
            _ => 0.0,
        }));
        assert!((r[(0, 0)] - w.cos()).abs() < 1e-13 && (r[(0, 1)] - w.sin()).abs() < 1e-13);
    }
}
