//! International Roughness Index (ASTM E1926): the `golden-car` preset driven over the profile at
//! 80 km/h, IRI = mean |ż_s − ż_u| / V (m/m, reported in m/km).
//!
//! Steps, as in the standard: the profile is smoothed by a 250 mm moving average (when the sample
//! spacing is below 250 mm); the car starts in steady state on the average slope of the first
//! 11 m; it is simulated exactly for a profile that is linear between samples (first-order hold,
//! i.e. the standard's constant slope per interval) with the state-transition matrix of the
//! model's state space; the suspension rate |ż_s − ż_u| is averaged per step.

use serde::Serialize;

use crate::model::state_space::StateSpace;
use crate::model::{presets, Dof, Model};
use crate::ride::corners::find_corners;
use crate::road::profile::moving_average;
use crate::time::{Discretization, Hold};

/// IRI reference speed, m/s (80 km/h).
pub const IRI_SPEED: f64 = 80.0 / 3.6;
/// Moving-average base length, m.
pub const IRI_BASE: f64 = 0.25;
/// Length over which the initial slope is taken, m.
pub const IRI_INIT: f64 = 11.0;

/// IRI of one profile.
#[derive(Debug, Clone, Serialize)]
pub struct Iri {
    /// Over the whole profile, m/km.
    pub iri_m_per_km: f64,
    /// Per segment: (start m, end m, IRI m/km).
    pub segments: Vec<(f64, f64, f64)>,
    /// Samples in the moving average.
    pub moving_average_samples: usize,
}

/// Why IRI cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct IriError(pub String);

/// IRI of a uniformly sampled profile (spacing `dx`), with segments of `segment` metres (the
/// whole profile if `None`).
pub fn iri(z: &[f64], dx: f64, segment: Option<f64>) -> Result<Iri, IriError> {
    let model = presets::load("golden-car")
        .expect("golden-car preset")
        .map_err(|e| IriError(e.message))?;
    iri_with_model(&model, z, dx, segment)
}

/// IRI with another quarter-car model (a tyre on one road contact and a suspension above it).
pub fn iri_with_model(
    model: &Model,
    z: &[f64],
    dx: f64,
    segment: Option<f64>,
) -> Result<Iri, IriError> {
    if !(dx > 0.0 && dx.is_finite()) {
        return Err(IriError("the sample spacing must be positive".into()));
    }
    let k = if dx < IRI_BASE {
        ((IRI_BASE / dx).round() as usize).max(1)
    } else {
        1
    };
    let init_samples = (IRI_INIT / dx).round() as usize;
    if z.len() < init_samples + k + 1 {
        return Err(IriError(format!(
            "the profile is shorter than the {IRI_INIT} m needed to start the IRI simulation"
        )));
    }
    // IRI does not depend on a constant offset; removing it keeps absolute elevations (≈ 583 m
    // in the measured samples) from costing precision.
    let z0 = z[0];
    let shifted: Vec<f64> = z.iter().map(|v| v - z0).collect();
    let p = moving_average(&shifted, k);
    let corner = find_corners(model)
        .into_iter()
        .next()
        .ok_or_else(|| IriError("the IRI model needs a tire and a suspension".into()))?;
    let contact = corner
        .contact
        .ok_or_else(|| IriError("the IRI model's tire is not on a road contact".into()))?;
    let susp = *corner
        .suspension
        .first()
        .ok_or_else(|| IriError("the IRI model has no suspension".into()))?;
    let ss = StateSpace::from_model(model).map_err(|e| IriError(e.to_string()))?;
    let rate = model
        .channel(&format!("{}.rate", model.elements[susp].name))
        .expect("element channels exist");
    let (cy, dy) = ss.output_row(rate);
    let n2 = ss.a.nrows();
    let nc = model.contacts.len();
    let v = IRI_SPEED;
    let t = dx / v;
    // Exact for a profile linear between samples: first-order hold on (w, ẇ) of the contact.
    let disc = Discretization::from_state_space(&ss, t, Hold::First);
    let mut u0 = vec![0.0; 2 * nc];
    let mut u1 = vec![0.0; 2 * nc];
    let mut step = |x: &mut Vec<f64>, w0: f64, w1: f64, scratch: &mut Vec<f64>| {
        // ẇ is constant over the step (the slope times V), so it is the same at both ends.
        let wd = (w1 - w0) / t;
        u0[contact] = w0;
        u1[contact] = w1;
        u0[nc + contact] = wd;
        u1[nc + contact] = wd;
        disc.step(x, &u0, &u1, scratch);
        std::mem::swap(x, scratch);
    };
    // Steady state on the initial slope: every vertical DOF at the road, moving with it.
    let slope = (p[init_samples.min(p.len() - 1)] - p[0]) / (init_samples as f64 * dx);
    let n = model.n_dofs();
    let mut x = vec![0.0; n2];
    for (i, d) in model.dofs.iter().enumerate() {
        if d.dof == Dof::Z {
            x[i] = p[0];
            x[n + i] = slope * v;
        }
    }
    let mut scratch = vec![0.0; n2];
    let seg_len = segment.unwrap_or(f64::INFINITY);
    let mut segments = Vec::new();
    let (mut seg_sum, mut seg_n, mut seg_start) = (0.0, 0usize, 0.0);
    let (mut total, mut steps) = (0.0, 0usize);
    for i in 1..p.len() {
        step(&mut x, p[i - 1], p[i], &mut scratch);
        let wd = (p[i] - p[i - 1]) / t;
        let r = cy.iter().zip(&x).map(|(c, s)| c * s).sum::<f64>()
            + dy[contact] * p[i]
            + dy[nc + contact] * wd;
        let s = r.abs() / v;
        total += s;
        steps += 1;
        seg_sum += s;
        seg_n += 1;
        let pos = i as f64 * dx;
        if pos - seg_start >= seg_len - 1e-9 * dx {
            segments.push((seg_start, pos, 1000.0 * seg_sum / seg_n as f64));
            seg_start = pos;
            seg_sum = 0.0;
            seg_n = 0;
        }
    }
    if seg_n > 0 {
        segments.push((
            seg_start,
            (p.len() - 1) as f64 * dx,
            1000.0 * seg_sum / seg_n as f64,
        ));
    }
    Ok(Iri {
        iri_m_per_km: 1000.0 * total / steps as f64,
        segments,
        moving_average_samples: k,
    })
}
