//! Integrators behind one trait: exact discretisation (linear models), classical Runge–Kutta 4,
//! adaptive Dormand–Prince 5(4) with dense output and event location, and explicit central
//! difference. All work in preallocated buffers: nothing allocates per step.

// Numerical kernels over small dense vectors read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use faer::{c64, Mat};
use serde::Serialize;

use super::modal_exact::ModalForm;
use super::system::System;
use super::{Discretization, Hold};

/// A located change of branch of a nonlinear law (lift-off, stop contact, …).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Time, s.
    pub time: f64,
    /// Element index in the model.
    pub element: usize,
    /// What happened ("lift-off", "contact", "bump-stop contact", …).
    pub kind: &'static str,
}

/// Why an integration cannot run or stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// An explicit method was given a step beyond its stability limit.
    #[error(
        "--dt {dt:e} s is beyond the stability limit of {method} for this model ({limit:.4e} s, \
         from its stiffest mode{stops}); use --dt {suggest:.3e} s or smaller, or --method dopri5"
    )]
    StepTooLarge {
        /// Method name.
        method: &'static str,
        /// Requested step, s.
        dt: f64,
        /// Largest stable step, s.
        limit: f64,
        /// Suggested step, s.
        suggest: f64,
        /// Note on stops included.
        stops: &'static str,
    },
    /// The exact discretisation needs a linear model.
    #[error("the exact method needs a linear model, but element `{0}` has a nonlinear law; use --method rk4, dopri5 or central")]
    NotLinear(String),
    /// The state became non-finite.
    #[error("the solution diverged at t = {0:.6} s (the step may be too large for a stiffening element, or the model is unstable)")]
    Diverged(f64),
    /// Dormand–Prince could not meet the tolerance.
    #[error("the adaptive step fell below {h:.3e} s at t = {t:.6} s; the model may be discontinuous there or the tolerance too tight")]
    StepUnderflow {
        /// Time, s.
        t: f64,
        /// Step, s.
        h: f64,
    },
    /// Invalid settings.
    #[error("{0}")]
    Invalid(String),
}

/// Counts reported after a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods).
    pub rejected: u64,
}

/// One integration method. The driver calls [`Integrator::start`] once, then
/// [`Integrator::advance_to`] for each output time in increasing order.
pub trait Integrator {
    /// Short name (`rk4`, `dopri5`, …).
    fn name(&self) -> &'static str;
    /// Initial state at `t0`.
    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]);
    /// Integrate to `t_out` and write the state there into `x`; located events are appended.
    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        events: &mut Vec<Event>,
    ) -> Result<(), SimError>;
    /// Step counts so far.
    fn stats(&self) -> Stats;
}

/// Sign tracking of switching functions for fixed-step methods: crossings are located by linear
/// interpolation between steps (to within a fraction of the step).
struct SwitchWatch {
    old: Vec<f64>,
    new: Vec<f64>,
}

impl SwitchWatch {
    fn new(sys: &mut System, t: f64, x: &[f64]) -> Self {
        let m = sys.n_switches();
        let mut old = vec![0.0; m];
        if m > 0 {
            sys.switches(t, x, &mut old);
        }
        SwitchWatch {
            old,
            new: vec![0.0; m],
        }
    }

    fn check(&mut self, sys: &mut System, t0: f64, t1: f64, x1: &[f64], events: &mut Vec<Event>) {
        if self.old.is_empty() {
            return;
        }
        sys.switches(t1, x1, &mut self.new);
        let start = events.len();
        for k in 0..self.old.len() {
            let (a, b) = (self.old[k], self.new[k]);
            if (a < 0.0) != (b < 0.0) {
                let s = a / (a - b);
                let (element, kind) = sys.switch_meaning(k, b >= 0.0);
                events.push(Event {
                    time: t0 + s.clamp(0.0, 1.0) * (t1 - t0),
                    element,
                    kind,
                });
            }
        }
        events[start..].sort_by(|p, q| p.time.total_cmp(&q.time));
        std::mem::swap(&mut self.old, &mut self.new);
    }
}

fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

// ---------------------------------------------------------------------------------------------
// Exact discretisation

/// `y = W·z` with `W` column-major (`y.len()` rows): a sum of column axpys, which vectorises
/// (a row-wise dot product would not: Rust keeps floating-point sums in order). Uses AVX2+FMA
/// when the CPU has them (checked once, at run time), plain SSE2 otherwise.
fn gemv_columns(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::linalg::simd::has_avx2_fma() {
            // SAFETY: the CPU supports AVX2 and FMA (checked above).
            unsafe { gemv_columns_fma(w, z, bias, y) };
            return;
        }
    }
    if gemv_sized(w, z, bias, y, false) {
        return;
    }
    let s = y.len();
    y.copy_from_slice(bias);
    for (j, zj) in z.iter().enumerate() {
        let col = &w[j * s..(j + 1) * s];
        for (yi, ci) in y.iter_mut().zip(col) {
            *yi += ci * zj;
        }
    }
}

/// The kernel for a state of compile-time size `S`: accumulators stay in registers.
#[inline(always)]
fn gemv_fixed<const S: usize>(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64], fma: bool) {
    let mut a = [0.0f64; S];
    let mut b = [0.0f64; S];
    a.copy_from_slice(&bias[..S]);
    let cols = w.chunks_exact(S);
    let mut it = cols.zip(z.iter());
    while let Some((c0, z0)) = it.next() {
        for (ai, x) in a.iter_mut().zip(c0) {
            *ai = if fma {
                x.mul_add(*z0, *ai)
            } else {
                *ai + x * z0
            };
        }
        let Some((c1, z1)) = it.next() else { break };
        for (bi, x) in b.iter_mut().zip(c1) {
            *bi = if fma {
                x.mul_add(*z1, *bi)
            } else {
                *bi + x * z1
            };
        }
    }
    for ((yi, ai), bi) in y.iter_mut().zip(a.iter()).zip(b.iter()) {
        *yi = ai + bi;
    }
}

macro_rules! dispatch_sizes {
    ($s:expr, $w:expr, $z:expr, $bias:expr, $y:expr, $fma:expr; $($n:literal)*) => {
        match $s {
            $($n => { gemv_fixed::<$n>($w, $z, $bias, $y, $fma); true })*
            _ => false,
        }
    };
}

#[inline(always)]
fn gemv_sized(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64], fma: bool) -> bool {
    dispatch_sizes!(y.len(), w, z, bias, y, fma; 2 4 6 8 10 12 14 16 18 20 22 24 26 28 30 32)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn gemv_columns_fma(w: &[f64], z: &[f64], bias: &[f64], y: &mut [f64]) {
    if gemv_sized(w, z, bias, y, true) {
        return;
    }
    let s = y.len();
    y.copy_from_slice(bias);
    for (j, zj) in z.iter().enumerate() {
        for (yi, ci) in y.iter_mut().zip(&w[j * s..(j + 1) * s]) {
            *yi = ci.mul_add(*zj, *yi);
        }
    }
}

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

// ---------------------------------------------------------------------------------------------
// Stability limits

/// The largest `h` with `|R(h·λ)| ≤ 1` for every eigenvalue, for a stability function `R`.
fn limit_from_eigenvalues(lambdas: &[c64], r: impl Fn(c64) -> f64) -> f64 {
    let lmax = lambdas.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if lmax == 0.0 {
        return f64::INFINITY;
    }
    largest_stable_step(
        |h| lambdas.iter().all(|l| r(*l * h) <= 1.0 + 1e-10),
        4.0 / lmax,
        400,
        60,
    )
}

/// Scan `h = unit·i/100` for i = 1…`scan` until `stable(h)` fails, then bisect `bisect` times
/// between the last stable and the first unstable step; infinity if every scanned step is stable.
fn largest_stable_step(stable: impl Fn(f64) -> bool, unit: f64, scan: usize, bisect: usize) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.0);
    for i in 1..=scan {
        let h = unit * i as f64 / 100.0;
        if !stable(h) {
            hi = h;
            break;
        }
        lo = h;
    }
    if hi == 0.0 {
        return f64::INFINITY;
    }
    for _ in 0..bisect {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Stability limit of classical RK4 for the linear system `ẋ = A x`.
pub fn rk4_limit(a: &Mat<f64>) -> f64 {
    let Ok(ev) = a.eigenvalues() else {
        return f64::INFINITY;
    };
    limit_from_eigenvalues(&ev, |z| {
        let one = c64::new(1.0, 0.0);
        let z2 = z * z;
        (one + z + z2 * 0.5 + z2 * z / 6.0 + z2 * z2 / 24.0).norm()
    })
}

/// Stability limit of the explicit central-difference scheme used here, for the linear system
/// `q̈ = −A_k q − A_c q̇` (row-major `n×n` blocks of `a`): the largest `h` for which the spectral
/// radius of the scheme's one-step map is at most 1.
pub fn central_limit(a: &Mat<f64>) -> f64 {
    let s = a.nrows();
    let n = s / 2;
    let ak = Mat::<f64>::from_fn(n, n, |i, j| -a[(n + i, j)]);
    let ac = Mat::<f64>::from_fn(n, n, |i, j| -a[(n + i, n + j)]);
    let radius = |h: f64| -> f64 {
        // state [q, v½, a_prev]; v_est = v½ + h/2·a_prev; a = −Ak q − Ac v_est;
        // v½' = v½ + h·a; q' = q + h·v½'; a_prev' = a
        let mut t = Mat::<f64>::zeros(3 * n, 3 * n);
        for i in 0..n {
            for j in 0..n {
                // a row i
                let aq = -ak[(i, j)];
                let av = -ac[(i, j)];
                let aa = -ac[(i, j)] * h / 2.0;
                // a_prev'
                t[(2 * n + i, j)] = aq;
                t[(2 * n + i, n + j)] = av;
                t[(2 * n + i, 2 * n + j)] = aa;
                // v½'
                t[(n + i, j)] = h * aq;
                t[(n + i, n + j)] = (i == j) as u8 as f64 + h * av;
                t[(n + i, 2 * n + j)] = h * aa;
                // q'
                t[(i, j)] = (i == j) as u8 as f64 + h * h * aq;
                t[(i, n + j)] = h * ((i == j) as u8 as f64 + h * av);
                t[(i, 2 * n + j)] = h * h * aa;
            }
        }
        match t.eigenvalues() {
            Ok(ev) => ev.iter().map(|l| l.norm()).fold(0.0, f64::max),
            Err(_) => f64::INFINITY,
        }
    };
    let Ok(ev) = a.eigenvalues() else {
        return f64::INFINITY;
    };
    let wmax = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if wmax == 0.0 {
        return f64::INFINITY;
    }
    // Scan in steps of 3/(60·ω_max): the limit 2/ω of the undamped case is at i = 40.
    largest_stable_step(
        |h| radius(h) <= 1.0 + 1e-7,
        3.0 / wmax * 100.0 / 60.0,
        120,
        40,
    )
}

// ---------------------------------------------------------------------------------------------
// RK4

/// Classical fixed-step Runge–Kutta 4.
pub struct Rk4 {
    h: f64,
    t: f64,
    t0: f64,
    k: u64,
    x: Vec<f64>,
    ks: [Vec<f64>; 5],
    watch: Option<SwitchWatch>,
    stats: Stats,
}

impl Rk4 {
    /// Step `h` for a state of length `len`.
    pub fn new(h: f64, len: usize) -> Rk4 {
        Rk4 {
            h,
            t: 0.0,
            t0: 0.0,
            k: 0,
            x: vec![0.0; len],
            ks: std::array::from_fn(|_| vec![0.0; len]),
            watch: None,
            stats: Stats::default(),
        }
    }
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        self.x.copy_from_slice(x0);
        self.t = t0;
        self.t0 = t0;
        self.k = 0;
        self.watch = Some(SwitchWatch::new(sys, t0, x0));
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        while self.t < t_out - 1e-9 * self.h {
            let t1 = (self.t0 + (self.k + 1) as f64 * self.h).min(t_out);
            let h = t1 - self.t;
            let t = self.t;
            super::rk4_step(
                &mut |t, x, dx| sys.rhs(t, x, dx),
                t,
                &mut self.x,
                h,
                &mut self.ks,
            );
            if t1 == self.t0 + (self.k + 1) as f64 * self.h {
                self.k += 1;
            }
            self.t = t1;
            self.stats.steps += 1;
            if let Some(w) = &mut self.watch {
                w.check(sys, t, t1, &self.x, events);
            }
        }
        if !finite(&self.x) {
            return Err(SimError::Diverged(self.t));
        }
        x.copy_from_slice(&self.x);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

// ---------------------------------------------------------------------------------------------
// Central difference

/// Explicit central difference (leapfrog): `v½ ← v½ + h·a(q, v)`, `q ← q + h·v½`, with the
/// velocity in the damping forces estimated as `v½ + h/2·a_prev` (second order overall).
pub struct CentralDifference {
    h: f64,
    t0: f64,
    k: u64,
    n: usize,
    q: Vec<f64>,
    vh: Vec<f64>,
    a_prev: Vec<f64>,
    a: Vec<f64>,
    v: Vec<f64>,
    xbuf: Vec<f64>,
    watch: Option<SwitchWatch>,
    stats: Stats,
}

impl CentralDifference {
    /// Step `h` for `n` DOFs.
    pub fn new(h: f64, n: usize) -> Self {
        CentralDifference {
            h,
            t0: 0.0,
            k: 0,
            n,
            q: vec![0.0; n],
            vh: vec![0.0; n],
            a_prev: vec![0.0; n],
            a: vec![0.0; n],
            v: vec![0.0; n],
            xbuf: vec![0.0; 2 * n],
            watch: None,
            stats: Stats::default(),
        }
    }

    fn state(&mut self, sys: &mut System, t: f64) {
        // Velocity at the current time: v½ + h/2·a(q, v) with a from the current estimate.
        let n = self.n;
        for i in 0..n {
            self.v[i] = self.vh[i] + 0.5 * self.h * self.a_prev[i];
        }
        sys.accel(t, &self.q, &self.v, &mut self.a);
        for i in 0..n {
            self.xbuf[i] = self.q[i];
            self.xbuf[n + i] = self.vh[i] + 0.5 * self.h * self.a[i];
        }
    }
}

impl Integrator for CentralDifference {
    fn name(&self) -> &'static str {
        "central"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        let n = self.n;
        self.q.copy_from_slice(&x0[..n]);
        self.v.copy_from_slice(&x0[n..]);
        sys.accel(t0, &self.q, &self.v, &mut self.a);
        for i in 0..n {
            self.vh[i] = self.v[i] - 0.5 * self.h * self.a[i];
            self.a_prev[i] = self.a[i];
        }
        self.t0 = t0;
        self.k = 0;
        self.watch = Some(SwitchWatch::new(sys, t0, x0));
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let (n, h) = (self.n, self.h);
        let k_out = ((t_out - self.t0) / h).round() as u64;
        if ((t_out - self.t0) / h - k_out as f64).abs() > 1e-6 {
            return Err(SimError::Invalid(format!(
                "central difference needs output times on its step grid (t = {t_out} s, dt = {h} s); make the output interval a multiple of --dt"
            )));
        }
        while self.k < k_out {
            let t = self.t0 + self.k as f64 * h;
            for i in 0..n {
                self.v[i] = self.vh[i] + 0.5 * h * self.a_prev[i];
            }
            sys.accel(t, &self.q, &self.v, &mut self.a);
            for i in 0..n {
                self.vh[i] += h * self.a[i];
                self.q[i] += h * self.vh[i];
                self.a_prev[i] = self.a[i];
            }
            self.k += 1;
            self.stats.steps += 1;
            if let Some(w) = self.watch.as_mut().filter(|w| !w.old.is_empty()) {
                for i in 0..n {
                    self.xbuf[i] = self.q[i];
                    self.xbuf[n + i] = self.vh[i];
                }
                w.check(sys, t, self.t0 + self.k as f64 * h, &self.xbuf, events);
            }
        }
        let t = self.t0 + self.k as f64 * h;
        self.state(sys, t);
        if !finite(&self.xbuf) {
            return Err(SimError::Diverged(t));
        }
        x.copy_from_slice(&self.xbuf);
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4)

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer, Nørsett & Wanner, contd5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Tolerances and limits of [`DormandPrince`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (state units: m, m/s).
    pub atol: f64,
    /// Largest step, s (`f64::INFINITY` for none).
    pub max_step: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            rtol: 1e-6,
            atol: 1e-9,
            max_step: f64::INFINITY,
        }
    }
}

/// Adaptive Dormand–Prince 5(4) (FSAL, local extrapolation) with its fourth-order dense output;
/// kinks of the nonlinear laws are located as events (root of the switching function on the
/// dense output) and the integration restarts at each, so no step straddles a kink.
pub struct DormandPrince {
    tol: Tolerance,
    t: f64,
    h: f64,
    x: Vec<f64>,
    xn: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    cont: [Vec<f64>; 5],
    t_old: f64,
    h_old: f64,
    fresh: bool,
    g_old: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    x_ev: Vec<f64>,
    breakpoints: Vec<f64>,
    next_bp: usize,
    stats: Stats,
}

impl DormandPrince {
    /// Times the integration must land on and restart from (input corners: the start and end of
    /// a bump or pulse, a step). Sorted.
    pub fn set_breakpoints(&mut self, times: Vec<f64>) {
        self.breakpoints = times;
        self.next_bp = 0;
    }

    /// For a state of length `len`.
    pub fn new(tol: Tolerance, len: usize) -> Self {
        DormandPrince {
            tol,
            t: 0.0,
            h: 0.0,
            x: vec![0.0; len],
            xn: vec![0.0; len],
            k: std::array::from_fn(|_| vec![0.0; len]),
            tmp: vec![0.0; len],
            cont: std::array::from_fn(|_| vec![0.0; len]),
            t_old: 0.0,
            h_old: 0.0,
            fresh: true,
            g_old: Vec::new(),
            g_new: Vec::new(),
            g_tmp: Vec::new(),
            x_ev: vec![0.0; len],
            breakpoints: Vec::new(),
            next_bp: 0,
            stats: Stats::default(),
        }
    }

    fn initial_step(&mut self, sys: &mut System) -> f64 {
        // Hairer's estimate.
        let len = self.x.len();
        let sc = |x: f64| self.tol.atol + self.tol.rtol * x.abs();
        let d0 = (self.x.iter().map(|x| (x / sc(*x)).powi(2)).sum::<f64>() / len as f64).sqrt();
        let d1 = (self
            .x
            .iter()
            .zip(&self.k[0])
            .map(|(x, f)| (f / sc(*x)).powi(2))
            .sum::<f64>()
            / len as f64)
            .sqrt();
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        for i in 0..len {
            self.tmp[i] = self.x[i] + h0 * self.k[0][i];
        }
        let t = self.t;
        sys.rhs(t + h0, &self.tmp, &mut self.k[1]);
        let d2 = (self
            .x
            .iter()
            .zip(self.k[1].iter().zip(&self.k[0]))
            .map(|(x, (f1, f0))| ((f1 - f0) / sc(*x)).powi(2))
            .sum::<f64>()
            / len as f64)
            .sqrt()
            / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(0.2)
        };
        (100.0 * h0).min(h1).min(self.tol.max_step)
    }

    /// Try one step of size `h` from (t, x): stages, new state in `xn`, error norm.
    fn attempt(&mut self, sys: &mut System, h: f64) -> f64 {
        let len = self.x.len();
        let t = self.t;
        let x = &self.x;
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let tmp = &mut self.tmp;
        for i in 0..len {
            tmp[i] = x[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, tmp, k2);
        for i in 0..len {
            tmp[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, tmp, k3);
        for i in 0..len {
            tmp[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, tmp, k4);
        for i in 0..len {
            tmp[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, tmp, k5);
        for i in 0..len {
            tmp[i] =
                x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs(t + h, tmp, k6);
        let xn = &mut self.xn;
        for i in 0..len {
            xn[i] =
                x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        sys.rhs(t + h, xn, k7);
        let mut err = 0.0;
        for i in 0..len {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = self.tol.atol + self.tol.rtol * x[i].abs().max(xn[i].abs());
            err += (e / sc).powi(2);
        }
        (err / len as f64).sqrt()
    }

    fn prepare_dense(&mut self, h: f64) {
        let len = self.x.len();
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let [c1, c2, c3, c4, c5] = &mut self.cont;
        for i in 0..len {
            let dy = self.xn[i] - self.x[i];
            let bspl = h * k1[i] - dy;
            c1[i] = self.x[i];
            c2[i] = dy;
            c3[i] = bspl;
            c4[i] = dy - h * k7[i] - bspl;
            c5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        self.t_old = self.t;
        self.h_old = h;
    }

    /// Root of switching function `k` in (t, t1], where it goes from `ga` to `gb`: the Illinois
    /// method on the dense output of the step just taken (`prepare_dense` must have run).
    fn locate_root(&mut self, sys: &mut System, k: usize, t1: f64, ga: f64, gb: f64) -> f64 {
        let (mut ta, mut tb, mut fa, mut fb) = (self.t, t1, ga, gb);
        let mut side = 0;
        let mut xe = std::mem::take(&mut self.x_ev);
        for _ in 0..100 {
            let mut tr = (ta * fb - tb * fa) / (fb - fa);
            if !(tr > ta && tr < tb) {
                tr = 0.5 * (ta + tb);
            }
            self.dense(tr, &mut xe);
            sys.switches(tr, &xe, &mut self.g_tmp);
            let fr = self.g_tmp[k];
            if (fr < 0.0) == (fa < 0.0) {
                ta = tr;
                fa = fr;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                tb = tr;
                fb = fr;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
            if tb - ta <= 4e-15 * tb.abs().max(1.0) {
                break;
            }
        }
        self.x_ev = xe;
        tb
    }

    /// Dense output of the last accepted step at `t`.
    fn dense(&self, t: f64, out: &mut [f64]) {
        let th = (t - self.t_old) / self.h_old;
        let th1 = 1.0 - th;
        let [c1, c2, c3, c4, c5] = &self.cont;
        for i in 0..out.len() {
            out[i] = c1[i] + th * (c2[i] + th1 * (c3[i] + th * (c4[i] + th1 * c5[i])));
        }
    }
}

impl Integrator for DormandPrince {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn start(&mut self, sys: &mut System, t0: f64, x0: &[f64]) {
        self.x.copy_from_slice(x0);
        self.t = t0;
        self.t_old = t0;
        self.h_old = 0.0;
        let m = sys.n_switches();
        self.g_old = vec![0.0; m];
        self.g_new = vec![0.0; m];
        self.g_tmp = vec![0.0; m];
        if m > 0 {
            sys.switches(t0, x0, &mut self.g_old);
        }
        sys.rhs(t0, x0, &mut self.k[0]);
        self.fresh = false;
        self.h = self.initial_step(sys);
        // Dense output of a zero-length step: constant.
        for c in &mut self.cont[1..] {
            c.fill(0.0);
        }
        self.cont[0].copy_from_slice(x0);
        self.h_old = 1.0;
    }

    fn advance_to(
        &mut self,
        sys: &mut System,
        t_out: f64,
        x: &mut [f64],
        events: &mut Vec<Event>,
    ) -> Result<(), SimError> {
        let m = self.g_old.len();
        // While re-stepping onto a kink: the step size to resume with afterwards.
        let mut landing: Option<f64> = None;
        let mut stalled = 0u32;
        while self.t < t_out {
            if self.fresh {
                let t = self.t;
                sys.rhs(t, &self.x, &mut self.k[0]);
                self.fresh = false;
            }
            while self.next_bp < self.breakpoints.len()
                && self.breakpoints[self.next_bp] <= self.t * (1.0 + 1e-15)
            {
                self.next_bp += 1;
            }
            let mut h = self.h.min(self.tol.max_step);
            let h_proposed = h;
            let bp = self.breakpoints.get(self.next_bp).copied();
            let to_bp = bp.filter(|b| self.t + h >= *b).map(|b| b - self.t);
            if let Some(d) = to_bp {
                h = d;
            }
            let hmin = 1e-14 * self.t.abs().max(1.0);
            if h < hmin {
                return Err(SimError::StepUnderflow { t: self.t, h });
            }
            let err = self.attempt(sys, h);
            if !err.is_finite() || err > 1.0 {
                self.stats.rejected += 1;
                let fac = if err.is_finite() {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 1.0)
                } else {
                    0.2
                };
                self.h = h * fac;
                landing = None;
                continue;
            }
            // Accepted (tentatively): look for kinks in (t, t + h].
            let t1 = self.t + h;
            let mut first: Option<(f64, usize, bool)> = None;
            if m > 0 {
                sys.switches(t1, &self.xn, &mut self.g_new);
                let changed = (0..m).any(|k| (self.g_old[k] < 0.0) != (self.g_new[k] < 0.0));
                if changed {
                    self.prepare_dense(h);
                    for k in 0..m {
                        let (ga, gb) = (self.g_old[k], self.g_new[k]);
                        if (ga < 0.0) == (gb < 0.0) {
                            continue;
                        }
                        let root = self.locate_root(sys, k, t1, ga, gb);
                        if first.is_none_or(|f| root < f.0) {
                            first = Some((root, k, gb >= 0.0));
                        }
                    }
                }
            }
            match first {
                Some((root, _, _))
                    if landing.is_none()
                        && root - self.t > 1e-9 * h
                        && root - self.t > 1e3 * hmin =>
                {
                    // Redo the step to end just past the kink, so the step itself is smooth.
                    self.h = (root - self.t) * (1.0 + 1e-9) + 1e-15;
                    landing = Some(h);
                    continue;
                }
                Some((root, k, rising)) => {
                    // Accept up to the root (on the dense output) and restart from there.
                    let mut xe = std::mem::take(&mut self.x_ev);
                    self.dense(root, &mut xe);
                    let passes_output = root >= t_out && self.t < t_out;
                    if passes_output {
                        self.dense(t_out, x);
                    }
                    self.x.copy_from_slice(&xe);
                    self.x_ev = xe;
                    let (element, kind) = sys.switch_meaning(k, rising);
                    events.push(Event {
                        time: root,
                        element,
                        kind,
                    });
                    let t_prev = self.t;
                    self.t = root;
                    self.stats.steps += 1;
                    sys.switches(root, &self.x, &mut self.g_old);
                    // The crossed function is ~0 at the root: put it on its new side.
                    let tiny = f64::MIN_POSITIVE;
                    self.g_old[k] = if rising { tiny } else { -tiny };
                    self.fresh = true;
                    // Resume with the step size from before the landing (a tiny landing step
                    // must not shrink the next ones).
                    let natural = landing.unwrap_or(h).max(h);
                    self.h = natural.min(self.tol.max_step);
                    landing = None;
                    if root - t_prev <= 1e-12 * natural {
                        stalled += 1;
                        if stalled > 1000 {
                            return Err(SimError::Invalid(format!(
                                "{kind} of element {element} chatters at t = {root:.9} s (events without progress); the contact is grazing — add a little damping or use a fixed-step method"
                            )));
                        }
                    } else {
                        stalled = 0;
                    }
                    if passes_output {
                        return if finite(x) {
                            Ok(())
                        } else {
                            Err(SimError::Diverged(root))
                        };
                    }
                    continue;
                }
                None => {}
            }
            // Plain acceptance.
            self.prepare_dense(h);
            std::mem::swap(&mut self.x, &mut self.xn);
            self.t = t1;
            if let (Some(_), Some(b)) = (to_bp, bp) {
                // Landed on an input corner: restart there (the right-hand side may jump).
                self.t = b;
                self.next_bp += 1;
                self.fresh = true;
            }
            let [k1, .., k7] = &mut self.k;
            std::mem::swap(k1, k7);
            std::mem::swap(&mut self.g_old, &mut self.g_new);
            self.stats.steps += 1;
            let fac = (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
            self.h = if to_bp.is_some() {
                // The step was only cut short to land on the corner.
                h_proposed
            } else {
                (h * fac).min(self.tol.max_step)
            };
            landing = None;
            if !finite(&self.x) {
                return Err(SimError::Diverged(self.t));
            }
        }
        if self.t == t_out {
            x.copy_from_slice(&self.x);
        } else {
            self.dense(t_out, x);
        }
        Ok(())
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
