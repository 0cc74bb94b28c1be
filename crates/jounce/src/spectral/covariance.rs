//! Exact variance of outputs on a white-velocity road (ISO 8608 with w = 2), from Lyapunov
//! equations — the second method beside spectral integration.
//!
//! For w = 2 the road velocity under each track is white noise of one-sided PSD
//! `S_v = (2π)²·Gd(n0)·n0²·V`, i.e. intensity `q = S_v/2`. Removing the quasi-static response
//! (`z = x + A⁻¹Bw·w`) leaves a system driven by road velocities only:
//! `ż = A z + B̃ⱼ u(t − τⱼ)`, `B̃ⱼ = Bẇⱼ + A⁻¹Bwⱼ`, `y = C z` (valid when no output depends on the
//! road displacement statically or on the white velocity directly). Contacts see the same track
//! delayed, so for two contacts i, j of one process and `d = τᵢ − τⱼ`:
//!
//! ```text
//! E[y²] = q·Σᵢⱼ C·Pᵢⱼ·e^{Aᵀd}·Cᵀ (d ≥ 0)  or  C·e^{A|d|}·Pᵢⱼ·Cᵀ (d < 0),   A·Pᵢⱼ + Pᵢⱼ·Aᵀ + B̃ᵢB̃ⱼᵀ = 0
//! ```
//!
//! solved in the eigenbasis `A = VΛV⁻¹`: `Pᵢⱼ = V·X·Vᵀ`, `X_kl = −bᵢₖ·bⱼₗ/(λₖ + λₗ)`, `b = V⁻¹B̃`.
//! Exact for the wheelbase delay, no frequency grid involved.

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Mat};

use super::random::RandomRoad;
use crate::model::state_space::StateSpace;
use crate::model::{Channel, Model, Track};
use crate::road::psd::{RoadPsd, ISO8608_N0};
use crate::road::synth::TrackModel;

/// Why the exact covariance is not available.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CovarianceError {
    /// Only ISO 8608 spectra with w = 2 have white velocity.
    #[error("the exact covariance needs a white-velocity road (ISO 8608 with w = 2)")]
    NotWhiteVelocity,
    /// Only identical or independent tracks are rational.
    #[error("the exact covariance supports identical or independent tracks only")]
    Coherence,
    /// The output's variance is infinite on such a road.
    #[error("`{0}` has infinite variance on a white-velocity road (it follows the road displacement statically, or the white road velocity directly); use the spectral method over a band")]
    Infinite(String),
    /// Linear algebra failed.
    #[error("the state matrix could not be decomposed")]
    Decomposition,
}

/// Variances of `outputs` (unit²) on `road`.
pub fn white_velocity_variance(
    model: &Model,
    road: &RandomRoad,
    outputs: &[&Channel],
) -> Result<Vec<f64>, CovarianceError> {
    let gd_n0 = match road.psd {
        RoadPsd::Iso8608 { gd_n0, w } if (w - 2.0).abs() < 1e-12 => gd_n0,
        _ => return Err(CovarianceError::NotWhiteVelocity),
    };
    let v = road.speed;
    let sv = (2.0 * std::f64::consts::PI).powi(2) * gd_n0 * ISO8608_N0 * ISO8608_N0 * v;
    let q = sv / 2.0;
    let ss = StateSpace::from_model(model).map_err(|_| CovarianceError::Decomposition)?;
    let n2 = ss.a.nrows();
    let nc = model.contacts.len();
    let lu = ss.a.partial_piv_lu();
    let bw = Mat::<f64>::from_fn(n2, nc, |i, j| ss.b[(i, j)]);
    let ainv_bw = lu.solve(&bw);
    let evd = ss.a.eigen().map_err(|_| CovarianceError::Decomposition)?;
    let vmat = evd.U().to_owned();
    let lambda: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    let vinv = vmat.partial_piv_lu().inverse();

    // Terms: (contact, process, weight). Identical: one process; independent: left 0, right 1,
    // centre contacts of a two-track model see the mean of both tracks.
    let two_track = model.contacts.iter().any(|c| c.track != Track::Center);
    let mut terms: Vec<(usize, usize, f64)> = Vec::new();
    for (j, c) in model.contacts.iter().enumerate() {
        match (road.tracks, two_track, c.track) {
            (TrackModel::Identical, _, _) | (_, false, _) => terms.push((j, 0, 1.0)),
            (TrackModel::Independent, true, Track::Left) => terms.push((j, 0, 1.0)),
            (TrackModel::Independent, true, Track::Right) => terms.push((j, 1, 1.0)),
            (TrackModel::Independent, true, Track::Center) => {
                terms.push((j, 0, 0.5));
                terms.push((j, 1, 0.5));
            }
            (TrackModel::Exponential { .. } | TrackModel::Width { .. }, true, _) => {
                return Err(CovarianceError::Coherence)
            }
        }
    }
    let front = model
        .contacts
        .iter()
        .map(|c| c.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let tau: Vec<f64> = model.contacts.iter().map(|c| (front - c.x) / v).collect();
    // b_j = V⁻¹·(Bẇ_j + A⁻¹Bw_j)
    let b: Vec<Vec<c64>> = (0..nc)
        .map(|j| {
            let bt: Vec<f64> = (0..n2)
                .map(|i| ss.b[(i, nc + j)] + ainv_bw[(i, j)])
                .collect();
            (0..n2)
                .map(|k| (0..n2).map(|i| vinv[(k, i)] * bt[i]).sum())
                .collect()
        })
        .collect();

    let mut out = Vec::with_capacity(outputs.len());
    for ch in outputs {
        let (cy, dy) = ss.output_row(ch);
        let scale = cy
            .iter()
            .chain(&dy)
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(1e-300);
        for j in 0..nc {
            let static_gain = dy[j] - (0..n2).map(|i| cy[i] * ainv_bw[(i, j)]).sum::<f64>();
            if static_gain.abs() > 1e-9 * scale || dy[nc + j] != 0.0 {
                return Err(CovarianceError::Infinite(ch.name.clone()));
            }
        }
        // y = C z with z = x + A⁻¹Bw w: in modal coordinates c = C·V.
        let c: Vec<c64> = (0..n2)
            .map(|k| (0..n2).map(|i| vmat[(i, k)] * cy[i]).sum())
            .collect();
        let mut var = c64::new(0.0, 0.0);
        for &(ia, pa, sa) in &terms {
            for &(ib, pb, sb) in &terms {
                if pa != pb {
                    continue;
                }
                let d = tau[ia] - tau[ib];
                let (ba, bb) = (&b[ia], &b[ib]);
                // Modes the input cannot reach or the output cannot see contribute nothing (and
                // an unexcited undamped mode, λₖ + λₗ = 0, must not produce 0/0).
                let cmax = c.iter().map(|z| z.norm()).fold(0.0, f64::max);
                let bmax = |bv: &Vec<c64>| bv.iter().map(|z| z.norm()).fold(0.0, f64::max);
                let (tol_a, tol_b) = (1e-12 * cmax * bmax(ba), 1e-12 * cmax * bmax(bb));
                let lmax = lambda.iter().map(|z| z.norm()).fold(0.0, f64::max);
                let mut s = c64::new(0.0, 0.0);
                for k in 0..n2 {
                    let ck = c[k] * ba[k];
                    if ck.norm() <= tol_a {
                        continue;
                    }
                    let ek = if d < 0.0 {
                        (lambda[k] * (-d)).exp()
                    } else {
                        c64::new(1.0, 0.0)
                    };
                    for l in 0..n2 {
                        let cl = bb[l] * c[l];
                        if cl.norm() <= tol_b {
                            continue;
                        }
                        let den = lambda[k] + lambda[l];
                        if den.norm() <= 1e-12 * lmax {
                            return Err(CovarianceError::Infinite(ch.name.clone()));
                        }
                        let el = if d >= 0.0 {
                            (lambda[l] * d).exp()
                        } else {
                            c64::new(1.0, 0.0)
                        };
                        s -= ck * ek * cl * el / den;
                    }
                }
                var += s * (sa * sb);
            }
        }
        out.push(q * var.re);
    }
    Ok(out)
}
