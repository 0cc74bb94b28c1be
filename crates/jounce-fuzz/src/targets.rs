//! Fuzz targets: each parses one input and returns `None` when it is accepted or the error text
//! when it is refused. A panic anywhere (parsing, validation, assembly, rendering the error) is a
//! finding.

use jounce::model::presets;
use jounce::units::{parse_quantity, Dimension};

/// One fuzz target.
pub struct Target {
    /// Valid inputs to start mutating from.
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// Parse one input.
    pub run: fn(&[u8]) -> Option<String>,
}

impl Target {
    pub fn seeds(&self) -> Vec<Vec<u8>> {
        (self.seeds)()
    }
}

const NAMES: &[&str] = &["model", "specs", "quantity"];

pub fn names() -> &'static [&'static str] {
    NAMES
}

pub fn get(name: &str) -> Option<Target> {
    Some(match name {
        "model" => Target {
            seeds: model_seeds,
            run: model,
        },
        "specs" => Target {
            seeds: spec_seeds,
            run: specs,
        },
        "quantity" => Target {
            seeds: quantity_seeds,
            run: quantity,
        },
        _ => return None,
    })
}

fn text(input: &[u8]) -> String {
    String::from_utf8_lossy(input).into_owned()
}

/// Every preset's TOML.
fn model_seeds() -> Vec<Vec<u8>> {
    presets::names()
        .iter()
        .filter_map(|n| presets::source(n))
        .map(|s| s.as_bytes().to_vec())
        .collect()
}

/// Parse, validate and assemble a model file; render any error with its caret line.
fn model(input: &[u8]) -> Option<String> {
    let src = text(input);
    match jounce::Model::from_toml(&src) {
        Ok(m) => {
            // Accessing what every command prints must not panic either.
            let _ = (m.n_dofs(), m.dof_names(), m.channels().len());
            None
        }
        Err(e) => Some(e.render("fuzz.toml", &src)),
    }
}

fn spec_seeds() -> Vec<Vec<u8>> {
    [
        "iso8608:C",
        "iso8608:gd=256e-6,w=2",
        "sayers:g0=1.25e-5,nu0=0.05",
        "wong:smooth-highway",
        "sine:wavelength=4.5m,amplitude=50mm",
        "bump:half-sine,height=10cm,length=0.5m,at=5m",
        "step:height=10cm,at=1m",
        "chirp:amplitude=10mm,from=40m,to=2m,length=2000m",
        "sine:wavelength=4.5m,amplitude=50mm+bump:half-sine,height=10cm,length=0.5m,at=5m",
        "sine:force=2kN,duration=0.1s,at=1s",
        "harmonic:force=200N,frequency=12Hz",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// Road spectra, road shapes and force pulses from their text forms.
fn specs(input: &[u8]) -> Option<String> {
    let s = text(input);
    let errors = [
        jounce::road::RoadPsd::parse(&s)
            .err()
            .map(|e| e.to_string()),
        jounce::road::shapes::Shape::parse(&s)
            .err()
            .map(|e| e.to_string()),
        jounce::excitation::pulses::Pulse::parse(&s)
            .err()
            .map(|e| e.to_string()),
    ];
    if errors.iter().any(Option::is_none) {
        None
    } else {
        Some(errors.into_iter().flatten().collect::<Vec<_>>().join(" | "))
    }
}

fn quantity_seeds() -> Vec<Vec<u8>> {
    [
        "22 kN/m",
        "1198 lbf/in",
        "80 km/h",
        "1.2 t",
        "3 deg",
        "50 mm",
        "1500 N s/m",
        "9.81 m/s2",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// A quantity in every dimension.
fn quantity(input: &[u8]) -> Option<String> {
    let s = text(input);
    let dims = [
        Dimension::Length,
        Dimension::Mass,
        Dimension::Stiffness,
        Dimension::Damping,
        Dimension::Time,
        Dimension::Speed,
        Dimension::Inertia,
        Dimension::Force,
        Dimension::Frequency,
        Dimension::Acceleration,
        Dimension::InverseArea,
    ];
    let mut refused = Vec::new();
    for d in dims {
        match parse_quantity(&s, d) {
            Ok(v) if !v.is_finite() => panic!("`{s}` parsed to a non-finite {v} ({d:?})"),
            Ok(_) => return None,
            Err(e) => refused.push(e.to_string()),
        }
    }
    Some(refused.join(" | "))
}
