//! Frequency-domain workloads of BENCHMARKS.md: W1 (frequency response) and the road workloads
//! `welch` and `random`.

use jounce::frequency::{
    Excitation, FrequencyGrid, FrequencyResponse, Method, RoadSpeed, TrackCoupling,
};
use jounce::road::synth::{synthesize, SynthMethod, SynthSpec, TrackModel};
use jounce::road::RoadPsd;
use jounce::spectral::random::{random_response, RandomRoad};
use jounce::spectral::welch::{welch, Detrend};
use serde_json::json;

use crate::{preset, print_json, time_it};

/// The model of the W1/R2 workloads.
const MODEL: &str = "full-car-10dof";

/// Threads the machine offers (rayon's default pool size).
fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// W1: all DOFs of full-car-10dof on a 4.5 m sinusoidal road swept through speed, `points`
/// log-spaced frequencies 0.1–30 Hz; timed with fresh and with re-used result buffers.
pub fn w1(points: usize, repeat: usize, method: &str) -> Result<(), String> {
    let method = match method {
        "modal" => Method::Modal,
        "direct" => Method::Direct,
        m => return Err(format!("error: unknown method `{m}`; use modal or direct")),
    };
    let model = preset(MODEL)?;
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
    .map_err(|e| format!("error: {e}"))?;
    let exc = Excitation::Road {
        speed: RoadSpeed::Wavelength(4.5),
        tracks: TrackCoupling::InPhase,
    };
    // "cold": a fresh result each call (as the numpy peers do); "warm": the design-study path,
    // re-using the result buffers across calls (`response_into`).
    let mut reused = None;
    let mut run = |warm: bool| -> Result<f64, String> {
        let t = std::time::Instant::now();
        // Setup (eigen-decomposition) is part of the work, as it is for the peers.
        let frf = FrequencyResponse::new(&model).map_err(|e| e.to_string())?;
        if warm {
            let r = reused.get_or_insert_with(|| {
                frf.response(&exc, &chans, &f, method)
                    .expect("valid workload")
            });
            frf.response_into(&exc, &chans, &f, method, r)
                .map_err(|e| e.to_string())?;
        } else {
            let r = frf
                .response(&exc, &chans, &f, method)
                .map_err(|e| e.to_string())?;
            std::hint::black_box(&r);
        }
        Ok(t.elapsed().as_secs_f64())
    };
    // The first call of the process also pays the thread pool's start and the page faults of
    // fresh memory (later calls reuse freed memory: see `tune_allocator` in main.rs).
    let first_call_s = run(false)?;
    let mut stats = |warm: bool| -> Result<(f64, f64), String> {
        run(warm)?;
        let mut times = (0..repeat.max(1))
            .map(|_| run(warm))
            .collect::<Result<Vec<_>, _>>()?;
        times.sort_by(f64::total_cmp);
        Ok((times[0], times[times.len() / 2]))
    };
    let (min_s, median_s) = stats(false)?;
    let (warm_min_s, warm_median_s) = stats(true)?;
    print_json(&json!({
        "workload": "w1",
        "points": points,
        "outputs": chans.len(),
        "method": method,
        "repeat": repeat.max(1),
        "min_s": min_s,
        "median_s": median_s,
        "first_call_s": first_call_s,
        "reused_buffers_min_s": warm_min_s,
        "reused_buffers_median_s": warm_median_s,
        "threads": threads(),
    }))
}

/// Road workloads: `welch` (PSD of a synthesized class-C profile, `points` samples at 0.01 m,
/// 4096-sample Hann segments, 50 % overlap, linear detrend) and `random` (full-car-10dof on
/// ISO 8608 C at 80 km/h, independent tracks, RMS of the 10 DOF accelerations on `points`
/// log-spaced frequencies 0.05–100 Hz).
pub fn roads(workload: &str, points: usize, repeat: usize) -> Result<(), String> {
    let err = |e: String| format!("error: {e}");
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
        let model = preset(MODEL)?;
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
    print_json(&json!({
        "workload": workload,
        "points": points,
        "repeat": repeat.max(1),
        "min_s": min_s,
        "median_s": median_s,
    }))
}
