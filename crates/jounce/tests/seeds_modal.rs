//! Natural frequencies of the seed models against closed forms and published values.

use std::f64::consts::PI;

use jounce::modal::modes;
use jounce::model::presets;
use jounce::ride::corners::corner_estimates;
use jounce::units::{parse_quantity, Dimension};
use jounce::Model;

fn preset(name: &str) -> Model {
    presets::load(name)
        .expect("preset exists")
        .expect("preset is valid")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The course notes' characteristic equation, solved with the plain quadratic formula.
fn quarter_car_roots_hz(ms: f64, mus: f64, ks: f64, kt: f64) -> (f64, f64) {
    let a1 = ms * mus;
    let b1 = ms * ks + ms * kt + mus * ks;
    let c1 = ks * kt;
    let d = (b1 * b1 - 4.0 * a1 * c1).sqrt();
    let w1 = ((b1 - d) / (2.0 * a1)).sqrt();
    let w2 = ((b1 + d) / (2.0 * a1)).sqrt();
    (w1 / (2.0 * PI), w2 / (2.0 * PI))
}

#[test]
fn quarter_car_matches_characteristic_equation() {
    let (ms, mus, ks, kt) = (454.5, 45.45, 22_000.0, 176_000.0);
    let (f1, f2) = quarter_car_roots_hz(ms, mus, ks, kt);
    let r = modes(&preset("quarter-car")).unwrap();
    assert_eq!(r.modes.len(), 2);
    assert!(
        rel(r.modes[0].undamped_hz, f1) < 1e-9,
        "{} vs {f1}",
        r.modes[0].undamped_hz
    );
    assert!(
        rel(r.modes[1].undamped_hz, f2) < 1e-9,
        "{} vs {f2}",
        r.modes[1].undamped_hz
    );
    assert_eq!(r.modes[0].dominant_dof, "body.z");
    assert_eq!(r.modes[1].dominant_dof, "wheel.z");
}

#[test]
fn quarter_car_approximations_of_the_notes() {
    let (ms, mus, ks, kt) = (454.5, 45.45, 22_000.0, 176_000.0);
    let m = preset("quarter-car");
    let c = corner_estimates(&m);
    assert_eq!(c.len(), 1);
    let c = &c[0];
    let rr = ks * kt / (ks + kt);
    assert!(rel(c.ride_rate_n_per_m, rr) < 1e-12);
    // The static load on the suspension is the sprung weight; on the tyre, the total weight.
    assert!(rel(c.sprung_load_n, ms * m.gravity()) < 1e-9);
    assert!(rel(c.tire_load_n, (ms + mus) * m.gravity()) < 1e-9);
    assert!(rel(c.ride_hz, (rr / ms).sqrt() / (2.0 * PI)) < 1e-9);
    assert!(rel(c.wheel_hop_hz, ((ks + kt) / mus).sqrt() / (2.0 * PI)) < 1e-12);
    assert!(rel(c.suspension_only_hz, (ks / ms).sqrt() / (2.0 * PI)) < 1e-9);
    // fn = sqrt(g/Δ)/2π with Δ the static deflection.
    assert!(
        rel(
            c.ride_hz,
            (m.gravity() / c.static_deflection_m).sqrt() / (2.0 * PI)
        ) < 1e-12
    );
    let (f1, f2) = quarter_car_roots_hz(ms, mus, ks, kt);
    assert!(rel(c.quarter_car_hz[0], f1) < 1e-9 && rel(c.quarter_car_hz[1], f2) < 1e-9);
    // Printed in the notes: 1.045 Hz (approximate sprung) and 10.53 Hz (approximate wheel hop);
    // the stated parameters give 1.044 and 10.51 (see docs/validation.md).
    assert!(rel(c.ride_hz, 1.045) < 2e-3);
    assert!(rel(c.wheel_hop_hz, 10.53) < 3e-3);
}

#[test]
fn gillespie_mustang_in_us_units() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/gillespie-mustang.toml"
    );
    let m = Model::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let lbf_in = parse_quantity("1 lbf/in", Dimension::Stiffness).unwrap();
    let c = corner_estimates(&m);
    assert_eq!(c.len(), 2);
    let (front, rear) = (&c[0], &c[1]);
    // Eq. 5-8 in the book's units.
    let rr_f = 143.0 * 1198.0 / (143.0 + 1198.0);
    let rr_r = 100.0 * 1198.0 / (100.0 + 1198.0);
    assert!(rel(front.ride_rate_n_per_m / lbf_in, rr_f) < 1e-12);
    assert!(rel(rear.ride_rate_n_per_m / lbf_in, rr_r) < 1e-12);
    // Printed: 127 lb/in (127.75 truncated) and 92.3 lb/in.
    assert_eq!((front.ride_rate_n_per_m / lbf_in).floor(), 127.0);
    assert!(((rear.ride_rate_n_per_m / lbf_in) - 92.3).abs() < 0.05);
    // Eq. 5-9b with W = 957 / 730 lbf, g = 386.09 in/s²: printed 1.14 and 1.11 Hz.
    let g_in = 9.80665 / 0.0254;
    let fn_f = (rr_f * g_in / 957.0).sqrt() / (2.0 * PI);
    let fn_r = (rr_r * g_in / 730.0).sqrt() / (2.0 * PI);
    assert!(rel(front.ride_hz, fn_f) < 1e-9 && rel(rear.ride_hz, fn_r) < 1e-9);
    assert!((front.ride_hz - 1.14).abs() < 0.005, "{}", front.ride_hz);
    assert!((rear.ride_hz - 1.11).abs() < 0.005, "{}", rear.ride_hz);
    let lbf = parse_quantity("1 lbf", Dimension::Force).unwrap();
    assert!(rel(front.sprung_load_n / lbf, 957.0) < 1e-9);
}

#[test]
fn ten_dof_reproduces_the_papers_natural_frequencies() {
    let printed = [
        0.695, 0.823, 1.019, 1.068, 2.147, 2.524, 12.26, 12.26, 16.38, 16.38,
    ];
    let r = modes(&preset("full-car-10dof")).unwrap();
    assert_eq!(r.modes.len(), 10);
    for (m, p) in r.modes.iter().zip(printed) {
        assert!(
            rel(m.undamped_hz, p) < 2e-3,
            "{} Hz vs printed {p} Hz",
            m.undamped_hz
        );
    }
    // Lateral: four 5250 N/m springs on the 1100 kg body, uncoupled.
    let lateral = (4.0 * 5250.0 / 1100.0_f64).sqrt() / (2.0 * PI);
    assert!(rel(r.modes[0].undamped_hz, lateral) < 1e-9);
    assert_eq!(r.modes[0].dominant_dof, "body.y");
    let dominant: Vec<&str> = r.modes.iter().map(|m| m.dominant_dof.as_str()).collect();
    assert_eq!(
        &dominant[1..6],
        &[
            "body.roll",
            "body.z",
            "body.pitch",
            "seat_driver.z",
            "seat_passenger.z"
        ]
    );
}

#[test]
fn ten_dof_printed_table_values_cannot_give_the_printed_frequencies() {
    // Table 1 as printed: 1500 / 1700 N/m suspension springs.
    let src = presets::source("full-car-10dof")
        .unwrap()
        .replace("\"15 kN/m\"", "\"1500 N/m\"")
        .replace("\"17 kN/m\"", "\"1700 N/m\"");
    let r = modes(&Model::from_toml(&src).unwrap()).unwrap();
    let heave = r.modes.iter().find(|m| m.dominant_dof == "body.z").unwrap();
    assert!(heave.undamped_hz < 0.45, "heave {} Hz", heave.undamped_hz);
    // The wheel-hop pairs also move off 12.26 / 16.38 Hz.
    let top = r.modes.last().unwrap().undamped_hz;
    assert!(rel(top, 16.38) > 2e-2, "{top}");
}

#[test]
fn bounce_pitch_matches_two_by_two_closed_form_and_raos_values() {
    let (m, j, l1, l2, kf, kr): (f64, f64, f64, f64, f64, f64) =
        (1000.0, 810.0, 1.0, 1.5, 18_000.0, 22_000.0);
    // det([[kf+kr − mω², −kf l1 + kr l2], [same, kf l1² + kr l2² − Jω²]]) = 0
    let k11 = kf + kr;
    let k12 = -kf * l1 + kr * l2;
    let k22 = kf * l1 * l1 + kr * l2 * l2;
    let a = m * j;
    let b = -(k11 * j + k22 * m);
    let c = k11 * k22 - k12 * k12;
    let d = (b * b - 4.0 * a * c).sqrt();
    let w = [((-b - d) / (2.0 * a)).sqrt(), ((-b + d) / (2.0 * a)).sqrt()];
    let r = modes(&preset("bounce-pitch")).unwrap();
    for (mode, wk) in r.modes.iter().zip(w) {
        assert!(rel(mode.undamped_hz * 2.0 * PI, wk) < 1e-9);
    }
    // Rao prints ω1 = 5.8593 rad/s, ω2 = 9.4341 rad/s.
    assert!((r.modes[0].undamped_hz * 2.0 * PI - 5.8593).abs() < 1e-4);
    assert!((r.modes[1].undamped_hz * 2.0 * PI - 9.4341).abs() < 1e-4);
}

#[test]
fn single_dof_damped_values_are_exact() {
    let r = modes(&preset("sdof-base")).unwrap();
    let m = &r.modes[0];
    assert!(rel(m.undamped_hz, 1.5) < 1e-12);
    assert!(rel(m.damping_ratio.unwrap(), 0.1) < 1e-9);
    assert!(rel(m.damped_hz.unwrap(), 1.5 * (1.0 - 0.01f64).sqrt()) < 1e-9);
    assert!(r.proportional_damping);
}

#[test]
fn seven_dof_wheel_hop_and_corner_loads() {
    let m = preset("full-car-7dof");
    let c = corner_estimates(&m);
    assert_eq!(c.len(), 4);
    // Static sprung loads by the lever rule: M g b/(2(a+b)) front, M g a/(2(a+b)) rear.
    let (mass, a, b) = (1100.0, 1.2, 1.4);
    let front = mass * m.gravity() * b / (2.0 * (a + b));
    let rear = mass * m.gravity() * a / (2.0 * (a + b));
    assert!(rel(c[0].sprung_load_n, front) < 1e-9);
    assert!(rel(c[3].sprung_load_n, rear) < 1e-9);
    assert!(rel(c[0].tire_load_n, front + 25.0 * m.gravity()) < 1e-9);
}

#[test]
fn golden_car_has_the_astm_ratios() {
    let m = preset("golden-car");
    let ms = m.bodies()[m.body_index("body").unwrap()].mass;
    let mu = m.bodies()[m.body_index("wheel").unwrap()].mass;
    let kt = m.elements()[m.element_index("tire").unwrap()].stiffness;
    let susp = &m.elements()[m.element_index("susp").unwrap()];
    assert!(rel(susp.damping / ms, 6.0) < 1e-12);
    assert!(rel(kt / ms, 653.0) < 1e-12);
    assert!(rel(susp.stiffness / ms, 63.3) < 1e-12);
    assert!(rel(mu / ms, 0.15) < 1e-12);
    // Its two undamped frequencies follow the quarter-car characteristic equation.
    let (f1, f2) = quarter_car_roots_hz(ms, mu, susp.stiffness, kt);
    let r = modes(&m).unwrap();
    assert!(rel(r.modes[0].undamped_hz, f1) < 1e-9 && rel(r.modes[1].undamped_hz, f2) < 1e-9);
}
