//! The equations of motion compiled for fast evaluation, linear and nonlinear.
//!
//! State `x = [q; q̇]` with `q` measured from the geometry in the model file (so element laws see
//! their true compression). With `w`, `ẇ` the road at the contacts and `p(t)` the force inputs:
//!
//! ```text
//! M q̈ = F_g + Σ_f G_f·p_f(t) − Σ_linear gₑ·(pₑ + kₑ·δₑ + cₑ·δ̇ₑ) − Σ_nonlinear gₑ·Fₑ(δₑ, δ̇ₑ)
//! ```
//!
//! The linear elements are folded into `M⁻¹K_L`, `M⁻¹C_L` and the road matrices once; nonlinear
//! elements keep sparse gradients and their `M⁻¹gₑ`. Nothing allocates per evaluation.
//!
//! A model with Maxwell elements (a spring k in series with a damper c) compiled by
//! [`System::first_order`] has one more state per element after the velocities, its spring's
//! compression `s`, as in [`crate::model::state_space`] (one representation): `x = [q; q̇; s]`,
//!
//! ```text
//! M q̈ = … − Σ_maxwell gₑ·kₑ·sₑ,      ṡₑ = gₑ·q̇ + hₑ·ẇ − (kₑ/cₑ)·sₑ
//! ```

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

use super::inputs::{BoundInputs, Inputs};
use crate::linalg::sparse::Csc;
use crate::model::laws::ElementLaw;
use crate::model::{element_matrices, statics, Model};

#[derive(Debug, Clone)]
struct Nonlinear {
    element: usize,
    g: Vec<(usize, f64)>,
    h: Vec<(usize, f64)>,
    /// Nonzero entries of M⁻¹g.
    minv_g: Vec<(usize, f64)>,
    law: ElementLaw,
    first_switch: usize,
}

impl Nonlinear {
    /// Compression and its rate from DOF displacements `q`, velocities `v` and the road.
    #[inline]
    fn kinematics(&self, q: &[f64], v: &[f64], w: &[f64], wd: &[f64]) -> (f64, f64) {
        let (mut d, mut r) = (0.0, 0.0);
        for &(i, g) in &self.g {
            d += g * q[i];
            r += g * v[i];
        }
        for &(j, h) in &self.h {
            d += h * w[j];
            r += h * wd[j];
        }
        (d, r)
    }
}

/// A Maxwell element's internal state: the compression `s` of its spring (force `k·s`).
#[derive(Debug, Clone)]
struct SeriesState {
    name: String,
    g: Vec<(usize, f64)>,
    h: Vec<(usize, f64)>,
    /// Nonzero entries of `M⁻¹·g·k` (the spring force's effect on q̈ per unit `s`).
    minv_gk: Vec<(usize, f64)>,
    /// `k/c`, 1/s.
    rate: f64,
}

/// Compiled dynamics of a model with its inputs.
#[derive(Debug, Clone)]
pub struct System {
    n: usize,
    nc: usize,
    /// M⁻¹(F_g − Σ_linear gₑ·pₑ).
    f0: Vec<f64>,
    /// The linear elements as sparse rows of `q̈ = … + Σ coef·e[index]` over `e = [q; v; w; ẇ]`
    /// (−M⁻¹K_L, −M⁻¹C_L, M⁻¹Kᵤ_L, M⁻¹Cᵤ_L): (row start, entries).
    rows: Vec<usize>,
    terms: Vec<(usize, f64)>,
    ext: Vec<f64>,
    /// M⁻¹G_f per force input.
    minv_forces: Vec<Vec<f64>>,
    nonlinear: Vec<Nonlinear>,
    /// Maxwell elements' internal states (empty unless built by [`System::first_order`]).
    series: Vec<SeriesState>,
    n_switches: usize,
    pub(crate) inputs: BoundInputs,
    w: Vec<f64>,
    wd: Vec<f64>,
    p: Vec<f64>,
    evaluations: u64,
}

/// The nonzero entries of `v` as (index, value).
pub(crate) fn sparse(v: &[f64]) -> Vec<(usize, f64)> {
    v.iter()
        .enumerate()
        .filter(|(_, x)| **x != 0.0)
        .map(|(i, x)| (i, *x))
        .collect()
}

/// How [`System`] applies M⁻¹: by the Cholesky factor of a dense M, or as a division by a
/// diagonal one.
enum MassInverse<'a> {
    Dense(faer::linalg::solvers::Llt<f64>),
    Diagonal(&'a [f64]),
}

impl MassInverse<'_> {
    /// `M⁻¹ v`.
    fn apply(&self, v: &[f64]) -> Vec<f64> {
        match self {
            MassInverse::Dense(llt) => {
                let b = Mat::<f64>::from_fn(v.len(), 1, |i, _| v[i]);
                let x = llt.solve(&b);
                (0..v.len()).map(|i| x[(i, 0)]).collect()
            }
            MassInverse::Diagonal(m) => v.iter().zip(m.iter()).map(|(x, m)| x / m).collect(),
        }
    }

    /// `M⁻¹ g` of a sparse `g` (length `n`), its non-zeros.
    fn apply_sparse(&self, g: &[(usize, f64)], n: usize) -> Vec<(usize, f64)> {
        match self {
            MassInverse::Dense(_) => {
                let mut v = vec![0.0; n];
                for &(i, x) in g {
                    v[i] = x;
                }
                sparse(&self.apply(&v))
            }
            MassInverse::Diagonal(m) => g.iter().map(|&(i, x)| (i, x / m[i])).collect(),
        }
    }
}

/// The linear rows `M⁻¹[−K −C Kᵤ Cᵤ]` as compressed rows (`rows[i]..rows[i + 1]` of `terms`,
/// each `(state column, value)`): `blocks` hold the four matrices with row `i` of each as column
/// `i` (of `X`, or of `M⁻¹X` with `div` = 1), row `i` divided by `div(i)`.
fn linear_rows(
    n: usize,
    nc: usize,
    blocks: &[Csc; 4],
    div: impl Fn(usize) -> f64,
) -> (Vec<usize>, Vec<(usize, f64)>) {
    let placed = [(0, -1.0), (n, -1.0), (2 * n, 1.0), (2 * n + nc, 1.0)];
    let mut rows = vec![0];
    let mut terms = Vec::new();
    for i in 0..n {
        for (mat, &(offset, sign)) in blocks.iter().zip(&placed) {
            for (j, v) in mat.col(i) {
                terms.push((offset + j, sign * (v / div(i))));
            }
        }
        rows.push(terms.len());
    }
    (rows, terms)
}

impl System {
    /// Compile a model with its inputs for a state `x = [q; q̇]`. Elements with linear laws go
    /// into matrices; the rest are evaluated by their law. A model with Maxwell elements is
    /// refused (their internal states need [`System::first_order`]).
    pub fn new(model: &Model, inputs: &Inputs) -> Result<System, String> {
        if let Some(names) = model.second_order_only() {
            return Err(format!(
                "this analysis works on displacements and velocities only and does not handle Maxwell elements ({names}), whose internal states need the first-order form; use `jounce simulate` (rk4, dopri5 or exact), or replace each by a spring-damper"
            ));
        }
        System::first_order(model, inputs)
    }

    /// Compile a model with its inputs for the state `x = [q; q̇; s]` ([`Self::n_states`]
    /// values), `s` the spring compressions of its Maxwell elements in
    /// [`Model::series_elements`] order (the same as [`System::new`] without them).
    pub fn first_order(model: &Model, inputs: &Inputs) -> Result<System, String> {
        if let Some(names) = model.frequency_dependent() {
            return Err(format!(
                "the time domain cannot use the tabulated dynamic stiffness of {names} (a rate that depends on the frequency has no time-domain law); give the element a `fit` (a spring-damper and a Maxwell branch), or run the frequency response"
            ));
        }
        let n = model.n_dofs();
        if n >= crate::model::SPARSE_ASSEMBLY_MIN_DOFS && model.mass_sparse().is_diagonal() {
            return System::diagonal_mass(model, inputs);
        }
        System::dense(model, inputs)
    }

    /// [`System::first_order`] by the dense Cholesky of M and dense element matrices (small
    /// models, and a large one with a coupled mass matrix).
    pub(crate) fn dense(model: &Model, inputs: &Inputs) -> Result<System, String> {
        let n = model.n_dofs();
        let nc = model.contacts.len();
        let llt = model
            .mass
            .llt(Side::Lower)
            .map_err(|_| "the mass matrix is not positive definite".to_string())?;
        // A linear law's rates are its own (`stiffness`/`damping` are its linearisation).
        let lin = element_matrices(
            model
                .elements
                .iter()
                .filter(|e| e.law.is_linear())
                .map(|e| (e, e.stiffness, e.damping)),
            n,
            nc,
        );
        // M⁻¹ times the matrices: a row scaling when M is diagonal (point masses, the usual
        // case; on a 2,000-DOF chain the dense solves cost seconds), the Cholesky solve if not.
        let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || model.mass[(i, j)] == 0.0));
        let solve = |b: &Mat<f64>| -> Mat<f64> {
            if diagonal {
                Mat::<f64>::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)] / model.mass[(i, i)])
            } else {
                llt.solve(b)
            }
        };
        // Row i of each block M⁻¹X is column i of its transpose.
        let row_major = |x: &Mat<f64>| Csc::from_dense(&solve(x)).transpose();
        let blocks = [
            row_major(&lin.stiffness),
            row_major(&lin.damping),
            row_major(&lin.road_stiffness),
            row_major(&lin.road_damping),
        ];
        let (rows, terms) = linear_rows(n, nc, &blocks, |_| 1.0);
        System::compile(model, inputs, &MassInverse::Dense(llt), rows, terms)
    }

    /// [`System::first_order`] for a diagonal mass matrix from the sparse matrices: `M⁻¹` is a
    /// row scaling, the linear elements' K, C, Kᵤ, Cᵤ are assembled from their non-zero gradient
    /// entries, and nothing `n × n` is formed (O(non-zeros), where the dense path factors M and
    /// scans four `n × n` matrices). The same system as [`System::dense`] to rounding (test).
    pub(crate) fn diagonal_mass(model: &Model, inputs: &Inputs) -> Result<System, String> {
        let n = model.n_dofs();
        let nc = model.contacts.len();
        let m = model.mass_sparse().diagonal();
        if m.iter().any(|&x| x.is_nan() || x <= 0.0) {
            return Err("the mass matrix is not positive definite".to_string());
        }
        let [k, c, ku, cu] = crate::model::sparse_element_matrices(
            model
                .elements
                .iter()
                .filter(|e| e.law.is_linear())
                .map(|e| (e, e.stiffness, e.damping)),
            n,
            nc,
        );
        // Row i of each block is column i of its transpose (K and C are symmetric); M⁻¹ is the
        // division of row i by m_i.
        let blocks = [k, c, ku.transpose(), cu.transpose()];
        let (rows, terms) = linear_rows(n, nc, &blocks, |i| m[i]);
        System::compile(model, inputs, &MassInverse::Diagonal(&m), rows, terms)
    }

    /// The rest of a system once the linear rows `M⁻¹[−K −C Kᵤ Cᵤ]` are known (`rows`, `terms`):
    /// the constant force (gravity less the linear laws' preloads), the nonlinear elements, the
    /// force inputs and the Maxwell states, each through `minv`.
    fn compile(
        model: &Model,
        inputs: &Inputs,
        minv: &MassInverse,
        rows: Vec<usize>,
        terms: Vec<(usize, f64)>,
    ) -> Result<System, String> {
        let n = model.n_dofs();
        let nc = model.contacts.len();
        let mut f = statics::gravity_force(model);
        let mut nonlinear = Vec::new();
        let mut n_switches = 0;
        for (ei, e) in model.elements.iter().enumerate() {
            let g = sparse(&e.dof_gradient);
            if e.law.is_linear() {
                // Its rates are in the rows; only the preload is a constant force.
                for &(a, ga) in &g {
                    f[a] -= ga * e.law.preload;
                }
            } else {
                nonlinear.push(Nonlinear {
                    element: ei,
                    minv_g: minv.apply_sparse(&g, n),
                    g,
                    h: sparse(&e.road_gradient),
                    law: e.law.clone(),
                    first_switch: n_switches,
                });
                n_switches += e.law.n_switches();
            }
        }
        let bound = BoundInputs::new(model, inputs);
        let mut minv_forces = Vec::new();
        for fi in &bound.forces {
            if fi.generalized.len() != n {
                return Err(format!(
                    "force input `{}` has {} generalised components for a model with {n} DOFs",
                    fi.label,
                    fi.generalized.len()
                ));
            }
            minv_forces.push(minv.apply(&fi.generalized));
        }
        let nf = bound.forces.len();
        let mut series = Vec::new();
        for (ei, sr) in model.series_elements() {
            let e = &model.elements[ei];
            let g = sparse(&e.dof_gradient);
            let gk: Vec<(usize, f64)> = g.iter().map(|&(i, x)| (i, x * sr.stiffness)).collect();
            series.push(SeriesState {
                name: e.name.clone(),
                minv_gk: minv.apply_sparse(&gk, n),
                g,
                h: sparse(&e.road_gradient),
                rate: sr.stiffness / sr.damping,
            });
        }
        Ok(System {
            series,
            rows,
            terms,
            ext: vec![0.0; 2 * n + 2 * nc],
            f0: minv.apply(&f),
            n,
            nc,
            minv_forces,
            nonlinear,
            n_switches,
            inputs: bound,
            w: vec![0.0; nc],
            wd: vec![0.0; nc],
            p: vec![0.0; nf],
            evaluations: 0,
        })
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.n
    }

    /// Length of the state `[q; q̇; s]`: 2·DOFs plus one per Maxwell element.
    pub fn n_states(&self) -> usize {
        2 * self.n + self.series.len()
    }

    /// The Maxwell elements whose internal states this system carries (comma-separated), for
    /// the messages of methods that work on `q`, `q̇` only; `None` when there is none.
    pub fn internal_states(&self) -> Option<String> {
        let names: Vec<&str> = self.series.iter().map(|s| s.name.as_str()).collect();
        (!names.is_empty()).then(|| names.join(", "))
    }

    /// Shortest time scale of the inputs (s) and their corner times in `[0, duration]`.
    pub fn input_features(&self, duration: f64) -> (f64, Vec<f64>) {
        self.inputs.time_features(duration)
    }

    /// Number of right-hand-side evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Number of switching functions (kinks of the nonlinear laws).
    pub fn n_switches(&self) -> usize {
        self.n_switches
    }

    /// Road displacement and velocity at the contacts at `t` (into internal buffers, returned).
    pub fn road(&mut self, t: f64) -> (&[f64], &[f64]) {
        self.inputs.road(t, &mut self.w, &mut self.wd);
        (&self.w, &self.wd)
    }

    /// Accelerations `q̈` at time `t` for displacements `q` and velocities `v` (a system
    /// without Maxwell states; [`Self::accel_with`] otherwise).
    #[inline]
    pub fn accel(&mut self, t: f64, q: &[f64], v: &[f64], a: &mut [f64]) {
        debug_assert!(self.series.is_empty(), "Maxwell states need accel_with");
        self.accel_with(t, q, v, &[], a);
    }

    /// Accelerations `q̈` at time `t` for displacements `q`, velocities `v` and the Maxwell
    /// springs' compressions `s` (one per element, empty without them).
    #[inline(always)]
    pub fn accel_with(&mut self, t: f64, q: &[f64], v: &[f64], s: &[f64], a: &mut [f64]) {
        self.evaluations += 1;
        let (n, nc) = (self.n, self.nc);
        self.inputs.road(t, &mut self.w, &mut self.wd);
        self.inputs.force_values(t, &mut self.p);
        let ext = &mut self.ext;
        ext[..n].copy_from_slice(q);
        ext[n..2 * n].copy_from_slice(v);
        ext[2 * n..2 * n + nc].copy_from_slice(&self.w);
        ext[2 * n + nc..].copy_from_slice(&self.wd);
        for i in 0..n {
            let mut s = self.f0[i];
            for &(j, c) in &self.terms[self.rows[i]..self.rows[i + 1]] {
                s += c * ext[j];
            }
            a[i] = s;
        }
        for (mf, p) in self.minv_forces.iter().zip(&self.p) {
            for i in 0..n {
                a[i] += mf[i] * p;
            }
        }
        for e in &self.nonlinear {
            let (d, r) = e.kinematics(q, v, &self.w, &self.wd);
            let f = e.law.force(d, r);
            if f != 0.0 {
                for &(i, m) in &e.minv_g {
                    a[i] -= f * m;
                }
            }
        }
        for (e, &se) in self.series.iter().zip(s) {
            for &(i, m) in &e.minv_gk {
                a[i] -= se * m;
            }
        }
    }

    /// `ẋ = f(t, x)` for the first-order form `x = [q; q̇; s]` (`s` only with Maxwell elements).
    #[inline]
    pub fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.n;
        let (q, rest) = x.split_at(n);
        let (v, s) = rest.split_at(n);
        let (dq, drest) = dx.split_at_mut(n);
        let (dv, ds) = drest.split_at_mut(n);
        dq.copy_from_slice(v);
        self.accel_with(t, q, v, s, dv);
        // accel_with left the road velocities at t in `wd`.
        for ((e, &se), d) in self.series.iter().zip(s).zip(ds) {
            let mut r = -e.rate * se;
            for &(i, g) in &e.g {
                r += g * v[i];
            }
            for &(j, h) in &e.h {
                r += h * self.wd[j];
            }
            *d = r;
        }
    }

    /// Switching functions of the nonlinear laws at `(t, x)` into `out` (length
    /// [`Self::n_switches`]).
    pub fn switches(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        let n = self.n;
        self.inputs.road(t, &mut self.w, &mut self.wd);
        let (q, v) = x.split_at(n);
        for e in &self.nonlinear {
            let (d, r) = e.kinematics(q, v, &self.w, &self.wd);
            let k = e.law.n_switches();
            e.law
                .switches(d, r, &mut out[e.first_switch..e.first_switch + k]);
        }
    }

    /// True if every element is linear (the exact discretisation applies).
    pub fn is_linear(&self) -> bool {
        self.nonlinear.is_empty()
    }

    /// `ẋ = A x + B u` of a linear system (`x = [q; q̇; s]`), with `u = [z; ż; p; 1]`: the elevation and vertical
    /// velocity of each distinct road source (contacts that see the same profile at the same
    /// lag share one, with their scale folded into B), the force inputs, and a constant 1
    /// carrying gravity and preloads.
    pub fn linear_state_space(&self) -> Option<(Mat<f64>, Mat<f64>)> {
        if !self.is_linear() {
            return None;
        }
        let (n, nc, nf) = (self.n, self.nc, self.minv_forces.len());
        let ns = self.inputs.n_sources();
        let map = self.inputs.contact_sources();
        let m = 2 * ns + nf + 1;
        let len = self.n_states();
        let mut a = Mat::<f64>::zeros(len, len);
        let mut b = Mat::<f64>::zeros(len, m);
        for (e, se) in self.series.iter().enumerate() {
            let r = 2 * n + e;
            a[(r, r)] = -se.rate;
            for &(i, g) in &se.g {
                a[(r, n + i)] = g;
            }
            for &(i, mg) in &se.minv_gk {
                a[(n + i, r)] -= mg;
            }
            for &(c, h) in &se.h {
                if let Some(&(src, k)) = map.get(c) {
                    b[(r, ns + src)] += k * h;
                }
            }
        }
        for r in 0..n {
            a[(r, n + r)] = 1.0;
            for &(j, coef) in &self.terms[self.rows[r]..self.rows[r + 1]] {
                if j < 2 * n {
                    a[(n + r, j)] = coef;
                } else {
                    // Road displacement (j − 2n) or velocity (j − 2n − nc) of contact c, folded
                    // into its source's column with the contact's scale.
                    let (c, vel) = if j < 2 * n + nc {
                        (j - 2 * n, 0)
                    } else {
                        (j - 2 * n - nc, ns)
                    };
                    // Without a road (no sources) the contacts stay at zero.
                    if let Some(&(src, k)) = map.get(c) {
                        b[(n + r, vel + src)] += k * coef;
                    }
                }
            }
            for f in 0..nf {
                b[(n + r, 2 * ns + f)] = self.minv_forces[f][r];
            }
            b[(n + r, 2 * ns + nf)] = self.f0[r];
        }
        Some((a, b))
    }

    /// Road sources whose values repeat an earlier source's a whole number of `dt` steps later:
    /// `(source, donor, steps)` (see [`Self::linear_inputs`]).
    pub fn delayed_sources(&self, dt: f64) -> Vec<(usize, usize, usize)> {
        self.inputs.delayed_copies(dt)
    }

    /// Road source `k` (elevation, vertical velocity) at `t0 + i·dt` for `i < z.len()`.
    pub fn road_source_uniform(&self, k: usize, t0: f64, dt: f64, z: &mut [f64], zd: &mut [f64]) {
        self.inputs.source_uniform(k, t0, dt, z, zd)
    }

    /// Number of force inputs.
    pub fn n_forces(&self) -> usize {
        self.minv_forces.len()
    }

    /// Number of distinct road sources (the first block of `u`).
    pub fn n_road_sources(&self) -> usize {
        self.inputs.n_sources()
    }

    /// The input vector `u = [z; ż; p; 1]` of [`Self::linear_state_space`] at `t`; road sources
    /// with `skip[k]` are not evaluated (the caller fills them).
    pub fn linear_inputs(&mut self, t: f64, u: &mut [f64], skip: &[bool]) {
        let ns = self.inputs.n_sources();
        let (z, rest) = u.split_at_mut(ns);
        let (zd, _) = rest.split_at_mut(ns);
        self.inputs.sources_at(t, z, zd, skip);
        self.non_road_inputs(t, u);
    }

    /// The part of [`Self::linear_inputs`] after the road sources: forces at `t` and the
    /// constant input.
    pub fn non_road_inputs(&mut self, t: f64, u: &mut [f64]) {
        let ns = self.inputs.n_sources();
        let nf = self.p.len();
        let rest = &mut u[2 * ns..];
        self.inputs.force_values(t, &mut self.p);
        rest[..nf].copy_from_slice(&self.p);
        rest[nf] = 1.0;
    }

    /// Element index and event name for switching function `k` going up (`rising`) or down.
    pub fn switch_meaning(&self, k: usize, rising: bool) -> (usize, &'static str) {
        for e in &self.nonlinear {
            let m = e.law.n_switches();
            if k >= e.first_switch && k < e.first_switch + m {
                let (up, down) = e.law.switch_kind(k - e.first_switch);
                return (e.element, if rising { up } else { down });
            }
        }
        (usize::MAX, "?")
    }
}

#[cfg(test)]
mod tests {
    use super::System;
    use crate::model::{presets, Model};
    use crate::road::shapes::Shape;
    use crate::time::inputs::Inputs;

    fn road() -> Inputs {
        Inputs::shape_road(
            Shape::Sine {
                wavelength: 7.0,
                amplitude: 0.01,
            },
            0.8,
            15.0,
        )
    }

    /// The diagonal-mass system (sparse, no `n × n` matrix) and the dense one (Cholesky of M,
    /// dense element matrices) are the same equations of motion: accelerations, Maxwell rates
    /// and the linear state space to 1e-12, on the presets (nonlinear laws included), a Maxwell
    /// model and a large chain.
    #[test]
    fn diagonal_mass_system_equals_the_dense_system() {
        let mut models: Vec<Model> = presets::names()
            .into_iter()
            .map(|p| presets::load(p).unwrap().unwrap())
            .collect();
        models.push(
            Model::from_toml(include_str!(
                "../../../../examples/quarter-car-maxwell.toml"
            ))
            .unwrap(),
        );
        models.push(crate::model::builder::test_chain(90, 300.0));
        let inputs = road();
        let mut checked = 0;
        for m in models.iter().filter(|m| m.mass_sparse().is_diagonal()) {
            let mut s = System::diagonal_mass(m, &inputs).unwrap();
            let mut d = System::dense(m, &inputs).unwrap();
            let len = s.n_states();
            assert_eq!(len, d.n_states());
            for k in 0..4 {
                // A state near the geometry, different in every component.
                let x: Vec<f64> = (0..len)
                    .map(|i| 0.01 * ((i * 7 + k * 3) % 11) as f64 - 0.05)
                    .collect();
                let t = 0.137 * k as f64;
                let (mut a, mut b) = (vec![0.0; len], vec![0.0; len]);
                s.rhs(t, &x, &mut a);
                d.rhs(t, &x, &mut b);
                let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..len {
                    assert!(
                        (a[i] - b[i]).abs() <= 1e-12 * scale,
                        "{} state {i}: sparse {} dense {}",
                        m.name(),
                        a[i],
                        b[i]
                    );
                }
            }
            if let (Some((a1, b1)), Some((a2, b2))) =
                (s.linear_state_space(), d.linear_state_space())
            {
                for (x, y) in [(&a1, &a2), (&b1, &b2)] {
                    let scale = (0..y.nrows())
                        .flat_map(|i| (0..y.ncols()).map(move |j| (i, j)))
                        .fold(0.0f64, |m, (i, j)| m.max(y[(i, j)].abs()));
                    for i in 0..y.nrows() {
                        for j in 0..y.ncols() {
                            assert!((x[(i, j)] - y[(i, j)]).abs() <= 1e-12 * scale);
                        }
                    }
                }
            }
            checked += 1;
        }
        assert!(checked >= 8, "only {checked} models have a diagonal mass");
        // A large model with a diagonal mass takes the sparse path by default (the dense system
        // above densified the one in the list).
        let chain = crate::model::builder::test_chain(90, 300.0);
        let _ = System::first_order(&chain, &inputs).unwrap();
        assert!(!chain.mass.is_dense() && !chain.stiffness.is_dense());
    }
}
