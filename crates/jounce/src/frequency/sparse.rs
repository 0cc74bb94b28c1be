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
pub(crate) fn output_rows(outputs: &[&Channel]) -> Vec<Vec<(usize, f64, f64, f64)>> {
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

/// The sparse direct kernel over one chunk of frequencies (same outputs as `direct_kernel`).
pub(crate) fn kernel(
    pencil: &SparsePencil,
    terms: &[Term],
    outputs: &[&Channel],
    rows: &[Vec<(usize, f64, f64, f64)>],
    freqs: &[f64],
    out: &mut [&mut [c64]],
) {
    let n = pencil.n();
    let mut q = vec![c64::new(0.0, 0.0); n];
    let mut vals = Vec::with_capacity(pencil.nnz());
    let mut phi = vec![c64::new(0.0, 0.0); terms.len()];
    let two_pi = 2.0 * std::f64::consts::PI;
    for (fi, &f) in freqs.iter().enumerate() {
        let w = two_pi * f;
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
        pencil.solve_jw_in_place(w, &mut vals, &mut q);
        for (o, ch) in outputs.iter().enumerate() {
            let form = &ch.form;
            let mut y = c64::new(0.0, 0.0);
            for &(i, a, b, c) in &rows[o] {
                y += c64::new(a - w * w * c, w * b) * q[i];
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
