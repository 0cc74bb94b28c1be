//! Road profiles: synthesis, PSD, ISO 8608 classification, IRI, deterministic shapes.
//!
//! The profile studies ([`PsdRequest`], [`ClassifyRequest`], [`IriRequest`]) work on a
//! [`UniformProfile`] (read one from text with [`crate::road::profile::ProfileData::parse`] and
//! put it on a grid with [`crate::road::profile::ProfileData::uniform`]); every track of the
//! profile is analysed.

use std::collections::BTreeMap;

use serde::{Serialize, Serializer};

use super::table::{Display, Meta, PlotHint, Table, Tabular};
use crate::error::{DataError, Error, Result};
use crate::ride::iri::{iri, Iri};
use crate::road::profile::UniformProfile;
use crate::road::psd::ISO8608_CLASSES;
use crate::road::shapes::{Shape, ShapeError};
use crate::road::synth::{synthesize, Profile2, SynthMethod, SynthSpec, TrackModel};
use crate::road::{RoadError, RoadPsd};
use crate::spectral::roughness::{classify, segment_length, Classification};
use crate::spectral::welch::{welch, Detrend, WelchPsd};
use crate::study::limits;

/// Per-track results written as a JSON object keyed by track label, in label order.
fn by_label<S: Serializer, T: Serialize>(
    v: &[(String, T)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(
        v.iter()
            .map(|(k, x)| (k, x))
            .collect::<BTreeMap<&String, &T>>(),
    )
}

/// A profile analysis failed on this input (its message, no line).
fn data(e: impl std::fmt::Display) -> Error {
    Error::Data(DataError::at(None, e.to_string()))
}

/// Synthesise a random two-track profile from a road spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthRequest {
    /// Road spectrum of each track.
    pub psd: RoadPsd,
    /// Profile length, m.
    pub length: f64,
    /// Sample spacing, m.
    pub dx: f64,
    /// Band of harmonics, cycles/m.
    pub band: (f64, f64),
    /// Random seed (same seed, same profile on every machine).
    pub seed: u64,
    /// Relation of the right track to the left.
    pub tracks: TrackModel,
    /// Synthesis method.
    pub method: SynthMethod,
}

impl Default for SynthRequest {
    /// ISO 8608 class C, 1 km at 0.05 m, the ISO band 0.011–2.83 cycles/m, seed 1, independent
    /// tracks, inverse FFT.
    fn default() -> Self {
        SynthRequest {
            psd: RoadPsd::iso8608_class('C').expect("class C exists"),
            length: 1000.0,
            dx: 0.05,
            band: (0.011, 2.83),
            seed: 1,
            tracks: TrackModel::Independent,
            method: SynthMethod::InverseFft,
        }
    }
}

impl SynthRequest {
    /// The profile ([`synthesize`]).
    pub fn run(&self) -> Result<Profile2> {
        limits::positive("length", self.length)?;
        limits::positive("dx", self.dx)?;
        limits::count(
            "length",
            &format!("samples per track ({} m every {} m)", self.length, self.dx),
            self.length / self.dx,
            limits::MAX_SAMPLES as f64,
            "synthesise a shorter road or use a larger dx (and join several seeds if needed)",
        )?;
        let spec = SynthSpec {
            length: self.length,
            dx: self.dx,
            band: self.band,
            seed: self.seed,
            tracks: self.tracks,
            method: self.method,
        };
        Ok(synthesize(&self.psd, &spec).map_err(RoadError::from)?)
    }
}

impl Tabular for Profile2 {
    fn tables(&self) -> Vec<Table> {
        vec![Table::new("profile", "synthesised two-track road profile")
            .real("x_m", "x", "m", Display::Plain, self.x.clone())
            .real("z_left_m", "z left", "m", Display::Plain, self.left.clone())
            .real(
                "z_right_m",
                "z right",
                "m",
                Display::Plain,
                self.right.clone(),
            )]
    }
}

/// Sample a deterministic shape on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeRequest {
    /// The shape (parse one with [`Shape::parse`]).
    pub shape: Shape,
    /// Profile length, m.
    pub length: f64,
    /// Sample spacing, m.
    pub dx: f64,
}

/// A shape sampled on a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShapeProfile {
    /// Positions, m.
    pub x: Vec<f64>,
    /// Elevations, m.
    pub z: Vec<f64>,
}

impl ShapeRequest {
    /// The samples ([`Shape::sample`]); needs `0 < dx < length`.
    pub fn run(&self) -> Result<ShapeProfile> {
        if !(self.length > 0.0 && self.dx > 0.0 && self.dx < self.length) {
            return Err(RoadError::from(ShapeError("need 0 < dx < length".into())).into());
        }
        limits::finite("length", self.length)?;
        limits::count(
            "length",
            &format!("samples ({} m every {} m)", self.length, self.dx),
            self.length / self.dx,
            limits::MAX_SAMPLES as f64,
            "sample a shorter length or use a larger dx",
        )?;
        let (x, z) = self.shape.sample(self.length, self.dx);
        Ok(ShapeProfile { x, z })
    }
}

impl Tabular for ShapeProfile {
    fn tables(&self) -> Vec<Table> {
        vec![Table::new("shape", "deterministic road shape")
            .real("x_m", "x", "m", Display::Plain, self.x.clone())
            .real("z_m", "z", "m", Display::Plain, self.z.clone())]
    }
}

/// Welch PSD of every track of a profile (Hann, 50 % overlap, linear detrend).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PsdRequest {
    /// Samples per segment; `None`: [`segment_length`] (reaches the ISO 8608 band's lower end
    /// when the record allows, at least three segments).
    pub segment: Option<usize>,
}

/// The PSD of each track.
#[derive(Debug, Clone, PartialEq)]
pub struct PsdResult {
    /// Samples per segment used.
    pub segment: usize,
    /// (track label, estimate), in the profile's order.
    pub tracks: Vec<(String, WelchPsd)>,
}

impl Serialize for PsdResult {
    /// An object keyed by track label (the estimates only).
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        by_label(&self.tracks, s)
    }
}

impl PsdRequest {
    /// Estimate the PSD of every track.
    pub fn run(&self, profile: &UniformProfile) -> Result<PsdResult> {
        let segment = self
            .segment
            .unwrap_or_else(|| segment_length(profile.x.len(), profile.dx));
        let tracks = profile
            .tracks
            .iter()
            .map(|(l, z)| {
                let w = welch(z, 1.0 / profile.dx, segment.min(z.len()), Detrend::Linear)
                    .map_err(data)?;
                Ok((l.clone(), w))
            })
            .collect::<Result<Vec<(String, WelchPsd)>>>()?;
        for (l, w) in &tracks {
            limits::finite_result(
                &format!("the PSD of track `{l}`"),
                &w.psd,
                "the elevations are too large for double precision: check the profile's units (metres)",
            )?;
        }
        Ok(PsdResult { segment, tracks })
    }
}

impl Tabular for PsdResult {
    fn tables(&self) -> Vec<Table> {
        let first = &self.tracks[0].1;
        let mut t = Table::new("psd", "Welch displacement PSD of each track")
            .real(
                "n_cycles_per_m",
                "n",
                "cycles/m",
                Display::Plain,
                first.frequency.clone(),
            )
            .with_meta("segment_samples", Meta::Real(self.segment as f64))
            .with_plot(PlotHint {
                x: "n_cycles_per_m".into(),
                y: Vec::new(),
                log_x: true,
                log_y: true,
            });
        for (l, w) in &self.tracks {
            let name = format!("{l}:psd [m^3]");
            t = t.real(&name, l, "m³", Display::Sci(4), w.psd.clone());
            if let Some(p) = t.plot.as_mut() {
                p.y.push(name);
            }
        }
        vec![t]
    }
}

/// The lower ISO 8608 class boundaries B/A … F/E as (label, n cycles/m, Gd m³) curves on 50
/// log-spaced points of the ISO band, for PSD plots.
pub fn iso8608_boundaries() -> Vec<(String, Vec<f64>, Vec<f64>)> {
    let ns: Vec<f64> = (0..50)
        .map(|i| 0.011 * (2.83f64 / 0.011).powf(i as f64 / 49.0))
        .collect();
    ISO8608_CLASSES
        .iter()
        .skip(1)
        .take(5)
        .map(|(c, lo, _, _)| {
            (
                format!("ISO 8608 {}/{c} boundary", (*c as u8 - 1) as char),
                ns.clone(),
                ns.iter().map(|n| lo * 1e-6 * (n / 0.1).powi(-2)).collect(),
            )
        })
        .collect()
}

/// ISO 8608 class, Gd(n0), waviness and RMS of every track of a profile.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClassifyRequest;

/// The classification of one track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackClass {
    /// Band used, cycles/m.
    pub band_cycles_per_m: (f64, f64),
    /// ISO 8608 class from Gd(n0) with w = 2.
    pub class: char,
    /// Gd(n0), m³, with w = 2.
    pub gd_n0: f64,
    /// Gd(n0) of the free fit, m³.
    pub gd_n0_free: f64,
    /// RMS elevation inside the band, m.
    pub rms_band_m: f64,
    /// RMS elevation (all wavelengths), m.
    pub rms_m: f64,
    /// Waviness of the free fit.
    pub w_free: f64,
}

impl From<&Classification> for TrackClass {
    fn from(c: &Classification) -> Self {
        TrackClass {
            band_cycles_per_m: c.band,
            class: c.class,
            gd_n0: c.gd_n0,
            gd_n0_free: c.gd_n0_free,
            rms_band_m: c.rms_band_m,
            rms_m: c.rms_m,
            w_free: c.w_free,
        }
    }
}

/// Units of the classification's values that need saying.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassifyUnits {
    /// What Gd(n0) is.
    pub gd_n0: &'static str,
}

/// The classification of a profile: the first track's values at the top level, every track's
/// under `tracks`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClassifyResult {
    /// Class of the first track.
    pub class: char,
    /// Sample spacing, m.
    pub dx_m: f64,
    /// Gd(n0) of the first track, m³.
    pub gd_n0: f64,
    /// Profile length, m.
    pub length_m: f64,
    /// RMS in band of the first track, m.
    pub rms_band_m: f64,
    /// RMS of the first track, m.
    pub rms_m: f64,
    /// (label, classification) per track.
    #[serde(serialize_with = "by_label")]
    pub tracks: Vec<(String, TrackClass)>,
    /// Units.
    pub units: ClassifyUnits,
    /// Free-fit waviness of the first track.
    pub w_free: f64,
}

impl ClassifyRequest {
    /// Classify every track ([`classify`]).
    pub fn run(&self, profile: &UniformProfile) -> Result<ClassifyResult> {
        let tracks: Vec<(String, TrackClass)> = profile
            .tracks
            .iter()
            .map(|(l, z)| Ok((l.clone(), (&classify(z, profile.dx).map_err(data)?).into())))
            .collect::<Result<_>>()?;
        for ((l, c), (_, z)) in tracks.iter().zip(&profile.tracks) {
            let peak = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            limits::finite_result(
                &format!("the classification of track `{l}` (Gd(n0), RMS, waviness)"),
                &[c.gd_n0, c.gd_n0_free, c.rms_band_m, c.rms_m, c.w_free],
                &format!("the elevations (largest |z| = {peak:e} m) are too large for double precision: check the profile's units (metres)"),
            )?;
        }
        let first = tracks[0].1.clone();
        Ok(ClassifyResult {
            class: first.class,
            dx_m: profile.dx,
            gd_n0: first.gd_n0,
            length_m: profile.length(),
            rms_band_m: first.rms_band_m,
            rms_m: first.rms_m,
            tracks,
            units: ClassifyUnits {
                gd_n0: "m^3 (m^2 per cycle/m), at n0 = 0.1 cycles/m, w = 2",
            },
            w_free: first.w_free,
        })
    }
}

impl Tabular for ClassifyResult {
    fn tables(&self) -> Vec<Table> {
        let col = |f: fn(&TrackClass) -> f64| self.tracks.iter().map(|(_, c)| f(c)).collect();
        vec![
            Table::new("classification", "ISO 8608 class from Gd(n0) with w = 2")
                .text(
                    "track",
                    "track",
                    self.tracks.iter().map(|(l, _)| l.clone()).collect(),
                )
                .text(
                    "class",
                    "class",
                    self.tracks
                        .iter()
                        .map(|(_, c)| c.class.to_string())
                        .collect(),
                )
                .real(
                    "gd_n0_m3",
                    "Gd(n0)",
                    "m³",
                    Display::Sci(3),
                    col(|c| c.gd_n0),
                )
                .real(
                    "w_free",
                    "w (free fit)",
                    "",
                    Display::Fixed(2),
                    col(|c| c.w_free),
                )
                .real(
                    "rms_band_m",
                    "RMS in band",
                    "m",
                    Display::Sci(3),
                    col(|c| c.rms_band_m),
                )
                .real("rms_m", "RMS all", "m", Display::Sci(3), col(|c| c.rms_m))
                .real(
                    "band_from_cycles_per_m",
                    "band from",
                    "cycles/m",
                    Display::Fixed(3),
                    col(|c| c.band_cycles_per_m.0),
                )
                .real(
                    "band_to_cycles_per_m",
                    "band to",
                    "cycles/m",
                    Display::Fixed(2),
                    col(|c| c.band_cycles_per_m.1),
                )
                .with_meta("length_m", Meta::Real(self.length_m))
                .with_meta("dx_m", Meta::Real(self.dx_m)),
        ]
    }
}

/// International Roughness Index (ASTM E1926 golden car at 80 km/h, 250 mm moving average) of
/// every track, whole and per segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IriRequest {
    /// Segment length, m (`None`: the whole profile only).
    pub segment: Option<f64>,
}

/// The IRI of a profile.
#[derive(Debug, Clone, Serialize)]
pub struct IriResult {
    /// Mean over the tracks, m/km.
    pub iri_m_per_km: f64,
    /// Moving-average base length, m.
    pub moving_average_m: f64,
    /// Simulated speed, km/h.
    pub speed_km_per_h: f64,
    /// (label, IRI) per track; segment positions from the profile's start.
    #[serde(serialize_with = "by_label")]
    pub tracks: Vec<(String, Iri)>,
    /// First position of the profile, m (segment positions are relative to it).
    #[serde(skip)]
    pub x0: f64,
}

impl IriRequest {
    /// IRI of every track ([`iri`]); the segment must be positive.
    pub fn run(&self, profile: &UniformProfile) -> Result<IriResult> {
        if self.segment.is_some_and(|s| s <= 0.0) {
            return Err(Error::invalid("segment", "must be positive"));
        }
        let tracks: Vec<(String, Iri)> = profile
            .tracks
            .iter()
            .map(|(l, z)| Ok((l.clone(), iri(z, profile.dx, self.segment).map_err(data)?)))
            .collect::<Result<_>>()?;
        for (l, r) in &tracks {
            limits::finite_result(
                &format!("the IRI of track `{l}`"),
                std::iter::once(&r.iri_m_per_km).chain(r.segments.iter().map(|s| &s.2)),
                &format!(
                    "the profile's spacing ({} m) or elevations are out of range for the golden car (IRI needs samples at most a few hundred mm apart, elevations in metres): resample it finer",
                    profile.dx
                ),
            )?;
        }
        let mean = tracks.iter().map(|(_, r)| r.iri_m_per_km).sum::<f64>() / tracks.len() as f64;
        Ok(IriResult {
            iri_m_per_km: mean,
            moving_average_m: 0.25,
            speed_km_per_h: 80.0,
            tracks,
            x0: profile.x[0],
        })
    }
}

impl Tabular for IriResult {
    fn tables(&self) -> Vec<Table> {
        let (mut track, mut from, mut to, mut v) = (vec![], vec![], vec![], vec![]);
        for (l, r) in &self.tracks {
            for (a, b, x) in &r.segments {
                track.push(l.clone());
                from.push(Some(self.x0 + a));
                to.push(Some(self.x0 + b));
                v.push(*x);
            }
            track.push(format!("{l} (all)"));
            from.push(None);
            to.push(None);
            v.push(r.iri_m_per_km);
        }
        vec![Table::new(
            "iri",
            "IRI (ASTM E1926 golden car, 80 km/h, 250 mm moving average)",
        )
        .text("track", "track", track)
        .optional("from_m", "from", "m", Display::Fixed(1), from)
        .optional("to_m", "to", "m", Display::Fixed(1), to)
        .real("iri_m_per_km", "IRI", "m/km", Display::Fixed(3), v)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::profile::ProfileData;

    fn profile(tracks: usize) -> UniformProfile {
        let req = SynthRequest {
            length: 400.0,
            dx: 0.1,
            seed: 3,
            ..Default::default()
        };
        let p = req.run().unwrap();
        let text: String = (0..p.x.len())
            .map(|i| {
                if tracks == 1 {
                    format!("{} {}\n", p.x[i], p.left[i])
                } else {
                    format!("{},{},{}\n", p.x[i], p.left[i], p.right[i])
                }
            })
            .collect();
        ProfileData::parse(&text).unwrap().uniform(None).unwrap()
    }

    #[test]
    fn synth_equals_the_lower_level_call_and_is_tabular() {
        let req = SynthRequest {
            length: 50.0,
            ..Default::default()
        };
        let a = req.run().unwrap();
        let spec = SynthSpec {
            length: 50.0,
            dx: 0.05,
            band: (0.011, 2.83),
            seed: 1,
            tracks: TrackModel::Independent,
            method: SynthMethod::InverseFft,
        };
        let b = synthesize(&RoadPsd::parse("iso8608:C").unwrap(), &spec).unwrap();
        assert_eq!(a.left, b.left);
        assert_eq!(a.right, b.right);
        let t = &a.tables()[0];
        assert_eq!(t.n_rows(), a.x.len());
        assert_eq!(t.column("z_right_m").unwrap().reals().unwrap(), a.right);
        let bad = SynthRequest {
            dx: 100.0,
            length: 50.0,
            ..Default::default()
        };
        assert!(matches!(bad.run(), Err(Error::Road(RoadError::Synth(_)))));
    }

    #[test]
    fn profile_studies_equal_the_functions_they_wrap() {
        let p = profile(2);
        let c = ClassifyRequest.run(&p).unwrap();
        let direct = classify(&p.tracks[1].1, p.dx).unwrap();
        assert_eq!(c.tracks[1].1, TrackClass::from(&direct));
        assert_eq!(c.class, c.tracks[0].1.class);
        assert_eq!(c.length_m, 400.0);
        let json = serde_json::to_value(&c).unwrap();
        assert_eq!(json["tracks"]["right"]["gd_n0"], direct.gd_n0);

        let psd = PsdRequest::default().run(&p).unwrap();
        let w = welch(
            &p.tracks[0].1,
            10.0,
            segment_length(p.x.len(), 0.1),
            Detrend::Linear,
        );
        assert_eq!(psd.tracks[0].1, w.unwrap());
        assert_eq!(psd.tables()[0].columns.len(), 3);

        let r = IriRequest {
            segment: Some(100.0),
        }
        .run(&p)
        .unwrap();
        let direct = iri(&p.tracks[0].1, p.dx, Some(100.0)).unwrap();
        assert_eq!(r.tracks[0].1.segments, direct.segments);
        let mean = (r.tracks[0].1.iri_m_per_km + r.tracks[1].1.iri_m_per_km) / 2.0;
        assert_eq!(r.iri_m_per_km, mean);
        // Four segments and one whole-track row per track.
        assert_eq!(r.tables()[0].n_rows(), 2 * (4 + 1));
        let e = IriRequest {
            segment: Some(-1.0),
        }
        .run(&p)
        .unwrap_err();
        assert!(matches!(e, Error::Invalid { ref field, .. } if field == "segment"));
    }

    #[test]
    fn a_short_profile_is_a_data_error() {
        let text: String = (0..10).map(|i| format!("{i} 0\n")).collect();
        let p = ProfileData::parse(&text).unwrap().uniform(None).unwrap();
        let r = ClassifyRequest.run(&p);
        assert!(matches!(r, Err(Error::Data(_))), "{r:?}");
    }

    #[test]
    fn shape_samples_and_refuses_a_bad_grid() {
        let shape = Shape::parse("bump:half-sine,height=10cm,length=0.5m,at=1m").unwrap();
        let req = ShapeRequest {
            shape: shape.clone(),
            length: 3.0,
            dx: 0.25,
        };
        let r = req.run().unwrap();
        assert_eq!(r.x.len(), 13);
        // Bump centre at 1.25 m: the full height.
        assert!((r.z[5] - 0.1).abs() < 1e-12);
        let bad = ShapeRequest {
            shape,
            length: 1.0,
            dx: 2.0,
        };
        assert_eq!(bad.run().unwrap_err().to_string(), "need 0 < dx < length");
    }

    #[test]
    fn track_models_and_spectra_parse() {
        use std::str::FromStr;
        assert_eq!("identical".parse::<TrackModel>(), Ok(TrackModel::Identical));
        assert_eq!(
            TrackModel::from_str("coherent:a=50cm"),
            Ok(TrackModel::Exponential { a: 0.5 })
        );
        assert!(TrackModel::from_str("coherent:a=-1m")
            .unwrap_err()
            .0
            .contains("≥ 0"));
        assert!(TrackModel::from_str("coherent")
            .unwrap_err()
            .0
            .contains("coherent:a=METRES"));
        for t in [
            TrackModel::Identical,
            TrackModel::Independent,
            TrackModel::Exponential { a: 0.37 },
        ] {
            assert_eq!(t.to_string().parse::<TrackModel>(), Ok(t));
        }
        assert_eq!("harmonic".parse::<SynthMethod>(), Ok(SynthMethod::Harmonic));
        assert_eq!(
            RoadPsd::from_str("iso8608:C"),
            Ok(RoadPsd::iso8608_class('C').unwrap())
        );
        let t = RoadPsd::from_table_text("# n gd\nn,gd\n0.01,1e-3\n0.1 1e-5\n").unwrap();
        assert_eq!(
            t,
            RoadPsd::Table {
                n: vec![0.01, 0.1],
                gd: vec![1e-3, 1e-5]
            }
        );
        let e = RoadPsd::from_table_text("n,gd\n0.01,1e-3\nx,1\n").unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = RoadPsd::from_table_text("0.1,1\n0.05,1\n").unwrap_err();
        assert!(e.message.contains("increasing") && e.line.is_none());
    }
}
