//! `jounce comfort RECORDING.csv`: ISO 2631-1 metrics of measured accelerations, streamed.

use std::cell::Cell;
use std::fs::File;
use std::io::{BufRead, BufReader, IsTerminal, Read};
use std::path::PathBuf;
use std::rc::Rc;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use jounce::comfort::filter::WeightingFilter;
use jounce::comfort::metrics::{vector_sum, Accumulator};
use jounce::comfort::weighting::Weighting;
use jounce::units::STANDARD_GRAVITY;
use serde_json::{json, Map, Value};

use crate::io::{write_output, CliError, Table};
use crate::Format;

#[derive(Args)]
pub struct ComfortArgs {
    /// CSV recording: a header naming the columns (`time_s` optional, one column per axis), or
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
    /// Weighting for every axis (default: wk for z, wd for x and y).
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
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot the one-third-octave band RMS (unweighted and weighted) against the ISO 2631:1985
    /// boundaries to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

fn split(l: &str) -> Vec<&str> {
    l.split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|f| !f.is_empty())
        .collect()
}

/// A reader that counts the bytes it hands out (for the progress bar).
struct CountingReader<R> {
    inner: R,
    bytes: Rc<Cell<u64>>,
}

impl<R: Read> Read for CountingReader<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.bytes.set(self.bytes.get() + n as u64);
        Ok(n)
    }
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
    let scale = match a.unit.as_str() {
        "m/s2" | "m/s^2" | "m/s²" => 1.0,
        "g" => STANDARD_GRAVITY,
        u => return Err(CliError::new(format!("error: --unit `{u}`: use m/s2 or g"))),
    };
    if a.posture != "seated" {
        return Err(CliError::new(
            "error: --posture: only `seated` is implemented",
        ));
    }
    if a.tau.is_nan() || a.tau <= 0.0 || a.skip < 0.0 {
        return Err(CliError::new(
            "error: --tau must be positive and --skip not negative",
        ));
    }
    let f = File::open(&a.file)
        .map_err(|e| CliError::new(format!("{name}: error: cannot open: {e}")))?;
    // Progress over the bytes read, for long files on a terminal.
    let size = f.metadata().map(|m| m.len()).unwrap_or(0);
    let read_bytes = Rc::new(Cell::new(0u64));
    let bar = (size > 50_000_000 && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(size);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} reading [{bar:40}] {bytes}/{total_bytes} ({bytes_per_sec}, eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    });
    let counted = CountingReader {
        inner: f,
        bytes: read_bytes.clone(),
    };
    let mut lines = BufReader::new(counted).lines().enumerate();
    // First non-comment line: header or data.
    let mut first: Option<(usize, String)> = None;
    for (ln, l) in lines.by_ref() {
        let l = l.map_err(|e| CliError::new(format!("{name}: error: cannot read: {e}")))?;
        let t = l.trim();
        if !t.is_empty() && !t.starts_with('#') {
            first = Some((ln, t.to_string()));
            break;
        }
    }
    let (first_ln, first_line) =
        first.ok_or_else(|| CliError::new(format!("{name}: error: the recording is empty")))?;
    let cells = split(&first_line);
    let is_header = cells.iter().any(|c| c.parse::<f64>().is_err());
    let columns: Vec<String> = if is_header {
        cells
            .iter()
            .map(|c| c.trim_matches('"').to_string())
            .collect()
    } else {
        a.axes.clone()
    };
    let time_col = columns
        .iter()
        .position(|c| c == "time_s" || c == "t_s" || c == "time");
    let axis_cols: Vec<usize> = a
        .axes
        .iter()
        .map(|ax| {
            columns.iter().position(|c| c == ax).ok_or_else(|| {
                CliError::new(format!(
                    "{name}: error: no column `{ax}` for axis {ax}\n  = help: columns: {}",
                    columns.join(", ")
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    // Sample rate from --fs, or from the time column (checked to be uniform as we go).
    let mut pending: Vec<(usize, Vec<f64>)> = Vec::new();
    let parse_row = |ln: usize, line: &str| -> Result<Vec<f64>, CliError> {
        let cells = split(line);
        if cells.len() < columns.len() {
            return Err(CliError::new(format!(
                "{name}:{}: error: expected {} columns, found {}",
                ln + 1,
                columns.len(),
                cells.len()
            )));
        }
        cells
            .iter()
            .enumerate()
            .map(|(i, c)| {
                c.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        CliError::new(format!(
                            "{name}:{}: error: `{c}` in column `{}` is not a finite number",
                            ln + 1,
                            columns.get(i).map_or("?", |s| s.as_str())
                        ))
                    })
            })
            .collect()
    };
    if !is_header {
        pending.push((first_ln, parse_row(first_ln, &first_line)?));
    }
    let mut next_row =
        |pending: &mut Vec<(usize, Vec<f64>)>| -> Result<Option<(usize, Vec<f64>)>, CliError> {
            if let Some(r) = pending.pop() {
                return Ok(Some(r));
            }
            for (ln, l) in lines.by_ref() {
                let l = l.map_err(|e| CliError::new(format!("{name}: error: cannot read: {e}")))?;
                let t = l.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                return parse_row(ln, t).map(|r| Some((ln, r)));
            }
            Ok(None)
        };
    let fs = match (a.fs, time_col) {
        (Some(fs), _) => fs,
        (None, Some(tc)) => {
            let r0 = next_row(&mut pending)?;
            let r1 = next_row(&mut pending)?;
            match (r0, r1) {
                (Some(x0), Some(x1)) => {
                    let dt = x1.1[tc] - x0.1[tc];
                    if dt.is_nan() || dt <= 0.0 {
                        return Err(CliError::new(format!(
                            "{name}:{}: error: time does not increase",
                            x1.0 + 1
                        )));
                    }
                    pending.push(x1);
                    pending.push(x0);
                    1.0 / dt
                }
                _ => {
                    return Err(CliError::new(format!(
                        "{name}: error: fewer than two samples"
                    )))
                }
            }
        }
        (None, None) => {
            return Err(CliError::new(format!(
                "{name}: error: no sample rate\n  = help: give --fs HZ or a `time_s` column"
            )))
        }
    };
    if !(fs > 0.0 && fs.is_finite()) {
        return Err(CliError::new("error: --fs must be positive"));
    }
    let weightings: Vec<Weighting> = a
        .axes
        .iter()
        .map(|ax| match &a.weighting {
            Some(w) => Weighting::parse(w)
                .ok_or_else(|| CliError::new(format!("error: unknown weighting `{w}`"))),
            None => Ok(if ax == "z" {
                Weighting::Wk
            } else {
                Weighting::Wd
            }),
        })
        .collect::<Result<_, _>>()?;
    let mut accs: Vec<Accumulator> = weightings
        .iter()
        .map(|w| {
            WeightingFilter::new(*w, fs)
                .map(|f| Accumulator::new(f, a.tau, a.skip))
                .map_err(|e| CliError::new(format!("{name}: error: {e}")))
        })
        .collect::<Result<_, _>>()?;
    // One-third-octave spectra: a streaming Welch estimate per axis (16 s segments, so the 1 Hz
    // band holds several bins), and Wf on z for the motion-sickness dose.
    let nper = ((16.0 * fs) as usize).next_power_of_two();
    let mut welches: Vec<jounce::spectral::welch::StreamingWelch> = a
        .axes
        .iter()
        .map(|_| jounce::spectral::welch::StreamingWelch::new(fs, nper))
        .collect();
    let z_axis = a.axes.iter().position(|x| x == "z");
    let mut wf = match z_axis {
        Some(_) => Some(Accumulator::new(
            WeightingFilter::new(Weighting::Wf, fs)
                .map_err(|e| CliError::new(format!("{name}: error: {e}")))?,
            a.tau,
            a.skip,
        )),
        None => None,
    };
    let dt = 1.0 / fs;
    let mut last_t: Option<f64> = None;
    let mut samples = 0usize;
    while let Some((ln, row)) = next_row(&mut pending)? {
        if let (Some(tc), true) = (time_col, a.fs.is_none()) {
            let t = row[tc];
            if let Some(prev) = last_t {
                if ((t - prev) - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9 * t.abs() {
                    return Err(CliError::new(format!(
                        "{name}:{}: error: uneven time column: step {} s where {} s is expected\n  = help: resample the recording or give --fs to ignore the time column",
                        ln + 1,
                        t - prev,
                        dt
                    )));
                }
            }
            last_t = Some(t);
        }
        for ((acc, wl), &c) in accs.iter_mut().zip(welches.iter_mut()).zip(&axis_cols) {
            let v = row[c] * scale;
            acc.push(v);
            wl.push(v);
        }
        if let (Some(w), Some(zi)) = (wf.as_mut(), z_axis) {
            w.push(row[axis_cols[zi]] * scale);
        }
        samples += 1;
        if samples.is_multiple_of(65_536) {
            if let Some(b) = &bar {
                b.set_position(read_bytes.get());
            }
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if samples == 0 {
        return Err(CliError::new(format!(
            "{name}: error: the recording has no data rows"
        )));
    }
    let results: Vec<_> = accs.iter().map(|a| a.finish()).collect();
    use jounce::comfort::iso2631_1985::Direction;
    let spectra: Vec<Option<jounce::comfort::model::PsdComfort>> = welches
        .iter()
        .zip(&a.axes)
        .zip(&weightings)
        .map(|((wl, ax), w)| {
            let (f, p) = wl.finish();
            let dir = if ax == "z" {
                Direction::Vertical
            } else {
                Direction::Horizontal
            };
            (!f.is_empty()).then(|| jounce::comfort::model::psd_comfort(&f, &p, *w, dir))
        })
        .collect();
    let msdv = wf.as_ref().map(|w| {
        let m = w.finish();
        jounce::comfort::assessment::msdv(m.a_w, m.duration_s)
    });
    if let Some(p) = &a.plot {
        plot_bands(p, &name, &a.axes, &spectra)?;
    }
    let factor = |ax: &str| if ax == "z" { 1.0 } else { 1.4 };
    let vsum = vector_sum(
        &a.axes
            .iter()
            .zip(&results)
            .map(|(ax, r)| (factor(ax), r.a_w))
            .collect::<Vec<_>>(),
    );
    let dominant = a
        .axes
        .iter()
        .zip(&results)
        .map(|(ax, r)| (ax.clone(), factor(ax) * r.a_w))
        .fold((String::new(), 0.0), |m, x| if x.1 > m.1 { x } else { m });
    use jounce::comfort::assessment::{
        a8, comfort_reactions, directive_a8, directive_vdv, zone, zone_vdv,
    };
    let duration = samples as f64 * dt;
    let hours = match &a.exposure {
        Some(e) => crate::frf::quantity(e, jounce::units::Dimension::Time, "exposure")? / 3600.0,
        None => duration / 3600.0,
    };
    let daily = a8(dominant.1, hours);
    // The dominant axis' VDV scaled to the exposure by the fourth-power rule.
    let dom_i = a.axes.iter().position(|x| *x == dominant.0).unwrap_or(0);
    let vdv_day = results[dom_i].vdv * factor(&dominant.0) * (hours * 3600.0 / duration).powf(0.25);
    let comfort_sum = vector_sum(&results.iter().map(|r| (1.0, r.a_w)).collect::<Vec<_>>());
    let health = json!({
        "exposure_hours": hours,
        "dominant_axis": dominant.0,
        "a8_m_per_s2": daily,
        "directive_2002_44_a8": directive_a8(daily),
        "vdv_exposure_m_per_s1_75": vdv_day,
        "directive_2002_44_vdv": directive_vdv(vdv_day),
        "caution_zone_b1": zone(dominant.1, hours, false, (0.43, 0.86)),
        "caution_zone_b1_alternative_0_45_0_90": zone(dominant.1, hours, false, (0.45, 0.90)),
        "caution_zone_b2": zone(dominant.1, hours, true, (0.43, 0.86)),
        "vdv_zone": zone_vdv(vdv_day),
        "status": "zone bounds unverified (0.43/0.86 or 0.45/0.90 m/s² at 8 h)",
    });
    let comfort = json!({
        "vector_sum_seat_m_per_s2": comfort_sum,
        "reactions": comfort_reactions(comfort_sum),
    });
    let text = match a.format {
        Format::Json => {
            let mut axes = Map::new();
            for ((ax, r), w) in a.axes.iter().zip(&results).zip(&weightings) {
                let mut v = serde_json::to_value(r).map_err(|e| CliError::new(e.to_string()))?;
                v["weighting"] = json!(w.name());
                axes.insert(ax.clone(), v);
            }
            serde_json::to_string_pretty(&json!({
                "file": name,
                "fs_hz": fs,
                "samples": samples,
                "duration_s": samples as f64 * dt,
                "units": {"a_w": "m/s^2", "vdv": "m/s^1.75", "mtvv": "m/s^2"},
                "axes": Value::Object(axes),
                "vector_sum_health_seated": vsum,
                "dominant_axis": {"axis": dominant.0, "value": dominant.1},
                "health": health,
                "comfort": comfort,
                "motion_sickness": msdv.map(|(m, pct)| json!({"msdv_m_per_s1_5": m, "vomiting_percent_estimate": pct, "status": "percentage unverified"})),
                "third_octave": a.axes.iter().zip(&spectra).map(|(ax, s)| (ax.clone(), json!(s.as_ref().map(|s| &s.bands)))).collect::<Map<String, Value>>(),
                "peak_rss_kib": peak_rss_kib(),
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        _ => {
            let mut t = Table::new(
                &[
                    "axis",
                    "weighting",
                    "a_w m/s²",
                    "VDV m/s^1.75",
                    "MTVV m/s²",
                    "crest",
                    "MTVV/a_w",
                    "VDV ratio",
                ],
                &[0, 1],
            );
            for ((ax, r), w) in a.axes.iter().zip(&results).zip(&weightings) {
                t.row(vec![
                    ax.clone(),
                    w.name().into(),
                    format!("{:.4}", r.a_w),
                    format!("{:.4}", r.vdv),
                    format!("{:.4}", r.mtvv),
                    format!("{:.2}", r.crest_factor),
                    format!("{:.2}", r.mtvv_ratio),
                    format!("{:.2}", r.vdv_ratio),
                ]);
            }
            format!(
                "{name}: {samples} samples at {fs} Hz ({:.1} s); ISO 2631-1 basic and additional methods\n\n",
                samples as f64 * dt
            ) + &t.render()
                + &format!(
                    "\nvector sum (health, seated, k = 1.4/1.4/1): {vsum:.4} m/s²; dominant axis {} {:.4} m/s²\n",
                    dominant.0, dominant.1
                )
                + &format!(
                    "health: A(8) {daily:.3} m/s² for {hours:.2} h ({}), caution zone (B.1, 0.43–0.86 at 8 h): {}\ncomfort: vector sum {comfort_sum:.3} m/s² — {}\n",
                    serde_json::to_value(directive_a8(daily)).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
                    serde_json::to_value(zone(dominant.1, hours, false, (0.43, 0.86))).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
                    comfort_reactions(comfort_sum).join(" / ")
                )
        }
    };
    write_output(a.out.as_deref(), &text, None)
}

fn speeds(text: &str, points: usize) -> Result<Vec<f64>, CliError> {
    let q = |t: &str| crate::frf::quantity(t.trim(), jounce::units::Dimension::Speed, "speed");
    match text.split_once("..") {
        Some((a, b)) => {
            let (v0, v1) = (q(a)?, q(b)?);
            if !(v0 >= 0.0 && v1 > v0 && points >= 2) {
                return Err(CliError::new(
                    "error: --speed FROM..TO needs 0 ≤ FROM < TO and --points ≥ 2",
                ));
            }
            Ok((0..points)
                .map(|i| v0 + (v1 - v0) * i as f64 / (points - 1) as f64)
                .collect())
        }
        None => {
            let v = q(text)?;
            if v <= 0.0 {
                return Err(CliError::new("error: --speed must be positive"));
            }
            Ok(vec![v])
        }
    }
}

/// Speed ranges (km/h) where `pred` holds, as "a–b" strings.
fn ranges(v: &[f64], pred: impl Fn(usize) -> bool) -> Vec<String> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..=v.len() {
        let on = i < v.len() && pred(i);
        match (on, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(format!("{:.0}–{:.0} km/h", v[s] * 3.6, v[i - 1] * 3.6));
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn run_model(a: &ComfortArgs) -> Result<(), CliError> {
    use jounce::comfort::iso2631_1985::{Direction, EXPOSURES, STATUS_1985};
    use jounce::comfort::model::{psd_comfort, sine_sweep};
    use jounce::frequency::sweep::sinusoidal_road;
    use jounce::frequency::{FrequencyGrid, FrequencyResponse, TrackCoupling};
    use jounce::road::shapes::Shape;
    use jounce::spectral::random::{random_response, RandomRoad};

    let arg = a.file.display().to_string();
    let loaded = crate::io::load_model(&arg)?;
    crate::io::note_linearised(&arg, &loaded.model);
    let model = &loaded.model;
    let road = a
        .road
        .as_deref()
        .ok_or_else(|| CliError::new("error: model mode needs --road"))?;
    let speed = a
        .speed
        .as_deref()
        .ok_or_else(|| CliError::new("error: model mode needs --speed"))?;
    let v = speeds(speed, a.points)?;
    let mut chans = Vec::new();
    for c in &a.channels {
        let ch = crate::frf::channel_by_name(model, c)?;
        let dir = if c.ends_with(".z.acc") {
            Direction::Vertical
        } else if c.ends_with(".x.acc") || c.ends_with(".y.acc") {
            Direction::Horizontal
        } else {
            return Err(CliError::new(format!(
                "error: --channel `{c}`: comfort needs an acceleration channel (…x.acc, …y.acc or …z.acc)"
            )));
        };
        let w = match &a.weighting {
            Some(w) => Weighting::parse(w)
                .ok_or_else(|| CliError::new(format!("error: unknown weighting `{w}`")))?,
            None if dir == Direction::Vertical => Weighting::Wk,
            None => Weighting::Wd,
        };
        chans.push((ch, dir, w));
    }
    let frf =
        FrequencyResponse::new(model).map_err(|e| CliError::new(format!("{arg}: error: {e}")))?;
    let mut out = Map::new();
    let mut table = String::new();
    if let Some(sine) = road.strip_prefix("sine:").map(|_| road) {
        let (lambda, amp) =
            match Shape::parse(sine).map_err(|e| CliError::new(format!("error: --road: {e}")))? {
                Shape::Sine {
                    wavelength,
                    amplitude,
                } => (wavelength, amplitude),
                _ => unreachable!("a sine: spec parses to a sine"),
            };
        let refs: Vec<_> = chans.iter().map(|c| c.0).collect();
        let r = sinusoidal_road(&frf, lambda, amp, &v, TrackCoupling::InPhase, &refs)
            .map_err(|e| CliError::new(format!("{arg}: error: {e}")))?;
        for ((ch, dir, w), o) in chans.iter().zip(&r.outputs) {
            let pts = sine_sweep(&v, &r.frequency_hz, &o.amplitude, *w, *dir);
            let imax = (0..pts.len())
                .max_by(|x, y| pts[*x].a_w.total_cmp(&pts[*y].a_w))
                .unwrap_or(0);
            let six = pts
                .iter()
                .find(|p| p.absorbed_power_w >= 6.0)
                .map(|p| p.speed_m_per_s * 3.6);
            let mut exp_ranges = Map::new();
            for (label, _) in EXPOSURES {
                let rr = ranges(&v, |i| pts[i].fdp_exceeded.contains(&label));
                if !rr.is_empty() {
                    exp_ranges.insert(label.to_string(), json!(rr));
                }
            }
            let jfail = ranges(&v, |i| pts[i].janeway.is_some_and(|j| j > 1.0));
            table += &format!(
                "{}: max a_w {:.3} m/s² ({}) at {:.0} km/h; first 6 W of absorbed power at {}; Janeway exceeded {}\n  ISO 2631:1985 FDP exceeded ({STATUS_1985}):\n",
                ch.name,
                pts[imax].a_w,
                w.name(),
                pts[imax].speed_m_per_s * 3.6,
                six.map_or("no speed".into(), |s| format!("{s:.0} km/h")),
                if jfail.is_empty() { "nowhere".into() } else { jfail.join(", ") }
            );
            for (label, _) in EXPOSURES {
                if let Some(r) = exp_ranges.get(label) {
                    table += &format!(
                        "    {label:>6}: {}\n",
                        r.as_array()
                            .map(|x| x
                                .iter()
                                .filter_map(|s| s.as_str())
                                .collect::<Vec<_>>()
                                .join(", "))
                            .unwrap_or_default()
                    );
                }
            }
            out.insert(
                ch.name.clone(),
                json!({"weighting": w.name(), "points": pts, "fdp_exceeded_speed_ranges": exp_ranges,
                       "janeway_exceeded_speed_ranges": jfail, "ride_limit_6w_km_per_h": six}),
            );
        }
    } else {
        let psd = crate::road::psd_arg(road)?;
        let f = FrequencyGrid::Log {
            from: 0.5,
            to: 80.0 * 10f64.powf(0.05),
            points: 3000,
        }
        .frequencies()
        .map_err(|e| CliError::new(format!("error: {e}")))?;
        let refs: Vec<_> = chans.iter().map(|c| c.0).collect();
        let mut per_speed = Vec::new();
        for &vi in &v {
            let rd = RandomRoad {
                psd: psd.clone(),
                speed: vi,
                tracks: jounce::road::synth::TrackModel::Independent,
            };
            let r = random_response(&frf, &rd, &refs, &f)
                .map_err(|e| CliError::new(format!("{arg}: error: {e}")))?;
            per_speed.push(r);
        }
        for (k, (ch, dir, w)) in chans.iter().enumerate() {
            let evals: Vec<_> = per_speed
                .iter()
                .map(|r| psd_comfort(&f, &r.outputs[k].psd, *w, *dir))
                .collect();
            let six = (1..v.len()).find_map(|i| {
                let (p0, p1) = (evals[i - 1].absorbed_power_w, evals[i].absorbed_power_w);
                (p0 < 6.0 && p1 >= 6.0)
                    .then(|| (v[i - 1] + (6.0 - p0) / (p1 - p0) * (v[i] - v[i - 1])) * 3.6)
            });
            let last = evals.last().expect("at least one speed");
            table += &format!(
                "{}: a_w {:.3} m/s² ({}), absorbed power {:.2} W at {:.0} km/h{}\n",
                ch.name,
                last.a_w,
                w.name(),
                last.absorbed_power_w,
                v[v.len() - 1] * 3.6,
                six.map_or(String::new(), |s| format!("; 6 W reached at {s:.1} km/h"))
            );
            let over: Vec<String> = last
                .bands
                .iter()
                .filter(|b| !b.fdp_exceeded.is_empty())
                .map(|b| format!("{:.2} Hz: {}", b.centre_hz, b.fdp_exceeded.join(", ")))
                .collect();
            table += &format!(
                "  third-octave bands over the 1985 FDP boundaries ({STATUS_1985}): {}\n",
                if over.is_empty() {
                    "none".into()
                } else {
                    over.join("; ")
                }
            );
            out.insert(
                ch.name.clone(),
                json!({"weighting": w.name(), "speeds_m_per_s": v, "per_speed": evals, "ride_limit_6w_km_per_h": six}),
            );
        }
    }
    let text = match a.format {
        Format::Json => {
            serde_json::to_string(
                &json!({"model": model.name, "road": road, "channels": Value::Object(out)}),
            )
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        _ => format!("{}: comfort on {road}\n\n", model.name) + &table,
    };
    write_output(a.out.as_deref(), &text, None)
}

fn plot_bands(
    path: &std::path::Path,
    name: &str,
    axes: &[String],
    spectra: &[Option<jounce::comfort::model::PsdComfort>],
) -> Result<(), CliError> {
    use jounce::comfort::iso2631_1985::{boundary, Boundary, Direction, EXPOSURES};
    let mut curves = Vec::new();
    for (ax, s) in axes.iter().zip(spectra) {
        let Some(s) = s else { continue };
        let x: Vec<f64> = s.bands.iter().map(|b| b.centre_hz).collect();
        curves.push(crate::plot::Curve {
            label: format!("{ax} band RMS (unweighted)"),
            unit: "m/s²".into(),
            x: x.clone(),
            y: s.bands.iter().map(|b| b.rms).collect(),
            phase_deg: None,
        });
        curves.push(crate::plot::Curve {
            label: format!("{ax} band RMS (weighted)"),
            unit: "m/s²".into(),
            x,
            y: s.bands.iter().map(|b| b.a_w).collect(),
            phase_deg: None,
        });
    }
    if curves.is_empty() {
        return Err(CliError::new(format!(
            "{name}: error: the recording is shorter than one 16 s spectrum segment; no band spectrum to plot"
        )));
    }
    let dir = if axes.iter().any(|a| a == "z") {
        Direction::Vertical
    } else {
        Direction::Horizontal
    };
    let fx: Vec<f64> = (0..=19).map(|k| 10f64.powf(k as f64 / 10.0)).collect();
    for (e, (label, _)) in EXPOSURES.iter().enumerate() {
        if !matches!(*label, "24 h" | "8 h" | "1 h" | "1 min") {
            continue;
        }
        curves.push(crate::plot::Curve {
            label: format!("ISO 2631:1985 FDP {label} (unverified)"),
            unit: "m/s²".into(),
            x: fx.clone(),
            y: fx
                .iter()
                .map(|f| boundary(Boundary::Fdp, dir, e, *f).unwrap_or(f64::NAN))
                .collect(),
            phase_deg: None,
        });
    }
    let spec = crate::plot::PlotSpec {
        title: format!("{name}: one-third-octave band RMS"),
        x_label: "band centre frequency (Hz)".into(),
        y_label: "acceleration RMS (m/s²)".into(),
        log_x: true,
        log_y: true,
        phase_panel: false,
    };
    crate::plot::write(path, &spec, &curves, None)
}
