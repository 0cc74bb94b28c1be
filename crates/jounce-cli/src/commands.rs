//! One function per subcommand: arguments to a library study, the result to a writer.

use std::path::Path;

use jounce::model::presets;
use jounce::study::matrices::{Channels, Matrices, ModelSummary, Presets};
use jounce::study::modes::{self, ModesResult};
use jounce::study::Table;

use crate::io::{load_model, write_output, CliError};
use crate::{write, Format, ModelArgs};

pub fn presets(format: Format) -> Result<(), CliError> {
    let text = match format {
        Format::Json => write::json_in_order(&Presets::all(), true)?,
        _ => write::render(format, &Presets::all(), true, |t| {
            write::text(&t[0])
                + "\nPrint one with `jounce show NAME`; use it as MODEL in any command.\n"
        })?,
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

pub fn modes(a: &ModelArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    crate::io::note_linearised(&a.model, &loaded.model);
    let r = modes::run(&loaded.model).map_err(|e| write::fail(&e, Some(&a.model), &[]))?;
    let text = write::render(a.output.format, &r, true, |t| modes_text(&r, &t[0]))?;
    write_output(a.output.out.as_deref(), &text, loaded.path.as_deref())
}

/// The modes table, the energy matrix (DOF × mode) and the corner estimates.
fn modes_text(r: &ModesResult, modes: &Table) -> String {
    let m = &r.modal;
    let damping = match m.proportional_damping {
        true => "proportional (real modes)",
        false => "non-proportional (complex modes; shapes below are undamped)",
    };
    let (dofs, n) = (m.dofs.len(), m.modes.len());
    let mut s = format!(
        "{}: {dofs} DOFs, {n} modes; damping is {damping}\n\n",
        r.model
    );
    let mut t = modes.clone();
    t.columns.truncate(6);
    let peak =
        |i: usize| (m.modes[i].energy_fractions.iter().cloned()).fold(f64::NEG_INFINITY, f64::max);
    s += &write::text_with(&t, |name, i, cell| match name {
        "dominant_dof" => format!("{cell} ({:.0} %)", 100.0 * peak(i)),
        _ => cell,
    });

    s.push_str("\nKinetic energy per DOF, % of each undamped mode:\n");
    let header: Vec<String> = std::iter::once("DOF".to_string())
        .chain((1..=n).map(|i| i.to_string()))
        .collect();
    let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
    let mut t = crate::io::Table::new(&hdr, &[0]);
    for (d, name) in m.dofs.iter().enumerate() {
        let cells = m.modes.iter().map(|x| match 100.0 * x.energy_fractions[d] {
            v if v.abs() < 0.05 => ".".into(),
            v => format!("{v:.1}"),
        });
        t.row(std::iter::once(name.clone()).chain(cells).collect());
    }
    s.push_str(&t.render());

    if !r.corners.is_empty() {
        s.push_str(
            "\nCorner estimates (ride rate RR = ks·kt/(ks+kt), fn = √(RR·g/W)/2π, W = static sprung load):\n",
        );
        let mut t = crate::io::Table::new(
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

pub fn channels(a: &ModelArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let c = Channels::of(&loaded.model);
    let text = write::render(a.output.format, &c, true, |t| write::text(&t[0]))?;
    write_output(a.output.out.as_deref(), &text, loaded.path.as_deref())
}

pub fn matrices(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    if format != Format::Json {
        return Err(CliError::new(
            "error: `jounce matrices` writes JSON only\n  = help: use --format json",
        ));
    }
    let loaded = load_model(arg)?;
    let m = Matrices::of(&loaded.model).map_err(|e| write::fail(&e, Some(arg), &[]))?;
    write_output(out, &write::json(&m, true)?, loaded.path.as_deref())
}
