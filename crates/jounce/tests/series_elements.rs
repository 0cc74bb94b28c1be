//! Maxwell elements (a spring in series with a damper through a massless node, issue 19) against
//! independent computations: the state matrix written by hand (2n + 1 states), the closed-form
//! dynamic stiffness `k·c·jω/(k + c·jω)` inserted into the 2-DOF equations by hand, and the
//! time domain (exact discretisation of the state space) against that frequency response.

#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use faer::{c64, Mat};
use jounce::frequency::{
    Excitation, FrequencyResponse, FrfError, Method as FrfMethod, RoadSpeed, TrackCoupling,
};
use jounce::model::state_space::StateSpace;
use jounce::time::{Discretization, Hold};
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

/// States `[z_b, z_w, v_b, v_w, s]`, s the mount spring's compression (the damper's force is
/// k·s, pushing body up and wheel down; the compression rate of the branch is v_w − v_b).
fn hand_state_matrix() -> Mat<f64> {
    let mut a = Mat::<f64>::zeros(5, 5);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    // m_b z̈_b = −k_s (z_b − z_w) + k_m s
    a[(2, 0)] = -KS / MB;
    a[(2, 1)] = KS / MB;
    a[(2, 4)] = KM / MB;
    // m_w z̈_w = −k_s (z_w − z_b) − k_t z_w − k_m s
    a[(3, 0)] = KS / MW;
    a[(3, 1)] = -(KS + KT) / MW;
    a[(3, 4)] = -KM / MW;
    // ṡ = (v_w − v_b) − (k_m / c_m) s
    a[(4, 2)] = -1.0;
    a[(4, 3)] = 1.0;
    a[(4, 4)] = -KM / CM;
    a
}

fn sorted_eigenvalues(a: &Mat<f64>) -> Vec<c64> {
    let evd = a.eigen().unwrap();
    let mut v: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    v.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
    v
}

/// z_b / w from the 2-DOF equations with the branch's dynamic stiffness added to the spring's.
fn hand_body_per_road(omega: f64) -> c64 {
    let jw = c64::new(0.0, omega);
    let kd = c64::new(KS, 0.0) + (jw * (KM * CM)) / (jw * CM + KM);
    let z11 = kd - omega * omega * MB;
    let z22 = kd + KT - omega * omega * MW;
    let det = z11 * z22 - kd * kd;
    // [z11, −kd; −kd, z22] [zb; zw] = [0; k_t]
    kd * KT / det
}

#[test]
fn maxwell_state_matrix_and_modes_equal_the_hand_written_one() {
    let m = model();
    assert_eq!(m.n_dofs(), 2, "no helper DOF for the series node");
    assert_eq!(m.n_internal_states(), 1);
    let ss = StateSpace::from_model(&m).unwrap();
    assert_eq!(ss.a.nrows(), 5);
    assert_eq!(ss.state_names[4], "damper.spring_compression");
    // The branch adds nothing to K or C: K is the spring and the tyre only.
    assert!((m.stiffness()[(0, 0)] - KS).abs() < 1e-9 * KS);
    assert!(m.damping()[(0, 0)].abs() == 0.0);
    let want = sorted_eigenvalues(&hand_state_matrix());
    let got = sorted_eigenvalues(&ss.a);
    let scale = want.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).norm() < 1e-9 * scale, "{g} vs {w}");
    }
    // The modes study: each damped mode is one of the hand-written complex pairs.
    let modes = jounce::modal::modes(&m).unwrap();
    assert_eq!(modes.modes.len(), 2);
    for mode in &modes.modes {
        let fd = mode.damped_hz.expect("both modes underdamped");
        let zeta = mode.damping_ratio.unwrap();
        let hit = want.iter().filter(|l| l.im > 0.0).any(|l| {
            (l.im / (2.0 * PI) - fd).abs() < 1e-6 * fd && (-l.re / l.norm() - zeta).abs() < 1e-6
        });
        assert!(
            hit,
            "mode {fd} Hz ζ = {zeta} is not a root of the hand-written A: {want:?}"
        );
    }
}

fn road() -> Excitation {
    Excitation::Road {
        speed: RoadSpeed::Fixed(10.0),
        tracks: TrackCoupling::InPhase,
    }
}

#[test]
fn maxwell_frf_equals_the_closed_form_series_stiffness() {
    let m = model();
    let frf = FrequencyResponse::new(&m).unwrap();
    let body = m.channel("body.z").unwrap();
    let freqs: Vec<f64> = (0..200).map(|i| 0.05 * 1.04f64.powi(i)).collect();
    let r = frf
        .response(&road(), &[body], &freqs, FrfMethod::Auto)
        .unwrap();
    assert_eq!(r.method, FrfMethod::Direct);
    for (i, f) in freqs.iter().enumerate() {
        let want = hand_body_per_road(2.0 * PI * f);
        let got = r.values[0][i];
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
    }
    // The modal method refuses with the element's name instead of ignoring it.
    match frf.response(&road(), &[body], &freqs, FrfMethod::Modal) {
        Err(FrfError::SecondOrderOnly(names)) => assert_eq!(names, "damper"),
        other => panic!("expected a refusal, got {:?}", other.map(|r| r.method)),
    }
}

#[test]
fn maxwell_time_domain_steady_state_equals_the_frf() {
    let m = model();
    let ss = StateSpace::from_model(&m).unwrap();
    let (f, amp, dt) = (1.7, 0.01, 1e-3);
    let w = 2.0 * PI * f;
    let disc = Discretization::from_state_space(&ss, dt, Hold::First);
    let body = m.channel("body.z").unwrap();
    let acc = m.channel("body.z.acc").unwrap();
    let (cz, dz) = ss.output_row(body);
    let (ca, da) = ss.output_row(acc);
    let u = |t: f64| [amp * (w * t).sin(), amp * w * (w * t).cos()];
    let mut x = vec![0.0; 5];
    let mut next = vec![0.0; 5];
    let (mut zmax, mut amax) = (0.0f64, 0.0f64);
    let steps = (20.0 / dt) as usize;
    let dot = |c: &[f64], d: &[f64], x: &[f64], u: &[f64; 2]| -> f64 {
        c.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() + d[0] * u[0] + d[1] * u[1]
    };
    for k in 0..steps {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        disc.step(&x, &u(t0), &u(t1), &mut next);
        std::mem::swap(&mut x, &mut next);
        if t1 > 15.0 {
            zmax = zmax.max(dot(&cz, &dz, &x, &u(t1)).abs());
            amax = amax.max(dot(&ca, &da, &x, &u(t1)).abs());
        }
    }
    let h = hand_body_per_road(w).norm() * amp;
    assert!(
        (zmax - h).abs() < 5e-3 * h,
        "displacement {zmax} vs FRF {h}"
    );
    let ha = h * w * w;
    assert!(
        (amax - ha).abs() < 5e-3 * ha,
        "acceleration {amax} vs FRF {ha}"
    );
}

#[test]
fn second_order_only_paths_refuse_with_the_element() {
    use jounce::time::inputs::Inputs;
    use jounce::time::system::System;
    let m = model();
    let inputs = Inputs {
        road: None,
        forces: vec![],
    };
    // The compiled equations on [q; q̇] alone (the nonlinear sweeps' form) refuse the element;
    // the first-order form carries its state (tests/maxwell_time.rs).
    let err = System::new(&m, &inputs).unwrap_err();
    assert!(err.contains("Maxwell elements (damper)"), "{err}");
    let sys = System::first_order(&m, &inputs).unwrap();
    assert_eq!(sys.n_states(), 5);
    // Its force k·s is a channel on the internal state; deflection and rate are as any element's.
    let f = m
        .channel("damper.force")
        .expect("the Maxwell force channel");
    assert!(f.form.has_internal() && f.form.q.is_zero() && f.form.qd.is_zero());
    assert_eq!(f.form.s.get(0), KM);
    assert!(m.channel("damper.deflection").is_some());
}
