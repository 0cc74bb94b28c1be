//! Tabulated dynamic-stiffness elements (`type = "dynamic-stiffness"`, issue 19): a hydraulic
//! mount's `K*(f) = |K|·e^{jδ}` in the direct frequency response, against spring-dampers with
//! `k = |K|·cos δ`, `c = |K|·sin δ/ω` = `k·tan δ/ω` assembled per frequency (a constant table and
//! the interpolation between rows, linear in ln f, evaluated by hand here), the refusals of the
//! analyses that need a frequency-independent rate, and a fitted rational form against its
//! closed-form FRF.

mod common;

use std::f64::consts::PI;

use faer::c64;
use jounce::frequency::{
    Excitation, FrequencyResponse, FrfError, Method as FrfMethod, RoadSpeed, TrackCoupling,
};
use jounce::time::inputs::{Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::simulate::{simulate, Method, SimSpec};
use jounce::Model;

use common::{load, road, KT, MB, MW};

/// The quarter car with `mount` (an element's keys) between wheel and body.
fn quarter_car(mount: &str) -> String {
    common::quarter_car(&format!(
        "[[element]]\nname = \"mount\"\nfrom = \"wheel\"\nto = \"body\"\n{mount}"
    ))
}

fn body_per_road(m: &Model, f: f64) -> c64 {
    let frf = FrequencyResponse::new(m).unwrap();
    let r = frf
        .response(
            &road(),
            &[m.channel("body.z").unwrap(), m.channel("wheel.z").unwrap()],
            &[f],
            FrfMethod::Auto,
        )
        .unwrap();
    if m.frequency_dependent().is_some() {
        assert_eq!(r.method, FrfMethod::Direct);
    }
    r.values[0][0]
}

/// The same car with a spring-damper of `k = |K|cos δ`, `c = |K| sin δ/ω` at `f`.
fn equivalent(mag: f64, loss_deg: f64, f: f64) -> c64 {
    let (k, c) = (
        mag * loss_deg.to_radians().cos(),
        mag * loss_deg.to_radians().sin() / (2.0 * PI * f),
    );
    let m = load(&quarter_car(&format!(
        "type = \"spring-damper\"\nstiffness = {k}\ndamping = {c}\n"
    )));
    body_per_road(&m, f)
}

#[test]
fn a_constant_table_is_a_spring_damper_with_c_equal_k_tan_delta_over_omega() {
    let m = load(&quarter_car(
        "type = \"dynamic-stiffness\"\ndynamic_table = [[1.0, 200e3, 12.0], [50.0, 200e3, 12.0]]\n",
    ));
    for f in [0.3, 1.0, 1.3, 4.0, 11.0, 50.0, 120.0] {
        let (got, want) = (body_per_road(&m, f), equivalent(200e3, 12.0, f));
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
    }
    // Statics: the static rate is the first row's real part.
    let e = &m.elements()[m.element_index("mount").unwrap()];
    let ks = 200e3 * 12f64.to_radians().cos();
    assert!((e.stiffness - ks).abs() < 1e-9 * ks);
    let sag = MB * m.gravity() / ks;
    assert!(
        (e.static_deflection - sag).abs() < 1e-9 * sag,
        "{} vs {sag}",
        e.static_deflection
    );
}

#[test]
fn between_rows_magnitude_and_loss_are_linear_in_log_frequency() {
    let m = load(&quarter_car(
        "type = \"dynamic-stiffness\"\ndynamic_table = [[1.0, 100e3, 5.0], [10.0, 300e3, 45.0], [40.0, 320e3, 30.0]]\n",
    ));
    // (f, |K|, δ) by hand: t = ln(f/f₀)/ln(f₁/f₀) on each segment, the end rows outside.
    let seg = |f: f64, (f0, m0, d0): (f64, f64, f64), (f1, m1, d1): (f64, f64, f64)| {
        let t = (f / f0).ln() / (f1 / f0).ln();
        (m0 + t * (m1 - m0), d0 + t * (d1 - d0))
    };
    let (r0, r1, r2) = ((1.0, 100e3, 5.0), (10.0, 300e3, 45.0), (40.0, 320e3, 30.0));
    let cases = [
        (0.5, (100e3, 5.0)),
        (1.0, (100e3, 5.0)),
        (10f64.sqrt(), (200e3, 25.0)),
        (2.0, seg(2.0, r0, r1)),
        (7.0, seg(7.0, r0, r1)),
        (20.0, seg(20.0, r1, r2)),
        (40.0, (320e3, 30.0)),
        (90.0, (320e3, 30.0)),
    ];
    for (f, (mag, loss)) in cases {
        let (got, want) = (body_per_road(&m, f), equivalent(mag, loss, f));
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
    }
}

#[test]
fn frequency_independent_analyses_refuse_naming_the_element() {
    let m = load(&quarter_car(
        "type = \"dynamic-stiffness\"\ndynamic_table = [[1.0, 200e3, 12.0]]\n",
    ));
    assert_eq!(m.frequency_dependent().as_deref(), Some("mount"));
    let err = jounce::modal::modes(&m).unwrap_err().to_string();
    assert!(
        err.contains("dynamic stiffness of mount") && err.contains("fit"),
        "{err}"
    );
    let frf = FrequencyResponse::new(&m).unwrap();
    match frf.response(
        &road(),
        &[m.channel("body.z").unwrap()],
        &[1.0],
        FrfMethod::Modal,
    ) {
        Err(FrfError::FrequencyDependent(names)) => assert_eq!(names, "mount"),
        other => panic!("expected a refusal, got {:?}", other.map(|r| r.method)),
    }
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Flat,
            right: Profile::Flat,
            speed: SpeedProfile::Constant(10.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    let s = SimSpec {
        duration: 0.1,
        dt: 1e-3,
        output_dt: 1e-2,
        method: Method::Rk4,
        outputs: vec!["body.z".into()],
        initial: None,
        settling_band: 0.02,
    };
    let err = simulate(&m, &inputs, &s, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("dynamic stiffness of mount") && err.contains("fit"),
        "{err}"
    );
    // No state-space form either (the matrices export, the exact white-noise RMS).
    let err = jounce::model::state_space::StateSpace::from_model(&m)
        .unwrap_err()
        .to_string();
    assert!(err.contains("dynamic stiffness of mount"), "{err}");
    // Its force K*(ω)·δ is a channel of the direct FRF only.
    let f = m.channel("mount.force").unwrap();
    assert!(f.form.reads_table() && f.form.q.is_zero());
}

/// With `fit`, the element is a spring-damper plus a Maxwell branch everywhere: the FRF equals
/// `K = k + jωc + k_m c_m jω/(k_m + c_m jω)` in the 2-DOF equations by hand, and modes run.
#[test]
fn a_fitted_form_is_assembled_as_its_elements() {
    let (k, c, km, cm) = (150e3, 300.0, 120e3, 2500.0);
    let m = load(&quarter_car(&format!(
        "type = \"dynamic-stiffness\"\ndynamic_table = [[1.0, 200e3, 12.0]]\nfit = {{ stiffness = {k}, damping = {c}, maxwell_stiffness = {km}, maxwell_damping = {cm} }}\n"
    )));
    assert!(m.frequency_dependent().is_none());
    assert_eq!(m.n_internal_states(), 1);
    assert!(m.element_index("mount_maxwell").is_some());
    for f in [0.5, 1.2, 3.0, 9.0, 30.0] {
        let w = 2.0 * PI * f;
        let jw = c64::new(0.0, w);
        let kd = c64::new(k, w * c) + jw * (km * cm) / (jw * cm + km);
        let z11 = kd - w * w * MB;
        let z22 = kd + KT - w * w * MW;
        let want = kd * KT / (z11 * z22 - kd * kd);
        let got = body_per_road(&m, f);
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
    }
    let modes = jounce::modal::modes(&m).unwrap();
    assert_eq!(modes.modes.len(), 2);
}

/// `random` goes through the prepared direct response: with a table whose magnitude and loss
/// vary, every PSD value of body acceleration and mount travel equals `|H(f)|²·S_road(f)` with
/// H from the direct FRF (checked against spring-dampers above), to 1e-9; and the exact
/// white-noise RMS, which needs the state space, is left out for the table instead of being
/// computed with the static rate.
#[test]
fn random_response_uses_the_table() {
    use jounce::study::random::RandomRequest;
    let shock = "\n[[element]]\nname = \"shock\"\ntype = \"damper\"\nfrom = \"wheel\"\nto = \"body\"\ndamping = 1500\n";
    let m = load(&quarter_car(&format!(
        "type = \"dynamic-stiffness\"\ndynamic_table = [[1.0, 22e3, 5.0], [10.0, 40e3, 30.0]]\n{shock}"
    )));
    let outputs = ["body.z.acc", "mount.deflection"];
    let req = RandomRequest {
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        frequencies: jounce::frequency::FrequencyGrid::Log {
            from: 0.1,
            to: 50.0,
            points: 400,
        },
        ..RandomRequest::default()
    };
    let r = req.run(&m).unwrap();
    let frf = FrequencyResponse::new(&m).unwrap();
    let chans: Vec<_> = outputs.iter().map(|n| m.channel(n).unwrap()).collect();
    let exc = Excitation::Road {
        speed: RoadSpeed::Fixed(req.speed),
        tracks: TrackCoupling::InPhase,
    };
    let h = frf
        .response(&exc, &chans, &r.frequency_hz, FrfMethod::Direct)
        .unwrap();
    for (c, out) in r.outputs.iter().enumerate() {
        assert!(out.rms_exact_all_frequencies.is_none());
        for (i, psd) in out.psd.iter().enumerate() {
            let want = h.values[c][i].norm_sqr() * r.road_psd_m2_per_hz[i];
            assert!(
                (psd - want).abs() <= 1e-9 * want,
                "{} at {} Hz: {psd} vs {want}",
                out.name,
                r.frequency_hz[i]
            );
        }
    }
}

/// The engine-mount example: the engine's FRF to the base at each tabulated frequency equals
/// `K*/(K* − ω²m)` with `K* = |K|·e^{jδ}` of that row, and the mount's force `K*·(1 − H)`.
#[test]
fn the_engine_mount_example_follows_its_table() {
    let m = load(include_str!("../../../examples/engine-mount-dynamic.toml"));
    let rows: [(f64, f64, f64); 6] = [
        (1.0, 180e3, 4.0),
        (5.0, 200e3, 12.0),
        (9.0, 260e3, 45.0),
        (12.0, 340e3, 35.0),
        (30.0, 380e3, 10.0),
        (100.0, 400e3, 6.0),
    ];
    let frf = FrequencyResponse::new(&m).unwrap();
    let f: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let outs = [
        m.channel("engine.z").unwrap(),
        m.channel("hydromount.force").unwrap(),
    ];
    let r = frf.response(&road(), &outs, &f, FrfMethod::Auto).unwrap();
    for (i, &(fr, mag, loss)) in rows.iter().enumerate() {
        let w = 2.0 * PI * fr;
        let k = c64::new(mag * loss.to_radians().cos(), mag * loss.to_radians().sin());
        let want = k / (k - w * w * 120.0);
        let got = r.values[0][i];
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{fr} Hz: {got} vs {want}"
        );
        // The transmitted force K*·(w − z) per unit base motion (compression from the base).
        let force = k * (c64::new(1.0, 0.0) - want);
        let got = r.values[1][i];
        assert!(
            (got - force).norm() < 1e-9 * force.norm(),
            "{fr} Hz: force {got} vs {force}"
        );
    }
}
