//! `jounce statics` (equilibrium under gravity: sag and load per element) and
//! `jounce element-curve` (an element's force–deflection or force–velocity characteristic).

use std::path::{Path, PathBuf};

use clap::Args;
use jounce::model::statics::static_state;
use jounce::units::Dimension;
use serde_json::json;

use crate::frf::quantity;
use crate::io::{csv_string, load_model, name_list, write_output, CliError, Table};
use crate::plot::{self, Curve, PlotSpec};
use crate::Format;

pub fn statics(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    let loaded = load_model(arg)?;
    let m = &loaded.model;
    let s = static_state(m).map_err(|e| CliError::new(format!("{arg}: error: {e}")))?;
    let text = match format {
        Format::Json => {
            let elements: Vec<_> = m
                .elements
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    json!({
                        "name": e.name, "law": e.law.describe(),
                        "deflection_m": s.element_deflection[i], "force_n": s.element_force[i],
                        "tangent_stiffness_n_per_m": e.stiffness, "linearized_damping_n_s_per_m": e.damping,
                    })
                })
                .collect();
            let dofs: serde_json::Map<String, serde_json::Value> = m
                .dofs
                .iter()
                .zip(&s.displacement)
                .map(|(d, x)| (d.name.clone(), json!(x)))
                .collect();
            serde_json::to_string_pretty(&json!({
                "model": m.name, "gravity_m_per_s2": m.gravity,
                "displacement": dofs, "elements": elements,
                "residual": s.residual, "iterations": s.iterations,
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        Format::Table | Format::Csv => {
            let header = [
                "element",
                "law",
                "deflection_m",
                "force_n",
                "tangent_n_per_m",
                "damping_n_s_per_m",
            ];
            let rows: Vec<Vec<String>> = m
                .elements
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    vec![
                        e.name.clone(),
                        e.law.describe(),
                        format!("{:.6}", s.element_deflection[i]),
                        format!("{:.3}", s.element_force[i]),
                        format!("{:.1}", e.stiffness),
                        format!("{:.1}", e.damping),
                    ]
                })
                .collect();
            if matches!(format, Format::Csv) {
                let h: Vec<String> = header.iter().map(|s| s.to_string()).collect();
                csv_string(&h, &rows)?
            } else {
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
                for r in rows {
                    t.row(r);
                }
                let mut d = Table::new(&["DOF", "static displacement"], &[0]);
                for (dof, x) in m.dofs.iter().zip(&s.displacement) {
                    let unit = if dof.dof.is_rotation() { "rad" } else { "m" };
                    d.row(vec![dof.name.clone(), format!("{x:.6} {unit}")]);
                }
                format!(
                    "{}: static equilibrium under g = {} m/s² (Newton, {} iterations, force imbalance {:.1e} N)\n\n{}\n{}",
                    m.name,
                    m.gravity,
                    s.iterations,
                    s.residual,
                    d.render(),
                    t.render()
                )
            }
        }
    };
    write_output(out, &text, loaded.path.as_deref())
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
    let Some(i) = m.element_index(&a.element) else {
        return Err(CliError::new(format!(
            "error: no element `{}`\n  = help: elements: {}",
            a.element,
            name_list(m.elements.iter().map(|e| e.name.as_str()))
        )));
    };
    let e = &m.elements[i];
    let velocity = match a.vs.as_str() {
        "deflection" => false,
        "velocity" => true,
        v => {
            return Err(CliError::new(format!(
                "error: --vs `{v}`: use deflection or velocity"
            )))
        }
    };
    let dim = if velocity {
        Dimension::Speed
    } else {
        Dimension::Length
    };
    let centre = if velocity { 0.0 } else { e.static_deflection };
    let half = if velocity { 1.0 } else { 0.1 };
    let (lo, hi) = match &a.range {
        None => (centre - half, centre + half),
        Some(r) => {
            let (x, y) = r
                .split_once("..")
                .ok_or_else(|| CliError::new("error: --range takes A..B, e.g. -50mm..80mm"))?;
            (quantity(x, dim, "range")?, quantity(y, dim, "range")?)
        }
    };
    let ordered = hi > lo;
    if !ordered || a.points < 2 {
        return Err(CliError::new(
            "error: --range needs A < B and --points at least 2",
        ));
    }
    let xs: Vec<f64> = (0..a.points)
        .map(|k| lo + (hi - lo) * k as f64 / (a.points - 1) as f64)
        .collect();
    let ys: Vec<f64> = xs
        .iter()
        .map(|&x| {
            if velocity {
                e.law.force(e.static_deflection, x) - e.law.force(e.static_deflection, 0.0)
            } else {
                e.law.force(x, 0.0)
            }
        })
        .collect();
    let (xname, xunit) = if velocity {
        ("rate", "m/s")
    } else {
        ("deflection", "m")
    };
    if let Some(p) = &a.plot {
        plot::write(
            p,
            &PlotSpec {
                title: format!("{} — {} ({})", m.name, e.name, e.law.describe()),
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
                label: e.name.clone(),
                unit: "N".into(),
                x: xs.clone(),
                y: ys.clone(),
                phase_deg: None,
            }],
            loaded.path.as_deref(),
        )?;
    }
    let text = match a.format {
        Format::Json => {
            serde_json::to_string_pretty(&json!({
                "element": e.name, "law": e.law.describe(),
                "static_deflection_m": e.static_deflection, "static_force_n": e.static_force,
                format!("{xname}_{}", xunit.replace('/', "_per_")): xs, "force_n": ys,
            }))
            .map_err(|e| CliError::new(e.to_string()))?
                + "\n"
        }
        _ => {
            let header = vec![format!("{xname} [{xunit}]"), "force [N]".to_string()];
            let rows: Vec<Vec<String>> = xs
                .iter()
                .zip(&ys)
                .map(|(x, y)| vec![format!("{x}"), format!("{y}")])
                .collect();
            csv_string(&header, &rows)?
        }
    };
    write_output(a.out.as_deref(), &text, loaded.path.as_deref())
}
