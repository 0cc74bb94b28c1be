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

const NAMES: &[&str] = &[
    "model",
    "specs",
    "quantity",
    "profile",
    "recording",
    "road-spec",
    "frf-input",
];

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
        "profile" => Target {
            seeds: profile_seeds,
            run: profile,
        },
        "recording" => Target {
            seeds: recording_seeds,
            run: recording,
        },
        "road-spec" => Target {
            seeds: road_spec_seeds,
            run: road_spec,
        },
        "frf-input" => Target {
            seeds: frf_input_seeds,
            run: frf_input,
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

fn profile_seeds() -> Vec<Vec<u8>> {
    let rows = |sep: &str| -> String {
        (0..24)
            .map(|i| {
                format!(
                    "{}{sep}{:.4}\n",
                    i as f64 * 0.25,
                    0.003 * (i as f64 * 0.7).sin()
                )
            })
            .collect()
    };
    [
        format!("# x z\n{}", rows(" ")),
        format!("x_m,z_m\n{}", rows(",")),
        format!(
            "\u{feff}x;left;right\n{}",
            rows(";").replace('\n', ";0.001\n")
        ),
        rows("\t").replace('\n', "\r\n"),
        rows(" ").replace('\n', "\r"),
    ]
    .into_iter()
    .map(String::into_bytes)
    .collect()
}

/// Read a profile, make it uniform (resampled when uneven) and classify it: the analyses every
/// `road` command runs on a file must not panic, and a result must be finite or refused.
fn profile(input: &[u8]) -> Option<String> {
    use jounce::road::profile::ProfileData;
    let text = std::str::from_utf8(input).ok()?;
    let p = match ProfileData::parse(text) {
        Ok(p) => p,
        Err(e) => return Some(e.render("fuzz.txt")),
    };
    let resample = p.spacing().is_none().then_some(0.25);
    // Keep each execution small (the library itself refuses above 2e7 samples).
    let span = p.x.last().unwrap_or(&0.0) - p.x.first().unwrap_or(&0.0);
    if resample.is_some() && span / 0.25 > 1e6 {
        return Some("too long to resample here".into());
    }
    let u = match p.uniform(resample) {
        Ok(u) => u,
        Err(e) => return Some(e.render("fuzz.txt")),
    };
    match jounce::study::road::ClassifyRequest.run(&u) {
        Ok(c) => {
            assert!(
                c.gd_n0.is_finite() && c.rms_m.is_finite(),
                "non-finite class"
            );
            None
        }
        Err(e) => Some(e.to_string()),
    }
}

fn recording_seeds() -> Vec<Vec<u8>> {
    let rows = |sep: &str, fs: f64| -> String {
        (0..64)
            .map(|i| {
                let t = i as f64 / fs;
                format!(
                    "{t}{sep}{:.4}{sep}{:.4}\n",
                    (25.0 * t).sin(),
                    (40.0 * t).cos()
                )
            })
            .collect()
    };
    [
        format!("time_s,z,x\n{}", rows(",", 200.0)),
        format!("# comment\ntime_s;z;x\n{}", rows(";", 100.0)),
        rows(" ", 200.0),
        format!("\"time_s\"\tz\tx\n{}", rows("\t", 400.0)),
    ]
    .into_iter()
    .map(String::into_bytes)
    .collect()
}

/// Evaluate a recording (axes z and x; rate from the time column, or 200 Hz for a file
/// without a header): any outcome but a panic or a non-finite a_w is fine; a recording that
/// evaluates gives the same bits of every metric without the spectra.
fn recording(input: &[u8]) -> Option<String> {
    use jounce::study::comfort::{evaluate_recording, RecordingRequest};
    let headerless = !input.iter().any(|b| b.is_ascii_alphabetic());
    let req = RecordingRequest {
        axes: vec!["z".into(), "x".into()],
        fs: headerless.then_some(200.0),
        ..RecordingRequest::default()
    };
    let lean = RecordingRequest {
        spectra: false,
        ..req.clone()
    };
    let without = evaluate_recording(input, &lean, &mut |_| {});
    match evaluate_recording(input, &req, &mut |_| {}) {
        Ok(r) => {
            let w = without.expect("an error without the spectra only");
            for (a, b) in r.axes.iter().zip(&w.axes) {
                assert!(a.metrics.a_w.is_finite(), "non-finite a_w");
                let bits = |m: &jounce::comfort::metrics::AxisMetrics| {
                    [m.a_w, m.vdv, m.mtvv, m.peak].map(f64::to_bits)
                };
                assert_eq!(
                    bits(&a.metrics),
                    bits(&b.metrics),
                    "other metrics without the spectra"
                );
            }
            None
        }
        // Without the spectra a check of theirs (the segments' memory) no longer applies.
        Err(e) => Some(e.to_string()),
    }
}

fn road_spec_seeds() -> Vec<Vec<u8>> {
    [
        "iso8608:C",
        "file:road.csv",
        "table:psd.csv",
        "sine:wavelength=4.5m,amplitude=50mm",
        "bump:half-sine,height=10cm,length=0.5m,at=5m",
        "80km/h",
        "10..30m/s",
        "body:z=sine:force=2kN,duration=0.1s,at=1s",
        "body.z=10mm",
        "exact",
        "dopri5",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// The text forms of a simulation request: road, speed, force, initial condition, method.
fn road_spec(input: &[u8]) -> Option<String> {
    use jounce::study::simulate::{ForceSpec, InitialCondition, MethodChoice, RoadSpec, SpeedSpec};
    let s = text(input);
    let errors = [
        s.parse::<RoadSpec>().err().map(|e| e.to_string()),
        s.parse::<SpeedSpec>().err().map(|e| e.to_string()),
        s.parse::<ForceSpec>().err().map(|e| e.to_string()),
        s.parse::<InitialCondition>().err().map(|e| e.to_string()),
        s.parse::<MethodChoice>().err().map(|e| e.to_string()),
    ];
    if errors.iter().any(Option::is_none) {
        None
    } else {
        Some(errors.into_iter().flatten().collect::<Vec<_>>().join(" | "))
    }
}

fn frf_input_seeds() -> Vec<Vec<u8>> {
    [
        "road",
        "road:front_left",
        "force:body:z",
        "force:body.seat:y",
        "velocity",
        "acceleration",
        "as-named",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect()
}

/// An FRF input (and form) parsed, then resolved on the full-car preset (excitation lookup).
fn frf_input(input: &[u8]) -> Option<String> {
    use jounce::study::frf::{Form, FrfRequest, Input};
    thread_local! {
        static CAR: jounce::Model = presets::load("full-car-7dof").unwrap().unwrap();
    }
    let s = text(input);
    let form = s.parse::<Form>().err().map(|e| e.to_string());
    match s.parse::<Input>() {
        Ok(i) => CAR.with(|car| {
            let req = FrfRequest {
                input: i,
                ..FrfRequest::default()
            };
            req.excitation(car).err().map(|e| e.to_string())
        }),
        Err(e) => Some(format!("{e} | {}", form.unwrap_or_default())),
    }
}
