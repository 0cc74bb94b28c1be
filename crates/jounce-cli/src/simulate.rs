//! `jounce simulate`: time-domain response to a road at speed and to force inputs. The command
//! maps its arguments to a [`SimulateRequest`], runs the study and hands the result to the writers.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::Args;
use jounce::study::simulate::{
    ComfortOptions, MeasuredProfile, RoadSpec, SimulateRequest, SimulateResult,
};
use jounce::study::Table;
use jounce::time::integrators::SimError;
use jounce::units::Dimension;

use crate::comfort::weighting_arg;
use crate::frf::{quantity, quantity_opt};
use crate::io::{load_model, write_output, CliError};
use crate::plot::{self, PlotSpec};
use crate::road::{parse_tracks, psd_arg, read_profile};
use crate::{write, Format};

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
    /// Track relation of a synthesised road: identical, independent, coherent:a=METRES
    /// (default independent, as for `random` and `road synth`).
    #[arg(long, default_value = "independent")]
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
    /// List every located event (lift-off, stop contact); a count per element is always shown.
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
    /// On-board source running during the run (repeatable), written as for `jounce excite`
    /// (`imbalance:wheel=wheel_fl,me=20g·cm`, `tire:corner=fl,orders=1..4`, …); needs one
    /// constant --speed (each source's own phase=; see docs/excitation.md).
    #[arg(long = "source")]
    pub sources: Vec<String>,
}

/// A library error with the CLI's flag names (`model` names the input in other messages); the
/// simulation's refusals name the flags that fix them.
fn lib_error(e: &jounce::Error, model: &str) -> CliError {
    let text = match e {
        jounce::Error::Invalid { field, message, help } if field == "outputs" => {
            return CliError(format!(
                "error: --output: {message}\n  = help: list them with `jounce channels {model}`; {}",
                help.as_deref().unwrap_or_default()
            ))
        }
        jounce::Error::Simulation(s) => match s {
            SimError::StepTooLarge { method, dt, limit, suggest, stops } => format!(
                "--dt {dt:e} s is beyond the stability limit of {method} for this model ({limit:.4e} s, from its stiffest mode{stops}); use --dt {suggest:.3e} s or smaller, or --method dopri5"
            ),
            SimError::NotLinear(el) => format!(
                "the exact method needs a linear model, but element `{el}` has a nonlinear law; use --method rk4, dopri5 or central"
            ),
            SimError::TooManyValues { channels, samples, values } => format!(
                "recording {channels} channels at {samples} samples would keep {values:.3e} values ({:.1} GB in memory); use a larger --output-dt or fewer --output channels",
                values * 8.0 / 1e9
            ),
            other => other.to_string(),
        },
        _ => return write::fail(e, Some(model), &[("forces", "--force")]),
    };
    CliError(format!("{model}: error: {text}"))
}

/// A road argument; `file:` profiles and `table:` spectra are read here.
fn road_spec(text: &str, model: &str) -> Result<RoadSpec, CliError> {
    match text.parse().map_err(|e| lib_error(&e, model))? {
        RoadSpec::File(path) => {
            let pf = read_profile(&path, None)?;
            Ok(RoadSpec::Measured(MeasuredProfile {
                x0: pf.x[0],
                dx: pf.dx,
                tracks: pf.tracks.into_iter().map(|(_, z)| z).collect(),
            }))
        }
        RoadSpec::SpectrumTable(_) => Ok(RoadSpec::Spectrum(psd_arg(text)?)),
        spec => Ok(spec),
    }
}

/// Every text parsed.
fn each<T: FromStr<Err = jounce::Error>>(v: &[String]) -> Result<Vec<T>, jounce::Error> {
    v.iter().map(|s| s.parse()).collect()
}

/// The arguments as a study request.
fn request(a: &SimulateArgs) -> Result<SimulateRequest, CliError> {
    let lib = |e: jounce::Error| lib_error(&e, &a.model);
    let q = |s: &Option<String>, dim, what| quantity_opt(s.as_deref(), dim, what);
    let mut r = SimulateRequest::new(quantity(&a.duration, Dimension::Time, "duration")?);
    let road = |s: &Option<String>| s.as_deref().map(|s| road_spec(s, &a.model)).transpose();
    (r.road, r.road_right) = (road(&a.road)?, road(&a.road_right)?);
    r.right_scale = a.right_scale;
    r.speed = (a.speed.as_deref().map(str::parse).transpose()).map_err(lib)?;
    r.start = q(&a.start, Dimension::Length, "start")?.unwrap_or(0.0);
    r.seed = a.seed;
    r.tracks = parse_tracks(&a.tracks)?;
    r.forces = each(&a.force).map_err(lib)?;
    r.method = a.method.parse().map_err(lib)?;
    r.dt = q(&a.dt, Dimension::Time, "dt")?.unwrap_or(r.dt);
    r.output_dt = q(&a.output_dt, Dimension::Time, "output-dt")?;
    (r.rtol, r.atol) = (a.rtol, a.atol);
    r.max_step = q(&a.max_step, Dimension::Time, "max-step")?;
    r.outputs = a.output.clone();
    r.initial = each(&a.initial).map_err(lib)?;
    r.settling_band = a.settling_band;
    if !a.comfort && (a.weighting.is_some() || a.comfort_skip.is_some()) {
        return Err(CliError::new(
            "error: --weighting and --comfort-skip need --comfort",
        ));
    }
    if a.comfort {
        let weighting = a.weighting.as_deref().map(weighting_arg).transpose()?;
        let skip = q(&a.comfort_skip, Dimension::Time, "comfort-skip")?.unwrap_or(0.0);
        r.comfort = Some(ComfortOptions { weighting, skip });
    }
    Ok(r)
}

/// The time series to CSV, or Parquet for a `.parquet` path.
fn write_series(out: &Path, series: &Table, input: Option<&Path>) -> Result<(), CliError> {
    let ext = out.extension().map(|e| e.to_ascii_lowercase());
    match ext.as_ref().and_then(|e| e.to_str()) {
        Some("parquet") => {
            let reals: Vec<Vec<f64>> = (series.columns.iter())
                .map(|c| c.reals().unwrap_or_default())
                .collect();
            let cols: Vec<(String, &[f64])> = (series.columns.iter().zip(&reals))
                .map(|(c, v)| (c.name.clone(), v.as_slice()))
                .collect();
            crate::parquet_out::write(out, &cols, input)
        }
        Some("json") | Some("svg") | Some("png") => Err(CliError::new(format!(
            "{}: error: --out writes the time series as CSV or Parquet\n  = help: use FILE.csv or FILE.parquet; the summary is --format, the plot --plot",
            out.display()
        ))),
        _ => write_output(Some(out), &write::csv(series)?, input),
    }
}

/// A table for people: an empty variant shows as `-`, an absent settling time as `not settled`.
fn text_table(t: &Table) -> String {
    write::text_with(t, |name, _, cell| match (name, cell.as_str()) {
        ("variant", "") => "-".into(),
        ("settling_time_s", "-") => "not settled".into(),
        _ => cell,
    })
}

/// The summary for people: counts, statistics, comfort and events.
fn text(r: &SimulateResult, a: &SimulateArgs) -> String {
    let stats = r.statistics();
    let note = (r.note.as_ref()).map_or(String::new(), |n| format!("({n})\n"));
    let mut s = format!("{}\n{note}\n{}", stats.description, text_table(&stats));
    if a.comfort {
        s.push_str("\nISO 2631-1 metrics of the simulated accelerations:\n");
        s.push_str(&text_table(&r.comfort()));
    }
    let n_events: usize = r.runs.iter().map(|run| run.events.len()).sum();
    if n_events > 0 {
        // The counts always (lift-off is worth knowing about); the list on request.
        s.push_str(&format!("\n{n_events} located events:\n"));
        s.push_str(&text_table(&r.event_summary()));
        if a.events {
            s.push('\n');
            s.push_str(&text_table(&r.events()));
        } else {
            s.push_str("(the list: --events)\n");
        }
    }
    s
}

pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let mut req = request(a)?;
    let runs = match &a.vary {
        None => vec![(String::new(), loaded.model.clone())],
        Some(v) => crate::family::variants(&a.model, &loaded.model, v)?,
    };
    let sources =
        crate::excite::sources_for_simulate(&a.sources, &mut req, a.vary.is_some(), &a.model)?;
    let template = "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed} (eta {eta})";
    let started = std::time::Instant::now();
    let result = write::with_progress(runs.len() == 1, 1000, template, |set| {
        // Shown once the run is visibly long.
        let shown = || started.elapsed().as_secs_f64() > 0.5;
        let mut progress = |f: f64| {
            if shown() {
                set((f * 1000.0) as u64)
            }
        };
        match &sources {
            None => req.run_family(&runs, &mut progress),
            Some((x, v)) => x.simulate_result(&runs[0].1, *v, 0.0, &req, &mut progress),
        }
    });
    let result = result.map_err(|e| lib_error(&e, &a.model))?;
    let input = loaded.path.as_deref();
    if a.out.is_some() || a.plot.is_some() {
        let series = result.series();
        if let Some(out) = &a.out {
            write_series(out, &series, input)?;
        }
        if let Some(p) = &a.plot {
            let curves = plot::curves(&series, |c| c.label.clone());
            let title = format!(
                "{} — {} simulation",
                result.model, result.runs[0].record.method
            );
            let spec = PlotSpec::new(title, "time (s)", "response", PlotSpec::scales(&series));
            plot::write(p, &spec, &curves, input)?;
        }
    }
    let text = match a.format {
        Format::Json => write::json(&result, true, true)?,
        Format::Csv => write::csv(&result.statistics())?,
        Format::Table => text(&result, a),
    };
    write_output(None, &text, None)
}
