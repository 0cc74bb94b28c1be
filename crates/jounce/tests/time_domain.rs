//! Time-domain simulation against independent answers: the FRF (amplitude and phase of the steady
//! state on every preset, for every method), closed-form solutions (S0 `mkbg` from rest, free
//! vibration, free fall onto a tire), convergence orders, energy conservation, nonlinear statics
//! and the stability limits of the explicit methods.

#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use jounce::frequency::{
    Excitation, FrequencyResponse, Method as FrfMethod, RoadSpeed, TrackCoupling,
};
use jounce::model::presets;
use jounce::road::shapes::Shape;
use jounce::time::inputs::{Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::integrators::{SimError, Tolerance};
use jounce::time::simulate::{simulate, Method, SimResult, SimSpec};
use jounce::Model;

fn preset(name: &str) -> Model {
    presets::load(name).unwrap().unwrap()
}

fn sine_road(wavelength: f64, amplitude: f64, speed: f64) -> Inputs {
    let shape = Shape::Sine {
        wavelength,
        amplitude,
    };
    Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(shape.clone()),
            right: Profile::Shape(shape),
            speed: SpeedProfile::Constant(speed),
            start: 0.0,
        }),
        forces: vec![],
    }
}

fn no_inputs() -> Inputs {
    Inputs {
        road: None,
        forces: vec![],
    }
}

fn spec(method: Method, dt: f64, duration: f64, outputs: Vec<String>) -> SimSpec {
    SimSpec {
        duration,
        dt,
        output_dt: dt,
        method,
        outputs,
        initial: None,
        settling_band: 0.02,
    }
}

fn run(m: &Model, inputs: &Inputs, s: &SimSpec) -> SimResult {
    simulate(m, inputs, s, &mut |_| {}).unwrap()
}

const TIGHT: Tolerance = Tolerance {
    rtol: 1e-10,
    atol: 1e-13,
    max_step: f64::INFINITY,
};

/// Start every preset exactly on the steady state the FRF predicts for a sine road; each method
/// must then follow `Im(H·A·e^{iωt})` (amplitude and phase) on every DOF within 0.1 % of the
/// largest DOF amplitude. Nonlinear presets run at 0.1 mm, where their laws equal the
/// linearisation to ~1e-6, with the methods that accept them.
#[test]
fn steady_state_under_a_sine_road_equals_the_frf_on_every_preset_and_method() {
    let (f, v) = (1.7, 15.0);
    let w = 2.0 * PI * f;
    for name in presets::names() {
        let m = preset(name);
        let amp = if m.is_nonlinear() { 1e-4 } else { 0.01 };
        let n = m.n_dofs();
        let frf = FrequencyResponse::new(&m).unwrap();
        let chans: Vec<_> = m
            .dof_names()
            .iter()
            .map(|d| m.channel(d).unwrap())
            .collect();
        let exc = Excitation::Road {
            speed: RoadSpeed::Fixed(v),
            tracks: TrackCoupling::InPhase,
        };
        let h = frf.response(&exc, &chans, &[f], FrfMethod::Auto).unwrap();
        let qs = m.equilibrium().unwrap().displacement.clone();
        let mut x0 = vec![0.0; 2 * n];
        for i in 0..n {
            let hi = h.values[i][0];
            x0[i] = qs[i] + amp * hi.im;
            x0[n + i] = amp * w * hi.re;
        }
        let scale = (0..n).map(|i| h.values[i][0].norm()).fold(0.0, f64::max) * amp;
        let inputs = sine_road(v / f, amp, v);
        let mut methods = vec![Method::Rk4, Method::Dopri5(TIGHT), Method::Central];
        if !m.is_nonlinear() {
            methods.push(Method::Exact);
        }
        for method in methods {
            let dt = if method == Method::Central {
                2e-4
            } else {
                1e-3
            };
            let mut s = spec(method, dt, 2.0, m.dof_names());
            s.initial = Some(x0.clone());
            s.output_dt = 1e-2;
            let r = run(&m, &inputs, &s);
            for (k, t) in r.time.iter().enumerate() {
                for i in 0..n {
                    let want = (h.values[i][0] * amp * faer::c64::cis(w * t)).im;
                    let got = r.values[i][k];
                    assert!(
                        (got - want).abs() < 1e-3 * scale,
                        "{name} {} {}: t = {t}: {got} vs FRF {want}",
                        method.name(),
                        chans[i].name
                    );
                }
            }
        }
    }
}

/// Seed S0 `mkbg` (m 10 kg, k 20 N/m, b 0.1 N·s/m, 1 inch sine ground of 2 inch wavelength at
/// 2 inch/s, from rest at the static position, RK4 at 1 ms for 8 s) against its closed-form
/// solution; the contact force stays between 97 and 99 N as the course slides show.
#[test]
fn mkbg_from_rest_matches_the_closed_form() {
    let m = preset("mkbg");
    let inch = 0.0254;
    let (mass, k, b, g) = (10.0, 20.0, 0.1, m.gravity());
    let (lg, zgo, vx) = (2.0 * inch, 1.0 * inch, 2.0 * inch);
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(Shape::Sine {
                wavelength: lg,
                amplitude: zgo,
            }),
            right: Profile::Flat,
            speed: SpeedProfile::Constant(vx),
            start: 0.0,
        }),
        forces: vec![],
    };
    let s = spec(
        Method::Rk4,
        1e-3,
        8.0,
        vec!["mass.z".into(), "support.load".into()],
    );
    let r = run(&m, &inputs, &s);
    // Closed form: x'' + (b/m)x' + (k/m)x = (k zg + b zg')/m, x(0) = x'(0) = 0 (deviation).
    let om = 2.0 * PI * vx / lg;
    let h = faer::c64::new(k, b * om) / faer::c64::new(k - mass * om * om, b * om);
    let sigma = b / (2.0 * mass);
    let wd = (k / mass - sigma * sigma).sqrt();
    let xp = |t: f64| (h * zgo * faer::c64::cis(om * t)).im;
    let vp = |t: f64| (h * zgo * faer::c64::new(0.0, om) * faer::c64::cis(om * t)).im;
    let c1 = -xp(0.0);
    let c2 = (sigma * c1 - vp(0.0)) / wd;
    let x = |t: f64| xp(t) + (-sigma * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin());
    let v = |t: f64| {
        let e = (-sigma * t).exp();
        vp(t)
            + e * (-sigma * (c1 * (wd * t).cos() + c2 * (wd * t).sin())
                + wd * (-c1 * (wd * t).sin() + c2 * (wd * t).cos()))
    };
    let (mut fmin, mut fmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for (kk, t) in r.time.iter().enumerate() {
        let zg = zgo * (om * t).sin();
        let zgd = zgo * om * (om * t).cos();
        let force = mass * g + k * (zg - x(*t)) + b * (zgd - v(*t));
        assert!((r.values[0][kk] - x(*t)).abs() < 1e-9, "x at {t}");
        assert!((r.values[1][kk] - force).abs() < 1e-7, "force at {t}");
        fmin = fmin.min(force);
        fmax = fmax.max(force);
    }
    assert!(fmin > 97.0 && fmax < 99.0, "{fmin} … {fmax}");
    assert!((r.stats[1].min - fmin).abs() < 1e-7 && (r.stats[1].max - fmax).abs() < 1e-7);
}

fn free_vibration_error(m: &Model, method: Method, dt: f64, reference: &SimResult) -> f64 {
    let mut s = spec(method, dt, 2.0, m.dof_names());
    s.output_dt = 0.04;
    s.initial = reference_initial(m);
    let r = run(m, &no_inputs(), &s);
    let mut e: f64 = 0.0;
    for c in 0..r.values.len() {
        for k in 0..r.time.len() {
            e = e.max((r.values[c][k] - reference.values[c][k]).abs());
        }
    }
    e
}

fn reference_initial(m: &Model) -> Option<Vec<f64>> {
    let n = m.n_dofs();
    let mut x = vec![0.0; 2 * n];
    x[..n].copy_from_slice(&m.equilibrium().unwrap().displacement);
    x[0] += 0.05; // body 5 cm up
    x[n + 1] = -0.3; // wheel moving down
    Some(x)
}

#[test]
fn rk4_is_fourth_order_and_central_difference_second_order() {
    let m = preset("quarter-car");
    let mut s = spec(Method::Exact, 1e-4, 2.0, m.dof_names());
    s.output_dt = 0.04;
    s.initial = reference_initial(&m);
    let exact = run(&m, &no_inputs(), &s);
    let e1 = free_vibration_error(&m, Method::Rk4, 0.004, &exact);
    let e2 = free_vibration_error(&m, Method::Rk4, 0.002, &exact);
    let slope = (e1 / e2).log2();
    assert!((slope - 4.0).abs() < 0.3, "rk4 slope {slope} ({e1}, {e2})");
    let c1 = free_vibration_error(&m, Method::Central, 0.002, &exact);
    let c2 = free_vibration_error(&m, Method::Central, 0.001, &exact);
    let slope = (c1 / c2).log2();
    assert!(
        (slope - 2.0).abs() < 0.3,
        "central slope {slope} ({c1}, {c2})"
    );
    // Dormand–Prince meets its tolerance against the exact solution.
    for rtol in [1e-6, 1e-9] {
        let tol = Tolerance {
            rtol,
            atol: rtol * 1e-3,
            max_step: f64::INFINITY,
        };
        let e = free_vibration_error(&m, Method::Dopri5(tol), 1e-3, &exact);
        assert!(e < 50.0 * rtol * 0.05, "dopri5 rtol {rtol}: error {e}");
    }
}

/// Undamped quarter car, no road: the exact method conserves ½q̇ᵀMq̇ + ½qᵀKq to 1e-8 relative
/// over 100 periods of the body mode.
#[test]
fn exact_method_conserves_energy_of_an_undamped_model() {
    let src = presets::source("quarter-car")
        .unwrap()
        .replace("damping = 1897.2717253993956", "damping = 0.0");
    let m = Model::from_toml(&src).unwrap();
    assert_eq!(m.damping()[(0, 0)], 0.0);
    let n = m.n_dofs();
    let f1 = jounce::linalg::eigen::undamped(m.mass(), m.stiffness())
        .unwrap()
        .omega2[0]
        .sqrt()
        / (2.0 * PI);
    let mut s = spec(Method::Exact, 1e-3, 100.0 / f1, vec![]);
    s.outputs = m.dof_names();
    s.outputs
        .extend(m.dofs().iter().map(|d| format!("{}.vel", d.name)));
    s.output_dt = 1e-3;
    s.duration = (s.duration / 1e-3).round() * 1e-3;
    s.initial = reference_initial(&m);
    let r = run(&m, &no_inputs(), &s);
    let energy = |k: usize| {
        let mut e = 0.0;
        for i in 0..n {
            for j in 0..n {
                e += 0.5 * m.mass()[(i, j)] * r.values[n + i][k] * r.values[n + j][k]
                    + 0.5 * m.stiffness()[(i, j)] * r.values[i][k] * r.values[j][k];
            }
        }
        e
    };
    let e0 = energy(0);
    let worst = (0..r.time.len())
        .map(|k| (energy(k) / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "energy drift {worst}");
}

fn drop_model(h0: f64) -> (Model, f64, f64) {
    let src = r#"
[[body]]
name = "mass"
mass = "50 kg"
dofs = ["z"]
[[contact]]
name = "patch"
x = 0.0
[[element]]
name = "tire"
type = "tire"
from = "road.patch"
to = "mass"
stiffness = "200 kN/m"
lift_off = true
"#;
    let m = Model::from_toml(src).unwrap();
    let sag = 50.0 * m.gravity() / 200e3;
    assert!((m.equilibrium().unwrap().displacement[0] + sag).abs() < 1e-12);
    (m, sag, h0)
}

/// Free fall from h0 above first contact onto a tire that lifts off: contact at √(2h₀/g), then
/// half a period of the mass on the tire minus the arc spent above the static point; the event
/// location finds both to 1e-9 s.
#[test]
fn drop_test_locates_contact_and_lift_off() {
    let (m, sag, h0) = drop_model(0.02);
    let g = m.gravity();
    let mut s = spec(
        Method::Dopri5(Tolerance {
            rtol: 1e-10,
            atol: 1e-12,
            max_step: f64::INFINITY,
        }),
        1e-3,
        0.25,
        vec!["mass.z".into(), "tire.load".into()],
    );
    s.initial = Some(vec![h0, 0.0]); // tire extended by h0: in the air, at rest
    let r = run(&m, &no_inputs(), &s);
    let tc = (2.0 * h0 / g).sqrt();
    let vc = g * tc;
    let om = (200e3f64 / 50.0).sqrt();
    let t_contact = 2.0 * (PI - (vc / (om * sag)).atan()) / om;
    let kinds: Vec<(&str, f64)> = r.events.iter().map(|e| (e.kind, e.time)).collect();
    assert!(kinds.len() >= 2, "{kinds:?}");
    assert_eq!(kinds[0].0, "contact");
    assert!(
        (kinds[0].1 - tc).abs() < 1e-9,
        "contact {} vs {tc}",
        kinds[0].1
    );
    assert_eq!(kinds[1].0, "lift-off");
    assert!(
        (kinds[1].1 - (tc + t_contact)).abs() < 1e-9,
        "lift-off {} vs {}",
        kinds[1].1,
        tc + t_contact
    );
    // No tension while in the air, and the peak load is mg + k·(rebound amplitude).
    assert!(r.stats[1].min >= 0.0);
    let amp = (sag * sag + (vc / om).powi(2)).sqrt();
    assert!((r.stats[1].max - 200e3 * (sag + amp)).abs() < 1e-3 * 200e3 * amp);
}

/// Static equilibrium of nonlinear laws against roots found independently.
#[test]
fn nonlinear_statics_balance_to_a_nanonewton() {
    let base = r#"
[[body]]
name = "mass"
mass = "400 kg"
dofs = ["z"]
[[contact]]
name = "patch"
x = 0.0
[[element]]
name = "spring"
type = "spring"
from = "road.patch"
to = "mass"
"#;
    let g = 9.80665;
    let w = 400.0 * g;
    let root = |f: &dyn Fn(f64) -> f64| {
        let (mut a, mut b) = (0.0, 1.0);
        for _ in 0..200 {
            let c = 0.5 * (a + b);
            if f(c) < w {
                a = c
            } else {
                b = c
            }
        }
        0.5 * (a + b)
    };
    type Law = Box<dyn Fn(f64) -> f64>;
    let cases: Vec<(&str, Law)> = vec![
        (
            "stiffness = \"20 kN/m\"\ncubic = \"50 1/m^2\"",
            Box::new(|d: f64| 20e3 * (d + 50.0 * d * d * d)),
        ),
        (
            "stiffness = \"20 kN/m\"\nbump_stop = { gap = \"0.1 m\", stiffness = \"200 kN/m\" }",
            Box::new(|d: f64| 20e3 * d + if d > 0.1 { 200e3 * (d - 0.1) } else { 0.0 }),
        ),
        (
            "spring_table = { bump = [[0.1, 1000], [0.2, 3000], [0.3, 9000]], rebound = [[0.1, 1000]] }\ninterpolation = \"linear\"",
            Box::new(|d: f64| {
                if d < 0.1 {
                    1e4 * d
                } else if d < 0.2 {
                    1000.0 + 2e4 * (d - 0.1)
                } else {
                    3000.0 + 6e4 * (d - 0.2)
                }
            }),
        ),
        (
            "stiffness = \"20 kN/m\"\npreload = \"1 kN\"\nlift_off = true",
            Box::new(|d: f64| 1000.0 + 20e3 * d),
        ),
    ];
    for (extra, law) in cases {
        let m = Model::from_toml(&format!("{base}{extra}\n")).unwrap();
        let s = m.equilibrium().expect("equilibrium");
        let d = s.element_deflection[0];
        let want = root(&*law);
        assert!((d - want).abs() < 1e-10, "{extra}: {d} vs {want}");
        let imbalance = w - m.elements()[0].law.force(-s.displacement[0], 0.0);
        assert!(imbalance.abs() < 1e-9, "{extra}: {imbalance} N");
        // The linearisation is the tangent there.
        let h = 1e-6;
        let kt = (law(want + h) - law(want - h)) / (2.0 * h);
        assert!((m.stiffness()[(0, 0)] - kt).abs() < 1e-4 * kt, "{extra}");
    }
}

/// RK4 and central difference refuse a step beyond their limit; the limits of an undamped
/// oscillator are 2√2/ω (RK4 on the imaginary axis) and 2/ω (central difference).
#[test]
fn explicit_methods_refuse_unstable_steps() {
    let src = presets::source("sdof-base").unwrap();
    let undamped = src.replace("damping = 471.23889803846896", "damping = 0.0");
    let m = Model::from_toml(&undamped).unwrap();
    // The closed-form limits below are those of the undamped oscillator.
    assert_eq!(
        m.damping()[(0, 0)],
        0.0,
        "the preset's damping line changed"
    );
    let om = (m.stiffness()[(0, 0)] / m.mass()[(0, 0)]).sqrt();
    for (method, limit) in [
        (Method::Rk4, 2.0 * 2f64.sqrt() / om),
        (Method::Central, 2.0 / om),
    ] {
        let got = jounce::time::simulate::stability_limit(&m, &method).unwrap();
        assert!(
            (got / limit - 1.0).abs() < 1e-6,
            "{}: {got} vs {limit}",
            method.name()
        );
        let s = spec(method, got * 1.01, 10.0 * got, m.dof_names());
        match simulate(&m, &no_inputs(), &s, &mut |_| {}) {
            Err(SimError::StepTooLarge { limit: l, .. }) => assert_eq!(l, got),
            other => panic!(
                "{}: expected a refusal, got {:?}",
                method.name(),
                other.err()
            ),
        }
        let s = spec(method, got * 0.5, 100.0 * got, m.dof_names());
        assert!(simulate(&m, &no_inputs(), &s, &mut |_| {}).is_ok());
    }
}

fn bump_inputs(height: f64, length: f64, at: f64, speed: f64) -> Inputs {
    let shape = Shape::Bump {
        kind: jounce::road::shapes::BumpKind::HalfSine,
        height,
        length,
        at,
    };
    Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(shape.clone()),
            right: Profile::Shape(shape),
            speed: SpeedProfile::Constant(speed),
            start: 0.0,
        }),
        forces: vec![],
    }
}

/// From rest on a level road the right-hand side is zero, so an adaptive method that only
/// looked at its error estimate would grow its step past a short bump and never see it. The
/// driver bounds the step by the inputs' time scale and lands on their corners: Dormand–Prince
/// must then agree with RK4 at a small step.
#[test]
fn adaptive_method_does_not_step_over_a_short_bump() {
    let m = preset("quarter-car");
    let inputs = bump_inputs(0.05, 0.3, 4.0, 20.0); // 15 ms long, 0.2 s into a 3 s run
    let outs = vec!["body.z".to_string(), "wheel.z".to_string()];
    let mut s = spec(Method::Rk4, 2e-4, 3.0, outs.clone());
    s.output_dt = 1e-3;
    let reference = run(&m, &inputs, &s);
    let mut s = spec(Method::Dopri5(Tolerance::default()), 1e-3, 3.0, outs);
    s.output_dt = 1e-3;
    let r = run(&m, &inputs, &s);
    for c in 0..2 {
        let peak = reference.stats[c]
            .max
            .abs()
            .max(reference.stats[c].min.abs());
        assert!(peak > 1e-3, "the bump must move the car");
        for k in 0..r.time.len() {
            assert!(
                (r.values[c][k] - reference.values[c][k]).abs() < 1e-4 * peak,
                "{} at {}",
                r.names[c],
                r.time[k]
            );
        }
    }
}

/// The exact method re-uses the front wheels' road values for the rear when the wheelbase delay
/// is a whole number of steps (W2: 2.6 m at 20 m/s = 130 steps of 1 ms); the result must equal
/// an independent tight Dormand–Prince solution.
#[test]
fn exact_method_with_delayed_inputs_matches_dormand_prince() {
    let m = preset("full-car-10dof");
    let shape = Shape::Chirp {
        amplitude: 0.01,
        from: 0.5 / 20.0,
        to: 10.0 / 20.0,
        length: 20.0 * 100.0,
        at: 0.0,
    };
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(shape.clone()),
            right: Profile::Scaled(Box::new(Profile::Shape(shape)), 0.8),
            speed: SpeedProfile::Constant(20.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    let mut s = spec(Method::Exact, 1e-3, 5.0, m.dof_names());
    s.output_dt = 1e-3;
    let exact = run(&m, &inputs, &s);
    s.method = Method::Dopri5(TIGHT);
    let dp = run(&m, &inputs, &s);
    for c in 0..exact.values.len() {
        let peak = dp.stats[c].max.abs().max(dp.stats[c].min.abs());
        if peak == 0.0 {
            continue;
        }
        for k in 0..exact.time.len() {
            // FOH is exact for inputs linear over a step; the chirp is not, so allow O(dt²).
            assert!(
                (exact.values[c][k] - dp.values[c][k]).abs() < 2e-4 * peak,
                "{} at {}: {} vs {}",
                exact.names[c],
                exact.time[k],
                exact.values[c][k],
                dp.values[c][k]
            );
        }
    }
}

/// Seed S3's study: 10 cm step under the quarter car while the damping rises. Without damping the
/// response has a closed form by modal superposition (e(t) = Σ φᵢ φᵢᵀM e₀ cos ωᵢt about the
/// raised equilibrium); with damping the peak and settling time must fall as S3 reports.
#[test]
fn s3_step_undamped_closed_form_and_damping_trend() {
    let src = presets::source("quarter-car").unwrap();
    let with_c = |c: f64| {
        Model::from_toml(&src.replace("damping = 1897.2717253993956", &format!("damping = {c}")))
            .unwrap()
    };
    let (h, at, v) = (0.1, 1.0, 10.0);
    let step = Inputs::shape_road(
        Shape::Ramp {
            height: h,
            length: 0.0,
            at,
        },
        1.0,
        v,
    );
    let mut s = spec(
        Method::Exact,
        1e-3,
        6.0,
        vec!["body.z".into(), "wheel.z".into()],
    );
    s.output_dt = 1e-3;
    // Undamped: closed form. The exact method holds the input linear over each step, so the
    // step is seen as a 1 ms ramp; compare from 2 ms after it, where the difference is the
    // ramp's O(dt²) shift of the phase.
    let m = with_c(0.0);
    let r = run(&m, &step, &s);
    let modes = jounce::linalg::eigen::undamped(m.mass(), m.stiffness()).unwrap();
    let n = m.n_dofs();
    let t0 = at / v;
    let amp: Vec<f64> = (0..n)
        .map(|k| {
            // φₖᵀ M e₀ with e₀ = −h·1 (both masses start h below their new equilibrium).
            -(0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| modes.shapes[(i, k)] * m.mass()[(i, j)] * h)
                        .sum::<f64>()
                })
                .sum::<f64>()
        })
        .collect();
    for (kk, t) in r.time.iter().enumerate() {
        // The road reaches h at the first sample at or after t0, so the hold sees a ramp over
        // [t0 − dt, t0], which acts like a step at its middle.
        let tau = t - (t0 - 0.5e-3);
        if tau < 2e-3 {
            continue;
        }
        for dof in 0..n {
            let want = h
                + (0..n)
                    .map(|k| modes.shapes[(dof, k)] * amp[k] * (modes.omega2[k].sqrt() * tau).cos())
                    .sum::<f64>();
            assert!(
                (r.values[dof][kk] - want).abs() < 2e-4 * h,
                "dof {dof} at {t}: {} vs {want}",
                r.values[dof][kk]
            );
        }
    }
    // Damping trend.
    let mut last_peak = f64::INFINITY;
    let mut last_settle = f64::INFINITY;
    for c in [1000.0, 2000.0, 3000.0] {
        let r = run(&with_c(c), &step, &s);
        let st = &r.stats[0];
        assert!(st.max < last_peak, "peak must fall with damping");
        let settle = st.settling_time.expect("settles within 6 s");
        assert!(settle < last_settle, "settling must shorten with damping");
        last_peak = st.max;
        last_settle = settle;
    }
}

/// Benchmark W3's published reference results (DOP853 at rtol 1e-10 on the workload's own
/// equations): body heave within ±24.4 mm, lift-off 4.8 / 1.1 / 15.4 / 10.6 % of the time,
/// peak tire forces 7736 / 6777 / 9044 / 8234 N (FL, FR, RL, RR), to their printed precision.
#[test]
fn w3_reference_results_are_reproduced() {
    let m = preset("full-car-7dof-nonlinear");
    let inputs = Inputs::chirp_road(0.02, 0.5, 10.0, 200.0, 20.0, 0.8);
    let corners = ["fl", "fr", "rl", "rr"];
    let mut outputs = vec!["body.z".to_string()];
    outputs.extend(corners.iter().map(|c| format!("tire_{c}.load")));
    let mut s = spec(Method::Dopri5(Tolerance::default()), 1e-3, 200.0, outputs);
    s.output_dt = 1e-3;
    let r = run(&m, &inputs, &s);
    let heave = r.stats[0].max.abs().max(r.stats[0].min.abs());
    assert!((heave - 0.0244).abs() < 0.00005, "heave {heave}");
    let lift = [4.8, 1.1, 15.4, 10.6];
    let peak = [7736.0, 6777.0, 9044.0, 8234.0];
    for k in 0..4 {
        let load = &r.values[1 + k];
        let off = 100.0 * load.iter().filter(|f| **f <= 0.0).count() as f64 / load.len() as f64;
        assert!(
            (off - lift[k]).abs() < 0.05,
            "{}: lift-off {off} %",
            corners[k]
        );
        assert!(
            (r.stats[1 + k].max - peak[k]).abs() < 3.0,
            "{}: {}",
            corners[k],
            r.stats[1 + k].max
        );
    }
}

/// A vehicle accelerating from rest meets a feature where s(t) = ½·a·t² says, and the rear
/// contact of the half car meets it when it has covered the wheelbase more.
#[test]
fn accelerating_speed_places_features_in_time() {
    let m = preset("half-car");
    let (x_step, accel) = (10.0, 2.0);
    let shape = Shape::Ramp {
        height: 0.01,
        length: 0.0,
        at: x_step,
    };
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(shape.clone()),
            right: Profile::Shape(shape),
            speed: SpeedProfile::Accelerating { v0: 0.0, accel },
            start: 0.0,
        }),
        forces: vec![],
    };
    let mut s = spec(
        Method::Exact,
        1e-3,
        5.0,
        vec!["tire_f.deflection".into(), "tire_r.deflection".into()],
    );
    s.output_dt = 1e-3;
    let r = run(&m, &inputs, &s);
    let wheelbase = m.contacts()[0].x - m.contacts()[1].x;
    for (c, distance) in [(0, x_step), (1, x_step + wheelbase)] {
        let want = (2.0 * distance / accel).sqrt();
        let k = r.values[c]
            .iter()
            .position(|d| *d > 0.005)
            .expect("the step arrives");
        assert!(
            (r.time[k] - want).abs() <= 1.5e-3,
            "contact {c}: step felt at {} s, expected {want} s",
            r.time[k]
        );
    }
}

/// The exact method runs in real modal coordinates when every output is linear in the state (a
/// block-diagonal step, outputs by one matrix product per block) and with the dense step
/// otherwise (here forced by also recording an element load). Both must give the same
/// displacements and velocities to rounding, on every linear preset, with delayed contacts,
/// two tracks and output intervals of several steps.
#[test]
fn exact_method_modal_path_equals_dense_path() {
    let shape = Shape::Chirp {
        amplitude: 0.02,
        from: 0.5 / 15.0,
        to: 12.0 / 15.0,
        length: 15.0 * 6.0,
        at: 0.3,
    };
    let bump = Shape::Bump {
        kind: jounce::road::shapes::BumpKind::HalfSine,
        height: 0.05,
        length: 0.4,
        at: 20.0,
    };
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(shape),
            right: Profile::Scaled(Box::new(Profile::Shape(bump)), 0.7),
            speed: SpeedProfile::Constant(15.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    let mut checked = 0;
    for name in presets::names() {
        let m = preset(name);
        if m.is_nonlinear() || m.contacts().is_empty() {
            continue;
        }
        let mut outputs = m.dof_names();
        outputs.extend(m.dof_names().iter().map(|d| format!("{d}.vel")));
        outputs.retain(|c| m.channel(c).is_some());
        // Output every 4 steps (full 512-sample blocks), and every 500 steps (blocks shortened
        // to bound the input buffer, several of them).
        for (dt, output_dt, duration) in [(5e-4, 2e-3, 6.0), (1e-4, 0.05, 12.0)] {
            let mut s = spec(Method::Exact, dt, duration, outputs.clone());
            s.output_dt = output_dt;
            let fast = run(&m, &inputs, &s);
            s.outputs.push(format!("{}.load", m.elements()[0].name));
            let dense = run(&m, &inputs, &s);
            assert_eq!(fast.integrator.steps, dense.integrator.steps);
            assert_eq!(fast.time, dense.time);
            // Channels are deviations from the static equilibrium, but both paths carry the
            // full state (mkbg sags 4.9 m): allow a rounding per step of that size too.
            let sag = m.equilibrium().map_or(0.0, |e| {
                e.displacement.iter().fold(0.0f64, |a, q| a.max(q.abs()))
            });
            let drift = fast.integrator.steps as f64 * 4.0 * f64::EPSILON * sag;
            for c in 0..outputs.len() {
                let peak = dense.stats[c].max.abs().max(dense.stats[c].min.abs());
                for k in 0..fast.time.len() {
                    assert!(
                        (fast.values[c][k] - dense.values[c][k]).abs()
                            <= 1e-10 * peak.max(1e-300) + drift,
                        "{name} {} at {} s: modal {} vs dense {}",
                        outputs[c],
                        fast.time[k],
                        fast.values[c][k],
                        dense.values[c][k]
                    );
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} linear presets with a road");
}

/// Newmark average acceleration against the exact discretisation (ZOH of the free response,
/// exact at any step): second order, so halving the step divides the error by 4 (slope 2 ± 0.15
/// in log₂), and at 0.1 ms it is within the phase error `(ωh)²/12 · ω·t` of the wheel mode
/// (≈ 10 Hz, ω ≈ 63 rad/s, 2 s) times its amplitude (≈ 5 mm): ≈ 2e-6 m.
#[test]
fn newmark_is_second_order_against_the_exact_discretisation() {
    let m = preset("quarter-car");
    let mut s = spec(Method::Exact, 1e-3, 2.0, m.dof_names());
    s.output_dt = 0.04;
    s.initial = reference_initial(&m);
    let exact = run(&m, &no_inputs(), &s);
    let e1 = free_vibration_error(&m, Method::Newmark, 0.004, &exact);
    let e2 = free_vibration_error(&m, Method::Newmark, 0.002, &exact);
    let e3 = free_vibration_error(&m, Method::Newmark, 0.001, &exact);
    for (a, b) in [(e1, e2), (e2, e3)] {
        let slope = (a / b).log2();
        assert!(
            (slope - 2.0).abs() < 0.15,
            "newmark slope {slope} ({a}, {b})"
        );
    }
    let fine = free_vibration_error(&m, Method::Newmark, 1e-4, &exact);
    assert!(fine < 2e-6, "newmark at 0.1 ms: {fine}");
    assert!(
        fine < 0.02 * e3,
        "newmark at 0.1 ms: {fine} against {e3} at 1 ms"
    );
}
