//! `jounce weighting NAME`: a weighting's analog curve and optionally its digital filter
//! ([`jounce::study::comfort::WeightingRequest`]).

use std::path::Path;

use jounce::study::comfort::WeightingRequest;
use jounce::study::Tabular;

use crate::comfort::{fail, sorted_json, weighting_arg};
use crate::io::{write_output, CliError};
use crate::plot::{Curve, PlotSpec};
use crate::{write, Format};

/// `jounce weighting NAME`: the analog curve, optionally the digital filter at `fs`.
pub fn weighting(
    name: &str,
    frequencies: Option<Vec<f64>>,
    fs: Option<f64>,
    format: Format,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let req = WeightingRequest {
        weighting: weighting_arg(name)?,
        frequencies,
        fs,
    };
    let r = req.run().map_err(|e| fail(e, name))?;
    if let Some(p) = plot {
        let curves = vec![Curve {
            label: r.weighting.name().to_string(),
            unit: "1".into(),
            x: r.frequency_hz.clone(),
            y: r.magnitude.clone(),
            phase_deg: Some(r.phase_deg.clone()),
        }];
        let spec = PlotSpec {
            title: format!(
                "frequency weighting {} (ISO 2631-1 / ISO 8041)",
                r.weighting.name()
            ),
            x_label: "frequency (Hz)".into(),
            y_label: "weighting factor (1)".into(),
            log_x: true,
            log_y: true,
            phase_panel: true,
        };
        crate::plot::write(p, &spec, &curves, None)?;
    }
    let text = match format {
        Format::Json => sorted_json(&r, true)?,
        Format::Csv => write::csv(&r.tables()[0])?,
        Format::Table => {
            let t = r.display_table();
            format!("{}\n\n{}", t.description, write::text(&t))
        }
    };
    write_output(None, &text, None)
}
