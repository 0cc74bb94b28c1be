//! One function per subcommand: run the library, format the result.

use std::path::Path;

use jounce::modal::corners::{corner_estimates, CornerEstimate};
use jounce::modal::{modes as modal_modes, ModalResult, ModeKind};
use jounce::model::state_space::StateSpace;
use jounce::model::{mat_rows, presets, Model};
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

pub fn bench(workload: &str, points: usize, repeat: usize, method: &str) -> Result<(), CliError> {
    use jounce::frequency::{
        Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
    };
    match workload {
        "w1" => {}
        "welch" | "random" => return bench_roads(workload, points, repeat),
        "w5" => return bench_w5(points),
        "w2" | "w3" => return crate::bench_time::run(workload, repeat, method),
        _ => {
            return Err(CliError::new(format!(
                "error: unknown workload `{workload}`\n  = help: workloads: w1, w2, w3, welch, random, w5"
            )))
        }
    }
    let method = match method {
        "modal" => Method::Modal,
        "direct" => Method::Direct,
        m => {
            return Err(CliError::new(format!(
                "error: unknown method `{m}`; use modal or direct"
            )))
        }
    };
    let model = bench_model()?;
    let chans: Vec<_> = model
        .dof_names()
        .iter()
        .map(|d| model.channel(d).expect("dof channel"))
        .collect();
    let f = FrequencyGrid::Log {
        from: 0.1,
        to: 30.0,
        points,
    }
    .frequencies()
    .map_err(|e| CliError::new(format!("error: {e}")))?;
    let exc = Excitation::Road {
        speed: RoadSpeed::Wavelength(4.5),
        tracks: TrackCoupling::InPhase,
    };
    // "cold": a fresh result each call (as the numpy peers do); "warm": the design-study path,
    // re-using the result buffers across calls (`response_into`).
    let mut reused = None;
    let mut run = |warm: bool| -> Result<f64, CliError> {
        let t = std::time::Instant::now();
        // Setup (eigen-decomposition) is part of the work, as it is for the peers.
        let frf = FrequencyResponse::new(&model).map_err(|e| CliError::new(e.to_string()))?;
        if warm {
            let r = reused.get_or_insert_with(|| {
                frf.response(&exc, &chans, &f, method)
                    .expect("valid workload")
            });
            frf.response_into(&exc, &chans, &f, method, r)
                .map_err(|e| CliError::new(e.to_string()))?;
        } else {
            let r = frf
                .response(&exc, &chans, &f, method)
                .map_err(|e| CliError::new(e.to_string()))?;
            std::hint::black_box(&r);
        }
        Ok(t.elapsed().as_secs_f64())
    };
    // The first call of the process also pays the thread pool's start and the page faults of
    // fresh memory (later calls reuse freed memory: see `tune_allocator` in main.rs).
    let first_call_s = run(false)?;
    let mut stats = |warm: bool| -> Result<(f64, f64), CliError> {
        run(warm)?;
        let mut times = (0..repeat.max(1))
            .map(|_| run(warm))
            .collect::<Result<Vec<_>, _>>()?;
        times.sort_by(f64::total_cmp);
        Ok((times[0], times[times.len() / 2]))
    };
    let (min_s, median_s) = stats(false)?;
    let (warm_min_s, warm_median_s) = stats(true)?;
    let text = json_string(&json!({
        "workload": workload,
        "points": points,
        "outputs": chans.len(),
        "method": method,
        "repeat": repeat.max(1),
        "min_s": min_s,
        "median_s": median_s,
        "first_call_s": first_call_s,
        "reused_buffers_min_s": warm_min_s,
        "reused_buffers_median_s": warm_median_s,
        "threads": rayon_threads(),
    }))?;
    write_output(None, &text, None)
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Time `f` (after one warm-up): (min, median) seconds.
pub(crate) fn time_it(repeat: usize, mut f: impl FnMut()) -> (f64, f64) {
    f();
    let mut t: Vec<f64> = (0..repeat.max(1))
        .map(|_| {
            let s = std::time::Instant::now();
            f();
            s.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (t[0], t[t.len() / 2])
}

/// Road workloads of BENCHMARKS.md: `welch` (PSD of a synthesized class-C profile, `points`
/// samples at 0.01 m, 4096-sample Hann segments, 50 % overlap, linear detrend) and `random`
/// (full-car-10dof on ISO 8608 C at 80 km/h, independent tracks, RMS of the 10 DOF accelerations
/// on `points` log-spaced frequencies 0.05–100 Hz).
fn bench_roads(workload: &str, points: usize, repeat: usize) -> Result<(), CliError> {
    use jounce::frequency::{FrequencyGrid, FrequencyResponse};
    use jounce::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
    use jounce::road::RoadPsd;
    use jounce::spectral::random::{random_response, RandomRoad};
    use jounce::spectral::welch::{welch, Detrend};
    let err = |e: String| CliError::new(format!("error: {e}"));
    let psd = RoadPsd::iso8608_class('C').expect("class C");
    let (min_s, median_s) = if workload == "welch" {
        let spec = SynthSpec {
            length: (points.max(2) - 1) as f64 * 0.01,
            dx: 0.01,
            band: (0.011, 2.83),
            seed: 1,
            tracks: TrackModel::Identical,
            method: SynthMethod::InverseFft,
        };
        let p = synthesize(&psd, &spec).map_err(|e| err(e.to_string()))?;
        let z = p.left;
        time_it(repeat, || {
            std::hint::black_box(welch(&z, 100.0, 4096, Detrend::Linear).expect("valid"));
        })
    } else {
        let model = bench_model()?;
        let chans: Vec<_> = model
            .dof_names()
            .iter()
            .map(|d| model.channel(&format!("{d}.acc")).expect("acc"))
            .collect();
        let f = FrequencyGrid::Log {
            from: 0.05,
            to: 100.0,
            points,
        }
        .frequencies()
        .map_err(|e| err(e.to_string()))?;
        let road = RandomRoad {
            psd,
            speed: 80.0 / 3.6,
            tracks: TrackModel::Independent,
        };
        time_it(repeat, || {
            let frf = FrequencyResponse::new(&model).expect("valid");
            std::hint::black_box(random_response(&frf, &road, &chans, &f).expect("valid"));
        })
    };
    let text = json_string(&json!({
        "workload": workload,
        "points": points,
        "repeat": repeat.max(1),
        "min_s": min_s,
        "median_s": median_s,
    }))?;
    write_output(None, &text, None)
}

/// The W5 signal: a sum of sines plus uniform noise, generated on the fly (no storage).
pub fn w5_sample(axis: usize, i: usize, fs: f64, noise: &mut u64) -> f64 {
    let t = i as f64 / fs;
    // xorshift64: cheap, deterministic noise in [−0.5, 0.5).
    *noise ^= *noise << 13;
    *noise ^= *noise >> 7;
    *noise ^= *noise << 17;
    let u = (*noise >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let tau = 2.0 * std::f64::consts::PI;
    let (a1, f1, a2, f2) = [
        (0.3, 1.1, 0.2, 6.3),
        (0.25, 0.8, 0.15, 5.0),
        (0.8, 4.0, 0.4, 12.5),
    ][axis];
    a1 * (tau * f1 * t).sin() + a2 * (tau * f2 * t).sin() + 0.2 * u
}

/// Workload W5: 3 axes × `points` samples (default 8 h at 1 kHz = 28.8 M when `points` is the
/// w1 default), Wd on x, y and Wk on z, a_w, VDV, MTVV (1 s), crest factor; prints time and peak
/// memory.
fn bench_w5(points: usize) -> Result<(), CliError> {
    use jounce::comfort::filter::WeightingFilter;
    use jounce::comfort::metrics::Accumulator;
    use jounce::comfort::weighting::Weighting;
    let fs = 1000.0;
    let n = if points == 100_000 {
        8 * 3600 * 1000
    } else {
        points
    };
    let ws = [Weighting::Wd, Weighting::Wd, Weighting::Wk];
    let t = std::time::Instant::now();
    let mut accs: Vec<Accumulator> = ws
        .iter()
        .map(|w| {
            Accumulator::new(
                WeightingFilter::new(*w, fs).expect("1 kHz is enough"),
                1.0,
                0.0,
            )
        })
        .collect();
    let mut noise = [
        0x9E37_79B9_7F4A_7C15u64,
        0xD1B5_4A32_D192_ED03,
        0x8CB9_2BA7_2F3D_8DD7,
    ];
    for i in 0..n {
        for (k, acc) in accs.iter_mut().enumerate() {
            acc.push(w5_sample(k, i, fs, &mut noise[k]));
        }
    }
    let metrics: Vec<_> = accs.iter().map(|a| a.finish()).collect();
    let secs = t.elapsed().as_secs_f64();
    let rss = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<u64>().ok())
            })
        });
    let text = json_string(&json!({
        "workload": "w5",
        "samples_per_axis": n,
        "seconds": secs,
        "peak_rss_kib": rss,
        "a_w": metrics.iter().map(|m| m.a_w).collect::<Vec<_>>(),
        "vdv": metrics.iter().map(|m| m.vdv).collect::<Vec<_>>(),
        "mtvv": metrics.iter().map(|m| m.mtvv).collect::<Vec<_>>(),
        "crest_factor": metrics.iter().map(|m| m.crest_factor).collect::<Vec<_>>(),
    }))?;
    write_output(None, &text, None)
}

/// The model of the W1/R2 workloads.
fn bench_model() -> Result<Model, CliError> {
    presets::load("full-car-10dof")
        .expect("the full-car-10dof preset is built in")
        .map_err(|e| CliError::new(e.message))
}
