//! Order tracking: the steady-state response of outputs to on-board sources
//! ([`crate::excitation::Source`]) across a vehicle-speed range, per harmonic order and in total,
//! with the model's modes for a Campbell diagram.
//!
//! Each load shape of each harmonic is one force input of the prepared
//! [`FrequencyResponse`] (the modal hot path), evaluated once at the harmonic's frequencies over
//! all speeds; the amplitudes (speed-dependent: `m·e·ω²`, or constant: force variation) multiply
//! the gains.
//!
//! ```
//! use jounce::study::excite::ExciteRequest;
//! let model = jounce::model::presets::load("quarter-car").unwrap().unwrap();
//! let request = ExciteRequest {
//!     sources: vec!["imbalance:wheel=wheel,me=20g·cm".parse().unwrap()],
//!     speed_from: 10.0,
//!     speed_to: 40.0,
//!     speeds: 31,
//!     outputs: vec!["body.z".into()],
//!     ..ExciteRequest::default()
//! };
//! let r = request.run(&model).unwrap();
//! assert_eq!(r.orders.len(), 1);
//! assert_eq!(r.orders[0].frequency_hz.len(), 31);
//! ```

use std::f64::consts::PI;

use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use super::frf::Form;
use super::table::{Display, Meta, PlotHint, Table, Tabular};
use crate::error::{Error, Result};
use crate::excitation::pulses::Pulse;
use crate::excitation::{Harmonic, Operating, Source};
use crate::frequency::{c64, Excitation, FrequencyResponse, Method, Response};
use crate::model::Model;
use crate::study::limits;
use crate::study::simulate::{SimulateRequest, SimulateResult, SimulateRun};
use crate::time::inputs::ForceInput;

/// The phase relation between sources (corners).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phasing {
    /// The worst case per output: harmonics of different sources at one frequency add by
    /// magnitude (`Σ |Hᵢ Fᵢ|`, the bound of `|Σ Hᵢ Fᵢ|` reached when every phase aligns for that
    /// output), so the totals bound every phasing. The order tracks keep each source's own
    /// `phase=`. A time-domain run cannot align every output at once: it uses the sources' own
    /// phases, as [`Phasing::InPhase`].
    #[default]
    Worst,
    /// Each source keeps its own `phase=` (default 0: every corner in phase, the worst case
    /// for heave and wheel hop only; left/right in phase cancel roll).
    InPhase,
    /// Every source's phase drawn uniformly in [0, 2π) from ChaCha8 seeded with this value.
    Random(u64),
}

impl std::str::FromStr for Phasing {
    type Err = Error;

    /// `worst`, `inphase` or `random:SEED`.
    fn from_str(s: &str) -> Result<Phasing> {
        if s == "worst" || s == "worst-case" {
            return Ok(Phasing::Worst);
        }
        if s == "inphase" || s == "in-phase" {
            return Ok(Phasing::InPhase);
        }
        if let Some(seed) = s.strip_prefix("random:") {
            if let Ok(n) = seed.parse() {
                return Ok(Phasing::Random(n));
            }
        }
        Err(Error::invalid_with_help(
            "phasing",
            format!("`{s}` not understood"),
            "worst (magnitudes add per output), inphase (each source's phase=) or random:SEED (e.g. random:1)",
        ))
    }
}

/// What to compute.
#[derive(Debug, Clone)]
pub struct ExciteRequest {
    /// The sources, all acting together.
    pub sources: Vec<Source>,
    /// First vehicle speed, m/s.
    pub speed_from: f64,
    /// Last vehicle speed, m/s.
    pub speed_to: f64,
    /// Number of speeds (evenly spaced).
    pub speeds: usize,
    /// Output channels (empty: every DOF's displacement).
    pub outputs: Vec<String>,
    /// As named, velocity or acceleration.
    pub form: Form,
    /// Phase relation of the sources.
    pub phasing: Phasing,
    /// Frequency-response method.
    pub method: Method,
}

impl Default for ExciteRequest {
    fn default() -> Self {
        ExciteRequest {
            sources: Vec::new(),
            speed_from: 5.0,
            speed_to: 40.0,
            speeds: 141,
            outputs: Vec::new(),
            form: Form::AsNamed,
            phasing: Phasing::Worst,
            method: Method::Auto,
        }
    }
}

/// The response of one output to one harmonic across the speeds.
#[derive(Debug, Clone, Serialize)]
pub struct OrderCurve {
    /// Output name (with `d/dt` or `d²/dt²` for the velocity and acceleration forms).
    pub name: String,
    /// Unit of the response.
    pub unit: String,
    /// Amplitude per speed.
    pub magnitude: Vec<f64>,
    /// Phase per speed, degrees.
    pub phase_deg: Vec<f64>,
    /// Real part per speed.
    pub re: Vec<f64>,
    /// Imaginary part per speed.
    pub im: Vec<f64>,
}

/// One harmonic order of one source tracked against speed.
#[derive(Debug, Clone, Serialize)]
pub struct OrderTrack {
    /// Label, e.g. `tire fl ×2`.
    pub label: String,
    /// The source's name.
    pub source: String,
    /// Multiple of `reference`.
    pub order: f64,
    /// The rotation the order counts (`wheel`, `firing`).
    pub reference: String,
    /// Frequency per speed, Hz.
    pub frequency_hz: Vec<f64>,
    /// The source's force or moment amplitudes of this order, per load, per speed (e.g. the
    /// imbalance force `m·e·ω²`).
    pub loads: Vec<LoadAmplitude>,
    /// Response of each output.
    pub outputs: Vec<OrderCurve>,
}

/// The amplitude of one load (force or moment) of an order across the speeds.
#[derive(Debug, Clone, Serialize)]
pub struct LoadAmplitude {
    /// What it is, e.g. `imbalance force z at wheel_fl`.
    pub what: String,
    /// `N` or `N·m`.
    pub unit: String,
    /// `|amplitude|` per speed.
    pub amplitude: Vec<f64>,
}

/// Total of every order: RMS per speed (harmonics at one frequency added as phasors first).
#[derive(Debug, Clone, Serialize)]
pub struct TotalCurve {
    /// Output name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// RMS of the sum of all harmonics, per speed.
    pub rms: Vec<f64>,
}

/// A mode for the Campbell diagram (a horizontal line).
#[derive(Debug, Clone, Serialize)]
pub struct ModeLine {
    /// Undamped natural frequency, Hz.
    pub frequency_hz: f64,
    /// Damping ratio, if underdamped.
    pub damping_ratio: Option<f64>,
    /// DOF with the largest kinetic-energy fraction.
    pub dominant_dof: String,
}

/// Result of [`ExciteRequest::run`].
#[derive(Debug, Clone, Serialize)]
pub struct ExciteResult {
    /// Model name.
    pub model: String,
    /// Vehicle speeds, m/s.
    pub speed_mps: Vec<f64>,
    /// How the sources were phased.
    pub phasing: Phasing,
    /// Each source's phase as used, degrees.
    pub source_phase_deg: Vec<(String, f64)>,
    /// Every harmonic of every source.
    pub orders: Vec<OrderTrack>,
    /// The total per output.
    pub total: Vec<TotalCurve>,
    /// The model's modes.
    pub modes: Vec<ModeLine>,
    /// The frequency-response method used.
    pub method: String,
    /// What the user should know: source components the model cannot take (named with the
    /// source, the component and the missing DOF), how the phasing was applied.
    pub notes: Vec<String>,
}

impl ExciteRequest {
    /// Compute the order tracks, the totals and the modes.
    pub fn run(&self, model: &Model) -> Result<ExciteResult> {
        super::require_linearisation(model, "an excitation sweep")?;
        if self.sources.is_empty() {
            return Err(Error::invalid_with_help(
                "sources",
                "no source given",
                "add at least one, e.g. imbalance:wheel=wheel,me=20g·cm",
            ));
        }
        limits::non_negative("speed_from", self.speed_from)?;
        limits::non_negative("speed_to", self.speed_to)?;
        if self.speed_to < self.speed_from {
            return Err(Error::invalid_with_help(
                "speed_to",
                format!(
                    "the speed range {}..{} m/s runs backwards",
                    self.speed_from, self.speed_to
                ),
                "give the lower speed first",
            ));
        }
        if self.speeds == 0 {
            return Err(Error::invalid("speeds", "need at least one speed"));
        }
        let outputs = model.channels_or_dofs(&self.outputs, "outputs")?;
        let n_harm_guess = self.sources.len() * 8;
        limits::count(
            "speeds",
            &format!(
                "speeds × sources × outputs ({} × {} × {})",
                self.speeds,
                self.sources.len(),
                outputs.len()
            ),
            (self.speeds * n_harm_guess * outputs.len().max(1)) as f64,
            limits::MAX_POINTS as f64,
            "use fewer speeds, sources or outputs",
        )?;
        let speeds: Vec<f64> = if self.speeds == 1 {
            vec![self.speed_from]
        } else {
            (0..self.speeds)
                .map(|i| {
                    self.speed_from
                        + (self.speed_to - self.speed_from) * i as f64 / (self.speeds - 1) as f64
                })
                .collect()
        };
        let sources = self.phased_sources();
        let names = unique_names(&sources);
        let source_phase_deg = sources
            .iter()
            .zip(&names)
            .map(|(s, n)| (n.clone(), phase_of(s).to_degrees()))
            .collect();
        // harmonics[speed][source] → Vec<Harmonic>
        let n = speeds.len();
        let mut per_speed: Vec<Vec<Vec<Harmonic>>> = Vec::with_capacity(n);
        for (i, &v) in speeds.iter().enumerate() {
            let op = Operating {
                speed_mps: v,
                progress: if n == 1 {
                    0.0
                } else {
                    i as f64 / (n - 1) as f64
                },
            };
            let hs = sources
                .iter()
                .map(|s| s.harmonics(model, op))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            per_speed.push(hs);
        }
        let mut notes: Vec<String> = Vec::new();
        for (s, hs) in sources.iter().zip(&per_speed[0]) {
            for d in hs.iter().flat_map(|h| &h.dropped) {
                let note = format!("source `{}`: {d}", s.name());
                if !notes.contains(&note) {
                    notes.push(note);
                }
            }
        }
        let fr = FrequencyResponse::new(model)?;
        let chans: Vec<&crate::model::Channel> = outputs.iter().collect();
        let (k_form, prefix, per) = match self.form {
            Form::AsNamed => (0, "", ""),
            Form::Velocity => (1, "d/dt ", "/s"),
            Form::Acceleration => (2, "d²/dt² ", "/s²"),
        };
        let mut scratch = Response {
            frequency_hz: Vec::new(),
            names: Vec::new(),
            units: Vec::new(),
            values: Vec::new(),
            method: self.method,
        };
        let mut orders = Vec::new();
        let mut used = Method::Modal;
        // values[track][output][speed]
        let mut complex: Vec<Vec<Vec<c64>>> = Vec::new();
        for (si, source) in sources.iter().enumerate() {
            for (hi, h0) in per_speed[0][si].iter().enumerate() {
                let freqs: Vec<f64> = per_speed.iter().map(|p| p[si][hi].frequency_hz).collect();
                let mut vals = vec![vec![c64::new(0.0, 0.0); n]; chans.len()];
                for (li, load) in h0.loads.iter().enumerate() {
                    let exc = Excitation::Force {
                        generalized: load.generalized.clone(),
                    };
                    fr.response_into(&exc, &chans, &freqs, self.method, &mut scratch)?;
                    used = scratch.method;
                    for (o, row) in vals.iter_mut().enumerate() {
                        for (i, z) in row.iter_mut().enumerate() {
                            let amp = per_speed[i][si][hi].loads[li].amplitude;
                            *z += amp * scratch.values[o][i];
                        }
                    }
                }
                if k_form > 0 {
                    for row in vals.iter_mut() {
                        for (z, f) in row.iter_mut().zip(&freqs) {
                            let jw = c64::new(0.0, 2.0 * PI * f);
                            for _ in 0..k_form {
                                *z *= jw;
                            }
                        }
                    }
                }
                let curves = chans
                    .iter()
                    .zip(&vals)
                    .map(|(c, v)| OrderCurve {
                        name: format!("{prefix}{}", c.name),
                        unit: format!("{}{per}", c.unit),
                        magnitude: v.iter().map(|z| z.norm()).collect(),
                        phase_deg: v.iter().map(|z| z.im.atan2(z.re).to_degrees()).collect(),
                        re: v.iter().map(|z| z.re).collect(),
                        im: v.iter().map(|z| z.im).collect(),
                    })
                    .collect();
                for c in &vals {
                    limits::finite_result(
                        &format!("the response to {}", h0.label),
                        c.iter().map(|z| &z.re).chain(c.iter().map(|z| &z.im)),
                        "a harmonic sits on an undamped resonance",
                    )?;
                }
                complex.push(vals);
                let loads = h0
                    .loads
                    .iter()
                    .enumerate()
                    .map(|(li, l)| LoadAmplitude {
                        what: l.what.clone(),
                        unit: l.unit.to_string(),
                        amplitude: per_speed
                            .iter()
                            .map(|p| p[si][hi].loads[li].amplitude.norm())
                            .collect(),
                    })
                    .collect();
                orders.push(OrderTrack {
                    loads,
                    label: h0.label.replacen(&source.name(), &names[si], 1),
                    source: names[si].clone(),
                    order: h0.order,
                    reference: h0.reference.to_string(),
                    frequency_hz: freqs,
                    outputs: curves,
                });
            }
        }
        let total = chans
            .iter()
            .enumerate()
            .map(|(o, c)| TotalCurve {
                name: format!("{prefix}{}", c.name),
                unit: format!("{}{per}", c.unit),
                rms: (0..n)
                    .map(|i| {
                        let items: Vec<(f64, c64)> = orders
                            .iter()
                            .zip(&complex)
                            .map(|(t, v)| (t.frequency_hz[i], v[o][i]))
                            .collect();
                        if self.phasing == Phasing::Worst {
                            total_rms_worst(&items)
                        } else {
                            total_rms(&items)
                        }
                    })
                    .collect(),
            })
            .collect();
        let modes = match crate::modal::modes(model) {
            Ok(m) => m
                .modes
                .iter()
                .map(|m| ModeLine {
                    frequency_hz: m.undamped_hz,
                    damping_ratio: m.damping_ratio,
                    dominant_dof: m.dominant_dof.clone(),
                })
                .collect(),
            Err(_) => Vec::new(),
        };
        Ok(ExciteResult {
            model: model.name().to_string(),
            speed_mps: speeds,
            phasing: self.phasing,
            source_phase_deg,
            orders,
            total,
            modes,
            method: match used {
                Method::Direct => "direct".into(),
                _ => "modal".into(),
            },
            notes,
        })
    }
}

impl ExciteRequest {
    /// The sources with their phases as [`Self::phasing`] sets them.
    fn phased_sources(&self) -> Vec<Source> {
        match self.phasing {
            Phasing::Worst | Phasing::InPhase => self.sources.clone(),
            Phasing::Random(seed) => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                self.sources
                    .iter()
                    .map(|s| {
                        let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                        s.clone().with_phase(2.0 * PI * u)
                    })
                    .collect()
            }
        }
    }

    /// The sources at one operating point as time-domain force inputs: every load of every
    /// harmonic becomes a [`ForceInput`] with the harmonic pulse `|A|·cos(2πft + arg A)` (the
    /// phasor the order tracking uses), running from before t = 0 so that it is a plain
    /// cosine from the start. `speed_mps` is the vehicle speed; a run-up (`rpm=A..B`) is taken
    /// at `progress` (0 = its start, 1 = its end).
    pub fn forces_at(
        &self,
        model: &Model,
        speed_mps: f64,
        progress: f64,
    ) -> Result<Vec<ForceInput>> {
        limits::non_negative("speed", speed_mps)?;
        if !(0.0..=1.0).contains(&progress) {
            return Err(Error::invalid("progress", "must lie in 0…1"));
        }
        let op = Operating {
            speed_mps,
            progress,
        };
        let mut out = Vec::new();
        let sources = self.phased_sources();
        let names = unique_names(&sources);
        for (s, name) in sources.iter().zip(&names) {
            for mut h in s.harmonics(model, op)? {
                h.label = h.label.replacen(&s.name(), name, 1);
                let f = h.frequency_hz;
                for l in h.loads {
                    if l.amplitude.norm() == 0.0 || f <= 0.0 {
                        continue;
                    }
                    // F·sin(ω(t − at)) = F·cos(ωt + φ) for ω·at = −(φ + π/2) (mod 2π); at in
                    // (−T, 0] so the pulse is on for every t ≥ 0.
                    let phi = l.amplitude.im.atan2(l.amplitude.re);
                    let at = -(phi + PI / 2.0).rem_euclid(2.0 * PI) / (2.0 * PI * f);
                    out.push(ForceInput {
                        label: format!("{}: {}", h.label, l.what),
                        generalized: l.generalized,
                        pulse: Pulse::Harmonic {
                            force: l.amplitude.norm(),
                            frequency: f,
                            at,
                        },
                    });
                }
            }
        }
        Ok(out)
    }

    /// What a time-domain run of these sources should say about its phasing: `worst` has no
    /// single time history (each output lines up differently), so the run uses the sources'
    /// own phases, as `inphase`.
    pub fn simulate_note(&self) -> Option<String> {
        (self.phasing == Phasing::Worst && self.sources.len() > 1).then(|| {
            "phasing worst bounds the order-tracking totals only; this time-domain run uses each \
             source's own phase= (as --phasing inphase)"
                .to_string()
        })
    }

    /// [`Self::simulate`] as a whole [`SimulateResult`] (what `jounce simulate --source` and
    /// `jounce excite --simulate` write), its note saying how the phasing was applied and, for
    /// a nonlinear model, that the laws were evaluated.
    pub fn simulate_result(
        &self,
        model: &Model,
        speed_mps: f64,
        progress: f64,
        sim: &SimulateRequest,
        progress_of_run: &mut dyn FnMut(f64),
    ) -> Result<SimulateResult> {
        let run = self.simulate(model, speed_mps, progress, sim, progress_of_run)?;
        let notes: Vec<String> = [
            model
                .is_nonlinear()
                .then(|| super::simulate::NONLINEAR_NOTE.to_string()),
            self.simulate_note(),
        ]
        .into_iter()
        .flatten()
        .collect();
        Ok(SimulateResult {
            model: model.name().to_string(),
            note: (!notes.is_empty()).then(|| notes.join("; ")),
            runs: vec![run],
        })
    }

    /// A time-domain simulation with the sources running at one vehicle speed (a run-up taken
    /// at `progress`), added to whatever inputs `sim` has (a road, forces), and ISO 2631 comfort
    /// of the recorded accelerations when `sim.comfort` asks for it. The run starts at rest in
    /// the static equilibrium: leave the start-up out of the metrics with `skip`.
    pub fn simulate(
        &self,
        model: &Model,
        speed_mps: f64,
        progress: f64,
        sim: &SimulateRequest,
        progress_of_run: &mut dyn FnMut(f64),
    ) -> Result<SimulateRun> {
        if self.sources.is_empty() {
            return Err(Error::invalid_with_help(
                "sources",
                "no source given",
                "add at least one, e.g. imbalance:wheel=wheel,me=20g·cm",
            ));
        }
        sim.validate()?;
        super::require_static_start(model)?;
        let spec = sim.sim_spec(model)?;
        let mut inputs = sim.inputs(model)?;
        inputs
            .forces
            .extend(self.forces_at(model, speed_mps, progress)?);
        let record = crate::time::simulate::simulate(model, &inputs, &spec, progress_of_run)?;
        let comfort = match &sim.comfort {
            Some(c) => super::simulate::comfort_of(&record, c)?,
            None => Vec::new(),
        };
        let events = super::simulate::named_events(model, &record);
        Ok(SimulateRun {
            variant: format!("sources at {speed_mps} m/s"),
            record,
            comfort,
            events,
        })
    }
}

/// Each source's name, made unique: a name that two sources share gets ` #N`, N the source's
/// position (1-based) in the request (`engine #1`, `engine #2`).
fn unique_names(sources: &[Source]) -> Vec<String> {
    let names: Vec<String> = sources.iter().map(Source::name).collect();
    names
        .iter()
        .enumerate()
        .map(|(i, n)| match names.iter().filter(|m| *m == n).count() {
            1 => n.clone(),
            _ => format!("{n} #{}", i + 1),
        })
        .collect()
}

fn phase_of(s: &Source) -> f64 {
    match s {
        Source::Tire(t) => t.phase,
        Source::Imbalance(i) => i.phase,
        Source::Shaft(x) => x.phase,
        Source::UJoint(u) => u.phase,
        Source::Engine(e) => e.phase,
    }
}

/// RMS of a sum of harmonics `(frequency, complex amplitude)`: those at one frequency are added
/// as phasors, then `sqrt(Σ |X|²/2)` over the distinct frequencies (a static term, at 0 Hz,
/// counts `|X|²`).
pub fn total_rms(items: &[(f64, c64)]) -> f64 {
    let mut groups: Vec<(f64, c64)> = Vec::new();
    for &(f, z) in items {
        match groups
            .iter_mut()
            .find(|(g, _)| (g - f).abs() <= 1e-9 * f.abs().max(1e-9))
        {
            Some((_, s)) => *s += z,
            None => groups.push((f, z)),
        }
    }
    groups
        .iter()
        .map(|(f, z)| {
            if *f == 0.0 {
                z.norm_sqr()
            } else {
                z.norm_sqr() / 2.0
            }
        })
        .sum::<f64>()
        .sqrt()
}

/// RMS of a sum of harmonics in the worst phasing: those at one frequency add by magnitude
/// (`Σ |X|`, every phase aligned), then `sqrt(Σ |X|²/2)` over the distinct frequencies as in
/// [`total_rms`].
pub fn total_rms_worst(items: &[(f64, c64)]) -> f64 {
    let aligned: Vec<(f64, c64)> = items
        .iter()
        .map(|&(f, z)| (f, c64::new(z.norm(), 0.0)))
        .collect();
    total_rms(&aligned)
}

impl ExciteResult {
    /// Speed at which order track `t` has its largest amplitude of output `o` (m/s) and that
    /// amplitude.
    pub fn peak(&self, t: usize, o: usize) -> (f64, f64) {
        let m = &self.orders[t].outputs[o].magnitude;
        let i = (0..m.len())
            .max_by(|&a, &b| m[a].total_cmp(&m[b]))
            .unwrap_or(0);
        (self.speed_mps[i], m[i])
    }
}

impl Tabular for ExciteResult {
    /// Three tables: `excite` (per speed and order: frequency, the source's largest force and
    /// largest moment amplitude of that order, amplitude and phase of every output), `excite-total` (per speed: RMS of all orders per output) and `excite-modes`.
    fn tables(&self) -> Vec<Table> {
        let meta = |t: Table| {
            t.with_meta("model", Meta::Text(self.model.clone()))
                .with_meta("method", Meta::Text(self.method.clone()))
                .with_meta(
                    "phasing",
                    Meta::Text(match self.phasing {
                        Phasing::Worst => "worst".into(),
                        Phasing::InPhase => "inphase".into(),
                        Phasing::Random(s) => format!("random:{s}"),
                    }),
                )
        };
        let n = self.speed_mps.len();
        let rows = n * self.orders.len();
        let mut speed = Vec::with_capacity(rows);
        let mut kmh = Vec::with_capacity(rows);
        let mut label = Vec::with_capacity(rows);
        let mut freq = Vec::with_capacity(rows);
        let mut force = Vec::with_capacity(rows);
        let mut moment = Vec::with_capacity(rows);
        for t in &self.orders {
            // The largest force and the largest moment amplitude of the order (none: absent).
            let largest = |unit: &str, i: usize| {
                (t.loads.iter())
                    .filter(|l| l.unit == unit)
                    .map(|l| l.amplitude[i])
                    .reduce(f64::max)
            };
            for i in 0..n {
                speed.push(self.speed_mps[i]);
                kmh.push(self.speed_mps[i] * 3.6);
                label.push(t.label.clone());
                freq.push(t.frequency_hz[i]);
                force.push(largest("N", i));
                moment.push(largest("N·m", i));
            }
        }
        let description = format!(
            "{}: response to {} harmonic(s) of on-board sources at {} speeds {:.2}…{:.2} m/s",
            self.model,
            self.orders.len(),
            n,
            self.speed_mps.first().copied().unwrap_or(0.0),
            self.speed_mps.last().copied().unwrap_or(0.0),
        );
        let mut main = meta(Table::new("excite", description))
            .real("speed_mps", "speed", "m/s", Display::Significant(5), speed)
            .real("speed_kmh", "speed", "km/h", Display::Significant(5), kmh)
            .text("order", "order", label)
            .real(
                "frequency_hz",
                "frequency",
                "Hz",
                Display::Significant(5),
                freq,
            )
            .optional(
                "source_force [N]",
                "source force",
                "N",
                Display::Sci(4),
                force,
            )
            .optional(
                "source_moment [N·m]",
                "source moment",
                "N·m",
                Display::Sci(4),
                moment,
            );
        let n_out = self.orders.first().map_or(0, |t| t.outputs.len());
        for o in 0..n_out {
            let c0 = &self.orders[0].outputs[o];
            let mag: Vec<f64> = self
                .orders
                .iter()
                .flat_map(|t| t.outputs[o].magnitude.iter().copied())
                .collect();
            let ph: Vec<f64> = self
                .orders
                .iter()
                .flat_map(|t| t.outputs[o].phase_deg.iter().copied())
                .collect();
            main = main
                .real(
                    &format!("{}:amplitude [{}]", c0.name, c0.unit),
                    &format!("{} amplitude", c0.name),
                    &c0.unit,
                    Display::Sci(3),
                    mag,
                )
                .real(
                    &format!("{}:phase [deg]", c0.name),
                    &format!("{} phase", c0.name),
                    "deg",
                    Display::Fixed(1),
                    ph,
                );
        }
        let mut total = meta(Table::new(
            "excite-total",
            format!("{}: RMS of all orders together per speed", self.model),
        ))
        .real(
            "speed_mps",
            "speed",
            "m/s",
            Display::Significant(5),
            self.speed_mps.clone(),
        )
        .real(
            "speed_kmh",
            "speed",
            "km/h",
            Display::Significant(5),
            self.speed_mps.iter().map(|v| v * 3.6).collect(),
        );
        let mut y = Vec::new();
        for c in &self.total {
            let name = format!("{}:rms [{}]", c.name, c.unit);
            total = total.real(
                &name,
                &format!("{} RMS", c.name),
                &c.unit,
                Display::Sci(3),
                c.rms.clone(),
            );
            y.push(name);
        }
        let total = total.with_plot(PlotHint {
            x: "speed_kmh".into(),
            y,
            log_x: false,
            log_y: true,
        });
        let modes = meta(Table::new(
            "excite-modes",
            format!("{}: modes (Campbell lines)", self.model),
        ))
        .integer("mode", "mode", (1..=self.modes.len() as i64).collect())
        .real(
            "frequency_hz",
            "frequency",
            "Hz",
            Display::Significant(4),
            self.modes.iter().map(|m| m.frequency_hz).collect(),
        )
        .optional(
            "damping_ratio",
            "damping ratio",
            "",
            Display::Significant(3),
            self.modes.iter().map(|m| m.damping_ratio).collect(),
        )
        .text(
            "dominant_dof",
            "dominant DOF",
            self.modes.iter().map(|m| m.dominant_dof.clone()).collect(),
        );
        vec![main, total, modes]
    }
}
