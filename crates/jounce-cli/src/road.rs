//! `jounce road synth|psd|classify` and `jounce random`.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use jounce::frequency::{FrequencyGrid, FrequencyResponse};
use jounce::road::profile::{check, resample, uniform_spacing};
use jounce::road::psd::ISO8608_CLASSES;
use jounce::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use jounce::road::RoadPsd;
use jounce::spectral::random::{random_response, RandomRoad};
use jounce::spectral::roughness::classify;
use jounce::spectral::welch::{welch, Detrend};
use jounce::units::{parse_quantity, Dimension};
use serde_json::{json, Map, Value};

use crate::frf::{channel_by_name, quantity};
use crate::io::{csv_string, load_model, write_output, CliError, Table};
use crate::plot::{self, Curve, PlotSpec};
use crate::Format;

#[derive(Subcommand)]
pub enum RoadCommand {
    /// Synthesise a random two-track profile from a PSD; CSV x_m, z_left_m, z_right_m.
    Synth(SynthArgs),
    /// Welch PSD of a profile file (one or two tracks), optionally plotted with the ISO 8608 classes.
    Psd(ProfileArgs),
    /// ISO 8608 class, Gd(n0), waviness and RMS of a profile file.
    Classify(ProfileArgs),
    /// International Roughness Index (ASTM E1926 golden car at 80 km/h), per track and segment.
    Iri(IriArgs),
    /// Sample a deterministic shape (sine, bump, pothole, step, ramp, sums); CSV x_m, z_m.
    Shape(ShapeArgs),
}

#[derive(Args)]
pub struct ShapeArgs {
    /// e.g. `bump:half-sine,height=10cm,length=0.5m,at=5m` or `sine:wavelength=4.5m,amplitude=50mm`;
    /// join several with `+`.
    #[arg(long)]
    pub shape: String,
    /// Profile length.
    #[arg(long)]
    pub length: String,
    /// Sample spacing.
    #[arg(long, default_value = "0.01m")]
    pub dx: String,
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args)]
pub struct IriArgs {
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Segment length for IRI per segment, e.g. 100m.
    #[arg(long)]
    pub segment: Option<String>,
}

#[derive(Args)]
pub struct SynthArgs {
    /// Road spectrum: iso8608:C, iso8608:gd=256e-6,w=2, sayers:g0=1.25e-5,nu0=0.05, wong:smooth-highway.
    #[arg(long)]
    pub psd: String,
    /// Profile length, e.g. 2000m or 1.2km.
    #[arg(long)]
    pub length: String,
    /// Sample spacing, e.g. 0.05m.
    #[arg(long, default_value = "0.05m")]
    pub dx: String,
    /// Random seed (same seed, same profile on every machine).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// identical, independent, or coherent:a=METRES (coherence exp(−n·a)).
    #[arg(long, default_value = "independent")]
    pub tracks: String,
    /// Lowest and highest spatial frequency, cycles/m.
    #[arg(long, default_value_t = 0.011)]
    pub n_min: f64,
    #[arg(long, default_value_t = 2.83)]
    pub n_max: f64,
    /// fft or harmonic.
    #[arg(long, default_value = "fft")]
    pub method: String,
    /// Output CSV file (written atomically); standard output if absent.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args)]
pub struct ProfileArgs {
    /// Profile file: columns x (m) and one or two elevations (m), separated by commas, spaces or
    /// tabs; an optional header line; `#` comments.
    pub file: PathBuf,
    /// Resample onto this uniform spacing (needed for non-uniform x), e.g. 0.25m.
    #[arg(long)]
    pub resample: Option<String>,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the PSD (log-log, with ISO 8608 class boundaries) to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn parse_tracks(s: &str) -> Result<TrackModel, CliError> {
    match s {
        "identical" => Ok(TrackModel::Identical),
        "independent" => Ok(TrackModel::Independent),
        _ => {
            let a = s
                .strip_prefix("coherent:a=")
                .ok_or_else(|| {
                    CliError::new(format!(
                        "error: --tracks `{s}`: use identical, independent or coherent:a=METRES"
                    ))
                })
                .and_then(|v| {
                    parse_quantity(v, Dimension::Length)
                        .map_err(|e| CliError::new(format!("error: --tracks: {e}")))
                })?;
            if a < 0.0 {
                return Err(CliError::new("error: --tracks coherent:a= must be ≥ 0"));
            }
            Ok(TrackModel::Exponential { a })
        }
    }
}

/// A road spectrum from the command line; `table:FILE` reads (n cycles/m, Gd m³) rows.
pub fn psd_arg(s: &str) -> Result<RoadPsd, CliError> {
    if let Some(path) = s.strip_prefix("table:") {
        let name = path.to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::new(format!("{name}: error: cannot read: {e}")))?;
        let (mut n, mut gd) = (Vec::new(), Vec::new());
        for (ln, line) in text.lines().enumerate() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let f: Vec<&str> = l
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|x| !x.is_empty())
                .collect();
            match (
                f.first().map(|x| x.parse::<f64>()),
                f.get(1).map(|x| x.parse::<f64>()),
            ) {
                (Some(Ok(a)), Some(Ok(b))) => {
                    n.push(a);
                    gd.push(b);
                }
                _ if n.is_empty() => {} // header
                _ => {
                    return Err(CliError::new(format!(
                        "{name}:{}: error: expected two numbers (n cycles/m, Gd m³)",
                        ln + 1
                    )))
                }
            }
        }
        let t = RoadPsd::Table { n, gd };
        t.validate()
            .map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
        return Ok(t);
    }
    RoadPsd::parse(s).map_err(|e| CliError::new(format!("error: {e}")))
}

fn shape_cmd(a: &ShapeArgs) -> Result<(), CliError> {
    let shape = jounce::road::shapes::Shape::parse(&a.shape)
        .map_err(|e| CliError::new(format!("error: --shape: {e}")))?;
    let length = quantity(&a.length, Dimension::Length, "length")?;
    let dx = quantity(&a.dx, Dimension::Length, "dx")?;
    if !(length > 0.0 && dx > 0.0 && dx < length) {
        return Err(CliError::new("error: need 0 < dx < length"));
    }
    let (x, z) = shape.sample(length, dx);
    let rows: Vec<Vec<String>> = x
        .iter()
        .zip(&z)
        .map(|(a, b)| vec![format!("{a}"), format!("{b}")])
        .collect();
    let text = csv_string(&["x_m".into(), "z_m".into()], &rows)?;
    write_output(a.out.as_deref(), &text, None)
}

pub fn run(cmd: &RoadCommand) -> Result<(), CliError> {
    match cmd {
        RoadCommand::Synth(a) => synth(a),
        RoadCommand::Psd(a) => psd(a),
        RoadCommand::Classify(a) => classify_cmd(a),
        RoadCommand::Iri(a) => iri_cmd(a),
        RoadCommand::Shape(a) => shape_cmd(a),
    }
}

fn synth(a: &SynthArgs) -> Result<(), CliError> {
    let psd = psd_arg(&a.psd)?;
    let q = |s: &str, what: &str| quantity(s, Dimension::Length, what);
    let spec = SynthSpec {
        length: q(&a.length, "length")?,
        dx: q(&a.dx, "dx")?,
        band: (a.n_min, a.n_max),
        seed: a.seed,
        tracks: parse_tracks(&a.tracks)?,
        method: match a.method.as_str() {
            "fft" => SynthMethod::InverseFft,
            "harmonic" => SynthMethod::Harmonic,
            m => {
                return Err(CliError::new(format!(
                    "error: --method `{m}`: use fft or harmonic"
                )))
            }
        },
    };
    let p = synthesize(&psd, &spec).map_err(|e| CliError::new(format!("error: {e}")))?;
    let rows: Vec<Vec<String>> = (0..p.x.len())
        .map(|i| {
            vec![
                format!("{}", p.x[i]),
                format!("{}", p.left[i]),
                format!("{}", p.right[i]),
            ]
        })
        .collect();
    let text = csv_string(
        &["x_m".into(), "z_left_m".into(), "z_right_m".into()],
        &rows,
    )?;
    write_output(a.out.as_deref(), &text, None)
}

/// A profile read from a file: positions and one or two tracks.
pub struct ProfileFile {
    pub x: Vec<f64>,
    pub tracks: Vec<(String, Vec<f64>)>,
    pub dx: f64,
}

/// Read a profile file, with errors naming the file and line.
pub fn read_profile(path: &Path, resample_dx: Option<&str>) -> Result<ProfileFile, CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(format!("{name}: error: cannot read: {e}")))?;
    let mut header: Option<Vec<String>> = None;
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = l
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let nums: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        match nums {
            Ok(v) => {
                if cols.is_empty() {
                    if v.len() < 2 {
                        return Err(CliError::new(format!(
                            "{name}:{}: error: a profile needs two columns (x, z) or three (x, z_left, z_right), found {}",
                            ln + 1,
                            v.len()
                        )));
                    }
                    cols = vec![Vec::new(); v.len().min(3)];
                }
                if v.len() < cols.len() {
                    return Err(CliError::new(format!(
                        "{name}:{}: error: expected {} columns, found {}",
                        ln + 1,
                        cols.len(),
                        v.len()
                    )));
                }
                for (c, x) in cols.iter_mut().zip(v) {
                    c.push(x);
                }
            }
            Err(_) if cols.is_empty() && header.is_none() => {
                header = Some(fields.iter().map(|s| s.to_string()).collect());
            }
            Err(_) => {
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .unwrap_or(&"");
                return Err(CliError::new(format!(
                    "{name}:{}: error: `{bad}` is not a number",
                    ln + 1
                )));
            }
        }
    }
    if cols.is_empty() {
        return Err(CliError::new(format!(
            "{name}: error: the file has no data rows"
        )));
    }
    let x = cols.remove(0);
    let labels: Vec<String> = match (&header, cols.len()) {
        (Some(h), _) if h.len() > cols.len() => h[1..=cols.len()].to_vec(),
        (_, 1) => vec!["z".into()],
        _ => vec!["left".into(), "right".into()],
    };
    for c in &cols {
        check(&x, c).map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
    }
    match (uniform_spacing(&x), resample_dx) {
        (_, Some(r)) => {
            let dx = parse_quantity(r, Dimension::Length)
                .map_err(|e| CliError::new(format!("error: --resample: {e}")))?;
            let mut xs = Vec::new();
            let mut tracks = Vec::new();
            for (l, c) in labels.into_iter().zip(cols) {
                let (a, b) = resample(&x, &c, dx).map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
                xs = a;
                tracks.push((l, b));
            }
            Ok(ProfileFile { x: xs, tracks, dx })
        }
        (Some(dx), None) => Ok(ProfileFile {
            x,
            tracks: labels.into_iter().zip(cols).collect(),
            dx,
        }),
        (None, None) => Err(CliError::new(format!(
            "{name}: error: the positions are not evenly spaced\n  = help: add --resample DX (e.g. --resample 0.25m) to interpolate onto a uniform grid"
        ))),
    }
}

fn classify_cmd(a: &ProfileArgs) -> Result<(), CliError> {
    let p = read_profile(&a.file, a.resample.as_deref())?;
    let name = a.file.display().to_string();
    let mut results = Vec::new();
    for (label, z) in &p.tracks {
        let c = classify(z, p.dx).map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
        results.push((label.clone(), c));
    }
    let first = &results[0].1;
    let text = match a.format {
        Format::Json => {
            let mut tracks = Map::new();
            for (l, c) in &results {
                tracks.insert(
                    l.clone(),
                    json!({"class": c.class.to_string(), "gd_n0": c.gd_n0, "w_free": c.w_free,
                           "gd_n0_free": c.gd_n0_free, "rms_m": c.rms_m, "rms_band_m": c.rms_band_m,
                           "band_cycles_per_m": c.band}),
                );
            }
            serde_json::to_string_pretty(&json!({
                "class": first.class.to_string(),
                "gd_n0": first.gd_n0,
                "w_free": first.w_free,
                "rms_m": first.rms_m,
                "rms_band_m": first.rms_band_m,
                "length_m": p.x[p.x.len() - 1] - p.x[0],
                "dx_m": p.dx,
                "tracks": Value::Object(tracks),
                "units": {"gd_n0": "m^3 (m^2 per cycle/m), at n0 = 0.1 cycles/m, w = 2"},
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        _ => {
            let mut t = Table::new(
                &[
                    "track",
                    "class",
                    "Gd(n0) 1e-6 m³",
                    "w (free fit)",
                    "RMS in band mm",
                    "RMS all mm",
                    "band cycles/m",
                ],
                &[0, 1],
            );
            for (l, c) in &results {
                t.row(vec![
                    l.clone(),
                    c.class.to_string(),
                    format!("{:.1}", c.gd_n0 * 1e6),
                    format!("{:.2}", c.w_free),
                    format!("{:.2}", c.rms_band_m * 1e3),
                    format!("{:.1}", c.rms_m * 1e3),
                    format!("{:.3}–{:.2}", c.band.0, c.band.1),
                ]);
            }
            format!(
                "{name}: {:.1} m at {} m spacing; ISO 8608 class from Gd(n0) with w = 2\n\n",
                p.x[p.x.len() - 1] - p.x[0],
                p.dx
            ) + &t.render()
        }
    };
    write_output(a.out.as_deref(), &text, None)
}

fn psd(a: &ProfileArgs) -> Result<(), CliError> {
    let p = read_profile(&a.file, a.resample.as_deref())?;
    let name = a.file.display().to_string();
    let nper = jounce::spectral::roughness::segment_length(p.x.len(), p.dx);
    let mut ests = Vec::new();
    for (l, z) in &p.tracks {
        let w = welch(z, 1.0 / p.dx, nper.min(z.len()), Detrend::Linear)
            .map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
        ests.push((l.clone(), w));
    }
    if let Some(path) = &a.plot {
        let mut curves: Vec<Curve> = ests
            .iter()
            .map(|(l, w)| Curve {
                label: format!("{l} (Welch, {} segments)", w.segments),
                unit: "m³".into(),
                x: w.frequency[1..].to_vec(),
                y: w.psd[1..].to_vec(),
                phase_deg: None,
            })
            .collect();
        let ns: Vec<f64> = (0..50)
            .map(|i| 0.011 * (2.83f64 / 0.011).powf(i as f64 / 49.0))
            .collect();
        for (c, lo, _, _) in ISO8608_CLASSES.iter().skip(1).take(5) {
            curves.push(Curve {
                label: format!("ISO 8608 {}/{c} boundary", (*c as u8 - 1) as char),
                unit: "m³".into(),
                x: ns.clone(),
                y: ns.iter().map(|n| lo * 1e-6 * (n / 0.1).powi(-2)).collect(),
                phase_deg: None,
            });
        }
        let spec = PlotSpec {
            title: format!("{name}: displacement PSD"),
            x_label: "spatial frequency (cycles/m)".into(),
            y_label: "Gd (m³ = m²/(cycle/m))".into(),
            log_x: true,
            log_y: true,
            phase_panel: false,
        };
        plot::write(path, &spec, &curves, None)?;
    }
    let text = match a.format {
        Format::Json => {
            let mut m = Map::new();
            for (l, w) in &ests {
                m.insert(
                    l.clone(),
                    serde_json::to_value(w).map_err(|e| CliError::new(e.to_string()))?,
                );
            }
            serde_json::to_string(&Value::Object(m)).map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        Format::Csv => {
            let mut header = vec!["n_cycles_per_m".to_string()];
            header.extend(ests.iter().map(|(l, _)| format!("{l}:psd [m^3]")));
            let rows: Vec<Vec<String>> = (0..ests[0].1.frequency.len())
                .map(|i| {
                    let mut r = vec![format!("{}", ests[0].1.frequency[i])];
                    r.extend(ests.iter().map(|(_, w)| format!("{}", w.psd[i])));
                    r
                })
                .collect();
            csv_string(&header, &rows)?
        }
        Format::Table => {
            let w = &ests[0].1;
            format!(
                "{name}: Welch PSD, {} segments of {} samples (Hann, 50 % overlap, linear detrend)\nresolution {:.4} cycles/m, {:.0} degrees of freedom, 90 % interval ×{:.2}…×{:.2}\nUse --format csv|json for the values or --plot FILE.svg|png.\n",
                w.segments,
                nper,
                w.resolution,
                w.dof,
                w.confidence_90.0,
                w.confidence_90.1
            )
        }
    };
    write_output(a.out.as_deref(), &text, None)
}

/// Options of `jounce random`.
#[derive(Args)]
pub struct RandomArgs {
    /// Model file or preset name.
    pub model: String,
    /// Road spectrum, e.g. iso8608:C.
    #[arg(long)]
    pub road: String,
    /// Speed, e.g. 80km/h.
    #[arg(long)]
    pub speed: String,
    /// identical, independent, or coherent:a=METRES.
    #[arg(long, default_value = "independent")]
    pub tracks: String,
    /// Output channel (repeatable). Default: every DOF acceleration.
    #[arg(long = "output")]
    pub outputs: Vec<String>,
    /// Frequency band of the RMS, Hz.
    #[arg(long, default_value = "0.05")]
    pub from: String,
    #[arg(long, default_value = "100")]
    pub to: String,
    #[arg(long, default_value_t = 4000)]
    pub points: usize,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the output PSDs (log-log) to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn random(a: &RandomArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    crate::io::note_linearised(&a.model, &loaded.model);
    let model = &loaded.model;
    let psd = psd_arg(&a.road)?;
    let speed = quantity(&a.speed, Dimension::Speed, "speed")?;
    if speed <= 0.0 {
        return Err(CliError::new("error: --speed must be positive"));
    }
    let q = |s: &str, w: &str| quantity(s, Dimension::Frequency, w);
    let f = FrequencyGrid::Log {
        from: q(&a.from, "from")?,
        to: q(&a.to, "to")?,
        points: a.points,
    }
    .frequencies()
    .map_err(|e| CliError::new(format!("error: {e}")))?;
    let chans: Vec<&jounce::model::Channel> = if a.outputs.is_empty() {
        model
            .dof_names()
            .iter()
            .map(|d| model.channel(&format!("{d}.acc")).expect("dof acc channel"))
            .collect()
    } else {
        a.outputs
            .iter()
            .map(|o| channel_by_name(model, o))
            .collect::<Result<_, _>>()?
    };
    let frf = FrequencyResponse::new(model)
        .map_err(|e| CliError::new(format!("{}: error: {e}", a.model)))?;
    let road = RandomRoad {
        psd,
        speed,
        tracks: parse_tracks(&a.tracks)?,
    };
    let r = random_response(&frf, &road, &chans, &f)
        .map_err(|e| CliError::new(format!("{}: error: {e}", a.model)))?;
    // Second method where it applies (white-velocity road, rational coherence, finite variance).
    let exact: Vec<Option<f64>> = chans
        .iter()
        .map(|c| {
            jounce::spectral::covariance::white_velocity_variance(model, &road, &[c])
                .ok()
                .map(|v| v[0].max(0.0).sqrt())
        })
        .collect();
    if let Some(p) = &a.plot {
        let curves: Vec<Curve> = r
            .outputs
            .iter()
            .map(|o| Curve {
                label: format!("{} ({}²/Hz)", o.name, o.unit),
                unit: format!("{}²/Hz", o.unit),
                x: f.clone(),
                y: o.psd.clone(),
                phase_deg: None,
            })
            .collect();
        let spec = PlotSpec {
            title: format!("{} on {} at {:.1} km/h", model.name, a.road, speed * 3.6),
            x_label: "frequency (Hz)".into(),
            y_label: "response PSD (see legend)".into(),
            log_x: true,
            log_y: true,
            phase_panel: false,
        };
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    let text = match a.format {
        Format::Json => {
            let mut m = Map::new();
            for (o, ex) in r.outputs.iter().zip(&exact) {
                m.insert(
                    o.name.clone(),
                    json!({"unit": o.unit, "rms": o.rms, "rms_exact_all_frequencies": ex,
                           "moments": o.moments, "zero_crossing_hz": o.zero_crossing_hz,
                           "psd": o.psd}),
                );
            }
            serde_json::to_string(&json!({
                "model": model.name, "road": a.road, "speed_m_per_s": speed,
                "band_hz": [f[0], f[f.len() - 1]], "frequency_hz": f,
                "road_psd_m2_per_hz": r.road_psd, "outputs": Value::Object(m),
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        Format::Csv => {
            let mut header = vec!["frequency_hz".to_string(), "road_psd [m^2/Hz]".to_string()];
            header.extend(
                r.outputs
                    .iter()
                    .map(|o| format!("{}:psd [{}^2/Hz]", o.name, o.unit)),
            );
            let rows: Vec<Vec<String>> = (0..f.len())
                .map(|i| {
                    let mut row = vec![format!("{}", f[i]), format!("{}", r.road_psd[i])];
                    row.extend(r.outputs.iter().map(|o| format!("{}", o.psd[i])));
                    row
                })
                .collect();
            csv_string(&header, &rows)?
        }
        Format::Table => {
            let mut t = Table::new(
                &[
                    "output",
                    "unit",
                    "RMS (band)",
                    "RMS exact (all f)",
                    "zero crossings Hz",
                ],
                &[0, 1],
            );
            for (o, ex) in r.outputs.iter().zip(&exact) {
                t.row(vec![
                    o.name.clone(),
                    o.unit.clone(),
                    format!("{:.4e}", o.rms),
                    ex.map_or("-".into(), |x| format!("{x:.4e}")),
                    format!("{:.3}", o.zero_crossing_hz),
                ]);
            }
            format!(
                "{}: random road {} at {:.1} km/h, tracks {}; RMS over {}–{} Hz\n\n",
                model.name,
                a.road,
                speed * 3.6,
                a.tracks,
                f[0],
                f[f.len() - 1]
            ) + &t.render()
        }
    };
    write_output(a.out.as_deref(), &text, loaded.path.as_deref())
}

fn iri_cmd(a: &IriArgs) -> Result<(), CliError> {
    let pa = &a.profile;
    let p = read_profile(&pa.file, pa.resample.as_deref())?;
    let name = pa.file.display().to_string();
    let seg = a
        .segment
        .as_deref()
        .map(|s| quantity(s, Dimension::Length, "segment"))
        .transpose()?;
    if seg.is_some_and(|s| s <= 0.0) {
        return Err(CliError::new("error: --segment must be positive"));
    }
    let mut results = Vec::new();
    for (label, z) in &p.tracks {
        let r = jounce::ride::iri::iri(z, p.dx, seg)
            .map_err(|e| CliError::new(format!("{name}: error: {e}")))?;
        results.push((label.clone(), r));
    }
    let mean = results.iter().map(|(_, r)| r.iri_m_per_km).sum::<f64>() / results.len() as f64;
    let text = match pa.format {
        Format::Json => {
            let mut tracks = Map::new();
            for (l, r) in &results {
                tracks.insert(
                    l.clone(),
                    serde_json::to_value(r).map_err(|e| CliError::new(e.to_string()))?,
                );
            }
            serde_json::to_string_pretty(&json!({
                "iri_m_per_km": mean,
                "speed_km_per_h": 80.0,
                "moving_average_m": 0.25,
                "tracks": Value::Object(tracks),
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        _ => {
            let mut t = Table::new(&["track", "from m", "to m", "IRI m/km"], &[0]);
            for (l, r) in &results {
                for (a0, a1, v) in &r.segments {
                    t.row(vec![
                        l.clone(),
                        format!("{:.1}", p.x[0] + a0),
                        format!("{:.1}", p.x[0] + a1),
                        format!("{v:.3}"),
                    ]);
                }
                t.row(vec![
                    format!("{l} (all)"),
                    String::new(),
                    String::new(),
                    format!("{:.3}", r.iri_m_per_km),
                ]);
            }
            format!("{name}: IRI (ASTM E1926 golden car, 80 km/h, 250 mm moving average)\n\n")
                + &t.render()
        }
    };
    write_output(pa.out.as_deref(), &text, None)
}
