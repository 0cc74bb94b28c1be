//! Time-domain simulation of a model over a road and/or force inputs, with statistics, events and
//! comfort: one [`SimulateRequest`], one [`SimulateResult`].
//!
//! The request takes typed values; the text forms a front end reads (`sine:…`, `iso8608:C`,
//! `file:PATH`, `72km/h..108km/h`, `body:z=step:force=1kN`, `body.z=5cm`, `rk4`) parse with
//! [`FromStr`](std::str::FromStr). A `file:` road parses to [`RoadSpec::File`]: the front end reads the file and
//! hands the samples in as [`RoadSpec::Measured`] (the library does no file I/O).
//!
//! ```
//! use jounce::study::simulate::SimulateRequest;
//! let model = jounce::model::presets::load("quarter-car").unwrap().unwrap();
//! let mut req = SimulateRequest::new(0.5);
//! req.road = Some("bump:half-sine,height=5cm,length=0.5m,at=1m".parse().unwrap());
//! req.speed = Some("10m/s".parse().unwrap());
//! let r = req.run(&model, &mut |_| {}).unwrap();
//! assert_eq!(r.runs[0].record.time.len(), 501);
//! ```

mod result;
mod spec;

use crate::comfort::filter::WeightingFilter;
use crate::comfort::metrics::Accumulator;
use crate::comfort::weighting::Weighting;
use crate::error::{Error, Result};
use crate::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use crate::study::limits;
use crate::time::inputs::{ForceInput, Inputs, Profile, RoadInput};
use crate::time::integrators::Tolerance;
use crate::time::simulate::{channel_names, simulate, Method, SimResult, SimSpec};
use crate::Model;

pub use result::{ChannelComfort, NamedEvent, SimulateResult, SimulateRun};
use spec::{initial_state, unit_force};
pub use spec::{
    ForceSpec, InitialCondition, MeasuredProfile, MethodChoice, RoadSpec, SpeedSpec, SYNTH_DX,
};

/// ISO 2631-1 metrics of the recorded accelerations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ComfortOptions {
    /// One weighting for every channel; `None`: [`Weighting::for_axis`] per channel.
    pub weighting: Option<Weighting>,
    /// Start-up time left out of the metrics, s.
    pub skip: f64,
}

/// What to simulate: inputs, method, outputs and what to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateRequest {
    /// The road under the left track (and the right, unless [`Self::road_right`] is given or
    /// the road has its own right track).
    pub road: Option<RoadSpec>,
    /// The right track, when it differs from the left.
    pub road_right: Option<RoadSpec>,
    /// Factor on the right track.
    pub right_scale: Option<f64>,
    /// Speed (needed with a road).
    pub speed: Option<SpeedSpec>,
    /// Road distance of the leading contact at t = 0, m.
    pub start: f64,
    /// Seed of a synthesised road.
    pub seed: u64,
    /// Track relation of a synthesised road (default independent, as for `random` and road
    /// synthesis: the same road gives the same answer in both domains).
    pub tracks: TrackModel,
    /// Force inputs.
    pub forces: Vec<ForceSpec>,
    /// Simulated time, s.
    pub duration: f64,
    /// Integration method.
    pub method: MethodChoice,
    /// Step of the fixed-step methods (for dopri5 the output step), s.
    pub dt: f64,
    /// Output interval, s (`None`: `dt`).
    pub output_dt: Option<f64>,
    /// Relative tolerance of dopri5.
    pub rtol: f64,
    /// Absolute tolerance of dopri5 (m, m/s).
    pub atol: f64,
    /// Largest dopri5 step, s (`None`: the inputs' shortest time scale).
    pub max_step: Option<f64>,
    /// Channels to record (`None`… empty: every DOF); `ELEMENT.load` is the total force.
    pub outputs: Vec<String>,
    /// Initial conditions relative to the static equilibrium.
    pub initial: Vec<InitialCondition>,
    /// Settling band as a fraction of the change.
    pub settling_band: f64,
    /// Comfort metrics of the acceleration channels, if wanted.
    pub comfort: Option<ComfortOptions>,
}

/// Linear models with at least this many DOFs and sparse matrices (at most a quarter of the
/// entries of K, M, C non-zero) are simulated by `auto` with the implicit Newmark method: the
/// exact discretisation needs the exponential of the dense `2n × 2n` state matrix and a dense
/// step (`O(n³)` then `O(n²)` per step), Newmark one sparse LU then `O(non-zeros)` per step.
/// Newmark is second order: at a 1 ms step a 14 Hz mode's period is off by about 0.07 %
/// (`(ωh)²/12`); ask for `exact` to have the exact step whatever the size.
pub const NEWMARK_MIN_DOFS: usize = 300;

fn large_and_sparse(model: &Model) -> bool {
    let n = model.n_dofs();
    // Newmark steps q and q̇ only: Maxwell states stay with the exact method.
    if n < NEWMARK_MIN_DOFS || model.n_internal_states() > 0 {
        return false;
    }
    // The union pattern of K, M and C, from the sparse matrices (no dense n × n scan).
    let (k, m, c) = (
        model.stiffness_sparse(),
        model.mass_sparse(),
        model.damping_sparse(),
    );
    let mut rows = Vec::new();
    let mut nnz = 0usize;
    for j in 0..n {
        rows.clear();
        rows.extend(k.col(j).chain(m.col(j)).chain(c.col(j)).map(|(i, _)| i));
        rows.sort_unstable();
        rows.dedup();
        nnz += rows.len();
    }
    (nnz as f64) <= 0.25 * (n * n) as f64
}

impl SimulateRequest {
    /// A request for `duration` seconds with the defaults: no inputs, automatic method, 1 ms
    /// step, tolerances 1e-6 / 1e-9, every DOF recorded, 2 % settling band, independent tracks.
    pub fn new(duration: f64) -> Self {
        SimulateRequest {
            road: None,
            road_right: None,
            right_scale: None,
            speed: None,
            start: 0.0,
            seed: 1,
            tracks: TrackModel::Independent,
            forces: Vec::new(),
            duration,
            method: MethodChoice::Auto,
            dt: 1e-3,
            output_dt: None,
            rtol: 1e-6,
            atol: 1e-9,
            max_step: None,
            outputs: Vec::new(),
            initial: Vec::new(),
            settling_band: 0.02,
            comfort: None,
        }
    }

    /// Check every numeric field (finite, in range) and the size of the run (time steps,
    /// recorded samples, synthesised road) before any work, naming the field and the fix.
    pub fn validate(&self) -> Result<()> {
        limits::positive("duration", self.duration)?;
        limits::positive("dt", self.dt)?;
        if let Some(o) = self.output_dt {
            limits::positive("output_dt", o)?;
        }
        limits::non_negative("start", self.start)?;
        if let Some(k) = self.right_scale {
            limits::finite("right_scale", k)?;
        }
        if !(self.settling_band.is_finite() && self.settling_band > 0.0 && self.settling_band < 1.0)
        {
            return Err(Error::invalid_with_help(
                "settling_band",
                format!(
                    "must be a fraction between 0 and 1, got {}",
                    self.settling_band
                ),
                "e.g. 0.02 for a 2 % band",
            ));
        }
        if let Some(c) = &self.comfort {
            limits::non_negative("comfort_skip", c.skip)?;
            if c.skip >= self.duration {
                return Err(Error::invalid_with_help(
                    "comfort_skip",
                    format!(
                        "{} s skips the whole simulation ({} s)",
                        c.skip, self.duration
                    ),
                    "skip less than the duration",
                ));
            }
        }
        for (field, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            limits::positive(field, v)?;
        }
        if let Some(m) = self.max_step {
            limits::positive("max_step", m)?;
        }
        if let (Some(RoadSpec::Spectrum(_)), Some(sp)) = (&self.road, self.speed) {
            let (dist, _) = sp.profile(self.duration)?.at(self.duration);
            let length = self.start + dist;
            limits::count(
                "duration",
                &format!("road samples to synthesise ({length:.3e} m at {SYNTH_DX} m)"),
                length / SYNTH_DX,
                limits::MAX_SAMPLES as f64,
                "simulate a shorter duration or drive slower",
            )?;
        }
        Ok(())
    }

    /// The method for this model (`Auto`: exact if linear, Newmark if linear, sparse and at
    /// least [`NEWMARK_MIN_DOFS`] DOFs, dopri5 if nonlinear).
    pub fn method_for(&self, model: &Model) -> Result<Method> {
        let choice = match self.method {
            MethodChoice::Auto if model.is_nonlinear() => MethodChoice::Dopri5,
            MethodChoice::Auto if large_and_sparse(model) => MethodChoice::Newmark,
            MethodChoice::Auto => MethodChoice::Exact,
            m => m,
        };
        Ok(match choice {
            MethodChoice::Auto | MethodChoice::Exact => Method::Exact,
            MethodChoice::Newmark => Method::Newmark,
            MethodChoice::Rk4 => Method::Rk4,
            MethodChoice::Central => Method::Central,
            MethodChoice::Dopri5 => {
                let max_step = self.max_step.unwrap_or(f64::INFINITY);
                for (field, v) in [
                    ("rtol", self.rtol),
                    ("atol", self.atol),
                    ("max_step", max_step),
                ] {
                    if v.is_nan() || v <= 0.0 {
                        return Err(Error::invalid(field, "must be positive"));
                    }
                }
                Method::Dopri5(Tolerance {
                    rtol: self.rtol,
                    atol: self.atol,
                    max_step,
                })
            }
        })
    }

    /// One track of a road as the time domain samples it; `length` is the distance the contacts
    /// cover.
    fn profile(&self, road: &RoadSpec, length: f64, right: bool) -> Result<Profile> {
        // Measured and synthesised elevations are taken relative to their first sample: the car
        // starts in equilibrium on a level road at 0 (a constant offset changes nothing else).
        let relative = |x0: f64, dx: f64, z: &[f64]| {
            let z0 = z.first().copied().unwrap_or(0.0);
            Profile::Sampled {
                x0,
                dx,
                z: z.iter().map(|v| v - z0).collect(),
            }
        };
        match road {
            RoadSpec::Shape(s) => Ok(Profile::Shape(s.clone())),
            RoadSpec::Measured(m) => {
                let k = usize::from(right && m.tracks.len() > 1);
                match m.tracks.get(k) {
                    Some(z) if !z.is_empty() => Ok(relative(m.x0, m.dx, z)),
                    _ => Err(Error::invalid(
                        "road",
                        "the measured profile has no samples",
                    )),
                }
            }
            RoadSpec::Spectrum(psd) => {
                let dx = SYNTH_DX;
                let prof = synthesize(
                    psd,
                    &SynthSpec {
                        length: (length * 1.05 + 10.0).max(20.0),
                        dx,
                        band: (0.011, 0.5 / dx),
                        seed: self.seed,
                        tracks: self.tracks,
                        method: SynthMethod::InverseFft,
                    },
                )
                .map_err(|e| Error::invalid("road", e.to_string()))?;
                Ok(relative(
                    0.0,
                    dx,
                    if right { &prof.right } else { &prof.left },
                ))
            }
            RoadSpec::File(p) | RoadSpec::SpectrumTable(p) => Err(Error::invalid(
                "road",
                format!("`{}` must be read by the front end first", p.display()),
            )),
        }
    }

    /// The road and force inputs for this model.
    pub fn inputs(&self, model: &Model) -> Result<Inputs> {
        let road = match &self.road {
            None => {
                if self.speed.is_some() || self.road_right.is_some() {
                    let field = if self.speed.is_some() {
                        "speed"
                    } else {
                        "road_right"
                    };
                    return Err(Error::invalid_with_help(
                        field,
                        "needs a road",
                        "e.g. bump:half-sine,height=10cm,length=0.5m,at=5m",
                    ));
                }
                None
            }
            Some(r) => {
                if model.contacts.is_empty() {
                    return Err(Error::invalid_with_help(
                        "road",
                        "the model has no road contacts",
                        "drive it with a force input instead",
                    ));
                }
                let speed = self
                    .speed
                    .ok_or_else(|| {
                        Error::invalid_with_help("speed", "a road needs a speed", "e.g. 36km/h")
                    })?
                    .profile(self.duration)?;
                let (dist, _) = speed.at(self.duration);
                let xs = model.contacts.iter().map(|c| c.x);
                let wheelbase =
                    xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min);
                let length = self.start + dist + wheelbase;
                let left = self.profile(r, length, false)?;
                let mut right = match &self.road_right {
                    Some(rr) => self.profile(rr, length, true)?,
                    None if r.has_right_track() => self.profile(r, length, true)?,
                    None => left.clone(),
                };
                if let Some(k) = self.right_scale {
                    right = Profile::Scaled(Box::new(right), k);
                }
                Some(RoadInput {
                    left,
                    right,
                    speed,
                    start: self.start,
                })
            }
        };
        let forces = self
            .forces
            .iter()
            .map(|f| {
                Ok(ForceInput {
                    label: format!("force:{}", f.target),
                    generalized: unit_force(model, &f.target)?,
                    pulse: f.pulse.clone(),
                })
            })
            .collect::<Result<_>>()?;
        Ok(Inputs { road, forces })
    }

    /// The driver's settings for this model (method resolved, outputs checked, initial state).
    pub fn sim_spec(&self, model: &Model) -> Result<SimSpec> {
        let method = self.method_for(model)?;
        let outputs = if self.outputs.is_empty() {
            model.dof_names()
        } else {
            let known = channel_names(model);
            if let Some(o) = self.outputs.iter().find(|o| !known.contains(o)) {
                return Err(Error::invalid_with_help(
                    "outputs",
                    format!("no channel `{o}`"),
                    "ELEMENT.load is the total element force",
                ));
            }
            self.outputs.clone()
        };
        Ok(SimSpec {
            duration: self.duration,
            dt: self.dt,
            output_dt: self.output_dt.unwrap_or(self.dt),
            method,
            outputs,
            initial: initial_state(model, &self.initial)?,
            settling_band: self.settling_band,
        })
    }

    /// Simulate one model (`variant` labels it in a family).
    pub fn run_variant(
        &self,
        variant: &str,
        model: &Model,
        progress: &mut dyn FnMut(f64),
    ) -> Result<SimulateRun> {
        self.validate()?;
        crate::study::require_static_start(model)?;
        let spec = self.sim_spec(model)?;
        // Recording every step is sized by the driver (values kept); stepping more often than
        // recording is sized here.
        if self.output_dt.is_some() && !matches!(spec.method, Method::Dopri5(_)) {
            limits::count(
                "dt",
                &format!("time steps ({} s at dt = {} s)", self.duration, self.dt),
                self.duration / self.dt,
                limits::MAX_STEPS,
                "use a larger dt or a shorter duration, or the adaptive dopri5 method",
            )?;
        }
        let inputs = self.inputs(model)?;
        let record = simulate(model, &inputs, &spec, progress)?;
        let comfort = match &self.comfort {
            Some(c) => comfort_of(&record, c)?,
            None => Vec::new(),
        };
        let events = named_events(model, &record);
        Ok(SimulateRun {
            variant: variant.to_string(),
            record,
            comfort,
            events,
        })
    }

    /// Simulate a family of variants of one model (e.g. a parameter swept), each labelled;
    /// `progress` gets the fraction of the whole family done.
    pub fn run_family(
        &self,
        variants: &[(String, Model)],
        progress: &mut dyn FnMut(f64),
    ) -> Result<SimulateResult> {
        let Some((_, first)) = variants.first() else {
            return Err(Error::invalid("variants", "no model to simulate"));
        };
        let n = variants.len() as f64;
        let runs = variants
            .iter()
            .enumerate()
            .map(|(i, (label, m))| {
                self.run_variant(label, m, &mut |f| progress((i as f64 + f) / n))
            })
            .collect::<Result<_>>()?;
        Ok(SimulateResult {
            model: first.name.clone(),
            note: first.is_nonlinear().then(|| NONLINEAR_NOTE.to_string()),
            runs,
        })
    }

    /// Simulate one model.
    pub fn run(&self, model: &Model, progress: &mut dyn FnMut(f64)) -> Result<SimulateResult> {
        Ok(SimulateResult {
            model: model.name.clone(),
            note: model.is_nonlinear().then(|| NONLINEAR_NOTE.to_string()),
            runs: vec![self.run_variant("", model, progress)?],
        })
    }
}

/// The note of a run on a nonlinear model.
pub(crate) const NONLINEAR_NOTE: &str = "nonlinear laws evaluated in the time domain; channels are deviations from the static equilibrium";

/// A run's events with the names of their elements.
pub(crate) fn named_events(model: &Model, record: &SimResult) -> Vec<NamedEvent> {
    record
        .events
        .iter()
        .map(|e| NamedEvent {
            time: e.time,
            element: model.elements.get(e.element).map(|x| x.name.clone()),
            kind: e.kind,
        })
        .collect()
}

/// ISO 2631-1 metrics of the acceleration channels of a run (sample rate 1/output interval).
pub(crate) fn comfort_of(r: &SimResult, opts: &ComfortOptions) -> Result<Vec<ChannelComfort>> {
    let fs = 1.0 / (r.time.get(1).copied().unwrap_or(1.0) - r.time[0]);
    let mut out = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        if !name.ends_with(".acc") {
            continue;
        }
        let w = opts.weighting.unwrap_or_else(|| Weighting::for_axis(name));
        let filter = WeightingFilter::new(w, fs).map_err(|e| {
            Error::invalid_with_help(
                "comfort",
                e.to_string(),
                "record at 1 ms or finer (output_dt)",
            )
        })?;
        let mut acc = Accumulator::new(filter, 1.0, opts.skip);
        for v in &r.values[c] {
            acc.push(*v);
        }
        out.push(ChannelComfort {
            channel: c,
            weighting: w,
            metrics: acc.finish(),
        });
    }
    if out.is_empty() {
        return Err(Error::invalid_with_help(
            "comfort",
            "no acceleration channel among the outputs",
            "add e.g. seat_driver.z.acc to the outputs",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::pulses::Pulse;
    use crate::model::presets;
    use crate::road::shapes::Shape;
    use crate::road::RoadPsd;
    use crate::time::inputs::SpeedProfile;

    #[test]
    fn road_specs_parse_to_their_kind() {
        let s: RoadSpec = "sine:wavelength=4.5m,amplitude=50mm".parse().unwrap();
        assert_eq!(
            s,
            RoadSpec::Shape(Shape::parse("sine:wavelength=4.5m,amplitude=50mm").unwrap())
        );
        let p: RoadSpec = "iso8608:C".parse().unwrap();
        assert_eq!(p, RoadSpec::Spectrum(RoadPsd::parse("iso8608:C").unwrap()));
        assert_eq!(
            "file:a/b.csv".parse::<RoadSpec>().unwrap(),
            RoadSpec::File("a/b.csv".into())
        );
        assert_eq!(
            "table:t.csv".parse::<RoadSpec>().unwrap(),
            RoadSpec::SpectrumTable("t.csv".into())
        );
        let e = "wall".parse::<RoadSpec>().unwrap_err();
        assert!(
            matches!(&e, Error::Invalid { field, .. } if field == "road"),
            "{e}"
        );
        assert!(e.to_string().contains("unknown road shape"), "{e}");
    }

    #[test]
    fn speeds_parse_with_one_unit_for_a_ramp() {
        assert_eq!(
            "36km/h".parse::<SpeedSpec>().unwrap(),
            SpeedSpec::Constant(10.0)
        );
        let r: SpeedSpec = "36..72km/h".parse().unwrap();
        assert_eq!(
            r,
            SpeedSpec::Ramp {
                from: 10.0,
                to: 20.0
            }
        );
        assert_eq!(
            "10m/s..20m/s".parse::<SpeedSpec>().unwrap(),
            SpeedSpec::Ramp {
                from: 10.0,
                to: 20.0
            }
        );
        let e = "-3m/s".parse::<SpeedSpec>().unwrap_err();
        assert!(e.to_string().contains("must not be negative"), "{e}");
    }

    #[test]
    fn forces_initial_conditions_and_methods_parse() {
        let f: ForceSpec = "body:z=step:force=1N".parse().unwrap();
        assert_eq!(f.target, "body:z");
        assert_eq!(f.pulse, Pulse::parse("step:force=1N").unwrap());
        assert!("body".parse::<ForceSpec>().is_err());
        let i: InitialCondition = "body.z.vel=0.1m/s".parse().unwrap();
        assert_eq!(
            (i.dof.as_str(), i.velocity, i.value.as_str()),
            ("body.z", true, "0.1m/s")
        );
        assert!("body.z".parse::<InitialCondition>().is_err());
        assert_eq!("rk4".parse::<MethodChoice>().unwrap(), MethodChoice::Rk4);
        assert!("foo".parse::<MethodChoice>().is_err());
    }

    #[test]
    fn auto_picks_exact_for_linear_and_dopri5_for_nonlinear_models() {
        let req = SimulateRequest::new(1.0);
        let lin = presets::load("quarter-car").unwrap().unwrap();
        let non = presets::load("full-car-7dof-nonlinear").unwrap().unwrap();
        assert_eq!(req.method_for(&lin).unwrap(), Method::Exact);
        assert!(matches!(req.method_for(&non).unwrap(), Method::Dopri5(_)));
        let bad = SimulateRequest {
            method: MethodChoice::Dopri5,
            atol: 0.0,
            ..req
        };
        let e = bad.method_for(&lin).unwrap_err();
        assert!(
            matches!(&e, Error::Invalid { field, .. } if field == "atol"),
            "{e}"
        );
    }

    /// Newmark (implicit, second order) converges to the exact discretisation at second order:
    /// halving the step divides the difference by about 4, and at 0.25 ms it is within 1e-4 of
    /// the response's peak, on a chain (sparse) and on the quarter car. `auto` picks it for a
    /// large sparse linear model only.
    #[test]
    fn newmark_converges_to_the_exact_step_at_second_order() {
        use crate::model::{Dof, ModelBuilder};
        let mut b = ModelBuilder::new("chain");
        for i in 0..40 {
            let m = 50.0 * (1.0 + 0.1 * ((i * 7) % 11) as f64 / 11.0);
            b = b.body(format!("b{i}"), m).dofs([Dof::Z]);
        }
        b = b
            .contact("patch", 0.0)
            .tire("tire", "road.patch", "b0", 2e5);
        for i in 1..40 {
            let k = 1e5 * (1.0 + 0.1 * ((i * 5) % 13) as f64 / 13.0);
            b = b.spring_damper(
                format!("s{i}"),
                format!("b{}", i - 1),
                format!("b{i}"),
                k,
                300.0,
            );
        }
        let chain = b.build().unwrap();
        let quarter = presets::load("quarter-car").unwrap().unwrap();
        for (model, out) in [(&chain, "b3.z"), (&quarter, "body.z.acc")] {
            let run = |method: MethodChoice, dt: f64| {
                let mut req = SimulateRequest::new(0.5);
                req.road = Some("sine:wavelength=4m,amplitude=10mm".parse().unwrap());
                req.speed = Some(SpeedSpec::Constant(20.0));
                req.outputs = vec![out.into()];
                req.method = method;
                req.dt = dt;
                req.output_dt = Some(1e-3);
                let r = req.run(model, &mut |_| {}).unwrap();
                r.runs[0].record.values[0].clone()
            };
            let exact = run(MethodChoice::Exact, 1e-4);
            let peak = exact.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let err = |dt: f64| {
                let y = run(MethodChoice::Newmark, dt);
                assert_eq!(y.len(), exact.len());
                y.iter()
                    .zip(&exact)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    / peak
            };
            let (e1, e2, e4) = (err(1e-3), err(5e-4), err(2.5e-4));
            assert!(e1 / e2 > 3.0 && e1 / e2 < 5.0, "{out}: ratio {}", e1 / e2);
            assert!(e2 / e4 > 3.0 && e2 / e4 < 5.0, "{out}: ratio {}", e2 / e4);
            assert!(e4 < 1e-4, "{out}: {e4}");
        }
        let req = SimulateRequest::new(1.0);
        assert_eq!(req.method_for(&chain).unwrap(), Method::Exact);
        assert_eq!(req.method_for(&quarter).unwrap(), Method::Exact);
    }

    /// The study equals the driver it wraps, called with the inputs built by hand.
    #[test]
    fn study_equals_the_driver_call() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let shape = "bump:half-sine,height=5cm,length=0.5m,at=1m";
        let mut req = SimulateRequest::new(1.0);
        req.road = Some(shape.parse().unwrap());
        req.speed = Some(SpeedSpec::Constant(10.0));
        req.outputs = vec!["body.z".into(), "body.z.acc".into()];
        req.initial = vec!["body.z=1cm".parse().unwrap()];
        req.comfort = Some(ComfortOptions::default());
        let r = req.run(&model, &mut |_| {}).unwrap();
        let profile = Profile::Shape(Shape::parse(shape).unwrap());
        let inputs = Inputs {
            road: Some(RoadInput {
                left: profile.clone(),
                right: profile,
                speed: SpeedProfile::Constant(10.0),
                start: 0.0,
            }),
            forces: Vec::new(),
        };
        let mut x0 = vec![0.0; 2 * model.n_dofs()];
        let eq = model.equilibrium().map(|e| e.displacement.clone());
        if let Some(q) = eq {
            x0[..q.len()].copy_from_slice(&q);
        }
        x0[model.dof_index("body.z").unwrap()] += 0.01;
        let spec = SimSpec {
            duration: 1.0,
            dt: 1e-3,
            output_dt: 1e-3,
            method: Method::Exact,
            outputs: req.outputs.clone(),
            initial: Some(x0),
            settling_band: 0.02,
        };
        let direct = simulate(&model, &inputs, &spec, &mut |_| {}).unwrap();
        let run = &r.runs[0];
        assert_eq!(run.record.values, direct.values);
        assert_eq!(run.record.stats, direct.stats);
        // Comfort only of the acceleration channel, with the vertical weighting.
        assert_eq!(run.comfort.len(), 1);
        assert_eq!(run.comfort[0].channel, 1);
        assert_eq!(run.comfort[0].weighting, Weighting::Wk);
        let t = r.statistics();
        assert_eq!(t.n_rows(), 2);
        assert_eq!(r.series().columns[1].name, "body.z [m]");
    }

    /// A measured profile enters relative to its first sample; a given right track wins.
    #[test]
    fn measured_profiles_are_relative_to_their_first_sample() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let mut req = SimulateRequest::new(1.0);
        req.road = Some(RoadSpec::Measured(MeasuredProfile {
            x0: 5.0,
            dx: 0.5,
            tracks: vec![vec![100.0, 100.5, 101.0], vec![7.0, 6.0, 5.0]],
        }));
        req.speed = Some(SpeedSpec::Constant(1.0));
        let inputs = req.inputs(&model).unwrap();
        let road = inputs.road.unwrap();
        assert_eq!(
            road.left,
            Profile::Sampled {
                x0: 5.0,
                dx: 0.5,
                z: vec![0.0, 0.5, 1.0]
            }
        );
        assert_eq!(
            road.right,
            Profile::Sampled {
                x0: 5.0,
                dx: 0.5,
                z: vec![0.0, -1.0, -2.0]
            }
        );
    }

    #[test]
    fn refusals_name_the_request_field() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let field = |req: &SimulateRequest| match req.run(&model, &mut |_| {}) {
            Err(Error::Invalid { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let mut req = SimulateRequest::new(1.0);
        req.road = Some("step:height=1cm".parse().unwrap());
        assert_eq!(field(&req), "speed");
        req.speed = Some(SpeedSpec::Constant(10.0));
        req.outputs = vec!["body.zz".into()];
        assert_eq!(field(&req), "outputs");
        req.outputs = vec!["body.z".into()];
        req.comfort = Some(ComfortOptions::default());
        assert_eq!(field(&req), "comfort");
        req.comfort = None;
        req.initial = vec!["nosuch.z=1cm".parse().unwrap()];
        assert_eq!(field(&req), "initial");
        req.initial.clear();
        req.forces = vec!["nobody=step:force=1N".parse().unwrap()];
        assert_eq!(field(&req), "forces");
    }

    /// A synthesised road is the synthesis of the request's spectrum, seed and tracks over the
    /// distance covered (plus margin), taken relative to its first sample.
    #[test]
    fn synthesised_roads_are_the_seeded_synthesis() {
        let model = presets::load("full-car-10dof").unwrap().unwrap();
        let mut req = SimulateRequest::new(2.0);
        req.road = Some("iso8608:C".parse().unwrap());
        req.speed = Some(SpeedSpec::Constant(20.0));
        req.seed = 7;
        req.tracks = TrackModel::Independent;
        let road = req.inputs(&model).unwrap().road.unwrap();
        let xs: Vec<f64> = model.contacts.iter().map(|c| c.x).collect();
        let wheelbase = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let length = 2.0 * 20.0 + wheelbase;
        let prof = synthesize(
            &RoadPsd::parse("iso8608:C").unwrap(),
            &SynthSpec {
                length: (length * 1.05 + 10.0).max(20.0),
                dx: SYNTH_DX,
                band: (0.011, 0.5 / SYNTH_DX),
                seed: 7,
                tracks: TrackModel::Independent,
                method: SynthMethod::InverseFft,
            },
        )
        .unwrap();
        for (got, want) in [(&road.left, &prof.left), (&road.right, &prof.right)] {
            let Profile::Sampled { x0, dx, z } = got else {
                panic!("{got:?}")
            };
            assert_eq!((*x0, *dx), (0.0, SYNTH_DX));
            let expect: Vec<f64> = want.iter().map(|v| v - want[0]).collect();
            assert_eq!(z, &expect);
        }
        assert_ne!(road.left, road.right, "independent tracks");
    }

    /// One run serialises flat with the model and note; a family lists its runs by variant.
    #[test]
    fn json_shape_of_one_run_and_of_a_family() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let mut req = SimulateRequest::new(0.2);
        req.forces = vec!["body=step:force=100N".parse().unwrap()];
        req.outputs = vec!["body.z".into()];
        let one = serde_json::to_value(req.run(&model, &mut |_| {}).unwrap()).unwrap();
        let keys: Vec<&str> = one
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(
            keys,
            [
                "evaluations",
                "events",
                "method",
                "model",
                "note",
                "outputs",
                "rejected_steps",
                "samples",
                "stability_limit_s",
                "steps"
            ]
        );
        assert_eq!(one["samples"], 201);
        assert!(one["note"].is_null());
        let stats = &one["outputs"]["body.z"];
        assert_eq!(stats["unit"], "m");
        assert!(stats.get("comfort").is_none());
        let variants = vec![("a".to_string(), model.clone()), ("b".to_string(), model)];
        let fam = serde_json::to_value(req.run_family(&variants, &mut |_| {}).unwrap()).unwrap();
        assert_eq!(fam["model"], "quarter-car");
        assert_eq!(fam["runs"][1]["variant"], "b");
        assert_eq!(fam["runs"][0]["outputs"], one["outputs"]);
    }
}
