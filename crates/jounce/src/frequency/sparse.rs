//! The direct method on large sparse models: `(K − ω²M + jωC) Q = F(ω)` per frequency on the
//! sparse pencil of [`crate::linalg::sparse`] (faer's sparse LU, symbolic once). For a chain of
//! n bodies a frequency costs O(n) instead of the dense O(n³) solve or the O(n³)
//! eigen-decomposition of modal superposition; the dense kernels stay for small models, where
//! they are faster. Tested against the dense direct solve and modal superposition (`mod.rs`).

use faer::c64;

use super::excitation::Term;
pub(crate) use crate::linalg::sparse::SparsePencil;
use crate::model::{Channel, Model};

/// Models with at least this many DOFs and at most [`SPARSE_DENSITY`] non-zeros use the sparse
/// direct solve (methods `auto` and `direct`); below, the dense kernels are faster.
pub const SPARSE_MIN_DOFS: usize = 64;
/// Largest fraction of non-zero entries in K, M, C together for the sparse path.
pub const SPARSE_DENSITY: f64 = 0.25;

/// The sparse pencil of a model the sparse direct method serves (`None`: small or dense).
pub(crate) fn pencil_of(model: &Model) -> Option<SparsePencil> {
    if model.n_dofs() < SPARSE_MIN_DOFS {
        return None;
    }
    SparsePencil::from_sparse(
        model.stiffness_sparse(),
        model.mass_sparse(),
        model.damping_sparse(),
        SPARSE_DENSITY,
    )
}

/// An output's non-zero coefficients on q, q̇, q̈: `(dof, a, b, c)`.
fn output_rows(outputs: &[&Channel]) -> Vec<Vec<(usize, f64, f64, f64)>> {
    outputs
        .iter()
        .map(|ch| {
            let f = &ch.form;
            let mut dofs: Vec<usize> =
                f.q.nonzeros()
                    .chain(f.qd.nonzeros())
                    .chain(f.qdd.nonzeros())
                    .map(|(i, _)| i)
                    .collect();
            dofs.sort_unstable();
            dofs.dedup();
            dofs.into_iter()
                .map(|i| (i, f.q[i], f.qd[i], f.qdd[i]))
                .collect()
        })
        .collect()
}

/// The input terms and outputs of one response reduced to their non-zeros, once per response:
/// the per-frequency work is then the sparse LU plus O(non-zeros). A road contact feeds only its
/// tire's DOFs, so a model with many delayed contacts (one term per distinct delay) has a few
/// entries per term where the dense vectors of [`Term`] hold N.
pub(crate) struct SparseInput {
    /// Term `t`'s generalised force is `entries[starts[t]..starts[t + 1]]`.
    starts: Vec<usize>,
    /// `(dof, k, c)`: the force `(k + jω c)·φ_t(ω)` on that DOF.
    entries: Vec<(usize, f64, f64)>,
    /// Per output: its coefficients on q, q̇, q̈ (see [`output_rows`]).
    rows: Vec<Vec<(usize, f64, f64, f64)>>,
    /// Per output, its direct road feed (channels that read the road, like a tire's force):
    /// `(t, d, e)` adds `(d + jω e)·φ_t(ω)`, with `d = Σ_j feed_j·w_j`, `e = Σ_j feed_j·ẇ_j` (as
    /// the modal path's `OutputModal::feed`); terms that do not reach the output are left out.
    feeds: Vec<Vec<(usize, f64, f64)>>,
}

impl SparseInput {
    pub(crate) fn new(terms: &[Term], outputs: &[&Channel]) -> Self {
        let mut starts = Vec::with_capacity(terms.len() + 1);
        let mut entries = Vec::new();
        starts.push(0);
        for term in terms {
            entries.extend(
                term.k
                    .iter()
                    .zip(&term.c)
                    .enumerate()
                    .filter(|(_, (k, c))| **k != 0.0 || **c != 0.0)
                    .map(|(i, (k, c))| (i, *k, *c)),
            );
            starts.push(entries.len());
        }
        // Each term's contacts (usually one or two: those sharing its delay).
        let contacts: Vec<Vec<(usize, f64)>> = terms
            .iter()
            .map(|t| {
                t.feed
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| **f != 0.0)
                    .map(|(j, f)| (j, *f))
                    .collect()
            })
            .collect();
        let feeds = outputs
            .iter()
            .map(|ch| {
                let form = &ch.form;
                contacts
                    .iter()
                    .enumerate()
                    .filter_map(|(t, cs)| {
                        let d: f64 = cs.iter().map(|&(j, f)| f * form.w[j]).sum();
                        let e: f64 = cs.iter().map(|&(j, f)| f * form.wd[j]).sum();
                        (d != 0.0 || e != 0.0).then_some((t, d, e))
                    })
                    .collect()
            })
            .collect();
        SparseInput {
            starts,
            entries,
            rows: output_rows(outputs),
            feeds,
        }
    }
}

/// The sparse direct kernel over one chunk of frequencies (same outputs as `direct_kernel`).
pub(crate) fn kernel(
    pencil: &SparsePencil,
    terms: &[Term],
    input: &SparseInput,
    freqs: &[f64],
    out: &mut [&mut [c64]],
) {
    let n = pencil.n();
    let zero = c64::new(0.0, 0.0);
    let mut q = vec![zero; n];
    let mut vals = Vec::with_capacity(pencil.nnz());
    let mut phi = vec![zero; terms.len()];
    let two_pi = 2.0 * std::f64::consts::PI;
    for (fi, &f) in freqs.iter().enumerate() {
        let w = two_pi * f;
        for (p, term) in phi.iter_mut().zip(terms) {
            *p = term.phasor(w);
        }
        q.fill(zero);
        for (t, &p) in phi.iter().enumerate() {
            for &(i, k, c) in &input.entries[input.starts[t]..input.starts[t + 1]] {
                q[i] += c64::new(k, w * c) * p;
            }
        }
        pencil.solve_jw_in_place(w, &mut vals, &mut q);
        for (o, (row, feed)) in input.rows.iter().zip(&input.feeds).enumerate() {
            let mut y = zero;
            for &(i, a, b, c) in row {
                y += c64::new(a - w * w * c, w * b) * q[i];
            }
            for &(t, d, e) in feed {
                y += c64::new(d, w * e) * phi[t];
            }
            out[o][fi] = y;
        }
    }
}
