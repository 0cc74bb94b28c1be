//! `jounce road synth|psd|classify|iri|shape` and `jounce random`: arguments to a
//! [`jounce::study::road`] or [`jounce::study::random`] request, the result to a writer.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use jounce::frequency::FrequencyGrid;
use jounce::road::profile::{ProfileData, UniformProfile};
use jounce::road::shapes::Shape;
use jounce::road::synth::TrackModel;
use jounce::road::RoadPsd;
use jounce::study::random::RandomRequest;
use jounce::study::road::{
    iso8608_boundaries, ClassifyRequest, ClassifyResult, IriRequest, PsdRequest, PsdResult,
    ShapeRequest, SynthRequest,
};
use jounce::study::Tabular;
use jounce::units::Dimension;

use crate::frf::{channel_by_name, quantity, quantity_opt};
use crate::io::{read_text, write_output, CliError};
use crate::plot::{self, Curve, PlotSpec};
use crate::{write, ModelArgs, Output};

#[derive(Subcommand)]
pub enum RoadCommand {
    /// Synthesise a random two-track profile from a PSD; CSV x_m, z_left_m, z_right_m.
    Synth(SynthArgs),
    /// Welch PSD of a profile file (one or two tracks), optionally plotted with the ISO 8608 classes.
    Psd(PsdArgs),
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
    /// identical, independent, coherent:a=METRES (coherence exp(−n·a)) or width:t=METRES (coherence by wavenumber × track width).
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
    #[command(flatten)]
    pub output: Output,
}

#[derive(Args)]
pub struct PsdArgs {
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Plot the PSD (log-log, with ISO 8608 class boundaries) to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// `--tracks`: identical, independent, coherent:a=METRES or width:t=METRES ([`TrackModel`]'s `FromStr`).
pub fn parse_tracks(s: &str) -> Result<TrackModel, CliError> {
    s.parse()
        .map_err(|e| CliError::new(format!("error: --tracks: {e}")))
}

/// A road spectrum from the command line ([`RoadPsd`]'s `FromStr`); `table:FILE` reads
/// (n cycles/m, Gd m³) rows ([`RoadPsd::from_table_text`]).
pub fn psd_arg(s: &str) -> Result<RoadPsd, CliError> {
    if let Some(path) = s.strip_prefix("table:") {
        let text = read_text(Path::new(path))?;
        return RoadPsd::from_table_text(&text).map_err(|e| CliError(e.render(path)));
    }
    s.parse().map_err(|e| CliError::new(format!("error: {e}")))
}

/// Read a profile file ([`ProfileData::parse`]), or `sample:NAME` one of the library's
/// [`samples`](jounce::road::samples), resampled onto `resample_dx` if given, with errors naming
/// the file and line.
pub fn read_profile(path: &Path, resample_dx: Option<&str>) -> Result<UniformProfile, CliError> {
    let name = path.display().to_string();
    let text = match name.strip_prefix("sample:") {
        Some(s) => jounce::road::samples::text(s)
            .ok_or_else(|| {
                CliError::new(format!(
                    "{name}: error: no sample profile `{s}`
  = help: samples: {}",
                    jounce::road::samples::names().join(", ")
                ))
            })?
            .to_string(),
        None => read_text(path)?,
    };
    let data = ProfileData::parse(&text).map_err(|e| CliError(e.render(&name)))?;
    let dx = quantity_opt(resample_dx, Dimension::Length, "resample")?;
    if dx.is_none() && data.spacing().is_none() {
        return Err(CliError::new(format!(
            "{name}: error: the positions are not evenly spaced\n  = help: add --resample DX (e.g. --resample 0.25m) to interpolate onto a uniform grid"
        )));
    }
    data.uniform(dx)
        .map_err(|e| write::fail(&e.into(), Some(&name), &[]))
}

pub fn run(cmd: &RoadCommand) -> Result<(), CliError> {
    match cmd {
        RoadCommand::Synth(a) => synth(a),
        RoadCommand::Psd(a) => psd(a),
        RoadCommand::Classify(a) => classify(a),
        RoadCommand::Iri(a) => iri(a),
        RoadCommand::Shape(a) => shape(a),
    }
}

fn synth(a: &SynthArgs) -> Result<(), CliError> {
    let psd = psd_arg(&a.psd)?;
    let q = |s: &str, what: &str| quantity(s, Dimension::Length, what);
    let req = SynthRequest {
        psd,
        length: q(&a.length, "length")?,
        dx: q(&a.dx, "dx")?,
        band: (a.n_min, a.n_max),
        seed: a.seed,
        tracks: parse_tracks(&a.tracks)?,
        method: (a.method.parse()).map_err(|e| CliError::new(format!("error: --method: {e}")))?,
    };
    let p = req.run().map_err(|e| write::fail(&e, None, &[]))?;
    write_output(a.out.as_deref(), &write::csv(&p.tables()[0])?, None)
}

fn shape(a: &ShapeArgs) -> Result<(), CliError> {
    let req = ShapeRequest {
        shape: Shape::parse(&a.shape).map_err(|e| CliError::new(format!("error: --shape: {e}")))?,
        length: quantity(&a.length, Dimension::Length, "length")?,
        dx: quantity(&a.dx, Dimension::Length, "dx")?,
    };
    let p = req.run().map_err(|e| write::fail(&e, None, &[]))?;
    write_output(a.out.as_deref(), &write::csv(&p.tables()[0])?, None)
}

fn classify(a: &ProfileArgs) -> Result<(), CliError> {
    let p = read_profile(&a.file, a.resample.as_deref())?;
    let name = a.file.display().to_string();
    let r = (ClassifyRequest.run(&p)).map_err(|e| write::fail(&e, Some(&name), &[]))?;
    a.output.write(&r, true, None, |_| classify_text(&name, &r))
}

fn classify_text(name: &str, r: &ClassifyResult) -> String {
    let header = "track|class|Gd(n0) 1e-6 m³|w (free fit)|RMS in band mm|RMS all mm|band cycles/m";
    let rows = r.tracks.iter().map(|(l, c)| {
        vec![
            l.clone(),
            c.class.to_string(),
            format!("{:.1}", c.gd_n0 * 1e6),
            format!("{:.2}", c.w_free),
            format!("{:.2}", c.rms_band_m * 1e3),
            format!("{:.1}", c.rms_m * 1e3),
            format!("{:.3}–{:.2}", c.band_cycles_per_m.0, c.band_cycles_per_m.1),
        ]
    });
    format!(
        "{name}: {:.1} m at {} m spacing; ISO 8608 class from Gd(n0) with w = 2\n\n",
        r.length_m, r.dx_m
    ) + &write::table(header, &[0, 1], rows)
}

fn psd(args: &PsdArgs) -> Result<(), CliError> {
    let a = &args.profile;
    let p = read_profile(&a.file, a.resample.as_deref())?;
    let name = a.file.display().to_string();
    let r = (PsdRequest::default().run(&p)).map_err(|e| write::fail(&e, Some(&name), &[]))?;
    if let Some(path) = &args.plot {
        psd_plot(path, &name, &r)?;
    }
    a.output.write(&r, false, None, |_| {
        let w = &r.tracks[0].1;
        format!(
            "{name}: Welch PSD, {} segments of {} samples (Hann, 50 % overlap, linear detrend)\nresolution {:.4} cycles/m, {:.0} degrees of freedom, 90 % interval ×{:.2}…×{:.2}\n{}",
            w.segments, r.segment, w.resolution, w.dof, w.confidence_90.0, w.confidence_90.1,
            if args.plot.is_some() { "" } else { "Use --format csv|json for the values or --plot FILE.svg|png.\n" }
        )
    })
}

fn psd_plot(path: &Path, name: &str, r: &PsdResult) -> Result<(), CliError> {
    let mut curves: Vec<Curve> = (r.tracks.iter())
        .map(|(l, w)| {
            let label = format!("{l} (Welch, {} segments)", w.segments);
            Curve::new(label, w.frequency[1..].to_vec(), w.psd[1..].to_vec())
        })
        .collect();
    curves.extend(
        iso8608_boundaries()
            .into_iter()
            .map(|(l, x, y)| Curve::new(l, x, y)),
    );
    let title = format!("{name}: displacement PSD");
    let y = "Gd (m³ = m²/(cycle/m))";
    let spec = PlotSpec::new(title, "spatial frequency (cycles/m)", y, (true, true));
    plot::write(path, &spec, &curves, None)
}

fn iri(a: &IriArgs) -> Result<(), CliError> {
    let pa = &a.profile;
    let p = read_profile(&pa.file, pa.resample.as_deref())?;
    let name = pa.file.display().to_string();
    let segment = quantity_opt(a.segment.as_deref(), Dimension::Length, "segment")?;
    let r = (IriRequest { segment }.run(&p)).map_err(|e| write::fail(&e, Some(&name), &[]))?;
    pa.output.write(&r, true, None, |t| {
        let what = format!("{name}: {}\n\n", t[0].description);
        // A track's total has no segment bounds: blank, not `-`.
        what + &write::text_with(&t[0], |name, _, cell| match name {
            "from_m" | "to_m" if cell == "-" => String::new(),
            _ => cell,
        })
    })
}

/// Options of `jounce random`.
#[derive(Args)]
pub struct RandomArgs {
    /// Road spectrum, e.g. iso8608:C.
    #[arg(long)]
    pub road: String,
    /// Speed, e.g. 80km/h.
    #[arg(long)]
    pub speed: String,
    /// identical, independent, coherent:a=METRES or width:t=METRES.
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
    #[command(flatten)]
    pub m: ModelArgs,
    /// Plot the output PSDs (log-log) to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn random(a: &RandomArgs) -> Result<(), CliError> {
    let loaded = crate::frf::linearised(&a.m.model)?;
    let model = &loaded.model;
    let road = psd_arg(&a.road)?;
    let speed = quantity(&a.speed, Dimension::Speed, "speed")?;
    let q = |s: &str, w: &str| quantity(s, Dimension::Frequency, w);
    let frequencies = FrequencyGrid::Log {
        from: q(&a.from, "from")?,
        to: q(&a.to, "to")?,
        points: a.points,
    };
    for o in &a.outputs {
        channel_by_name(model, o, "--output")?;
    }
    let req = RandomRequest {
        road,
        road_label: a.road.clone(),
        speed,
        tracks: parse_tracks(&a.tracks)?,
        outputs: a.outputs.clone(),
        frequencies,
    };
    let flags = [("frequencies", "")];
    let r = (req.run(model)).map_err(|e| write::fail(&e, Some(&a.m.model), &flags))?;
    let tables = r.tables();
    if let Some(p) = &a.plot {
        let curves = plot::curves(&tables[0], |c| c.label.clone());
        let kmh = r.speed_m_per_s * 3.6;
        let title = format!("{} on {} at {kmh:.1} km/h", r.model, r.road);
        let spec = PlotSpec::new(
            title,
            "frequency (Hz)",
            "response PSD",
            PlotSpec::scales(&tables[0]),
        );
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    a.m.output.write(&r, false, loaded.path.as_deref(), |t| {
        format!(
            "{}: random road {} at {:.1} km/h, tracks {}; RMS over {}–{} Hz\n\n{}",
            r.model,
            r.road,
            r.speed_m_per_s * 3.6,
            a.tracks,
            r.band_hz[0],
            r.band_hz[1],
            write::text(&t[1])
        )
    })
}
