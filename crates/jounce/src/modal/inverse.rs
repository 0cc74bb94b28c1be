//! All the damped roots of a large sparse model without the eigenvectors of its state matrix:
//!
//! 1. the eigenvalues of the `2n × 2n` state matrix from its real Schur form computed without
//!    the Schur vectors ([`real_eigenvalues`]: 40–50 % less time than the full
//!    eigen-decomposition, which is almost all of `modes` on a large model);
//! 2. each root's displacement shape by inverse iteration on the sparse pencil
//!    `T(λ) = λ²M + λC + K` at that eigenvalue (one sparse LU, O(n) on a chain, and a few
//!    solves from a fixed start), then `λ` polished to the root of `xᵀT(λ)x = 0` nearest it
//!    (`T` is complex symmetric, so this two-sided Rayleigh functional is second-order
//!    accurate).
//!
//! The Schur form gives every eigenvalue, so no root can be missed; inverse iteration at an
//! eigenvalue accurate to rounding converges by the ratio of that rounding to the distance to
//! the next eigenvalue per step. Every root is checked: its distance to every other eigenvalue
//! must be at least [`GAP`] of its modulus (otherwise two roots would share one shape), the
//! polished `λ` must stay with its eigenvalue, and the residual must be at rounding level. When
//! a check fails, or the model is small, dense or has internal (Maxwell) states, the caller
//! takes the full decomposition instead (tested against it, `mod.rs`).

use faer::{c64, MatRef, Par};
use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use super::{poles, ModalError, Pole, Root};
use crate::frequency::pencil_of;
use crate::linalg::eigen::real_eigenvalues;
use crate::linalg::sparse::SparsePencil;
use crate::model::Model;
use crate::par::prelude::*;

/// Smallest distance from a root to any other eigenvalue, relative to its modulus, for its
/// shape to come from inverse iteration (the convergence factor per step is the eigenvalue's
/// rounding over this distance: ≈ 1e-16 · ‖A‖ / (1e-6 |λ|)).
pub(super) const GAP: f64 = 1e-6;
/// Inverse-iteration steps per root.
const STEPS: usize = 3;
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
    let norms = pencil.norms();
    // One fixed start for every root (inverse iteration needs only a component along the
    // wanted vector, which a random vector has).
    let mut rng = ChaCha8Rng::seed_from_u64(0x6a6f756e6365);
    let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0; // [-1, 1)
    let start: Vec<c64> = (0..pencil.n()).map(|_| c64::new(unit(), unit())).collect();
    poles
        .par_iter()
        .map(|p| shape(pencil, norms, p, gaps[p.index], &start))
        .collect()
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

/// One root's polished eigenvalue and displacement shape (see the module's text), `None` if a
/// check fails.
fn shape(
    pencil: &SparsePencil,
    [nk, nc, nm]: [f64; 3],
    pole: &Pole,
    gap: f64,
    start: &[c64],
) -> Option<Root> {
    let lambda = pole.lambda;
    if gap.is_nan() || gap < GAP * lambda.norm() {
        return None;
    }
    let mut vals = Vec::with_capacity(pencil.nnz());
    pencil.values_into(lambda, &mut vals);
    // An eigenvalue exact to the last bit can make the LU exactly singular: then a shift a few
    // roundings away (still far inside the gap) serves the same.
    let factor = pencil.factor_values(&vals).or_else(|| {
        pencil.values_into(lambda * (1.0 + 1e-14), &mut vals);
        pencil.factor_values(&vals)
    })?;
    // A real root's shape is real: start from the real part.
    let mut x: Vec<c64> = match pole.pair {
        true => start.to_vec(),
        false => start.iter().map(|v| c64::new(v.re, 0.0)).collect(),
    };
    let norm = |x: &[c64]| x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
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
    let t = pencil.apply(polished, &x);
    let residual = norm(&t) / (polished.norm_sqr() * nm + polished.norm() * nc + nk);
    (residual <= RESIDUAL).then_some(Root {
        lambda: polished,
        shape: x,
        pair: pole.pair,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::builder::test_chain;

    /// The sweep's nearest distances are those of the direct `O(n²)` search, on points with
    /// equal real parts, conjugates and duplicates among them.
    #[test]
    fn nearest_other_is_the_direct_search() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let mut z: Vec<c64> = (0..300)
            .map(|_| c64::new((unit() * 20.0).round() - 10.0, unit() * 40.0 - 20.0))
            .collect();
        z.push(z[3].conj());
        z.push(z[5]);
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

    /// The checks send a root back to the full decomposition: two eigenvalues closer than
    /// [`GAP`] (they would share one shape), and a value that is not an eigenvalue (inverse
    /// iteration then finds the vector of the nearest one, whose `λ` is not the given one).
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
        // A real eigenvalue 1e-8 of |λ| from the pair's: too close.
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

    /// Two uncoupled chains, equal but for 1e-9 of their masses (every eigenvalue a close
    /// pair): the gap check sends the model to the full decomposition, and `modes` gives its
    /// modes.
    #[test]
    fn repeated_eigenvalues_take_the_full_decomposition() {
        use crate::model::builder::ModelBuilder;
        use crate::model::Dof;
        let n = 40;
        let mut b = ModelBuilder::new("twin chains");
        // Chain b 1e-9 heavier: each eigenvalue pair 5e-10 apart, relative (closer than
        // `GAP`, yet far enough apart for the polished `λ` to stay with its eigenvalue, so that
        // only the gap check can refuse it).
        for (side, scale) in [("a", 1.0), ("b", 1.0 + 1e-9)] {
            for i in 0..n {
                b = b
                    .body(format!("{side}{i}"), (50.0 + i as f64) * scale)
                    .dofs([Dof::Z])
                    .cg([0.0, 0.0, 0.3 + 0.01 * i as f64]);
            }
        }
        for side in ["a", "b"] {
            b = b.contact(format!("p{side}"), 0.0).tire(
                format!("tire-{side}"),
                format!("road.p{side}"),
                format!("{side}0"),
                2e5,
            );
            for i in 1..n {
                let (k, c) = (1e5 + 1e3 * i as f64, 300.0 + 10.0 * (i % 5) as f64);
                let (from, to) = (format!("{side}{}", i - 1), format!("{side}{i}"));
                b = b.spring_damper(format!("s{side}{i}"), from, to, k, c);
            }
        }
        let model = b.build().unwrap();
        let ss = crate::model::state_space::StateSpace::from_model(&model).unwrap();
        assert!(pencil_of(&model).is_some(), "large and sparse enough");
        assert!(roots(&model, ss.a.as_ref(), Par::Seq).unwrap().is_none());
        let auto = super::super::modes(&model).unwrap();
        let full =
            super::super::modes_with(&model, crate::par::faer_par, super::super::Shapes::Full);
        let full = full.unwrap();
        let f: Vec<f64> = auto.modes.iter().map(|m| m.undamped_hz).collect();
        let g: Vec<f64> = full.modes.iter().map(|m| m.undamped_hz).collect();
        assert_eq!(f, g);
        let z: Vec<Option<f64>> = auto.modes.iter().map(|m| m.damping_ratio).collect();
        let y: Vec<Option<f64>> = full.modes.iter().map(|m| m.damping_ratio).collect();
        assert_eq!(z, y);
    }
}
