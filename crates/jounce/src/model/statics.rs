//! Static equilibrium under gravity, for linear and nonlinear element laws.
//!
//! Gravity acts at each body's CG, so its generalised force is `−m·g` on the body's z DOF (if it has
//! one) and nothing else. An element with compression `δ = g·q` (road at rest) and force `F(δ, 0)`
//! contributes `−g·F` to the generalised forces, so equilibrium is
//!
//! ```text
//! r(q) = F_g − Σₑ gₑ·Fₑ(gₑ·q, 0) = 0
//! ```
//!
//! solved by Newton's method with the tangent stiffness `Σₑ kₑ(δₑ)·gₑ·gₑᵀ` and a backtracking line
//! search (lift-off and stops make `r` only piecewise smooth). For linear laws the first Newton
//! step is the exact solution of `K q = F_g` (plus preloads).

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use serde::Serialize;

use super::{Body, Dof, Element, Model};

/// Static displacements and element loads.
#[derive(Debug, Clone, Serialize)]
pub struct StaticState {
    /// Displacement of each DOF from the geometry in the model file (m or rad).
    pub displacement: Vec<f64>,
    /// Compression of each element, m (the sag of a suspension spring or tire).
    pub element_deflection: Vec<f64>,
    /// Force in each element, N (positive in compression: the load it carries).
    pub element_force: Vec<f64>,
    /// Largest remaining generalised force imbalance, N (or N·m).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// Why there is no static equilibrium.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the model has no static equilibrium: {0}")]
pub struct NoEquilibrium(pub String);

/// Generalised gravity force: `−m·g` on every body's z DOF (through the joints: a body whose z
/// a joint eliminated loads the DOFs it follows).
pub fn gravity_force(model: &Model) -> Vec<f64> {
    gravity_of(&model.bodies, model.gravity, model.n_dofs())
}

/// `Σ_bodies −m·g·∂z_cg/∂q` for `n` DOFs.
pub(crate) fn gravity_of(bodies: &[Body], gravity: f64, n: usize) -> Vec<f64> {
    let mut f = vec![0.0; n];
    for b in bodies {
        let Some(k) = b.dofs.iter().position(|d| *d == Dof::Z) else {
            continue;
        };
        for &(j, t) in &b.dof_map[k] {
            f[j] -= b.mass * gravity * t;
        }
    }
    f
}

/// The static equilibrium of the model, or why there is none (as found when it was assembled:
/// [`Model::require_equilibrium`], cloned).
pub fn static_state(model: &Model) -> Result<StaticState, NoEquilibrium> {
    model.require_equilibrium().cloned()
}

/// Models with at least this many DOFs solve the tangent stiffness with the sparse Cholesky
/// (`linalg::sparse::SparseLlt`: O(n) for a chain); below, the dense Cholesky is faster.
pub(crate) const SPARSE_MIN_DOFS: usize = 64;

/// An element's non-zero DOF-gradient entries `(dof, g)`: the few DOFs its ends move.
fn gradient_entries(e: &Element) -> Vec<(usize, f64)> {
    e.dof_gradient
        .iter()
        .enumerate()
        .filter(|(_, g)| **g != 0.0)
        .map(|(i, g)| (i, *g))
        .collect()
}

/// `g·q` over the non-zero entries (the compression with the road at rest).
fn compression(g: &[(usize, f64)], q: &[f64]) -> f64 {
    g.iter().map(|&(i, gi)| gi * q[i]).sum()
}

/// `r(q)` into `r`; returns max |r|.
fn residual(
    elements: &[Element],
    grads: &[Vec<(usize, f64)>],
    fg: &[f64],
    q: &[f64],
    r: &mut [f64],
) -> f64 {
    r.copy_from_slice(fg);
    for (e, g) in elements.iter().zip(grads) {
        let f = e.law.force(compression(g, q), 0.0);
        for &(i, gi) in g {
            r[i] -= gi * f;
        }
    }
    r.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Whether `r` is zero to the precision `r(q)` can be evaluated at `q`: per DOF, the rounding of
/// its terms `|F_g| + Σₑ |gₑ|·(|Fₑ| + kₑ·Σⱼ|gₑⱼ·qⱼ|)` (a compression is a difference of
/// displacements, so a stiff element turns the rounding of `q` into force), with a margin; or
/// below a relative 1e-9 of the largest load. An absolute tolerance refused equilibria of stiff
/// models (a 1e13 N/m suspension balances to 1e-5 N of a 4.5 kN load, which is rounding).
fn balanced(
    elements: &[Element],
    grads: &[Vec<(usize, f64)>],
    fg: &[f64],
    q: &[f64],
    r: &[f64],
    scale: f64,
) -> bool {
    let mut bound: Vec<f64> = fg.iter().map(|f| f.abs()).collect();
    for (e, g) in elements.iter().zip(grads) {
        let d = compression(g, q);
        let (f, k, _) = e.law.tangent(d, 0.0);
        let spread: f64 = g.iter().map(|&(i, gi)| (gi * q[i]).abs()).sum();
        let term = f.abs() + k.abs() * spread;
        for &(i, gi) in g {
            bound[i] += gi.abs() * term;
        }
    }
    r.iter()
        .zip(&bound)
        .all(|(ri, b)| ri.abs() <= 1e-9 * scale.max(1.0) || ri.abs() <= 1e3 * f64::EPSILON * b)
}

/// The Newton step `J⁻¹ r` with the tangent stiffness `J = Σₑ kₑ·gₑ·gₑᵀ` at `q`, assembled from
/// the elements' few non-zero gradient entries; dense Cholesky or sparse Cholesky. `None`: not
/// positive definite.
fn newton_step(
    elements: &[Element],
    grads: &[Vec<(usize, f64)>],
    q: &[f64],
    r: &[f64],
    sparse: bool,
) -> Option<Vec<f64>> {
    let n = q.len();
    let tangents = elements
        .iter()
        .zip(grads)
        .map(|(e, g)| (e.law.tangent(compression(g, q), 0.0).1, g))
        .filter(|(k, _)| *k != 0.0);
    if sparse {
        let mut lower = Vec::new();
        for (k, g) in tangents {
            for &(a, ga) in g {
                for &(b, gb) in g {
                    if a >= b {
                        lower.push((a, b, k * ga * gb));
                    }
                }
            }
        }
        let llt = crate::linalg::sparse::SparseLlt::new(n, &lower)?;
        let mut step = r.to_vec();
        llt.solve_in_place(&mut step);
        return Some(step);
    }
    let mut j = Mat::<f64>::zeros(n, n);
    for (k, g) in tangents {
        for &(a, ga) in g {
            for &(b, gb) in g {
                j[(a, b)] += k * ga * gb;
            }
        }
    }
    let llt = j.llt(Side::Lower).ok()?;
    let rhs = Mat::<f64>::from_fn(n, 1, |i, _| r[i]);
    let step = llt.solve(&rhs);
    Some((0..n).map(|i| step[(i, 0)]).collect())
}

/// Newton's method on `r(q) = 0` from `q = 0`; the tangent solved sparse from
/// [`SPARSE_MIN_DOFS`] DOFs.
pub(crate) fn solve(elements: &[Element], fg: &[f64]) -> Result<StaticState, NoEquilibrium> {
    solve_with(elements, fg, fg.len() >= SPARSE_MIN_DOFS)
}

/// [`solve`] with the tangent solved by the sparse (`true`) or dense Cholesky.
pub(crate) fn solve_with(
    elements: &[Element],
    fg: &[f64],
    sparse: bool,
) -> Result<StaticState, NoEquilibrium> {
    let n = fg.len();
    let grads: Vec<Vec<(usize, f64)>> = elements.iter().map(gradient_entries).collect();
    let scale = fg.iter().fold(0.0f64, |m, x| m.max(x.abs()))
        + elements.iter().map(|e| e.law.preload.abs()).sum::<f64>();
    let tol = 1e-13 * scale.max(1.0);
    let mut q = vec![0.0; n];
    let mut r = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut r_trial = vec![0.0; n];
    let mut norm = residual(elements, &grads, fg, &q, &mut r);
    let mut iterations = 0;
    while norm > tol && iterations < 200 {
        iterations += 1;
        let Some(step) = newton_step(elements, &grads, &q, &r, sparse) else {
            return Err(NoEquilibrium(
                "the tangent stiffness is singular (a rigid-body mode, or every element holding a \
                 body has lifted off or has no stiffness)"
                    .into(),
            ));
        };
        let mut alpha = 1.0;
        let improved = loop {
            for i in 0..n {
                trial[i] = q[i] + alpha * step[i];
            }
            let nt = residual(elements, &grads, fg, &trial, &mut r_trial);
            if nt < norm {
                q.copy_from_slice(&trial);
                r.copy_from_slice(&r_trial);
                norm = nt;
                break true;
            }
            if alpha < 1e-8 {
                break false;
            }
            alpha *= 0.5;
        };
        if !improved {
            // No further progress possible at this precision.
            break;
        }
    }
    if !balanced(elements, &grads, fg, &q, &r, scale) {
        return Err(NoEquilibrium(format!(
            "Newton's method stopped with a force imbalance of {norm:.3e} N after {iterations} \
             iterations (a spring too soft to carry its load, or stops and lift-off that leave no \
             equilibrium)"
        )));
    }
    let element_deflection: Vec<f64> = grads.iter().map(|g| compression(g, &q)).collect();
    let element_force = elements
        .iter()
        .zip(&element_deflection)
        .map(|(e, d)| e.law.force(*d, 0.0))
        .collect();
    Ok(StaticState {
        displacement: q,
        element_deflection,
        element_force,
        residual: norm,
        iterations,
    })
}

/// The force a joint carries at the static equilibrium in one of its shared directions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointReaction {
    /// The joint's name.
    pub joint: String,
    /// The shared direction (`x`, `y`, `z`, `roll`, `pitch`, `yaw`).
    pub direction: &'static str,
    /// Force (N; N·m for a rotation) the joint applies to its first point `a` along
    /// `+direction`; its second point `b` gets the opposite.
    pub force: f64,
}

/// The joints' constraint forces at the static equilibrium (Lagrange multipliers of the
/// eliminated constraints): with the joints' rows `G` (∂(motion_a − motion_b)/∂q over the
/// unjoined DOFs) and the unjoined generalised residual `r = F_g − Σ gₑ·Fₑ` at the equilibrium's
/// element forces, `r + Gᵀλ = 0`, solved as `λ = −(G Gᵀ)⁻¹ G r` (exact: the reduced equilibrium
/// makes r a combination of the rows, which is checked). Empty for a model without joints.
pub fn joint_reactions(model: &Model) -> Result<Vec<JointReaction>, NoEquilibrium> {
    let spec = model.spec();
    if spec.joints.is_empty() {
        return Ok(Vec::new());
    }
    let eq = model.require_equilibrium().map_err(|e| e.clone())?;
    let mut free = spec.clone();
    free.joints.clear();
    free.model.allow_rigid_body_modes = true;
    let unjoined = super::assemble::assemble(&free).map_err(|e| {
        NoEquilibrium(format!(
            "the model without its joints does not assemble ({}), so the joint forces are unknown",
            e.message
        ))
    })?;
    let same = unjoined.elements.len() == model.elements.len()
        && unjoined
            .elements
            .iter()
            .zip(&model.elements)
            .all(|(a, b)| a.name == b.name);
    if !same {
        return Err(NoEquilibrium(
            "the elements of the model without its joints differ (a bug)".into(),
        ));
    }
    let n = unjoined.n_dofs();
    let mut r = gravity_force(&unjoined);
    for (e, f) in unjoined.elements.iter().zip(&eq.element_force) {
        for (ri, g) in r.iter_mut().zip(&e.dof_gradient) {
            *ri -= g * f;
        }
    }
    // One row per joint direction: the gradient of motion_a − motion_b (a point's motion from
    // its channel, a rotation from its body's; ground and motions a body lacks are zero).
    let grad = |reference: &str, d: Dof| -> Vec<f64> {
        let zero = vec![0.0; n];
        if reference == "ground" || reference.starts_with("ground.") {
            return zero;
        }
        let name = match (d.is_rotation(), reference.split_once('.')) {
            (true, Some((b, _))) => format!("{b}.{d}"),
            (false, Some((b, p))) => format!("{b}.{p}.{d}"),
            (_, None) => format!("{reference}.{d}"),
        };
        unjoined
            .channel(&name)
            .map_or(zero, |c| c.form.q.to_dense())
    };
    let mut rows: Vec<(String, &'static str, Vec<f64>)> = Vec::new();
    for j in &spec.joints {
        for d in j.directions.get_ref() {
            let d = *d.get_ref();
            let ga = grad(j.a.get_ref(), d);
            let gb = grad(j.b.get_ref(), d);
            let row = ga.iter().zip(&gb).map(|(a, b)| a - b).collect();
            rows.push((j.name.get_ref().clone(), d.name(), row));
        }
    }
    let m = rows.len();
    let ggt = Mat::<f64>::from_fn(m, m, |i, k| {
        rows[i].2.iter().zip(&rows[k].2).map(|(a, b)| a * b).sum()
    });
    let gr = Mat::<f64>::from_fn(m, 1, |i, _| {
        -rows[i].2.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>()
    });
    let llt = ggt.llt(Side::Lower).map_err(|_| {
        NoEquilibrium(
            "the joints' directions are redundant (one constraint written twice), so their forces are not unique".into(),
        )
    })?;
    let lambda = llt.solve(&gr);
    // r + Gᵀλ = 0 up to rounding.
    let scale = r.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1.0);
    for (i, ri) in r.iter().enumerate() {
        let v = ri + (0..m).map(|k| rows[k].2[i] * lambda[(k, 0)]).sum::<f64>();
        if v.abs() > 1e-6 * scale {
            return Err(NoEquilibrium(format!(
                "the joint forces do not balance the unjoined DOF {} (residual {v:.3e})",
                unjoined.dofs[i].name
            )));
        }
    }
    Ok(rows
        .into_iter()
        .enumerate()
        .map(|(k, (joint, direction, _))| JointReaction {
            joint,
            direction,
            force: lambda[(k, 0)],
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use crate::model::{presets, Model};

    /// A very stiff suspension: the equilibrium exists (the sprung mass barely compresses the
    /// suspension), and the tire carries the whole weight, k·δ = (m_s + m_u)·g.
    #[test]
    fn stiff_suspension_balances_to_rounding() {
        let src = presets::source("quarter-car")
            .unwrap()
            .replace("stiffness = \"22 kN/m\"", "stiffness = 1e13");
        let m = Model::from_toml(&src).unwrap();
        let s = super::static_state(&m).expect("an equilibrium");
        let tire = m.element_index("tire").unwrap();
        let susp = m.element_index("susp").unwrap();
        let w = (454.5 + 45.45) * m.gravity;
        assert!((s.element_force[tire] - w).abs() < 1e-6 * w);
        assert!((s.element_force[susp] - 454.5 * m.gravity).abs() < 1e-6 * w);
        assert!((s.element_deflection[tire] - w / 176e3).abs() < 1e-9);
    }

    /// The sparse Cholesky path gives the dense path's equilibrium to 1e-12 (relative to the
    /// largest displacement): on a 50-DOF chain (linear laws: one Newton step solves it) and on
    /// the nonlinear full car (progressive springs, bump stops: several Newton steps).
    #[test]
    fn sparse_statics_equal_dense_statics() {
        let chain = crate::model::builder::test_chain(50, 300.0);
        let car = presets::load("full-car-7dof-nonlinear").unwrap().unwrap();
        for m in [&chain, &car] {
            let fg = super::gravity_force(m);
            let dense = super::solve_with(&m.elements, &fg, false).unwrap();
            let sparse = super::solve_with(&m.elements, &fg, true).unwrap();
            let big = dense
                .displacement
                .iter()
                .fold(0.0f64, |a, x| a.max(x.abs()));
            // (The nonlinear car's file geometry is already its equilibrium, with preloads: a
            // sag of zero, so the displacements compare against a millimetre.)
            let big = big.max(1e-3);
            for (a, b) in dense.displacement.iter().zip(&sparse.displacement) {
                assert!((a - b).abs() <= 1e-12 * big, "{}: {a} vs {b}", m.name);
            }
            for (a, b) in dense.element_force.iter().zip(&sparse.element_force) {
                let w = dense
                    .element_force
                    .iter()
                    .fold(0.0f64, |a, x| a.max(x.abs()));
                assert!((a - b).abs() <= 1e-12 * w, "{}: {a} vs {b}", m.name);
            }
        }
        // Closed form for the chain: the tire carries the whole weight, spring i the weight of
        // the bodies above it.
        let s = super::static_state(&chain).unwrap();
        let weights: Vec<f64> = chain
            .bodies
            .iter()
            .map(|b| b.mass * chain.gravity)
            .collect();
        let total: f64 = weights.iter().sum();
        let tire = chain.element_index("tire").unwrap();
        assert!((s.element_force[tire] - total).abs() < 1e-9 * total);
        let s10 = chain.element_index("s10").unwrap();
        let above: f64 = weights[10..].iter().sum();
        assert!((s.element_force[s10] - above).abs() < 1e-9 * total);
    }

    /// A 400-DOF chain takes the sparse path (from 64 DOFs) and still balances every spring's
    /// load exactly (400 rather than 2,000 keeps the unoptimised test build quick).
    #[test]
    fn large_chain_statics_are_sparse_and_exact() {
        let chain = crate::model::builder::test_chain(400, 300.0);
        let s = super::static_state(&chain).unwrap();
        let w: Vec<f64> = chain
            .bodies
            .iter()
            .map(|b| b.mass * chain.gravity)
            .collect();
        let total: f64 = w.iter().sum();
        let mut above = total;
        for (i, e) in chain.elements.iter().enumerate() {
            // Element i carries the bodies i.. (the tire is element 0, spring i joins i−1, i).
            assert!(
                (s.element_force[i] - above).abs() < 1e-9 * total,
                "{}",
                e.name
            );
            above -= w[i];
        }
    }

    /// No element carries the load: refused, not balanced by the rounding rule.
    #[test]
    fn no_equilibrium_is_still_refused() {
        let elements = vec![];
        assert!(super::solve(&elements, &[-100.0]).is_err());
    }
}
