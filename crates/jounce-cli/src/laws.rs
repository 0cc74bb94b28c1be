//! `jounce statics` (equilibrium under gravity: sag and load per element) and
//! `jounce element-curve` (an element's force–deflection or force–velocity characteristic),
//! on [`jounce::study::statics`].

use std::path::{Path, PathBuf};

use clap::Args;
use jounce::study::statics::{statics as static_study, Abscissa, CurveRequest, StaticsResult};
use jounce::study::Tabular;
use jounce::units::Dimension;

use crate::frf::quantity;
use crate::io::{csv_string, json_text, lib_error, load_model, write_output, CliError, Table};
use crate::plot::{self, Curve, PlotSpec};
use crate::{write, Format};

pub fn statics(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    let loaded = load_model(arg)?;
    let s = static_study(&loaded.model).map_err(|e| lib_error(&e, Some(arg), &[]))?;
    let text = match format {
        Format::Json => json_text(&s, true)?,
        Format::Csv => csv_string(
            &[
                "element",
                "law",
                "deflection_m",
                "force_n",
                "tangent_n_per_m",
                "damping_n_s_per_m",
            ]
            .map(String::from),
            &element_rows(&s),
        )?,
        Format::Table => statics_text(&s),
    };
    write_output(out, &text, loaded.path.as_deref())
}

/// The element rows as the CSV and the terminal show them (rounded as they always were).
fn element_rows(s: &StaticsResult) -> Vec<Vec<String>> {
    s.elements
        .iter()
        .map(|e| {
            vec![
                e.name.clone(),
                e.law.clone(),
                format!("{:.6}", e.deflection_m),
                format!("{:.3}", e.force_n),
                format!("{:.1}", e.tangent_stiffness_n_per_m),
                format!("{:.1}", e.linearized_damping_n_s_per_m),
            ]
        })
        .collect()
}

fn statics_text(s: &StaticsResult) -> String {
    let mut t = Table::new(
        &[
            "element",
            "law",
            "sag (compression) m",
            "load N",
            "tangent N/m",
            "damping N·s/m",
        ],
        &[0, 1],
    );
    for r in element_rows(s) {
        t.row(r);
    }
    let mut d = Table::new(&["DOF", "static displacement"], &[0]);
    for x in &s.displacement {
        d.row(vec![x.name.clone(), format!("{:.6} {}", x.value, x.unit)]);
    }
    format!(
        "{}: static equilibrium under g = {} m/s² (Newton, {} iterations, force imbalance {:.1e} N)\n\n{}\n{}",
        s.model,
        s.gravity_m_per_s2,
        s.iterations,
        s.residual,
        d.render(),
        t.render()
    )
}

#[derive(Args)]
pub struct CurveArgs {
    /// Model file or preset name.
    pub model: String,
    /// Element name.
    pub element: String,
    /// Abscissa: deflection (force at rest) or velocity (damper force at the static deflection).
    #[arg(long, default_value = "deflection")]
    pub vs: String,
    /// Range `A..B` (deflection in m or with units, velocity in m/s); default around the static
    /// point (±100 mm, ±1 m/s).
    #[arg(long)]
    pub range: Option<String>,
    #[arg(long, default_value_t = 201)]
    pub points: usize,
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot to .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn element_curve(a: &CurveArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let m = &loaded.model;
    let abscissa: Abscissa =
        a.vs.parse()
            .map_err(|e| CliError::new(format!("error: --vs: {e}")))?;
    let dim = match abscissa {
        Abscissa::Velocity => Dimension::Speed,
        Abscissa::Deflection => Dimension::Length,
    };
    let range = match &a.range {
        None => None,
        Some(r) => {
            let (x, y) = r
                .split_once("..")
                .ok_or_else(|| CliError::new("error: --range takes A..B, e.g. -50mm..80mm"))?;
            Some((quantity(x, dim, "range")?, quantity(y, dim, "range")?))
        }
    };
    let req = CurveRequest {
        element: a.element.clone(),
        abscissa,
        range,
        points: a.points,
    };
    let c = req
        .run(m)
        .map_err(|e| lib_error(&e, None, &[("element", "")]))?;
    if let Some(p) = &a.plot {
        let velocity = abscissa == Abscissa::Velocity;
        let (xname, xunit) = if velocity {
            ("rate", "m/s")
        } else {
            ("deflection", "m")
        };
        plot::write(
            p,
            &PlotSpec {
                title: format!("{} — {} ({})", m.name(), c.element, c.law),
                x_label: format!("{xname} (compression +) [{xunit}]"),
                y_label: if velocity {
                    "damper force [N]".into()
                } else {
                    "force at rest [N]".into()
                },
                log_x: false,
                log_y: false,
                phase_panel: false,
            },
            &[Curve {
                label: c.element.clone(),
                unit: "N".into(),
                x: c.x().to_vec(),
                y: c.force_n.clone(),
                phase_deg: None,
            }],
            loaded.path.as_deref(),
        )?;
    }
    let text = match a.format {
        Format::Json => json_text(&c, true)?,
        _ => write::csv(&c.tables()[0])?,
    };
    write_output(a.out.as_deref(), &text, loaded.path.as_deref())
}
