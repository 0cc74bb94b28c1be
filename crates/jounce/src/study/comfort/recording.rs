//! Comfort of a recording (ISO 2631-1), streamed: [`evaluate_recording`].

use std::io::Read;

use serde::{Serialize, Serializer};

use super::pairs_as_map;
use crate::comfort::assessment::{
    a8, comfort_reactions, directive_a8, directive_vdv, msdv, zone, zone_vdv, DirectiveStatus, Zone,
};
use crate::comfort::filter::WeightingFilter;
use crate::comfort::iso2631_1985::{boundary, Boundary, Direction, EXPOSURES, STATUS_1985};
use crate::comfort::metrics::{
    push_lanes, push_lanes_with, vector_sum, Accumulator, AxisMetrics, LANES,
};
use crate::comfort::model::{psd_bands, Band};
use crate::comfort::recording::{RecordingReader, RowBlock};
use crate::comfort::weighting::Weighting;
use crate::error::{DataError, Error, Result};
use crate::spectral::welch::StreamingWelch;
use crate::study::limits;
use crate::study::table::{Display, Meta, PlotHint, Table, Tabular};
use crate::units::STANDARD_GRAVITY;

/// Unit of the samples of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum AccelerationUnit {
    /// m/s² (`m/s2`, `m/s^2`, `m/s²`).
    #[default]
    MetrePerSecondSquared,
    /// Standard gravity, 9.80665 m/s² (`g`).
    G,
}

impl AccelerationUnit {
    /// The factor to m/s².
    pub fn to_si(self) -> f64 {
        match self {
            AccelerationUnit::MetrePerSecondSquared => 1.0,
            AccelerationUnit::G => STANDARD_GRAVITY,
        }
    }
}

impl std::str::FromStr for AccelerationUnit {
    type Err = Error;

    /// `m/s2`, `m/s^2`, `m/s²` or `g`; anything else is an [`Error::Invalid`] of field `unit`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "m/s2" | "m/s^2" | "m/s²" => Ok(AccelerationUnit::MetrePerSecondSquared),
            "g" => Ok(AccelerationUnit::G),
            u => Err(Error::invalid("unit", format!("`{u}`: use m/s2 or g"))),
        }
    }
}

/// Posture of the person, which sets the vector-sum factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Posture {
    /// Seated: health factors 1.4, 1.4, 1 for x, y, z (ISO 2631-1 7.2.3).
    #[default]
    Seated,
}

impl std::str::FromStr for Posture {
    type Err = Error;

    /// `seated` (the only posture implemented); else an [`Error::Invalid`] of field `posture`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "seated" => Ok(Posture::Seated),
            _ => Err(Error::invalid("posture", "only `seated` is implemented")),
        }
    }
}

/// What to evaluate in a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingRequest {
    /// Sample rate, Hz; `None`: from the time column (`time_s`, `t_s` or `time`), which must
    /// then be uniform.
    pub fs: Option<f64>,
    /// Axes: the names of the columns to judge (`x`, `y`, `z`, `roll`, …); the columns of a file
    /// without a header, in order.
    pub axes: Vec<String>,
    /// One weighting for every axis; `None`: [`Weighting::for_axis`].
    pub weighting: Option<Weighting>,
    /// Unit of the samples.
    pub unit: AccelerationUnit,
    /// Running-RMS time constant, s.
    pub tau: f64,
    /// Settling time excluded from the metrics, s.
    pub skip: f64,
    /// Daily exposure for A(8) and the health guidance, s; `None`: the recording's duration.
    pub exposure: Option<f64>,
    /// Posture for the vector-sum factors.
    pub posture: Posture,
    /// The one-third-octave spectra (a streaming Welch estimate per axis, and from it the bands
    /// held against the ISO 2631:1985 boundaries). `false` leaves them out (`third_octave`
    /// empty; the table of the boundaries themselves stays): the
    /// ISO 2631-1 metrics and the health, comfort and motion-sickness guidance alone, the
    /// same numbers, with a third less work on a long recording.
    pub spectra: bool,
}

impl Default for RecordingRequest {
    /// The z axis, rate from the time column, m/s², τ = 1 s, nothing skipped, seated, with the
    /// spectra.
    fn default() -> Self {
        RecordingRequest {
            fs: None,
            axes: vec!["z".into()],
            weighting: None,
            unit: AccelerationUnit::default(),
            tau: 1.0,
            skip: 0.0,
            exposure: None,
            posture: Posture::Seated,
            spectra: true,
        }
    }
}

/// Whether an axis is vertical: `z`, or a channel name ending in `.z` / `.z.acc`
/// (`seat_driver.z.acc`, as [`Weighting::for_axis`] reads it).
pub(super) fn is_vertical(axis: &str) -> bool {
    crate::comfort::weighting::axis_name(axis) == "z"
}

/// The seated health vector-sum factor of an axis (1 for z, 1.4 otherwise).
pub(super) fn axis_factor(axis: &str) -> f64 {
    if is_vertical(axis) {
        1.0
    } else {
        1.4
    }
}

/// The 1985 boundary direction of an axis (vertical for z, horizontal otherwise).
pub(super) fn axis_direction(axis: &str) -> Direction {
    if is_vertical(axis) {
        Direction::Vertical
    } else {
        Direction::Horizontal
    }
}

/// Units of the per-axis metrics (as written in the JSON result).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MetricUnits {
    /// Unit of a_w.
    pub a_w: &'static str,
    /// Unit of VDV.
    pub vdv: &'static str,
    /// Unit of MTVV.
    pub mtvv: &'static str,
}

impl Default for MetricUnits {
    fn default() -> Self {
        MetricUnits {
            a_w: "m/s^2",
            vdv: "m/s^1.75",
            mtvv: "m/s^2",
        }
    }
}

/// The metrics of one axis and the weighting used.
#[derive(Debug, Clone, Serialize)]
pub struct AxisComfort {
    /// Axis (column) name.
    #[serde(skip)]
    pub axis: String,
    /// Weighting applied.
    pub weighting: Weighting,
    /// ISO 2631-1 metrics of the weighted signal.
    #[serde(flatten)]
    pub metrics: AxisMetrics,
}

/// The axis with the largest factor-weighted a_w.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DominantAxis {
    /// Axis name (empty when every a_w is 0).
    pub axis: String,
    /// `k·a_w`, m/s².
    pub value: f64,
}

/// Health guidance of the dominant axis (ISO 2631-1 Annex B, Directive 2002/44/EC).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Health {
    /// Daily exposure, h.
    pub exposure_hours: f64,
    /// The dominant axis.
    pub dominant_axis: String,
    /// A(8), m/s².
    pub a8_m_per_s2: f64,
    /// Directive status of A(8).
    pub directive_2002_44_a8: DirectiveStatus,
    /// The dominant axis' VDV scaled to the exposure (fourth-power rule), m/s^1.75.
    pub vdv_exposure_m_per_s1_75: f64,
    /// Directive status of that VDV.
    pub directive_2002_44_vdv: DirectiveStatus,
    /// Caution zone by eq. B.1 (0.43–0.86 m/s² at 8 h).
    pub caution_zone_b1: Zone,
    /// Caution zone by eq. B.1 with the alternative bounds 0.45–0.90 m/s².
    pub caution_zone_b1_alternative_0_45_0_90: Zone,
    /// Caution zone by eq. B.2.
    pub caution_zone_b2: Zone,
    /// VDV caution zone.
    pub vdv_zone: Zone,
    /// Verification status of the zone bounds.
    pub status: &'static str,
}

/// Comfort of the seat (ISO 2631-1 Annex C).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeatComfort {
    /// Vector sum with unit factors, m/s².
    pub vector_sum_seat_m_per_s2: f64,
    /// Likely reactions (overlapping bands).
    pub reactions: Vec<&'static str>,
}

/// Motion sickness dose of the z axis (Wf).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionSickness {
    /// MSDV, m/s^1.5.
    pub msdv_m_per_s1_5: f64,
    /// Percentage who may vomit ≈ MSDV/3.
    pub vomiting_percent_estimate: f64,
    /// Verification status of the percentage.
    pub status: &'static str,
}

/// ISO 2631-1 evaluation of a recording.
#[derive(Debug, Clone, Serialize)]
pub struct RecordingComfort {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Rows read.
    pub samples: usize,
    /// Duration of the rows, s.
    pub duration_s: f64,
    /// Units of the per-axis metrics.
    pub units: MetricUnits,
    /// Metrics per axis, in the order of the request (a map by axis name in JSON).
    #[serde(serialize_with = "axes_by_name")]
    pub axes: Vec<AxisComfort>,
    /// Seated health vector sum, m/s².
    pub vector_sum_health_seated: f64,
    /// The dominant axis.
    pub dominant_axis: DominantAxis,
    /// Health guidance.
    pub health: Health,
    /// Comfort.
    pub comfort: SeatComfort,
    /// Motion sickness (only with a z axis).
    pub motion_sickness: Option<MotionSickness>,
    /// One-third-octave bands (1–80 Hz) per axis; `None` when the recording is shorter than one
    /// 16 s spectrum segment; no axes at all without the spectra ([`RecordingRequest::spectra`]).
    #[serde(serialize_with = "pairs_as_map")]
    pub third_octave: Vec<(String, Option<Vec<Band>>)>,
}

fn axes_by_name<S: Serializer>(v: &[AxisComfort], s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(v.iter().map(|a| (&a.axis, a)))
}

/// Check the request's own fields (before any data is read).
fn validate(req: &RecordingRequest) -> Result<()> {
    if req.tau.is_nan() || req.tau <= 0.0 {
        return Err(Error::invalid("tau", "must be positive"));
    }
    limits::finite("tau", req.tau)?;
    if req.skip.is_nan() || req.skip < 0.0 {
        return Err(Error::invalid("skip", "must not be negative"));
    }
    limits::finite("skip", req.skip)?;
    if let Some(e) = req.exposure {
        limits::positive("exposure", e)?;
    }
    if let Some(fs) = req.fs {
        limits::positive("fs", fs)?;
    }
    Ok(())
}

/// The streaming evaluation of a recording at a known sample rate: blocks of samples per axis
/// in ([`RecordingStream::push`]), the [`RecordingComfort`] out ([`RecordingStream::finish`]).
/// Memory does not grow with the recording. [`evaluate_recording`] feeds it from text; a front
/// end can feed it from any other source (the CLI's Parquet reader, by row groups).
pub struct RecordingStream {
    req: RecordingRequest,
    fs: f64,
    weightings: Vec<Weighting>,
    /// The axes' accumulators in the request's order, then Wf on the z axis when there is one.
    accs: Vec<Accumulator>,
    /// The axis each accumulator takes its samples from.
    sources: Vec<usize>,
    welches: Vec<StreamingWelch>,
    z_axis: Option<usize>,
    scale: f64,
    samples: usize,
    largest: Vec<f64>,
    /// The current block in m/s², a group of [`LANES`] accumulators' samples side by side per
    /// row (accumulator `i` in lane `i % LANES` of group `i / LANES`).
    lanes: Vec<Vec<[f64; LANES]>>,
}

impl RecordingStream {
    /// A stream for `req` (its `fs` is ignored: `fs` is the sample rate, Hz).
    pub fn new(req: &RecordingRequest, fs: f64) -> Result<Self> {
        validate(req)?;
        if !(fs > 0.0 && fs.is_finite()) {
            return Err(Error::invalid("fs", "must be positive"));
        }
        // Sizes known now: the 16 s Welch segment per axis (window, buffer, spectrum: about 40 bytes
        // a sample) and the running-RMS window (8 bytes a sample at most, grown as rows arrive).
        let segment = (16.0 * fs).max(1.0);
        let spectral_axes = if req.spectra { req.axes.len() } else { 0 };
        limits::count(
            "fs",
            &format!(
                "bytes for the 16 s spectral segments of {} axes at {fs} Hz",
                req.axes.len()
            ),
            40.0 * segment * spectral_axes as f64,
            limits::MAX_BYTES,
            "give the true sample rate, or resample the recording (ISO 2631 needs no more than a few kHz)",
        )?;
        // The window holds τ·fs samples: at the standard τ (or a shorter one) a window too
        // large means a sample rate far beyond any recording's.
        let (field, help) = match req.tau <= 1.0 {
            true => ("fs", "give the true sample rate, or resample the recording (ISO 2631 needs no more than a few kHz)"),
            false => ("tau", "use the standard 1 s (ISO 2631-1) or a time constant shorter than the recording"),
        };
        limits::count(
            field,
            &format!(
                "bytes for the running-RMS window of {} s at {fs} Hz",
                req.tau
            ),
            8.0 * (req.tau * fs) * (req.axes.len() + 1) as f64,
            limits::MAX_BYTES,
            help,
        )?;
        let filter =
            |w: Weighting| WeightingFilter::new(w, fs).map_err(|e| DataError::at(None, e.0));
        let weightings: Vec<Weighting> = req
            .axes
            .iter()
            .map(|ax| req.weighting.unwrap_or_else(|| Weighting::for_axis(ax)))
            .collect();
        let mut accs: Vec<Accumulator> = weightings
            .iter()
            .map(|w| Ok(Accumulator::new(filter(*w)?, req.tau, req.skip)))
            .collect::<Result<_, DataError>>()?;
        let mut sources: Vec<usize> = (0..accs.len()).collect();
        // One-third-octave spectra: a streaming Welch estimate per axis (16 s segments, so the 1 Hz
        // band holds several bins), and Wf on z for the motion-sickness dose.
        let nper = (segment as usize).next_power_of_two();
        // Siblings: one window and FFT plan for every axis.
        let first = StreamingWelch::new(fs, nper);
        let welches: Vec<StreamingWelch> = (0..spectral_axes).map(|_| first.sibling()).collect();
        let z_axis = req.axes.iter().position(|x| is_vertical(x));
        if let Some(z) = z_axis {
            accs.push(Accumulator::new(filter(Weighting::Wf)?, req.tau, req.skip));
            sources.push(z);
        }
        let groups = accs.len().div_ceil(LANES);
        Ok(RecordingStream {
            req: req.clone(),
            fs,
            weightings,
            accs,
            sources,
            welches,
            z_axis,
            scale: req.unit.to_si(),
            samples: 0,
            largest: vec![0.0; req.axes.len()],
            lanes: vec![Vec::new(); groups],
        })
    }

    /// The sample rate, Hz.
    pub fn fs(&self) -> f64 {
        self.fs
    }

    /// Samples so far (per axis).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// A block of samples, in the request's unit, one slice per axis in the order of the
    /// request's axes (all of the same length; `Err` naming `axes` otherwise).
    pub fn push(&mut self, axes: &[&[f64]]) -> Result<()> {
        let n = axes.first().map_or(0, |a| a.len());
        if axes.len() != self.req.axes.len() || axes.iter().any(|a| a.len() != n) {
            return Err(Error::invalid(
                "axes",
                format!(
                    "a block needs {} columns of one length (got {})",
                    self.req.axes.len(),
                    axes.len()
                ),
            ));
        }
        self.gather(n, |axis| axis, |i, axis| axes[axis][i]);
        self.push_scaled();
        self.samples += n;
        Ok(())
    }

    /// The columns `axis_cols` of a block of rows, scaled to m/s², through every axis (the
    /// caller counts the samples).
    fn push_rows(&mut self, block: &RowBlock, axis_cols: &[usize]) {
        let (w, n) = (block.width, block.len());
        assert!(block.values.len() == n * w && axis_cols.iter().all(|&c| c < w));
        // The spectra read their columns straight from the block (and find each axis' largest
        // |sample|), while the filters take their rows from it as they go (no lanes gathered);
        // on two threads with `parallel`.
        let scale = self.scale;
        let RecordingStream {
            welches,
            accs,
            sources,
            largest,
            ..
        } = self;
        // The filters first: their recurrences are one chain per group, the largest piece of
        // work that cannot be split, so they start at once while the spectra (and the parse of
        // the next block, `evaluate_rows`) are there to be taken by the other thread.
        let ((), big) = join(
            || {
                let groups: Vec<(&mut [Accumulator], [usize; LANES])> = accs
                    .chunks_mut(LANES)
                    .zip(sources.chunks(LANES))
                    .map(|(group, src)| {
                        let mut at = [axis_cols[src[0]]; LANES];
                        for (a, &axis) in at.iter_mut().zip(src) {
                            *a = axis_cols[axis];
                        }
                        (group, at)
                    })
                    .collect();
                let work = |(group, at): (&mut [Accumulator], [usize; LANES])| {
                    push_lanes_with(group, n, |i| {
                        // SAFETY: `i < n` and every `at[l] < w` (asserted above), and the
                        // block holds `n·w` values.
                        std::array::from_fn(|l| unsafe {
                            *block.values.get_unchecked(i * w + at[l]) * scale
                        })
                    })
                };
                #[cfg(feature = "parallel")]
                {
                    use rayon::prelude::*;
                    groups.into_par_iter().for_each(work);
                }
                #[cfg(not(feature = "parallel"))]
                groups.into_iter().for_each(work);
            },
            || {
                if welches.is_empty() {
                    // No spectra: only each axis' largest |sample| (for the range check).
                    return (axis_cols.iter())
                        .map(|&c| column_largest(&block.values, w, c, scale))
                        .collect();
                }
                let mut big = vec![0.0; welches.len()];
                for_each_column(welches, &mut big, |a, wl| {
                    wl.push_column(&block.values, w, axis_cols[a], scale)
                });
                big
            },
        );
        for (l, b) in largest.iter_mut().zip(big) {
            *l = l.max(b);
        }
    }

    /// `n` rows of samples into `self.lanes`, in m/s²: `value(row, place(axis))` in the
    /// request's unit. Also keeps the largest |sample| per axis.
    fn gather(
        &mut self,
        n: usize,
        place: impl Fn(usize) -> usize,
        value: impl Fn(usize, usize) -> f64,
    ) {
        let scale = self.scale;
        for (g, rows) in self.lanes.iter_mut().enumerate() {
            let src = &self.sources[g * LANES..((g + 1) * LANES).min(self.sources.len())];
            let mut at = [place(src[0]); LANES];
            for (a, &axis) in at.iter_mut().zip(src) {
                *a = place(axis);
            }
            rows.resize(n, [0.0; LANES]);
            let mut big = [0.0f64; LANES];
            for (i, r) in rows.iter_mut().enumerate() {
                for l in 0..LANES {
                    r[l] = value(i, at[l]) * scale;
                    big[l] = big[l].max(r[l].abs());
                }
            }
            for (l, &axis) in src.iter().enumerate() {
                self.largest[axis] = self.largest[axis].max(big[l]);
            }
        }
    }

    /// `self.lanes` (in m/s²) through every accumulator, [`LANES`] at a time, and every axis'
    /// spectrum; on threads with `parallel`.
    fn push_scaled(&mut self) {
        let (accs, welches, lanes) = (&mut self.accs, &mut self.welches, &self.lanes);
        join(
            || for_each_group(accs, lanes),
            || for_each_spectrum(welches, lanes),
        );
    }

    /// The metrics and the assessment of the samples pushed.
    pub fn finish(self) -> Result<RecordingComfort> {
        let RecordingStream {
            req,
            fs,
            weightings,
            mut accs,
            welches,
            z_axis,
            samples,
            largest,
            ..
        } = self;
        let wf = z_axis.and_then(|_| accs.pop());
        let req = &req;
        if samples == 0 {
            return Err(DataError::at(None, "the recording has no data rows").into());
        }
        let duration = samples as f64 / fs;
        if req.skip > 0.0 && (req.skip * fs).round() >= samples as f64 {
            return Err(Error::invalid_with_help(
                "skip",
                format!(
                    "{} s skips the whole recording ({samples} samples, {duration} s)",
                    req.skip
                ),
                "skip less than the recording's duration",
            ));
        }
        let axes: Vec<AxisComfort> = req
            .axes
            .iter()
            .zip(&accs)
            .zip(&weightings)
            .map(|((ax, acc), w)| AxisComfort {
                axis: ax.clone(),
                weighting: *w,
                metrics: acc.finish(),
            })
            .collect();
        for (a, big) in axes.iter().zip(&largest) {
            let m = &a.metrics;
            limits::finite_result(
                &format!("axis `{}` (a_w, VDV or MTVV)", a.axis),
                &[m.a_w, m.vdv, m.mtvv, m.mtvv_exponential, m.peak],
                &format!(
                    "a sample is too large for the weighting filter in double precision (largest |a| = {big:e} m/s²): check the recording's values and their unit (m/s² or g)"
                ),
            )?;
        }
        Ok(assess(
            fs,
            samples,
            axes,
            &welches,
            wf.as_ref(),
            req.exposure,
        ))
    }
}

/// The names a recording's time column (seconds) may have.
pub const TIME_COLUMNS: [&str; 3] = ["time_s", "t_s", "time"];

/// The time column among a recording's `columns`: the first one named as in [`TIME_COLUMNS`].
pub fn time_column<S: AsRef<str>>(columns: &[S]) -> Option<usize> {
    columns
        .iter()
        .position(|c| TIME_COLUMNS.contains(&c.as_ref()))
}

/// The sample rate of a time column from its first two samples; `None` when time does not
/// increase (or is NaN).
pub fn rate_from_time(t0: f64, t1: f64) -> Option<f64> {
    let dt = t1 - t0;
    (dt > 0.0).then(|| 1.0 / dt)
}

/// Checks that a time column keeps the step `1/fs`, within the rounding of a time written in
/// decimals; every front end that reads a recording with a time column feeds it (CSV here,
/// Parquet in the CLI).
#[derive(Debug, Clone)]
pub struct UniformTime {
    dt: f64,
    last: Option<f64>,
}

impl UniformTime {
    /// How to mend an uneven time column (the field of the rate is `fs`).
    pub const HELP: &'static str = "resample the recording or give `fs` to ignore the time column";

    /// A check of steps `1/fs`.
    pub fn new(fs: f64) -> Self {
        UniformTime {
            dt: 1.0 / fs,
            last: None,
        }
    }

    /// The next time sample; the message (without its place) when its step is not `1/fs`.
    pub fn next(&mut self, t: f64) -> std::result::Result<(), String> {
        if let Some(prev) = self.last {
            let dt = self.dt;
            if ((t - prev) - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9 * t.abs() {
                return Err(format!(
                    "uneven time column: step {} s where {dt} s is expected",
                    t - prev
                ));
            }
        }
        self.last = Some(t);
        Ok(())
    }
}

/// Evaluate a recording (see [`crate::comfort::recording`] for the accepted text) streamed
/// a block of rows at a time: memory does not grow with its length. `progress` is called every
/// 65,536 rows or so with the bytes read so far.
pub fn evaluate_recording(
    reader: impl Read + Send,
    req: &RecordingRequest,
    progress: &mut dyn FnMut(u64),
) -> Result<RecordingComfort> {
    validate(req)?;
    evaluate_rows(RecordingReader::new(reader, &req.axes)?, req, progress)
}

/// [`evaluate_recording`] of the whole text in memory, read in place (no copy): a front end
/// that maps the file hands its bytes here. `progress` is called with the bytes consumed so far;
/// the text before that offset is not looked at again, so a front end may release its pages
/// (the CLI does, so that its memory stays flat in the recording's length).
pub fn evaluate_recording_bytes(
    text: &[u8],
    req: &RecordingRequest,
    progress: &mut dyn FnMut(u64),
) -> Result<RecordingComfort> {
    validate(req)?;
    evaluate_rows(RecordingReader::from_bytes(text, &req.axes)?, req, progress)
}

/// The rows of `rd` through a [`RecordingStream`], the next block read while one is filtered.
fn evaluate_rows<R: Read + Send>(
    mut rd: RecordingReader<'_, R>,
    req: &RecordingRequest,
    progress: &mut dyn FnMut(u64),
) -> Result<RecordingComfort> {
    let columns = rd.columns.clone();
    let time_col = time_column(&columns);
    let axis_cols: Vec<usize> = req
        .axes
        .iter()
        .map(|ax| {
            columns.iter().position(|c| c == ax).ok_or_else(|| {
                DataError::at(None, format!("no column `{ax}` for axis {ax}"))
                    .with_help(format!("columns: {}", columns.join(", ")))
            })
        })
        .collect::<Result<_, _>>()?;
    let fs = match (req.fs, time_col) {
        (Some(fs), _) => fs,
        (None, Some(tc)) => {
            let rows = rd.read_ahead(2)?;
            if rows.len() < 2 {
                return Err(DataError::at(None, "fewer than two samples").into());
            }
            rate_from_time(rows[0].1[tc], rows[1].1[tc])
                .ok_or_else(|| DataError::at(Some(rows[1].0), "time does not increase"))?
        }
        (None, None) => {
            return Err(DataError::at(None, "no sample rate")
                .with_help("give `fs` HZ or a `time_s` column")
                .into())
        }
    };
    if !(fs > 0.0 && fs.is_finite()) {
        return Err(Error::invalid("fs", "must be positive"));
    }
    let mut stream = RecordingStream::new(req, fs)?;
    let check_time = time_col.filter(|_| req.fs.is_none());
    let mut uniform = UniformTime::new(fs);
    // The next block is read and parsed while the current one is filtered (on two threads with
    // `parallel`): reading and filtering overlap instead of taking turns.
    let (mut block, mut next) = (RowBlock::default(), RowBlock::default());
    rd.next_block(&mut block)?;
    while !block.is_empty() {
        if let Some(tc) = check_time {
            for (i, &line) in block.lines.iter().enumerate() {
                uniform
                    .next(block.row(i)[tc])
                    .map_err(|m| DataError::at(Some(line), m).with_help(UniformTime::HELP))?;
            }
        }
        // The block's filters and spectra first, on this thread, the next block's parse there to
        // be taken by the other: the filters' chain starts at once and the parse halves and the
        // spectra fill in around it.
        let ((), read) = join(
            || stream.push_rows(&block, &axis_cols),
            || rd.next_block(&mut next),
        );
        let before = stream.samples;
        stream.samples += block.len();
        if stream.samples / 65_536 > before / 65_536 {
            progress(rd.bytes_read());
        }
        read?;
        std::mem::swap(&mut block, &mut next);
    }
    stream.finish()
}

/// The largest `|value · scale|` of column `col` of rows of `width` values (in four chains: the
/// largest of a set does not depend on the order it is found in).
fn column_largest(values: &[f64], width: usize, col: usize, scale: f64) -> f64 {
    let mut m = [0.0f64; 4];
    let rows = values.get(col..).unwrap_or(&[]).chunks(width.max(1));
    for (k, row) in rows.enumerate() {
        let x = (row[0] * scale).abs();
        m[k % 4] = if x > m[k % 4] { x } else { m[k % 4] };
    }
    m.iter().fold(0.0, |a, &b| if b > a { b } else { a })
}

/// `out[axis] = work(axis, spectrum)` for every axis' spectrum, the axes on threads with
/// `parallel`.
fn for_each_column(
    welches: &mut [StreamingWelch],
    out: &mut [f64],
    work: impl Fn(usize, &mut StreamingWelch) -> f64 + Send + Sync,
) {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        welches
            .par_iter_mut()
            .zip(out.par_iter_mut())
            .enumerate()
            .for_each(|(a, (wl, o))| *o = work(a, wl));
    }
    #[cfg(not(feature = "parallel"))]
    welches
        .iter_mut()
        .zip(out.iter_mut())
        .enumerate()
        .for_each(|(a, (wl, o))| *o = work(a, wl));
}

#[cfg(feature = "parallel")]
use rayon::join;

/// Both closures, one after the other (without the `parallel` feature).
#[cfg(not(feature = "parallel"))]
fn join<A, B>(a: impl FnOnce() -> A, b: impl FnOnce() -> B) -> (A, B) {
    (a(), b())
}

/// A block of rows into every group of [`LANES`] accumulators, the groups on threads with
/// `parallel`.
fn for_each_group(accs: &mut [Accumulator], lanes: &[Vec<[f64; LANES]>]) {
    let work = |(group, rows): (&mut [Accumulator], &Vec<[f64; LANES]>)| push_lanes(group, rows);
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        accs.par_chunks_mut(LANES)
            .zip(lanes.par_iter())
            .for_each(work);
    }
    #[cfg(not(feature = "parallel"))]
    accs.chunks_mut(LANES).zip(lanes).for_each(work);
}

/// A block of rows into every axis' spectrum (axis `a` is lane `a % LANES` of group
/// `a / LANES`), the axes on threads with `parallel`.
fn for_each_spectrum(welches: &mut [StreamingWelch], lanes: &[Vec<[f64; LANES]>]) {
    let work = |(axis, wl): (usize, &mut StreamingWelch)| {
        let l = axis % LANES;
        wl.push_map(&lanes[axis / LANES], |r| r[l]);
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        welches.par_iter_mut().enumerate().for_each(work);
    }
    #[cfg(not(feature = "parallel"))]
    welches.iter_mut().enumerate().for_each(work);
}

/// The vector sums, the dominant axis and the health and comfort guidance of per-axis metrics.
/// The streamed spectra give the bands, the Wf accumulator the motion-sickness dose.
fn assess(
    fs: f64,
    samples: usize,
    axes: Vec<AxisComfort>,
    welches: &[StreamingWelch],
    wf: Option<&Accumulator>,
    exposure: Option<f64>,
) -> RecordingComfort {
    let third_octave = welches
        .iter()
        .zip(&axes)
        .map(|(wl, a)| {
            let (f, p) = wl.finish();
            let bands =
                (!f.is_empty()).then(|| psd_bands(&f, &p, a.weighting, axis_direction(&a.axis)));
            (a.axis.clone(), bands)
        })
        .collect();
    let motion_sickness = wf.map(|w| {
        let m = w.finish();
        let (msdv_m_per_s1_5, pct) = msdv(m.a_w, m.duration_s);
        MotionSickness {
            msdv_m_per_s1_5,
            vomiting_percent_estimate: pct,
            status: "percentage unverified",
        }
    });
    let duration = samples as f64 * (1.0 / fs); // as the rows were stepped: dt = 1/fs
    let vsum = vector_sum(
        &axes
            .iter()
            .map(|a| (axis_factor(&a.axis), a.metrics.a_w))
            .collect::<Vec<_>>(),
    );
    let dominant = axes
        .iter()
        .map(|a| (a.axis.clone(), axis_factor(&a.axis) * a.metrics.a_w))
        .fold((String::new(), 0.0), |m, x| if x.1 > m.1 { x } else { m });
    let hours = exposure.unwrap_or(duration) / 3600.0;
    let daily = a8(dominant.1, hours);
    // The dominant axis' VDV scaled to the exposure by the fourth-power rule.
    let dom_i = axes.iter().position(|a| a.axis == dominant.0).unwrap_or(0);
    let vdv_day =
        axes[dom_i].metrics.vdv * axis_factor(&dominant.0) * (hours * 3600.0 / duration).powf(0.25);
    let comfort_sum = vector_sum(
        &axes
            .iter()
            .map(|a| (1.0, a.metrics.a_w))
            .collect::<Vec<_>>(),
    );
    let health = Health {
        exposure_hours: hours,
        dominant_axis: dominant.0.clone(),
        a8_m_per_s2: daily,
        directive_2002_44_a8: directive_a8(daily),
        vdv_exposure_m_per_s1_75: vdv_day,
        directive_2002_44_vdv: directive_vdv(vdv_day),
        caution_zone_b1: zone(dominant.1, hours, false, (0.43, 0.86)),
        caution_zone_b1_alternative_0_45_0_90: zone(dominant.1, hours, false, (0.45, 0.90)),
        caution_zone_b2: zone(dominant.1, hours, true, (0.43, 0.86)),
        vdv_zone: zone_vdv(vdv_day),
        status: "zone bounds unverified (0.43/0.86 or 0.45/0.90 m/s² at 8 h)",
    };
    RecordingComfort {
        fs_hz: fs,
        samples,
        duration_s: duration,
        units: MetricUnits::default(),
        axes,
        vector_sum_health_seated: vsum,
        dominant_axis: DominantAxis {
            axis: dominant.0,
            value: dominant.1,
        },
        health,
        comfort: SeatComfort {
            vector_sum_seat_m_per_s2: comfort_sum,
            reactions: comfort_reactions(comfort_sum),
        },
        motion_sickness,
        third_octave,
    }
}

impl RecordingComfort {
    /// The guidance below the axis table, for people: vector sum and dominant axis, A(8) with its
    /// directive status and caution zone, the seat comfort reactions.
    pub fn summary(&self) -> String {
        let h = &self.health;
        format!(
            "vector sum (health, seated, k = 1.4/1.4/1): {:.4} m/s²; dominant axis {} {:.4} m/s²\n\
             health: A(8) {:.3} m/s² for {:.2} h ({}), caution zone (B.1, 0.43–0.86 at 8 h): {}\n\
             comfort: vector sum {:.3} m/s² — {}\n",
            self.vector_sum_health_seated,
            self.dominant_axis.axis,
            self.dominant_axis.value,
            h.a8_m_per_s2,
            h.exposure_hours,
            h.directive_2002_44_a8.label(),
            h.caution_zone_b1.label(),
            self.comfort.vector_sum_seat_m_per_s2,
            self.comfort.reactions.join(" / ")
        )
    }
}

impl Tabular for RecordingComfort {
    /// The metrics per axis; the one-third-octave bands of every axis that has them; the 1985
    /// FDP boundaries of every exposure at the band centres (`fdp_24_h`, …, `fdp_1_min`).
    fn tables(&self) -> Vec<Table> {
        let col = |f: fn(&AxisMetrics) -> f64| -> Vec<f64> {
            self.axes.iter().map(|a| f(&a.metrics)).collect()
        };
        let metrics = Table::new(
            "comfort",
            format!(
                "{} samples at {} Hz ({:.1} s); ISO 2631-1 basic and additional methods",
                self.samples, self.fs_hz, self.duration_s
            ),
        )
        .text(
            "axis",
            "axis",
            self.axes.iter().map(|a| a.axis.clone()).collect(),
        )
        .text(
            "weighting",
            "weighting",
            self.axes
                .iter()
                .map(|a| a.weighting.name().to_string())
                .collect(),
        )
        .real(
            "a_w_m_per_s2",
            "a_w",
            "m/s²",
            Display::Fixed(4),
            col(|m| m.a_w),
        )
        .real(
            "vdv_m_per_s1_75",
            "VDV",
            "m/s^1.75",
            Display::Fixed(4),
            col(|m| m.vdv),
        )
        .real(
            "mtvv_m_per_s2",
            "MTVV",
            "m/s²",
            Display::Fixed(4),
            col(|m| m.mtvv),
        )
        .real(
            "crest_factor",
            "crest",
            "",
            Display::Fixed(2),
            col(|m| m.crest_factor),
        )
        .real(
            "mtvv_ratio",
            "MTVV/a_w",
            "",
            Display::Fixed(2),
            col(|m| m.mtvv_ratio),
        )
        .real(
            "vdv_ratio",
            "VDV ratio",
            "",
            Display::Fixed(2),
            col(|m| m.vdv_ratio),
        )
        .with_meta("fs_hz", Meta::Real(self.fs_hz))
        .with_meta("samples", Meta::Real(self.samples as f64))
        .with_meta("duration_s", Meta::Real(self.duration_s));
        let rows: Vec<(&str, &Band)> = self
            .third_octave
            .iter()
            .filter_map(|(ax, b)| b.as_ref().map(|b| (ax.as_str(), b)))
            .flat_map(|(ax, b)| b.iter().map(move |b| (ax, b)))
            .collect();
        let bands = Table::new(
            "third_octave",
            "one-third-octave band RMS, unweighted and weighted (16 s Welch segments)",
        )
        .text(
            "axis",
            "axis",
            rows.iter().map(|r| r.0.to_string()).collect(),
        )
        .real(
            "centre_hz",
            "centre",
            "Hz",
            Display::Significant(4),
            rows.iter().map(|r| r.1.centre_hz).collect(),
        )
        .real(
            "rms_m_per_s2",
            "RMS",
            "m/s²",
            Display::Significant(4),
            rows.iter().map(|r| r.1.rms).collect(),
        )
        .real(
            "a_w_m_per_s2",
            "a_w",
            "m/s²",
            Display::Significant(4),
            rows.iter().map(|r| r.1.a_w).collect(),
        )
        .with_plot(PlotHint {
            x: "centre_hz".into(),
            y: vec!["rms_m_per_s2".into(), "a_w_m_per_s2".into()],
            log_x: true,
            log_y: true,
        });
        // The 1985 FDP boundaries at the band centres, vertical when there is a z axis.
        let dir = if self.axes.iter().any(|a| is_vertical(&a.axis)) {
            Direction::Vertical
        } else {
            Direction::Horizontal
        };
        let fx: Vec<f64> = (0..=19).map(|k| 10f64.powf(k as f64 / 10.0)).collect();
        let mut fdp = Table::new(
            "fdp_boundaries",
            format!("ISO 2631:1985 fatigue-decreased-proficiency boundaries ({STATUS_1985})"),
        )
        .real(
            "centre_hz",
            "centre",
            "Hz",
            Display::Significant(4),
            fx.clone(),
        )
        .with_meta("direction", Meta::Text(format!("{dir:?}").to_lowercase()));
        for (e, (label, _)) in EXPOSURES.iter().enumerate() {
            let y = fx
                .iter()
                .map(|f| boundary(Boundary::Fdp, dir, e, *f).unwrap_or(f64::NAN))
                .collect();
            fdp = fdp.real(
                &format!("fdp_{}", label.replace(' ', "_")),
                &format!("ISO 2631:1985 FDP {label} (unverified)"),
                "m/s²",
                Display::Significant(4),
                y,
            );
        }
        vec![metrics, bands, fdp]
    }
}
