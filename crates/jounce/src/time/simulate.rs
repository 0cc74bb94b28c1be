//! The simulation driver: start from the static equilibrium (or given initial conditions),
//! integrate with the chosen method, evaluate the requested channels at the output rate, and
//! summarise each channel (min, max, mean, RMS, peak-to-peak, overshoot, settling time).
//!
//! Channel values follow the frequency-domain convention: every channel is the **deviation from
//! the static equilibrium** (so a linear simulation compares directly with the FRF), except
//! `ELEMENT.load`, the total element force (static load included, N, compression positive).
//! Element forces of nonlinear elements come from their law, not from the linearisation.

use serde::Serialize;

use super::inputs::Inputs;
use super::integrators::{
    central_limit, rk4_limit, CentralDifference, DormandPrince, Event, Exact, Integrator, Rk4,
    SimError, Stats, Tolerance,
};
use super::system::{sparse, System};
use crate::model::state_space::StateSpace;
use crate::model::{element_matrices, Element, Model, Quantity};

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Exact discretisation (linear models only), first-order hold on the inputs.
    Exact,
    /// Fixed-step classical Runge–Kutta 4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with dense output and event location.
    Dopri5(Tolerance),
    /// Explicit central difference.
    Central,
}

impl Method {
    /// Name as on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Rk4 => "rk4",
            Method::Dopri5(_) => "dopri5",
            Method::Central => "central",
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimSpec {
    /// Simulated time, s.
    pub duration: f64,
    /// Integration step of the fixed-step methods (and of the exact discretisation), s.
    pub dt: f64,
    /// Output interval, s (a multiple of `dt` for the fixed-step methods).
    pub output_dt: f64,
    /// Method.
    pub method: Method,
    /// Channels to record (model channel names, or `ELEMENT.load`).
    pub outputs: Vec<String>,
    /// Initial state `[q; q̇]` in file coordinates (None: the static equilibrium at rest).
    pub initial: Option<Vec<f64>>,
    /// Band for the settling time, as a fraction of the change (default 0.02 = 2 %).
    pub settling_band: f64,
}

/// Summary of one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelStats {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Root mean square (about zero, i.e. about the static equilibrium).
    pub rms: f64,
    /// max − min.
    pub peak_to_peak: f64,
    /// Value at the end.
    pub final_value: f64,
    /// Time of the largest |value|, s.
    pub peak_time: f64,
    /// Overshoot beyond the final value as a percentage of the change from the initial value
    /// (None when the channel returns to its initial value, e.g. after a bump, or has not
    /// settled by the end of the run).
    pub overshoot_percent: Option<f64>,
    /// Last time the channel is outside the settling band around its final value, s (the band is
    /// `settling_band` × the change, or × the peak excursion when there is no net change); None
    /// if it is still outside the band in the last 5 % of the run (not settled).
    pub settling_time: Option<f64>,
}

/// A recorded simulation.
#[derive(Debug, Clone, Serialize)]
pub struct SimResult {
    /// Output times, s.
    pub time: Vec<f64>,
    /// Channel names in order.
    pub names: Vec<String>,
    /// Channel units.
    pub units: Vec<String>,
    /// `values[c][k]`: channel c at time k.
    pub values: Vec<Vec<f64>>,
    /// Per-channel summaries.
    pub stats: Vec<ChannelStats>,
    /// Located kinks (lift-off, stop contact, …).
    pub events: Vec<Event>,
    /// Step counts.
    pub integrator: Stats,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Stability limit of the explicit method used (s), if it has one.
    pub stability_limit: Option<f64>,
    /// Method name.
    pub method: &'static str,
}

#[derive(Debug, Clone)]
enum Probe {
    /// `x[index] + offset` (a DOF displacement or velocity).
    State { index: usize, offset: f64 },
    /// `c0 + Σ q·(q) + qd·(v) + qdd·(a) + w·(w) + wd·(ẇ)`, sparse.
    Linear {
        c0: f64,
        q: Vec<(usize, f64)>,
        qd: Vec<(usize, f64)>,
        qdd: Vec<(usize, f64)>,
        w: Vec<(usize, f64)>,
        wd: Vec<(usize, f64)>,
    },
    /// Force of element `e` from its law, minus `offset`.
    Force { e: usize, offset: f64 },
}

/// Channel names a simulation can record: the model's channels plus `ELEMENT.load`.
pub fn channel_names(model: &Model) -> Vec<String> {
    let mut v: Vec<String> = model.channels.iter().map(|c| c.name.clone()).collect();
    v.extend(model.elements.iter().map(|e| format!("{}.load", e.name)));
    v
}

fn probes(
    model: &Model,
    names: &[String],
    qs: &[f64],
) -> Result<(Vec<Probe>, Vec<String>), SimError> {
    let mut out = Vec::new();
    let mut units = Vec::new();
    for name in names {
        if let Some(e) = name
            .strip_suffix(".load")
            .and_then(|b| model.element_index(b))
        {
            out.push(Probe::Force { e, offset: 0.0 });
            units.push("N".to_string());
            continue;
        }
        let Some(ch) = model.channel(name) else {
            return Err(SimError::Invalid(format!(
                "no channel `{name}`; list them with `jounce channels MODEL` (plus ELEMENT.load for total element forces)"
            )));
        };
        units.push(ch.unit.to_string());
        if ch.quantity == Quantity::Force {
            let e = model
                .element_index(name.strip_suffix(".force").unwrap_or(name))
                .ok_or_else(|| SimError::Invalid(format!("channel `{name}` names no element")))?;
            out.push(Probe::Force {
                e,
                offset: model.elements[e].static_force,
            });
            continue;
        }
        let f = &ch.form;
        let c0 = -f.q.iter().zip(qs).map(|(a, b)| a * b).sum::<f64>();
        let n = f.q.len();
        let (sq, sqd) = (sparse(&f.q), sparse(&f.qd));
        let rest_zero = f.qdd.iter().chain(&f.w).chain(&f.wd).all(|v| *v == 0.0);
        if rest_zero {
            match (sq.as_slice(), sqd.as_slice()) {
                ([(i, a)], []) if *a == 1.0 => {
                    out.push(Probe::State {
                        index: *i,
                        offset: c0,
                    });
                    continue;
                }
                ([], [(i, a)]) if *a == 1.0 => {
                    out.push(Probe::State {
                        index: n + i,
                        offset: 0.0,
                    });
                    continue;
                }
                _ => {}
            }
        }
        out.push(Probe::Linear {
            c0,
            q: sq,
            qd: sqd,
            qdd: sparse(&f.qdd),
            w: sparse(&f.w),
            wd: sparse(&f.wd),
        });
    }
    Ok((out, units))
}

/// The largest stable step of an explicit method for this model: from the linearisation about
/// the static equilibrium with every bump and rebound stop engaged.
pub fn stability_limit(model: &Model, method: &Method) -> Option<f64> {
    let limit_fn: fn(&faer::Mat<f64>) -> f64 = match method {
        Method::Rk4 => rk4_limit,
        Method::Central => central_limit,
        _ => return None,
    };
    let mut m = model.clone();
    if has_stops(model) {
        let stops = |e: &Element| -> f64 {
            [e.law.bump_stop, e.law.rebound_stop]
                .into_iter()
                .flatten()
                .map(|s| s.stiffness)
                .sum()
        };
        let mats = element_matrices(
            model
                .elements
                .iter()
                .map(|e| (e, e.stiffness + stops(e), e.damping)),
            model.n_dofs(),
            model.contacts.len(),
        );
        m.stiffness = mats.stiffness;
        m.damping = mats.damping;
    }
    let ss = StateSpace::from_model(&m).ok()?;
    Some(limit_fn(&ss.a))
}

fn has_stops(model: &Model) -> bool {
    model
        .elements
        .iter()
        .any(|e| e.law.bump_stop.is_some() || e.law.rebound_stop.is_some())
}

/// Min, max, sum and sum of squares in one pass.
#[inline(always)]
fn moments_generic(y: &[f64]) -> (f64, f64, f64, f64) {
    // Eight independent accumulators: the sums are latency-bound otherwise. (`if` rather than
    // `f64::min`: the comparison form vectorises; the values are finite here or the run has
    // been refused as diverged.)
    const L: usize = 8;
    let (mut mn, mut mx, mut su, mut sq2) = (
        [f64::INFINITY; L],
        [f64::NEG_INFINITY; L],
        [0.0; L],
        [0.0; L],
    );
    let mut chunks = y.chunks_exact(L);
    for c in &mut chunks {
        for l in 0..L {
            mn[l] = if c[l] < mn[l] { c[l] } else { mn[l] };
            mx[l] = if c[l] > mx[l] { c[l] } else { mx[l] };
            su[l] += c[l];
            sq2[l] += c[l] * c[l];
        }
    }
    for (l, v) in chunks.remainder().iter().enumerate() {
        mn[l] = mn[l].min(*v);
        mx[l] = mx[l].max(*v);
        su[l] += v;
        sq2[l] += v * v;
    }
    (
        mn.iter().copied().fold(f64::INFINITY, f64::min),
        mx.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        su.iter().sum(),
        sq2.iter().sum(),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn moments_avx2(y: &[f64]) -> (f64, f64, f64, f64) {
    use std::arch::x86_64::*;
    let n8 = y.len() / 8 * 8;
    let p = y.as_ptr();
    let (mut mn0, mut mn1) = (_mm256_set1_pd(f64::INFINITY), _mm256_set1_pd(f64::INFINITY));
    let (mut mx0, mut mx1) = (
        _mm256_set1_pd(f64::NEG_INFINITY),
        _mm256_set1_pd(f64::NEG_INFINITY),
    );
    let (mut s0, mut s1, mut q0, mut q1) = (
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
        _mm256_setzero_pd(),
    );
    let mut i = 0;
    while i < n8 {
        let a = _mm256_loadu_pd(p.add(i));
        let b = _mm256_loadu_pd(p.add(i + 4));
        mn0 = _mm256_min_pd(mn0, a);
        mn1 = _mm256_min_pd(mn1, b);
        mx0 = _mm256_max_pd(mx0, a);
        mx1 = _mm256_max_pd(mx1, b);
        s0 = _mm256_add_pd(s0, a);
        s1 = _mm256_add_pd(s1, b);
        q0 = _mm256_fmadd_pd(a, a, q0);
        q1 = _mm256_fmadd_pd(b, b, q1);
        i += 8;
    }
    let lanes = |v: __m256d| -> [f64; 4] { std::mem::transmute(v) };
    let (mut mn, mut mx, mut su, mut sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
    for l in 0..4 {
        mn = mn.min(lanes(mn0)[l]).min(lanes(mn1)[l]);
        mx = mx.max(lanes(mx0)[l]).max(lanes(mx1)[l]);
        su += lanes(s0)[l] + lanes(s1)[l];
        sq += lanes(q0)[l] + lanes(q1)[l];
    }
    for v in &y[n8..] {
        mn = mn.min(*v);
        mx = mx.max(*v);
        su += v;
        sq += v * v;
    }
    (mn, mx, su, sq)
}

fn moments(y: &[f64]) -> (f64, f64, f64, f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::linalg::simd::has_avx2_fma() {
            // SAFETY: the CPU has AVX2 and FMA (checked at run time).
            return unsafe { moments_avx2(y) };
        }
    }
    moments_generic(y)
}

/// Summary statistics of a sampled channel.
pub fn channel_stats(time: &[f64], y: &[f64], band: f64) -> ChannelStats {
    let n = y.len().max(1) as f64;
    let (min, max, sum, sq) = moments(y);
    let peak = max.abs().max(min.abs());
    let peak_time = time
        .iter()
        .zip(y)
        .find(|(_, v)| v.abs() == peak)
        .map_or(0.0, |(t, _)| *t);
    let y0 = y.first().copied().unwrap_or(0.0);
    let yf = y.last().copied().unwrap_or(0.0);
    let change = yf - y0;
    let excursion = (max - yf).max(yf - min);
    let net = change.abs() > 1e-6 * excursion.max(f64::MIN_POSITIVE);
    let width = band * if net { change.abs() } else { excursion };
    let t_first = time.first().copied().unwrap_or(0.0);
    let t_last = time.last().copied().unwrap_or(0.0);
    let last_out = time
        .iter()
        .zip(y)
        .rev()
        .find(|(_, v)| (*v - yf).abs() > width)
        .map_or(t_first, |(t, _)| *t);
    let settled = last_out <= t_last - 0.05 * (t_last - t_first);
    let settling_time = settled.then_some(last_out);
    let overshoot_percent = (net && settled).then(|| {
        let beyond = if change > 0.0 { max - yf } else { yf - min };
        100.0 * beyond.max(0.0) / change.abs()
    });
    ChannelStats {
        min,
        max,
        mean: sum / n,
        rms: (sq / n).sqrt(),
        peak_to_peak: max - min,
        final_value: yf,
        peak_time,
        overshoot_percent,
        settling_time,
    }
}

/// Output rows `(c0, c)` with `y = c0 + c·x` over the state `x = [q; q̇]`, if every probe is
/// linear in the state alone (no accelerations, road values or element laws).
fn state_rows(probes: &[Probe], n: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    probes
        .iter()
        .map(|p| match p {
            Probe::State { index, offset } => {
                let mut c = vec![0.0; 2 * n];
                c[*index] = 1.0;
                Some((*offset, c))
            }
            Probe::Linear {
                c0,
                q,
                qd,
                qdd,
                w,
                wd,
            } if qdd.is_empty() && w.is_empty() && wd.is_empty() => {
                let mut c = vec![0.0; 2 * n];
                for &(i, a) in q {
                    c[i] += a;
                }
                for &(i, a) in qd {
                    c[n + i] += a;
                }
                Some((*c0, c))
            }
            _ => None,
        })
        .collect()
}

/// Recorded samples per block of the modal fast path (fewer when each sample spans many steps:
/// a block holds at most `MODAL_STEPS` steps of inputs, unless one sample needs more).
const MODAL_BLOCK: usize = 512;
const MODAL_STEPS: usize = 1 << 16;

/// The exact method in real modal coordinates ([`ModalForm`](super::modal_exact::ModalForm))
/// for outputs linear in the state: the inputs of a block of steps are sampled first, the
/// block-diagonal recurrence runs over them, and the recorded modal states become the outputs
/// by one product with `C·T`. Same results as the dense step to rounding (tested).
#[allow(clippy::too_many_arguments)]
fn simulate_modal(
    sys: &mut System,
    mut exact: Exact,
    spec: &SimSpec,
    rows: &[(f64, Vec<f64>)],
    units: Vec<String>,
    x0: &[f64],
    stability: Option<f64>,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    let every = (spec.output_dt / spec.dt).round().max(1.0) as usize;
    let samples = (spec.duration / spec.output_dt + 1e-9).floor() as usize + 1;
    let m = exact.n_inputs();
    let form = exact.modal_form().expect("checked by the caller").clone();
    let sp = form.len();
    let np = rows.len();
    // Outputs = (recorded modal states, one row per sample) · (C·T)ᵀ, a small matrix product.
    let ct = faer::Mat::<f64>::from_fn(sp, np, {
        let r: Vec<Vec<f64>> = rows.iter().map(|(_, c)| form.output_row(c)).collect();
        move |j, p| r[p][j]
    });
    let mut z = vec![0.0; sp];
    form.to_modal(x0, &mut z);
    let mut time = Vec::with_capacity(samples);
    let mut values: Vec<Vec<f64>> = (0..np).map(|_| Vec::with_capacity(samples)).collect();
    // Sample 0: the initial state.
    for (p, ((c0, _), v)) in rows.iter().zip(values.iter_mut()).enumerate() {
        v.push(c0 + (0..sp).map(|j| ct[(j, p)] * z[j]).sum::<f64>());
    }
    time.push(0.0);
    let block = (MODAL_STEPS / every).clamp(1, MODAL_BLOCK);
    let mut u = vec![0.0; (block * every + 1) * m];
    let mut zs = vec![0.0; sp * block];
    let mut y = faer::Mat::<f64>::zeros(block, np);
    exact.fill_inputs(sys, 0, &mut u[..m]);
    let mut done = 1;
    let mut step: u64 = 0;
    while done < samples {
        let nb = (samples - done).min(block);
        let steps = nb * every;
        // Row 0 holds the inputs at the block's start (the last row of the previous block).
        if m > 0 {
            if step > 0 {
                // Every block but the last is full, so its end row is the buffer's last.
                let last = u.len() - m;
                u.copy_within(last.., 0);
            }
            exact.fill_inputs(sys, step + 1, &mut u[m..(steps + 1) * m]);
        }
        form.run(&mut z, &u, steps, every, &mut zs);
        if !z.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged((done + nb - 1) as f64 * spec.output_dt));
        }
        let zb = faer::MatRef::from_row_major_slice(&zs[..nb * sp], nb, sp);
        faer::linalg::matmul::matmul(
            y.as_mut().subrows_mut(0, nb),
            faer::Accum::Replace,
            zb,
            ct.as_ref(),
            1.0,
            faer::Par::Seq,
        );
        for (p, ((c0, _), v)) in rows.iter().zip(values.iter_mut()).enumerate() {
            let col = y
                .col(p)
                .try_as_col_major()
                .expect("owned matrix")
                .as_slice();
            v.extend(col[..nb].iter().map(|x| x + c0));
        }
        time.extend((done..done + nb).map(|k| k as f64 * spec.output_dt));
        done += nb;
        step += steps as u64;
        progress(done as f64 / samples as f64);
    }
    let integrator = Stats {
        steps: step,
        rejected: 0,
    };
    Ok(SimResult {
        events: Vec::new(),
        integrator,
        evaluations: sys.evaluations(),
        stability_limit: stability,
        ..recorded(spec, time, values, units)
    })
}

/// A result with its channels' statistics; events, step counts and the stability limit are
/// the caller's.
fn recorded(
    spec: &SimSpec,
    time: Vec<f64>,
    values: Vec<Vec<f64>>,
    units: Vec<String>,
) -> SimResult {
    let stats = values
        .iter()
        .map(|v| channel_stats(&time, v, spec.settling_band))
        .collect();
    SimResult {
        time,
        names: spec.outputs.clone(),
        units,
        values,
        stats,
        events: Vec::new(),
        integrator: Stats::default(),
        evaluations: 0,
        stability_limit: None,
        method: spec.method.name(),
    }
}

/// Largest number of recorded values (samples × (channels + time)) a run may keep: 2.4 GB.
const MAX_VALUES: f64 = 3e8;

/// Run a simulation, calling `progress(fraction)` now and then (every ~1 % of the run).
pub fn simulate(
    model: &Model,
    inputs: &Inputs,
    spec: &SimSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    if !(spec.duration > 0.0 && spec.duration.is_finite()) {
        return Err(SimError::Invalid(format!(
            "the duration must be positive, got {} s",
            spec.duration
        )));
    }
    if !(spec.output_dt > 0.0 && spec.output_dt <= spec.duration) {
        return Err(SimError::Invalid(format!(
            "the output interval must be positive and at most the duration, got {} s",
            spec.output_dt
        )));
    }
    let fixed = !matches!(spec.method, Method::Dopri5(_));
    if fixed {
        if !(spec.dt > 0.0 && spec.dt <= spec.output_dt * (1.0 + 1e-12)) {
            return Err(SimError::Invalid(format!(
                "the step must be positive and at most the output interval ({} s), got {} s",
                spec.output_dt, spec.dt
            )));
        }
        let ratio = spec.output_dt / spec.dt;
        if (ratio - ratio.round()).abs() > 1e-6 {
            return Err(SimError::Invalid(format!(
                "the output interval ({} s) must be a multiple of the step ({} s)",
                spec.output_dt, spec.dt
            )));
        }
    }
    let n = model.n_dofs();
    let mut sys = System::new(model, inputs).map_err(SimError::Invalid)?;
    let nonlinear: Vec<String> = model
        .elements
        .iter()
        .filter(|e| !e.law.is_linear())
        .map(|e| e.name.clone())
        .collect();
    let stability = stability_limit(model, &spec.method);
    if let Some(limit) = stability {
        if spec.dt > limit {
            return Err(SimError::StepTooLarge {
                method: spec.method.name(),
                dt: spec.dt,
                limit,
                suggest: 0.5 * limit,
                stops: if has_stops(model) {
                    " with the stops engaged"
                } else {
                    ""
                },
            });
        }
    }
    let qs: Vec<f64> = match &model.equilibrium {
        Some(eq) => eq.displacement.clone(),
        None => vec![0.0; n],
    };
    let x0 = match &spec.initial {
        Some(x) if x.len() == 2 * n => x.clone(),
        Some(x) => {
            return Err(SimError::Invalid(format!(
            "the initial state has {} values; the model needs {} (displacements then velocities)",
            x.len(),
            2 * n
        )))
        }
        None => {
            let mut x = vec![0.0; 2 * n];
            x[..n].copy_from_slice(&qs);
            x
        }
    };
    let (probes, units) = probes(model, &spec.outputs, &qs)?;
    let samples = (spec.duration / spec.output_dt + 1e-9).floor() + 1.0;
    let values_kept = samples * (probes.len() + 1) as f64;
    if values_kept > MAX_VALUES {
        return Err(SimError::Invalid(format!(
            "recording {} channels at {} samples would keep {:.3e} values ({:.1} GB in memory); use a larger --output-dt or fewer --output channels",
            probes.len(),
            samples,
            values_kept,
            values_kept * 8.0 / 1e9
        )));
    }
    let mut exact = match spec.method {
        Method::Exact => Some(Exact::new(&sys, spec.dt, &nonlinear)?),
        _ => None,
    };
    if let Some(e) = exact.take_if(|e| e.modal_form().is_some()) {
        match state_rows(&probes, n) {
            Some(rows) => {
                return simulate_modal(&mut sys, e, spec, &rows, units, &x0, stability, progress)
            }
            None => exact = Some(e),
        }
    }
    let mut integ: Box<dyn Integrator> = match spec.method {
        Method::Exact => Box::new(exact.take().expect("built above")),
        Method::Rk4 => Box::new(Rk4::new(spec.dt, 2 * n)),
        Method::Central => Box::new(CentralDifference::new(spec.dt, n)),
        Method::Dopri5(tol) => {
            // An adaptive method sees the inputs only where it samples them: never step over a
            // bump or pulse (largest step = the inputs' shortest time scale unless given) and
            // land on every input corner.
            let (scale, corners) = sys.input_features(spec.duration);
            let mut tol = tol;
            if !tol.max_step.is_finite() && scale.is_finite() {
                tol.max_step = scale;
            }
            let mut dp = DormandPrince::new(tol, 2 * n);
            dp.set_breakpoints(corners);
            Box::new(dp)
        }
    };

    let needs_road = probes.iter().any(|p| match p {
        Probe::Linear { w, wd, .. } => !w.is_empty() || !wd.is_empty(),
        Probe::Force { .. } => true,
        Probe::State { .. } => false,
    });
    let nc = model.contacts.len();
    let (mut w_buf, mut wd_buf) = (vec![0.0; nc], vec![0.0; nc]);
    let needs_acc = probes
        .iter()
        .any(|p| matches!(p, Probe::Linear { qdd, .. } if !qdd.is_empty()));

    let steps = samples as usize - 1;
    let mut time = Vec::with_capacity(steps + 1);
    // (not `vec![Vec::with_capacity(..); n]`: cloning a Vec drops its capacity)
    let mut values: Vec<Vec<f64>> = (0..probes.len())
        .map(|_| Vec::with_capacity(steps + 1))
        .collect();
    let mut events = Vec::new();
    let mut x = x0.clone();
    let mut acc = vec![0.0; n];
    integ.start(&mut sys, 0.0, &x0);
    let every = (steps / 100).max(1);
    for k in 0..=steps {
        let t = k as f64 * spec.output_dt;
        if k > 0 {
            integ.advance_to(&mut sys, t, &mut x, &mut events)?;
        }
        if needs_acc {
            let (q, v) = x.split_at(n);
            sys.accel(t, q, v, &mut acc);
        }
        if needs_road {
            let (w, wd) = sys.road(t);
            w_buf.copy_from_slice(w);
            wd_buf.copy_from_slice(wd);
        }
        let (w, wd) = (&w_buf, &wd_buf);
        for (p, out) in probes.iter().zip(values.iter_mut()) {
            let y = match p {
                Probe::State { index, offset } => x[*index] + offset,
                Probe::Linear {
                    c0,
                    q,
                    qd,
                    qdd,
                    w: cw,
                    wd: cwd,
                } => {
                    let mut s = *c0;
                    for &(i, a) in q {
                        s += a * x[i];
                    }
                    for &(i, a) in qd {
                        s += a * x[n + i];
                    }
                    for &(i, a) in qdd {
                        s += a * acc[i];
                    }
                    for &(j, a) in cw {
                        s += a * w[j];
                    }
                    for &(j, a) in cwd {
                        s += a * wd[j];
                    }
                    s
                }
                Probe::Force { e, offset } => {
                    let el = &model.elements[*e];
                    let (q, v) = x.split_at(n);
                    el.law.force(el.compression(q, w), el.compression(v, wd)) - offset
                }
            };
            out.push(y);
        }
        time.push(t);
        if k % every == 0 {
            progress(k as f64 / steps.max(1) as f64);
        }
    }
    progress(1.0);
    Ok(SimResult {
        events,
        integrator: integ.stats(),
        evaluations: sys.evaluations(),
        stability_limit: stability,
        ..recorded(spec, time, values, units)
    })
}
