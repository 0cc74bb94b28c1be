//! `jounce simulate`: time-domain response to a road at speed and to force inputs.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use jounce::comfort::assessment::comfort_reactions;
use jounce::comfort::filter::WeightingFilter;
use jounce::comfort::metrics::{Accumulator, AxisMetrics};
use jounce::comfort::weighting::Weighting;
use jounce::excitation::pulses::Pulse;
use jounce::frequency::Excitation;
use jounce::road::shapes::Shape;
use jounce::road::synth::{synthesize, SynthMethod, SynthSpec};
use jounce::time::inputs::{ForceInput, Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{channel_names, simulate, Method, SimResult, SimSpec};
use jounce::units::Dimension;
use jounce::Model;
use serde_json::json;

use crate::frf::{force_point, quantity};
use crate::io::{csv_string, load_model, name_list, write_output, CliError, Table};
use crate::plot::{self, Curve, PlotSpec};
use crate::road::{parse_tracks, psd_arg, read_profile};
use crate::Format;

#[derive(Args)]
pub struct SimulateArgs {
    /// Model file or preset name.
    pub model: String,
    /// Road: a shape (`sine:wavelength=4.5m,amplitude=50mm`, `bump:half-sine,height=10cm,length=0.5m,at=5m`,
    /// `step:height=10cm,at=1m`, `chirp:amplitude=10mm,from=40m,to=2m,length=2000m`, sums with +),
    /// a spectrum to synthesise (`iso8608:C`, `sayers:…`, `wong:…`; see --seed, --tracks),
    /// or a measured profile `file:PATH.csv` (x, z[, z_right] columns).
    #[arg(long)]
    pub road: Option<String>,
    /// Right track, when it differs from the left (same forms as --road).
    #[arg(long)]
    pub road_right: Option<String>,
    /// Scale the right track by this factor (e.g. 0.8).
    #[arg(long)]
    pub right_scale: Option<f64>,
    /// Speed, e.g. 72km/h; `A..B` ramps linearly from A to B over the duration.
    #[arg(long)]
    pub speed: Option<String>,
    /// Road distance of the leading contact at t = 0 (default 0).
    #[arg(long)]
    pub start: Option<String>,
    /// Seed of a synthesised road.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Track relation of a synthesised road: identical, independent, coherent:a=METRES.
    #[arg(long, default_value = "identical")]
    pub tracks: String,
    /// Force input `BODY[.POINT][:x|y|z]=PULSE`, e.g. `body:z=sine:force=2kN,duration=0.1s,at=1s`
    /// or `wheel_fl=harmonic:force=200N,frequency=12Hz` (repeatable).
    #[arg(long)]
    pub force: Vec<String>,
    /// Simulated time, e.g. 20s.
    #[arg(long)]
    pub duration: String,
    /// exact (linear models), rk4, dopri5 or central; auto picks exact for a linear model and
    /// dopri5 for a nonlinear one.
    #[arg(long, default_value = "auto")]
    pub method: String,
    /// Integration step of exact, rk4 and central (default 1 ms); for dopri5 the output step.
    #[arg(long)]
    pub dt: Option<String>,
    /// Output interval (default: --dt); a multiple of --dt for the fixed-step methods.
    #[arg(long)]
    pub output_dt: Option<String>,
    /// Relative tolerance of dopri5.
    #[arg(long, default_value_t = 1e-6)]
    pub rtol: f64,
    /// Absolute tolerance of dopri5 (m, m/s).
    #[arg(long, default_value_t = 1e-9)]
    pub atol: f64,
    /// Largest dopri5 step, e.g. 5ms (default: the inputs' shortest time scale — a bump's
    /// length/8 or a sine's wavelength/10 over the speed, a pulse's duration/8 — so no input
    /// feature is stepped over; steps also land on every input corner).
    #[arg(long)]
    pub max_step: Option<String>,
    /// Channel to record (repeatable); default: every DOF. `ELEMENT.load` is the total force.
    #[arg(long)]
    pub output: Vec<String>,
    /// Initial condition relative to the static equilibrium, `DOF=VALUE` or `DOF.vel=VALUE`
    /// (repeatable), e.g. `body.z=5cm`.
    #[arg(long)]
    pub initial: Vec<String>,
    /// Also list the located events (lift-off, stop contact).
    #[arg(long)]
    pub events: bool,
    /// Settling band as a fraction of the change (default 0.02).
    #[arg(long, default_value_t = 0.02)]
    pub settling_band: f64,
    /// ISO 2631-1 metrics of every acceleration channel (a_w, VDV, MTVV, crest factor, comfort
    /// reaction), weighted wk (z), wd (x, y), we (roll, pitch, yaw) unless --weighting is given;
    /// the sample rate is 1/--output-dt.
    #[arg(long)]
    pub comfort: bool,
    /// Weighting for --comfort (wk, wd, wf, wc, we, wj, wb, wm).
    #[arg(long)]
    pub weighting: Option<String>,
    /// Start-up time left out of the --comfort metrics, e.g. 2s (default 0).
    #[arg(long)]
    pub comfort_skip: Option<String>,
    /// Parameter family: `KEY=v1,v2,…` (ELEMENT.damping, ELEMENT.stiffness, BODY.mass, several
    /// keys joined by +), one run per value, overlaid in the plot.
    #[arg(long)]
    pub vary: Option<String>,
    /// Summary format (table, json, csv); with --out FILE.csv the time series is written there.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write the time series to this file: CSV (`time_s`, then one column per channel), or
    /// Parquet for a `.parquet` path (builds with the `parquet` feature).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the channels against time to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// A road given as a spectrum to synthesise (rather than a shape or a file).
fn is_spectrum(spec: &str) -> bool {
    ["iso8608:", "sayers:", "wong:", "table:"]
        .iter()
        .any(|p| spec.starts_with(p))
}

fn road_profile(
    spec: &str,
    a: &SimulateArgs,
    length: f64,
    right: bool,
) -> Result<Profile, CliError> {
    if let Some(path) = spec.strip_prefix("file:") {
        let pf = read_profile(Path::new(path), None)?;
        let k = if right && pf.tracks.len() > 1 { 1 } else { 0 };
        // Measured elevations are absolute (hundreds of metres above sea level): the car starts
        // in equilibrium on a level road at 0, so each track is taken relative to its first
        // sample.
        let z0 = pf.tracks[k].1[0];
        return Ok(Profile::Sampled {
            x0: pf.x[0],
            dx: pf.dx,
            z: pf.tracks[k].1.iter().map(|z| z - z0).collect(),
        });
    }
    if is_spectrum(spec) {
        let psd = psd_arg(spec)?;
        let dx = 0.05;
        let len = (length * 1.05 + 10.0).max(20.0);
        let prof = synthesize(
            &psd,
            &SynthSpec {
                length: len,
                dx,
                band: (0.011, 0.5 / dx),
                seed: a.seed,
                tracks: parse_tracks(&a.tracks)?,
                method: SynthMethod::InverseFft,
            },
        )
        .map_err(|e| CliError::new(format!("error: --road: {e}")))?;
        // Relative to the first sample, like measured profiles: no step at t = 0 (a constant
        // offset changes nothing else).
        let z = if right { prof.right } else { prof.left };
        let z0 = z.first().copied().unwrap_or(0.0);
        return Ok(Profile::Sampled {
            x0: 0.0,
            dx,
            z: z.iter().map(|v| v - z0).collect(),
        });
    }
    let shape = Shape::parse(spec).map_err(|e| CliError::new(format!("error: --road: {e}")))?;
    Ok(Profile::Shape(shape))
}

fn speed_arg(s: &str, duration: f64) -> Result<SpeedProfile, CliError> {
    if let Some((a, b)) = s.split_once("..") {
        // A unit written once at the end applies to both ends.
        let unit: String = b
            .trim_start_matches(|c: char| c.is_ascii_digit() || c == '.' || c == '-')
            .to_string();
        let a_txt = if a.trim().chars().all(|c| c.is_ascii_digit() || c == '.') {
            format!("{a}{unit}")
        } else {
            a.to_string()
        };
        let v0 = quantity(&a_txt, Dimension::Speed, "speed")?;
        let v1 = quantity(b, Dimension::Speed, "speed")?;
        if v0 < 0.0 || v1 < 0.0 {
            return Err(CliError::new("error: --speed must not be negative"));
        }
        return Ok(SpeedProfile::Accelerating {
            v0,
            accel: (v1 - v0) / duration,
        });
    }
    let v = quantity(s, Dimension::Speed, "speed")?;
    if v < 0.0 {
        return Err(CliError::new("error: --speed must not be negative"));
    }
    Ok(SpeedProfile::Constant(v))
}

fn build_inputs(model: &Model, a: &SimulateArgs, duration: f64) -> Result<Inputs, CliError> {
    let road = match &a.road {
        None => {
            if a.speed.is_some() || a.road_right.is_some() {
                return Err(CliError::new(
                    "error: --speed and --road-right need a --road\n  = help: e.g. --road bump:half-sine,height=10cm,length=0.5m,at=5m",
                ));
            }
            None
        }
        Some(r) => {
            if model.contacts.is_empty() {
                return Err(CliError::new(
                    "error: --road: the model has no road contacts\n  = help: drive it with --force instead",
                ));
            }
            let speed = match &a.speed {
                Some(s) => speed_arg(s, duration)?,
                None => {
                    return Err(CliError::new(
                        "error: --road needs a --speed, e.g. --speed 36km/h",
                    ))
                }
            };
            let (dist, _) = speed.at(duration);
            let wheelbase = {
                let xs = model.contacts.iter().map(|c| c.x);
                xs.clone().fold(f64::NEG_INFINITY, f64::max) - xs.fold(f64::INFINITY, f64::min)
            };
            let start = match &a.start {
                Some(s) => quantity(s, Dimension::Length, "start")?,
                None => 0.0,
            };
            let length = start + dist + wheelbase;
            let left = road_profile(r, a, length, false)?;
            let mut right = match &a.road_right {
                Some(rr) => road_profile(rr, a, length, true)?,
                // A file or a synthesised road has its own right track.
                None if r.starts_with("file:") || is_spectrum(r) => {
                    road_profile(r, a, length, true)?
                }
                None => left.clone(),
            };
            if let Some(k) = a.right_scale {
                right = Profile::Scaled(Box::new(right), k);
            }
            Some(RoadInput {
                left,
                right,
                speed,
                start,
            })
        }
    };
    let mut forces = Vec::new();
    for f in &a.force {
        let (target, pulse) = f.split_once('=').ok_or_else(|| {
            CliError::new(format!(
                "error: --force `{f}`: write TARGET=PULSE, e.g. body:z=sine:force=2kN,duration=0.1s"
            ))
        })?;
        let (bi, pos, dir, _) = force_point(model, target, "--force")?;
        let Excitation::Force { generalized } = Excitation::force_at(model, bi, pos, dir) else {
            unreachable!("force_at returns a force excitation")
        };
        let pulse =
            Pulse::parse(pulse).map_err(|e| CliError::new(format!("error: --force: {e}")))?;
        forces.push(ForceInput {
            label: format!("force:{target}"),
            generalized,
            pulse,
        });
    }
    Ok(Inputs { road, forces })
}

fn initial_state(model: &Model, items: &[String]) -> Result<Option<Vec<f64>>, CliError> {
    if items.is_empty() {
        return Ok(None);
    }
    let n = model.n_dofs();
    let mut x = vec![0.0; 2 * n];
    if let Some(eq) = &model.equilibrium {
        x[..n].copy_from_slice(&eq.displacement);
    }
    for it in items {
        let (name, value) = it.split_once('=').ok_or_else(|| {
            CliError::new(format!(
                "error: --initial `{it}`: write DOF=VALUE, e.g. body.z=5cm"
            ))
        })?;
        let (dof, vel) = match name.strip_suffix(".vel") {
            Some(d) => (d, true),
            None => (name, false),
        };
        let i = model.dof_index(dof).ok_or_else(|| {
            CliError::new(format!(
                "error: --initial: no DOF `{dof}`\n  = help: DOFs: {}",
                name_list(model.dofs.iter().map(|d| d.name.as_str()))
            ))
        })?;
        let rot = model.dofs[i].dof.is_rotation();
        let v = if rot {
            value
                .trim_end_matches("rad/s")
                .trim_end_matches("rad")
                .trim()
                .parse::<f64>()
                .map_err(|_| {
                    CliError::new(format!(
                        "error: --initial {name}: `{value}` is not a number (rad or rad/s)"
                    ))
                })?
        } else if vel {
            quantity(value, Dimension::Speed, "initial")?
        } else {
            quantity(value, Dimension::Length, "initial")?
        };
        if vel {
            x[n + i] += v;
        } else {
            x[i] += v;
        }
    }
    Ok(Some(x))
}

fn method_arg(a: &SimulateArgs, model: &Model) -> Result<Method, CliError> {
    let name = match a.method.as_str() {
        "auto" if model.is_nonlinear() => "dopri5",
        "auto" => "exact",
        m => m,
    };
    Ok(match name {
        "exact" => Method::Exact,
        "rk4" => Method::Rk4,
        "central" => Method::Central,
        "dopri5" => {
            let max_step = match &a.max_step {
                Some(s) => quantity(s, Dimension::Time, "max-step")?,
                None => f64::INFINITY,
            };
            if !(a.rtol > 0.0 && a.atol > 0.0 && max_step > 0.0) {
                return Err(CliError::new(
                    "error: --rtol, --atol and --max-step must be positive",
                ));
            }
            Method::Dopri5(Tolerance {
                rtol: a.rtol,
                atol: a.atol,
                max_step,
            })
        }
        m => {
            return Err(CliError::new(format!(
                "error: --method `{m}`: use auto, exact, rk4, dopri5 or central"
            )))
        }
    })
}

fn run_one(model: &Model, a: &SimulateArgs, show_progress: bool) -> Result<SimResult, CliError> {
    let duration = quantity(&a.duration, Dimension::Time, "duration")?;
    let dt = match &a.dt {
        Some(s) => quantity(s, Dimension::Time, "dt")?,
        None => 1e-3,
    };
    let output_dt = match &a.output_dt {
        Some(s) => quantity(s, Dimension::Time, "output-dt")?,
        None => dt,
    };
    let method = method_arg(a, model)?;
    let inputs = build_inputs(model, a, duration)?;
    let outputs = if a.output.is_empty() {
        model.dof_names()
    } else {
        let known = channel_names(model);
        for o in &a.output {
            if !known.contains(o) {
                return Err(CliError::new(format!(
                    "error: --output: no channel `{o}`\n  = help: list them with `jounce channels {}`; ELEMENT.load is the total element force",
                    a.model
                )));
            }
        }
        a.output.clone()
    };
    let spec = SimSpec {
        duration,
        dt,
        output_dt,
        method,
        outputs,
        initial: initial_state(model, &a.initial)?,
        settling_band: a.settling_band,
    };
    let bar = if show_progress && std::io::stderr().is_terminal() {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let started = std::time::Instant::now();
    let mut progress = |f: f64| {
        if let Some(b) = &bar {
            // Only show the bar once the run is visibly long.
            if started.elapsed().as_secs_f64() > 0.5 {
                b.set_position((f * 1000.0) as u64);
            }
        }
    };
    let r = simulate(model, &inputs, &spec, &mut progress)
        .map_err(|e| CliError::new(format!("{}: error: {e}", a.model)));
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    r
}

/// ISO 2631-1 metrics of the acceleration channels of a run: (channel index, weighting, metrics).
fn comfort_of(
    r: &SimResult,
    a: &SimulateArgs,
) -> Result<Vec<(usize, Weighting, AxisMetrics)>, CliError> {
    if !a.comfort {
        return Ok(vec![]);
    }
    let fs = 1.0 / (r.time.get(1).copied().unwrap_or(1.0) - r.time[0]);
    let skip = match &a.comfort_skip {
        Some(s) => quantity(s, Dimension::Time, "comfort-skip")?,
        None => 0.0,
    };
    let forced = match &a.weighting {
        Some(w) => Some(Weighting::parse(w).ok_or_else(|| {
            CliError::new(format!(
                "error: --weighting `{w}`: use wk, wd, wf, wc, we, wj, wb or wm"
            ))
        })?),
        None => None,
    };
    let mut out = Vec::new();
    for (c, name) in r.names.iter().enumerate() {
        let Some(base) = name.strip_suffix(".acc") else {
            continue;
        };
        let w = forced.unwrap_or(match base.rsplit('.').next() {
            Some("x") | Some("y") => Weighting::Wd,
            Some("roll") | Some("pitch") | Some("yaw") => Weighting::We,
            _ => Weighting::Wk,
        });
        let filter = WeightingFilter::new(w, fs).map_err(|e| {
            CliError::new(format!(
                "error: --comfort: {e}\n  = help: use --output-dt 1ms or smaller"
            ))
        })?;
        let mut acc = Accumulator::new(filter, 1.0, skip);
        for v in &r.values[c] {
            acc.push(*v);
        }
        out.push((c, w, acc.finish()));
    }
    if out.is_empty() {
        return Err(CliError::new(
            "error: --comfort: no acceleration channel among the outputs\n  = help: add e.g. --output seat_driver.z.acc",
        ));
    }
    Ok(out)
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.4}"))
}

pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let model = &loaded.model;
    let runs: Vec<(String, Model)> = match &a.vary {
        None => vec![(String::new(), model.clone())],
        Some(v) => crate::family::variants(&a.model, model, v)?,
    };
    let mut results = Vec::new();
    for (label, m) in &runs {
        results.push((label.clone(), run_one(m, a, runs.len() == 1)?));
    }
    let input_path = loaded.path.as_deref();

    // Time series.
    let parquet = a
        .out
        .as_ref()
        .and_then(|p| p.extension())
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    if let (Some(out), true) = (&a.out, parquet) {
        let r0 = &results[0].1;
        let mut cols: Vec<(String, &[f64])> = vec![("time_s".to_string(), &r0.time[..])];
        for (label, r) in &results {
            for (c, nm) in r.names.iter().enumerate() {
                let name = if label.is_empty() {
                    format!("{nm} [{}]", r.units[c])
                } else {
                    format!("{nm} [{}] ({label})", r.units[c])
                };
                cols.push((name, &r.values[c][..]));
            }
        }
        crate::parquet_out::write(out, &cols, input_path)?;
    } else if let Some(out) = &a.out {
        let r0 = &results[0].1;
        let mut header = vec!["time_s".to_string()];
        for (label, r) in &results {
            for (nm, u) in r.names.iter().zip(&r.units) {
                header.push(if label.is_empty() {
                    format!("{nm} [{u}]")
                } else {
                    format!("{nm} [{u}] ({label})")
                });
            }
        }
        let rows: Vec<Vec<String>> = (0..r0.time.len())
            .map(|k| {
                let mut row = vec![format!("{}", r0.time[k])];
                for (_, r) in &results {
                    for v in &r.values {
                        row.push(format!("{}", v[k]));
                    }
                }
                row
            })
            .collect();
        write_output(Some(out), &csv_string(&header, &rows)?, input_path)?;
    }
    if let Some(p) = &a.plot {
        let mut curves = Vec::new();
        for (label, r) in &results {
            for (c, nm) in r.names.iter().enumerate() {
                curves.push(Curve {
                    label: match (label.is_empty(), r.names.len() > 1) {
                        (true, _) => format!("{nm} [{}]", r.units[c]),
                        (false, true) => format!("{nm} {label}"),
                        (false, false) => label.clone(),
                    },
                    unit: r.units[c].clone(),
                    x: r.time.clone(),
                    y: r.values[c].clone(),
                    phase_deg: None,
                });
            }
        }
        let r0 = &results[0].1;
        let units: Vec<&String> = r0.units.iter().collect();
        let same_unit = units.windows(2).all(|w| w[0] == w[1]);
        let y_label = if r0.names.len() == 1 {
            format!("{} [{}]", r0.names[0], r0.units[0])
        } else if same_unit {
            format!("response [{}]", r0.units[0])
        } else {
            "response [SI units, see legend]".into()
        };
        plot::write(
            p,
            &PlotSpec {
                title: format!("{} — {} simulation", model.name, r0.method),
                x_label: "time [s]".into(),
                y_label,
                log_x: false,
                log_y: false,
                phase_panel: false,
            },
            &curves,
            input_path,
        )?;
    }

    let nonlinear_note = model.is_nonlinear().then_some(
        "nonlinear laws evaluated in the time domain; channels are deviations from the static equilibrium",
    );
    let comforts: Vec<Vec<(usize, Weighting, AxisMetrics)>> = results
        .iter()
        .map(|(_, r)| comfort_of(r, a))
        .collect::<Result<_, _>>()?;
    match a.format {
        Format::Json => {
            let runs_json: Vec<serde_json::Value> = results
                .iter()
                .zip(&comforts)
                .map(|((label, r), cm)| {
                    let mut outputs = serde_json::Map::new();
                    for (c, nm) in r.names.iter().enumerate() {
                        let s = &r.stats[c];
                        outputs.insert(
                            nm.clone(),
                            json!({
                                "unit": r.units[c],
                                "min": s.min, "max": s.max, "mean": s.mean, "rms": s.rms,
                                "peak_to_peak": s.peak_to_peak, "final": s.final_value,
                                "peak_time_s": s.peak_time,
                                "overshoot_percent": s.overshoot_percent,
                                "settling_time_s": s.settling_time,
                            }),
                        );
                    }
                    for (c, w, m) in cm {
                        if let Some(o) = outputs.get_mut(&r.names[*c]).and_then(|v| v.as_object_mut()) {
                            o.insert(
                                "comfort".into(),
                                json!({
                                    "weighting": w.name(), "a_w": m.a_w, "vdv": m.vdv, "mtvv": m.mtvv,
                                    "crest_factor": m.crest_factor, "mtvv_ratio": m.mtvv_ratio,
                                    "vdv_ratio": m.vdv_ratio, "duration_s": m.duration_s,
                                    "reaction": comfort_reactions(m.a_w),
                                }),
                            );
                        }
                    }
                    let events: Vec<serde_json::Value> = r
                        .events
                        .iter()
                        .map(|e| {
                            json!({"time_s": e.time, "element": model.elements.get(e.element).map(|x| x.name.clone()), "kind": e.kind})
                        })
                        .collect();
                    json!({
                        "variant": label,
                        "outputs": outputs,
                        "method": r.method,
                        "steps": r.integrator.steps,
                        "rejected_steps": r.integrator.rejected,
                        "evaluations": r.evaluations,
                        "stability_limit_s": r.stability_limit,
                        "events": events,
                        "samples": r.time.len(),
                    })
                })
                .collect();
            let doc = if runs_json.len() == 1 {
                let mut v = runs_json.into_iter().next().unwrap_or_default();
                if let Some(o) = v.as_object_mut() {
                    o.remove("variant");
                    o.insert("model".into(), json!(model.name));
                    o.insert("note".into(), json!(nonlinear_note));
                }
                v
            } else {
                json!({"model": model.name, "runs": runs_json, "note": nonlinear_note})
            };
            let text =
                serde_json::to_string_pretty(&doc).map_err(|e| CliError::new(e.to_string()))?;
            write_output(None, &(text + "\n"), None)
        }
        Format::Table | Format::Csv => {
            let mut t = Table::new(
                &[
                    "variant",
                    "channel",
                    "unit",
                    "min",
                    "max",
                    "rms",
                    "peak-peak",
                    "overshoot %",
                    "settling s",
                ],
                &[0, 1, 2],
            );
            for (label, r) in &results {
                for (c, nm) in r.names.iter().enumerate() {
                    let s = &r.stats[c];
                    t.row(vec![
                        if label.is_empty() {
                            "-".into()
                        } else {
                            label.clone()
                        },
                        nm.clone(),
                        r.units[c].clone(),
                        format!("{:.6}", s.min),
                        format!("{:.6}", s.max),
                        format!("{:.6}", s.rms),
                        format!("{:.6}", s.peak_to_peak),
                        fmt_opt(s.overshoot_percent),
                        s.settling_time
                            .map_or("not settled".into(), |x| format!("{x:.3}")),
                    ]);
                }
            }
            let mut text = if matches!(a.format, Format::Csv) {
                let header: Vec<String> = [
                    "variant",
                    "channel",
                    "unit",
                    "min",
                    "max",
                    "rms",
                    "peak_to_peak",
                    "overshoot_percent",
                    "settling_time_s",
                ]
                .iter()
                .map(|s| s.to_string())
                .collect();
                let rows: Vec<Vec<String>> = results
                    .iter()
                    .flat_map(|(label, r)| {
                        r.names.iter().enumerate().map(move |(c, nm)| {
                            let s = &r.stats[c];
                            vec![
                                label.clone(),
                                nm.clone(),
                                r.units[c].clone(),
                                s.min.to_string(),
                                s.max.to_string(),
                                s.rms.to_string(),
                                s.peak_to_peak.to_string(),
                                s.overshoot_percent.map_or(String::new(), |x| x.to_string()),
                                s.settling_time.map_or(String::new(), |x| x.to_string()),
                            ]
                        })
                    })
                    .collect();
                csv_string(&header, &rows)?
            } else {
                let r = &results[0].1;
                let mut head = format!(
                    "{}: {} simulation, {} samples, {} steps ({} rejected), {} evaluations",
                    model.name,
                    r.method,
                    r.time.len(),
                    r.integrator.steps,
                    r.integrator.rejected,
                    r.evaluations
                );
                if let Some(l) = r.stability_limit {
                    head.push_str(&format!(", stability limit {l:.3e} s"));
                }
                head.push('\n');
                if let Some(n) = nonlinear_note {
                    head.push_str(&format!("({n})\n"));
                }
                head + "\n" + &t.render()
            };
            if a.comfort && !matches!(a.format, Format::Csv) {
                let mut t = Table::new(
                    &[
                        "variant",
                        "channel",
                        "weighting",
                        "a_w m/s²",
                        "VDV m/s^1.75",
                        "MTVV m/s²",
                        "crest",
                        "reaction (ISO 2631-1 C.2.3)",
                    ],
                    &[0, 1, 2, 7],
                );
                for ((label, r), cm) in results.iter().zip(&comforts) {
                    for (c, w, m) in cm {
                        t.row(vec![
                            if label.is_empty() {
                                "-".into()
                            } else {
                                label.clone()
                            },
                            r.names[*c].clone(),
                            w.name().to_string(),
                            format!("{:.4}", m.a_w),
                            format!("{:.4}", m.vdv),
                            format!("{:.4}", m.mtvv),
                            format!("{:.2}", m.crest_factor),
                            comfort_reactions(m.a_w).join(" / "),
                        ]);
                    }
                }
                text.push_str("\nISO 2631-1 metrics of the simulated accelerations:\n");
                text.push_str(&t.render());
            }
            if a.events && !matches!(a.format, Format::Csv) {
                for (label, r) in &results {
                    text.push_str(&format!(
                        "\nevents{}:\n",
                        if label.is_empty() {
                            String::new()
                        } else {
                            format!(" ({label})")
                        }
                    ));
                    for e in &r.events {
                        text.push_str(&format!(
                            "  t = {:.9} s  {}  {}\n",
                            e.time,
                            model
                                .elements
                                .get(e.element)
                                .map_or("?", |x| x.name.as_str()),
                            e.kind
                        ));
                    }
                }
            }
            write_output(None, &text, None)
        }
    }
}
