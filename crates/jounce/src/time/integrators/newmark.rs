//! Implicit Newmark average acceleration (trapezoidal rule, β = ¼, γ = ½) for large linear
//! models: unconditionally stable, second order, no numerical damping. One sparse Cholesky of
//! the real symmetric `S = M + (h/2)·C + (h²/4)·K = (h²/4)·T(2/h)`, the pencil
//! `T(s) = K + sC + s²M` at `s = 2/h` ([`crate::linalg::sparse`], built from the model's sparse
//! matrices), before the run (the complex sparse LU of the pencil if `S` is not positive
//! definite); per step one evaluation of the equations of motion and one pair of real sparse
//! triangular solves. On a chain of n bodies a step costs O(n),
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
use crate::linalg::sparse::{Factor, ProfileLlt, SparseLlt, SparsePencil};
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
    /// M's diagonal when M is diagonal (then `M·x` is a scaling).
    mass_diag: Option<Vec<f64>>,
    pencil: SparsePencil,
    factor: Solver,
    stats: Stats,
}

/// The factorised `S`: real Cholesky (S symmetric positive definite: M positive definite, K and
/// C positive semi-definite) or, failing that, the complex LU of the pencil.
enum Solver {
    Profile(ProfileLlt),
    Cholesky(SparseLlt),
    Lu(Box<Factor>),
}

/// `y = M·x`.
fn real_mass_times(pencil: &SparsePencil, diag: &Option<Vec<f64>>, x: &[f64], y: &mut [f64]) {
    match diag {
        Some(m) => {
            for ((y, m), x) in y.iter_mut().zip(m).zip(x) {
                *y = m * x;
            }
        }
        None => pencil.mass_times_real(x, y),
    }
}

impl Solver {
    fn new(pencil: &SparsePencil, h: f64) -> Option<Solver> {
        // (h²/4)·T(2/h) = M + (h/2)C + (h²/4)K: the solve gives (h²/4)·a⁺ either way.
        // A banded S (chains, ladders) by the profile Cholesky; any other pattern by faer's
        // sparse Cholesky with its fill-reducing ordering.
        let lower = pencil.real_lower(1.0, 0.5 * h, 0.25 * h * h);
        if let Some(llt) = ProfileLlt::new(pencil.n(), &lower) {
            return Some(Solver::Profile(llt));
        }
        if let Some(llt) = SparseLlt::new(pencil.n(), &lower) {
            return Some(Solver::Cholesky(llt));
        }
        let mut vals = Vec::with_capacity(pencil.nnz());
        pencil.values_into(c64::new(2.0 / h, 0.0), &mut vals);
        pencil.factor_values(&vals).map(|f| Solver::Lu(Box::new(f)))
    }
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
        let pencil = SparsePencil::from_sparse(
            model.stiffness_sparse(),
            model.mass_sparse(),
            model.damping_sparse(),
            1.0,
        )
        .ok_or_else(|| {
            SimError::Invalid("the sparse factorisation of M + (h/2)C + (h²/4)K failed".into())
        })?;
        let factor = Solver::new(&pencil, h)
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
            mass_diag: model
                .mass_sparse()
                .is_diagonal()
                .then(|| model.mass_sparse().diagonal()),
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
        for (((qp, vp), q), (v, a)) in self
            .qp
            .iter_mut()
            .zip(self.vp.iter_mut())
            .zip(&self.q)
            .zip(self.v.iter().zip(&self.a))
        {
            *qp = q + h * v + b * a;
            *vp = v + g * a;
        }
        sys.accel(t1, &self.qp, &self.vp, &mut self.r);
        // M q̈* = (M + (h/2)C + (h²/4)K) a⁺ = (h²/4) T(2/h) a⁺. A shortened last step (an
        // output time off the grid) has its own factorisation.
        let own = if nominal {
            None
        } else {
            Solver::new(&self.pencil, h)
        };
        let solver = if nominal {
            Some(&self.factor)
        } else {
            own.as_ref()
        };
        match solver {
            Some(Solver::Profile(llt)) => {
                real_mass_times(&self.pencil, &self.mass_diag, &self.r, &mut self.a);
                llt.solve_in_place(&mut self.a);
            }
            Some(Solver::Cholesky(llt)) => {
                real_mass_times(&self.pencil, &self.mass_diag, &self.r, &mut self.a);
                llt.solve_in_place(&mut self.a);
            }
            Some(Solver::Lu(f)) => {
                self.pencil.mass_times(&self.r, &mut self.rhs);
                f.solve_in_place(&mut self.rhs);
                let s = 1.0 / b;
                for i in 0..self.n {
                    self.a[i] = s * self.rhs[i].re;
                }
            }
            None => self.a.fill(f64::NAN),
        }
        for (((q, v), qp), (vp, a)) in self
            .q
            .iter_mut()
            .zip(self.v.iter_mut())
            .zip(&self.qp)
            .zip(self.vp.iter().zip(&self.a))
        {
            *q = qp + b * a;
            *v = vp + g * a;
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

#[cfg(test)]
mod tests {
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    use super::{Integrator, Newmark, Solver};
    use crate::road::shapes::Shape;
    use crate::time::inputs::Inputs;
    use crate::time::system::System;

    /// Newmark on the sparse path (the diagonal-mass system, the profile Cholesky of
    /// `S = M + (h/2)C + (h²/4)K` built from the sparse matrices) equals the same scheme written
    /// out densely here (the dense system, a dense LU of S from the dense matrices) to 1e-9 of
    /// the motion, over 2,000 steps of a 70-DOF chain on a sine road.
    #[test]
    fn sparse_newmark_equals_dense_newmark() {
        let m = crate::model::builder::test_chain(70, 300.0);
        let inputs = Inputs::shape_road(
            Shape::Sine {
                wavelength: 4.0,
                amplitude: 0.01,
            },
            1.0,
            20.0,
        );
        let h = 1e-3;
        let n = m.n_dofs();
        let mut sys = System::first_order(&m, &inputs).unwrap();
        let mut nm = Newmark::new(&m, &sys, h).unwrap();
        assert!(matches!(nm.factor, Solver::Profile(_)));
        assert!(!m.mass.is_dense() && !m.stiffness.is_dense() && !m.damping.is_dense());
        let mut x0 = vec![0.0; 2 * n];
        x0[..n].copy_from_slice(&m.equilibrium().unwrap().displacement);
        nm.start(&mut sys, 0.0, &x0);

        let mut dense_sys = System::dense(&m, &inputs).unwrap();
        let (mm, cc, kk) = (m.mass(), m.damping(), m.stiffness());
        let s = Mat::<f64>::from_fn(n, n, |i, j| {
            mm[(i, j)] + 0.5 * h * cc[(i, j)] + 0.25 * h * h * kk[(i, j)]
        });
        let lu = s.partial_piv_lu();
        let (mut q, mut v, mut a) = (x0[..n].to_vec(), vec![0.0; n], vec![0.0; n]);
        dense_sys.accel(0.0, &q, &v, &mut a);
        let (mut qp, mut vp, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut x = vec![0.0; 2 * n];
        let mut events = Vec::new();
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for k in 1..=2000 {
            let t = k as f64 * h;
            nm.advance_to(&mut sys, t, &mut x, &mut events).unwrap();
            for i in 0..n {
                qp[i] = q[i] + h * v[i] + 0.25 * h * h * a[i];
                vp[i] = v[i] + 0.5 * h * a[i];
            }
            dense_sys.accel(t, &qp, &vp, &mut r);
            let rhs = Mat::<f64>::from_fn(n, 1, |i, _| (0..n).map(|j| mm[(i, j)] * r[j]).sum());
            let sol = lu.solve(&rhs);
            for i in 0..n {
                a[i] = sol[(i, 0)];
                q[i] = qp[i] + 0.25 * h * h * a[i];
                v[i] = vp[i] + 0.5 * h * a[i];
                worst = worst.max((x[i] - q[i]).abs());
                scale = scale.max((q[i] - x0[i]).abs());
            }
        }
        assert!(scale > 1e-3, "the chain hardly moved: {scale}");
        assert!(
            worst <= 1e-9 * scale,
            "sparse vs dense Newmark: {worst} of {scale}"
        );
    }
}
