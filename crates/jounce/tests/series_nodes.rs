//! Massless series nodes (`[[node]]`, issue 19): elements in series without a helper mass,
//! against independent results — two springs against the closed-form 2-DOF frequencies with
//! the series rate k₁k₂/(k₁ + k₂) written by hand; a spring and a damper through a node
//! against the Maxwell element of `examples/quarter-car-maxwell.toml` and its closed form; a
//! cushion over body tissue (two spring-dampers) against `Z₁Z₂/(Z₁ + Z₂)` in the frequency
//! domain and, through the time domain, against that FRF.

mod common;

use std::f64::consts::PI;

use faer::c64;
use jounce::frequency::{FrequencyResponse, Method as FrfMethod};
use jounce::model::state_space::StateSpace;
use jounce::road::shapes::Shape;
use jounce::time::inputs::{Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::simulate::{simulate, Method, SimSpec};
use jounce::Model;

use common::{load, quarter_car, road, KT, MB, MW};

const MAXWELL_QC: &str = include_str!("../../../examples/quarter-car-maxwell.toml");
const CUSHION: &str = include_str!("../../../examples/seat-cushion-node.toml");

fn sorted_eigenvalues(m: &Model) -> Vec<c64> {
    let ss = StateSpace::from_model(m).unwrap();
    let evd = ss.a.eigen().unwrap();
    let mut v: Vec<c64> = evd.S().column_vector().iter().copied().collect();
    v.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
    v
}

/// 30 kN/m and 90 kN/m in series through a node (the second written node → body with the
/// axis reversed, to exercise the orientation): the same 2 DOFs, no internal state, and the
/// undamped frequencies of the 2×2 problem with k = 22.5 kN/m solved in closed form.
#[test]
fn two_springs_through_a_node_are_one_series_spring() {
    let (k1, k2) = (30e3, 90e3);
    let m = load(&quarter_car(&format!(
        r#"
[[node]]
name = "mid"

[[element]]
name = "lower"
type = "spring"
from = "wheel"
to = "mid"
stiffness = "{k1} N/m"

[[element]]
name = "upper"
type = "spring"
from = "body"
to = "mid"
axis = [0.0, 0.0, -1.0]
stiffness = "{k2} N/m"
"#
    )));
    assert_eq!(m.n_dofs(), 2, "no DOF for the node");
    assert_eq!(m.n_internal_states(), 0, "springs only: no state");
    let k = k1 * k2 / (k1 + k2);
    // det(K − ω²M) = 0 for M = diag(mb, mw), K = [[k, −k], [−k, k + kt]].
    let (a, b, c) = (MB * MW, -(k * MW + (k + KT) * MB), k * KT);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let mut want =
        [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)].map(|w2: f64| w2.sqrt() / (2.0 * PI));
    want.sort_by(f64::total_cmp);
    let modes = jounce::modal::modes(&m).unwrap();
    assert_eq!(modes.modes.len(), 2);
    for (mode, w) in modes.modes.iter().zip(want) {
        assert!(
            (mode.undamped_hz - w).abs() < 1e-9 * w,
            "{} Hz vs {w} Hz",
            mode.undamped_hz
        );
    }
    // The equivalent element carries the node's name and the static load of the body.
    let e = &m.elements()[m.element_index("mid").unwrap()];
    assert!((e.stiffness - k).abs() < 1e-9 * k);
    assert!((e.static_force - MB * m.gravity()).abs() < 1e-6 * MB * m.gravity());
    assert!(m.channel("lower.force").is_none() && m.channel("mid.force").is_some());
}

/// The example's damper (wheel → node) and top-mount spring (node → body) through a node equal
/// its Maxwell element: the 5 state-space roots and the direct FRF of body.z to 1e-9.
#[test]
fn spring_and_damper_through_a_node_equal_the_maxwell_element() {
    let maxwell = load(MAXWELL_QC);
    let node = load(&quarter_car(
        r#"
[[element]]
name = "spring"
type = "spring"
from = "wheel"
to = "body"
stiffness = "22 kN/m"

[[node]]
name = "top"

[[element]]
name = "damper"
type = "damper"
from = "wheel"
to = "top"
damping = 1897.2717253993956

[[element]]
name = "mount"
type = "spring"
from = "top"
to = "body"
stiffness = "200 kN/m"
"#,
    ));
    assert_eq!(node.n_dofs(), 2);
    assert_eq!(node.n_internal_states(), 1);
    let (a, b) = (sorted_eigenvalues(&maxwell), sorted_eigenvalues(&node));
    assert_eq!(a.len(), 5);
    let scale = a.iter().map(|l| l.norm()).fold(0.0, f64::max);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).norm() < 1e-9 * scale, "{x} vs {y}");
    }
    let freqs: Vec<f64> = (0..120).map(|i| 0.1 * 1.05f64.powi(i)).collect();
    let resp = |m: &Model| {
        FrequencyResponse::new(m)
            .unwrap()
            .response(
                &road(),
                &[m.channel("body.z").unwrap()],
                &freqs,
                FrfMethod::Auto,
            )
            .unwrap()
    };
    let (ra, rb) = (resp(&maxwell), resp(&node));
    for (i, f) in freqs.iter().enumerate() {
        let (x, y) = (ra.values[0][i], rb.values[0][i]);
        assert!((x - y).norm() < 1e-9 * x.norm(), "{f} Hz: {x} vs {y}");
    }
}

// The cushion example's numbers, written out.
const M_OCC: f64 = 55.0;
const K_CUSH: f64 = 60e3;
const C_CUSH: f64 = 400.0;
const K_TISSUE: f64 = 150e3;
const C_TISSUE: f64 = 1500.0;

/// Occupant z per base z from the series dynamic stiffness `Z = Z₁Z₂/(Z₁ + Z₂)`:
/// `Z/(Z − ω²m)`.
fn occupant_per_base(omega: f64) -> c64 {
    let z1 = c64::new(K_CUSH, omega * C_CUSH);
    let z2 = c64::new(K_TISSUE, omega * C_TISSUE);
    let z = z1 * z2 / (z1 + z2);
    z / (z - omega * omega * M_OCC)
}

/// A cushion (spring-damper) over body tissue (spring-damper) through a node, on a shaker:
/// one DOF, one internal state (the node), the direct FRF equal to the closed form to 1e-9, and
/// a 3 Hz sine in the time domain (RK4) equal to that FRF in steady state within 0.5 %.
#[test]
fn cushion_over_tissue_through_a_node_equals_the_series_impedance() {
    let m = load(CUSHION);
    assert_eq!(m.n_dofs(), 1);
    assert_eq!(m.n_internal_states(), 1);
    // The node's state damps outside C: the modes are not proportionally damped.
    assert!(!jounce::modal::modes(&m).unwrap().proportional_damping);
    let frf = FrequencyResponse::new(&m).unwrap();
    let occ = m.channel("occupant.z").unwrap();
    let freqs: Vec<f64> = (0..150).map(|i| 0.2 * 1.04f64.powi(i)).collect();
    let r = frf
        .response(&road(), &[occ], &freqs, FrfMethod::Auto)
        .unwrap();
    for (i, f) in freqs.iter().enumerate() {
        let want = occupant_per_base(2.0 * PI * f);
        let got = r.values[0][i];
        assert!(
            (got - want).norm() < 1e-9 * want.norm(),
            "{f} Hz: {got} vs {want}"
        );
    }
    // Time domain: a 3 Hz base sine (10 m/s over 10/3 m), 8 s, the last 4 s (12 periods).
    let (f, amp) = (3.0, 0.005);
    let omega = 2.0 * PI * f;
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(Shape::Sine {
                wavelength: 10.0 / f,
                amplitude: amp,
            }),
            right: Profile::Flat,
            speed: SpeedProfile::Constant(10.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    let s = SimSpec {
        duration: 8.0,
        dt: 1e-4,
        output_dt: 1e-3,
        method: Method::Rk4,
        outputs: vec!["occupant.z".into()],
        initial: None,
        settling_band: 0.02,
    };
    let r = simulate(&m, &inputs, &s, &mut |_| {}).unwrap();
    let mut acc = c64::new(0.0, 0.0);
    let mut count = 0;
    for (t, y) in r.time.iter().zip(&r.values[0]) {
        if *t >= 4.0 - 1e-9 && *t < 8.0 - 1e-9 {
            acc += c64::cis(-omega * t) * *y;
            count += 1;
        }
    }
    let got = acc * (2.0 / count as f64);
    let want = c64::new(0.0, -1.0) * occupant_per_base(omega) * amp;
    assert!((got - want).norm() < 5e-3 * want.norm(), "{got} vs {want}");
}

fn error_of(text: &str) -> String {
    match Model::from_toml(text) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.render("model", text),
    }
}

#[test]
fn malformed_nodes_are_named() {
    let one = error_of(&quarter_car(
        r#"
[[node]]
name = "loose"

[[element]]
name = "spring"
type = "spring"
from = "wheel"
to = "loose"
stiffness = "22 kN/m"
"#,
    ));
    assert!(
        one.contains("node `loose` is joined by one element only (`spring`)"),
        "{one}"
    );
    let dampers = error_of(&quarter_car(
        r#"
[[element]]
name = "spring"
type = "spring"
from = "wheel"
to = "body"
stiffness = "22 kN/m"

[[node]]
name = "mid"

[[element]]
name = "d1"
type = "damper"
from = "wheel"
to = "mid"
damping = "1 kN*s/m"

[[element]]
name = "d2"
type = "damper"
from = "mid"
to = "body"
damping = "1 kN*s/m"
"#,
    ));
    assert!(
        dampers.contains("node `mid` is joined by dampers only (`d1`, `d2`)")
            && dampers.contains("singular"),
        "{dampers}"
    );
    let axes = error_of(&quarter_car(
        r#"
[[node]]
name = "mid"

[[element]]
name = "s1"
type = "spring"
from = "wheel"
to = "mid"
stiffness = "22 kN/m"

[[element]]
name = "s2"
type = "spring"
from = "mid"
to = "body"
axis = "x"
stiffness = "22 kN/m"
"#,
    ));
    assert!(axes.contains("act along different axes"), "{axes}");
}
