//! Static equilibrium of the linear model under gravity.
//!
//! Gravity acts at each body's CG, so its generalised force is `−m·g` on the body's z DOF (if it has
//! one) and nothing else. The static deflections solve `K q = F_g`; each element's static force is
//! `k·δ` (positive in compression), i.e. the load it carries.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use serde::Serialize;

use super::{Dof, Model};

/// Static displacements and element loads.
#[derive(Debug, Clone, Serialize)]
pub struct StaticState {
    /// Displacement of each DOF from the unloaded geometry (m or rad).
    pub displacement: Vec<f64>,
    /// Compression of each element, m.
    pub element_deflection: Vec<f64>,
    /// Force in each element, N (positive in compression: the load it carries).
    pub element_force: Vec<f64>,
}

/// Why there is no static equilibrium.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the model has no static equilibrium: the stiffness matrix is singular (a rigid-body mode)"
)]
pub struct NoEquilibrium;

/// Solve `K q = F_g`.
pub fn static_state(model: &Model) -> Result<StaticState, NoEquilibrium> {
    let n = model.n_dofs();
    let mut f = Mat::<f64>::zeros(n, 1);
    for (i, d) in model.dofs.iter().enumerate() {
        if d.dof == Dof::Z {
            f[(i, 0)] = -model.bodies[d.body].mass * model.gravity;
        }
    }
    let llt = model
        .stiffness
        .llt(Side::Lower)
        .map_err(|_| NoEquilibrium)?;
    let q = llt.solve(&f);
    let displacement: Vec<f64> = (0..n).map(|i| q[(i, 0)]).collect();
    let element_deflection: Vec<f64> = model
        .elements
        .iter()
        .map(|e| {
            e.dof_gradient
                .iter()
                .zip(&displacement)
                .map(|(g, x)| g * x)
                .sum()
        })
        .collect();
    let element_force = model
        .elements
        .iter()
        .zip(&element_deflection)
        .map(|(e, d)| e.stiffness * d)
        .collect();
    Ok(StaticState {
        displacement,
        element_deflection,
        element_force,
    })
}
