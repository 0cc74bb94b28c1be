//! Comfort of a model on a road: a sinusoidal road swept through speed, or a random road at each
//! speed ([`ModelComfortRequest::run`]).

use serde::Serialize;

use super::pairs_as_map;
use super::recording::axis_direction;
use crate::comfort::iso2631_1985::{EXPOSURES, STATUS_1985};
use crate::comfort::model::{psd_comfort, sine_sweep, PsdComfort, SinePoint};
use crate::comfort::weighting::Weighting;
use crate::error::{Error, Result};
use crate::frequency::sweep::sinusoidal_road;
use crate::frequency::{FrequencyGrid, FrequencyResponse, TrackCoupling};
use crate::model::Model;
use crate::road::synth::TrackModel;
use crate::road::RoadPsd;
use crate::spectral::random::{random_response, RandomRoad};
use crate::study::table::{Display, Meta, PlotHint, Table, Tabular};

/// The road of a model comfort study.
#[derive(Debug, Clone, PartialEq)]
pub enum ComfortRoad {
    /// `A·sin(2πx/λ)` on both tracks in phase, swept through the speeds.
    Sine {
        /// λ, m.
        wavelength: f64,
        /// A, m.
        amplitude: f64,
    },
    /// A random road of this elevation spectrum, independent tracks.
    Random(RoadPsd),
}

impl TryFrom<crate::road::shapes::Shape> for ComfortRoad {
    type Error = Error;

    /// A [`Shape::Sine`](crate::road::shapes::Shape::Sine) road; any other shape is an
    /// [`Error::Invalid`] of field `road`.
    fn try_from(shape: crate::road::shapes::Shape) -> Result<Self> {
        match shape {
            crate::road::shapes::Shape::Sine {
                wavelength,
                amplitude,
            } => Ok(ComfortRoad::Sine {
                wavelength,
                amplitude,
            }),
            _ => Err(Error::invalid(
                "road",
                "a comfort sweep needs one sine (`sine:wavelength=…,amplitude=…`)",
            )),
        }
    }
}

impl std::str::FromStr for ComfortRoad {
    type Err = Error;

    /// `sine:wavelength=…,amplitude=…` ([`ComfortRoad::Sine`]) or a road spectrum such as
    /// `iso8608:C` ([`ComfortRoad::Random`]); errors are [`Error::Invalid`] of field `road`.
    fn from_str(s: &str) -> Result<Self> {
        if s.starts_with("sine:") {
            let shape = crate::road::shapes::Shape::parse(s)
                .map_err(|e| Error::invalid("road", e.to_string()))?;
            ComfortRoad::try_from(shape)
        } else {
            s.parse()
                .map(ComfortRoad::Random)
                .map_err(|e: crate::road::psd::PsdError| Error::invalid("road", e.to_string()))
        }
    }
}

/// Comfort of acceleration channels of a model on a road at a list of speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelComfortRequest {
    /// Acceleration channels (`….x.acc`, `….y.acc` or `….z.acc`).
    pub channels: Vec<String>,
    /// The road.
    pub road: ComfortRoad,
    /// Speeds, m/s (positive; a sine sweep may start at 0).
    pub speeds: Vec<f64>,
    /// One weighting for every channel; `None`: [`Weighting::for_axis`] of the channel.
    pub weighting: Option<Weighting>,
}

/// Comfort of one channel on a sinusoidal road swept through speed.
#[derive(Debug, Clone, Serialize)]
pub struct SineChannelComfort {
    /// Weighting applied.
    pub weighting: Weighting,
    /// One point per speed.
    pub points: Vec<SinePoint>,
    /// Per exposure label of the 1985 FDP boundaries (only those exceeded somewhere), the speed
    /// ranges where it is exceeded (`"17–200 km/h"`).
    #[serde(serialize_with = "pairs_as_map")]
    pub fdp_exceeded_speed_ranges: Vec<(&'static str, Vec<String>)>,
    /// Speed ranges where Janeway's limit is exceeded.
    pub janeway_exceeded_speed_ranges: Vec<String>,
    /// The first speed with 6 W of absorbed power, km/h.
    pub ride_limit_6w_km_per_h: Option<f64>,
}

/// Comfort of one channel on a random road at each speed.
#[derive(Debug, Clone, Serialize)]
pub struct RandomChannelComfort {
    /// Weighting applied.
    pub weighting: Weighting,
    /// The speeds, m/s.
    pub speeds_m_per_s: Vec<f64>,
    /// The evaluation of the response PSD at each speed.
    pub per_speed: Vec<PsdComfort>,
    /// The speed where the absorbed power reaches 6 W (linear between the speeds), km/h.
    pub ride_limit_6w_km_per_h: Option<f64>,
}

/// Comfort of one channel.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ChannelComfort {
    /// On a sinusoidal road.
    Sine(SineChannelComfort),
    /// On a random road.
    Random(RandomChannelComfort),
}

/// Comfort of a model's channels on a road.
#[derive(Debug, Clone, Serialize)]
pub struct ModelComfort {
    /// The model's name.
    pub model: String,
    /// Per channel (a map by channel name in JSON), in the order of the request.
    #[serde(serialize_with = "pairs_as_map")]
    pub channels: Vec<(String, ChannelComfort)>,
}

/// The speeds of a `speeds` text: one speed (`80km/h`, positive) or a range `FROM..TO`
/// (`0km/h..200km/h`, 0 ≤ FROM < TO) in `points` (≥ 2) equal steps, m/s. Errors are
/// [`Error::Invalid`] of field `speeds`.
pub fn parse_speeds(text: &str, points: usize) -> Result<Vec<f64>> {
    let q = |t: &str| {
        crate::units::parse_quantity(t.trim(), crate::units::Dimension::Speed)
            .map_err(|e| Error::invalid("speeds", e.to_string()))
    };
    match text.split_once("..") {
        Some((a, b)) => {
            let (v0, v1) = (q(a)?, q(b)?);
            if !(v0 >= 0.0 && v1 > v0 && points >= 2) {
                return Err(Error::invalid(
                    "speeds",
                    "FROM..TO needs 0 ≤ FROM < TO and `points` ≥ 2",
                ));
            }
            Ok((0..points)
                .map(|i| v0 + (v1 - v0) * i as f64 / (points - 1) as f64)
                .collect())
        }
        None => {
            let v = q(text)?;
            if v <= 0.0 {
                return Err(Error::invalid("speeds", "must be positive"));
            }
            Ok(vec![v])
        }
    }
}

/// Speed ranges (km/h) of consecutive speeds where `pred` holds, as `"a–b km/h"`.
pub(super) fn speed_ranges(v: &[f64], pred: impl Fn(usize) -> bool) -> Vec<String> {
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

impl ModelComfortRequest {
    /// Run the study: the response of the channels by modal superposition (the sinusoidal-road
    /// sweep, or the random response on 0.5–89.1 Hz, 3000 log points) judged by ISO 2631-1
    /// weighting, the 1985 boundaries, Janeway and absorbed power.
    pub fn run(&self, model: &Model) -> Result<ModelComfort> {
        crate::study::require_linearisation(model, "the comfort of a model")?;
        if self.speeds.is_empty() {
            return Err(Error::invalid("speeds", "needs at least one speed"));
        }
        let mut chans = Vec::new();
        for c in &self.channels {
            let ch = model.channel(c).ok_or_else(|| {
                Error::invalid(
                    "channels",
                    format!("model `{}` has no channel `{c}`", model.name),
                )
            })?;
            let translation = ["x", "y", "z"].contains(&crate::comfort::weighting::axis_name(c));
            let dir = if c.ends_with(".acc") && translation {
                axis_direction(c)
            } else {
                return Err(Error::invalid(
                    "channels",
                    format!(
                        "`{c}`: comfort needs an acceleration channel (…x.acc, …y.acc or …z.acc)"
                    ),
                ));
            };
            let w = self.weighting.unwrap_or_else(|| Weighting::for_axis(c));
            chans.push((ch, dir, w));
        }
        let frf = FrequencyResponse::new(model)?;
        let refs: Vec<_> = chans.iter().map(|c| c.0).collect();
        let v = &self.speeds;
        let channels = match &self.road {
            ComfortRoad::Sine {
                wavelength,
                amplitude,
            } => {
                let r = sinusoidal_road(
                    &frf,
                    *wavelength,
                    *amplitude,
                    v,
                    TrackCoupling::InPhase,
                    &refs,
                )?;
                chans
                    .iter()
                    .zip(&r.outputs)
                    .map(|((ch, dir, w), o)| {
                        let pts = sine_sweep(v, &r.frequency_hz, &o.amplitude, *w, *dir);
                        let fdp = EXPOSURES
                            .iter()
                            .map(|(label, _)| {
                                (
                                    *label,
                                    speed_ranges(v, |i| pts[i].fdp_exceeded.contains(label)),
                                )
                            })
                            .filter(|(_, r)| !r.is_empty())
                            .collect();
                        let c = SineChannelComfort {
                            weighting: *w,
                            fdp_exceeded_speed_ranges: fdp,
                            janeway_exceeded_speed_ranges: speed_ranges(v, |i| {
                                pts[i].janeway.is_some_and(|j| j > 1.0)
                            }),
                            ride_limit_6w_km_per_h: pts
                                .iter()
                                .find(|p| p.absorbed_power_w >= 6.0)
                                .map(|p| p.speed_m_per_s * 3.6),
                            points: pts,
                        };
                        (ch.name.clone(), ChannelComfort::Sine(c))
                    })
                    .collect()
            }
            ComfortRoad::Random(psd) => {
                let f = FrequencyGrid::Log {
                    from: 0.5,
                    to: 80.0 * 10f64.powf(0.05),
                    points: 3000,
                }
                .frequencies()
                .map_err(|e| Error::invalid("frequencies", e.to_string()))?;
                let per_speed = v
                    .iter()
                    .map(|&speed| {
                        let rd = RandomRoad {
                            psd: psd.clone(),
                            speed,
                            tracks: TrackModel::Independent,
                        };
                        random_response(&frf, &rd, &refs, &f)
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                chans
                    .iter()
                    .enumerate()
                    .map(|(k, (ch, dir, w))| {
                        let evals: Vec<PsdComfort> = per_speed
                            .iter()
                            .map(|r| psd_comfort(&f, &r.outputs[k].psd, *w, *dir))
                            .collect();
                        let six = (1..v.len()).find_map(|i| {
                            let (p0, p1) =
                                (evals[i - 1].absorbed_power_w, evals[i].absorbed_power_w);
                            (p0 < 6.0 && p1 >= 6.0).then(|| {
                                (v[i - 1] + (6.0 - p0) / (p1 - p0) * (v[i] - v[i - 1])) * 3.6
                            })
                        });
                        let c = RandomChannelComfort {
                            weighting: *w,
                            speeds_m_per_s: v.clone(),
                            per_speed: evals,
                            ride_limit_6w_km_per_h: six,
                        };
                        (ch.name.clone(), ChannelComfort::Random(c))
                    })
                    .collect()
            }
        };
        Ok(ModelComfort {
            model: model.name.clone(),
            channels,
        })
    }
}

impl SineChannelComfort {
    /// Lines for people: the largest a_w and its speed, the 6 W speed, where Janeway's limit and
    /// the 1985 FDP boundaries are exceeded.
    pub fn summary(&self, channel: &str) -> String {
        let pts = &self.points;
        let imax = (0..pts.len())
            .max_by(|x, y| pts[*x].a_w.total_cmp(&pts[*y].a_w))
            .unwrap_or(0);
        let j = &self.janeway_exceeded_speed_ranges;
        let mut s = format!(
            "{channel}: max a_w {:.3} m/s² ({}) at {:.0} km/h; first 6 W of absorbed power at {}; Janeway exceeded {}\n  ISO 2631:1985 FDP exceeded ({STATUS_1985}):\n",
            pts[imax].a_w,
            self.weighting.name(),
            pts[imax].speed_m_per_s * 3.6,
            self.ride_limit_6w_km_per_h
                .map_or("no speed".into(), |s| format!("{s:.0} km/h")),
            if j.is_empty() { "nowhere".into() } else { j.join(", ") }
        );
        for (label, r) in &self.fdp_exceeded_speed_ranges {
            s += &format!("    {label:>6}: {}\n", r.join(", "));
        }
        s
    }
}

impl RandomChannelComfort {
    /// Lines for people: a_w and absorbed power (at the speed, or their range over the speeds
    /// with the worst speed), the 6 W speed, the bands over the 1985 FDP boundaries (at the
    /// worst speed).
    pub fn summary(&self, channel: &str) -> String {
        let v = &self.speeds_m_per_s;
        let p = &self.per_speed;
        let worst = (0..p.len())
            .max_by(|x, y| p[*x].a_w.total_cmp(&p[*y].a_w))
            .expect("at least one speed");
        let over: Vec<String> = p[worst]
            .bands
            .iter()
            .filter(|b| !b.fdp_exceeded.is_empty())
            .map(|b| format!("{:.2} Hz: {}", b.centre_hz, b.fdp_exceeded.join(", ")))
            .collect();
        let six = self
            .ride_limit_6w_km_per_h
            .map_or(String::new(), |s| format!("; 6 W reached at {s:.1} km/h"));
        let kmh = |i: usize| v[i] * 3.6;
        let n = p.len() - 1;
        let head = if n == 0 {
            format!(
                "{channel}: a_w {:.3} m/s² ({}), absorbed power {:.2} W at {:.0} km/h{six}",
                p[0].a_w,
                self.weighting.name(),
                p[0].absorbed_power_w,
                kmh(0)
            )
        } else {
            format!(
                "{channel}: a_w {:.3} m/s² at {:.0} km/h to {:.3} m/s² at {:.0} km/h, highest {:.3} m/s² at {:.0} km/h ({}); absorbed power {:.2} to {:.2} W{six}",
                p[0].a_w,
                kmh(0),
                p[n].a_w,
                kmh(n),
                p[worst].a_w,
                kmh(worst),
                self.weighting.name(),
                p[0].absorbed_power_w,
                p[n].absorbed_power_w,
            )
        };
        format!(
            "{head}\n  third-octave bands over the 1985 FDP boundaries ({STATUS_1985}) at {:.0} km/h: {}\n",
            kmh(worst),
            if over.is_empty() { "none".into() } else { over.join("; ") }
        )
    }
}

impl ModelComfort {
    /// The summary lines of every channel, in order.
    pub fn summary(&self) -> String {
        self.channels
            .iter()
            .map(|(name, c)| match c {
                ChannelComfort::Sine(s) => s.summary(name),
                ChannelComfort::Random(r) => r.summary(name),
            })
            .collect()
    }
}

impl Tabular for ModelComfort {
    /// One row per channel and speed: speed, excitation frequency (sine road), RMS, a_w and
    /// absorbed power.
    fn tables(&self) -> Vec<Table> {
        let mut name = Vec::new();
        let mut speed = Vec::new();
        let mut freq = Vec::new();
        let mut rms = Vec::new();
        let mut a_w = Vec::new();
        let mut power = Vec::new();
        for (ch, c) in &self.channels {
            match c {
                ChannelComfort::Sine(s) => {
                    for p in &s.points {
                        name.push(ch.clone());
                        speed.push(p.speed_m_per_s);
                        freq.push(Some(p.frequency_hz));
                        rms.push(p.rms);
                        a_w.push(p.a_w);
                        power.push(p.absorbed_power_w);
                    }
                }
                ChannelComfort::Random(r) => {
                    for (v, e) in r.speeds_m_per_s.iter().zip(&r.per_speed) {
                        name.push(ch.clone());
                        speed.push(*v);
                        freq.push(None);
                        rms.push(e.rms);
                        a_w.push(e.a_w);
                        power.push(e.absorbed_power_w);
                    }
                }
            }
        }
        let t = Table::new(
            "comfort",
            format!(
                "{}: ISO 2631-1 comfort of channels against speed",
                self.model
            ),
        )
        .text("channel", "channel", name)
        .real(
            "speed_m_per_s",
            "speed",
            "m/s",
            Display::Significant(4),
            speed,
        )
        .optional("frequency_hz", "f", "Hz", Display::Significant(4), freq)
        .real("rms_m_per_s2", "RMS", "m/s²", Display::Significant(4), rms)
        .real("a_w_m_per_s2", "a_w", "m/s²", Display::Significant(4), a_w)
        .real(
            "absorbed_power_w",
            "absorbed power",
            "W",
            Display::Significant(4),
            power,
        )
        .with_meta("model", Meta::Text(self.model.clone()))
        .with_plot(PlotHint {
            x: "speed_m_per_s".into(),
            y: vec!["a_w_m_per_s2".into()],
            log_x: false,
            log_y: false,
        });
        vec![t]
    }
}
