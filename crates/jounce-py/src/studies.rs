//! The studies that need no model: comfort of a recording, weightings, road profiles (synthesis,
//! shapes, PSD, ISO 8608 class, IRI), presets and quantities.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use jounce::model::presets as preset_lib;
use jounce::road::shapes::Shape;
use jounce::study::comfort::{evaluate_recording, RecordingRequest, WeightingRequest};
use jounce::study::matrices::Presets;
use jounce::study::road::{ClassifyRequest, IriRequest, PsdRequest, ShapeRequest, SynthRequest};
use jounce::units::{parse_quantity, Dimension};

use crate::convert::{plain, quantity, quantity_opt, vector};
use crate::errors::{value_error, Place};
use crate::inputs::{self, RecordingText};

/// The built-in preset models (`jounce presets`).
#[pyfunction]
pub fn presets(py: Python<'_>) -> PyResult<Py<PyAny>> {
    crate::convert::wrap(
        py,
        "Result",
        "presets",
        Box::new(crate::convert::Plain(Presets::all())),
        None,
    )
}

/// A preset's model file, to copy and edit (`jounce show NAME`).
#[pyfunction]
pub fn preset_source(name: &str) -> PyResult<&'static str> {
    preset_lib::source(name).ok_or_else(|| {
        value_error(format!(
            "no preset named `{name}`\n  = help: presets: {}",
            preset_lib::names().join(", ")
        ))
    })
}

/// A quantity in SI: `quantity("72 km/h", "speed")` → 20.0. Dimensions: length, speed,
/// frequency, time, mass, stiffness, damping, force, acceleration, angle, …
#[pyfunction]
pub fn quantity_si(text: &str, dimension: &str) -> PyResult<f64> {
    let dim = Dimension::by_name(dimension).ok_or_else(|| {
        let names: Vec<&str> = Dimension::ALL.iter().map(|d| d.name()).collect();
        value_error(format!(
            "dimension: unknown `{dimension}`\n  = help: {}",
            names.join(", ")
        ))
    })?;
    parse_quantity(text, dim).map_err(|e| value_error(format!("{e}")))
}

fn dim_kw(v: Option<&Bound<'_, PyAny>>, default_m: f64, kw: &str) -> PyResult<f64> {
    match v.filter(|v| !v.is_none()) {
        Some(v) => quantity(v, Dimension::Length, kw),
        None => Ok(default_m),
    }
}

/// Comfort of a recording (`jounce comfort FILE`): `signal` is a file name, a 1-D array (one
/// axis), a 2-D array (samples × axes) or a dict `{axis: array}`.
#[pyfunction]
#[pyo3(signature = (signal, fs=None, *, axis=None, axes=None, time=None, weighting=None,
    unit="m/s2", tau=1.0, skip=0.0, exposure=None, posture="seated", spectra=true))]
#[allow(clippy::too_many_arguments)]
pub fn comfort(
    py: Python<'_>,
    signal: &Bound<'_, PyAny>,
    fs: Option<&Bound<'_, PyAny>>,
    axis: Option<&str>,
    axes: Option<Vec<String>>,
    time: Option<&Bound<'_, PyAny>>,
    weighting: Option<&str>,
    unit: &str,
    tau: f64,
    skip: f64,
    exposure: Option<&Bound<'_, PyAny>>,
    posture: &str,
    spectra: bool,
) -> PyResult<Py<PyAny>> {
    let mut place = Place {
        name: "recording",
        ..Place::default()
    };
    let fs = quantity_opt(fs, Dimension::Frequency, "fs")?;
    let mut req = RecordingRequest {
        fs,
        axes: Vec::new(),
        weighting: weighting.map(inputs::weighting).transpose()?,
        unit: unit.parse().map_err(|e| place.err(&e))?,
        tau,
        skip,
        exposure: quantity_opt(exposure, Dimension::Time, "exposure")?,
        posture: posture.parse().map_err(|e| place.err(&e))?,
        spectra,
    };
    if axis.is_some() && axes.is_some() {
        return Err(value_error("axis and axes exclude each other"));
    }
    let mut given_axes = axes.or(axis.map(|a| vec![a.to_string()]));
    // A file: streamed from disk as the CLI reads it.
    let file_name: Option<String> = match signal.cast::<PyString>() {
        Ok(s) => Some(s.to_cow()?.into_owned()),
        Err(_) => {
            let os = py.import("os")?;
            match signal.is_instance(&os.getattr("PathLike")?)? {
                true => Some(os.call_method1("fspath", (signal,))?.extract()?),
                false => None,
            }
        }
    };
    let name_holder;
    let r = if let Some(name) = file_name {
        req.axes = given_axes.unwrap_or_else(|| vec!["z".into()]);
        name_holder = name;
        place.name = &name_holder;
        let f = std::fs::File::open(&name_holder)
            .map_err(|e| value_error(format!("{name_holder}: cannot open: {e}")))?;
        py.detach(|| evaluate_recording(std::io::BufReader::new(f), &req, &mut |_| {}))
    } else {
        let mut columns: Vec<Vec<f64>> = Vec::new();
        if let Ok(d) = signal.cast::<PyDict>() {
            let mut names = Vec::new();
            for (k, v) in d.iter() {
                names.push(k.extract::<String>()?);
                columns.push(vector(&v, "signal")?);
            }
            if given_axes.is_some() {
                return Err(value_error(
                    "axis/axes: a dict signal names its axes by its keys",
                ));
            }
            given_axes = Some(names);
        } else {
            let np = py.import("numpy")?;
            let a = np.call_method1("asarray", (signal, "float64"))?;
            let ndim: usize = a.getattr("ndim")?.extract()?;
            match ndim {
                1 => columns.push(vector(&a, "signal")?),
                2 => {
                    let t = a.getattr("T")?;
                    for c in t.try_iter()? {
                        columns.push(vector(&c?, "signal")?);
                    }
                }
                n => {
                    return Err(value_error(format!(
                        "signal: expected 1 or 2 dimensions (samples × axes), got {n}"
                    )))
                }
            }
        }
        let axes = given_axes.unwrap_or_else(|| match columns.len() {
            1 => vec!["z".into()],
            3 => vec!["x".into(), "y".into(), "z".into()],
            _ => Vec::new(),
        });
        if axes.len() != columns.len() {
            return Err(value_error(format!(
                "axes: {} names for {} signal columns\n  = help: name each column, e.g. axes=[\"x\", \"y\", \"z\"]",
                axes.len(),
                columns.len()
            )));
        }
        if let Some(b) = axes
            .iter()
            .find(|a| a.is_empty() || a.contains([',', ' ', ';', '\t']))
        {
            return Err(value_error(format!(
                "axes: `{b}` is not a column name (no separators or spaces)"
            )));
        }
        if columns.is_empty() {
            return Err(value_error("signal: no samples (an empty dict or array)"));
        }
        req.axes = axes.clone();
        let mut names = axes;
        if let Some(t) = time.filter(|t| !t.is_none()) {
            names.insert(0, "time_s".into());
            columns.insert(0, vector(t, "time")?);
        }
        let n = columns[0].len();
        if let Some(c) = columns.iter().find(|c| c.len() != n) {
            return Err(value_error(format!(
                "signal: columns of {n} and {} samples",
                c.len()
            )));
        }
        let reader = RecordingText::new(&names, columns);
        py.detach(|| evaluate_recording(reader, &req, &mut |_| {}))
    };
    let r = r.map_err(|e| place.err(&e))?;
    plain(py, "Result", "comfort", r)
}

/// A frequency weighting of ISO 2631-1 / ISO 8041 (`jounce weighting NAME`).
#[pyfunction]
#[pyo3(signature = (name, frequencies=None, fs=None))]
pub fn weighting(
    py: Python<'_>,
    name: &str,
    frequencies: Option<&Bound<'_, PyAny>>,
    fs: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let req = WeightingRequest {
        weighting: inputs::weighting(name)?,
        frequencies: frequencies
            .filter(|f| !f.is_none())
            .map(|f| vector(f, "frequencies"))
            .transpose()?,
        fs: quantity_opt(fs, Dimension::Frequency, "fs")?,
    };
    let place = Place {
        name,
        ..Place::default()
    };
    let r = req.run().map_err(|e| place.err(&e))?;
    plain(py, "Result", "weighting", r)
}

/// A synthetic random road of a spectrum (`jounce road synth`).
#[pyfunction]
#[pyo3(signature = (psd, length, *, dx=None, seed=1, tracks="independent", band=(0.011, 2.83),
    method="fft"))]
#[allow(clippy::too_many_arguments)]
pub fn road_synth(
    py: Python<'_>,
    psd: &str,
    length: &Bound<'_, PyAny>,
    dx: Option<&Bound<'_, PyAny>>,
    seed: u64,
    tracks: &str,
    band: (f64, f64),
    method: &str,
) -> PyResult<Py<PyAny>> {
    let req = SynthRequest {
        psd: inputs::road_psd_text(psd)?,
        length: quantity(length, Dimension::Length, "length")?,
        dx: dim_kw(dx, 0.05, "dx")?,
        band,
        seed,
        tracks: inputs::track_model(tracks)?,
        method: method
            .parse()
            .map_err(|e: jounce::road::synth::SynthError| value_error(format!("method: {e}")))?,
    };
    let p = py
        .detach(|| req.run())
        .map_err(|e| Place::default().err(&e))?;
    plain(py, "Profile", "road-synth", p)
}

/// A deterministic road shape (`jounce road shape`): `bump:…`, `sine:…`, `step:…`, …
#[pyfunction]
#[pyo3(signature = (shape, length, *, dx=None))]
pub fn road_shape(
    py: Python<'_>,
    shape: &str,
    length: &Bound<'_, PyAny>,
    dx: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let req = ShapeRequest {
        shape: Shape::parse(shape).map_err(|e| value_error(format!("shape: {e}")))?,
        length: quantity(length, Dimension::Length, "length")?,
        dx: dim_kw(dx, 0.01, "dx")?,
    };
    let p = req.run().map_err(|e| Place::default().err(&e))?;
    plain(py, "Profile", "road-shape", p)
}

fn resample(v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<f64>> {
    quantity_opt(v, Dimension::Length, "resample")
}

fn profile_name(v: &Bound<'_, PyAny>) -> String {
    match v.cast::<PyString>() {
        Ok(s) => s.to_string(),
        Err(_) => "profile".into(),
    }
}

/// Welch PSD of a profile (`jounce road psd`).
#[pyfunction]
#[pyo3(signature = (profile, *, resample=None, segment=None))]
pub fn road_psd(
    py: Python<'_>,
    profile: &Bound<'_, PyAny>,
    resample: Option<&Bound<'_, PyAny>>,
    segment: Option<usize>,
) -> PyResult<Py<PyAny>> {
    let p = inputs::profile(profile, self::resample(resample)?)?;
    let name = profile_name(profile);
    let r = py.detach(|| PsdRequest { segment }.run(&p)).map_err(|e| {
        Place {
            name: &name,
            ..Place::default()
        }
        .err(&e)
    })?;
    plain(py, "Result", "road-psd", r)
}

/// ISO 8608 class of a profile (`jounce road classify`).
#[pyfunction]
#[pyo3(signature = (profile, *, resample=None))]
pub fn road_classify(
    py: Python<'_>,
    profile: &Bound<'_, PyAny>,
    resample: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let p = inputs::profile(profile, self::resample(resample)?)?;
    let name = profile_name(profile);
    let r = py.detach(|| ClassifyRequest.run(&p)).map_err(|e| {
        Place {
            name: &name,
            ..Place::default()
        }
        .err(&e)
    })?;
    plain(py, "Result", "road-classify", r)
}

/// International Roughness Index of a profile (`jounce road iri`), per segment if given.
#[pyfunction]
#[pyo3(signature = (profile, *, segment=None, resample=None))]
pub fn iri(
    py: Python<'_>,
    profile: &Bound<'_, PyAny>,
    segment: Option<&Bound<'_, PyAny>>,
    resample: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let p = inputs::profile(profile, self::resample(resample)?)?;
    let segment = quantity_opt(segment, Dimension::Length, "segment")?;
    let name = profile_name(profile);
    let r = py.detach(|| IriRequest { segment }.run(&p)).map_err(|e| {
        Place {
            name: &name,
            ..Place::default()
        }
        .err(&e)
    })?;
    plain(py, "Result", "road-iri", r)
}

/// The bundled measured profiles (`sample:NAME`), with descriptions.
#[pyfunction]
pub fn samples() -> Vec<(&'static str, &'static str)> {
    jounce::road::samples::names()
        .into_iter()
        .map(|n| (n, jounce::road::samples::description(n).unwrap_or("")))
        .collect()
}
