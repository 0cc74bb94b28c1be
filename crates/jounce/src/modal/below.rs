//! Only the modes below a frequency (`modes --below F`), what a ride engineer asks of a large
//! model, without the `O((2n)³)` eigen-decomposition of the whole state matrix:
//!
//! 1. the undamped modes from the symmetric problem (`O(n³)` with a small constant, as in the
//!    full analysis, so the undamped frequencies and shapes are the same numbers);
//! 2. a reduced basis: the undamped modes up to three times the cut-off, in which the damped
//!    problem is small (`Φᵣᵀ C Φᵣ`) and its roots are good first guesses;
//! 3. each guess refined on the full sparse pencil `T(λ) = λ²M + λC + K` by Rayleigh quotient
//!    iteration for the complex-symmetric quadratic problem (`x ← T(λ)⁻¹ T'(λ) x`, then `λ` the
//!    root of `xᵀT(λ)x = 0` nearest the last), to a residual at rounding level; one sparse LU per
//!    step (O(n) on a chain).
//!
//! The roots are then paired with the undamped modes exactly as in the full analysis. Whenever
//! a check fails (a refinement that does not converge, two guesses converging to one root, a
//! mode under the cut-off left without its roots, a dense or small model where the reduction
//! does not pay) the full analysis is run and filtered instead, so the answer is always the full
//! solution's modes under the cut-off (tested against it).

use faer::{c64, Mat};

use super::{finish, modes, ModalError, ModalResult, Root};
use crate::linalg::eigen::undamped;
use crate::linalg::sparse::SparsePencil;
use crate::model::Model;

/// Largest density of K, M, C for the reduced path (a sparse LU of a dense matrix costs as much
/// as a dense one, so such models take the full analysis).
const DENSITY: f64 = 0.25;

/// The modes whose undamped natural frequency is at most `below_hz`, with the same values as
/// [`modes`] gives for them.
pub fn modes_below(model: &Model, below_hz: f64) -> Result<ModalResult, ModalError> {
    Ok(modes_below_path(model, below_hz)?.0)
}

/// [`modes_below`] and whether the reduced path answered (false: the full analysis, filtered).
pub(crate) fn modes_below_path(
    model: &Model,
    below_hz: f64,
) -> Result<(ModalResult, bool), ModalError> {
    if let Some(names) = model.frequency_dependent() {
        return Err(ModalError::FrequencyDependent(names));
    }
    if let Some(r) = reduced(model, below_hz)? {
        return Ok((r, true));
    }
    let mut full = modes(model)?;
    full.modes.retain(|m| m.undamped_hz <= below_hz);
    Ok((full, false))
}

/// The reduced path, `None` when it does not apply or a check fails.
fn reduced(model: &Model, below_hz: f64) -> Result<Option<ModalResult>, ModalError> {
    if model.n_internal_states() > 0 {
        return Ok(None); // Maxwell elements: their states are in the full analysis only
    }
    let n = model.n_dofs();
    let und = undamped(&model.mass, &model.stiffness)?;
    let keep: Vec<bool> = (0..n).map(|k| und.frequency_hz(k) <= below_hz).collect();
    let wanted = keep.iter().filter(|k| **k).count();
    let wmax = und.omega2.iter().cloned().fold(0.0, f64::max);
    if und
        .omega2
        .iter()
        .any(|w| *w <= 1e-10 * wmax.max(f64::MIN_POSITIVE))
    {
        return Ok(None); // rigid-body modes: the full analysis handles them
    }
    // The basis: every mode up to three times the cut-off, and a few more than wanted.
    let r = (0..n)
        .filter(|&k| und.frequency_hz(k) <= 3.0 * below_hz)
        .count()
        .max(wanted + 8)
        .min(n);
    if wanted == 0 || 2 * r > n || n < 16 {
        return Ok(None);
    }
    let Some(pencil) = SparsePencil::from_sparse(
        model.stiffness_sparse(),
        model.mass_sparse(),
        model.damping_sparse(),
        DENSITY,
    ) else {
        return Ok(None);
    };
    let phi_r = und.shapes.subcols(0, r).to_owned();
    let c_r = phi_r.transpose() * (model.damping() * &phi_r);
    let mut a = Mat::<f64>::zeros(2 * r, 2 * r);
    for i in 0..r {
        a[(i, r + i)] = 1.0;
        a[(r + i, i)] = -und.omega2[i];
        for j in 0..r {
            a[(r + i, r + j)] = -c_r[(i, j)];
        }
    }
    let Ok(evd) = a.eigen() else {
        return Ok(None);
    };
    let s = evd.S().column_vector();
    let v = evd.U();
    let norms = pencil.norms();
    let mut roots: Vec<Root> = Vec::new();
    for i in 0..2 * r {
        let l0 = s[i];
        let is_real = l0.im.abs() <= 1e-9 * l0.norm();
        if !is_real && l0.im < 0.0 {
            continue;
        }
        // Start: the reduced shape in model coordinates.
        let mut x: Vec<c64> = (0..n)
            .map(|row| {
                (0..r)
                    .map(|k| v[(k, i)] * phi_r[(row, k)])
                    .fold(c64::new(0.0, 0.0), |acc, t| acc + t)
            })
            .collect();
        // A guess that does not converge is dropped: if it was a wanted mode's root, that
        // mode ends without its roots and the full analysis answers.
        let Some((lambda, shape)) = refine(&pencil, norms, l0, &mut x) else {
            continue;
        };
        let is_real = lambda.im.abs() <= 1e-9 * lambda.norm();
        if !is_real && lambda.im < 0.0 {
            continue;
        }
        roots.push(Root {
            lambda: if is_real {
                c64::new(lambda.re, 0.0)
            } else {
                lambda
            },
            shape,
            pair: !is_real,
        });
    }
    // Two guesses that converged to one root: keep one, remember the root (another was missed;
    // if a wanted mode is paired with such a root the full analysis answers).
    let mut order: Vec<usize> = (0..roots.len()).collect();
    order.sort_by(|&a, &b| {
        let (a, b) = (roots[a].lambda, roots[b].lambda);
        a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re))
    });
    let same = |a: c64, b: c64| (a - b).norm() <= 1e-8 * a.norm().max(b.norm());
    let mut drop = vec![false; roots.len()];
    let mut clustered: Vec<c64> = Vec::new();
    for w in order.windows(2) {
        let (a, b) = (roots[w[0]].lambda, roots[w[1]].lambda);
        if same(a, b) {
            drop[w[1]] = true;
            clustered.push(a);
        }
    }
    let mut kept_roots = Vec::with_capacity(roots.len());
    for (j, r) in roots.into_iter().enumerate() {
        if !drop[j] {
            kept_roots.push(r);
        }
    }
    let roots = kept_roots;
    let suspect: Vec<bool> = roots
        .iter()
        .map(|r| clustered.iter().any(|c| same(*c, r.lambda)))
        .collect();
    let Some(modes) = finish(
        model,
        &und,
        roots,
        &keep,
        Some(&suspect),
        crate::par::faer_par(n),
    ) else {
        return Ok(None);
    };
    Ok(Some(ModalResult {
        dofs: model.dof_names(),
        modes,
        proportional_damping: super::is_classically_damped(model),
    }))
}

/// Rayleigh quotient iteration for `T(λ) x = 0`, `T(λ) = λ²M + λC + K` complex symmetric:
/// `x ← T(λ)⁻¹ T'(λ) x`, `λ` ← the root of `xᵀ T(λ) x = 0` nearest the last. Stops at a residual
/// `‖T(λ)x‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖)‖x‖)` below 1e-14 (or when `T(λ)` is exactly singular);
/// `None` if it is still above 1e-10 after the last step.
fn refine(
    pencil: &SparsePencil,
    [nk, nc, nm]: [f64; 3],
    start: c64,
    x: &mut Vec<c64>,
) -> Option<(c64, Vec<c64>)> {
    let norm = |x: &[c64]| x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
    let residual = |l: c64, x: &[c64]| {
        let t = pencil.apply(l, x);
        norm(&t) / ((l.norm_sqr() * nm + l.norm() * nc + nk) * norm(x))
    };
    let mut lambda = start;
    let mut vals = Vec::with_capacity(pencil.nnz());
    let scale = norm(x);
    if scale == 0.0 || !scale.is_finite() {
        return None;
    }
    x.iter_mut().for_each(|v| *v /= scale);
    // λ from the start vector first (the reduced λ is already close).
    lambda = nearest_root(pencil.forms(x), lambda).unwrap_or(lambda);
    for _ in 0..12 {
        if residual(lambda, x) <= 1e-14 {
            break;
        }
        pencil.values_into(lambda, &mut vals);
        let Some(f) = pencil.factor_values(&vals) else {
            break; // T(λ) singular: λ is a root to rounding
        };
        let mut y = pencil.apply_derivative(lambda, x);
        f.solve_in_place(&mut y);
        let s = norm(&y);
        if s == 0.0 || !s.is_finite() {
            break;
        }
        y.iter_mut().for_each(|v| *v /= s);
        *x = y;
        lambda = nearest_root(pencil.forms(x), lambda)?;
    }
    (residual(lambda, x) <= 1e-10).then(|| (lambda, x.clone()))
}

/// The root of `m λ² + c λ + k = 0` nearest `near`.
pub(super) fn nearest_root([k, c, m]: [c64; 3], near: c64) -> Option<c64> {
    if m.norm() == 0.0 {
        return None;
    }
    let d = (c * c - m * k * 4.0).sqrt();
    let (r1, r2) = ((-c + d) / (m * 2.0), (-c - d) / (m * 2.0));
    let r = if (r1 - near).norm() <= (r2 - near).norm() {
        r1
    } else {
        r2
    };
    (r.re.is_finite() && r.im.is_finite()).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::{modes_with, ModeKind, Shapes};

    /// The reduced path gives the full solution's modes under the cut-off: same frequencies,
    /// damping ratios, poles, energy fractions and complex shapes (the full solution is the
    /// eigen-decomposition of the whole 2n state matrix, an independent method).
    #[test]
    fn modes_below_equal_the_full_solution() {
        for (n, c) in [(80, 300.0), (70, 3000.0)] {
            let m = crate::model::builder::test_chain(n, c);
            let full = modes_with(&m, crate::par::faer_par, Shapes::Full).unwrap();
            // A cut-off between the 8th and the 9th mode.
            let f = 0.5 * (full.modes[7].undamped_hz + full.modes[8].undamped_hz);
            let (below, reduced) = modes_below_path(&m, f).unwrap();
            assert!(
                reduced,
                "the reduced path did not answer (chain {n}, c {c})"
            );
            assert_eq!(below.modes.len(), 8);
            assert_eq!(below.dofs, full.dofs);
            assert_eq!(below.proportional_damping, full.proportional_damping);
            for m in &below.modes {
                assert_eq!(m.kind, ModeKind::Underdamped, "chain {n}, c {c}");
            }
            let ctx = format!("chain {n}, c {c}");
            crate::modal::tests::assert_same_modes(&below.modes, &full.modes, 1e-9, 1e-7, &ctx);
        }
    }

    /// Small models take the full analysis, filtered: the same modes.
    #[test]
    fn small_models_take_the_full_analysis() {
        let m = crate::model::presets::load("full-car-10dof")
            .unwrap()
            .unwrap();
        let full = modes(&m).unwrap();
        let (below, reduced) = modes_below_path(&m, 5.0).unwrap();
        assert!(!reduced);
        let expect: Vec<f64> = full
            .modes
            .iter()
            .map(|x| x.undamped_hz)
            .filter(|f| *f <= 5.0)
            .collect();
        let got: Vec<f64> = below.modes.iter().map(|x| x.undamped_hz).collect();
        assert_eq!(got, expect);
        assert!(!got.is_empty() && got.len() < full.modes.len());
    }
}
