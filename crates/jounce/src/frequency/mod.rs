//! Frequency response of any output channel to any input.
//!
//! Two algorithms, tested against each other:
//!
//! - **Modal superposition** (default): one eigen-decomposition of the state matrix
//!   `A = V Λ V⁻¹`, then per frequency only O(modes × (inputs + outputs)) work:
//!   `η_k = (G f(ω))_k / (jω − λ_k)`, `Q = V_q η`, where `G = V⁻¹[0; M⁻¹]` and `f(ω)` the
//!   generalised force of the input. On CPUs with AVX2/FMA the sum runs in the fused kernel of
//!   `fused.rs` (conjugate mode pairs, outputs summed while a block's modal coordinates are in
//!   cache); elsewhere as a matrix product (faer).
//! - **Direct solve** of `(K − ω²M + jωC) Q = f(ω)` at each frequency (small complex LU with
//!   partial pivoting in a reused buffer). Used as the cross-check, and automatically when the
//!   eigenvectors are ill-conditioned (defective or nearly defective `A`).
//! - **Sparse direct solve** (`sparse.rs`): the direct method on large sparse models (at least
//!   [`SPARSE_MIN_DOFS`] DOFs, at most [`SPARSE_DENSITY`] non-zeros): faer's sparse LU, symbolic
//!   once, numeric per frequency. `auto` picks it for such models without computing the
//!   eigen-decomposition at all (it is then computed only if the modal method is asked for), so a
//!   2,000-DOF chain costs O(n) per frequency instead of an O(n³) start.
//!
//! A channel `y = a·q + b·q̇ + c·q̈ + d·w + e·ẇ` becomes `Y = (a + jωb − ω²c)·Q + (d + jωe)·W`.
//! Work is split over frequencies with rayon (feature `parallel`, on by default; sequential
//! without it); results do not depend on the number of threads.

// Index loops mirror the matrix formulas (rows, modes, terms) and are kept for readability.
#![allow(clippy::needless_range_loop)]

pub mod excitation;
mod fused;
pub mod grid;
mod sparse;
pub mod sweep;

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::DenseSolveCore;
#[cfg(test)]
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, Par, Side};
use serde::Serialize;

use excitation::Term;
pub use excitation::{Excitation, RoadSpeed, TrackCoupling};
pub use faer::c64;
pub use grid::FrequencyGrid;
pub(crate) use sparse::pencil_of;
pub use sparse::{SPARSE_DENSITY, SPARSE_MIN_DOFS};

use crate::model::{Channel, Model};
use crate::par::prelude::*;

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

impl std::str::FromStr for Method {
    type Err = crate::diagnostic::InvalidInput;

    /// `auto`, `modal` or `direct`.
    fn from_str(s: &str) -> Result<Method, Self::Err> {
        match s {
            "auto" => Ok(Method::Auto),
            "modal" => Ok(Method::Modal),
            "direct" => Ok(Method::Direct),
            _ => Err(crate::diagnostic::InvalidInput::new(
                "method",
                format!("unknown method `{s}`"),
            )
            .with_help("auto, modal or direct")),
        }
    }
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
    /// The modal method was asked of a model with Maxwell elements (internal states).
    #[error("the modal frequency response does not handle the Maxwell elements ({0}) yet; use the direct method (auto picks it)")]
    SecondOrderOnly(String),
    /// The modal method was asked of a model with tabulated dynamic-stiffness elements.
    #[error("the modal frequency response cannot use the tabulated dynamic stiffness of {0} (its rate depends on the frequency); use the direct method (auto picks it), or give the element a `fit`")]
    FrequencyDependent(String),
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
    /// The modal basis, computed on first use (at once for models without a sparse pencil).
    modal: std::sync::OnceLock<Result<ModalBasis, FrfError>>,
    /// The sparse pencil of a large sparse model (the direct method's solver).
    sparse: Option<sparse::SparsePencil>,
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
        if !model.mass_is_positive_definite() {
            return Err(FrfError::Mass);
        }
        // Maxwell elements and tabulated dynamic stiffnesses (frequency-dependent stiffness):
        // the dense direct method only.
        let series = model.n_internal_states() > 0 || model.frequency_dependent().is_some();
        let sparse = if series {
            None
        } else {
            sparse::pencil_of(model)
        };
        let this = FrequencyResponse {
            model,
            modal: std::sync::OnceLock::new(),
            sparse,
        };
        if this.sparse.is_none() && !series {
            this.basis();
        }
        Ok(this)
    }

    /// The same without the sparse pencil: the dense kernels whatever the size (tests compare).
    #[cfg(test)]
    pub(crate) fn dense(model: &'m Model) -> Result<Self, FrfError> {
        let mut this = FrequencyResponse::new(model)?;
        this.sparse = None;
        this.basis();
        Ok(this)
    }

    /// Whether the direct method runs on the sparse pencil.
    pub fn is_sparse(&self) -> bool {
        self.sparse.is_some()
    }

    /// The modal basis (the eigen-decomposition, on first use).
    fn basis(&self) -> &Result<ModalBasis, FrfError> {
        self.modal.get_or_init(|| Self::modal_basis(self.model))
    }

    fn modal_basis(model: &Model) -> Result<ModalBasis, FrfError> {
        let n = model.n_dofs();
        let llt = model.mass.llt(Side::Lower).map_err(|_| FrfError::Mass)?;
        let modal = (|| {
            let ss =
                crate::model::state_space::StateSpace::from_model(model).map_err(|e| match e {
                    crate::linalg::eigen::EigenError::FrequencyDependent(names) => {
                        FrfError::FrequencyDependent(names)
                    }
                    _ => FrfError::Mass,
                })?;
            let evd = ss.a.eigen().map_err(|_| FrfError::Eigen)?;
            let v = evd.U().to_owned();
            let lambda: Vec<c64> = evd.S().column_vector().iter().copied().collect();
            let lu = v.partial_piv_lu();
            let vinv = lu.inverse();
            // Frobenius norms.
            let condition = v.norm_l2() * vinv.norm_l2();
            if !condition.is_finite() {
                return Err(FrfError::IllConditioned(condition));
            }
            let minv = llt.inverse();
            // G = V⁻¹[:, n..] · M⁻¹ as one complex-by-real matrix product (two real ones).
            let vre = Mat::<f64>::from_fn(2 * n, n, |k, l| vinv[(k, n + l)].re);
            let vim = Mat::<f64>::from_fn(2 * n, n, |k, l| vinv[(k, n + l)].im);
            let (gre, gim) = (&vre * &minv, &vim * &minv);
            let mut g = vec![c64::new(0.0, 0.0); 2 * n * n];
            for k in 0..2 * n {
                for i in 0..n {
                    g[k * n + i] = c64::new(gre[(k, i)], gim[(k, i)]);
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
        modal
    }

    /// Condition number of the eigenvector matrix (Frobenius), if the decomposition succeeded.
    pub fn eigenvector_condition(&self) -> Option<f64> {
        self.basis().as_ref().ok().map(|m| m.condition)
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
        let mut r = Response {
            frequency_hz: Vec::new(),
            names: Vec::new(),
            units: Vec::new(),
            values: Vec::new(),
            method,
        };
        self.response_into(excitation, outputs, frequency_hz, method, &mut r)?;
        Ok(r)
    }

    /// Like [`response`](Self::response), but writes into `out`, reusing its buffers. In a
    /// design study that evaluates many variants on one grid this avoids allocating (and the
    /// operating system zeroing) the output memory each time, which on large grids costs more
    /// than the arithmetic.
    pub fn response_into(
        &self,
        excitation: &Excitation,
        outputs: &[&Channel],
        frequency_hz: &[f64],
        method: Method,
        out: &mut Response,
    ) -> Result<(), FrfError> {
        // Branch-free first (it vectorises; NaN fails both comparisons), the culprit only on
        // failure.
        let ok = frequency_hz
            .iter()
            .fold(true, |ok, f| ok & (*f >= 0.0) & (*f <= f64::MAX));
        if !ok {
            let f = frequency_hz.iter().find(|f| !(f.is_finite() && **f >= 0.0));
            return Err(FrfError::BadFrequency(*f.expect("a bad value was seen")));
        }
        let terms = excitation.terms(self.model);
        let used = match method {
            Method::Direct => Method::Direct,
            // The per-frequency dynamic stiffness of Maxwell elements is added to the direct
            // solve; the modal basis would need their internal states.
            Method::Auto if self.model.n_internal_states() > 0 => Method::Direct,
            Method::Auto if self.model.frequency_dependent().is_some() => Method::Direct,
            Method::Modal if self.model.frequency_dependent().is_some() => {
                return Err(FrfError::FrequencyDependent(
                    self.model.frequency_dependent().unwrap_or_default(),
                ))
            }
            Method::Modal if self.model.n_internal_states() > 0 => {
                return Err(FrfError::SecondOrderOnly(
                    self.model.second_order_only().unwrap_or_default(),
                ))
            }
            Method::Modal => match self.basis() {
                Ok(b) if b.condition <= MODAL_CONDITION_LIMIT => Method::Modal,
                Ok(b) => return Err(FrfError::IllConditioned(b.condition)),
                Err(e) => return Err(e.clone()),
            },
            // A large sparse model: the sparse direct solve, no eigen-decomposition.
            Method::Auto if self.sparse.is_some() => Method::Direct,
            Method::Auto => match self.basis() {
                Ok(b) if b.condition <= MODAL_CONDITION_LIMIT => Method::Modal,
                _ => Method::Direct,
            },
        };
        let no = outputs.len();
        let nf = frequency_hz.len();
        // Each chunk of frequencies gets its slice of every output and chunks run in parallel
        // with per-thread scratch buffers. The arithmetic of a frequency never depends on the
        // chunking, so results do not depend on the thread count. Every element is overwritten,
        // so reused buffers need no clearing.
        const CHUNK: usize = 512;
        out.values.resize_with(no, Vec::new);
        out.values.truncate(no);
        let nchunks = nf.div_ceil(CHUNK);
        // Few, large jobs: each creates its scratch once (rayon calls `init` per job).
        let per_job = nchunks
            .div_ceil(4 * crate::par::current_num_threads())
            .max(1);
        let prep = match used {
            Method::Modal => {
                let basis = self.basis().as_ref().expect("checked above");
                Some(self.prepare_modal(basis, &terms, outputs))
            }
            _ => None,
        };
        let fused = prep.is_some() && fused::available() && !force_matmul_kernel();
        if let (Some(prep), true) = (&prep, fused) {
            // The fused kernel stores every element of every output before reading any, so the
            // results are written into uninitialised capacity (no zero-fill pass over them).
            let rows = out.values.iter_mut().map(|v| {
                v.clear();
                v.reserve_exact(nf);
                &mut v.spare_capacity_mut()[..nf]
            });
            let fp = fused::FusedPrep::new(prep, &terms);
            by_chunk(rows, nchunks, no, CHUNK)
                .into_par_iter()
                .zip(frequency_hz.par_chunks(CHUNK))
                .with_min_len(per_job)
                .for_each_init(fused::FusedScratch::default, |scratch, (mut outs, fs)| {
                    fused::kernel(&fp, &terms, fs, &mut outs, scratch)
                });
            for v in out.values.iter_mut() {
                // SAFETY: `fused::kernel` wrote all `nf` elements of every output (each chunk's
                // frequencies, every output group; it panics, leaving the length 0, otherwise).
                unsafe { v.set_len(nf) };
            }
        } else {
            let zero = c64::new(0.0, 0.0);
            out.values.par_iter_mut().for_each(|v| v.resize(nf, zero));
            let rows = out.values.iter_mut().map(|v| v.as_mut_slice());
            let work = by_chunk(rows, nchunks, no, CHUNK)
                .into_par_iter()
                .zip(frequency_hz.par_chunks(CHUNK))
                .with_min_len(per_job);
            match (&prep, &self.sparse) {
                (Some(prep), _) => work
                    .for_each_init(ModalScratch::default, |scratch, (mut outs, fs)| {
                        modal_kernel(&terms, prep, fs, &mut outs, scratch)
                    }),
                (None, Some(pencil)) => {
                    let input = sparse::SparseInput::new(&terms, outputs);
                    work.for_each(|(mut outs, fs)| {
                        sparse::kernel(pencil, &terms, &input, fs, &mut outs)
                    })
                }
                (None, None) => work.for_each(|(mut outs, fs)| {
                    direct_kernel(self.model, &terms, outputs, fs, &mut outs)
                }),
            }
        }
        let unit = excitation.unit();
        out.frequency_hz.clear();
        out.frequency_hz.extend_from_slice(frequency_hz);
        out.names = outputs.iter().map(|c| c.name.clone()).collect();
        out.units = outputs
            .iter()
            .map(|c| format!("{}/{}", c.unit, unit))
            .collect();
        out.method = used;
        Ok(())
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
        // Modes this input cannot excite (e.g. the lateral mode under a vertical road) contribute
        // nothing; leave them out of the per-frequency work.
        let lscale = basis.lambda.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let reach: Vec<f64> = (0..m2)
            .map(|k| {
                (0..terms.len())
                    .map(|t| gk[t * m2 + k].norm() + gc[t * m2 + k].norm() * lscale)
                    .fold(0.0, f64::max)
            })
            .collect();
        let top = reach.iter().cloned().fold(0.0, f64::max);
        let active: Vec<usize> = (0..m2).filter(|&k| reach[k] > 1e-13 * top).collect();
        let ma = active.len();
        let compact = |v: &[c64]| -> Vec<c64> {
            (0..terms.len())
                .flat_map(|t| active.iter().map(move |&k| v[t * m2 + k]))
                .collect()
        };
        let gk = compact(&gk);
        let gc = compact(&gc);
        let lambda: Vec<c64> = active.iter().map(|&k| basis.lambda[k]).collect();
        let project = |coef: &[f64]| -> Vec<c64> {
            if !nonzero(coef) {
                return Vec::new();
            }
            active
                .iter()
                .map(|&k| {
                    let mut s = c64::new(0.0, 0.0);
                    for i in 0..n {
                        s += basis.vq[i * m2 + k] * coef[i];
                    }
                    s
                })
                .collect()
        };
        let outs: Vec<OutputModal> = outputs
            .iter()
            .map(|ch| OutputModal {
                p: project(&ch.form.q.to_dense()),
                pv: project(&ch.form.qd.to_dense()),
                pa: project(&ch.form.qdd.to_dense()),
                feed: terms
                    .iter()
                    .map(|t| {
                        let d: f64 = t.feed.iter().zip(&ch.form.w).map(|(a, b)| a * b).sum();
                        let e: f64 = t.feed.iter().zip(&ch.form.wd).map(|(a, b)| a * b).sum();
                        (d, e)
                    })
                    .collect(),
            })
            .collect();
        let no = outs.len();
        let stack = |sel: fn(&OutputModal) -> &Vec<c64>| -> Option<Mat<c64>> {
            if outs.iter().all(|o| sel(o).is_empty()) {
                return None;
            }
            Some(Mat::from_fn(ma, no, |k, o| {
                sel(&outs[o]).get(k).copied().unwrap_or(c64::new(0.0, 0.0))
            }))
        };
        let p = stack(|o| &o.p).unwrap_or_else(|| Mat::zeros(ma, no));
        let pv = stack(|o| &o.pv);
        let pa = stack(|o| &o.pa);
        ModalPrep {
            lambda,
            gk,
            gc,
            has_c,
            outs,
            p,
            pv,
            pa,
        }
    }
}

/// The 1-norm condition number of `K − ω²M + jωC` at `frequency_hz`, estimated on the sparse
/// pencil (one sparse LU and a few solves) for a model the sparse direct method serves; `None`
/// for small or dense models (invert those).
pub fn sparse_condition_estimate(model: &Model, frequency_hz: f64) -> Option<f64> {
    let pencil = sparse::pencil_of(model)?;
    Some(pencil.condition_estimate_jw(2.0 * std::f64::consts::PI * frequency_hz))
}

/// Each output row cut into chunks of `chunk` frequencies, regrouped per chunk: `[chunk][output]`.
fn by_chunk<'a, T>(
    rows: impl Iterator<Item = &'a mut [T]>,
    nchunks: usize,
    no: usize,
    chunk: usize,
) -> Vec<Vec<&'a mut [T]>> {
    let mut out: Vec<Vec<&mut [T]>> = (0..nchunks).map(|_| Vec::with_capacity(no)).collect();
    for row in rows {
        for (c, sl) in row.chunks_mut(chunk).enumerate() {
            out[c].push(sl);
        }
    }
    out
}

// Tests of the fallback kernel on CPUs that have AVX2 switch the fused kernel off here.
#[cfg(test)]
thread_local! {
    static MATMUL_KERNEL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

#[cfg(test)]
fn force_matmul_kernel() -> bool {
    MATMUL_KERNEL.with(|c| c.get())
}

#[cfg(not(test))]
#[inline(always)]
fn force_matmul_kernel() -> bool {
    false
}

struct ModalPrep {
    /// Eigenvalues of the modes the input excites.
    lambda: Vec<c64>,
    /// Modal input per term and active mode, `t * modes + k`.
    gk: Vec<c64>,
    gc: Vec<c64>,
    has_c: Vec<bool>,
    outs: Vec<OutputModal>,
    /// Output rows in the modal basis as (modes × outputs) matrices.
    p: Mat<c64>,
    pv: Option<Mat<c64>>,
    pa: Option<Mat<c64>>,
}

impl Default for ModalScratch {
    fn default() -> Self {
        ModalScratch {
            eta: Mat::new(),
            tmp: Mat::new(),
            w: Vec::new(),
            ph_re: Vec::new(),
            ph_im: Vec::new(),
            ur: Vec::new(),
            ui: Vec::new(),
        }
    }
}

/// Per-thread buffers of the modal kernel, reused from chunk to chunk.
struct ModalScratch {
    eta: Mat<c64>,
    tmp: Mat<c64>,
    w: Vec<f64>,
    ph_re: Vec<Vec<f64>>,
    ph_im: Vec<Vec<f64>>,
    ur: Vec<f64>,
    ui: Vec<f64>,
}

/// `u (+)= (a + jω·g)·φ` over a chunk for one mode and one input term (`g` the damping part, if
/// any), split into real and imaginary parts so the loop vectorises.
#[inline(always)]
fn modal_input<const FIRST: bool>(
    ur: &mut [f64],
    ui: &mut [f64],
    pr: &[f64],
    pi: &[f64],
    w: &[f64],
    a: c64,
    g: Option<c64>,
) {
    let terms = ur.iter_mut().zip(ui.iter_mut()).zip(pr.iter().zip(pi));
    match g {
        Some(g) => {
            for (((r, i), (pr, pi)), wb) in terms.zip(w) {
                let cr = a.re - wb * g.im;
                let ci = a.im + wb * g.re;
                let (xr, xi) = (cr * pr - ci * pi, cr * pi + ci * pr);
                if FIRST {
                    (*r, *i) = (xr, xi);
                } else {
                    *r += xr;
                    *i += xi;
                }
            }
        }
        None => {
            for ((r, i), (pr, pi)) in terms {
                let (xr, xi) = (a.re * pr - a.im * pi, a.re * pi + a.im * pr);
                if FIRST {
                    (*r, *i) = (xr, xi);
                } else {
                    *r += xr;
                    *i += xi;
                }
            }
        }
    }
}

/// Modal superposition for one chunk of frequencies. The modal coordinates of the chunk form a
/// (frequencies × modes) matrix `η`; the outputs are `η·P` (+ `jω·η·P_v` − `ω²·η·P_a`), done
/// with faer's matrix product (which picks SIMD kernels at run time).
fn modal_kernel(
    terms: &[Term],
    prep: &ModalPrep,
    freqs: &[f64],
    out: &mut [&mut [c64]],
    s: &mut ModalScratch,
) {
    let m2 = prep.lambda.len();
    let len = freqs.len();
    let no = prep.outs.len();
    let two_pi = 2.0 * std::f64::consts::PI;
    s.w.clear();
    s.w.extend(freqs.iter().map(|f| two_pi * f));
    s.ph_re.resize(terms.len(), Vec::new());
    s.ph_im.resize(terms.len(), Vec::new());
    for (t, term) in terms.iter().enumerate() {
        let (re, im) = (&mut s.ph_re[t], &mut s.ph_im[t]);
        re.clear();
        im.clear();
        match term.constant_phase() {
            Some(p) => {
                re.resize(len, p.re);
                im.resize(len, p.im);
            }
            None => {
                for &x in &s.w {
                    let p = term.phasor(x);
                    re.push(p.re);
                    im.push(p.im);
                }
            }
        }
    }
    s.eta.resize_with(len, m2, |_, _| c64::new(0.0, 0.0));
    s.ur.resize(len, 0.0);
    s.ui.resize(len, 0.0);
    let (w, ph_re, ph_im) = (&s.w, &s.ph_re, &s.ph_im);
    for k in 0..m2 {
        let l = prep.lambda[k];
        let (ur, ui) = (&mut s.ur[..len], &mut s.ui[..len]);
        let col = s
            .eta
            .col_mut(k)
            .try_as_col_major_mut()
            .expect("owned matrices are column-major")
            .as_slice_mut();
        // re/im are split so the loops vectorise; the first term assigns (no zero-fill pass).
        {
            for t in 0..ph_re.len() {
                let a = prep.gk[t * m2 + k];
                let g = prep.has_c[t].then(|| prep.gc[t * m2 + k]);
                let (pr, pi) = (&ph_re[t][..len], &ph_im[t][..len]);
                if t == 0 {
                    modal_input::<true>(ur, ui, pr, pi, w, a, g);
                } else {
                    modal_input::<false>(ur, ui, pr, pi, w, a, g);
                }
            }
            if ph_re.is_empty() {
                ur.fill(0.0);
                ui.fill(0.0);
            }
            // η = u / (jω − λ)
            let dr = -l.re;
            for (((r, i), wb), z) in ur.iter().zip(ui.iter()).zip(w).zip(col.iter_mut()) {
                let di = wb - l.im;
                let inv = 1.0 / (dr * dr + di * di);
                *z = c64::new((r * dr + i * di) * inv, (i * dr - r * di) * inv);
            }
        }
    }
    let one = c64::new(1.0, 0.0);
    // Each output column is written straight into its destination slice (no staging copy).
    for (o, dst) in out.iter_mut().enumerate() {
        let d = faer::MatMut::from_column_major_slice_mut(&mut dst[..len], len, 1);
        matmul(
            d,
            Accum::Replace,
            s.eta.as_ref(),
            prep.p.as_ref().subcols(o, 1),
            one,
            Par::Seq,
        );
    }
    for (mat, power) in [(&prep.pv, 1), (&prep.pa, 2)] {
        let Some(mat) = mat else { continue };
        s.tmp.resize_with(len, no, |_, _| c64::new(0.0, 0.0));
        matmul(
            s.tmp.as_mut(),
            Accum::Replace,
            s.eta.as_ref(),
            mat.as_ref(),
            one,
            Par::Seq,
        );
        for (o, dst) in out.iter_mut().enumerate() {
            for (b, d) in dst.iter_mut().enumerate().take(len) {
                let z = s.tmp[(b, o)];
                *d += if power == 1 {
                    c64::new(-w[b] * z.im, w[b] * z.re)
                } else {
                    z * (-w[b] * w[b])
                };
            }
        }
    }
    for (o, om) in prep.outs.iter().enumerate() {
        let dst = &mut out[o];
        for (t, &(d, e)) in om.feed.iter().enumerate() {
            if d != 0.0 || e != 0.0 {
                for b in 0..len {
                    dst[b] += c64::new(d, w[b] * e) * c64::new(ph_re[t][b], ph_im[t][b]);
                }
            }
        }
    }
}

/// A frequency-dependent rate `kd` of element `e` (a Maxwell pair's K*(ω), a table's K*(ω) − k)
/// into the direct system at one frequency: `kd·g·gᵀ` into `z` (n × n, row-major), `−kd·(h·W)·g`
/// into the right-hand side `q`; returns the element's road deflection `h·W` (the input phasors
/// `phi` of `terms`).
fn add_dynamic_rate(
    z: &mut [c64],
    q: &mut [c64],
    e: &crate::model::Element,
    kd: c64,
    terms: &[Term],
    phi: &[c64],
) -> c64 {
    let n = q.len();
    let g = &e.dof_gradient;
    let mut hw = c64::new(0.0, 0.0);
    for (t, term) in terms.iter().enumerate() {
        for (hj, fj) in e.road_gradient.iter().zip(&term.feed) {
            hw += phi[t] * (hj * fj);
        }
    }
    for i in 0..n {
        if g[i] == 0.0 {
            continue;
        }
        for j in 0..n {
            z[i * n + j] += kd * (g[i] * g[j]);
        }
        q[i] -= kd * hw * g[i];
    }
    hw
}

fn direct_kernel(
    model: &Model,
    terms: &[Term],
    outputs: &[&Channel],
    freqs: &[f64],
    out: &mut [&mut [c64]],
) {
    let n = model.n_dofs();
    let mut z = vec![c64::new(0.0, 0.0); n * n];
    let mut q = vec![c64::new(0.0, 0.0); n];
    let mut phi = vec![c64::new(0.0, 0.0); terms.len()];
    let two_pi = 2.0 * std::f64::consts::PI;
    // Maxwell elements: their dynamic stiffness K*(ω) on g·gᵀ, and −K*(ω)·g·(h·W) as road force.
    let series: Vec<(&crate::model::Element, crate::model::Series)> = model
        .series_elements()
        .map(|(i, s)| (&model.elements[i], *s))
        .collect();
    // Per Maxwell element: its road deflection h·W at this frequency, then its internal state
    // s = K*(ω)/k·δ (the spring's compression; the force channel is k·s).
    let mut road_part = vec![c64::new(0.0, 0.0); series.len()];
    let mut internal = vec![c64::new(0.0, 0.0); series.len()];
    let reads_internal = outputs.iter().any(|ch| ch.form.has_internal());
    // Tabulated dynamic stiffnesses: K*(ω) − k_static on g·gᵀ (k_static is in K), the same
    // road term; the table lookup allocates nothing.
    let tabulated: Vec<&crate::model::Element> = model
        .elements
        .iter()
        .filter(|e| e.dynamic.is_some())
        .collect();
    // Per tabulated element: its road deflection at this frequency, then its force K*(ω)·δ.
    let mut table_road = vec![c64::new(0.0, 0.0); tabulated.len()];
    let mut table_force = vec![c64::new(0.0, 0.0); tabulated.len()];
    let reads_table = outputs.iter().any(|ch| ch.form.reads_table());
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
        for (ei, (e, s)) in series.iter().enumerate() {
            road_part[ei] =
                add_dynamic_rate(&mut z, &mut q, e, s.dynamic_stiffness(w), terms, &phi);
        }
        for (ti, e) in tabulated.iter().enumerate() {
            let table = e.dynamic.as_ref().expect("filtered");
            let kd = table.at(w) - e.stiffness;
            table_road[ti] = add_dynamic_rate(&mut z, &mut q, e, kd, terms, &phi);
        }
        solve_in_place(&mut z, &mut q, n);
        if reads_table {
            for (ti, e) in tabulated.iter().enumerate() {
                let mut d = table_road[ti];
                for (g, qi) in e.dof_gradient.iter().zip(&q) {
                    if *g != 0.0 {
                        d += qi * *g;
                    }
                }
                table_force[ti] = e.dynamic.as_ref().expect("filtered").at(w) * d;
            }
        }
        if reads_internal {
            for (ei, (e, s)) in series.iter().enumerate() {
                let mut d = road_part[ei];
                for (g, qi) in e.dof_gradient.iter().zip(&q) {
                    if *g != 0.0 {
                        d += qi * *g;
                    }
                }
                internal[ei] = s.dynamic_stiffness(w) * d / s.stiffness;
            }
        }
        for (o, ch) in outputs.iter().enumerate() {
            let form = &ch.form;
            let mut y = c64::new(0.0, 0.0);
            for (e, a) in form.s.nonzeros() {
                y += internal[e] * a;
            }
            for (e, a) in form.t.nonzeros() {
                y += table_force[e] * a;
            }
            for i in 0..n {
                let coef = c64::new(form.q[i] - w * w * form.qdd[i], w * form.qd[i]);
                if coef.re != 0.0 || coef.im != 0.0 {
                    y += coef * q[i];
                }
            }
            for (t, term) in terms.iter().enumerate() {
                for (j, &fj) in term.feed.iter().enumerate() {
                    if fj != 0.0 {
                        y += c64::new(form.w[j], w * form.wd[j]) * (phi[t] * fj);
                    }
                }
            }
            out[o][fi] = y;
        }
    }
}

/// Solve `A x = b` in place for a small dense complex matrix (row-major), Gaussian elimination
/// with partial pivoting. A singular matrix gives non-finite values (at an undamped resonance).
///
/// Hand-written on purpose: the project's pre-study (`rust-stack.md` in the shared reference)
/// measured 100,000 complex 10×10 solves at 87 ms this way against 0.2–0.4 s with faer's LU,
/// and it needs no allocation per frequency; the unit test checks it against faer.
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

    /// The fused kernel's speed rests on pairing every complex mode with its conjugate (half the
    /// multiply–adds): on every preset all excited complex modes must pair up.
    #[test]
    fn conjugate_modes_pair_up_on_every_preset() {
        for name in crate::model::presets::names() {
            let m = crate::model::presets::load(name).unwrap().unwrap();
            let frf = FrequencyResponse::new(&m).unwrap();
            let chans: Vec<_> = m.channels.iter().collect();
            let exc = Excitation::Road {
                speed: RoadSpeed::Fixed(20.0),
                tracks: TrackCoupling::LeftOnly,
            };
            let terms = exc.terms(&m);
            let basis = frf.basis().as_ref().unwrap();
            let prep = frf.prepare_modal(basis, &terms, &chans);
            let fp = fused::FusedPrep::new(&prep, &terms);
            let complex = prep.lambda.iter().filter(|l| l.im != 0.0).count();
            let pairs = fp.pairs();
            assert_eq!(
                2 * pairs,
                complex,
                "{name}: {pairs} pairs of {complex} complex modes"
            );
        }
    }

    /// The fused (AVX2) kernel and the matrix-product kernel are two codings of the same sum:
    /// they agree to rounding on every preset, channel and kind of input, on a grid whose
    /// length is odd and not a multiple of the fused kernel's block (its tail paths).
    #[test]
    fn fused_kernel_equals_matrix_product_kernel() {
        if !fused::available() {
            eprintln!("no AVX2/FMA: only the matrix-product kernel exists here");
            return;
        }
        let f = FrequencyGrid::Log {
            from: 0.05,
            to: 60.0,
            points: 301,
        }
        .frequencies()
        .unwrap();
        for name in crate::model::presets::names() {
            let m = crate::model::presets::load(name).unwrap().unwrap();
            let frf = FrequencyResponse::new(&m).unwrap();
            let chans: Vec<_> = m.channels.iter().collect();
            let mut excitations: Vec<Excitation> =
                (0..m.contacts.len()).map(Excitation::Contact).collect();
            for speed in [RoadSpeed::Fixed(20.0), RoadSpeed::Wavelength(4.5)] {
                for tracks in [TrackCoupling::InPhase, TrackCoupling::LeftOnly] {
                    excitations.push(Excitation::Road { speed, tracks });
                }
            }
            excitations.push(Excitation::force_at(&m, 0, m.bodies[0].cg, [0.0, 0.0, 1.0]));
            for exc in &excitations {
                let a = frf.response(exc, &chans, &f, Method::Modal).unwrap();
                MATMUL_KERNEL.with(|c| c.set(true));
                let b = frf.response(exc, &chans, &f, Method::Modal).unwrap();
                MATMUL_KERNEL.with(|c| c.set(false));
                for o in 0..chans.len() {
                    // Same-unit scale, as in the modal-vs-direct test.
                    let scale = (0..chans.len())
                        .filter(|p| chans[*p].unit == chans[o].unit)
                        .flat_map(|p| b.values[p].iter().map(|z| z.norm()))
                        .fold(0.0, f64::max);
                    for (x, y) in a.values[o].iter().zip(&b.values[o]) {
                        assert!(
                            (x - y).norm() <= 1e-11 * scale.max(1e-300),
                            "{name} {} {exc:?}: fused {x} vs matmul {y}",
                            chans[o].name
                        );
                    }
                }
            }
        }
    }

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

    /// The sparse direct solve equals the dense direct solve and modal superposition (two
    /// independent methods) to 1e-9 on a chain large enough for the sparse path; `auto` takes it
    /// without the eigen-decomposition.
    #[test]
    fn sparse_direct_equals_dense_direct_and_modal() {
        let m = crate::model::builder::test_chain(70, 300.0);
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(20.0),
            tracks: TrackCoupling::InPhase,
        };
        let names = ["b69.z.acc", "b0.z", "s35.force", "tire.force", "b35.z.vel"];
        let chans: Vec<&Channel> = names.iter().map(|c| m.channel(c).unwrap()).collect();
        let freqs: Vec<f64> = (0..300).map(|i| 0.1 * 1.02f64.powi(i)).collect();
        let sparse = FrequencyResponse::new(&m).unwrap();
        assert!(sparse.is_sparse());
        let auto = sparse.response(&exc, &chans, &freqs, Method::Auto).unwrap();
        assert_eq!(auto.method, Method::Direct);
        assert!(
            sparse.modal.get().is_none(),
            "auto computed the eigen-decomposition"
        );
        let dense = FrequencyResponse::dense(&m).unwrap();
        assert!(!dense.is_sparse());
        let direct = dense
            .response(&exc, &chans, &freqs, Method::Direct)
            .unwrap();
        let modal = dense.response(&exc, &chans, &freqs, Method::Modal).unwrap();
        for (o, name) in names.iter().enumerate() {
            let peak = direct.values[o]
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            for (i, f) in freqs.iter().enumerate() {
                let (a, b, c) = (auto.values[o][i], direct.values[o][i], modal.values[o][i]);
                let tol = 1e-9 * b.norm() + 1e-13 * peak;
                assert!(
                    (a - b).norm() <= tol,
                    "{name} at {f} Hz: sparse {a} dense {b}"
                );
                // Modal superposition (conditioning of 140 eigenvectors) to its own accuracy.
                let tol = 1e-6 * b.norm() + 1e-9 * peak;
                assert!(
                    (a - c).norm() <= tol,
                    "{name} at {f} Hz: sparse {a} modal {c}"
                );
            }
        }
    }

    /// The W6 ladder (`bench/peers/w6_scaling.py`): 2 × `nr` bodies (z, roll, pitch) on two rails
    /// joined by rungs, each body on two tires with their own contacts (4 `nr` contacts, 2 `nr`
    /// distinct delays along x).
    fn ladder_toml(nr: usize) -> String {
        use std::fmt::Write;
        let mut s = String::from("[model]\nname = \"ladder\"\n\n");
        let (a, z) = (0.75, 0.3);
        for i in 0..nr {
            let x = -2.0 * a * i as f64;
            for (side, y, yi, yb, yo) in [("l", 0.6, 0.1, 0.3, 0.9), ("r", -0.6, -0.1, -0.1, -0.9)]
            {
                let v = (i * 7 + if side == "r" { 3 } else { 0 }) % 11;
                let m = 100.0 * (1.0 + 0.1 * v as f64 / 11.0);
                let jx = 8.0 * (1.0 + 0.2 * ((i * 3) % 5) as f64 / 5.0);
                let jy = 20.0 * (1.0 + 0.2 * ((i * 5) % 7) as f64 / 7.0);
                writeln!(
                    s,
                    "[[body]]\nname = \"{side}{i}\"\nmass = {m:?}\nixx = {jx:?}\niyy = {jy:?}\n\
                     dofs = [\"z\", \"roll\", \"pitch\"]\ncg = [{x:?}, {y:?}, {z:?}]\n[body.points]\n\
                     f = [{:?}, {y:?}, {z:?}]\nb = [{:?}, {y:?}, {z:?}]\nif = [{:?}, {yi:?}, {z:?}]\n\
                     ib = [{:?}, {yb:?}, {z:?}]\ntf = [{:?}, {yo:?}, {z:?}]\ntb = [{:?}, {:?}, {z:?}]\n",
                    x + a,
                    x - a,
                    x + 0.5,
                    x - 0.5,
                    x + 0.5,
                    x - 0.5,
                    2.0 * y - yo
                )
                .unwrap();
            }
        }
        for i in 0..nr {
            for (side, y) in [("l", 0.9), ("r", -0.9)] {
                for (e, dx, yc) in [("f", 0.5, y), ("b", -0.5, y / 3.0)] {
                    let x = -2.0 * a * i as f64 + dx;
                    writeln!(
                        s,
                        "[[contact]]\nname = \"c{side}{i}{e}\"\nx = {x:?}\ny = {yc:?}\n"
                    )
                    .unwrap();
                }
            }
        }
        for i in 0..nr {
            for side in ["l", "r"] {
                for e in ["f", "b"] {
                    writeln!(
                        s,
                        "[[element]]\nname = \"t{side}{i}{e}\"\ntype = \"tire\"\n\
                         from = \"road.c{side}{i}{e}\"\nto = \"{side}{i}.t{e}\"\nstiffness = 200000.0\n"
                    )
                    .unwrap();
                }
                if i > 0 {
                    let f = if side == "l" { 1.0 } else { 1.07 };
                    let k = f * 1e5 * (1.0 + 0.1 * ((i * 5) % 13) as f64 / 13.0);
                    let c = f * 400.0 * (1.0 + 0.5 * ((i * 3) % 7) as f64 / 7.0);
                    writeln!(
                        s,
                        "[[element]]\nname = \"s{side}{i}\"\ntype = \"spring-damper\"\n\
                         from = \"{side}{}.b\"\nto = \"{side}{i}.f\"\nstiffness = {k:?}\ndamping = {c:?}\n",
                        i - 1
                    )
                    .unwrap();
                }
            }
            for (e, f) in [("f", 1.0), ("b", 0.93)] {
                let k = f * 5e4 * (1.0 + 0.1 * ((i * 3) % 11) as f64 / 11.0);
                let c = f * 200.0 * (1.0 + 0.5 * ((i * 5) % 7) as f64 / 7.0);
                writeln!(
                    s,
                    "[[element]]\nname = \"rung{i}{e}\"\ntype = \"spring-damper\"\n\
                     from = \"r{i}.i{e}\"\nto = \"l{i}.i{e}\"\nstiffness = {k:?}\ndamping = {c:?}\n"
                )
                .unwrap();
            }
        }
        s
    }

    /// Many delayed contacts (the W6 ladder: 80 contacts, 40 distinct delays) on the sparse path
    /// (sparse input terms, precomputed road feed) equal the dense direct solve and modal
    /// superposition to 1e-9, and the superposition of the single-contact responses with the
    /// delays `Δx/V` and track weights computed here from the contact positions.
    #[test]
    fn sparse_direct_with_many_delayed_contacts_equals_dense_and_superposition() {
        let nr = 20;
        let m = Model::from_toml(&ladder_toml(nr)).unwrap();
        assert_eq!((m.n_dofs(), m.contacts.len()), (6 * nr, 4 * nr));
        // Displacement, acceleration, a rail spring, a rung and tires (they read the road).
        let names = [
            "l19.z",
            "r7.roll.acc",
            "l3.pitch.vel",
            "sr11.force",
            "rung5b.force",
            "tl0f.force",
            "tr19b.force",
            "tl10b.force",
        ];
        let chans: Vec<&Channel> = names
            .iter()
            .map(|c| m.channel(c).unwrap_or_else(|| panic!("no channel {c}")))
            .collect();
        let freqs: Vec<f64> = (0..60).map(|i| 0.2 * 1.08f64.powi(i)).collect();
        let sparse = FrequencyResponse::new(&m).unwrap();
        assert!(sparse.is_sparse());
        let dense = FrequencyResponse::dense(&m).unwrap();
        let v = 20.0;
        let front = m.contacts.iter().map(|c| c.x).fold(f64::MIN, f64::max);
        for tracks in [TrackCoupling::InPhase, TrackCoupling::AntiPhase] {
            let exc = Excitation::Road {
                speed: RoadSpeed::Fixed(v),
                tracks,
            };
            let terms = exc.terms(&m);
            assert_eq!(terms.len(), 2 * nr, "one term per distinct delay");
            let auto = sparse.response(&exc, &chans, &freqs, Method::Auto).unwrap();
            assert_eq!(auto.method, Method::Direct);
            let direct = dense
                .response(&exc, &chans, &freqs, Method::Direct)
                .unwrap();
            let modal = dense.response(&exc, &chans, &freqs, Method::Modal).unwrap();
            // Σ_j weight_j·e^{−jω(x_front − x_j)/V}·H_j(ω), H_j the response to contact j alone.
            let mut sum = vec![vec![c64::new(0.0, 0.0); freqs.len()]; names.len()];
            for (j, c) in m.contacts.iter().enumerate() {
                let h = sparse
                    .response(&Excitation::Contact(j), &chans, &freqs, Method::Direct)
                    .unwrap();
                let wt = match (tracks, c.y > 0.0) {
                    (TrackCoupling::InPhase, _) | (_, true) => 1.0,
                    _ => -1.0,
                };
                for (o, s) in sum.iter_mut().enumerate() {
                    for (i, f) in freqs.iter().enumerate() {
                        let th = -2.0 * std::f64::consts::PI * f * (front - c.x) / v;
                        s[i] += h.values[o][i] * c64::new(th.cos(), th.sin()) * wt;
                    }
                }
            }
            for (o, name) in names.iter().enumerate() {
                let peak = direct.values[o]
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max);
                assert!(peak > 0.0, "{name} not excited");
                for (i, f) in freqs.iter().enumerate() {
                    let (a, b, c) = (auto.values[o][i], direct.values[o][i], modal.values[o][i]);
                    let tol = 1e-9 * b.norm() + 1e-13 * peak;
                    assert!(
                        (a - b).norm() <= tol,
                        "{tracks:?} {name} at {f} Hz: sparse {a} dense {b}"
                    );
                    let d = sum[o][i];
                    assert!(
                        (a - d).norm() <= 1e-9 * d.norm() + 1e-12 * peak,
                        "{tracks:?} {name} at {f} Hz: sparse {a} superposition {d}"
                    );
                    let tol = 1e-6 * b.norm() + 1e-9 * peak;
                    assert!(
                        (a - c).norm() <= tol,
                        "{tracks:?} {name} at {f} Hz: sparse {a} modal {c}"
                    );
                }
            }
        }
    }

    /// The sparse condition estimate is a lower bound of the exact 1-norm condition number
    /// (Gauss–Jordan inverse of the study) within a factor of 3.
    #[test]
    fn sparse_condition_estimate_brackets_the_exact_one() {
        let m = crate::model::builder::test_chain(80, 300.0);
        for f in [0.3, 2.0, 9.5, 40.0] {
            let est = sparse_condition_estimate(&m, f).unwrap();
            let w = 2.0 * std::f64::consts::PI * f;
            let n = m.n_dofs();
            let z = Mat::<c64>::from_fn(n, n, |i, j| {
                c64::new(
                    m.stiffness[(i, j)] - w * w * m.mass[(i, j)],
                    w * m.damping[(i, j)],
                )
            });
            let inv = z.partial_piv_lu().inverse();
            let norm1 = |a: &Mat<c64>| {
                (0..n)
                    .map(|j| (0..n).map(|i| a[(i, j)].norm()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            let exact = norm1(&z) * norm1(&inv);
            assert!(
                est <= exact * (1.0 + 1e-9) && est >= exact / 3.0,
                "{f} Hz: {est} vs {exact}"
            );
        }
        assert!(sparse_condition_estimate(
            &crate::model::presets::load("quarter-car").unwrap().unwrap(),
            1.0
        )
        .is_none());
    }
}
