//! `jounce frf` and `jounce sweep-speed`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use jounce::frequency::sweep::sinusoidal_road;
use jounce::frequency::{
    Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
};
use jounce::model::{Channel, Model};
use jounce::ride::gains::{resolve, RideGain};
use jounce::units::{parse_quantity, Dimension};
use serde_json::{json, Map, Value};

use crate::io::{csv_string, load_model, name_list, write_output, CliError, Table};
use crate::plot::{self, Curve, PlotSpec};
use crate::Format;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Tracks {
    InPhase,
    AntiPhase,
    Left,
    Right,
}

impl From<Tracks> for TrackCoupling {
    fn from(t: Tracks) -> Self {
        match t {
            Tracks::InPhase => TrackCoupling::InPhase,
            Tracks::AntiPhase => TrackCoupling::AntiPhase,
            Tracks::Left => TrackCoupling::LeftOnly,
            Tracks::Right => TrackCoupling::RightOnly,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    Auto,
    Modal,
    Direct,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GridArg {
    Log,
    Lin,
}

/// Options shared by the frequency commands.
#[derive(Args)]
pub struct FrfArgs {
    /// Model file or preset name.
    pub model: String,
    /// Input: `road` (every contact, delayed by --speed), `road:CONTACT`, or
    /// `force:BODY[.POINT][:x|y|z]` (unit force, default vertical).
    #[arg(long, default_value = "road")]
    pub input: String,
    /// Vehicle speed for `--input road`, e.g. `72km/h` or `20` (m/s).
    #[arg(long)]
    pub speed: Option<String>,
    /// Relation of the left and right wheel tracks for `--input road`.
    #[arg(long, value_enum, default_value = "in-phase")]
    pub tracks: Tracks,
    /// Instead of --speed: a sinusoidal road of this wavelength swept through speed (V = f·λ),
    /// so the wheelbase delay is the fixed phase 2π·Δx/λ (seeds S1/S4).
    #[arg(long, conflicts_with = "speed")]
    pub wavelength: Option<String>,
    /// Output channel (repeatable); see `jounce channels MODEL`. Default: every DOF.
    #[arg(long = "output")]
    pub outputs: Vec<String>,
    /// Named ride gain per corner (repeatable): isolation, isolation-acc, travel,
    /// tire-deflection, tire-load, axle-force, body-force.
    #[arg(long = "gain")]
    pub gains: Vec<String>,
    /// Lowest frequency (Hz, or with a unit such as `rad/s`).
    #[arg(long, default_value = "0.1")]
    pub from: String,
    /// Highest frequency.
    #[arg(long, default_value = "30")]
    pub to: String,
    /// Number of frequencies.
    #[arg(long, default_value_t = 500)]
    pub points: usize,
    /// Spacing of the grid.
    #[arg(long, value_enum, default_value = "log")]
    pub grid: GridArg,
    /// Explicit comma-separated frequencies (Hz), instead of --from/--to/--points.
    #[arg(long, value_delimiter = ',')]
    pub frequencies: Option<Vec<f64>>,
    /// Algorithm.
    #[arg(long, value_enum, default_value = "auto")]
    pub method: MethodArg,
    /// Response form of the listed outputs: as named, or differentiated once or twice.
    #[arg(long, value_enum, default_value = "as-named")]
    pub form: FormArg,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write the data here (atomically) instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the magnitude (and phase with --phase) to an .svg or .png file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Add a phase panel to the plot.
    #[arg(long)]
    pub phase: bool,
    /// Vary a parameter and overlay the results: `mass-ratio=0.05,0.1,0.2`,
    /// `stiffness-ratio=5,8,12`, `damping-ratio=0.1,0.3,0.5` (quarter-car corner), or
    /// `ELEMENT.stiffness=...`, `ELEMENT.damping=...`, `BODY.mass=...` (SI values).
    #[arg(long)]
    pub vary: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormArg {
    AsNamed,
    Velocity,
    Acceleration,
}

/// Parse a command-line quantity with units; the error names the option.
pub fn quantity(text: &str, dim: Dimension, what: &str) -> Result<f64, CliError> {
    parse_quantity(text, dim).map_err(|e| CliError::new(format!("error: --{what}: {e}")))
}

/// `BODY[.POINT][:x|y|z]` → (body index, position, direction, axis name) of a point force.
pub fn force_point(
    model: &Model,
    spec: &str,
    what: &str,
) -> Result<(usize, [f64; 3], [f64; 3], String), CliError> {
    let (target, axis) = match spec.rsplit_once(':') {
        Some((t, a)) => (t, a),
        None => (spec, "z"),
    };
    let dir = match axis {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        _ => {
            return Err(CliError::new(format!(
                "error: {what}: unknown direction `{axis}`; use x, y or z"
            )))
        }
    };
    let (bname, point) = match target.split_once('.') {
        Some((b, p)) => (b, Some(p)),
        None => (target, None),
    };
    let bi = model.body_index(bname).ok_or_else(|| {
        CliError::new(format!(
            "error: {what}: no body `{bname}`\n  = help: bodies: {}",
            name_list(model.bodies.iter().map(|b| b.name.as_str()))
        ))
    })?;
    let body = &model.bodies[bi];
    let pos = match point {
        None => body.cg,
        Some(p) => body
            .points
            .iter()
            .find(|(n, _)| n == p)
            .map(|(_, x)| *x)
            .ok_or_else(|| {
                CliError::new(format!("error: {what}: body `{bname}` has no point `{p}`"))
            })?,
    };
    Ok((bi, pos, dir, axis.to_string()))
}

pub fn parse_excitation(
    model: &Model,
    input: &str,
    speed: Option<&str>,
    wavelength: Option<&str>,
    tracks: Tracks,
) -> Result<(Excitation, String), CliError> {
    if input == "road" {
        if let Some(l) = wavelength {
            let lambda = quantity(l, Dimension::Length, "wavelength")?;
            if lambda <= 0.0 {
                return Err(CliError::new("error: --wavelength must be positive"));
            }
            return Ok((
                Excitation::Road {
                    speed: RoadSpeed::Wavelength(lambda),
                    tracks: tracks.into(),
                },
                format!(
                    "sinusoidal road λ = {l} swept through speed, tracks {}",
                    tracks_name(tracks)
                ),
            ));
        }
        let distinct_x = model
            .contacts
            .iter()
            .any(|c| (c.x - model.contacts[0].x).abs() > 1e-12);
        if model.contacts.is_empty() {
            return Err(CliError::new(
                "error: --input road: the model has no road contacts\n  = help: use --input force:BODY",
            ));
        }
        let v = match speed {
            Some(s) => quantity(s, Dimension::Speed, "speed")?,
            None if distinct_x => {
                return Err(CliError::new(
                    "error: --input road needs --speed: the contacts are at different x, so the wheelbase delay depends on speed\n  = help: e.g. --speed 72km/h",
                ))
            }
            None => 1.0,
        };
        if v <= 0.0 {
            return Err(CliError::new("error: --speed must be positive"));
        }
        let label = match speed {
            Some(s) => format!("road at {s}, tracks {}", tracks_name(tracks)),
            None => "road".to_string(),
        };
        return Ok((
            Excitation::Road {
                speed: RoadSpeed::Fixed(v),
                tracks: tracks.into(),
            },
            label,
        ));
    }
    if let Some(c) = input.strip_prefix("road:") {
        let j = model
            .contacts
            .iter()
            .position(|x| x.name == c)
            .ok_or_else(|| {
                CliError::new(format!(
                    "error: --input: no road contact `{c}`\n  = help: contacts: {}",
                    name_list(model.contacts.iter().map(|c| c.name.as_str()))
                ))
            })?;
        return Ok((Excitation::Contact(j), format!("road contact {c}")));
    }
    if let Some(spec) = input.strip_prefix("force:") {
        let (bi, pos, dir, axis) = force_point(model, spec, "--input force")?;
        let target = spec.rsplit_once(':').map_or(spec, |(t, _)| t);
        return Ok((
            Excitation::force_at(model, bi, pos, dir),
            format!("unit force at {target} along {axis}"),
        ));
    }
    Err(CliError::new(format!(
        "error: --input `{input}` not understood\n  = help: use road, road:CONTACT or force:BODY[.POINT][:x|y|z]"
    )))
}

fn tracks_name(t: Tracks) -> &'static str {
    match t {
        Tracks::InPhase => "in phase",
        Tracks::AntiPhase => "in anti-phase",
        Tracks::Left => "left only",
        Tracks::Right => "right only",
    }
}

pub fn channel_by_name<'a>(model: &'a Model, name: &str) -> Result<&'a Channel, CliError> {
    model.channel(name).ok_or_else(|| {
        let close: Vec<&str> = model
            .channels
            .iter()
            .map(|c| c.name.as_str())
            .filter(|c| c.starts_with(name.split('.').next().unwrap_or("")))
            .take(12)
            .collect();
        CliError::new(format!(
            "error: --output: model `{}` has no channel `{name}`\n  = help: {}; `jounce channels {}` lists all",
            model.name,
            if close.is_empty() {
                "channels are BODY.DOF[.vel|.acc], BODY.POINT.z, ELEMENT.deflection|rate|force".to_string()
            } else {
                format!("similar: {}", close.join(", "))
            },
            model.name
        ))
    })
}

/// Multiply a response by (jω)^k for --form velocity/acceleration.
fn apply_form(
    form: FormArg,
    name: &str,
    unit: &str,
    input_unit: &str,
    freqs: &[f64],
    v: &mut [jounce::frequency::c64],
) -> (String, String) {
    let (k, suffix, per) = match form {
        FormArg::AsNamed => return (name.to_string(), format!("{unit}/{input_unit}")),
        FormArg::Velocity => (1, "d/dt", "/s"),
        FormArg::Acceleration => (2, "d²/dt²", "/s²"),
    };
    for (z, f) in v.iter_mut().zip(freqs) {
        let jw = jounce::frequency::c64::new(0.0, 2.0 * std::f64::consts::PI * f);
        for _ in 0..k {
            *z *= jw;
        }
    }
    (
        format!("{suffix} {name}"),
        format!("{unit}{per}/{input_unit}"),
    )
}

fn grid(args: &FrfArgs) -> Result<Vec<f64>, CliError> {
    let g = match &args.frequencies {
        Some(v) => FrequencyGrid::Explicit(v.clone()),
        None => {
            let from = quantity(&args.from, Dimension::Frequency, "from")?;
            let to = quantity(&args.to, Dimension::Frequency, "to")?;
            match args.grid {
                GridArg::Log => FrequencyGrid::Log {
                    from,
                    to,
                    points: args.points,
                },
                GridArg::Lin => FrequencyGrid::Linear {
                    from,
                    to,
                    points: args.points,
                },
            }
        }
    };
    g.frequencies()
        .map_err(|e| CliError::new(format!("error: frequency grid: {e}")))
}

/// One curve of an FRF result.
struct Series {
    name: String,
    unit: String,
    values: Vec<jounce::frequency::c64>,
}

fn method(m: MethodArg) -> Method {
    match m {
        MethodArg::Auto => Method::Auto,
        MethodArg::Modal => Method::Modal,
        MethodArg::Direct => Method::Direct,
    }
}

/// Compute every requested series for one model.
fn compute(
    model: &Model,
    args: &FrfArgs,
    freqs: &[f64],
) -> Result<(Vec<Series>, String, Method), CliError> {
    let frf = FrequencyResponse::new(model)
        .map_err(|e| CliError::new(format!("{}: error: {e}", args.model)))?;
    let m = method(args.method);
    let err = |e: jounce::frequency::FrfError| CliError::new(format!("{}: error: {e}", args.model));
    let mut series = Vec::new();
    let mut used = Method::Modal;
    let explicit_input = args.input != "road" || args.speed.is_some() || args.wavelength.is_some();
    let mut label = String::new();
    if !args.outputs.is_empty() || args.gains.is_empty() {
        let (exc, l) = parse_excitation(
            model,
            &args.input,
            args.speed.as_deref(),
            args.wavelength.as_deref(),
            args.tracks,
        )?;
        label = l;
        let chans: Vec<Channel> = if args.outputs.is_empty() {
            model
                .dof_names()
                .iter()
                .map(|d| model.channel(d).expect("dof channel").clone())
                .collect()
        } else {
            args.outputs
                .iter()
                .map(|o| channel_by_name(model, o).cloned())
                .collect::<Result<_, _>>()?
        };
        let refs: Vec<&Channel> = chans.iter().collect();
        let r = frf.response(&exc, &refs, freqs, m).map_err(err)?;
        used = r.method;
        for (o, ch) in chans.iter().enumerate() {
            let mut values = r.values[o].clone();
            let (name, unit) =
                apply_form(args.form, &ch.name, ch.unit, exc.unit(), freqs, &mut values);
            series.push(Series { name, unit, values });
        }
    }
    for g in &args.gains {
        let gain = RideGain::parse(g).ok_or_else(|| {
            CliError::new(format!(
                "error: --gain: unknown gain `{g}`\n  = help: gains: {}",
                RideGain::ALL.map(|g| g.name()).join(", ")
            ))
        })?;
        let resolved = resolve(model, gain)
            .map_err(|e| CliError::new(format!("{}: error: --gain {g}: {e}", args.model)))?;
        for rg in resolved {
            // Road gains follow an explicit road input (e.g. the whole road at a speed).
            let (exc, unit) = if explicit_input && !gain.is_force_input() {
                let (e, l) = parse_excitation(
                    model,
                    &args.input,
                    args.speed.as_deref(),
                    args.wavelength.as_deref(),
                    args.tracks,
                )?;
                if label.is_empty() {
                    label = l;
                }
                (e, "m")
            } else {
                let u = rg.excitation.unit();
                (rg.excitation.clone(), u)
            };
            let r = frf.response(&exc, &[&rg.channel], freqs, m).map_err(err)?;
            used = r.method;
            let mut values = r.values[0].clone();
            let (name, unit) = apply_form(
                args.form,
                &rg.name,
                rg.channel.unit,
                unit,
                freqs,
                &mut values,
            );
            series.push(Series { name, unit, values });
        }
    }
    if label.is_empty() {
        label = "each gain's own input".into();
    }
    Ok((series, label, used))
}

pub fn run(args: &FrfArgs) -> Result<(), CliError> {
    let loaded = load_model(&args.model)?;
    crate::io::note_linearised(&args.model, &loaded.model);
    let freqs = grid(args)?;
    let mut all: Vec<(String, Vec<Series>)> = Vec::new();
    let mut label = String::new();
    let mut used = Method::Modal;
    match &args.vary {
        None => {
            let (s, l, u) = compute(&loaded.model, args, &freqs)?;
            all.push((String::new(), s));
            label = l;
            used = u;
        }
        Some(v) => {
            for (tag, model) in crate::family::variants(&args.model, &loaded.model, v)? {
                let (s, l, u) = compute(&model, args, &freqs)?;
                label = l;
                used = u;
                all.push((tag, s));
            }
        }
    }
    let flat: Vec<Series> = all
        .iter()
        .flat_map(|(tag, s)| {
            s.iter().map(move |x| Series {
                name: if tag.is_empty() {
                    x.name.clone()
                } else {
                    format!("{} [{}]", x.name, tag)
                },
                unit: x.unit.clone(),
                values: x.values.clone(),
            })
        })
        .collect();
    if let Some(p) = &args.plot {
        let curves: Vec<Curve> = flat
            .iter()
            .map(|s| Curve {
                label: s.name.clone(),
                unit: s.unit.clone(),
                x: freqs.clone(),
                y: s.values.iter().map(|z| z.norm()).collect(),
                phase_deg: Some(
                    s.values
                        .iter()
                        .map(|z| z.im.atan2(z.re).to_degrees())
                        .collect(),
                ),
            })
            .collect();
        let spec = PlotSpec {
            title: format!("{} — frequency response to {}", loaded.model.name, label),
            x_label: "frequency (Hz)".into(),
            y_label: format!("gain ({})", common_unit(&flat)),
            log_x: args.frequencies.is_none() && args.grid == GridArg::Log,
            log_y: true,
            phase_panel: args.phase,
        };
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    let text = match args.format {
        Format::Json => {
            let mut outs = Map::new();
            for s in &flat {
                outs.insert(
                    s.name.clone(),
                    json!({
                        "unit": s.unit,
                        "magnitude": s.values.iter().map(|z| z.norm()).collect::<Vec<_>>(),
                        "phase_deg": s.values.iter().map(|z| z.im.atan2(z.re).to_degrees()).collect::<Vec<_>>(),
                        "real": s.values.iter().map(|z| z.re).collect::<Vec<_>>(),
                        "imag": s.values.iter().map(|z| z.im).collect::<Vec<_>>(),
                    }),
                );
            }
            serde_json::to_string(&json!({
                "model": loaded.model.name,
                "input": label,
                "method": used,
                "frequency_hz": freqs,
                "outputs": Value::Object(outs),
            }))
            .map_err(|e| CliError::new(format!("error: JSON: {e}")))?
                + "\n"
        }
        Format::Csv => {
            let mut header = vec!["frequency_hz".to_string()];
            for s in &flat {
                header.push(format!("{}:magnitude [{}]", s.name, s.unit));
                header.push(format!("{}:phase [deg]", s.name));
            }
            let rows: Vec<Vec<String>> = freqs
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let mut r = vec![format!("{f}")];
                    for s in &flat {
                        let z = s.values[i];
                        r.push(format!("{}", z.norm()));
                        r.push(format!("{}", z.im.atan2(z.re).to_degrees()));
                    }
                    r
                })
                .collect();
            csv_string(&header, &rows)?
        }
        Format::Table => summary_table(
            &loaded.model.name,
            &label,
            used,
            &freqs,
            &flat,
            args.plot.as_deref(),
        ),
    };
    write_output(args.out.as_deref(), &text, loaded.path.as_deref())
}

fn common_unit(s: &[Series]) -> String {
    let first = s.first().map(|x| x.unit.clone()).unwrap_or_default();
    if s.iter().all(|x| x.unit == first) {
        first
    } else {
        "see legend".into()
    }
}

fn summary_table(
    model: &str,
    input: &str,
    method: Method,
    freqs: &[f64],
    series: &[Series],
    plot: Option<&Path>,
) -> String {
    let mut s = format!(
        "{model}: frequency response to {input}; {} frequencies {:.4}…{:.4} Hz ({} method)\n\n",
        freqs.len(),
        freqs.first().copied().unwrap_or(0.0),
        freqs.last().copied().unwrap_or(0.0),
        match method {
            Method::Direct => "direct",
            _ => "modal",
        }
    );
    let mut t = Table::new(
        &[
            "output",
            "unit",
            "|H| first",
            "peak |H|",
            "at Hz",
            "|H| last",
        ],
        &[0, 1],
    );
    for x in series {
        let mags: Vec<f64> = x.values.iter().map(|z| z.norm()).collect();
        let (imax, peak) = mags
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |a, (i, m)| if *m > a.1 { (i, *m) } else { a },
            );
        t.row(vec![
            x.name.clone(),
            x.unit.clone(),
            format!("{:.4e}", mags.first().copied().unwrap_or(f64::NAN)),
            format!("{peak:.4e}"),
            format!("{:.3}", freqs.get(imax).copied().unwrap_or(f64::NAN)),
            format!("{:.4e}", mags.last().copied().unwrap_or(f64::NAN)),
        ]);
    }
    s.push_str(&t.render());
    match plot {
        Some(p) => s.push_str(&format!("\nPlot written to {}.\n", p.display())),
        None => s.push_str("\nFull curves: --format csv|json, or --plot FILE.svg|png.\n"),
    }
    s
}

/// Options of `jounce sweep-speed`.
#[derive(Args)]
pub struct SweepArgs {
    /// Model file or preset name.
    pub model: String,
    /// Road wavelength, e.g. `4.5m`.
    #[arg(long, default_value = "4.5m")]
    pub wavelength: String,
    /// Road amplitude (peak), e.g. `50mm`.
    #[arg(long, default_value = "50mm")]
    pub amplitude: String,
    /// Lowest speed.
    #[arg(long, default_value = "1km/h")]
    pub from: String,
    /// Highest speed.
    #[arg(long, default_value = "200km/h")]
    pub to: String,
    /// Number of speeds (evenly spaced).
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    /// Relation of the left and right wheel tracks.
    #[arg(long, value_enum, default_value = "in-phase")]
    pub tracks: Tracks,
    /// Output channel (repeatable). Default: every DOF.
    #[arg(long = "output")]
    pub outputs: Vec<String>,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot amplitude against speed to an .svg or .png file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let loaded = load_model(&args.model)?;
    crate::io::note_linearised(&args.model, &loaded.model);
    let model = &loaded.model;
    let lambda = quantity(&args.wavelength, Dimension::Length, "wavelength")?;
    let amp = quantity(&args.amplitude, Dimension::Length, "amplitude")?;
    let v0 = quantity(&args.from, Dimension::Speed, "from")?;
    let v1 = quantity(&args.to, Dimension::Speed, "to")?;
    if !(lambda > 0.0 && amp > 0.0 && v0 >= 0.0 && v1 >= v0 && args.points >= 1) {
        return Err(CliError::new(
            "error: need wavelength > 0, amplitude > 0, 0 ≤ --from ≤ --to and --points ≥ 1",
        ));
    }
    let speeds = FrequencyGrid::Linear {
        from: v0,
        to: v1,
        points: args.points,
    }
    .frequencies()
    .map_err(|e| CliError::new(format!("error: {e}")))?;
    let chans: Vec<&Channel> = if args.outputs.is_empty() {
        model
            .dof_names()
            .iter()
            .map(|d| model.channel(d).expect("dof channel"))
            .collect()
    } else {
        args.outputs
            .iter()
            .map(|o| channel_by_name(model, o))
            .collect::<Result<_, _>>()?
    };
    let frf = FrequencyResponse::new(model)
        .map_err(|e| CliError::new(format!("{}: error: {e}", args.model)))?;
    let r = sinusoidal_road(&frf, lambda, amp, &speeds, args.tracks.into(), &chans)
        .map_err(|e| CliError::new(format!("{}: error: {e}", args.model)))?;
    if let Some(p) = &args.plot {
        let kmh: Vec<f64> = speeds.iter().map(|v| v * 3.6).collect();
        let curves: Vec<Curve> = r
            .outputs
            .iter()
            .map(|o| Curve {
                label: format!("{} ({})", o.name, o.unit),
                unit: o.unit.clone(),
                x: kmh.clone(),
                y: o.amplitude.clone(),
                phase_deg: None,
            })
            .collect();
        let spec = PlotSpec {
            title: format!(
                "{} on a sinusoidal road, λ = {} m, amplitude {} mm",
                model.name,
                lambda,
                amp * 1e3
            ),
            x_label: "speed (km/h)".into(),
            y_label: "steady-state amplitude (see legend)".into(),
            log_x: false,
            log_y: true,
            phase_panel: false,
        };
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    let text = match args.format {
        Format::Json => {
            serde_json::to_string(&r).map_err(|e| CliError::new(format!("error: JSON: {e}")))?
                + "\n"
        }
        Format::Csv => {
            let mut header = vec!["speed_km_per_h".to_string(), "frequency_hz".to_string()];
            for o in &r.outputs {
                header.push(format!("{}:amplitude [{}]", o.name, o.unit));
            }
            let rows: Vec<Vec<String>> = (0..speeds.len())
                .map(|i| {
                    let mut row = vec![
                        format!("{}", speeds[i] * 3.6),
                        format!("{}", r.frequency_hz[i]),
                    ];
                    row.extend(r.outputs.iter().map(|o| format!("{}", o.amplitude[i])));
                    row
                })
                .collect();
            csv_string(&header, &rows)?
        }
        Format::Table => {
            let s = format!(
                "{}: sinusoidal road λ = {lambda} m, amplitude {} mm, {:.1}…{:.1} km/h ({:.3}…{:.3} Hz), tracks {}\n\n",
                model.name,
                amp * 1e3,
                v0 * 3.6,
                v1 * 3.6,
                v0 / lambda,
                v1 / lambda,
                tracks_name(args.tracks)
            );
            let mut t = Table::new(
                &[
                    "output",
                    "unit",
                    "min",
                    "max",
                    "mean",
                    "range",
                    "max at km/h",
                ],
                &[0, 1],
            );
            for o in &r.outputs {
                let (scale, unit) = match o.unit.as_str() {
                    "m" => (1e3, "mm".to_string()),
                    u => (1.0, u.to_string()),
                };
                let st = o.stats;
                t.row(vec![
                    o.name.clone(),
                    unit,
                    format!("{:.4}", st.min * scale),
                    format!("{:.4}", st.max * scale),
                    format!("{:.4}", st.mean * scale),
                    format!("{:.4}", st.range * scale),
                    format!("{:.1}", st.speed_at_max_m_per_s * 3.6),
                ]);
            }
            s + &t.render()
        }
    };
    write_output(args.out.as_deref(), &text, loaded.path.as_deref())
}
