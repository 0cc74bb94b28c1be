//! On-board sources in the time domain: the steady state of a simulation with the sources
//! running equals the order tracking, and its ISO 2631 comfort equals the weighted RMS of the
//! tracked harmonics.

use std::f64::consts::PI;

use jounce::comfort::weighting::Weighting;
use jounce::frequency::c64;
use jounce::model::presets;
use jounce::study::excite::ExciteRequest;
use jounce::study::frf::Form;
use jounce::study::simulate::{ComfortOptions, SimulateRequest};

/// Least-squares fit of `x(t) ≈ c + Σ Re(X_k·e^{iω_k t})` over the samples with `t ≥ from`;
/// the complex amplitudes X_k.
fn fit(t: &[f64], x: &[f64], freqs: &[f64], from: f64) -> Vec<c64> {
    let n = 1 + 2 * freqs.len();
    let basis = |ti: f64| -> Vec<f64> {
        let mut b = vec![1.0];
        for f in freqs {
            let w = 2.0 * PI * f * ti;
            b.push(w.cos());
            b.push(-w.sin());
        }
        b
    };
    let mut a = vec![vec![0.0; n + 1]; n];
    for (ti, xi) in t.iter().zip(x) {
        if *ti < from {
            continue;
        }
        let b = basis(*ti);
        for r in 0..n {
            for c in 0..n {
                a[r][c] += b[r] * b[c];
            }
            a[r][n] += b[r] * xi;
        }
    }
    // Gauss–Jordan on the normal equations (well conditioned: the basis is nearly orthogonal).
    for i in 0..n {
        let p = (i..n)
            .max_by(|&r, &s| a[r][i].abs().total_cmp(&a[s][i].abs()))
            .unwrap();
        a.swap(i, p);
        let pivot = a[i].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != i {
                let f = row[i] / pivot[i];
                for (x, p) in row.iter_mut().zip(&pivot).skip(i) {
                    *x -= f * p;
                }
            }
        }
    }
    let sol: Vec<f64> = (0..n).map(|i| a[i][n] / a[i][i]).collect();
    (0..freqs.len())
        .map(|k| c64::new(sol[1 + 2 * k], sol[2 + 2 * k]))
        .collect()
}

#[test]
fn steady_state_of_the_simulation_equals_the_order_tracking() {
    let m = presets::load("quarter-car").unwrap().unwrap();
    let v = 20.0;
    // Imbalance (order 1), tire force variation (orders 1 and 2, another phase): the two first
    // orders add as phasors at the wheel frequency.
    let req = ExciteRequest {
        sources: vec![
            "imbalance:wheel=wheel,me=300g·cm".parse().unwrap(),
            "tire:corner=wheel,orders=1..2,radial=60N/40N,phase=50deg"
                .parse()
                .unwrap(),
        ],
        speed_from: v,
        speed_to: v,
        speeds: 1,
        outputs: vec!["body.z".into(), "wheel.z".into()],
        ..ExciteRequest::default()
    };
    let tracked = req.run(&m).unwrap();
    assert_eq!(tracked.orders.len(), 3);
    let fw = tracked.orders[0].frequency_hz[0];
    assert!((fw - v / (2.0 * PI * 0.3)).abs() < 1e-12);
    // Expected per output: the phasor sum at f_w (imbalance + tire ×1) and the tire ×2.
    let phasor = |t: usize, o: usize| {
        let c = &tracked.orders[t].outputs[o];
        c64::new(c.re[0], c.im[0])
    };
    let mut sim = SimulateRequest::new(8.0);
    sim.outputs = vec!["body.z".into(), "wheel.z".into()];
    let run = req.simulate(&m, v, 0.0, &sim, &mut |_| {}).unwrap();
    let rec = &run.record;
    for o in 0..2 {
        let want = [phasor(0, o) + phasor(1, o), phasor(2, o)];
        // The body mode (1.1 Hz, ζ ≈ 0.3) has decayed by e^{−2·5} after 5 s.
        let got = fit(&rec.time, &rec.values[o], &[fw, 2.0 * fw], 5.0);
        for k in 0..2 {
            let err = (got[k] - want[k]).norm() / want[k].norm();
            assert!(
                err < 0.005,
                "output {o}, harmonic {}: {} vs {} (error {err})",
                k + 1,
                got[k],
                want[k]
            );
        }
    }
}

#[test]
fn comfort_of_the_simulated_body_equals_the_weighted_tracked_harmonics() {
    let m = presets::load("quarter-car").unwrap().unwrap();
    let v = 25.0;
    let req = ExciteRequest {
        sources: vec!["tire:corner=wheel,orders=1..2,radial=100N/70N"
            .parse()
            .unwrap()],
        speed_from: v,
        speed_to: v,
        speeds: 1,
        outputs: vec!["body.z".into()],
        form: Form::Acceleration,
        ..ExciteRequest::default()
    };
    let tracked = req.run(&m).unwrap();
    let mut sim = SimulateRequest::new(12.0);
    sim.outputs = vec!["body.z.acc".into()];
    sim.comfort = Some(ComfortOptions {
        weighting: None,
        skip: 4.0,
    });
    let run = req.simulate(&m, v, 0.0, &sim, &mut |_| {}).unwrap();
    assert_eq!(run.comfort.len(), 1);
    assert_eq!(run.comfort[0].weighting, Weighting::Wk);
    // a_w of a sum of sines: √(Σ (|W(f_k)|·A_k)²/2) with the tracked acceleration amplitudes.
    let want = tracked
        .orders
        .iter()
        .map(|t| {
            let a = t.outputs[0].magnitude[0];
            (Weighting::Wk.magnitude(t.frequency_hz[0]) * a).powi(2) / 2.0
        })
        .sum::<f64>()
        .sqrt();
    let a_w = run.comfort[0].metrics.a_w;
    // The digital weighting filter at 1 kHz follows |W(f)| within about 1 % below 20 Hz.
    assert!((a_w / want - 1.0).abs() < 0.01, "{a_w} vs {want}");
}

#[test]
fn forces_at_reproduce_the_phasor_as_a_cosine() {
    let m = presets::load("quarter-car").unwrap().unwrap();
    let req = ExciteRequest {
        sources: vec!["tire:corner=wheel,orders=1,radial=100N,phase=120deg"
            .parse()
            .unwrap()],
        ..ExciteRequest::default()
    };
    let f = req.forces_at(&m, 20.0, 0.0).unwrap();
    assert_eq!(f.len(), 1);
    let fw = 20.0 / (2.0 * PI * 0.3);
    for t in [0.0, 0.013, 0.5, 1.77] {
        let want = 100.0 * (2.0 * PI * fw * t + 120f64.to_radians()).cos();
        assert!((f[0].pulse.force(t) - want).abs() < 1e-9, "{t}");
    }
    assert!(req.forces_at(&m, -1.0, 0.0).is_err());
}
