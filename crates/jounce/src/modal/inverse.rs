//! All the damped roots of a large sparse model without the eigenvectors of its state matrix:
//!
//! 1. the eigenvalues of the `2n × 2n` state matrix from its real Schur form computed without
//!    the Schur vectors ([`real_eigenvalues`]: 40–50 % less time than the full
//!    eigen-decomposition, which is almost all of `modes` on a large model);
//! 2. each root's displacement shape by inverse iteration on the sparse pencil
//!    `T(λ) = λ²M + λC + K` at that eigenvalue (one sparse LU, O(n) on a chain, and a few
//!    solves from a fixed start), then `λ` polished to the root of `xᵀT(λ)x = 0` nearest it
//!    (`T` is complex symmetric, so this two-sided Rayleigh functional is second-order
//!    accurate);
//! 3. for a cluster of eigenvalues closer than [`GAP`] of their modulus (a periodic or
//!    symmetric structure gives near-repeated roots, whose single vectors inverse iteration
//!    cannot separate), a basis of their invariant subspace by subspace iteration on the state
//!    at the cluster's mean, and the roots and shapes of the pencil projected on it
//!    ([`subspace`]).
//!
//! The Schur form gives every eigenvalue, so no root can be missed; inverse iteration at an
//! eigenvalue accurate to rounding converges by the ratio of that rounding to the distance to
//! the next eigenvalue per step, subspace iteration by the cluster's radius over its distance
//! to the next eigenvalue. Every root is checked: a cluster must be of one kind (complex pairs
//! or real roots), of at most [`CLUSTER`] roots and separated from the rest by [`SEPARATION`];
//! the polished or projected `λ` must stay with its eigenvalue; and the residual must be at
//! rounding level. When a check fails, or the model is small, dense or has internal (Maxwell)
//! states, the caller takes the full decomposition instead (tested against it, `mod.rs`).

use faer::linalg::solvers::Solve;
use faer::{c64, Mat, MatRef, Par};
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use super::{poles, ModalError, Pole, Root};
use crate::frequency::pencil_of;
use crate::linalg::eigen::real_eigenvalues;
use crate::linalg::sparse::{Factor, SparsePencil};
use crate::model::Model;
use crate::par::prelude::*;

/// Smallest distance from a root to any other eigenvalue, relative to its modulus, for its
/// shape to come from inverse iteration (the convergence factor per step is the eigenvalue's
/// rounding over this distance: ≈ 1e-16 · ‖A‖ / (1e-6 |λ|)).
pub(super) const GAP: f64 = 1e-6;
/// Inverse-iteration steps per root.
const STEPS: usize = 3;
/// Largest number of close eigenvalues taken together by subspace iteration (more: the full
/// decomposition).
const CLUSTER: usize = 8;
/// Largest radius of a cluster of close eigenvalues (their distance from their mean) relative
/// to its distance to the nearest other eigenvalue: the subspace converges by this ratio per
/// step, taking as many steps as bring it to 1e-16 (17 at this bound).
const SEPARATION: f64 = 0.1;
/// Largest accepted residual `‖T(λ)x‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖)‖x‖)`.
const RESIDUAL: f64 = 1e-11;

/// The damped roots of `model` from the eigenvalues of its state matrix `a` (Schur form with
/// the parallelism `par`) and inverse iteration on its sparse pencil, in the order of the
/// eigenvalues, as [`super::roots_from_real_evd`] gives them from the full decomposition; `None`
/// when the method does not apply or a check fails (see the module's text).
pub(super) fn roots(
    model: &Model,
    a: MatRef<'_, f64>,
    par: Par,
) -> Result<Option<Vec<Root>>, ModalError> {
    if model.n_internal_states() > 0 {
        return Ok(None); // a Maxwell element's state is not in the pencil
    }
    let Some(pencil) = pencil_of(model) else {
        return Ok(None); // small or dense: the full decomposition is the better method
    };
    let (re, im) = real_eigenvalues(a, par)?;
    Ok(roots_of(&pencil, &re, &im))
}

/// [`roots`] from the eigenvalues `re + i·im` of the state matrix of `pencil`'s model.
fn roots_of(pencil: &SparsePencil, re: &[f64], im: &[f64]) -> Option<Vec<Root>> {
    let all: Vec<c64> = re.iter().zip(im).map(|(&r, &i)| c64::new(r, i)).collect();
    let gaps = nearest_other(&all);
    let poles = poles(re, im);
    let mut pole_of = vec![None; all.len()];
    for (k, p) in poles.iter().enumerate() {
        pole_of[p.index] = Some(k);
    }
    // The roots in groups of eigenvalues closer than `GAP` (most of them alone); a group is
    // the roots of one kind (pairs or real) and none of the conjugates or rigid-body poles
    // that `poles` leaves out.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for members in clusters(&all) {
        let group: Vec<usize> = members.iter().filter_map(|&i| pole_of[i]).collect();
        if group.is_empty() {
            continue; // conjugates, rigid-body poles
        }
        let one_kind = group.iter().all(|&k| poles[k].pair == poles[group[0]].pair);
        if group.len() != members.len() || group.len() > CLUSTER || !one_kind {
            return None;
        }
        groups.push(group);
    }
    let norms = pencil.norms();
    // One fixed start for every lone root (inverse iteration needs only a component along the
    // wanted vector, which a random vector has).
    let start = random_vector(pencil.n(), SEED);
    let found: Vec<Vec<(usize, Root)>> = groups
        .par_iter()
        .map(|group| match group[..] {
            [k] => {
                let p = &poles[k];
                shape(pencil, norms, p, gaps[p.index], &start).map(|r| vec![(k, r)])
            }
            _ => subspace(pencil, norms, &poles, group, &all),
        })
        .collect::<Option<_>>()?;
    let mut out: Vec<Option<Root>> = poles.iter().map(|_| None).collect();
    for (k, root) in found.into_iter().flatten() {
        out[k] = Some(root);
    }
    out.into_iter().collect()
}

/// Seed of the start vectors.
const SEED: u64 = 0x6a6f756e6365;

/// `n` complex values uniform in `[-1, 1)²` from the seed `seed`.
fn random_vector(n: usize, seed: u64) -> Vec<c64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0; // [-1, 1)
    (0..n).map(|_| c64::new(unit(), unit())).collect()
}

/// The distance from each of `z` to the nearest other one (∞ for a single value), by a sweep
/// over the values sorted by real part.
fn nearest_other(z: &[c64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..z.len()).collect();
    order.sort_by(|&a, &b| z[a].re.total_cmp(&z[b].re));
    let mut best = vec![f64::INFINITY; z.len()];
    for (pos, &i) in order.iter().enumerate() {
        for &j in &order[pos + 1..] {
            if z[j].re - z[i].re >= best[i] {
                break;
            }
            let d = (z[j] - z[i]).norm();
            best[i] = best[i].min(d);
            best[j] = best[j].min(d);
        }
        for &j in order[..pos].iter().rev() {
            if z[i].re - z[j].re >= best[i] {
                break;
            }
            best[i] = best[i].min((z[j] - z[i]).norm());
        }
    }
    best
}

/// Whether `a` and `b` are closer than [`GAP`] of the larger modulus (their shapes are then
/// taken together, as a basis of their invariant subspace).
fn close(a: c64, b: c64) -> bool {
    (a - b).norm() < GAP * a.norm().max(b.norm())
}

/// The groups of `z` linked by [`close`] (directly or through others), each in increasing
/// index order, the groups by their first index; by a sweep over the values sorted by real
/// part.
fn clusters(z: &[c64]) -> Vec<Vec<usize>> {
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut order: Vec<usize> = (0..z.len()).collect();
    order.sort_by(|&a, &b| z[a].re.total_cmp(&z[b].re));
    let mut parent: Vec<usize> = (0..z.len()).collect();
    for (pos, &i) in order.iter().enumerate() {
        // |zⱼ| ≤ |zᵢ| + d, so d < GAP·max(|zᵢ|, |zⱼ|) needs d < GAP·|zᵢ| / (1 − GAP).
        let reach = GAP * z[i].norm() / (1.0 - GAP);
        for &j in &order[pos + 1..] {
            if z[j].re - z[i].re >= reach {
                break;
            }
            if close(z[i], z[j]) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of = vec![usize::MAX; z.len()];
    for i in 0..z.len() {
        let r = root(&mut parent, i);
        if group_of[r] == usize::MAX {
            group_of[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of[r]].push(i);
    }
    groups
}

/// The factorised `T(s)`; an `s` exact to the last bit can make the LU exactly singular: then
/// a shift a few roundings away (still far inside any gap) serves the same.
fn factor_at(pencil: &SparsePencil, s: c64) -> Option<Factor> {
    let mut vals = Vec::with_capacity(pencil.nnz());
    pencil.values_into(s, &mut vals);
    pencil.factor_values(&vals).or_else(|| {
        pencil.values_into(s * (1.0 + 1e-14), &mut vals);
        pencil.factor_values(&vals)
    })
}

/// The 2-norm of `x`.
fn norm(x: &[c64]) -> f64 {
    x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

/// `‖T(λ)x‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖)‖x‖)` for a unit `x`.
fn residual(pencil: &SparsePencil, [nk, nc, nm]: [f64; 3], lambda: c64, x: &[c64]) -> f64 {
    norm(&pencil.apply(lambda, x)) / (lambda.norm_sqr() * nm + lambda.norm() * nc + nk)
}

/// The roots and shapes of a cluster of close eigenvalues (the poles `members`, of one kind;
/// `all` every eigenvalue), `None` if a check fails: subspace iteration on the state with
/// `T(σ)` at their mean `σ` (a basis `X` of their invariant subspace, converging by the
/// cluster's radius over its distance to the nearest other eigenvalue per step, at most
/// [`SEPARATION`]), then the
/// projected problem `Xᵀ T(λ) X y = 0` (`T` is complex symmetric, so its left vectors are the
/// right ones transposed and this two-sided projection is exact on the invariant subspace):
/// its `k` roots nearest `σ` and their shapes `X y`.
fn subspace(
    pencil: &SparsePencil,
    norms: [f64; 3],
    poles: &[Pole],
    members: &[usize],
    all: &[c64],
) -> Option<Vec<(usize, Root)>> {
    let k = members.len();
    let pair = poles[members[0]].pair;
    let sigma = members.iter().map(|&m| poles[m].lambda).sum::<c64>() / k as f64;
    let radius = members
        .iter()
        .map(|&m| (poles[m].lambda - sigma).norm())
        .fold(0.0, f64::max);
    let inside: Vec<usize> = members.iter().map(|&m| poles[m].index).collect();
    let outside = (all.iter().enumerate())
        .filter(|(i, _)| !inside.contains(i))
        .map(|(_, z)| (z - sigma).norm())
        .fold(f64::INFINITY, f64::min);
    let ratio = radius / outside;
    if ratio.is_nan() || ratio > SEPARATION {
        return None; // not separated enough from the next eigenvalue to converge
    }
    let steps = (-16.0 / ratio.max(1e-16).log10()).ceil() as usize + 1;
    let factor = factor_at(pencil, sigma)?;
    // Inverse iteration on the state (x, v = ẋ), whose matrix's eigenvalue problem is linear,
    // so that the block converges to the cluster's invariant subspace (on the quadratic
    // pencil alone, x ← T(σ)⁻¹x, it would stop at |λ − σ| over the next eigenvalue's distance,
    // since T(σ)⁻¹ does not keep the direction of a root's vector). A start block of k random
    // states (real for real roots, whose shapes are real).
    let n = pencil.n();
    let mut z: Vec<Vec<c64>> = (0..k)
        .map(|j| {
            let v = random_vector(2 * n, SEED ^ (inside[0] * CLUSTER + j) as u64);
            match pair {
                true => v,
                false => v.iter().map(|v| c64::new(v.re, 0.0)).collect(),
            }
        })
        .collect();
    orthonormalize(&mut z)?;
    for _ in 0..steps {
        for col in z.iter_mut() {
            let (x, v) = col.split_at_mut(n);
            let mut next = pencil.state_rhs(sigma, x, v);
            factor.solve_in_place(&mut next);
            for ((vi, xi), ni) in v.iter_mut().zip(x.iter()).zip(&next) {
                *vi = sigma * ni - xi;
            }
            x.copy_from_slice(&next);
        }
        orthonormalize(&mut z)?;
    }
    // The displacements span the roots' shapes.
    let mut x: Vec<Vec<c64>> = z
        .into_iter()
        .map(|mut c| {
            c.truncate(n);
            c
        })
        .collect();
    orthonormalize(&mut x)?;
    // The projected pencil in μ = λ − σ: A₂μ² + A₁μ + A₀ with A₀ = XᵀT(σ)X, A₁ = Xᵀ(2σM + C)X,
    // A₂ = XᵀMX (the cluster's μ are then small and the others far).
    let (mut a0, mut a1, mut a2) = (Mat::<c64>::zeros(k, k), Mat::zeros(k, k), Mat::zeros(k, k));
    for i in 0..k {
        for j in i..k {
            let [fk, fc, fm] = pencil.forms_between(&x[i], &x[j]);
            let (v0, v1) = (fk + sigma * fc + sigma * sigma * fm, fc + sigma * fm * 2.0);
            for (a, v) in [(&mut a0, v0), (&mut a1, v1), (&mut a2, fm)] {
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
        }
    }
    // Its companion form [0 I; −A₂⁻¹A₀ −A₂⁻¹A₁].
    let lu = a2.partial_piv_lu();
    let (b0, b1) = (lu.solve(&a0), lu.solve(&a1));
    let mut l = Mat::<c64>::zeros(2 * k, 2 * k);
    for i in 0..k {
        l[(i, k + i)] = c64::new(1.0, 0.0);
        for j in 0..k {
            l[(k + i, j)] = -b0[(i, j)];
            l[(k + i, k + j)] = -b1[(i, j)];
        }
    }
    if !(0..2 * k).all(|j| (0..2 * k).all(|i| l[(i, j)].re.is_finite() && l[(i, j)].im.is_finite()))
    {
        return None; // XᵀMX singular
    }
    let evd = l.eigen().ok()?;
    let (mu, v) = (evd.S().column_vector(), evd.U());
    let mut nearest: Vec<usize> = (0..2 * k).collect();
    nearest.sort_by(|&a, &b| mu[a].norm().total_cmp(&mu[b].norm()));
    let mut free = nearest[..k].to_vec();
    let tolerance = 2.0 * radius + 1e-3 * outside;
    let mut out = Vec::with_capacity(k);
    for &m in members {
        // The nearest of the projected roots not yet taken.
        let (at, &r) = (free.iter().enumerate())
            .min_by(|a, b| {
                let d = |r: usize| (sigma + mu[r] - poles[m].lambda).norm();
                d(*a.1).total_cmp(&d(*b.1))
            })
            .expect("k roots for k members");
        free.swap_remove(at);
        let mut lambda = sigma + mu[r];
        let off = (lambda - poles[m].lambda).norm();
        if off.is_nan() || off > tolerance {
            return None; // the subspace holds another eigenvalue's vector
        }
        let mut shape = vec![c64::new(0.0, 0.0); n];
        for (q, col) in x.iter().enumerate() {
            let y = v[(q, r)];
            shape.iter_mut().zip(col).for_each(|(s, c)| *s += y * c);
        }
        if !pair {
            // A real root: real to rounding, and its shape real once its phase is removed.
            if lambda.im.abs() > 1e-9 * lambda.norm() {
                return None;
            }
            lambda = c64::new(lambda.re, 0.0);
            let big = shape
                .iter()
                .fold(c64::new(0.0, 0.0), |b, s| match s.norm() > b.norm() {
                    true => *s,
                    false => b,
                });
            let turn = big.conj() / big.norm();
            shape
                .iter_mut()
                .for_each(|s| *s = c64::new((*s * turn).re, 0.0));
        }
        let s = norm(&shape);
        if !(s > 0.0 && s.is_finite()) {
            return None;
        }
        shape.iter_mut().for_each(|v| *v /= s);
        let r = residual(pencil, norms, lambda, &shape);
        if r.is_nan() || r > RESIDUAL {
            return None;
        }
        out.push((
            m,
            Root {
                lambda,
                shape,
                pair,
            },
        ));
    }
    // Two projected roots of a (near-)repeated eigenvalue must keep two shapes.
    let mut shapes: Vec<Vec<c64>> = out.iter().map(|(_, r)| r.shape.clone()).collect();
    independent(&mut shapes).then_some(out)
}

/// Whether the unit vectors `x` are independent: each keeps at least 1e-6 of its norm once its
/// components along those before it are removed (`x` is left orthonormalised).
fn independent(x: &mut [Vec<c64>]) -> bool {
    (0..x.len()).all(|j| {
        let (done, rest) = x.split_at_mut(j);
        let v = &mut rest[0];
        remove_components(v, done);
        let s = norm(v);
        v.iter_mut().for_each(|b| *b /= s);
        s >= 1e-6
    })
}

/// `v` less its components along the orthonormal vectors `done` (one Gram–Schmidt pass).
fn remove_components(v: &mut [c64], done: &[Vec<c64>]) {
    for q in done {
        let h: c64 = q.iter().zip(v.iter()).map(|(a, b)| a.conj() * b).sum();
        v.iter_mut().zip(q).for_each(|(b, a)| *b -= h * a);
    }
}

/// Orthonormalise the vectors `x` in place (modified Gram–Schmidt, twice), `None` if one is
/// (numerically) in the span of those before it.
fn orthonormalize(x: &mut [Vec<c64>]) -> Option<()> {
    for j in 0..x.len() {
        let (done, rest) = x.split_at_mut(j);
        let v = &mut rest[0];
        for _ in 0..2 {
            remove_components(v, done);
        }
        let s = norm(v);
        if !(s > 0.0 && s.is_finite()) {
            return None;
        }
        v.iter_mut().for_each(|b| *b /= s);
    }
    Some(())
}

/// One root's polished eigenvalue and displacement shape (see the module's text), `None` if a
/// check fails.
fn shape(
    pencil: &SparsePencil,
    norms: [f64; 3],
    pole: &Pole,
    gap: f64,
    start: &[c64],
) -> Option<Root> {
    let lambda = pole.lambda;
    if gap.is_nan() || gap < GAP * lambda.norm() {
        return None;
    }
    let factor = factor_at(pencil, lambda)?;
    // A real root's shape is real: start from the real part.
    let mut x: Vec<c64> = match pole.pair {
        true => start.to_vec(),
        false => start.iter().map(|v| c64::new(v.re, 0.0)).collect(),
    };
    for _ in 0..STEPS {
        factor.solve_in_place(&mut x);
        let s = norm(&x);
        if !(s > 0.0 && s.is_finite()) {
            return None;
        }
        x.iter_mut().for_each(|v| *v /= s);
    }
    let polished = super::below::nearest_root(pencil.forms(&x), lambda)?;
    let polished = match pole.pair {
        true => polished,
        false => c64::new(polished.re, 0.0),
    };
    if (polished - lambda).norm() > 1e-3 * gap {
        return None; // the vector belongs to another eigenvalue
    }
    (residual(pencil, norms, polished, &x) <= RESIDUAL).then_some(Root {
        lambda: polished,
        shape: x,
        pair: pole.pair,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::builder::test_chain;

    /// `n` random points on a grid of real parts (many equal), then the conjugate of the 4th
    /// and a duplicate of the 6th.
    fn test_points(n: usize, seed: u64) -> Vec<c64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let mut z: Vec<c64> = (0..n)
            .map(|_| c64::new((unit() * 20.0).round() - 10.0, unit() * 40.0 - 20.0))
            .collect();
        z.push(z[3].conj());
        z.push(z[5]);
        z
    }

    /// The sweep's nearest distances are those of the direct `O(n²)` search, on points with
    /// equal real parts, conjugates and duplicates among them.
    #[test]
    fn nearest_other_is_the_direct_search() {
        let z = test_points(300, 7);
        let got = nearest_other(&z);
        for (i, g) in got.iter().enumerate() {
            let direct = (0..z.len())
                .filter(|&j| j != i)
                .map(|j| (z[j] - z[i]).norm())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(*g, direct, "point {i}");
        }
        assert_eq!(got[5], 0.0);
    }

    /// The checks send a root back to the full decomposition: a false eigenvalue closer than
    /// [`GAP`] to a pair's (their two-vector subspace holds one root of the pencil only, so
    /// the projected problem's second root is far from the false one), and a value that is
    /// not an eigenvalue (inverse iteration then finds the vector of the nearest one, whose
    /// `λ` is not the given one).
    #[test]
    fn suspect_roots_take_the_full_decomposition() {
        let model = test_chain(80, 300.0);
        let ss = crate::model::state_space::StateSpace::from_model(&model).unwrap();
        let pencil = pencil_of(&model).unwrap();
        let (re, im) = real_eigenvalues(ss.a.as_ref(), Par::Seq).unwrap();
        assert!(roots_of(&pencil, &re, &im).is_some());
        // Index of a complex pair's first member (and its conjugate after it).
        let i = (0..re.len() - 1)
            .find(|&i| im[i] > 0.0 && im[i + 1] == -im[i])
            .unwrap();
        // A false eigenvalue 1e-8 of |λ| from the pair's.
        let (mut r2, mut i2) = (re.clone(), im.clone());
        let l = c64::new(re[i], im[i]);
        let k = (0..re.len()).find(|&k| k != i && k != i + 1).unwrap();
        r2[k] = re[i];
        i2[k] = im[i] + 1e-8 * l.norm();
        if k + 1 < re.len() && im[k] != 0.0 {
            i2[k + 1] = -i2[k]; // keep the packing a conjugate pair
            r2[k + 1] = r2[k];
        }
        assert!(roots_of(&pencil, &r2, &i2).is_none(), "close eigenvalues");
        // The pair moved 1 % off: no longer an eigenvalue of the pencil.
        let (mut r3, mut i3) = (re.clone(), im.clone());
        for j in [i, i + 1] {
            r3[j] *= 1.01;
            i3[j] *= 1.01;
        }
        assert!(roots_of(&pencil, &r3, &i3).is_none(), "not an eigenvalue");
    }

    /// The groups of the sweep are those of the direct `O(n²)` search with a union of every
    /// close couple, on random points with duplicates, conjugates, a close couple and a
    /// three-value chain whose ends are not close to each other.
    #[test]
    fn clusters_are_the_direct_grouping() {
        let mut z = test_points(400, 11);
        z.push(z[7] * (1.0 + 0.5 * GAP));
        let a = c64::new(-3.0, 50.0);
        z.extend([a, a * (1.0 + 0.7 * GAP), a * (1.0 + 1.4 * GAP)]);
        let mut direct: Vec<usize> = (0..z.len()).collect();
        for i in 0..z.len() {
            for j in 0..z.len() {
                if close(z[i], z[j]) {
                    let (a, b) = (direct[i], direct[j]);
                    direct.iter_mut().filter(|g| **g == b).for_each(|g| *g = a);
                }
            }
        }
        let groups = clusters(&z);
        let mut seen = vec![false; z.len()];
        for g in &groups {
            assert!(g.windows(2).all(|w| w[0] < w[1]), "{g:?} in order");
            for &i in g {
                assert!(!seen[i], "{i} in two groups");
                seen[i] = true;
                assert_eq!(direct[i], direct[g[0]], "{i} with {g:?}");
            }
            let outside = (0..z.len()).filter(|i| !g.contains(i));
            assert!(
                outside.into_iter().all(|i| direct[i] != direct[g[0]]),
                "{g:?}"
            );
        }
        assert!(seen.iter().all(|s| *s));
        let n = z.len();
        assert!(groups.contains(&vec![5, n - 5]), "duplicate");
        assert!(groups.contains(&vec![7, n - 4]), "close couple");
        assert!(
            groups.contains(&vec![n - 3, n - 2, n - 1]),
            "chain of three"
        );
        assert!(!close(z[n - 3], z[n - 1]));
    }

    /// Two uncoupled chains, equal but for `split` of their masses (every eigenvalue a close
    /// pair, about `split / 2` of its modulus apart), dampings scaled by `c`.
    fn twin_chains(c: f64, split: f64) -> Model {
        chains(c, &[1.0, 1.0 + split])
    }

    /// Uncoupled chains of 40 bodies, one per mass scale in `scales`, dampings scaled by `c`.
    fn chains(c: f64, scales: &[f64]) -> Model {
        use crate::model::builder::ModelBuilder;
        use crate::model::Dof;
        let n = 40;
        let sides: Vec<String> = (0..scales.len())
            .map(|s| format!("{}", (b'a' + s as u8) as char))
            .collect();
        let mut b = ModelBuilder::new("uncoupled chains");
        for (side, scale) in sides.iter().zip(scales) {
            for i in 0..n {
                b = b
                    .body(format!("{side}{i}"), (50.0 + i as f64) * scale)
                    .dofs([Dof::Z])
                    .cg([0.0, 0.0, 0.3 + 0.01 * i as f64]);
            }
        }
        for side in &sides {
            b = b.contact(format!("p{side}"), 0.0).tire(
                format!("tire-{side}"),
                format!("road.p{side}"),
                format!("{side}0"),
                2e5,
            );
            for i in 1..n {
                let (k, c) = (1e5 + 1e3 * i as f64, c * (1.0 + 0.03 * (i % 5) as f64));
                let (from, to) = (format!("{side}{}", i - 1), format!("{side}{i}"));
                b = b.spring_damper(format!("s{side}{i}"), from, to, k, c);
            }
        }
        b.build().unwrap()
    }

    /// Close eigenvalues take their invariant subspace: on the twin chains (split 1e-9 to
    /// 1e-6, light and heavy damping) every root comes from a cluster of two, and
    /// - each root is an eigenvalue of the full decomposition (to 1e-10 of its modulus) and
    ///   each of those is found once;
    /// - each shape is a root's vector (residual at rounding level) and lies on one chain only
    ///   (the pencil is block diagonal, so exact vectors do; a mixed basis of the pair's
    ///   subspace would not);
    /// - `modes` gives the full decomposition's frequencies and damping ratios.
    #[test]
    fn close_eigenvalues_take_their_subspace() {
        for (c, split) in [(300.0, 1e-9), (6000.0, 1e-9), (300.0, 1e-7), (300.0, 1e-6)] {
            let model = twin_chains(c, split);
            let ss = crate::model::state_space::StateSpace::from_model(&model).unwrap();
            let pencil = pencil_of(&model).unwrap();
            let (re, im) = real_eigenvalues(ss.a.as_ref(), Par::Seq).unwrap();
            let all: Vec<c64> = re.iter().zip(&im).map(|(&r, &i)| c64::new(r, i)).collect();
            let groups = clusters(&all);
            assert!(groups.iter().all(|g| g.len() == 2), "c {c}: pairs only");
            let roots = roots(&model, ss.a.as_ref(), Par::Seq).unwrap();
            let roots = roots.expect("the subspace path answers");
            let full = crate::linalg::eigen::real_eigen(ss.a.as_ref(), Par::Seq).unwrap();
            let mut unused: Vec<c64> = full
                .re
                .iter()
                .zip(&full.im)
                .map(|(&r, &i)| c64::new(r, i))
                .filter(|l| l.im >= 0.0)
                .collect();
            assert_eq!(roots.len(), unused.len(), "c {c}");
            let norms = pencil.norms();
            for r in &roots {
                let (at, d) = (unused.iter().enumerate())
                    .map(|(i, l)| (i, (l - r.lambda).norm()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                assert!(
                    d <= 1e-10 * r.lambda.norm(),
                    "c {c}: λ {} off by {d}",
                    r.lambda
                );
                unused.swap_remove(at);
                let res = residual(&pencil, norms, r.lambda, &r.shape);
                assert!(res <= 1e-12, "c {c}: residual {res}");
                let on_a: f64 = r.shape[..40].iter().map(|v| v.norm_sqr()).sum();
                let on_b: f64 = r.shape[40..].iter().map(|v| v.norm_sqr()).sum();
                assert!(
                    on_a.min(on_b) <= 1e-8 * (on_a + on_b),
                    "c {c}: {on_a} / {on_b}"
                );
            }
            let auto = super::super::modes(&model).unwrap();
            let full =
                super::super::modes_with(&model, crate::par::faer_par, super::super::Shapes::Full);
            let full = full.unwrap();
            assert_eq!(auto.modes.len(), full.modes.len());
            for (a, b) in auto.modes.iter().zip(&full.modes) {
                assert_eq!(a.undamped_hz, b.undamped_hz);
                let (za, zb) = (a.damping_ratio.unwrap(), b.damping_ratio.unwrap());
                assert!((za - zb).abs() <= 1e-9 * zb, "c {c}: ζ {za} vs {zb}");
            }
        }
    }

    /// Exactly repeated eigenvalues (two equal uncoupled chains): the subspace path answers,
    /// each cluster with two independent shapes, each a root's vector, and `modes` gives every
    /// mode of the single chain twice (its frequencies and damping ratios: an independent
    /// model, small enough for the full decomposition). The full decomposition of the twin
    /// chains itself is no reference here: its vectors of a repeated root are an arbitrary
    /// basis, and the MAC pairing of one of its modes fails (measured: ζ 0.090 at 1.82 Hz,
    /// the root of another mode, MAC 4e-7).
    #[test]
    fn repeated_eigenvalues_keep_independent_shapes() {
        let model = twin_chains(300.0, 0.0);
        let ss = crate::model::state_space::StateSpace::from_model(&model).unwrap();
        let pencil = pencil_of(&model).unwrap();
        let norms = pencil.norms();
        let roots = roots(&model, ss.a.as_ref(), Par::Seq).unwrap();
        let roots = roots.expect("the subspace path answers");
        let mut shapes: Vec<Vec<c64>> = roots.iter().map(|r| r.shape.clone()).collect();
        assert!(
            independent(&mut shapes),
            "{} independent shapes",
            shapes.len()
        );
        for r in &roots {
            assert!(residual(&pencil, norms, r.lambda, &r.shape) <= 1e-12);
        }
        let twin = super::super::modes(&model).unwrap();
        let single = super::super::modes(&chains(300.0, &[1.0])).unwrap();
        assert_eq!(twin.modes.len(), 2 * single.modes.len());
        for (k, b) in single.modes.iter().enumerate() {
            for a in &twin.modes[2 * k..2 * k + 2] {
                let ctx = format!("mode {k} at {} Hz", b.undamped_hz);
                assert!(
                    (a.undamped_hz - b.undamped_hz).abs() <= 1e-12 * b.undamped_hz,
                    "{ctx}"
                );
                let (za, zb) = (a.damping_ratio.unwrap(), b.damping_ratio.unwrap());
                assert!((za - zb).abs() <= 1e-9 * zb, "{ctx}: ζ {za} vs {zb}");
                let (fa, fb) = (a.damped_hz.unwrap(), b.damped_hz.unwrap());
                assert!((fa - fb).abs() <= 1e-12 * fb, "{ctx}: damped {fa} vs {fb}");
            }
        }
    }

    /// The independence check: equal and nearly parallel vectors are refused, orthogonal and
    /// merely oblique ones kept.
    #[test]
    fn independence_refuses_equal_shapes() {
        let unit = |v: Vec<c64>| {
            let s = norm(&v);
            v.into_iter().map(|x| x / s).collect::<Vec<c64>>()
        };
        let a = unit(random_vector(50, 1));
        let b = unit(random_vector(50, 2));
        let near: Vec<c64> = a.iter().zip(&b).map(|(x, y)| x + y * 1e-8).collect();
        let oblique: Vec<c64> = a.iter().zip(&b).map(|(x, y)| x + y * 1e-3).collect();
        assert!(independent(&mut [a.clone(), b.clone()]));
        assert!(independent(&mut [a.clone(), unit(oblique)]));
        assert!(!independent(&mut [a.clone(), a.clone()]));
        assert!(!independent(&mut [a.clone(), unit(near)]));
        assert!(!independent(&mut [b.clone(), a.clone(), b]));
    }

    /// A cluster too close to the next eigenvalue for its subspace to converge goes to the
    /// full decomposition: the same cluster, with one more eigenvalue in the list a little
    /// farther than [`GAP`] but nearer than its radius over [`SEPARATION`].
    #[test]
    fn a_cluster_near_another_eigenvalue_takes_the_full_decomposition() {
        let model = twin_chains(300.0, 1e-6);
        let ss = crate::model::state_space::StateSpace::from_model(&model).unwrap();
        let pencil = pencil_of(&model).unwrap();
        let (re, im) = real_eigenvalues(ss.a.as_ref(), Par::Seq).unwrap();
        let mut all: Vec<c64> = re.iter().zip(&im).map(|(&r, &i)| c64::new(r, i)).collect();
        let poles = poles(&re, &im);
        let mut pole_of = vec![None; all.len()];
        for (k, p) in poles.iter().enumerate() {
            pole_of[p.index] = Some(k);
        }
        let group: Vec<usize> = clusters(&all)
            .into_iter()
            .find_map(|g| {
                let ps: Vec<usize> = g.iter().filter_map(|&i| pole_of[i]).collect();
                (ps.len() == 2).then_some(ps)
            })
            .unwrap();
        let norms = pencil.norms();
        assert!(subspace(&pencil, norms, &poles, &group, &all).is_some());
        let (a, b) = (poles[group[0]].lambda, poles[group[1]].lambda);
        let radius = 0.5 * (a - b).norm();
        let sigma = (a + b) * 0.5;
        let extra = sigma * (1.0 + 1.5 * GAP);
        assert!(!close(extra, a) && !close(extra, b));
        assert!((extra - sigma).norm() * SEPARATION < radius);
        all.push(extra);
        assert!(subspace(&pencil, norms, &poles, &group, &all).is_none());
    }
}
