//! The undamped generalised symmetric eigenproblem `K φ = ω² M φ` (Cholesky of M, then the
//! symmetric eigenproblem), below the model: assembly uses it to reject rigid-body modes, modal
//! analysis to pair damped with undamped modes.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{
    evd_real, evd_scratch, self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors,
    EvdParams, SchurParams,
};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Auto, Mat, MatRef, Par, Side, Spec};

fn default<T: Default>() -> T {
    T::default()
}

/// Why an eigen solve failed (modal analysis reports it as `modal::ModalError`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// The mass matrix is not positive definite.
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The eigenvalue solver did not converge.
    #[error("the eigenvalue solver did not converge")]
    NoConvergence,
    /// Modal analysis of a model with tabulated dynamic-stiffness elements (named).
    #[error("modal analysis cannot use the tabulated dynamic stiffness of {0} (its rate depends on the frequency, so the model has no eigenvalues); give the element a `fit` (a spring-damper and a Maxwell branch), or run the frequency response")]
    FrequencyDependent(String),
}

/// Undamped modes: `omega2[k]` ascending, column k of `shapes` its M-orthonormal mode shape
/// (`ΦᵀMΦ = I`, `ΦᵀKΦ = diag(ω²)`).
#[derive(Debug, Clone)]
pub struct UndampedModes {
    /// Squared natural frequencies, (rad/s)², ascending.
    pub omega2: Vec<f64>,
    /// Mode shapes as columns, M-orthonormal.
    pub shapes: Mat<f64>,
}

impl UndampedModes {
    /// Kinetic-energy fraction of each DOF in mode `k`: `φᵢ·(Mφ)ᵢ`; they sum to 1.
    pub fn energy_fractions(&self, mass: &Mat<f64>, k: usize) -> Vec<f64> {
        let n = mass.nrows();
        let phi = self.shapes.col(k);
        (0..n)
            .map(|i| {
                let mphi: f64 = (0..n).map(|j| mass[(i, j)] * phi[j]).sum();
                phi[i] * mphi
            })
            .collect()
    }

    /// Natural frequency of mode `k` in Hz (0 for a rigid-body mode).
    pub fn frequency_hz(&self, k: usize) -> f64 {
        self.omega2[k].max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// Solve `K φ = ω² M φ` for symmetric K and symmetric positive definite M via Cholesky
/// (`M = LLᵀ`, then the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`). A large problem (from
/// dimension 1,600, `par::FAER_PARALLEL_MIN_DIM`) runs on all threads, a small one on the
/// calling thread (`par::faer_par`).
pub fn undamped(mass: &Mat<f64>, stiffness: &Mat<f64>) -> Result<UndampedModes, EigenError> {
    undamped_with(mass, stiffness, crate::par::faer_par(mass.nrows()))
}

/// [`undamped`] with the parallelism given (the tests compare both).
pub(crate) fn undamped_with(
    mass: &Mat<f64>,
    stiffness: &Mat<f64>,
    par: Par,
) -> Result<UndampedModes, EigenError> {
    let n = mass.nrows();
    // A diagonal M (the W6 chain and ladder, for instance) needs no Cholesky: L = diag(√m), and
    // L⁻¹ K L⁻ᵀ and the shapes' back-substitution are scalings instead of three O(n³)
    // triangular solves.
    let diagonal = (0..n).all(|j| (0..n).all(|i| i == j || mass[(i, j)] == 0.0));
    let lower = if diagonal {
        if !(0..n).all(|i| mass[(i, i)] > 0.0 && mass[(i, i)].is_finite()) {
            return Err(EigenError::MassNotPositiveDefinite);
        }
        None
    } else {
        let llt = mass
            .llt(Side::Lower)
            .map_err(|_| EigenError::MassNotPositiveDefinite)?;
        Some(llt.L().to_owned())
    };
    let a = match &lower {
        None => {
            let d: Vec<f64> = (0..n).map(|i| 1.0 / mass[(i, i)].sqrt()).collect();
            // Symmetric by construction (K symmetric, entries scaled by d_i d_j).
            Mat::<f64>::from_fn(n, n, |i, j| {
                0.5 * (stiffness[(i, j)] + stiffness[(j, i)]) * d[i] * d[j]
            })
        }
        Some(l) => {
            // X = L⁻¹ K, then A = L⁻¹ Xᵀ = L⁻¹ K L⁻ᵀ (K symmetric).
            let mut x = stiffness.clone();
            solve_lower_triangular_in_place(l.as_ref(), x.as_mut(), par);
            let mut a = x.transpose().to_owned();
            solve_lower_triangular_in_place(l.as_ref(), a.as_mut(), par);
            // Symmetrise against round-off.
            Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
        }
    };
    let mut s = Diag::<f64>::zeros(n);
    let mut shapes = Mat::<f64>::zeros(n, n);
    let scratch = self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::Yes, par, default());
    self_adjoint_evd(
        a.as_ref(),
        s.as_mut(),
        Some(shapes.as_mut()),
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        default(),
    )
    .map_err(|_| EigenError::NoConvergence)?;
    drop(a);
    let omega2: Vec<f64> = s.column_vector().iter().copied().collect();
    // Φ = L⁻ᵀ U.
    match &lower {
        None => {
            for k in 0..n {
                for (i, x) in shapes.col_mut(k).iter_mut().enumerate() {
                    *x /= mass[(i, i)].sqrt();
                }
            }
        }
        Some(l) => {
            solve_upper_triangular_in_place(l.transpose(), shapes.as_mut(), par);
        }
    }
    // Sign convention: largest component positive.
    for k in 0..n {
        let mut big = 0.0f64;
        for i in 0..n {
            if shapes[(i, k)].abs() > big.abs() {
                big = shapes[(i, k)];
            }
        }
        if big < 0.0 {
            for i in 0..n {
                shapes[(i, k)] = -shapes[(i, k)];
            }
        }
    }
    Ok(UndampedModes { omega2, shapes })
}

/// The eigen-decomposition of a real square matrix `a` with the parallelism given: eigenvalues
/// as real and imaginary parts, and the real eigenvector matrix in LAPACK's packing (a real
/// eigenvalue's vector is its column; a complex pair `j, j + 1` (`im[j + 1] = −im[j]`) has the
/// vectors `U[:, j] ± i·U[:, j + 1]`). faer's `Mat::eigen` makes the same decomposition and
/// then expands it into a complex `n × n` matrix (twice the memory, and a copy) that modal
/// analysis does not need: it reads half of the vectors' rows.
pub(crate) fn real_eigen(a: MatRef<'_, f64>, par: Par) -> Result<RealEigen, EigenError> {
    let n = a.nrows();
    let mut u = Mat::<f64>::zeros(n, n);
    let (re, im) = real_evd(a, Some(u.as_mut()), par)?;
    Ok(RealEigen { re, im, u })
}

/// The eigenvalues of a real square matrix `a` (real and imaginary parts, in the order
/// [`real_eigen`] gives them), from its real Schur form computed without the Schur vectors:
/// the QR sweeps then update only the active window, and neither the vectors' accumulation nor
/// the back-substitution and the `n × n × n` product of the eigenvectors is done (at 4,000, the
/// state matrix of a 2,000-DOF model, measured: 40–50 % less time than the full decomposition).
pub(crate) fn real_eigenvalues(
    a: MatRef<'_, f64>,
    par: Par,
) -> Result<(Vec<f64>, Vec<f64>), EigenError> {
    real_evd(a, None, par)
}

/// Largest number of shifts per multishift QR sweep of the eigenvalues-only Schur form.
const MAX_SHIFTS: usize = 64;
/// Largest aggressive-early-deflation window of the eigenvalues-only Schur form.
const MAX_DEFLATION_WINDOW: usize = 128;

/// faer's shift count for a Hessenberg matrix of dimension `dim`, at most [`MAX_SHIFTS`].
extern "C" fn shift_count(dim: usize, active: usize) -> usize {
    let auto: SchurParams = Auto::<f64>::auto();
    (auto.recommended_shift_count)(dim, active).min(MAX_SHIFTS)
}

/// faer's deflation window for dimension `dim`, at most [`MAX_DEFLATION_WINDOW`].
extern "C" fn deflation_window(dim: usize, active: usize) -> usize {
    let auto: SchurParams = Auto::<f64>::auto();
    (auto.recommended_deflation_window)(dim, active).min(MAX_DEFLATION_WINDOW)
}

/// The parameters of the eigenvalues-only decomposition: faer's, with the shifts and the
/// aggressive-early-deflation window of a large matrix capped ([`MAX_SHIFTS`],
/// [`MAX_DEFLATION_WINDOW`]; faer's, LAPACK's choice, are 128 and 192 from dimension 3,000 on,
/// 256 and 384 from 6,000). faer deflates each window with the unblocked double-shift QR,
/// accumulating its transformations, at a cost cubic in the window, where LAPACK recurses into
/// the multishift code. Measured (BENCHMARKS.md): 15–20 % less time on the 4,000-dimensional
/// state matrix of the W6 chain and on a random dense matrix, the same on the W6 ladder's and
/// at dimension 6,000; below dimension 3,000 faer's own values are within the caps.
fn eigenvalue_params() -> Spec<EvdParams, f64> {
    let mut p: EvdParams = Auto::<f64>::auto();
    p.schur.recommended_shift_count = shift_count;
    p.schur.recommended_deflation_window = deflation_window;
    Spec::new(p)
}

/// `evd_real` with the right vectors into `u` when given.
fn real_evd(
    a: MatRef<'_, f64>,
    u: Option<faer::MatMut<'_, f64>>,
    par: Par,
) -> Result<(Vec<f64>, Vec<f64>), EigenError> {
    let n = a.nrows();
    let mut re = Diag::<f64>::zeros(n);
    let mut im = Diag::<f64>::zeros(n);
    let (vectors, params) = match u.is_some() {
        true => (ComputeEigenvectors::Yes, default()),
        false => (ComputeEigenvectors::No, eigenvalue_params()),
    };
    let scratch = evd_scratch::<f64>(n, ComputeEigenvectors::No, vectors, par, params);
    evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        None,
        u,
        par,
        MemStack::new(&mut MemBuffer::new(scratch)),
        params,
    )
    .map_err(|_| EigenError::NoConvergence)?;
    Ok((
        re.column_vector().iter().copied().collect(),
        im.column_vector().iter().copied().collect(),
    ))
}

/// [`real_eigen`]'s result: eigenvalue `i` is `re[i] + i·im[i]`; `u` the vectors, packed.
pub(crate) struct RealEigen {
    pub(crate) re: Vec<f64>,
    pub(crate) im: Vec<f64>,
    pub(crate) u: Mat<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{Rng, SeedableRng};

    /// The eigenvalues-only decomposition with the capped shifts and window, at a dimension where
    /// the caps are in force (3,000), gives a known spectrum: a block upper-triangular `T` whose
    /// 2 × 2 diagonal blocks are the pairs `−ζω ± iω√(1 − ζ²)` (1,500 of them, ω from 1 to 100
    /// rad/s, well apart) under a small random upper coupling, seen through a dense orthogonal
    /// similarity `A = Q₃Q₂Q₁ T Q₁Q₂Q₃` of three reflectors `Qₖ = I − 2vₖvₖᵀ` (the eigenvalues of
    /// `A` are those of `T`).
    #[test]
    fn eigenvalues_only_give_a_known_spectrum() {
        let pairs = 1500;
        let n = 2 * pairs;
        // The caps are in force at this dimension, in the parameters the path takes.
        let schur = eigenvalue_params().config.schur;
        assert_eq!((schur.recommended_shift_count)(n, n), MAX_SHIFTS);
        assert_eq!(
            (schur.recommended_deflation_window)(n, n),
            MAX_DEFLATION_WINDOW
        );
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let zeta = 0.05;
        let mut known = Vec::with_capacity(n);
        let mut t = Mat::<f64>::zeros(n, n);
        for k in 0..pairs {
            let w = 1.0 + 99.0 * k as f64 / (pairs - 1) as f64;
            let (re, im) = (-zeta * w, w * (1.0 - zeta * zeta).sqrt());
            let i = 2 * k;
            t[(i, i)] = re;
            t[(i + 1, i + 1)] = re;
            t[(i, i + 1)] = im;
            t[(i + 1, i)] = -im;
            known.push((re, im));
            known.push((re, -im));
            for j in i + 2..n {
                t[(i, j)] = 0.02 * unit();
                t[(i + 1, j)] = 0.02 * unit();
            }
        }
        // Three reflectors Q = I − 2vvᵀ in turn: A Q = A − 2 (A v) vᵀ, then Q (A Q) =
        // A Q − 2 v (vᵀ A Q).
        let mut a = t;
        for _ in 0..3 {
            let mut v: Vec<f64> = (0..n).map(|_| unit()).collect();
            let s = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v.iter_mut().for_each(|x| *x /= s);
            let av: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[(i, j)] * v[j]).sum())
                .collect();
            let aq = Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)] - 2.0 * av[i] * v[j]);
            let vaq: Vec<f64> = (0..n)
                .map(|j| (0..n).map(|i| v[i] * aq[(i, j)]).sum())
                .collect();
            a = Mat::<f64>::from_fn(n, n, |i, j| aq[(i, j)] - 2.0 * v[i] * vaq[j]);
        }
        let (re, im) = real_eigenvalues(a.as_ref(), crate::par::faer_par(n)).unwrap();
        let mut got: Vec<(f64, f64)> = re.into_iter().zip(im).collect();
        // The imaginary parts are 0.066 rad/s apart or more: sorting by them pairs each
        // computed eigenvalue with its known one.
        got.sort_by(|a, b| a.1.total_cmp(&b.1));
        known.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst = got
            .iter()
            .zip(&known)
            .map(|(g, k)| (g.0 - k.0).hypot(g.1 - k.1))
            .fold(0.0, f64::max);
        // faer and LAPACK reach ≈ 2e-12 here (condition numbers ≈ 1): 1e-10 leaves a margin of 40.
        assert!(worst < 1e-10, "worst eigenvalue error {worst:e} rad/s");
    }
}
