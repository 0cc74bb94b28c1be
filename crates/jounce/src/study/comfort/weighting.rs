//! A weighting's analog curve and its digital filter ([`WeightingRequest::run`]).

use serde::Serialize;

use crate::comfort::filter::WeightingFilter;
use crate::comfort::weighting::{Params, Weighting, THIRD_OCTAVE_NOMINAL};
use crate::error::{Error, Result};
use crate::study::table::{Display, PlotHint, Table, Tabular};

/// A weighting's curve at some frequencies, optionally with its digital filter.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightingRequest {
    /// The weighting.
    pub weighting: Weighting,
    /// Frequencies, Hz (positive); `None`: the nominal one-third-octave centres 0.1–400 Hz.
    pub frequencies: Option<Vec<f64>>,
    /// Also design the digital filter at this sample rate, Hz.
    pub fs: Option<f64>,
}

/// The digital filter of a weighting at a sample rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DigitalWeighting {
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Second-order sections `[b0, b1, b2, 1, a1, a2]` (scipy `sos` layout).
    pub sos: Vec<[f64; 6]>,
    /// |H| of the digital filter at the frequencies.
    pub magnitude: Vec<f64>,
}

/// A weighting's analog curve (ISO 8041 parameters).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightingCurve {
    /// The weighting.
    pub weighting: Weighting,
    /// Its parameters.
    pub parameters: Params,
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// |W(f)|.
    pub magnitude: Vec<f64>,
    /// Phase, degrees.
    pub phase_deg: Vec<f64>,
    /// The digital filter, if a sample rate was given.
    pub digital: Option<DigitalWeighting>,
}

impl WeightingRequest {
    /// Evaluate the curve (and design the filter).
    pub fn run(&self) -> Result<WeightingCurve> {
        let w = self.weighting;
        let f = self
            .frequencies
            .clone()
            .unwrap_or_else(|| THIRD_OCTAVE_NOMINAL.to_vec());
        if let Some(bad) = f.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(Error::invalid(
                "frequencies",
                format!("frequency {bad} Hz must be positive"),
            ));
        }
        let h: Vec<_> = f.iter().map(|x| w.response(*x)).collect();
        let digital = match self.fs {
            Some(fs) => {
                let filt = WeightingFilter::new(w, fs).map_err(|e| Error::invalid("fs", e.0))?;
                Some(DigitalWeighting {
                    fs_hz: fs,
                    sos: filt
                        .sections
                        .iter()
                        .map(|s| [s.b[0], s.b[1], s.b[2], 1.0, s.a[0], s.a[1]])
                        .collect(),
                    magnitude: f.iter().map(|x| filt.response(*x).norm()).collect(),
                })
            }
            None => None,
        };
        Ok(WeightingCurve {
            weighting: w,
            parameters: w.params(),
            magnitude: h.iter().map(|z| z.norm()).collect(),
            phase_deg: h.iter().map(|z| z.im.atan2(z.re).to_degrees()).collect(),
            frequency_hz: f,
            digital,
        })
    }
}

impl WeightingCurve {
    /// The curve for people: the factor also ×1000 (as the ISO 2631-1 tables print it) and in dB.
    pub fn display_table(&self) -> Table {
        let m = &self.magnitude;
        Table::new(
            "weighting",
            format!(
                "weighting {} (analog, ISO 8041 parameters)",
                self.weighting.name()
            ),
        )
        .real(
            "frequency_hz",
            "f",
            "Hz",
            Display::Plain,
            self.frequency_hz.clone(),
        )
        .real("magnitude", "factor", "", Display::Fixed(4), m.clone())
        .real(
            "magnitude_x1000",
            "×1000",
            "",
            Display::Fixed(1),
            m.iter().map(|x| 1000.0 * x).collect(),
        )
        .real(
            "magnitude_db",
            "dB",
            "",
            Display::Fixed(2),
            m.iter().map(|x| 20.0 * x.log10()).collect(),
        )
        .real(
            "phase_deg",
            "phase",
            "deg",
            Display::Fixed(1),
            self.phase_deg.clone(),
        )
    }
}

impl Tabular for WeightingCurve {
    /// Frequency, magnitude and phase of the analog weighting.
    fn tables(&self) -> Vec<Table> {
        vec![Table::new(
            "weighting",
            format!(
                "weighting {} (analog, ISO 8041 parameters)",
                self.weighting.name()
            ),
        )
        .real(
            "frequency_hz",
            "f",
            "Hz",
            Display::Plain,
            self.frequency_hz.clone(),
        )
        .real(
            "magnitude",
            "factor",
            "",
            Display::Plain,
            self.magnitude.clone(),
        )
        .real(
            "phase_deg",
            "phase",
            "deg",
            Display::Plain,
            self.phase_deg.clone(),
        )
        .with_plot(PlotHint {
            x: "frequency_hz".into(),
            y: vec!["magnitude".into()],
            log_x: true,
            log_y: true,
        })]
    }
}
