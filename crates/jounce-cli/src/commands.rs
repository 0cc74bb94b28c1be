//! One function per subcommand: run the library, format the result.

use std::path::Path;

use jounce::modal::{modes as modal_modes, ModalResult, ModeKind};
use jounce::model::state_space::StateSpace;
use jounce::model::{mat_rows, presets, Model};
use jounce::ride::corners::{corner_estimates, CornerEstimate};
use serde_json::json;

use crate::io::{csv_string, load_model, write_output, CliError, Table};
use crate::Format;

fn json_string(v: &impl serde::Serialize) -> Result<String, CliError> {
    serde_json::to_string_pretty(v)
        .map(|s| s + "\n")
        .map_err(|e| CliError::new(format!("error: cannot format JSON: {e}")))
}

pub fn presets(format: Format) -> Result<(), CliError> {
    let list = presets::list();
    let text = match format {
        Format::Json => json_string(&list)?,
        Format::Csv => csv_string(
            &["name".into(), "description".into()],
            &list
                .iter()
                .map(|p| vec![p.name.to_string(), p.description.clone()])
                .collect::<Vec<_>>(),
        )?,
        Format::Table => {
            let mut t = Table::new(&["preset", "description"], &[0, 1]);
            for p in &list {
                t.row(vec![p.name.to_string(), p.description.clone()]);
            }
            t.render() + "\nPrint one with `jounce show NAME`; use it as MODEL in any command.\n"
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
    let m = load_model(arg)?.model;
    let text = format!(
        "{}: ok — {} bodies, {} DOFs, {} road contacts, {} elements, {} channels\n",
        arg,
        m.bodies.len(),
        m.n_dofs(),
        m.contacts.len(),
        m.elements.len(),
        m.channels.len()
    );
    write_output(None, &text, None)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

fn kind_name(k: ModeKind) -> &'static str {
    match k {
        ModeKind::Underdamped => "underdamped",
        ModeKind::Overdamped => "overdamped",
        ModeKind::RigidBody => "rigid body",
    }
}

pub fn modes(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    let loaded = load_model(arg)?;
    crate::io::note_linearised(arg, &loaded.model);
    let model = &loaded.model;
    let result = modal_modes(model)
        .map_err(|e| CliError::new(format!("{arg}: error: modal analysis failed: {e}")))?;
    let corners = corner_estimates(model);
    let text = match format {
        Format::Json => json_string(&json!({
            "model": model.name,
            "dofs": result.dofs,
            "proportional_damping": result.proportional_damping,
            "modes": result.modes,
            "corners": corners,
        }))?,
        Format::Csv => modes_csv(&result)?,
        Format::Table => modes_table(model, &result, &corners),
    };
    write_output(out, &text, loaded.path.as_deref())
}

fn modes_csv(r: &ModalResult) -> Result<String, CliError> {
    let mut header: Vec<String> = [
        "mode",
        "undamped_hz",
        "damped_hz",
        "damping_ratio",
        "kind",
        "dominant_dof",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(r.dofs.iter().map(|d| format!("energy_fraction:{d}")));
    let rows: Vec<Vec<String>> = r
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let mut row = vec![
                (i + 1).to_string(),
                format!("{}", m.undamped_hz),
                m.damped_hz.map_or(String::new(), |x| format!("{x}")),
                m.damping_ratio.map_or(String::new(), |x| format!("{x}")),
                kind_name(m.kind).to_string(),
                m.dominant_dof.clone(),
            ];
            row.extend(m.energy_fractions.iter().map(|e| format!("{e}")));
            row
        })
        .collect();
    csv_string(&header, &rows)
}

fn modes_table(model: &Model, r: &ModalResult, corners: &[CornerEstimate]) -> String {
    let mut s = format!(
        "{}: {} DOFs, {} modes; damping is {}\n\n",
        model.name,
        model.n_dofs(),
        r.modes.len(),
        if r.proportional_damping {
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
    for (i, m) in r.modes.iter().enumerate() {
        let e = m
            .energy_fractions
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        t.row(vec![
            (i + 1).to_string(),
            format!("{:.4}", m.undamped_hz),
            opt(m.damped_hz, 4),
            opt(m.damping_ratio, 3),
            kind_name(m.kind).to_string(),
            format!("{} ({:.0} %)", m.dominant_dof, 100.0 * e),
        ]);
    }
    s.push_str(&t.render());

    s.push_str("\nKinetic energy per DOF, % of each undamped mode:\n");
    let mut header: Vec<String> = vec!["DOF".into()];
    header.extend((1..=r.modes.len()).map(|i| i.to_string()));
    let hdr: Vec<&str> = header.iter().map(|x| x.as_str()).collect();
    let mut t = Table::new(&hdr, &[0]);
    for (d, name) in r.dofs.iter().enumerate() {
        let mut row = vec![name.clone()];
        for m in &r.modes {
            let v = 100.0 * m.energy_fractions[d];
            row.push(if v.abs() < 0.05 {
                ".".into()
            } else {
                format!("{v:.1}")
            });
        }
        t.row(row);
    }
    s.push_str(&t.render());

    if !corners.is_empty() {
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
        for c in corners {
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
    let m = &loaded.model;
    let text = match format {
        Format::Json => json_string(
            &m.channels
                .iter()
                .map(|c| json!({"name": c.name, "unit": c.unit, "quantity": c.quantity}))
                .collect::<Vec<_>>(),
        )?,
        Format::Csv => csv_string(
            &["name".into(), "unit".into(), "quantity".into()],
            &m.channels
                .iter()
                .map(|c| {
                    vec![
                        c.name.clone(),
                        c.unit.to_string(),
                        serde_json::to_value(c.quantity)
                            .ok()
                            .and_then(|v| v.as_str().map(str::to_string))
                            .unwrap_or_default(),
                    ]
                })
                .collect::<Vec<_>>(),
        )?,
        Format::Table => {
            let mut t = Table::new(&["channel", "unit", "quantity"], &[0, 1, 2]);
            for c in &m.channels {
                t.row(vec![
                    c.name.clone(),
                    c.unit.to_string(),
                    serde_json::to_value(c.quantity)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default(),
                ]);
            }
            t.render()
        }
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
    let m = &loaded.model;
    let ss = StateSpace::from_model(m)
        .map_err(|e| CliError::new(format!("{arg}: error: cannot form the state space: {e}")))?;
    let channels: Vec<_> = m
        .channels
        .iter()
        .map(|c| {
            let (cy, dy) = ss.output_row(c);
            json!({
                "name": c.name,
                "unit": c.unit,
                "quantity": c.quantity,
                "q": c.form.q, "qd": c.form.qd, "qdd": c.form.qdd,
                "w": c.form.w, "wd": c.form.wd,
                "state_row": cy, "input_row": dy,
            })
        })
        .collect();
    let doc = json!({
        "model": m.name,
        "equation": "M q'' + C q' + K q = Ku w + Cu w'; x = [q; q'], u = [w; w']; x' = A x + B u",
        "units": "SI: kg, kg m^2, N/m, N s/m, m, rad, s",
        "gravity_m_per_s2": m.gravity,
        "dofs": m.dof_names(),
        "contacts": m.contacts,
        "mass": mat_rows(&m.mass),
        "damping": mat_rows(&m.damping),
        "stiffness": mat_rows(&m.stiffness),
        "road_stiffness": mat_rows(&m.road_stiffness),
        "road_damping": mat_rows(&m.road_damping),
        "state_space": {
            "states": ss.state_names,
            "inputs": ss.input_names,
            "a": mat_rows(&ss.a),
            "b": mat_rows(&ss.b),
        },
        "channels": channels,
    });
    write_output(out, &json_string(&doc)?, loaded.path.as_deref())
}

pub fn weighting(
    name: &str,
    frequencies: Option<Vec<f64>>,
    fs: Option<f64>,
    format: Format,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    use jounce::comfort::weighting::{Weighting, THIRD_OCTAVE_NOMINAL};
    let w = Weighting::parse(name).ok_or_else(|| {
        CliError::new(format!(
            "error: unknown weighting `{name}`\n  = help: weightings: {}",
            Weighting::ALL.map(|w| w.name()).join(", ")
        ))
    })?;
    let f = frequencies.unwrap_or_else(|| THIRD_OCTAVE_NOMINAL.to_vec());
    if let Some(bad) = f.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(CliError::new(format!(
            "error: frequency {bad} Hz must be positive"
        )));
    }
    let h: Vec<_> = f.iter().map(|x| w.response(*x)).collect();
    let mag: Vec<f64> = h.iter().map(|z| z.norm()).collect();
    let ph: Vec<f64> = h.iter().map(|z| z.im.atan2(z.re).to_degrees()).collect();
    if let Some(p) = plot {
        let curves = vec![crate::plot::Curve {
            label: w.name().to_string(),
            unit: "1".into(),
            x: f.clone(),
            y: mag.clone(),
            phase_deg: Some(ph.clone()),
        }];
        let spec = crate::plot::PlotSpec {
            title: format!("frequency weighting {} (ISO 2631-1 / ISO 8041)", w.name()),
            x_label: "frequency (Hz)".into(),
            y_label: "weighting factor (1)".into(),
            log_x: true,
            log_y: true,
            phase_panel: true,
        };
        crate::plot::write(p, &spec, &curves, None)?;
    }
    let digital = match fs {
        Some(fs) => {
            let filt = jounce::comfort::filter::WeightingFilter::new(w, fs)
                .map_err(|e| CliError::new(format!("error: {e}")))?;
            let sos: Vec<[f64; 6]> = filt
                .sections
                .iter()
                .map(|s| [s.b[0], s.b[1], s.b[2], 1.0, s.a[0], s.a[1]])
                .collect();
            let dmag: Vec<f64> = f.iter().map(|x| filt.response(*x).norm()).collect();
            Some(json!({"fs_hz": fs, "sos": sos, "magnitude": dmag}))
        }
        None => None,
    };
    let text = match format {
        Format::Json => json_string(&json!({
            "weighting": w.name(),
            "parameters": w.params(),
            "frequency_hz": f,
            "magnitude": mag,
            "phase_deg": ph,
            "digital": digital,
        }))?,
        Format::Csv => csv_string(
            &[
                "frequency_hz".into(),
                "magnitude".into(),
                "phase_deg".into(),
            ],
            &(0..f.len())
                .map(|i| {
                    vec![
                        format!("{}", f[i]),
                        format!("{}", mag[i]),
                        format!("{}", ph[i]),
                    ]
                })
                .collect::<Vec<_>>(),
        )?,
        Format::Table => {
            let mut t = Table::new(&["f Hz", "factor", "×1000", "dB", "phase deg"], &[]);
            for i in 0..f.len() {
                t.row(vec![
                    format!("{}", f[i]),
                    format!("{:.4}", mag[i]),
                    format!("{:.1}", 1000.0 * mag[i]),
                    format!("{:.2}", 20.0 * mag[i].log10()),
                    format!("{:.1}", ph[i]),
                ]);
            }
            format!("weighting {} (analog, ISO 8041 parameters)\n\n", w.name()) + &t.render()
        }
    };
    write_output(None, &text, None)
}
