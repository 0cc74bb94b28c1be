//! Reliability (issue 12): simultaneous events, refused non-finite results, sized requests.

use jounce::model::presets;
use jounce::study::simulate::{MethodChoice, SimulateRequest, SpeedSpec};

/// A bump across the whole width lifts every tire of the (left-right symmetric) full car: each
/// tire's load reaches zero, so each must report its own lift-off, the two of an axle at the
/// same instant (mirror images), the rear after the front by wheelbase / speed.
#[test]
fn a_symmetric_bump_lists_every_tire_lift_off() {
    let model = presets::load("full-car-7dof-nonlinear").unwrap().unwrap();
    let mut req = SimulateRequest::new(2.0);
    req.road = Some(
        "bump:half-sine,height=15cm,length=1m,at=2m"
            .parse()
            .unwrap(),
    );
    req.speed = Some(SpeedSpec::Constant(15.0));
    req.method = MethodChoice::Dopri5;
    let tires = ["tire_fl", "tire_fr", "tire_rl", "tire_rr"];
    req.outputs = tires.iter().map(|t| format!("{t}.load")).collect();
    let r = req.run(&model, &mut |_| {}).unwrap();
    let run = &r.runs[0];
    let lift = |t: &str| {
        run.events
            .iter()
            .find(|e| e.kind == "lift-off" && e.element.as_deref() == Some(t))
            .map(|e| e.time)
    };
    for (i, t) in tires.iter().enumerate() {
        assert_eq!(run.record.stats[i].min, 0.0, "{t} leaves the road");
        assert!(lift(t).is_some(), "{t}: {:?}", run.events);
    }
    let (fl, fr, rl, rr) = (
        lift("tire_fl").unwrap(),
        lift("tire_fr").unwrap(),
        lift("tire_rl").unwrap(),
        lift("tire_rr").unwrap(),
    );
    assert!((fl - fr).abs() < 1e-9 && (rl - rr).abs() < 1e-9);
    let xs: Vec<f64> = model.contacts().iter().map(|c| c.x).collect();
    let wheelbase =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        ((rl - fl) - wheelbase / 15.0).abs() < 0.01,
        "rear {rl} front {fl}"
    );
}

use jounce::frequency::{FrequencyGrid, Method};
use jounce::study::frf::FrfRequest;
use jounce::Model;

/// The quarter-car preset with its suspension damping replaced.
fn quarter_car_damped(c: &str) -> Model {
    let src = presets::source("quarter-car").unwrap();
    let line = src
        .lines()
        .find(|l| l.starts_with("damping = "))
        .expect("the preset's suspension damping");
    Model::from_toml(&src.replace(line, &format!("damping = {c}"))).unwrap()
}

fn body_z_at(
    f: f64,
    method: Method,
    model: &Model,
) -> jounce::error::Result<(f64, Method, Option<String>)> {
    let req = FrfRequest {
        outputs: vec!["body.z".into()],
        grid: FrequencyGrid::Explicit(vec![f, 30.0]),
        method,
        ..FrfRequest::default()
    };
    let r = req.run(model)?;
    Ok((r.outputs[0].magnitude[0], r.method, r.note))
}

/// A suspension damping far above the rest locks body to wheel: at 0.1 Hz the pair is one
/// mass M = ms + mus on the tyre, |H| = 1 / |1 − ω²M/kt|. At 1e14 N·s/m modal superposition is
/// off in the fourth digit: the automatic method must notice (direct solve, with a note), an
/// explicit modal request refuse. At 1e20 (modal superposition gave 0.547) no double-precision
/// solve is trustworthy: refused, naming the condition number.
#[test]
fn an_ill_conditioned_model_is_solved_directly_or_refused() {
    let m = quarter_car_damped("1e14");
    let (ms, mus, kt) = (454.5, 45.45, 176e3);
    let w = 2.0 * std::f64::consts::PI * 0.1;
    let locked = 1.0 / (1.0 - w * w * (ms + mus) / kt);
    let (h, used, note) = body_z_at(0.1, Method::Auto, &m).unwrap();
    assert!((h - locked).abs() < 1e-6, "|H| {h} vs {locked}");
    assert_eq!(used, Method::Direct);
    assert!(note.unwrap().contains("ill-conditioned"));
    let e = body_z_at(0.1, Method::Modal, &m).unwrap_err();
    assert!(e.to_string().contains("ill-conditioned"), "{e}");
    let m = quarter_car_damped("1e20");
    for method in [Method::Auto, Method::Direct, Method::Modal] {
        let e = body_z_at(0.1, method, &m).unwrap_err();
        assert!(matches!(e, jounce::Error::Unreliable { .. }), "{e:?}");
        assert!(e.to_string().contains("condition number"), "{e}");
    }
    // The preset itself: modal, no note, and the same answer as the direct solve.
    let q = presets::load("quarter-car").unwrap().unwrap();
    let (hm, used, note) = body_z_at(1.2, Method::Auto, &q).unwrap();
    let (hd, _, _) = body_z_at(1.2, Method::Direct, &q).unwrap();
    assert_eq!((used, note), (Method::Modal, None));
    assert!((hm - hd).abs() < 1e-9 * hd);
}

/// A damping of 1e308 overflows the arithmetic: the response is an error, never NaN numbers.
#[test]
fn a_non_finite_response_is_an_error() {
    let m = quarter_car_damped("1e308");
    for method in [Method::Auto, Method::Direct] {
        let e = body_z_at(0.1, method, &m).unwrap_err();
        assert!(matches!(e, jounce::Error::Unreliable { .. }), "{e:?}");
        assert!(e.to_string().contains("not finite"), "{e}");
        assert!(e.help().unwrap().contains("1e308"), "{e}");
    }
}

/// Property: any finite, positive, well-conditioned quarter car (masses, stiffnesses, damping
/// drawn over two decades each) gives finite modes and a finite FRF; the FRF's static limit is 1
/// (a road input moves the whole car at 0 Hz), its modal and direct answers agree.
#[test]
fn well_conditioned_models_give_finite_modes_and_frf() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo * (hi / lo).powf((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for _ in 0..40 {
        let (ms, mus) = (uniform(100.0, 1000.0), uniform(10.0, 100.0));
        let (ks, kt, cs) = (uniform(1e4, 1e5), uniform(1e5, 1e6), uniform(300.0, 5000.0));
        let toml = format!(
            r#"[model]
name = "q"
[[body]]
name = "body"
mass = {ms}
dofs = ["z"]
cg = [0.0, 0.0, 0.6]
[[body]]
name = "wheel"
mass = {mus}
dofs = ["z"]
cg = [0.0, 0.0, 0.3]
[[contact]]
name = "patch"
x = 0.0
[[element]]
name = "tire"
type = "tire"
from = "road.patch"
to = "wheel"
stiffness = {kt}
[[element]]
name = "susp"
type = "spring-damper"
from = "wheel"
to = "body"
stiffness = {ks}
damping = {cs}
"#
        );
        let m = Model::from_toml(&toml).unwrap();
        let modes = jounce::study::modes::run(&m).unwrap();
        for mode in &modes.modal.modes {
            assert!(mode.undamped_hz.is_finite() && mode.undamped_hz > 0.0);
        }
        let (h0, _, note) = body_z_at(1e-4, Method::Auto, &m).unwrap();
        assert!((h0 - 1.0).abs() < 1e-6, "static limit {h0}");
        assert!(note.is_none());
        let (a, _, _) = body_z_at(1.5, Method::Modal, &m).unwrap();
        let (b, _, _) = body_z_at(1.5, Method::Direct, &m).unwrap();
        assert!(a.is_finite() && (a - b).abs() < 1e-8 * b, "{a} vs {b}");
    }
}

/// A recording sample of −1e308 overflows the weighting filter: an error naming the axis and
/// the sample, never a NaN a_w (found by the `recording` fuzz target).
#[test]
fn an_overflowing_recording_is_an_error() {
    use jounce::study::comfort::{evaluate_recording, RecordingRequest};
    let text = |outlier: f64| {
        let mut text = String::from("time_s,z\n");
        for i in 0..400 {
            let t = i as f64 / 400.0;
            let v = if i == 10 { outlier } else { (25.0 * t).sin() };
            text.push_str(&format!("{t},{v:e}\n"));
        }
        text
    };
    let req = RecordingRequest::default();
    let e = evaluate_recording(text(-1e308).as_bytes(), &req, &mut |_| {}).unwrap_err();
    assert!(matches!(e, jounce::Error::Unreliable { .. }), "{e:?}");
    assert!(e.help().unwrap().contains("1e308"), "{e}");
    // The same recording with an ordinary sample there is evaluated.
    let r = evaluate_recording(text(0.5).as_bytes(), &req, &mut |_| {}).unwrap();
    assert!(r.axes[0].metrics.a_w.is_finite() && r.axes[0].metrics.a_w > 0.0);
}

/// One `tracks` default for every study of a random road (issue 12, item 5): `simulate` and
/// `random` (and road synthesis) agree, so the same road gives the same answer by default.
#[test]
fn random_and_simulate_share_the_tracks_default() {
    use jounce::road::synth::TrackModel;
    use jounce::study::random::RandomRequest;
    use jounce::study::road::SynthRequest;
    let sim = SimulateRequest::new(1.0).tracks;
    assert_eq!(sim, RandomRequest::default().tracks);
    assert_eq!(sim, SynthRequest::default().tracks);
    assert_eq!(sim, TrackModel::Independent);
}
