//! The simulation driver: start from the static equilibrium (or given initial conditions),
//! integrate with the chosen method, evaluate the requested channels at the output rate, and
//! summarise each channel (min, max, mean, RMS, peak-to-peak, overshoot, settling time).
//!
//! Channel values follow the frequency-domain convention: every channel is the **deviation from
//! the static equilibrium** (so a linear simulation compares directly with the FRF), except
//! `ELEMENT.load`, the total element force (static load included, N, compression positive).
//! Element forces of nonlinear elements come from their law, not from the linearisation.

mod modal;
pub(crate) mod probes;
mod record;

use serde::Serialize;

use super::inputs::Inputs;
use super::integrators::{
    central_limit, rk4_limit, CentralDifference, DormandPrince, Event, Exact, Integrator, Newmark,
    Rk4, SimError, Stats, Tolerance,
};
use super::system::System;
use crate::model::state_space::StateSpace;
use crate::model::{element_matrices, Element, Model};
use probes::{probes, state_rows, Probe};

pub use probes::channel_names;
pub use record::{channel_stats, ChannelStats};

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
    /// Implicit Newmark average acceleration on the sparse pencil (linear models; `auto` for
    /// large sparse ones).
    Newmark,
}

impl Method {
    /// Name as on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Rk4 => "rk4",
            Method::Dopri5(_) => "dopri5",
            Method::Central => "central",
            Method::Newmark => "newmark",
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

/// The largest stable step of an explicit method for this model: from the linearisation about
/// the static equilibrium with every bump and rebound stop engaged.
pub fn stability_limit(model: &Model, method: &Method) -> Option<f64> {
    let limit_fn: fn(&faer::Mat<f64>) -> f64 = match method {
        Method::Rk4 => rk4_limit,
        Method::Central => central_limit,
        _ => return None,
    };
    let ss = if has_stops(model) {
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
        StateSpace::with_matrices(model, &mats.stiffness, &mats.damping)
    } else {
        StateSpace::from_model(model)
    }
    .ok()?;
    Some(limit_fn(&ss.a))
}

fn has_stops(model: &Model) -> bool {
    model
        .elements
        .iter()
        .any(|e| e.law.bump_stop.is_some() || e.law.rebound_stop.is_some())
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

/// The durations and steps of `spec` are usable by its method.
fn check_times(spec: &SimSpec) -> Result<(), SimError> {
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
    Ok(())
}

/// The integrator of `spec.method` (`exact`: the one already built, for the dense step).
fn integrator(
    spec: &SimSpec,
    sys: &System,
    exact: Option<Exact>,
    newmark: Option<Newmark>,
    n: usize,
) -> Box<dyn Integrator> {
    let len = sys.n_states();
    match spec.method {
        Method::Newmark => Box::new(newmark.expect("built by the caller")),
        Method::Exact => Box::new(exact.expect("built by the caller")),
        Method::Rk4 => Box::new(Rk4::new(spec.dt, len)),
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
            let mut dp = DormandPrince::new(tol, len);
            dp.set_breakpoints(corners);
            Box::new(dp)
        }
    }
}

/// Run a simulation, calling `progress(fraction)` now and then (every ~1 % of the run).
pub fn simulate(
    model: &Model,
    inputs: &Inputs,
    spec: &SimSpec,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    check_times(spec)?;
    let n = model.n_dofs();
    let mut sys = System::first_order(model, inputs).map_err(SimError::Invalid)?;
    if let (Method::Central, Some(names)) = (&spec.method, sys.internal_states()) {
        return Err(SimError::Invalid(format!(
            "the central method steps displacements and velocities only and does not handle the internal states of the Maxwell elements ({names}); use the exact, rk4 or dopri5 method"
        )));
    }
    let len = sys.n_states();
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
    let qs: Vec<f64> = match model.equilibrium() {
        Some(eq) => eq.displacement.clone(),
        None => vec![0.0; n],
    };
    // The Maxwell springs start relaxed (they carry no static force) unless given.
    let x0 = match &spec.initial {
        Some(x) if x.len() == len => x.clone(),
        Some(x) if x.len() == 2 * n => {
            let mut x = x.clone();
            x.resize(len, 0.0);
            x
        }
        Some(x) => {
            return Err(SimError::Invalid(format!(
            "the initial state has {} values; the model needs {} (displacements then velocities{})",
            x.len(),
            2 * n,
            if len > 2 * n {
                format!(
                    ", optionally then the {} Maxwell spring compressions",
                    len - 2 * n
                )
            } else {
                String::new()
            }
        )))
        }
        None => {
            let mut x = vec![0.0; len];
            x[..n].copy_from_slice(&qs);
            x
        }
    };
    let (probes, units) = probes(model, &spec.outputs, &qs)?;
    let samples = (spec.duration / spec.output_dt + 1e-9).floor() + 1.0;
    let values_kept = samples * (probes.len() + 1) as f64;
    if values_kept > MAX_VALUES {
        return Err(SimError::TooManyValues {
            channels: probes.len(),
            samples,
            values: values_kept,
        });
    }
    let mut exact = match spec.method {
        Method::Exact => Some(Exact::new(&sys, spec.dt, &nonlinear)?),
        _ => None,
    };
    if let Some(e) = exact.take_if(|e| e.modal_form().is_some()) {
        match state_rows(&probes, n, len) {
            Some(rows) => {
                return modal::simulate_modal(
                    &mut sys, e, spec, &rows, units, &x0, stability, progress,
                )
            }
            None => exact = Some(e),
        }
    }
    let newmark = match spec.method {
        Method::Newmark => Some(Newmark::new(model, &sys, spec.dt)?),
        _ => None,
    };
    let mut integ = integrator(spec, &sys, exact, newmark, n);

    let needs_road = probes.iter().any(|p| match p {
        Probe::Linear { w, wd, .. } => !w.is_empty() || !wd.is_empty(),
        Probe::Force { .. } => true,
        Probe::State { .. } | Probe::Internal { .. } => false,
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
            let (q, rest) = x.split_at(n);
            let (v, s) = rest.split_at(n);
            sys.accel_with(t, q, v, s, &mut acc);
        }
        if needs_road {
            let (w, wd) = sys.road(t);
            w_buf.copy_from_slice(w);
            wd_buf.copy_from_slice(wd);
        }
        let (w, wd) = (&w_buf, &wd_buf);
        for (p, out) in probes.iter().zip(values.iter_mut()) {
            let y = p.value(model, &x, &acc, w, wd);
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
