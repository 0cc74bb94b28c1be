//! Exact discretisation of a linear model with a first-order hold on the inputs (dense step by
//! the column-major kernel `linalg::gemv`; the modal form when well conditioned).

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use faer::Mat;

use super::super::modal_exact::ModalForm;
use super::super::system::System;
use super::super::{Discretization, Hold};
use super::{finite, Event, Integrator, SimError, Stats};
use crate::linalg::gemv::gemv_columns;

/// A road source that repeats a donor source `steps` steps later: (source, donor, steps, ring
/// buffer of the donor's (z, ż)).
type Delayed = (usize, usize, usize, Vec<(f64, f64)>);

/// Exact discretisation of a linear model with a first-order hold on the inputs: for inputs
/// that are linear over each step the result is exact to rounding.
pub struct Exact {
    dt: f64,
    /// Column-major `[Φ | Γ₀ − Γ₁ | Γ₁]` (s × (s + 2m)), applied to `z = [x; u₀; u₁]`.
    w: Vec<f64>,
    /// `Γ₀·1`: the constant input (gravity, preloads), exact under any hold.
    bias: Vec<f64>,
    used: Vec<usize>,
    /// `z = [x; u₀; u₁]`.
    z: Vec<f64>,
    ua: Vec<f64>,
    y: Vec<f64>,
    /// Delayed copies of road sources: (source, donor, steps, ring of donor (z, ż)).
    delayed: Vec<Delayed>,
    skip: Vec<bool>,
    ns: usize,
    /// Steps taken from `t0`; the time is `t0 + k·dt`.
    k: u64,
    t0: f64,
    stats: Stats,
    /// The same step in real modal coordinates, when the modal basis is well conditioned.
    modal: Option<ModalForm>,
    /// Road sources sampled over a block of steps (`fill_inputs`): elevations, then velocities.
    block: Vec<f64>,
}

impl Exact {
    /// Discretise `sys` (must be linear) with step `dt`.
    pub fn new(sys: &System, dt: f64, names: &[String]) -> Result<Exact, SimError> {
        let Some((a, b)) = sys.linear_state_space() else {
            return Err(SimError::NotLinear(
                names.first().cloned().unwrap_or_default(),
            ));
        };
        // Drop input columns that are zero (e.g. road velocities without tire damping).
        let used: Vec<usize> = (0..b.ncols())
            .filter(|&j| (0..b.nrows()).any(|i| b[(i, j)] != 0.0))
            .collect();
        let bu = Mat::<f64>::from_fn(b.nrows(), used.len(), |i, j| b[(i, used[j])]);
        let d = Discretization::new(&a, &bu, dt, Hold::First);
        let s = a.nrows();
        // The constant input (last column of B) is 1 at both ends of every step: fold it into a
        // bias instead of carrying it through the kernel.
        let konst = b.ncols() - 1;
        let bias: Vec<f64> = match used.iter().position(|&j| j == konst) {
            Some(pc) => (0..s).map(|i| d.gamma0[(i, pc)]).collect(),
            None => vec![0.0; s],
        };
        let keep: Vec<usize> = (0..used.len()).filter(|&k| used[k] != konst).collect();
        let used: Vec<usize> = keep.iter().map(|&k| used[k]).collect();
        let m = used.len();
        // x⁺ = Φx + Γ₀u₀ + Γ₁(u₁ − u₀) = Φx + (Γ₀ − Γ₁)u₀ + Γ₁u₁
        let cols = s + 2 * m;
        let mut w = vec![0.0; s * cols];
        for j in 0..cols {
            for i in 0..s {
                w[j * s + i] = if j < s {
                    d.phi[(i, j)]
                } else if j < s + m {
                    let c = keep[j - s];
                    d.gamma0[(i, c)] - d.gamma1[(i, c)]
                } else {
                    d.gamma1[(i, keep[j - s - m])]
                };
            }
        }
        let modal = ModalForm::new(&a, &w, &bias, m);
        let ns = sys.n_road_sources();
        let delayed: Vec<Delayed> = sys
            .delayed_sources(dt)
            .into_iter()
            .map(|(k, j, l)| (k, j, l, vec![(0.0, 0.0); l]))
            .collect();
        Ok(Exact {
            dt,
            w,
            bias,
            used,
            z: vec![0.0; cols],
            ua: vec![0.0; b.ncols()],
            y: vec![0.0; s],
            skip: vec![false; ns],
            delayed,
            ns,
            k: 0,
            t0: 0.0,
            stats: Stats::default(),
            modal,
            block: Vec::new(),
        })
    }

    /// The step in real modal coordinates (block-diagonal), if the model's modal basis is well
    /// conditioned; see [`ModalForm`].
    pub fn modal_form(&self) -> Option<&ModalForm> {
        self.modal.as_ref()
    }

    /// Number of input values per step (the used columns of `u`).
    pub fn n_inputs(&self) -> usize {
        self.used.len()
    }

    /// The inputs of steps `from, from + 1, …` (times `t0 + i·dt`) into the rows of `out`
    /// (`n_inputs()` values each). Road sources are sampled a block at a time on the uniform
    /// grid (every source directly, including those the step-by-step path replays from a
    /// donor), forces at each step.
    pub fn fill_inputs(&mut self, sys: &mut System, from: u64, out: &mut [f64]) {
        let m = self.used.len();
        if m == 0 {
            return;
        }
        let rows = out.len() / m;
        let ns = self.ns;
        let t0 = self.t0 + from as f64 * self.dt;
        self.block.resize(2 * ns * rows, 0.0);
        let (zb, zdb) = self.block.split_at_mut(ns * rows);
        for k in 0..ns {
            let r = k * rows..(k + 1) * rows;
            sys.road_source_uniform(k, t0, self.dt, &mut zb[r.clone()], &mut zdb[r]);
        }
        let forces = sys.n_forces() > 0;
        // Without forces only the constant input follows the road sources: set it once.
        sys.non_road_inputs(t0, &mut self.ua);
        for (r, row) in out.chunks_exact_mut(m).enumerate() {
            if forces && r > 0 {
                sys.non_road_inputs(self.t0 + (from + r as u64) as f64 * self.dt, &mut self.ua);
            }
            for k in 0..ns {
                self.ua[k] = zb[k * rows + r];
                self.ua[ns + k] = zdb[k * rows + r];
            }
            for (o, &j) in row.iter_mut().zip(&self.used) {
                *o = self.ua[j];
            }
        }
    }

    /// Inputs at step `i` (time t0 + i·dt) into `out` (the used columns of u).
    fn inputs(&mut self, sys: &mut System, i: u64, out_at: usize) {
        let t = self.t0 + i as f64 * self.dt;
        let ns = self.ns;
        for d in &self.delayed {
            self.skip[d.0] = i >= d.2 as u64;
        }
        sys.linear_inputs(t, &mut self.ua, &self.skip);
        for (k, j, l, ring) in &mut self.delayed {
            let slot = (i % *l as u64) as usize;
            if i >= *l as u64 {
                let (z, zd) = ring[slot];
                self.ua[*k] = z;
                self.ua[ns + *k] = zd;
            }
            ring[slot] = (self.ua[*j], self.ua[ns + *j]);
        }
        let m = self.used.len();
        for (o, &j) in self.z[out_at..out_at + m].iter_mut().zip(&self.used) {
            *o = self.ua[j];
        }
    }
}

impl Integrator for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        let s = self.y.len();
        self.z[..s].copy_from_slice(x0);
        self.t0 = t0;
        self.k = 0;
        self.inputs(sys, 0, s);
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        _events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let s = self.y.len();
        let m = self.used.len();
        while self.t0 + self.k as f64 * self.dt < t_out - 1e-9 * self.dt {
            self.inputs(sys, self.k + 1, s + m);
            gemv_columns(&self.w, &self.z, &self.bias, &mut self.y);
            // Shift: x ← y, u₀ ← u₁.
            self.z[..s].copy_from_slice(&self.y);
            self.z.copy_within(s + m..s + 2 * m, s);
            self.k += 1;
            self.stats.steps += 1;
        }
        if !finite(&self.z[..s]) {
            return Err(SimError::Diverged(self.t0 + self.k as f64 * self.dt));
        }
        x.copy_from_slice(&self.z[..s]);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
