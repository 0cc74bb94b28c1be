//! The undamped generalised symmetric eigenproblem `K φ = ω² M φ` (Cholesky of M, then the
//! symmetric eigenproblem), below the model: assembly uses it to reject rigid-body modes, modal
//! analysis to pair damped with undamped modes.

use faer::{Mat, Side};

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
/// (`M = LLᵀ`, then the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`).
pub fn undamped(mass: &Mat<f64>, stiffness: &Mat<f64>) -> Result<UndampedModes, EigenError> {
    let n = mass.nrows();
    let llt = mass
        .llt(Side::Lower)
        .map_err(|_| EigenError::MassNotPositiveDefinite)?;
    let l = llt.L();
    // X = L⁻¹ K, then A = L⁻¹ Xᵀ = L⁻¹ K L⁻ᵀ (K symmetric).
    let mut x = stiffness.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    // Symmetrise against round-off.
    let a = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::NoConvergence)?;
    let omega2: Vec<f64> = (0..n).map(|i| evd.S().column_vector()[i]).collect();
    let mut shapes = evd.U().to_owned();
    l.transpose()
        .solve_upper_triangular_in_place(shapes.as_mut());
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
