//! Implicit Newmark average acceleration (trapezoidal rule, β = ¼, γ = ½) for large linear
//! models: unconditionally stable, second order, no numerical damping. One sparse LU of
//! `M + (h/2)·C + (h²/4)·K = (h²/4)·T(2/h)`, the pencil `T(s) = K + sC + s²M` at `s = 2/h`
//! ([`crate::linalg::sparse`]), before the run; per step one evaluation of the equations of
//! motion and one pair of sparse triangular solves. On a chain of n bodies a step costs O(n),
//! where the exact discretisation needs the `O((2n)³)` matrix exponential and a dense `(2n)²`
//! step. Each step, from `q, v, a` at `t`:
//!
//! ```text
//! q* = q + h v + (h²/4) a,   v* = v + (h/2) a                         (predictors)
//! (M + (h/2) C + (h²/4) K) a⁺ = M · q̈(t + h, q*, v*)                  (q̈ affine in q, v)
//! q⁺ = q* + (h²/4) a⁺,       v⁺ = v* + (h/2) a⁺
//! ```

use faer::c64;

use super::super::system::System;
use super::{finite, Event, Integrator, SimError, Stats};
use crate::linalg::sparse::{Factor, SparsePencil};
use crate::model::Model;

/// Newmark average acceleration with a fixed step.
pub struct Newmark {
    h: f64,
    n: usize,
    t: f64,
    t0: f64,
    k: u64,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    qp: Vec<f64>,
    vp: Vec<f64>,
    r: Vec<f64>,
    rhs: Vec<c64>,
    pencil: SparsePencil,
    factor: Factor,
    stats: Stats,
}

impl Newmark {
    /// The integrator of a linear model with step `h` (the model's K, C and M).
    pub fn new(model: &Model, sys: &System, h: f64) -> Result<Newmark, SimError> {
        if !sys.is_linear() {
            let e = model
                .elements
                .iter()
                .find(|e| !e.law.is_linear())
                .map_or(String::new(), |e| e.name.clone());
            return Err(SimError::Invalid(format!(
                "the newmark method needs a linear model, but element `{e}` has a nonlinear law; use the rk4, dopri5 or central method"
            )));
        }
        if let Some(names) = sys.internal_states() {
            return Err(SimError::Invalid(format!(
                "the newmark method steps displacements and velocities only and does not handle the internal states of the Maxwell elements ({names}); use the exact, rk4 or dopri5 method"
            )));
        }
        let n = model.n_dofs();
        let pencil = SparsePencil::new(model.stiffness(), model.mass(), model.damping(), 1.0)
            .ok_or_else(|| {
                SimError::Invalid("the sparse factorisation of M + (h/2)C + (h²/4)K failed".into())
            })?;
        let mut vals = Vec::with_capacity(pencil.nnz());
        pencil.values_into(c64::new(2.0 / h, 0.0), &mut vals);
        let factor = pencil
            .factor_values(&vals)
            .ok_or_else(|| SimError::Invalid("M + (h/2)C + (h²/4)K is singular".into()))?;
        Ok(Newmark {
            h,
            n,
            t: 0.0,
            t0: 0.0,
            k: 0,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            qp: vec![0.0; n],
            vp: vec![0.0; n],
            r: vec![0.0; n],
            rhs: vec![c64::new(0.0, 0.0); n],
            pencil,
            factor,
            stats: Stats::default(),
        })
    }

    fn step(&mut self, sys: &mut System, t1: f64) {
        // Grid steps use the nominal step (the factorised one) whatever the rounding of t1 − t.
        let nominal = (t1 - self.t - self.h).abs() <= 1e-9 * self.h;
        let h = if nominal { self.h } else { t1 - self.t };
        let (b, g) = (0.25 * h * h, 0.5 * h);
        for i in 0..self.n {
            self.qp[i] = self.q[i] + h * self.v[i] + b * self.a[i];
            self.vp[i] = self.v[i] + g * self.a[i];
        }
        sys.accel(t1, &self.qp, &self.vp, &mut self.r);
        if nominal {
            // M q̈* = (M + (h/2)C + (h²/4)K) a⁺ = (h²/4) T(2/h) a⁺.
            self.pencil.mass_times(&self.r, &mut self.rhs);
            self.factor.solve_in_place(&mut self.rhs);
            let s = 1.0 / b;
            for i in 0..self.n {
                self.a[i] = s * self.rhs[i].re;
            }
        } else {
            // A shortened last step (an output time off the grid): its own factorisation.
            let mut vals = Vec::with_capacity(self.pencil.nnz());
            self.pencil.values_into(c64::new(2.0 / h, 0.0), &mut vals);
            self.pencil.mass_times(&self.r, &mut self.rhs);
            match self.pencil.factor_values(&vals) {
                Some(f) => f.solve_in_place(&mut self.rhs),
                None => self.rhs.fill(c64::new(f64::NAN, 0.0)),
            }
            let s = 1.0 / b;
            for i in 0..self.n {
                self.a[i] = s * self.rhs[i].re;
            }
        }
        for i in 0..self.n {
            self.q[i] = self.qp[i] + b * self.a[i];
            self.v[i] = self.vp[i] + g * self.a[i];
        }
        self.t = t1;
        self.stats.steps += 1;
    }
}

impl Integrator for Newmark {
    fn name(&self) -> &'static str {
        "newmark"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        let n = self.n;
        self.q.copy_from_slice(&x0[..n]);
        self.v.copy_from_slice(&x0[n..]);
        sys.accel(t0, &x0[..n], &x0[n..], &mut self.a);
        self.t = t0;
        self.t0 = t0;
        self.k = 0;
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        _events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        while self.t < t_out - 1e-9 * self.h {
            let grid = self.t0 + (self.k + 1) as f64 * self.h;
            let t1 = if grid <= t_out + 1e-9 * self.h {
                self.k += 1;
                grid
            } else {
                t_out
            };
            self.step(sys, t1);
        }
        if !finite(&self.q) || !finite(&self.v) {
            return Err(SimError::Diverged(self.t));
        }
        x[..self.n].copy_from_slice(&self.q);
        x[self.n..].copy_from_slice(&self.v);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
