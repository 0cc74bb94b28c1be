//! Frequency response of any output channel to any input.
//!
//! Two algorithms, tested against each other:
//!
//! - **Modal superposition** (default): one eigen-decomposition of the state matrix
//!   `A = V Λ V⁻¹`, then per frequency only O(modes × (inputs + outputs)) work:
//!   `η_k = (G f(ω))_k / (jω − λ_k)`, `Q = V_q η`, where `G = V⁻¹[0; M⁻¹]` and `f(ω)` the
//!   generalised force of the input.
//! - **Direct solve** of `(K − ω²M + jωC) Q = f(ω)` at each frequency (small complex LU with
//!   partial pivoting in a reused buffer). Used as the cross-check, and automatically when the
//!   eigenvectors are ill-conditioned (defective or nearly defective `A`).
//!
//! A channel `y = a·q + b·q̇ + c·q̈ + d·w + e·ẇ` becomes `Y = (a + jωb − ω²c)·Q + (d + jωe)·W`.
//! Work is split over frequencies with rayon; results do not depend on the number of threads.

// Index loops mirror the matrix formulas (rows, modes, terms) and are kept for readability.
#![allow(clippy::needless_range_loop)]

pub mod excitation;
pub mod grid;
pub mod ride;
pub mod sweep;

use faer::linalg::solvers::DenseSolveCore;
#[cfg(test)]
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use rayon::prelude::*;
use serde::Serialize;

use excitation::Term;
pub use excitation::{Excitation, RoadSpeed, TrackCoupling};
pub use faer::c64;
pub use grid::FrequencyGrid;

use crate::model::{Channel, Model};

/// Which algorithm to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Modal superposition unless the eigenvectors are ill-conditioned, then direct.
    Auto,
    /// Modal superposition.
    Modal,
    /// Direct complex solve per frequency.
    Direct,
}

/// Why a frequency response could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfError {
    /// Mass matrix not positive definite.
    #[error("the mass matrix is not positive definite")]
    Mass,
    /// Eigen-decomposition failed.
    #[error("the eigenvalue solver did not converge")]
    Eigen,
    /// The modal method was requested but the eigenvectors are too ill-conditioned.
    #[error("the state matrix is (nearly) defective: eigenvector condition number {0:.3e}; use the direct method")]
    IllConditioned(f64),
    /// A frequency is negative or not finite.
    #[error("frequency {0} Hz is not a finite non-negative number")]
    BadFrequency(f64),
}

/// Eigenvector condition number above which modal superposition is not trusted.
pub const MODAL_CONDITION_LIMIT: f64 = 1e8;

struct ModalBasis {
    /// Eigenvalues, 2n.
    lambda: Vec<c64>,
    /// Displacement rows of V, row-major n × 2n.
    vq: Vec<c64>,
    /// `V⁻¹[:, n..] · M⁻¹`, row-major 2n × n.
    g: Vec<c64>,
    condition: f64,
}

/// A model prepared for frequency responses (the eigen-decomposition is done once).
pub struct FrequencyResponse<'m> {
    model: &'m Model,
    modal: Result<ModalBasis, FrfError>,
}

/// Complex response of each requested output, `values[output][frequency]`.
#[derive(Debug, Clone)]
pub struct Response {
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// Output names.
    pub names: Vec<String>,
    /// Units of the gains, e.g. `m/m`, `m/s²/m`, `N/N`.
    pub units: Vec<String>,
    /// Complex gains per output and frequency.
    pub values: Vec<Vec<c64>>,
    /// The method actually used.
    pub method: Method,
}

impl Response {
    /// Magnitudes of output `o`.
    pub fn magnitude(&self, o: usize) -> Vec<f64> {
        self.values[o].iter().map(|z| z.norm()).collect()
    }

    /// Phases of output `o`, degrees in (−180, 180].
    pub fn phase_deg(&self, o: usize) -> Vec<f64> {
        self.values[o]
            .iter()
            .map(|z| z.im.atan2(z.re).to_degrees())
            .collect()
    }
}

/// Per-output coefficients in the modal basis.
struct OutputModal {
    /// Σ a_i V[i,k], Σ b_i V[i,k], Σ c_i V[i,k] (empty when the coefficient row is zero).
    p: Vec<c64>,
    pv: Vec<c64>,
    pa: Vec<c64>,
    /// Feedthrough per term: (d_j, e_j).
    feed: Vec<(f64, f64)>,
}

fn nonzero(v: &[f64]) -> bool {
    v.iter().any(|x| *x != 0.0)
}

impl<'m> FrequencyResponse<'m> {
    /// Prepare a model: eigen-decomposition of the state matrix and the modal input matrix.
    pub fn new(model: &'m Model) -> Result<Self, FrfError> {
        let n = model.n_dofs();
        let llt = model.mass.llt(Side::Lower).map_err(|_| FrfError::Mass)?;
        let modal = (|| {
            let ss = crate::model::state_space::StateSpace::from_model(model)
                .map_err(|_| FrfError::Mass)?;
            let evd = ss.a.eigen().map_err(|_| FrfError::Eigen)?;
            let v = evd.U().to_owned();
            let lambda: Vec<c64> = evd.S().column_vector().iter().copied().collect();
            let lu = v.partial_piv_lu();
            let vinv = lu.inverse();
            let norm = |m: &Mat<c64>| {
                let mut s = 0.0;
                for j in 0..m.ncols() {
                    for i in 0..m.nrows() {
                        s += m[(i, j)].norm_sqr();
                    }
                }
                s.sqrt()
            };
            let condition = norm(&v) * norm(&vinv);
            if !condition.is_finite() {
                return Err(FrfError::IllConditioned(condition));
            }
            let minv = llt.inverse();
            let mut g = vec![c64::new(0.0, 0.0); 2 * n * n];
            for k in 0..2 * n {
                for i in 0..n {
                    let mut s = c64::new(0.0, 0.0);
                    for l in 0..n {
                        s += vinv[(k, n + l)] * minv[(l, i)];
                    }
                    g[k * n + i] = s;
                }
            }
            let mut vq = vec![c64::new(0.0, 0.0); n * 2 * n];
            for i in 0..n {
                for k in 0..2 * n {
                    vq[i * 2 * n + k] = v[(i, k)];
                }
            }
            Ok(ModalBasis {
                lambda,
                vq,
                g,
                condition,
            })
        })();
        Ok(FrequencyResponse { model, modal })
    }

    /// Condition number of the eigenvector matrix (Frobenius), if the decomposition succeeded.
    pub fn eigenvector_condition(&self) -> Option<f64> {
        self.modal.as_ref().ok().map(|m| m.condition)
    }

    /// The model this was prepared for.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// Complex gains of `outputs` to `excitation` at `frequency_hz`.
    pub fn response(
        &self,
        excitation: &Excitation,
        outputs: &[&Channel],
        frequency_hz: &[f64],
        method: Method,
    ) -> Result<Response, FrfError> {
        if let Some(f) = frequency_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0)) {
            return Err(FrfError::BadFrequency(*f));
        }
        let terms = excitation.terms(self.model);
        let used = match method {
            Method::Direct => Method::Direct,
            Method::Modal => match &self.modal {
                Ok(b) if b.condition <= MODAL_CONDITION_LIMIT => Method::Modal,
                Ok(b) => return Err(FrfError::IllConditioned(b.condition)),
                Err(e) => return Err(e.clone()),
            },
            Method::Auto => match &self.modal {
                Ok(b) if b.condition <= MODAL_CONDITION_LIMIT => Method::Modal,
                _ => Method::Direct,
            },
        };
        let no = outputs.len();
        let nf = frequency_hz.len();
        let mut flat = vec![c64::new(0.0, 0.0); nf * no];
        const CHUNK: usize = 512;
        match used {
            Method::Modal => {
                let basis = self.modal.as_ref().expect("checked above");
                let prep = self.prepare_modal(basis, &terms, outputs);
                flat.par_chunks_mut(CHUNK * no.max(1))
                    .zip(frequency_hz.par_chunks(CHUNK))
                    .for_each(|(out, freqs)| modal_kernel(basis, &terms, &prep, freqs, out, no));
            }
            _ => {
                flat.par_chunks_mut(CHUNK * no.max(1))
                    .zip(frequency_hz.par_chunks(CHUNK))
                    .for_each(|(out, freqs)| {
                        direct_kernel(self.model, &terms, outputs, freqs, out, no)
                    });
            }
        }
        let mut values = vec![Vec::with_capacity(nf); no];
        for f in 0..nf {
            for (o, v) in values.iter_mut().enumerate() {
                v.push(flat[f * no + o]);
            }
        }
        let unit = excitation.unit();
        Ok(Response {
            frequency_hz: frequency_hz.to_vec(),
            names: outputs.iter().map(|c| c.name.clone()).collect(),
            units: outputs
                .iter()
                .map(|c| format!("{}/{}", c.unit, unit))
                .collect(),
            values,
            method: used,
        })
    }

    fn prepare_modal(&self, basis: &ModalBasis, terms: &[Term], outputs: &[&Channel]) -> ModalPrep {
        let n = self.model.n_dofs();
        let m2 = 2 * n;
        // Modal input per term: G·k and G·c.
        let mut gk = vec![c64::new(0.0, 0.0); terms.len() * m2];
        let mut gc = vec![c64::new(0.0, 0.0); terms.len() * m2];
        let mut has_c = vec![false; terms.len()];
        for (t, term) in terms.iter().enumerate() {
            has_c[t] = nonzero(&term.c);
            for k in 0..m2 {
                let row = &basis.g[k * n..(k + 1) * n];
                let mut sk = c64::new(0.0, 0.0);
                let mut sc = c64::new(0.0, 0.0);
                for i in 0..n {
                    sk += row[i] * term.k[i];
                    sc += row[i] * term.c[i];
                }
                gk[t * m2 + k] = sk;
                gc[t * m2 + k] = sc;
            }
        }
        let project = |coef: &[f64]| -> Vec<c64> {
            if !nonzero(coef) {
                return Vec::new();
            }
            (0..m2)
                .map(|k| {
                    let mut s = c64::new(0.0, 0.0);
                    for i in 0..n {
                        s += basis.vq[i * m2 + k] * coef[i];
                    }
                    s
                })
                .collect()
        };
        let outs = outputs
            .iter()
            .map(|ch| OutputModal {
                p: project(&ch.form.q),
                pv: project(&ch.form.qd),
                pa: project(&ch.form.qdd),
                feed: terms
                    .iter()
                    .map(|t| match t.contact {
                        Some(j) => (ch.form.w[j], ch.form.wd[j]),
                        None => (0.0, 0.0),
                    })
                    .collect(),
            })
            .collect();
        ModalPrep {
            gk,
            gc,
            has_c,
            outs,
        }
    }
}

struct ModalPrep {
    gk: Vec<c64>,
    gc: Vec<c64>,
    has_c: Vec<bool>,
    outs: Vec<OutputModal>,
}

fn modal_kernel(
    basis: &ModalBasis,
    terms: &[Term],
    prep: &ModalPrep,
    freqs: &[f64],
    out: &mut [c64],
    no: usize,
) {
    let m2 = basis.lambda.len();
    let mut eta = vec![c64::new(0.0, 0.0); m2];
    let mut phi = vec![c64::new(0.0, 0.0); terms.len()];
    let two_pi = 2.0 * std::f64::consts::PI;
    for (fi, &f) in freqs.iter().enumerate() {
        let w = two_pi * f;
        let jw = c64::new(0.0, w);
        for (t, term) in terms.iter().enumerate() {
            phi[t] = term.phasor(w);
        }
        for (k, e) in eta.iter_mut().enumerate() {
            let mut u = c64::new(0.0, 0.0);
            for t in 0..terms.len() {
                let mut a = prep.gk[t * m2 + k];
                if prep.has_c[t] {
                    a += jw * prep.gc[t * m2 + k];
                }
                u += a * phi[t];
            }
            *e = u / (jw - basis.lambda[k]);
        }
        let row = &mut out[fi * no..(fi + 1) * no];
        for (o, om) in prep.outs.iter().enumerate() {
            let mut y = c64::new(0.0, 0.0);
            if !om.p.is_empty() {
                y += dot(&om.p, &eta);
            }
            if !om.pv.is_empty() {
                y += jw * dot(&om.pv, &eta);
            }
            if !om.pa.is_empty() {
                y -= dot(&om.pa, &eta) * (w * w);
            }
            for (t, (d, e)) in om.feed.iter().enumerate() {
                if *d != 0.0 || *e != 0.0 {
                    y += c64::new(*d, w * e) * phi[t];
                }
            }
            row[o] = y;
        }
    }
}

#[inline]
fn dot(a: &[c64], b: &[c64]) -> c64 {
    let mut re = 0.0;
    let mut im = 0.0;
    for (x, y) in a.iter().zip(b) {
        re += x.re * y.re - x.im * y.im;
        im += x.re * y.im + x.im * y.re;
    }
    c64::new(re, im)
}

fn direct_kernel(
    model: &Model,
    terms: &[Term],
    outputs: &[&Channel],
    freqs: &[f64],
    out: &mut [c64],
    no: usize,
) {
    let n = model.n_dofs();
    let mut z = vec![c64::new(0.0, 0.0); n * n];
    let mut q = vec![c64::new(0.0, 0.0); n];
    let mut phi = vec![c64::new(0.0, 0.0); terms.len()];
    let two_pi = 2.0 * std::f64::consts::PI;
    for (fi, &f) in freqs.iter().enumerate() {
        let w = two_pi * f;
        for i in 0..n {
            for j in 0..n {
                z[i * n + j] = c64::new(
                    model.stiffness[(i, j)] - w * w * model.mass[(i, j)],
                    w * model.damping[(i, j)],
                );
            }
        }
        for (t, term) in terms.iter().enumerate() {
            phi[t] = term.phasor(w);
        }
        for (i, qi) in q.iter_mut().enumerate() {
            let mut s = c64::new(0.0, 0.0);
            for (t, term) in terms.iter().enumerate() {
                s += c64::new(term.k[i], w * term.c[i]) * phi[t];
            }
            *qi = s;
        }
        solve_in_place(&mut z, &mut q, n);
        let row = &mut out[fi * no..(fi + 1) * no];
        for (o, ch) in outputs.iter().enumerate() {
            let form = &ch.form;
            let mut y = c64::new(0.0, 0.0);
            for i in 0..n {
                let coef = c64::new(form.q[i] - w * w * form.qdd[i], w * form.qd[i]);
                if coef.re != 0.0 || coef.im != 0.0 {
                    y += coef * q[i];
                }
            }
            for (t, term) in terms.iter().enumerate() {
                if let Some(j) = term.contact {
                    y += c64::new(form.w[j], w * form.wd[j]) * phi[t];
                }
            }
            row[o] = y;
        }
    }
}

/// Solve `A x = b` in place for a small dense complex matrix (row-major), Gaussian elimination
/// with partial pivoting. A singular matrix gives non-finite values (at an undamped resonance).
///
/// Hand-written on purpose: for the 2–20 DOF systems here it is about twice as fast as faer's
/// allocating LU per frequency (measured, see `../shared/reference/rust-stack.md` and BENCHMARKS.md)
/// and needs no allocation; the unit test checks it against faer.
pub fn solve_in_place(a: &mut [c64], b: &mut [c64], n: usize) {
    for col in 0..n {
        let mut piv = col;
        let mut best = a[col * n + col].norm_sqr();
        for r in col + 1..n {
            let v = a[r * n + col].norm_sqr();
            if v > best {
                best = v;
                piv = r;
            }
        }
        if piv != col {
            for j in 0..n {
                a.swap(col * n + j, piv * n + j);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        let inv = if d.norm_sqr() > 0.0 {
            d.inv()
        } else {
            c64::new(f64::INFINITY, 0.0)
        };
        for r in col + 1..n {
            let factor = a[r * n + col] * inv;
            if factor.re == 0.0 && factor.im == 0.0 {
                continue;
            }
            for j in col + 1..n {
                let v = a[col * n + j];
                a[r * n + j] -= factor * v;
            }
            let bc = b[col];
            b[r] -= factor * bc;
        }
    }
    for col in (0..n).rev() {
        let mut s = b[col];
        for j in col + 1..n {
            s -= a[col * n + j] * b[j];
        }
        b[col] = s / a[col * n + col];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_solver_agrees_with_faer() {
        let n = 7;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let a = Mat::<c64>::from_fn(n, n, |_, _| c64::new(rnd(), rnd()));
        let b = Mat::<c64>::from_fn(n, 1, |_, _| c64::new(rnd(), rnd()));
        let x = a.partial_piv_lu().solve(&b);
        let mut aa: Vec<c64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
        let mut bb: Vec<c64> = (0..n).map(|i| b[(i, 0)]).collect();
        solve_in_place(&mut aa, &mut bb, n);
        for i in 0..n {
            assert!((bb[i] - x[(i, 0)]).norm() < 1e-12 * x[(i, 0)].norm().max(1.0));
        }
    }
}
