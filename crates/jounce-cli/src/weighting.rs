//! `jounce weighting NAME`: a weighting's analog curve and optionally its digital filter
//! ([`jounce::study::comfort::WeightingRequest`]).

use std::path::PathBuf;

use clap::Args;
use jounce::study::comfort::WeightingRequest;
use jounce::study::Tabular;

use crate::comfort::{fail, weighting_arg};
use crate::io::CliError;
use crate::plot::{self, PlotSpec};
use crate::{write, Output};

#[derive(Args)]
pub struct WeightingArgs {
    /// Weighting name, e.g. wk.
    pub name: String,
    /// Comma-separated frequencies (Hz); default: nominal one-third-octave centres 0.1–400 Hz.
    #[arg(long, value_delimiter = ',')]
    pub frequencies: Option<Vec<f64>>,
    /// Also give the digital filter at this sample rate (second-order sections, scipy `sos`
    /// layout) and its response.
    #[arg(long)]
    pub fs: Option<f64>,
    #[command(flatten)]
    pub output: Output,
    /// Plot the magnitude and phase to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// `jounce weighting NAME`: the analog curve, optionally the digital filter at `fs`.
pub fn weighting(a: &WeightingArgs) -> Result<(), CliError> {
    let (frequencies, fs) = (a.frequencies.clone(), a.fs);
    let weighting = weighting_arg(&a.name)?;
    let req = WeightingRequest {
        weighting,
        frequencies,
        fs,
    };
    let r = req.run().map_err(|e| fail(e, &a.name))?;
    if let Some(p) = &a.plot {
        let t = &r.tables()[0];
        let mut curves = plot::curves(t, |_| r.weighting.name().to_string());
        if let Some(c) = curves.first_mut() {
            c.phase_deg = Some(r.phase_deg.clone());
        }
        let title = format!(
            "frequency weighting {} (ISO 2631-1 / ISO 8041)",
            r.weighting.name()
        );
        let y = "weighting factor (1)";
        let mut spec = PlotSpec::new(title, "frequency (Hz)", y, PlotSpec::scales(t));
        spec.phase_panel = true;
        plot::write(p, &spec, &curves, None)?;
    }
    a.output
        .write(&r, true, None, |_| write::described(&r.display_table()))
}
