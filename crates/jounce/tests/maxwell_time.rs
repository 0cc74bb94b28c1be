//! Maxwell elements in the time domain (issue 19): the integrators carry each element's internal
//! state (its spring's compression `s`, ṡ = δ̇ − (k/c)·s). Checked against independent results:
//! the steady state of a road sine against the frequency response (direct method, itself
//! checked against the closed-form series stiffness in `series_elements.rs`), and a free
//! response against the eigen-decomposition of the 5×5 state matrix written by hand here.

#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Mat};
use jounce::frequency::{
    Excitation, FrequencyResponse, Method as FrfMethod, RoadSpeed, TrackCoupling,
};
use jounce::road::shapes::Shape;
use jounce::time::inputs::{Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimResult, SimSpec};
use jounce::Model;

const MAXWELL_QC: &str = include_str!("../../../examples/quarter-car-maxwell.toml");

// The example's numbers, written out.
const MB: f64 = 454.5;
const MW: f64 = 45.45;
const KT: f64 = 176e3;
const KS: f64 = 22e3;
const KM: f64 = 200e3;
const CM: f64 = 1897.2717253993956;

fn model() -> Model {
    Model::from_toml(MAXWELL_QC).unwrap_or_else(|e| panic!("{}", e.render("model", MAXWELL_QC)))
}

fn spec(method: Method, dt: f64, output_dt: f64, duration: f64, outputs: &[&str]) -> SimSpec {
    SimSpec {
        duration,
        dt,
        output_dt,
        method,
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        initial: None,
        settling_band: 0.02,
    }
}

fn run(m: &Model, inputs: &Inputs, s: &SimSpec) -> SimResult {
    simulate(m, inputs, s, &mut |_| {}).unwrap_or_else(|e| panic!("{}: {e}", s.method.name()))
}

/// The phasor `(2/N)·Σ y·e^{−jωt}` over the samples with `t ≥ from` (a whole number of periods).
fn phasor(r: &SimResult, c: usize, omega: f64, from: f64) -> c64 {
    let mut acc = c64::new(0.0, 0.0);
    let mut count = 0;
    for (t, y) in r.time.iter().zip(&r.values[c]) {
        if *t >= from - 1e-9 && *t < r.time.last().unwrap() - 1e-9 {
            acc += c64::cis(-omega * t) * *y;
            count += 1;
        }
    }
    acc * (2.0 / count as f64)
}

/// A road sine of 2 Hz (10 m/s over a 5 m wavelength, 1 cm amplitude) run 25 s: the last 10 s
/// (20 whole periods) of body.z and of the Maxwell element's force against the FRF's complex
/// gains (the road is `A·sin(ωt)`, so the response is `Im(H·A·e^{jωt})`: phasor `−j·H·A`).
#[test]
fn maxwell_sine_steady_state_equals_the_frf_for_every_method() {
    let m = model();
    let (speed, wavelength, amp) = (10.0, 5.0, 0.01);
    let omega = 2.0 * PI * speed / wavelength;
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(Shape::Sine {
                wavelength,
                amplitude: amp,
            }),
            right: Profile::Flat,
            speed: SpeedProfile::Constant(speed),
            start: 0.0,
        }),
        forces: vec![],
    };
    let frf = FrequencyResponse::new(&m).unwrap();
    let outs = ["body.z", "damper.force"];
    let chans: Vec<_> = outs.iter().map(|n| m.channel(n).unwrap()).collect();
    let exc = Excitation::Road {
        speed: RoadSpeed::Fixed(speed),
        tracks: TrackCoupling::InPhase,
    };
    let h = frf
        .response(&exc, &chans, &[omega / (2.0 * PI)], FrfMethod::Auto)
        .unwrap();
    assert_eq!(h.method, FrfMethod::Direct);
    // The FRF of the force against the closed form K*(ω)·(z_w − z_b) from the hand-written
    // 2-DOF equations (the deflection of the wheel → body branch is z_w − z_b).
    {
        let jw = c64::new(0.0, omega);
        let kd_m = (jw * (KM * CM)) / (jw * CM + KM);
        let kd = c64::new(KS, 0.0) + kd_m;
        let z11 = kd - omega * omega * MB;
        let z22 = kd + KT - omega * omega * MW;
        let det = z11 * z22 - kd * kd;
        let zb = kd * KT / det;
        let zw = z11 * KT / det;
        let f = kd_m * (zw - zb);
        assert!((h.values[0][0] - zb).norm() < 1e-9 * zb.norm());
        assert!(
            (h.values[1][0] - f).norm() < 1e-9 * f.norm(),
            "{} vs {f}",
            h.values[1][0]
        );
    }
    let methods = [
        (Method::Exact, 1e-3),
        (Method::Rk4, 1e-3),
        (Method::Dopri5(Tolerance::default()), 1e-3),
    ];
    for (method, dt) in methods {
        let r = run(&m, &inputs, &spec(method, dt, 1e-3, 25.0, &outs));
        for c in 0..2 {
            let want = c64::new(0.0, -1.0) * h.values[c][0] * amp;
            let got = phasor(&r, c, omega, 15.0);
            eprintln!(
                "{} {}: |time − FRF|/|FRF| = {:.2e}",
                r.method,
                outs[c],
                (got - want).norm() / want.norm()
            );
            // The acceptance is 0.5 %; the methods do far better (the exact method's
            // first-order hold of the sine errs by about (ω·dt)²/12 ≈ 1.3e-5).
            assert!(
                (got - want).norm() < 2e-5 * want.norm(),
                "{} {}: {got} vs FRF {want} ({:.3e} relative)",
                r.method,
                outs[c],
                (got - want).norm() / want.norm()
            );
        }
    }
}

/// States `[z_b, z_w, v_b, v_w, s]` (deviations from the static equilibrium; s the mount
/// spring's compression, the branch's force k·s pushes the body up and the wheel down).
fn hand_state_matrix() -> Mat<f64> {
    let mut a = Mat::<f64>::zeros(5, 5);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    a[(2, 0)] = -KS / MB;
    a[(2, 1)] = KS / MB;
    a[(2, 4)] = KM / MB;
    a[(3, 0)] = KS / MW;
    a[(3, 1)] = -(KS + KT) / MW;
    a[(3, 4)] = -KM / MW;
    a[(4, 2)] = -1.0;
    a[(4, 3)] = 1.0;
    a[(4, 4)] = -KM / CM;
    a
}

/// `e^{At}·x0` by the eigen-decomposition `A = V Λ V⁻¹` (faer), not by jounce.
fn free_response(a: &Mat<f64>, x0: &[f64], t: f64) -> Vec<f64> {
    let evd = a.eigen().unwrap();
    let v = evd.U().to_owned();
    let lam: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    let vinv = v.partial_piv_lu().inverse();
    let s = x0.len();
    let coef: Vec<c64> = (0..s)
        .map(|k| (0..s).map(|j| vinv[(k, j)] * x0[j]).sum::<c64>() * (lam[k] * t).exp())
        .collect();
    (0..s)
        .map(|i| (0..s).map(|k| v[(i, k)] * coef[k]).sum::<c64>().re)
        .collect()
}

/// From the static equilibrium displaced by 2 cm at the body, 1 cm at the wheel, 0.1 m/s at
/// the body and a 1 mm mount compression (5 values: the internal state is part of the initial
/// state), on a level road: body.z, wheel.z and the Maxwell force k·s against `e^{At}·x0`.
#[test]
fn maxwell_free_response_equals_the_hand_written_matrix_exponential() {
    let m = model();
    let flat = Inputs {
        road: Some(RoadInput {
            left: Profile::Flat,
            right: Profile::Flat,
            speed: SpeedProfile::Constant(10.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    let dev = [0.02, 0.01, 0.1, 0.0, 0.001];
    let qs = m.equilibrium().unwrap().displacement.clone();
    let mut x0 = dev.to_vec();
    x0[0] += qs[0];
    x0[1] += qs[1];
    let a = hand_state_matrix();
    let outs = ["body.z", "wheel.z", "damper.force", "damper.load"];
    for (method, dt, tol) in [
        (Method::Exact, 1e-3, 1e-9),
        (Method::Rk4, 1e-4, 1e-7),
        (
            Method::Dopri5(Tolerance {
                rtol: 1e-10,
                atol: 1e-12,
                ..Tolerance::default()
            }),
            1e-3,
            1e-6,
        ),
    ] {
        let mut s = spec(method, dt, 1e-2, 2.0, &outs);
        s.initial = Some(x0.clone());
        let r = run(&m, &flat, &s);
        for (k, t) in r.time.iter().enumerate() {
            let x = free_response(&a, &dev, *t);
            let want = [x[0], x[1], KM * x[4], KM * x[4]];
            let scale = [0.02, 0.02, KM * 0.001, KM * 0.001];
            for c in 0..4 {
                let got = r.values[c][k];
                assert!(
                    (got - want[c]).abs() < tol * scale[c],
                    "{} {} at {t} s: {got} vs {}",
                    r.method,
                    outs[c],
                    want[c]
                );
            }
        }
    }
}

/// The methods that step displacements and velocities only refuse, naming the element; a
/// 4-value initial state (no internal state) starts the spring relaxed; a wrong length is named.
#[test]
fn maxwell_time_domain_refusals_name_the_element() {
    let m = model();
    let flat = Inputs {
        road: None,
        forces: vec![],
    };
    for method in [Method::Central, Method::Newmark] {
        let err = simulate(
            &m,
            &flat,
            &spec(method, 1e-4, 1e-2, 0.1, &["body.z"]),
            &mut |_| {},
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("Maxwell elements (damper)") && err.contains("rk4"),
            "{err}"
        );
    }
    let mut s = spec(Method::Rk4, 1e-4, 1e-2, 0.1, &["damper.force"]);
    let qs = m.equilibrium().unwrap().displacement.clone();
    s.initial = Some(vec![qs[0], qs[1], 0.0, 0.0]);
    let r = run(&m, &flat, &s);
    assert!(
        r.values[0].iter().all(|f| f.abs() < 1e-9),
        "{:?}",
        r.values[0]
    );
    s.initial = Some(vec![0.0; 3]);
    let err = simulate(&m, &flat, &s, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("has 3 values") && err.contains("Maxwell"),
        "{err}"
    );
}

/// `auto` picks Newmark for a large sparse linear model, but Newmark steps q and q̇ only: a
/// 300-mass chain with one Maxwell element stays with the exact method (which carries its
/// state); the same chain without it gets Newmark.
#[test]
fn auto_keeps_a_large_maxwell_model_off_newmark() {
    use jounce::study::simulate::SimulateRequest;
    use jounce::time::simulate::Method as M;
    let chain = |last: &str| {
        let mut s = String::new();
        for i in 0..300 {
            s += &format!(
                "[[body]]\nname = \"m{i}\"\nmass = \"10 kg\"\ndofs = [\"z\"]\ncg = [0.0, 0.0, {}]\n\n",
                i as f64
            );
            let from = if i == 0 {
                "ground".to_string()
            } else {
                format!("m{}", i - 1)
            };
            s += &format!(
                "[[element]]\nname = \"k{i}\"\ntype = \"spring-damper\"\nfrom = \"{from}\"\nto = \"m{i}\"\nstiffness = \"100 kN/m\"\ndamping = 50\n\n"
            );
        }
        s + last
    };
    let plain = Model::from_toml(&chain("")).unwrap();
    let with = Model::from_toml(&chain(
        "[[element]]\nname = \"relax\"\ntype = \"maxwell\"\nfrom = \"ground\"\nto = \"m299\"\nstiffness = \"50 kN/m\"\ndamping = 400\n",
    ))
    .unwrap();
    let req = SimulateRequest::new(1.0);
    assert_eq!(req.method_for(&plain).unwrap(), M::Newmark);
    assert_eq!(req.method_for(&with).unwrap(), M::Exact);
}
