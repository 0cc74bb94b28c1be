//! `jounce comfort`: ISO 2631-1 comfort of a recording (streamed) or of a model on a road.
//! Arguments become a request of [`jounce::study::comfort`], the library evaluates it, a writer
//! prints the result.

use std::fs::File;
use std::path::{Path, PathBuf};

use clap::Args;
use jounce::comfort::weighting::Weighting;
use jounce::road::shapes::Shape;
use jounce::study::comfort::{
    evaluate_recording, evaluate_recording_bytes, parse_speeds, ComfortRoad, ModelComfort,
    ModelComfortRequest, RecordingComfort, RecordingRequest,
};
use jounce::study::{Table, Tabular};
use jounce::units::Dimension;
use serde::Serialize;

use crate::frf::quantity_opt;
use crate::io::CliError;
use crate::mapped::Mapped;
use crate::plot::{Curve, PlotSpec};
use crate::{write, Output};

#[derive(Args)]
pub struct ComfortArgs {
    /// CSV recording (or Parquet, `FILE.parquet`, with the `parquet` feature): a header naming the columns (`time_s` optional, one column per axis), or
    /// no header with the axes in the order of --axes; separators comma, semicolon, space or tab.
    /// With --channel: a model file or preset instead.
    pub file: PathBuf,
    /// Model mode: acceleration channel(s) to judge, e.g. seat_driver.z.acc.
    #[arg(long = "channel")]
    pub channels: Vec<String>,
    /// Model mode: `sine:wavelength=4.5m,amplitude=50mm` (swept through --speed) or a road
    /// spectrum such as iso8608:C.
    #[arg(long)]
    pub road: Option<String>,
    /// Model mode: a speed (80km/h) or a range (0km/h..200km/h).
    #[arg(long)]
    pub speed: Option<String>,
    /// Model mode: number of speeds in a range.
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    /// Sample rate, Hz (else taken from a `time_s` column).
    #[arg(long)]
    pub fs: Option<f64>,
    /// Axes (column names), e.g. x,y,z.
    #[arg(long, value_delimiter = ',', default_value = "z")]
    pub axes: Vec<String>,
    /// Weighting for every axis (default: wk for z, wd for x and y, we for roll, pitch and yaw).
    #[arg(long)]
    pub weighting: Option<String>,
    /// Unit of the samples: `m/s2` or `g`.
    #[arg(long, default_value = "m/s2")]
    pub unit: String,
    /// Running-RMS time constant, s.
    #[arg(long, default_value_t = 1.0)]
    pub tau: f64,
    /// Settling time excluded from the metrics, s.
    #[arg(long, default_value_t = 0.0)]
    pub skip: f64,
    /// Daily exposure duration for A(8) and the health guidance, e.g. 8h (default: the
    /// recording's duration).
    #[arg(long)]
    pub exposure: Option<String>,
    /// Posture for the vector sum factors: seated (health/comfort factors 1.4, 1.4, 1 for x, y, z).
    #[arg(long, default_value = "seated")]
    pub posture: String,
    #[command(flatten)]
    pub output: Output,
    /// Plot the one-third-octave band RMS (unweighted and weighted) against the ISO 2631:1985
    /// boundaries to .svg or .png (recordings only).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Leave out the one-third-octave spectra and their ISO 2631:1985 boundaries (recordings
    /// only): the ISO 2631-1 metrics and guidance alone, the same numbers with a third less
    /// work on a long recording.
    #[arg(long)]
    pub no_spectra: bool,
}

/// A library error with this command's flags (messages name fields as `fs`, `points`).
pub(crate) fn fail(e: jounce::Error, source: &str) -> CliError {
    let flags = [("channels", "--channel"), ("speeds", "--speed")];
    let CliError(s) = write::fail(&e, Some(source), &flags);
    CliError(s.replace("`fs`", "--fs").replace("`points`", "--points"))
}

/// `--weighting` / the weighting name: the library's message and the list of names.
pub(crate) fn weighting_arg(s: &str) -> Result<Weighting, CliError> {
    s.parse().map_err(|e: jounce::diagnostic::InvalidInput| {
        write::fail(&e.into(), None, &[("weighting", "")])
    })
}

/// Peak resident memory of this process, KiB (Linux), for the flat-memory check.
fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

pub fn run(a: &ComfortArgs) -> Result<(), CliError> {
    if !a.channels.is_empty() {
        return run_model(a);
    }
    let name = a.file.display().to_string();
    let req = RecordingRequest {
        fs: a.fs,
        axes: a.axes.clone(),
        weighting: a.weighting.as_deref().map(weighting_arg).transpose()?,
        unit: a.unit.parse().map_err(|e| fail(e, &name))?,
        tau: a.tau,
        skip: a.skip,
        exposure: quantity_opt(a.exposure.as_deref(), Dimension::Time, "exposure")?,
        posture: a.posture.parse().map_err(|e| fail(e, &name))?,
        spectra: !a.no_spectra,
    };
    if a.no_spectra && a.plot.is_some() {
        return Err(CliError::new(
            "error: --plot draws the band spectrum, which --no-spectra leaves out: drop one of them",
        ));
    }
    let is_parquet = a
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    let r = if is_parquet {
        crate::parquet_in::evaluate(&a.file, &req, &|e| fail(e, &name))?
    } else {
        let f = File::open(&a.file)
            .map_err(|e| CliError::new(format!("{name}: error: cannot open: {e}")))?;
        // Progress over the bytes read, for long files on a terminal.
        let size = f.metadata().map(|m| m.len()).unwrap_or(0);
        let template =
            "{spinner} reading [{bar:40}] {bytes}/{total_bytes} ({bytes_per_sec}, eta {eta})";
        let r = write::with_progress(size > 50_000_000, size, template, |set| {
            // Mapped: the library reads the file's bytes in place (no copy through a read
            // buffer), and the pages it has passed are given back as it goes.
            match Mapped::of(&f) {
                Some(m) => evaluate_recording_bytes(m.bytes(), &req, &mut |bytes| {
                    set(bytes);
                    m.release_before(bytes);
                }),
                None => evaluate_recording(f, &req, &mut |bytes| set(bytes)),
            }
        });
        r.map_err(|e| fail(e, &name))?
    };
    if let Some(p) = &a.plot {
        plot_bands(p, &name, &r)?;
    }
    #[derive(Serialize)]
    struct Out<'a> {
        file: &'a str,
        #[serde(flatten)]
        result: &'a RecordingComfort,
        peak_rss_kib: Option<u64>,
    }
    impl Tabular for Out<'_> {
        fn tables(&self) -> Vec<Table> {
            self.result.tables()
        }
    }
    let peak_rss_kib = peak_rss_kib();
    let out = Out {
        file: &name,
        result: &r,
        peak_rss_kib,
    };
    a.output.write(&out, true, None, |t| {
        format!("{name}: {}\n{}", write::described(&t[0]), r.summary())
    })
}

fn run_model(a: &ComfortArgs) -> Result<(), CliError> {
    if a.plot.is_some() {
        return Err(CliError::new("error: --plot: only a recording's band spectrum is plotted; with --channel use --format json or csv"));
    }
    if a.no_spectra {
        return Err(CliError::new(
            "error: --no-spectra applies to recordings only: model mode's bands come from the response spectrum it computes anyway, so leaving them out saves nothing",
        ));
    }
    let arg = a.file.display().to_string();
    let loaded = crate::frf::linearised(&arg)?;
    let model = &loaded.model;
    let need = |v: &Option<String>, f: &str| {
        (v.clone()).ok_or_else(|| CliError::new(format!("error: model mode needs --{f}")))
    };
    let (road, speed) = (need(&a.road, "road")?, need(&a.speed, "speed")?);
    let speeds = parse_speeds(&speed, a.points).map_err(|e| fail(e, &arg))?;
    for c in &a.channels {
        crate::frf::channel_by_name(model, c, "--channel")?;
    }
    let road_req = if road.starts_with("sine:") {
        let shape =
            Shape::parse(&road).map_err(|e| CliError::new(format!("error: --road: {e}")))?;
        ComfortRoad::try_from(shape).map_err(|e| fail(e, &arg))?
    } else {
        ComfortRoad::Random(crate::road::psd_arg(&road)?)
    };
    let r = ModelComfortRequest {
        channels: a.channels.clone(),
        road: road_req,
        speeds,
        weighting: a.weighting.as_deref().map(weighting_arg).transpose()?,
    }
    .run(model)
    .map_err(|e| fail(e, &arg))?;
    #[derive(Serialize)]
    struct Out<'a> {
        road: &'a str,
        #[serde(flatten)]
        result: &'a ModelComfort,
    }
    impl Tabular for Out<'_> {
        fn tables(&self) -> Vec<Table> {
            self.result.tables()
        }
    }
    let out = Out {
        road: &road,
        result: &r,
    };
    a.output.write(&out, false, None, |t| {
        let summary = format!("{}: comfort on {road}\n\n{}", model.name(), r.summary());
        // Over a speed range, every speed: the summary alone would show the ends only.
        if t[0].n_rows() > r.channels.len() {
            format!("{summary}\n{}", write::text(&t[0]))
        } else {
            summary
        }
    })
}

/// The one-third-octave band RMS (unweighted and weighted) against the 1985 FDP boundaries.
fn plot_bands(path: &Path, name: &str, r: &RecordingComfort) -> Result<(), CliError> {
    let mut curves = Vec::new();
    for (ax, bands) in &r.third_octave {
        let Some(b) = bands else { continue };
        let x: Vec<f64> = b.iter().map(|b| b.centre_hz).collect();
        let unweighted = b.iter().map(|b| b.rms).collect();
        curves.push(Curve::new(
            format!("{ax} band RMS (unweighted)"),
            x.clone(),
            unweighted,
        ));
        let weighted = b.iter().map(|b| b.a_w).collect();
        curves.push(Curve::new(format!("{ax} band RMS (weighted)"), x, weighted));
    }
    if curves.is_empty() {
        return Err(CliError::new(format!(
            "{name}: error: the recording is shorter than one 16 s spectrum segment; no band spectrum to plot"
        )));
    }
    let fdp = &r.tables()[2];
    let x = fdp.columns[0].reals().unwrap_or_default();
    for c in &fdp.columns {
        if ["fdp_24_h", "fdp_8_h", "fdp_1_h", "fdp_1_min"].contains(&c.name.as_str()) {
            curves.push(Curve::new(
                c.label.clone(),
                x.clone(),
                c.reals().unwrap_or_default(),
            ));
        }
    }
    let title = format!("{name}: one-third-octave band RMS");
    let (x, y) = ("band centre frequency (Hz)", "acceleration RMS (m/s²)");
    crate::plot::write(
        path,
        &PlotSpec::new(title, x, y, (true, true)),
        &curves,
        None,
    )
}
