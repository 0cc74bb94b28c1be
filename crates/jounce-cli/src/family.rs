//! `--vary`: parameter families (S0's figures), one model per value.

use jounce::model::{presets, VehicleSpec};
use jounce::ride::corners::{corner_estimates, find_corners};
use jounce::units::{parse_quantity, Damping, Dimension, Mass, Stiffness};
use jounce::Model;
use toml::Spanned;

use crate::io::CliError;

fn source_of(arg: &str) -> Result<String, CliError> {
    let p = std::path::Path::new(arg);
    if p.is_file() {
        return std::fs::read_to_string(p)
            .map_err(|e| CliError::new(format!("{arg}: error: cannot read: {e}")));
    }
    presets::source(arg)
        .map(str::to_string)
        .ok_or_else(|| CliError::new(format!("{arg}: error: no model file or preset")))
}

fn spanned<T>(v: T) -> Spanned<T> {
    Spanned::new(0..0, v)
}

/// `KEY=v1,v2,…` → one model per value, tagged `KEY=v`.
pub fn variants(arg: &str, model: &Model, vary: &str) -> Result<Vec<(String, Model)>, CliError> {
    let (key, values) = vary.split_once('=').ok_or_else(|| {
        CliError::new("error: --vary takes KEY=v1,v2,… e.g. damping-ratio=0.1,0.3,0.5")
    })?;
    let values: Vec<&str> = values
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if values.is_empty() {
        return Err(CliError::new("error: --vary: no values given"));
    }
    let src = source_of(arg)?;
    let base = VehicleSpec::from_toml(&src).map_err(|e| CliError(e.render(arg, &src)))?;
    let corners = find_corners(model);
    let estimates = corner_estimates(model);
    let need_corners = || {
        if corners.is_empty() || estimates.len() != corners.len() {
            Err(CliError::new(format!(
                "error: --vary {key}: needs a model with tire/wheel/suspension corners"
            )))
        } else {
            Ok(())
        }
    };
    let mut out = Vec::new();
    for v in values {
        let mut spec = base.clone();
        match key {
            "mass-ratio" | "stiffness-ratio" | "damping-ratio" => {
                need_corners()?;
                let r: f64 = v.parse().map_err(|_| {
                    CliError::new(format!("error: --vary {key}: `{v}` is not a number"))
                })?;
                if r <= 0.0 && key != "damping-ratio" || r < 0.0 {
                    return Err(CliError::new(format!(
                        "error: --vary {key}: `{v}` must be positive"
                    )));
                }
                for (c, est) in corners.iter().zip(&estimates) {
                    let ms = est.sprung_load_n / model.gravity;
                    match key {
                        "mass-ratio" => {
                            let b = &mut spec.bodies[c.wheel];
                            b.mass = Some(spanned(Mass(r * ms)));
                            b.weight = None;
                        }
                        "stiffness-ratio" => {
                            spec.elements[c.tire].stiffness =
                                Some(spanned(Stiffness(r * est.suspension_rate_n_per_m)));
                        }
                        _ => {
                            let ks = est.suspension_rate_n_per_m;
                            for &s in &c.suspension {
                                let share = model.elements[s].stiffness / ks;
                                spec.elements[s].damping =
                                    Some(spanned(Damping(2.0 * r * (ks * ms).sqrt() * share)));
                            }
                        }
                    }
                }
            }
            _ => {
                // Several keys joined by `+` take the same value (e.g. front and rear dampers).
                for sub in key.split('+') {
                    set_property(&mut spec, key, sub.trim(), v)?;
                }
            }
        }
        let mut m = Model::from_spec(&spec).map_err(|e| {
            CliError::new(format!(
                "{arg}: error: with --vary {key}={v}: {}",
                e.message
            ))
        })?;
        m.name = model.name.clone();
        out.push((format!("{key}={v}"), m));
    }
    Ok(out)
}

fn set_property(spec: &mut VehicleSpec, key: &str, sub: &str, v: &str) -> Result<(), CliError> {
    let (name, prop) = sub.rsplit_once('.').ok_or_else(|| {
        CliError::new(format!(
            "error: --vary: unknown parameter `{sub}`\n  = help: mass-ratio, stiffness-ratio, damping-ratio, ELEMENT.stiffness, ELEMENT.damping or BODY.mass (several joined by +)"
        ))
    })?;
    let bad = |what: &str| CliError::new(format!("error: --vary {key}: {sub}: {what}"));
    match prop {
        "mass" => {
            let b = spec
                .bodies
                .iter_mut()
                .find(|b| b.name.get_ref() == name)
                .ok_or_else(|| bad("no such body"))?;
            let m = parse_quantity(v, Dimension::Mass).map_err(|e| bad(&e.to_string()))?;
            b.mass = Some(spanned(Mass(m)));
            b.weight = None;
        }
        "stiffness" | "damping" => {
            let e = spec
                .elements
                .iter_mut()
                .find(|e| e.name.get_ref() == name)
                .ok_or_else(|| bad("no such element"))?;
            if prop == "stiffness" {
                let k = parse_quantity(v, Dimension::Stiffness).map_err(|e| bad(&e.to_string()))?;
                e.stiffness = Some(spanned(Stiffness(k)));
            } else {
                let c = parse_quantity(v, Dimension::Damping).map_err(|e| bad(&e.to_string()))?;
                e.damping = Some(spanned(Damping(c)));
            }
        }
        _ => return Err(bad("the property must be mass, stiffness or damping")),
    }
    Ok(())
}
