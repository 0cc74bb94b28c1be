//! Assembled matrices, channels and the state-space form against hand derivations.

use jounce::model::state_space::StateSpace;
use jounce::model::statics::static_state;
use jounce::model::{presets, Quantity};
use jounce::Model;

fn preset(name: &str) -> Model {
    presets::load(name).unwrap().unwrap()
}

#[test]
fn quarter_car_matrices_by_hand() {
    let m = preset("quarter-car");
    let (ms, mus, ks, kt, cs) = (454.5, 45.45, 22_000.0, 176_000.0, 1897.2717253993956);
    assert_eq!(m.dof_names(), ["body.z", "wheel.z"]);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    assert!(close(m.mass()[(0, 0)], ms) && close(m.mass()[(1, 1)], mus) && m.mass()[(0, 1)] == 0.0);
    assert!(close(m.stiffness()[(0, 0)], ks));
    assert!(close(m.stiffness()[(0, 1)], -ks) && close(m.stiffness()[(1, 0)], -ks));
    assert!(close(m.stiffness()[(1, 1)], ks + kt));
    assert!(close(m.damping()[(0, 0)], cs) && close(m.damping()[(1, 1)], cs));
    // Road drives the wheel through the tyre: Ku = [0, kt]ᵀ, no tyre damping.
    assert!(m.road_stiffness()[(0, 0)] == 0.0 && close(m.road_stiffness()[(1, 0)], kt));
    assert!(m.road_damping()[(1, 0)] == 0.0);
}

#[test]
fn pitch_arms_follow_iso_8855() {
    // Positive pitch lowers the nose: a front point at x = +a moves by −a·θ.
    let m = preset("half-car");
    let k = &m.stiffness();
    let (kf, kr, a, b) = (16812.0, 16812.0, 1.38, 1.36);
    let z = m.dof_index("body.z").unwrap();
    let p = m.dof_index("body.pitch").unwrap();
    let wf = m.dof_index("wheel_f.z").unwrap();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1.0);
    assert!(close(k[(z, p)], -kf * a + kr * b));
    assert!(close(k[(p, p)], kf * a * a + kr * b * b));
    assert!(close(k[(p, wf)], kf * a));
    let nose = m.channel("body.f.z").unwrap();
    assert!(close(nose.form.q[p], -a) && close(nose.form.q[z], 1.0));
}

#[test]
fn acceleration_channel_in_state_space_form() {
    // sdof: m z̈ = −k (z − w) − c (ż − ẇ)
    let m = preset("sdof-base");
    let ss = StateSpace::from_model(&m).unwrap();
    let (mass, k, c) = (250.0, 22206.609902451055, 471.23889803846896);
    let (cy, dy) = ss.output_row(m.channel("body.z.acc").unwrap());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
    assert!(close(cy[0], -k / mass) && close(cy[1], -c / mass));
    assert!(close(dy[0], k / mass) && close(dy[1], c / mass));
    // Element force in compression: F = k (w − z) + c (ẇ − ż).
    let f = m.channel("susp.force").unwrap();
    assert_eq!(f.quantity, Quantity::Force);
    assert!(close(f.form.q[0], -k) && close(f.form.w[0], k));
    assert!(close(f.form.qd[0], -c) && close(f.form.wd[0], c));
}

#[test]
fn channels_are_unique_and_named_by_the_scheme() {
    for name in presets::names() {
        let m = preset(name);
        let mut names: Vec<&str> = m.channels().iter().map(|c| c.name.as_str()).collect();
        names.sort();
        let before = names.len();
        names.dedup();
        assert_eq!(before, names.len(), "{name}: duplicate channel names");
    }
    let m = preset("full-car-10dof");
    for (ch, unit) in [
        ("body.z", "m"),
        ("body.z.acc", "m/s²"),
        ("body.pitch", "rad"),
        ("body.roll.vel", "rad/s"),
        ("wheel_fl.z", "m"),
        ("seat_driver.z.acc", "m/s²"),
        ("susp_fl.deflection", "m"),
        ("susp_fl.rate", "m/s"),
        ("tire_fl.force", "N"),
        ("body.seat_driver.z", "m"),
    ] {
        assert_eq!(m.channel(ch).map(|c| c.unit), Some(unit), "{ch}");
    }
}

#[test]
fn statics_balance_gravity() {
    for name in presets::names() {
        let m = preset(name);
        let s = static_state(&m).unwrap();
        // Road contacts carry the whole weight: the sum of the loads of elements that touch the
        // road equals Σ m g (all bodies have z and hang on vertical elements).
        let total: f64 = m.bodies().iter().map(|b| b.mass * m.gravity()).sum();
        let on_road: f64 = m
            .elements()
            .iter()
            .zip(&s.element_force)
            .filter(|(e, _)| e.road_gradient.iter().any(|h| *h != 0.0))
            .map(|(_, f)| f)
            .sum();
        assert!(
            (on_road - total).abs() < 1e-9 * total,
            "{name}: {on_road} vs {total}"
        );
        // Force balance with the element laws (nonlinear presets included): F_g − Σ g·F(g·q) = 0
        // to 1e-9 N, evaluated here from the laws, not from the solver's own residual.
        let n = m.n_dofs();
        for i in 0..n {
            let d = &m.dofs()[i];
            let mut r = if d.dof == jounce::model::Dof::Z {
                -m.bodies()[d.body].mass * m.gravity()
            } else {
                0.0
            };
            for e in m.elements() {
                let delta: f64 = e
                    .dof_gradient
                    .iter()
                    .zip(&s.displacement)
                    .map(|(g, q)| g * q)
                    .sum();
                r -= e.dof_gradient[i] * e.law.force(delta, 0.0);
            }
            assert!(r.abs() < 1e-9, "{name}: imbalance {r} N at {}", d.name);
        }
        // Linear presets without preload: also K q = F_g.
        if m.elements()
            .iter()
            .all(|e| e.law.is_linear() && e.law.preload == 0.0)
        {
            for i in 0..n {
                let kq: f64 = (0..n)
                    .map(|j| m.stiffness()[(i, j)] * s.displacement[j])
                    .sum();
                let d = &m.dofs()[i];
                let f = if d.dof == jounce::model::Dof::Z {
                    -m.bodies()[d.body].mass * m.gravity()
                } else {
                    0.0
                };
                assert!(
                    (kq - f).abs() < 1e-9 * total,
                    "{name}: residual at {}",
                    d.name
                );
            }
        }
    }
}

#[test]
fn weight_is_converted_with_the_models_gravity() {
    let src = r#"
[model]
gravity = "32.174 ft/s^2"
[[body]]
name = "b"
weight = "100 lbf"
dofs = ["z"]
[[element]]
name = "s"
type = "spring"
from = "ground"
to = "b"
stiffness = "10 lbf/in"
"#;
    let m = Model::from_toml(src).unwrap();
    let expect = 100.0 * 0.45359237 * 9.80665 / (32.174 * 0.3048);
    assert!((m.bodies()[0].mass - expect).abs() < 1e-9 * expect);
}

/// A stiffness too large to compute with overflows in `k·arm²`: the model is refused with the
/// reason, never assembled with infinite entries (found by `jounce-fuzz model`: it hit the
/// symmetry assertion, a panic).
#[test]
fn overflowing_values_are_refused_not_assembled() {
    let src = jounce::model::presets::source("half-car")
        .unwrap()
        .replace("stiffness = \"16812 N/m\"", "stiffness = 1e308");
    let e = jounce::Model::from_toml(&src).unwrap_err();
    assert!(e.message.contains("non-finite entry"), "{}", e.message);
    assert!(e.help.unwrap().contains("units and magnitudes"));
}

/// A 1e15 N/m tyre (a stiff link written as a spring) is a wide stiffness spread, not a rigid-body
/// mode: the model assembles, and its body mode is the rigid-tyre closed form √(ks/ms)/2π
/// (ride rate ks·kt/(ks+kt) = ks to 2e-11). Judged on ω² the check called it "no stiffness path
/// to ground", since the lowest ω² was below 1e-10 of the highest.
#[test]
fn stiffness_spread_is_not_a_rigid_body_mode() {
    let src = presets::source("quarter-car")
        .unwrap()
        .replace("stiffness = \"176 kN/m\"", "stiffness = 1e15");
    let m = Model::from_toml(&src).expect("a stiff tyre is a valid model");
    let modal = jounce::modal::modes(&m).unwrap();
    let body = (22_000.0f64 / 454.5).sqrt() / (2.0 * std::f64::consts::PI);
    let got = modal.modes[0].undamped_hz;
    assert!((got - body).abs() < 1e-3 * body, "{got} vs {body}");
}
