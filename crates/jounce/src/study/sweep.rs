//! The sinusoidal-road speed sweep (seeds S1/S4): steady-state amplitude of channels on
//! `z = A·sin(2πx/λ)` at evenly spaced speeds, with statistics over the sweep.
//!
//! ```
//! use jounce::study::sweep::SpeedSweepRequest;
//!
//! let model = jounce::model::presets::load("quarter-car").unwrap().unwrap();
//! let r = SpeedSweepRequest { points: 20, ..Default::default() }.run(&model).unwrap();
//! assert_eq!(r.sweep.frequency_hz.len(), 20);
//! ```

use serde::Serialize;

use super::table::{Display, Meta, Table, Tabular};
use crate::error::{Error, Result};
use crate::frequency::sweep::{sinusoidal_road, SweepResult};
use crate::frequency::{FrequencyGrid, FrequencyResponse, TrackCoupling};
use crate::model::{Channel, Model};
use crate::study::limits;

/// A speed-sweep request. Errors name these fields.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSweepRequest {
    /// Road wavelength λ, m (> 0).
    pub wavelength: f64,
    /// Road amplitude (peak), m (> 0).
    pub amplitude: f64,
    /// Lowest speed, m/s (≥ 0).
    pub from: f64,
    /// Highest speed, m/s (≥ `from`).
    pub to: f64,
    /// Number of evenly spaced speeds (≥ 1).
    pub points: usize,
    /// Relation of the left and right wheel tracks.
    pub tracks: TrackCoupling,
    /// Output channels by name; empty: every DOF.
    pub outputs: Vec<String>,
}

impl Default for SpeedSweepRequest {
    /// λ = 4.5 m, 50 mm, 200 speeds from 1 to 200 km/h, tracks in phase, every DOF.
    fn default() -> Self {
        SpeedSweepRequest {
            wavelength: 4.5,
            amplitude: 0.05,
            from: 1.0 / 3.6,
            to: 200.0 / 3.6,
            points: 200,
            tracks: TrackCoupling::InPhase,
            outputs: Vec::new(),
        }
    }
}

/// The sweep with what it was run on. Serialises as the [`SweepResult`] alone.
#[derive(Debug, Clone, Serialize)]
pub struct SpeedSweepResult {
    /// Model name.
    #[serde(skip)]
    pub model: String,
    /// Relation of the tracks.
    #[serde(skip)]
    pub tracks: TrackCoupling,
    /// The requested speed range, m/s.
    #[serde(skip)]
    pub from: f64,
    /// Highest requested speed, m/s.
    #[serde(skip)]
    pub to: f64,
    /// Amplitudes, phases and statistics per output.
    #[serde(flatten)]
    pub sweep: SweepResult,
}

impl SpeedSweepRequest {
    /// Check the request, then compute the sweep.
    pub fn run(&self, model: &Model) -> Result<SpeedSweepResult> {
        super::require_linearisation(model, "the speed sweep")?;
        if self.wavelength.is_nan() || self.wavelength <= 0.0 {
            return Err(Error::invalid("wavelength", "must be positive"));
        }
        if self.amplitude.is_nan() || self.amplitude <= 0.0 {
            return Err(Error::invalid("amplitude", "must be positive"));
        }
        if self.from.is_nan() || self.from < 0.0 {
            return Err(Error::invalid("from", "must not be negative"));
        }
        if self.to.is_nan() || self.to < self.from {
            return Err(Error::invalid("to", "must not be below the lowest speed"));
        }
        if self.points < 1 {
            return Err(Error::invalid("points", "must be at least 1"));
        }
        for (field, v) in [
            ("wavelength", self.wavelength),
            ("amplitude", self.amplitude),
            ("to", self.to),
        ] {
            limits::finite(field, v)?;
        }
        let curves = self.outputs.len().max(model.dofs.len()).max(1);
        limits::count(
            "points",
            &format!("speeds ({} for {curves} channels)", self.points),
            (self.points * curves) as f64,
            limits::MAX_POINTS as f64,
            "use fewer points (200 speeds resolve the wheel-hop and body peaks)",
        )?;
        let speeds = FrequencyGrid::Linear {
            from: self.from,
            to: self.to,
            points: self.points,
        }
        .frequencies()
        .map_err(|e| Error::invalid("to", e.0))?;
        let chans = model.channels_or_dofs(&self.outputs, "outputs")?;
        let refs: Vec<&Channel> = chans.iter().collect();
        let frf = FrequencyResponse::new(model)?;
        let sweep = sinusoidal_road(
            &frf,
            self.wavelength,
            self.amplitude,
            &speeds,
            self.tracks,
            &refs,
        )?;
        for o in &sweep.outputs {
            limits::finite_result(
                &format!("the steady-state amplitude of `{}`", o.name),
                o.amplitude.iter().chain(&o.rms),
                "a model value is beyond double precision (e.g. a damping or stiffness near 1e308): check the model's values",
            )?;
        }
        Ok(SpeedSweepResult {
            model: model.name.clone(),
            tracks: self.tracks,
            from: self.from,
            to: self.to,
            sweep,
        })
    }
}

impl Tabular for SpeedSweepResult {
    /// Two tables: `sweep` (amplitude per speed) and `sweep-summary` (statistics per output,
    /// lengths in mm).
    fn tables(&self) -> Vec<Table> {
        let s = &self.sweep;
        let (first, last) = (self.from, self.to);
        let description = format!(
            "{}: sinusoidal road λ = {} m, amplitude {} mm, {:.1}…{:.1} km/h ({:.3}…{:.3} Hz), tracks {}",
            self.model,
            s.wavelength_m,
            s.amplitude_m * 1e3,
            first * 3.6,
            last * 3.6,
            first / s.wavelength_m,
            last / s.wavelength_m,
            self.tracks.describe()
        );
        let kmh = s.speed_m_per_s.iter().map(|v| v * 3.6).collect();
        let mut curves = Table::new("sweep", description.clone())
            .with_meta("model", Meta::Text(self.model.clone()))
            .real("speed_km_per_h", "speed", "km/h", Display::Plain, kmh)
            .real(
                "frequency_hz",
                "frequency",
                "Hz",
                Display::Plain,
                s.frequency_hz.clone(),
            );
        for o in &s.outputs {
            curves = curves.real(
                &format!("{}:amplitude [{}]", o.name, o.unit),
                &o.name,
                &o.unit,
                Display::Plain,
                o.amplitude.clone(),
            );
        }
        let scaled = |f: fn(&crate::frequency::sweep::SweepStats) -> f64| {
            s.outputs
                .iter()
                .map(|o| f(&o.stats) * if o.unit == "m" { 1e3 } else { 1.0 })
                .collect::<Vec<f64>>()
        };
        let units = s
            .outputs
            .iter()
            .map(|o| {
                if o.unit == "m" {
                    "mm".into()
                } else {
                    o.unit.clone()
                }
            })
            .collect();
        let summary = Table::new("sweep-summary", description)
            .with_meta("model", Meta::Text(self.model.clone()))
            .text(
                "output",
                "output",
                s.outputs.iter().map(|o| o.name.clone()).collect(),
            )
            .text("unit", "unit", units)
            .real("min", "min", "", Display::Fixed(4), scaled(|t| t.min))
            .real("max", "max", "", Display::Fixed(4), scaled(|t| t.max))
            .real("mean", "mean", "", Display::Fixed(4), scaled(|t| t.mean))
            .real("range", "range", "", Display::Fixed(4), scaled(|t| t.range))
            .real(
                "max_at_km_per_h",
                "max at km/h",
                "km/h",
                Display::Fixed(1),
                s.outputs
                    .iter()
                    .map(|o| o.stats.speed_at_max_m_per_s * 3.6)
                    .collect(),
            );
        vec![curves, summary]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frequency::{Excitation, Method, RoadSpeed};
    use crate::model::presets;

    /// The sweep is the wavelength-road response at f = V/λ, times the amplitude.
    #[test]
    fn the_sweep_is_the_response_at_v_over_lambda() {
        let m = presets::load("half-car").unwrap().unwrap();
        let req = SpeedSweepRequest {
            from: 5.0,
            to: 25.0,
            points: 5,
            outputs: vec!["body.z".into()],
            ..Default::default()
        };
        let r = req.run(&m).unwrap();
        let freqs: Vec<f64> = [5.0, 10.0, 15.0, 20.0, 25.0]
            .iter()
            .map(|v| v / 4.5)
            .collect();
        let exc = Excitation::Road {
            speed: RoadSpeed::Wavelength(4.5),
            tracks: TrackCoupling::InPhase,
        };
        let h = FrequencyResponse::new(&m)
            .unwrap()
            .response(&exc, &[m.channel("body.z").unwrap()], &freqs, Method::Auto)
            .unwrap();
        for (i, a) in r.sweep.outputs[0].amplitude.iter().enumerate() {
            assert!((a - 0.05 * h.values[0][i].norm()).abs() < 1e-15);
        }
        let t = r.tables();
        assert_eq!(t[1].column("unit").unwrap().cell(0), "mm");
    }

    #[test]
    fn bad_requests_name_the_field() {
        let m = presets::load("quarter-car").unwrap().unwrap();
        let bad = SpeedSweepRequest {
            wavelength: 0.0,
            ..Default::default()
        };
        assert_eq!(
            bad.run(&m).unwrap_err().to_string(),
            "wavelength: must be positive"
        );
        let bad = SpeedSweepRequest {
            from: 3.0,
            to: 2.0,
            ..Default::default()
        };
        assert!(matches!(bad.run(&m), Err(Error::Invalid { ref field, .. }) if field == "to"));
    }
}
