//! Time-domain simulation of a model over a road and/or force inputs, with statistics, events and
//! comfort: one [`SimulateRequest`], one [`SimulateResult`].
//!
//! The request takes typed values; the text forms a front end reads (`sine:…`, `iso8608:C`,
//! `file:PATH`, `72km/h..108km/h`, `body:z=step:force=1kN`, `body.z=5cm`, `rk4`) parse with
//! [`FromStr`]. A `file:` road parses to [`RoadSpec::File`]: the front end reads the file and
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

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::str::FromStr;

use serde::{Serialize, Serializer};

use crate::comfort::assessment::comfort_reactions;
use crate::comfort::filter::WeightingFilter;
use crate::comfort::metrics::{Accumulator, AxisMetrics};
use crate::comfort::weighting::Weighting;
use crate::error::{Error, Result};
use crate::excitation::pulses::Pulse;
use crate::frequency::Excitation;
use crate::road::shapes::Shape;
use crate::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use crate::road::RoadPsd;
use crate::time::inputs::{ForceInput, Inputs, Profile, RoadInput, SpeedProfile};
use crate::time::integrators::Tolerance;
use crate::time::simulate::{channel_names, simulate, Method, SimResult, SimSpec};
use crate::units::{parse_quantity, Dimension};
use crate::Model;

use super::table::{Display, PlotHint, Table, Tabular};

/// Spacing of a synthesised road, m.
pub const SYNTH_DX: f64 = 0.05;

/// A measured road profile: samples `tracks[k][i]` at `x0 + i·dx` (one or two tracks, absolute
/// elevations; the simulation takes each relative to its first sample).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredProfile {
    /// Position of the first sample, m.
    pub x0: f64,
    /// Spacing, m.
    pub dx: f64,
    /// Elevations per track (left, then right if measured), m.
    pub tracks: Vec<Vec<f64>>,
}

/// A road for the simulation.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSpec {
    /// A deterministic shape (`sine:…`, `bump:…`, `step:…`, `chirp:…`, sums with `+`).
    Shape(Shape),
    /// A spectrum to synthesise (`iso8608:C`, `sayers:…`, `wong:…`), with the request's seed and
    /// track relation, on a grid of [`SYNTH_DX`].
    Spectrum(RoadPsd),
    /// `table:PATH`: a tabulated spectrum the front end reads into [`RoadSpec::Spectrum`].
    SpectrumTable(PathBuf),
    /// `file:PATH`: a measured profile the front end reads into [`RoadSpec::Measured`].
    File(PathBuf),
    /// A measured profile's samples.
    Measured(MeasuredProfile),
}

impl RoadSpec {
    /// A road with its own right track (synthesised or measured), used when no right road is given.
    fn has_right_track(&self) -> bool {
        !matches!(self, RoadSpec::Shape(_))
    }
}

impl FromStr for RoadSpec {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        if let Some(path) = s.strip_prefix("file:") {
            return Ok(RoadSpec::File(PathBuf::from(path)));
        }
        if let Some(path) = s.strip_prefix("table:") {
            return Ok(RoadSpec::SpectrumTable(PathBuf::from(path)));
        }
        if ["iso8608:", "sayers:", "wong:"]
            .iter()
            .any(|p| s.starts_with(p))
        {
            return RoadPsd::parse(s)
                .map(RoadSpec::Spectrum)
                .map_err(|e| Error::invalid("road", e.to_string()));
        }
        Shape::parse(s)
            .map(RoadSpec::Shape)
            .map_err(|e| Error::invalid("road", e.to_string()))
    }
}

/// The vehicle's speed along the road.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum SpeedSpec {
    /// Constant, m/s.
    Constant(f64),
    /// From `from` to `to` (m/s), linearly over the duration.
    Ramp {
        /// Speed at t = 0, m/s.
        from: f64,
        /// Speed at the end, m/s.
        to: f64,
    },
}

impl SpeedSpec {
    fn profile(self, duration: f64) -> Result<SpeedProfile> {
        let negative = || Error::invalid("speed", "must not be negative");
        Ok(match self {
            SpeedSpec::Constant(v) if v < 0.0 => return Err(negative()),
            SpeedSpec::Constant(v) => SpeedProfile::Constant(v),
            SpeedSpec::Ramp { from, to } if from < 0.0 || to < 0.0 => return Err(negative()),
            SpeedSpec::Ramp { from, to } => SpeedProfile::Accelerating {
                v0: from,
                accel: (to - from) / duration,
            },
        })
    }
}

impl FromStr for SpeedSpec {
    type Err = Error;

    /// `72km/h`, or `A..B` for a ramp (a unit written once at the end applies to both ends).
    fn from_str(s: &str) -> Result<Self> {
        let speed = |t: &str| {
            parse_quantity(t, Dimension::Speed).map_err(|e| Error::invalid("speed", e.to_string()))
        };
        let spec = match s.split_once("..") {
            Some((a, b)) => {
                let unit =
                    b.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.' || c == '-');
                let a_txt = if a.trim().chars().all(|c| c.is_ascii_digit() || c == '.') {
                    format!("{a}{unit}")
                } else {
                    a.to_string()
                };
                SpeedSpec::Ramp {
                    from: speed(&a_txt)?,
                    to: speed(b)?,
                }
            }
            None => SpeedSpec::Constant(speed(s)?),
        };
        spec.profile(1.0)?;
        Ok(spec)
    }
}

/// A force input `BODY[.POINT][:x|y|z]=PULSE`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceSpec {
    /// `BODY[.POINT][:x|y|z]` (default direction z).
    pub target: String,
    /// The force against time.
    pub pulse: Pulse,
}

impl FromStr for ForceSpec {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let (target, pulse) = s.split_once('=').ok_or_else(|| {
            Error::invalid(
                "forces",
                format!("`{s}`: write TARGET=PULSE, e.g. body:z=sine:force=2kN,duration=0.1s"),
            )
        })?;
        Ok(ForceSpec {
            target: target.to_string(),
            pulse: Pulse::parse(pulse).map_err(|e| Error::invalid("forces", e.to_string()))?,
        })
    }
}

/// The generalised force of a unit force at `BODY[.POINT][:x|y|z]`.
fn unit_force(model: &Model, spec: &str) -> Result<Vec<f64>> {
    let bad = |m: String| Error::invalid("forces", m);
    let (target, axis) = spec.rsplit_once(':').unwrap_or((spec, "z"));
    let dir = match axis {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        _ => return Err(bad(format!("unknown direction `{axis}`; use x, y or z"))),
    };
    let (bname, point) = match target.split_once('.') {
        Some((b, p)) => (b, Some(p)),
        None => (target, None),
    };
    let bi = model.body_index(bname).ok_or_else(|| {
        Error::invalid_with_help(
            "forces",
            format!("no body `{bname}`"),
            format!(
                "bodies: {}",
                names(model.bodies.iter().map(|b| b.name.as_str()))
            ),
        )
    })?;
    let body = &model.bodies[bi];
    let pos = match point {
        None => body.cg,
        Some(p) => body
            .points
            .iter()
            .find(|(n, _)| n == p)
            .map(|(_, x)| *x)
            .ok_or_else(|| bad(format!("body `{bname}` has no point `{p}`")))?,
    };
    match Excitation::force_at(model, bi, pos, dir) {
        Excitation::Force { generalized } => Ok(generalized),
        _ => unreachable!("force_at returns a force excitation"),
    }
}

/// `a, b, c` (or `(none)`), for hints listing valid names.
fn names<'a>(v: impl IntoIterator<Item = &'a str>) -> String {
    let v: Vec<&str> = v.into_iter().collect();
    if v.is_empty() {
        "(none)".into()
    } else {
        v.join(", ")
    }
}

/// An initial condition relative to the static equilibrium: `DOF=VALUE` or `DOF.vel=VALUE`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InitialCondition {
    /// The DOF (`body.z`).
    pub dof: String,
    /// A velocity (`DOF.vel=…`) rather than a displacement.
    pub velocity: bool,
    /// The value with its unit (`5cm`, `0.1m/s`; rotations in rad or rad/s, unit optional).
    pub value: String,
}

impl FromStr for InitialCondition {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let (name, value) = s.split_once('=').ok_or_else(|| {
            Error::invalid(
                "initial",
                format!("`{s}`: write DOF=VALUE, e.g. body.z=5cm"),
            )
        })?;
        let (dof, velocity) = match name.strip_suffix(".vel") {
            Some(d) => (d, true),
            None => (name, false),
        };
        Ok(InitialCondition {
            dof: dof.to_string(),
            velocity,
            value: value.to_string(),
        })
    }
}

/// The initial state `[q; q̇]` (file coordinates), or `None` for rest at the equilibrium.
fn initial_state(model: &Model, items: &[InitialCondition]) -> Result<Option<Vec<f64>>> {
    if items.is_empty() {
        return Ok(None);
    }
    let n = model.n_dofs();
    let mut x = vec![0.0; 2 * n];
    if let Some(eq) = &model.equilibrium {
        x[..n].copy_from_slice(&eq.displacement);
    }
    for it in items {
        let i = model.dof_index(&it.dof).ok_or_else(|| {
            Error::invalid_with_help(
                "initial",
                format!("no DOF `{}`", it.dof),
                format!(
                    "DOFs: {}",
                    names(model.dofs.iter().map(|d| d.name.as_str()))
                ),
            )
        })?;
        let value = it.value.as_str();
        let v = if model.dofs[i].dof.is_rotation() {
            let vel = if it.velocity { ".vel" } else { "" };
            value
                .trim_end_matches("rad/s")
                .trim_end_matches("rad")
                .trim()
                .parse::<f64>()
                .map_err(|_| {
                    Error::invalid(
                        "initial",
                        format!("{}{vel}: `{value}` is not a number (rad or rad/s)", it.dof),
                    )
                })?
        } else {
            let dim = if it.velocity {
                Dimension::Speed
            } else {
                Dimension::Length
            };
            parse_quantity(value, dim).map_err(|e| Error::invalid("initial", e.to_string()))?
        };
        x[if it.velocity { n + i } else { i }] += v;
    }
    Ok(Some(x))
}

/// Integration method, `Auto` resolved per model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodChoice {
    /// Exact for a linear model, Dormand–Prince for a nonlinear one.
    #[default]
    Auto,
    /// Exact discretisation (linear models).
    Exact,
    /// Fixed-step Runge–Kutta 4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with event location.
    Dopri5,
    /// Explicit central difference.
    Central,
}

impl FromStr for MethodChoice {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "auto" => MethodChoice::Auto,
            "exact" => MethodChoice::Exact,
            "rk4" => MethodChoice::Rk4,
            "dopri5" => MethodChoice::Dopri5,
            "central" => MethodChoice::Central,
            _ => {
                return Err(Error::invalid(
                    "method",
                    format!("`{s}`: use auto, exact, rk4, dopri5 or central"),
                ))
            }
        })
    }
}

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
    /// Track relation of a synthesised road.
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

impl SimulateRequest {
    /// A request for `duration` seconds with the defaults: no inputs, automatic method, 1 ms
    /// step, tolerances 1e-6 / 1e-9, every DOF recorded, 2 % settling band.
    pub fn new(duration: f64) -> Self {
        SimulateRequest {
            road: None,
            road_right: None,
            right_scale: None,
            speed: None,
            start: 0.0,
            seed: 1,
            tracks: TrackModel::Identical,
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

    /// The method for this model (`Auto`: exact if linear, dopri5 if not).
    pub fn method_for(&self, model: &Model) -> Result<Method> {
        let choice = match self.method {
            MethodChoice::Auto if model.is_nonlinear() => MethodChoice::Dopri5,
            MethodChoice::Auto => MethodChoice::Exact,
            m => m,
        };
        Ok(match choice {
            MethodChoice::Auto | MethodChoice::Exact => Method::Exact,
            MethodChoice::Rk4 => Method::Rk4,
            MethodChoice::Central => Method::Central,
            MethodChoice::Dopri5 => {
                let max_step = self.max_step.unwrap_or(f64::INFINITY);
                for (field, v) in [
                    ("rtol", self.rtol),
                    ("atol", self.atol),
                    ("max_step", max_step),
                ] {
                    if !(v > 0.0) {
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
        let spec = self.sim_spec(model)?;
        let inputs = self.inputs(model)?;
        let record = simulate(model, &inputs, &spec, progress)?;
        let comfort = match &self.comfort {
            Some(c) => comfort_of(&record, c)?,
            None => Vec::new(),
        };
        let events = record
            .events
            .iter()
            .map(|e| NamedEvent {
                time: e.time,
                element: model.elements.get(e.element).map(|x| x.name.clone()),
                kind: e.kind,
            })
            .collect();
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

const NONLINEAR_NOTE: &str = "nonlinear laws evaluated in the time domain; channels are deviations from the static equilibrium";

/// ISO 2631-1 metrics of the acceleration channels of a run (sample rate 1/output interval).
fn comfort_of(r: &SimResult, opts: &ComfortOptions) -> Result<Vec<ChannelComfort>> {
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

/// ISO 2631-1 metrics of one recorded acceleration channel.
#[derive(Debug, Clone, Copy)]
pub struct ChannelComfort {
    /// Index of the channel in the run's record.
    pub channel: usize,
    /// The weighting applied.
    pub weighting: Weighting,
    /// a_w, VDV, MTVV, crest factor, …
    pub metrics: AxisMetrics,
}

/// A located event with the element's name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedEvent {
    /// Time, s.
    pub time: f64,
    /// The element (`None` if the index is out of range).
    pub element: Option<String>,
    /// What happened (`lift-off`, `contact`, …).
    pub kind: &'static str,
}

/// One simulated variant.
#[derive(Debug, Clone)]
pub struct SimulateRun {
    /// Label in a family (empty for a single run).
    pub variant: String,
    /// The recorded channels, their statistics and the integrator's counts.
    pub record: SimResult,
    /// Comfort metrics of the acceleration channels (when requested).
    pub comfort: Vec<ChannelComfort>,
    /// Located events with element names.
    pub events: Vec<NamedEvent>,
}

/// The result: one run per variant. Serialises as one run's summary with `model` and `note`
/// (a single run) or as `{model, note, runs: [...]}` (a family).
#[derive(Debug, Clone)]
pub struct SimulateResult {
    /// Model name.
    pub model: String,
    /// A note on how channels of a nonlinear model are reported.
    pub note: Option<String>,
    /// The runs.
    pub runs: Vec<SimulateRun>,
}

// Serialised shapes (fields in alphabetical order: the JSON the CLI has always printed).
#[derive(Serialize)]
struct ComfortDoc {
    a_w: f64,
    crest_factor: f64,
    duration_s: f64,
    mtvv: f64,
    mtvv_ratio: f64,
    reaction: Vec<&'static str>,
    vdv: f64,
    vdv_ratio: f64,
    weighting: &'static str,
}

#[derive(Serialize)]
struct OutputDoc<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    comfort: Option<ComfortDoc>,
    #[serde(rename = "final")]
    final_value: f64,
    max: f64,
    mean: f64,
    min: f64,
    overshoot_percent: Option<f64>,
    peak_time_s: f64,
    peak_to_peak: f64,
    rms: f64,
    settling_time_s: Option<f64>,
    unit: &'a str,
}

#[derive(Serialize)]
struct EventDoc<'a> {
    element: Option<&'a str>,
    kind: &'static str,
    time_s: f64,
}

#[derive(Serialize)]
struct RunDoc<'a> {
    evaluations: u64,
    events: Vec<EventDoc<'a>>,
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<Option<&'a str>>,
    outputs: BTreeMap<&'a str, OutputDoc<'a>>,
    rejected_steps: u64,
    samples: usize,
    stability_limit_s: Option<f64>,
    steps: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<&'a str>,
}

#[derive(Serialize)]
struct FamilyDoc<'a> {
    model: &'a str,
    note: Option<&'a str>,
    runs: Vec<RunDoc<'a>>,
}

impl SimulateRun {
    fn doc(&self) -> RunDoc<'_> {
        let r = &self.record;
        let mut outputs = BTreeMap::new();
        for (c, nm) in r.names.iter().enumerate() {
            let s = &r.stats[c];
            outputs.insert(
                nm.as_str(),
                OutputDoc {
                    comfort: None,
                    final_value: s.final_value,
                    max: s.max,
                    mean: s.mean,
                    min: s.min,
                    overshoot_percent: s.overshoot_percent,
                    peak_time_s: s.peak_time,
                    peak_to_peak: s.peak_to_peak,
                    rms: s.rms,
                    settling_time_s: s.settling_time,
                    unit: &r.units[c],
                },
            );
        }
        for cc in &self.comfort {
            let m = &cc.metrics;
            if let Some(o) = outputs.get_mut(r.names[cc.channel].as_str()) {
                o.comfort = Some(ComfortDoc {
                    a_w: m.a_w,
                    crest_factor: m.crest_factor,
                    duration_s: m.duration_s,
                    mtvv: m.mtvv,
                    mtvv_ratio: m.mtvv_ratio,
                    reaction: comfort_reactions(m.a_w),
                    vdv: m.vdv,
                    vdv_ratio: m.vdv_ratio,
                    weighting: cc.weighting.name(),
                });
            }
        }
        RunDoc {
            evaluations: r.evaluations,
            events: self
                .events
                .iter()
                .map(|e| EventDoc {
                    element: e.element.as_deref(),
                    kind: e.kind,
                    time_s: e.time,
                })
                .collect(),
            method: r.method,
            model: None,
            note: None,
            outputs,
            rejected_steps: r.integrator.rejected,
            samples: r.time.len(),
            stability_limit_s: r.stability_limit,
            steps: r.integrator.steps,
            variant: Some(&self.variant),
        }
    }
}

impl Serialize for SimulateResult {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        if let [run] = self.runs.as_slice() {
            let mut doc = run.doc();
            doc.variant = None;
            doc.model = Some(&self.model);
            doc.note = Some(self.note.as_deref());
            doc.serialize(s)
        } else {
            FamilyDoc {
                model: &self.model,
                note: self.note.as_deref(),
                runs: self.runs.iter().map(SimulateRun::doc).collect(),
            }
            .serialize(s)
        }
    }
}

impl SimulateResult {
    /// One line on the (first) run: method, samples, steps, evaluations, stability limit.
    pub fn summary(&self) -> String {
        let Some(run) = self.runs.first() else {
            return format!("{}: no simulation", self.model);
        };
        let r = &run.record;
        let mut s = format!(
            "{}: {} simulation, {} samples, {} steps ({} rejected), {} evaluations",
            self.model,
            r.method,
            r.time.len(),
            r.integrator.steps,
            r.integrator.rejected,
            r.evaluations
        );
        if let Some(l) = r.stability_limit {
            s.push_str(&format!(", stability limit {l:.3e} s"));
        }
        s
    }

    /// A label for the response axis of a plot of the (first run's) channels: the channel with
    /// its unit, or `response [UNIT]` when they share one.
    pub fn response_label(&self) -> String {
        let Some(r) = self.runs.first().map(|run| &run.record) else {
            return "response".into();
        };
        if r.names.len() == 1 {
            format!("{} [{}]", r.names[0], r.units[0])
        } else if r.units.windows(2).all(|w| w[0] == w[1]) {
            format!("response [{}]", r.units.first().map_or("", |u| u.as_str()))
        } else {
            "response [SI units, see legend]".into()
        }
    }

    /// Per channel of every run: min, max, RMS, peak-to-peak, overshoot, settling time.
    pub fn statistics(&self) -> Table {
        let rows = || {
            self.runs.iter().flat_map(|run| {
                let r = &run.record;
                (0..r.names.len()).map(move |c| (run, c, &r.stats[c]))
            })
        };
        let real = |f: fn(&crate::time::simulate::ChannelStats) -> f64| {
            rows().map(|(_, _, s)| f(s)).collect::<Vec<_>>()
        };
        let f6 = Display::Fixed(6);
        Table::new("statistics", self.summary())
            .text(
                "variant",
                "variant",
                rows().map(|(run, _, _)| run.variant.clone()).collect(),
            )
            .text(
                "channel",
                "channel",
                rows()
                    .map(|(run, c, _)| run.record.names[c].clone())
                    .collect(),
            )
            .text(
                "unit",
                "unit",
                rows()
                    .map(|(run, c, _)| run.record.units[c].clone())
                    .collect(),
            )
            .real("min", "min", "", f6, real(|s| s.min))
            .real("max", "max", "", f6, real(|s| s.max))
            .real("rms", "rms", "", f6, real(|s| s.rms))
            .real(
                "peak_to_peak",
                "peak-peak",
                "",
                f6,
                real(|s| s.peak_to_peak),
            )
            .optional(
                "overshoot_percent",
                "overshoot",
                "%",
                Display::Fixed(4),
                rows().map(|(_, _, s)| s.overshoot_percent).collect(),
            )
            .optional(
                "settling_time_s",
                "settling",
                "s",
                Display::Fixed(3),
                rows().map(|(_, _, s)| s.settling_time).collect(),
            )
    }

    /// The time series: `time_s`, then one column per channel of every run, named
    /// `CHANNEL [UNIT]` (with ` (VARIANT)` in a family).
    pub fn series(&self) -> Table {
        let mut t = Table::new("series", format!("{}: simulated time series", self.model));
        let Some(first) = self.runs.first() else {
            return t;
        };
        t = t.real(
            "time_s",
            "time",
            "s",
            Display::Plain,
            first.record.time.clone(),
        );
        let mut y = Vec::new();
        for run in &self.runs {
            let (r, label) = (&run.record, &run.variant);
            for (c, nm) in r.names.iter().enumerate() {
                let u = &r.units[c];
                let name = if label.is_empty() {
                    format!("{nm} [{u}]")
                } else {
                    format!("{nm} [{u}] ({label})")
                };
                let legend = match (label.is_empty(), r.names.len() > 1) {
                    (true, _) => format!("{nm} [{u}]"),
                    (false, true) => format!("{nm} {label}"),
                    (false, false) => label.clone(),
                };
                t = t.real(&name, &legend, u, Display::Plain, r.values[c].clone());
                y.push(name);
            }
        }
        t.with_plot(PlotHint {
            x: "time_s".into(),
            y,
            log_x: false,
            log_y: false,
        })
    }

    /// ISO 2631-1 metrics per acceleration channel of every run (empty without comfort).
    pub fn comfort(&self) -> Table {
        let rows = || {
            self.runs
                .iter()
                .flat_map(|run| run.comfort.iter().map(move |cc| (run, cc)))
        };
        let real = |f: fn(&AxisMetrics) -> f64| rows().map(|(_, cc)| f(&cc.metrics)).collect();
        let f4 = Display::Fixed(4);
        Table::new(
            "comfort",
            format!(
                "{}: ISO 2631-1 metrics of the simulated accelerations",
                self.model
            ),
        )
        .text(
            "variant",
            "variant",
            rows().map(|(run, _)| run.variant.clone()).collect(),
        )
        .text(
            "channel",
            "channel",
            rows()
                .map(|(run, cc)| run.record.names[cc.channel].clone())
                .collect(),
        )
        .text(
            "weighting",
            "weighting",
            rows().map(|(_, cc)| cc.weighting.name().into()).collect(),
        )
        .real("a_w", "a_w", "m/s²", f4, real(|m| m.a_w))
        .real("vdv", "VDV", "m/s^1.75", f4, real(|m| m.vdv))
        .real("mtvv", "MTVV", "m/s²", f4, real(|m| m.mtvv))
        .real(
            "crest_factor",
            "crest",
            "",
            Display::Fixed(2),
            real(|m| m.crest_factor),
        )
        .text(
            "reaction",
            "reaction (ISO 2631-1 C.2.3)",
            rows()
                .map(|(_, cc)| comfort_reactions(cc.metrics.a_w).join(" / "))
                .collect(),
        )
    }

    /// Located events of every run.
    pub fn events(&self) -> Table {
        let rows = || {
            self.runs
                .iter()
                .flat_map(|run| run.events.iter().map(move |e| (run, e)))
        };
        Table::new("events", format!("{}: located events", self.model))
            .text(
                "variant",
                "variant",
                rows().map(|(run, _)| run.variant.clone()).collect(),
            )
            .real(
                "time_s",
                "t",
                "s",
                Display::Fixed(9),
                rows().map(|(_, e)| e.time).collect(),
            )
            .text(
                "element",
                "element",
                rows()
                    .map(|(_, e)| e.element.clone().unwrap_or_else(|| "?".into()))
                    .collect(),
            )
            .text(
                "kind",
                "kind",
                rows().map(|(_, e)| e.kind.to_string()).collect(),
            )
    }
}

impl Tabular for SimulateResult {
    /// Statistics (the main table), the time series, comfort metrics and events.
    fn tables(&self) -> Vec<Table> {
        vec![
            self.statistics(),
            self.series(),
            self.comfort(),
            self.events(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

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
        let eq = model.equilibrium.as_ref().map(|e| e.displacement.clone());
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
}
