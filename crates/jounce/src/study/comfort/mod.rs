//! Comfort of a recording (ISO 2631-1, streamed) and of a model on a road (sine sweep or random road vs speed), and the weighting curves.
//!
//! - [`evaluate_recording`]: a [`RecordingRequest`] and the text of a recording (any
//!   [`Read`](std::io::Read)) → [`RecordingComfort`]: per-axis a_w, VDV, MTVV, crest factor; the vector sum,
//!   A(8), Directive 2002/44/EC status, caution zones, comfort reactions, motion-sickness dose and
//!   the one-third-octave band spectrum. Memory does not grow with the recording.
//! - [`ModelComfortRequest::run`]: acceleration channels of a model on a sinusoidal road swept
//!   through speed, or on a random road at each speed → [`ModelComfort`].
//! - [`WeightingRequest::run`]: a weighting's analog curve and optionally its digital filter →
//!   [`WeightingCurve`].

use serde::{Serialize, Serializer};

mod model;
mod recording;
mod weighting;

pub use model::*;
pub use recording::*;
pub use weighting::*;

/// Serialise `(name, value)` pairs as a map (JSON object) in their order.
fn pairs_as_map<S: Serializer, K: Serialize, T: Serialize>(
    v: &[(K, T)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(v.iter().map(|(k, t)| (k, t)))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::model::speed_ranges;
    use super::*;
    use crate::comfort::assessment::a8;
    use crate::comfort::filter::WeightingFilter;
    use crate::comfort::metrics::Accumulator;
    use crate::comfort::weighting::{Weighting, THIRD_OCTAVE_NOMINAL};
    use crate::error::Error;
    use crate::frequency::sweep::sinusoidal_road;
    use crate::frequency::{FrequencyResponse, TrackCoupling};
    use crate::road::RoadPsd;
    use crate::study::table::Tabular;
    use crate::units::STANDARD_GRAVITY;

    /// A recording as CSV text: `time_s` and the axes, `f(axis, t)` per cell.
    fn recording(axes: &[&str], fs: f64, seconds: f64, f: impl Fn(usize, f64) -> f64) -> String {
        let mut s = format!("time_s,{}\n", axes.join(","));
        for i in 0..(seconds * fs) as usize {
            let t = i as f64 / fs;
            s += &format!("{t}");
            for k in 0..axes.len() {
                s += &format!(",{}", f(k, t));
            }
            s.push('\n');
        }
        s
    }

    #[test]
    fn a_channel_named_z_is_judged_as_the_z_axis() {
        // The same samples under `z` and under a channel name (`jounce simulate --out` writes
        // `seat.z.acc [m/s²]`) give the same weighting, vector sum and health guidance.
        let f = |_: usize, t: f64| (2.0 * PI * 4.0 * t).sin();
        let plain = recording(&["z"], 1000.0, 10.0, f);
        let named = plain.replacen("time_s,z", "time_s,seat.z.acc [m/s²]", 1);
        let a = evaluate_recording(plain.as_bytes(), &request(&["z"]), &mut |_| {}).unwrap();
        let b =
            evaluate_recording(named.as_bytes(), &request(&["seat.z.acc"]), &mut |_| {}).unwrap();
        assert_eq!(b.axes[0].weighting, Weighting::Wk);
        assert_eq!(a.axes[0].metrics.a_w, b.axes[0].metrics.a_w);
        // k = 1 for z: the vector sum of one z axis is its a_w.
        assert_eq!(b.vector_sum_health_seated, b.axes[0].metrics.a_w);
        assert_eq!(a.vector_sum_health_seated, b.vector_sum_health_seated);
        assert_eq!(a.health.a8_m_per_s2, b.health.a8_m_per_s2);
        let msdv = |r: &RecordingComfort| r.motion_sickness.as_ref().map(|m| m.msdv_m_per_s1_5);
        assert!(msdv(&a).is_some());
        assert_eq!(msdv(&a), msdv(&b));
    }

    #[test]
    fn comfort_roads_parse_from_their_text_forms() {
        let sine: ComfortRoad = "sine:wavelength=4.5m,amplitude=50mm".parse().unwrap();
        assert_eq!(
            sine,
            ComfortRoad::Sine {
                wavelength: 4.5,
                amplitude: 0.05
            }
        );
        let random: ComfortRoad = "iso8608:C".parse().unwrap();
        assert_eq!(
            random,
            ComfortRoad::Random(RoadPsd::iso8608_class('C').unwrap())
        );
        for bad in ["step:height=1cm,at=1m", "sine:wavelength=4.5m", "iso8608:Q"] {
            match bad.parse::<ComfortRoad>() {
                Err(Error::Invalid { field, .. }) => assert_eq!(field, "road", "{bad}"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }

    fn request(axes: &[&str]) -> RecordingRequest {
        RecordingRequest {
            axes: axes.iter().map(|s| s.to_string()).collect(),
            ..RecordingRequest::default()
        }
    }

    /// `n` rows of a recording `x,y,z` at 1 kHz (three sines; x starts at `0.000000000`).
    fn three_axes(n: usize) -> String {
        let mut text = String::from("x,y,z\n");
        for i in 0..n {
            let t = i as f64 / 1000.0;
            let (x, y, z) = (
                (7.1 * t).sin() * 0.3,
                (3.3 * t).cos() * 0.2,
                (25.0 * t).sin(),
            );
            text += &format!("{x:.9},{y:.6},{z:.9}\n");
        }
        text
    }

    /// The columns of a comma-separated `text` with a header, by `str::parse`.
    fn columns(text: &str) -> Vec<Vec<f64>> {
        let mut cols = Vec::new();
        for line in text.lines().skip(1) {
            let cells = line.split(',');
            cols.resize(cols.len().max(cells.clone().count()), Vec::new());
            for (c, v) in cols.iter_mut().zip(cells) {
                c.push(v.parse::<f64>().unwrap());
            }
        }
        cols
    }

    /// Without the spectra (`spectra: false`) a recording gives the same bits of every metric
    /// and guidance as with them, through the text read in place and through `push`, and no
    /// bands; a sample too large for the filters is still reported with its value (the largest
    /// |sample| then comes from its own pass over the columns, not from the spectra's).
    #[test]
    fn no_spectra_keeps_every_metric() {
        let text = three_axes(40_000);
        let with = RecordingRequest {
            fs: Some(1000.0),
            ..request(&["x", "y", "z"])
        };
        let without = RecordingRequest {
            spectra: false,
            ..with.clone()
        };
        let json = |r: &RecordingComfort| {
            let mut v = serde_json::to_value(r).unwrap();
            let bands = v.as_object_mut().unwrap().remove("third_octave").unwrap();
            (v, bands)
        };
        let a = evaluate_recording_bytes(text.as_bytes(), &with, &mut |_| {}).unwrap();
        let b = evaluate_recording_bytes(text.as_bytes(), &without, &mut |_| {}).unwrap();
        let (ja, bands_a) = json(&a);
        let (jb, bands_b) = json(&b);
        assert_eq!(ja, jb);
        assert_eq!(bands_a.as_object().unwrap().len(), 3);
        assert!(bands_b.as_object().unwrap().is_empty());
        assert!(b.third_octave.is_empty());
        // The same through `push` (the lanes gathered).
        let cols = columns(&text);
        let mut stream = RecordingStream::new(&without, 1000.0).unwrap();
        stream
            .push(&cols.iter().map(|c| &c[..]).collect::<Vec<_>>())
            .unwrap();
        assert_eq!(json(&stream.finish().unwrap()).0, jb);
        // A sample the filters cannot hold: the message gives its value.
        let huge = text.replacen("x,y,z\n0.000000000,", "x,y,z\n-3e305,", 1);
        assert_ne!(huge, text);
        for req in [&with, &without] {
            let e = evaluate_recording_bytes(huge.as_bytes(), req, &mut |_| {}).unwrap_err();
            let help = e.help().unwrap_or_default();
            assert!(help.contains("largest |a| = 3e305"), "{e}: {help}");
        }
    }

    /// The text read in place (`evaluate_recording_bytes`: chunks cut from the whole text, the
    /// rows' spectra and filters taken straight from the parsed block) gives the bits of the
    /// same columns parsed by `str::parse` and pushed through `RecordingStream::push` (the
    /// lanes gathered first), and of the `Read` path; progress reports rising offsets at row
    /// ends, all inside the text. Several chunks, a unit (g) that scales, a last line without
    /// `\n`.
    #[test]
    fn bytes_in_place_equal_the_pushed_columns() {
        let n = 150_000;
        let mut text = three_axes(n);
        text.pop();
        let req = RecordingRequest {
            fs: Some(1000.0),
            unit: AccelerationUnit::G,
            ..request(&["x", "y", "z"])
        };
        let mut offsets = Vec::new();
        let bytes =
            evaluate_recording_bytes(text.as_bytes(), &req, &mut |b| offsets.push(b)).unwrap();
        let read = evaluate_recording(text.as_bytes(), &req, &mut |_| {}).unwrap();
        let cols = columns(&text);
        let mut stream = RecordingStream::new(&req, 1000.0).unwrap();
        for k in (0..n).step_by(10_007) {
            let end = (k + 10_007).min(n);
            let block: Vec<&[f64]> = cols.iter().map(|c| &c[k..end]).collect();
            stream.push(&block).unwrap();
        }
        let pushed = stream.finish().unwrap();
        let json = |r: &RecordingComfort| serde_json::to_string(r).unwrap();
        assert_eq!(bytes.samples, n);
        assert!(bytes.third_octave.iter().all(|(_, b)| b.is_some()));
        assert_eq!(json(&bytes), json(&pushed));
        assert_eq!(json(&bytes), json(&read));
        assert!(offsets.len() >= 2, "{offsets:?}");
        assert!(offsets.windows(2).all(|w| w[0] < w[1]), "{offsets:?}");
        assert!(offsets
            .iter()
            .all(|&b| b as usize == text.len() || text.as_bytes()[b as usize - 1] == b'\n'));
        // One column: a chunk cut inside a line would read as two rows (`0.12`, `3456789`).
        let one: String = (0..300_000)
            .map(|i| format!("{:.9}\n", (i as f64 * 0.01).sin()))
            .collect();
        let req = RecordingRequest {
            fs: Some(1000.0),
            ..request(&["z"])
        };
        let bytes = evaluate_recording_bytes(one.as_bytes(), &req, &mut |_| {}).unwrap();
        let read = evaluate_recording(one.as_bytes(), &req, &mut |_| {}).unwrap();
        assert_eq!(bytes.samples, 300_000);
        assert_eq!(json(&bytes), json(&read));
    }

    #[test]
    fn a_pure_sine_gives_its_weighted_rms() {
        // A 4 Hz sine of amplitude 0.8 on z, 6.3 Hz of 0.5 on x, 1 kHz, 10 s settling skipped:
        // a_w = A/√2·|W(f)| with W the analog weighting (the digital one is within 0.2 %).
        let csv = recording(&["x", "z"], 1000.0, 40.0, |k, t| {
            [
                0.5 * (2.0 * PI * 6.3 * t).sin(),
                0.8 * (2.0 * PI * 4.0 * t).sin(),
            ][k]
        });
        let req = RecordingRequest {
            skip: 10.0,
            ..request(&["x", "z"])
        };
        let mut calls = 0;
        let r = evaluate_recording(csv.as_bytes(), &req, &mut |_| calls += 1).unwrap();
        assert_eq!(r.samples, 40_000);
        assert_eq!(calls, 0, "progress only every 65,536 rows");
        assert!((r.fs_hz - 1000.0).abs() < 1e-6);
        let x = &r.axes[0];
        let z = &r.axes[1];
        assert_eq!((x.weighting, z.weighting), (Weighting::Wd, Weighting::Wk));
        let want_z = 0.8 / 2f64.sqrt() * Weighting::Wk.magnitude(4.0);
        let want_x = 0.5 / 2f64.sqrt() * Weighting::Wd.magnitude(6.3);
        assert!(
            (z.metrics.a_w / want_z - 1.0).abs() < 2e-3,
            "{}",
            z.metrics.a_w
        );
        assert!(
            (x.metrics.a_w / want_x - 1.0).abs() < 2e-3,
            "{}",
            x.metrics.a_w
        );
        // Seated health sum with k = 1.4 on x; the dominant axis is the larger k·a_w.
        let vs = ((1.4 * x.metrics.a_w).powi(2) + z.metrics.a_w.powi(2)).sqrt();
        assert!((r.vector_sum_health_seated - vs).abs() < 1e-12);
        let dom = if 1.4 * x.metrics.a_w > z.metrics.a_w {
            "x"
        } else {
            "z"
        };
        assert_eq!(r.dominant_axis.axis, dom);
        // The 4 Hz band of z carries the sine: RMS A/√2.
        let bands = r.third_octave[1].1.as_ref().unwrap();
        let b4 = bands
            .iter()
            .find(|b| (b.centre_hz - 3.981).abs() < 1e-3)
            .unwrap();
        assert!(
            (b4.rms / (0.8 / 2f64.sqrt()) - 1.0).abs() < 0.02,
            "{}",
            b4.rms
        );
        assert!(r.motion_sickness.is_some());
    }

    #[test]
    fn streamed_equals_the_lower_level_accumulators() {
        // The study equals the accumulators it wraps fed the whole array at once.
        let fs = 500.0;
        let sig = |k: usize, t: f64| {
            [
                (2.0 * PI * 1.3 * t).sin() + 0.3 * (2.0 * PI * 9.0 * t).cos(),
                (2.0 * PI * 2.0 * t).sin(),
            ][k]
        };
        let csv = recording(&["z", "roll"], fs, 20.0, sig);
        let req = RecordingRequest {
            tau: 0.5,
            skip: 1.0,
            unit: AccelerationUnit::G,
            exposure: Some(7200.0),
            ..request(&["z", "roll"])
        };
        let r = evaluate_recording(csv.as_bytes(), &req, &mut |_| {}).unwrap();
        // Rotations get We (ISO 2631-1 Table 1 via Weighting::for_axis).
        assert_eq!(r.axes[1].weighting, Weighting::We);
        let n = (20.0 * fs) as usize;
        for (k, w) in [(0, Weighting::Wk), (1, Weighting::We)] {
            let mut acc = Accumulator::new(WeightingFilter::new(w, fs).unwrap(), 0.5, 1.0);
            // The same text the CSV holds, scaled from g.
            for i in 0..n {
                let t = i as f64 / fs;
                let v: f64 = format!("{}", sig(k, t)).parse().unwrap();
                acc.push(v * STANDARD_GRAVITY);
            }
            let m = acc.finish();
            let got = &r.axes[k].metrics;
            assert_eq!(
                (got.a_w, got.vdv, got.mtvv, got.peak),
                (m.a_w, m.vdv, m.mtvv, m.peak)
            );
        }
        assert!((r.health.exposure_hours - 2.0).abs() < 1e-15);
        assert_eq!(r.health.a8_m_per_s2, a8(r.dominant_axis.value, 2.0));
        // 20 s is longer than one 16 s segment: bands for both axes.
        assert!(r.third_octave.iter().all(|(_, b)| b.is_some()));
    }

    #[test]
    fn recording_errors_name_fields_and_lines() {
        let run = |text: &str, req: &RecordingRequest| {
            evaluate_recording(text.as_bytes(), req, &mut |_| {}).unwrap_err()
        };
        let z = request(&["z"]);
        let e = run("z\n1\n2\n", &z);
        assert_eq!(e.to_string(), "no sample rate");
        assert!(e.help().unwrap().contains("`fs`"));
        let e = run("time_s,z\n0,1\n0.001,2\n0.002,1\n0.0035,3\n", &z);
        assert!(
            e.to_string().starts_with("line 5: uneven time column"),
            "{e}"
        );
        let e = run("time_s,z\n0,1\n0,2\n", &z);
        assert_eq!(e.to_string(), "line 3: time does not increase");
        let e = run("time_s,z\n0,1\n", &z);
        assert_eq!(e.to_string(), "fewer than two samples");
        let e = run("time_s,z\n0,1\n", &request(&["x", "z"]));
        assert_eq!(e.to_string(), "no column `x` for axis x");
        let bad_tau = RecordingRequest {
            tau: 0.0,
            ..z.clone()
        };
        assert!(matches!(run("z\n1\n", &bad_tau), Error::Invalid { field, .. } if field == "tau"));
        let low = RecordingRequest {
            fs: Some(100.0),
            ..z.clone()
        };
        assert!(run("z\n1\n", &low).to_string().contains("too low for wk"));
        assert_eq!(
            run("z\n", &RecordingRequest { fs: Some(1e3), ..z }).to_string(),
            "the recording has no data rows"
        );
        assert!("kg".parse::<AccelerationUnit>().is_err());
        assert_eq!(
            "g".parse::<AccelerationUnit>().unwrap().to_si(),
            STANDARD_GRAVITY
        );
        assert!("standing".parse::<Posture>().is_err());
    }

    #[test]
    fn json_keeps_the_field_names() {
        let csv = recording(&["z"], 1000.0, 2.0, |_, t| (2.0 * PI * 4.0 * t).sin());
        let r = evaluate_recording(csv.as_bytes(), &request(&["z"]), &mut |_| {}).unwrap();
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["axes"]["z"]["weighting"], "wk");
        assert_eq!(
            v["axes"]["z"]["a_w"],
            serde_json::json!(r.axes[0].metrics.a_w)
        );
        assert!(v["third_octave"]["z"].is_null());
        assert_eq!(v["health"]["directive_2002_44_a8"], "below-action");
        assert_eq!(v["units"]["vdv"], "m/s^1.75");
        let tables = r.tables();
        let t = &tables[0];
        assert_eq!(t.n_rows(), 1);
        // A z recording is judged against the vertical boundaries: 0.315 m/s² at 8 h, 4–8 Hz.
        let fdp = &tables[2];
        let i8 = (0..20).find(|&i| (fdp.columns[0].reals().unwrap()[i] - 6.31).abs() < 0.01);
        assert_eq!(
            fdp.column("fdp_8_h").unwrap().reals().unwrap()[i8.unwrap()],
            0.315
        );
        assert_eq!(
            t.column("a_w_m_per_s2").unwrap().reals().unwrap()[0],
            r.axes[0].metrics.a_w
        );
    }

    #[test]
    fn speed_texts() {
        assert_eq!(parse_speeds("36km/h", 200).unwrap(), vec![10.0]);
        let v = parse_speeds("0 m/s..10 m/s", 5).unwrap();
        assert_eq!(v, vec![0.0, 2.5, 5.0, 7.5, 10.0]);
        for bad in ["0km/h", "10m/s..5m/s", "1kg"] {
            let e = parse_speeds(bad, 5).unwrap_err();
            assert!(
                matches!(e, Error::Invalid { ref field, .. } if field == "speeds"),
                "{e}"
            );
        }
        assert!(parse_speeds("1m/s..2m/s", 1).is_err());
    }

    #[test]
    fn speed_ranges_join_consecutive_speeds() {
        let v: Vec<f64> = (1..=6).map(|i| i as f64 * 10.0 / 3.6).collect();
        let r = speed_ranges(&v, |i| i != 2);
        assert_eq!(r, ["10–20 km/h", "40–60 km/h"]);
        assert!(speed_ranges(&v, |_| false).is_empty());
    }

    #[test]
    fn model_comfort_equals_the_sweep_it_wraps() {
        let model = crate::model::presets::load("quarter-car").unwrap().unwrap();
        let speeds: Vec<f64> = (1..=20).map(|i| i as f64 * 2.5).collect();
        let req = ModelComfortRequest {
            channels: vec!["body.z.acc".into()],
            road: ComfortRoad::Sine {
                wavelength: 5.0,
                amplitude: 0.01,
            },
            speeds: speeds.clone(),
            weighting: None,
        };
        let r = req.run(&model).unwrap();
        let ChannelComfort::Sine(s) = &r.channels[0].1 else {
            panic!("a sine road gives a sine result")
        };
        assert_eq!(s.weighting, Weighting::Wk);
        let frf = FrequencyResponse::new(&model).unwrap();
        let ch = model.channel("body.z.acc").unwrap();
        let sw = sinusoidal_road(&frf, 5.0, 0.01, &speeds, TrackCoupling::InPhase, &[ch]).unwrap();
        for (p, (f, a)) in s
            .points
            .iter()
            .zip(sw.frequency_hz.iter().zip(&sw.outputs[0].amplitude))
        {
            assert!((p.frequency_hz - f).abs() < 1e-12);
            assert!((p.a_w - a / 2f64.sqrt() * Weighting::Wk.magnitude(*f)).abs() <= 1e-12 * a);
        }
        let bad = ModelComfortRequest {
            channels: vec!["body.z".into()],
            ..req
        };
        let e = bad.run(&model).unwrap_err();
        assert!(e.to_string().contains("acceleration channel"), "{e}");
    }

    #[test]
    fn weighting_curve_is_the_weighting() {
        let r = WeightingRequest {
            weighting: Weighting::Wd,
            frequencies: Some(vec![1.0, 2.0, 8.0]),
            fs: Some(1000.0),
        }
        .run()
        .unwrap();
        for (f, m) in r.frequency_hz.iter().zip(&r.magnitude) {
            assert_eq!(*m, Weighting::Wd.magnitude(*f));
        }
        let d = r.digital.as_ref().unwrap();
        assert_eq!(d.sos[0][3], 1.0);
        let filt = WeightingFilter::new(Weighting::Wd, 1000.0).unwrap();
        assert_eq!(d.magnitude[1], filt.response(2.0).norm());
        let all = WeightingRequest {
            weighting: Weighting::Wk,
            frequencies: None,
            fs: None,
        }
        .run()
        .unwrap();
        assert_eq!(all.frequency_hz.len(), THIRD_OCTAVE_NOMINAL.len());
        let e = WeightingRequest {
            weighting: Weighting::Wk,
            frequencies: Some(vec![-2.0]),
            fs: None,
        }
        .run()
        .unwrap_err();
        assert!(matches!(e, Error::Invalid { ref field, .. } if field == "frequencies"));
    }
}
