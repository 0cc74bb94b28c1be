//! One function per subcommand: arguments to a library study, the result to a writer.

use std::path::Path;

use jounce::model::{presets, Model};
use jounce::study::matrices::{Channels, Matrices, ModelSummary, Presets};
use jounce::study::modes::{self, ModesResult};
use jounce::study::Tabular;

use crate::io::{json_text, lib_error, load_model, write_output, CliError, Table};
use crate::{write, Format};

pub fn presets(format: Format) -> Result<(), CliError> {
    let list = Presets::all();
    let text = match format {
        Format::Json => write::json(&list)?,
        Format::Csv => write::csv(&list.tables()[0])?,
        Format::Table => {
            write::text(&list.tables()[0])
                + "\nPrint one with `jounce show NAME`; use it as MODEL in any command.\n"
        }
    };
    write_output(None, &text, None)
}

pub fn show(name: &str) -> Result<(), CliError> {
    match presets::source(name) {
        Some(src) => write_output(None, src, None),
        None => Err(CliError::new(format!(
            "error: no preset named `{name}`\n  = help: presets: {}",
            presets::names().join(", ")
        ))),
    }
}

pub fn check(arg: &str) -> Result<(), CliError> {
    let s = ModelSummary::of(&load_model(arg)?.model);
    let text = format!(
        "{arg}: ok — {} bodies, {} DOFs, {} road contacts, {} elements, {} channels\n",
        s.bodies, s.dofs, s.contacts, s.elements, s.channels
    );
    write_output(None, &text, None)
}

pub fn modes(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    let loaded = load_model(arg)?;
    crate::io::note_linearised(arg, &loaded.model);
    let r = modes::run(&loaded.model).map_err(|e| lib_error(&e, Some(arg), &[]))?;
    let text = match format {
        Format::Json => json_text(&r, true)?,
        Format::Csv => write::csv(&r.tables()[0])?,
        Format::Table => modes_text(&loaded.model, &r),
    };
    write_output(out, &text, loaded.path.as_deref())
}

/// The modes table, the energy matrix (DOF × mode) and the corner estimates.
fn modes_text(model: &Model, r: &ModesResult) -> String {
    let m = &r.modal;
    let mut s = format!(
        "{}: {} DOFs, {} modes; damping is {}\n\n",
        model.name(),
        model.n_dofs(),
        m.modes.len(),
        if m.proportional_damping {
            "proportional (real modes)"
        } else {
            "non-proportional (complex modes; shapes below are undamped)"
        }
    );
    let mut t = Table::new(
        &[
            "mode",
            "undamped Hz",
            "damped Hz",
            "damping ratio",
            "kind",
            "dominant DOF",
        ],
        &[4, 5],
    );
    let opt = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |x| format!("{x:.d$}"));
    for (i, x) in m.modes.iter().enumerate() {
        let e = x
            .energy_fractions
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        t.row(vec![
            (i + 1).to_string(),
            format!("{:.4}", x.undamped_hz),
            opt(x.damped_hz, 4),
            opt(x.damping_ratio, 3),
            modes::kind_name(x.kind).to_string(),
            format!("{} ({:.0} %)", x.dominant_dof, 100.0 * e),
        ]);
    }
    s.push_str(&t.render());

    s.push_str("\nKinetic energy per DOF, % of each undamped mode:\n");
    let mut header: Vec<String> = vec!["DOF".into()];
    header.extend((1..=m.modes.len()).map(|i| i.to_string()));
    let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
    let mut t = Table::new(&hdr, &[0]);
    for (d, name) in m.dofs.iter().enumerate() {
        let mut row = vec![name.clone()];
        for x in &m.modes {
            let v = 100.0 * x.energy_fractions[d];
            row.push(if v.abs() < 0.05 {
                ".".into()
            } else {
                format!("{v:.1}")
            });
        }
        t.row(row);
    }
    s.push_str(&t.render());

    if !r.corners.is_empty() {
        s.push_str(
            "\nCorner estimates (ride rate RR = ks·kt/(ks+kt), fn = √(RR·g/W)/2π, W = static sprung load):\n",
        );
        let mut t = Table::new(
            &[
                "tire",
                "ks N/m",
                "kt N/m",
                "RR N/m",
                "W N",
                "static defl. mm",
                "ride Hz",
                "rigid-tire Hz",
                "wheel hop Hz",
                "2-DOF exact Hz",
            ],
            &[0],
        );
        for c in &r.corners {
            t.row(vec![
                c.tire.clone(),
                format!("{:.0}", c.suspension_rate_n_per_m),
                format!("{:.0}", c.tire_rate_n_per_m),
                format!("{:.1}", c.ride_rate_n_per_m),
                format!("{:.1}", c.sprung_load_n),
                format!("{:.1}", 1000.0 * c.static_deflection_m),
                format!("{:.3}", c.ride_hz),
                format!("{:.3}", c.suspension_only_hz),
                format!("{:.2}", c.wheel_hop_hz),
                format!("{:.3} / {:.2}", c.quarter_car_hz[0], c.quarter_car_hz[1]),
            ]);
        }
        s.push_str(&t.render());
    }
    s
}

pub fn channels(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    let loaded = load_model(arg)?;
    let c = Channels::of(&loaded.model);
    let text = match format {
        Format::Json => json_text(&c, true)?,
        Format::Csv => write::csv(&c.tables()[0])?,
        Format::Table => write::text(&c.tables()[0]),
    };
    write_output(out, &text, loaded.path.as_deref())
}

pub fn matrices(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    if format != Format::Json {
        return Err(CliError::new(
            "error: `jounce matrices` writes JSON only\n  = help: use --format json",
        ));
    }
    let loaded = load_model(arg)?;
    let m = Matrices::of(&loaded.model).map_err(|e| lib_error(&e, Some(arg), &[]))?;
    write_output(out, &json_text(&m, true)?, loaded.path.as_deref())
}
