//! The numbers quoted in `docs/validation.md` that no other test asserts, each against jounce's
//! library computation, so the record cannot drift from the code. Where the record claims
//! agreement with a published value, the published value is written here as printed and the
//! agreement is asserted within the stated percentage (or to the printed digits); where it quotes
//! what jounce prints, the value is asserted to half a unit of the last quoted digit.
//!
//! One test per section of the record; the test names are the ones the record cites.

use std::f64::consts::PI;
use std::str::FromStr;

use jounce::comfort::iso2631_1985::{exceeded, Boundary, Direction};
use jounce::frequency::sweep::sinusoidal_road;
use jounce::frequency::{c64, Excitation, FrequencyResponse, Method, TrackCoupling};
use jounce::modal::{modes, ModeKind};
use jounce::model::presets;
use jounce::ride::corners::{corner_estimates, quarter_car_frequencies};
use jounce::time::inputs::Inputs;
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method as SimMethod, SimResult, SimSpec};
use jounce::units::{parse_quantity, Dimension};
use jounce::Model;

fn preset(name: &str) -> Model {
    presets::load(name)
        .expect("preset exists")
        .expect("preset is valid")
}

fn preset_edited(name: &str, edits: &[(&str, &str)]) -> Model {
    let mut src = presets::source(name).expect("preset exists").to_string();
    for (from, to) in edits {
        assert!(src.contains(from), "{name}: `{from}` not in the preset");
        src = src.replace(from, to);
    }
    Model::from_toml(&src).expect("edited preset is valid")
}

/// Unit of the last digit of a quoted number ("1.4243" → 1e-4, "1.49e-6" → 1e-8, "17" → 1).
fn last_digit(quoted: &str) -> (f64, f64) {
    let q = quoted.trim_start_matches(['−', '-']);
    let neg = q.len() != quoted.len();
    let (mant, exp) = match q.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (q, 0),
    };
    let decimals = mant.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let v: f64 = mant.parse::<f64>().unwrap() * 10f64.powi(exp);
    (if neg { -v } else { v }, 10f64.powi(exp - decimals))
}

/// `value` rounds to `quoted` (half a unit of its last digit, plus rounding slack).
fn quoted(what: &str, value: f64, quoted: &str) {
    let (q, u) = last_digit(quoted);
    assert!(
        (value - q).abs() <= 0.5 * u * (1.0 + 1e-9) + 1e-12 * q.abs(),
        "{what}: jounce {value} does not round to the quoted {quoted}"
    );
}

/// A number printed in a paper equals jounce's value rounded *or truncated* to the printed digits:
/// printed − ½ unit ≤ |value| < printed + 1 unit (on magnitudes, so signs truncate towards zero).
fn printed(what: &str, value: f64, printed: &str) {
    let (p, u) = last_digit(printed);
    let (v, p) = (value.abs(), p.abs());
    assert!(
        v >= p - 0.5 * u * (1.0 + 1e-9) && v < p + u,
        "{what}: jounce {value} neither rounds nor truncates to the printed {printed}"
    );
}

/// Within one unit of the printed value's last digit, either side.
fn within_one_unit(what: &str, value: f64, printed: &str) {
    let (p, u) = last_digit(printed);
    assert!(
        (value - p).abs() <= u * (1.0 + 1e-9),
        "{what}: {value} is more than one unit from the printed {printed}"
    );
}

/// The difference `100·(a/b − 1)` rounds to the quoted percentage.
fn percent(what: &str, a: f64, b: f64, quoted_pct: &str) {
    quoted(what, 100.0 * (a / b - 1.0), quoted_pct);
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn min(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::INFINITY, f64::min)
}

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
}

fn argmax(v: &[f64]) -> usize {
    (0..v.len()).fold(0, |b, i| if v[i] > v[b] { i } else { b })
}

/// The course notes' characteristic equation by the plain quadratic formula, Hz.
fn quarter_car_roots_hz(ms: f64, mus: f64, ks: f64, kt: f64) -> [f64; 2] {
    let (a, b, c) = (ms * mus, ms * ks + ms * kt + mus * ks, ks * kt);
    let d = (b * b - 4.0 * a * c).sqrt();
    [
        ((b - d) / (2.0 * a)).sqrt() / (2.0 * PI),
        ((b + d) / (2.0 * a)).sqrt() / (2.0 * PI),
    ]
}

// ---------------------------------------------------------------------------------------------
// Quarter car of the course notes (S0)

#[test]
fn quarter_car_record() {
    let m = preset("quarter-car");
    let body = &m.bodies()[m.body_index("body").unwrap()];
    let wheel = &m.bodies()[m.body_index("wheel").unwrap()];
    let ks = m.elements()[m.element_index("susp").unwrap()].stiffness;
    let kt = m.elements()[m.element_index("tire").unwrap()].stiffness;
    assert_eq!(
        (body.mass, wheel.mass, ks, kt),
        (454.5, 45.45, 22_000.0, 176_000.0)
    );
    let r = modes(&m).unwrap();
    let c = &corner_estimates(&m)[0];
    let (f1, f2) = (r.modes[0].undamped_hz, r.modes[1].undamped_hz);
    quoted("fn1 exact", f1, "1.0433");
    quoted("fn2 exact", f2, "10.5113");
    quoted("ride Hz", c.ride_hz, "1.044");
    quoted("RR", c.ride_rate_n_per_m, "19555.6");
    quoted("wheel hop Hz", c.wheel_hop_hz, "10.50");
    // Against the notes' printed values.
    percent("fn1 vs S0", f1, 1.045, "-0.16");
    percent("fn2 vs S0", f2, 10.54, "-0.27");
    percent("fn-s vs S0", c.ride_hz, 1.045, "-0.10");
    percent("fn-us vs S0", c.wheel_hop_hz, 10.53, "-0.24");
    // The notes' ω do not satisfy their equation with the listed parameters.
    quoted(
        "ω1²ω2²·ms·mus",
        6.563f64.powi(2) * 66.19f64.powi(2) * 454.5 * 45.45 / 1e9,
        "3.90",
    );
    quoted("ks·kt", ks * kt / 1e9, "3.872");
    // 1000 lb and 100 lb converted exactly: closed form, and jounce's own corner formula.
    let exact = quarter_car_roots_hz(453.59, 45.359, ks, kt);
    quoted("fn1, 453.59 kg", exact[0], "1.0444");
    quoted("fn2, 45.359 kg", exact[1], "10.522");
    let lib = quarter_car_frequencies(453.59, 45.359, ks, kt);
    assert!((lib[0] / exact[0] - 1.0).abs() < 1e-12 && (lib[1] / exact[1] - 1.0).abs() < 1e-12);
    assert!(
        exact[0] < 1.045 && exact[1] < 10.54,
        "still short of the printed values"
    );
}

// ---------------------------------------------------------------------------------------------
// Gillespie's Mustang (S2)

#[test]
fn mustang_record() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/gillespie-mustang.toml"
    );
    let m = Model::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let lbf_in = parse_quantity("1 lbf/in", Dimension::Stiffness).unwrap();
    quoted("N/m per lbf/in", lbf_in, "175.127");
    let c = corner_estimates(&m);
    let (front, rear) = (&c[0], &c[1]);
    quoted("front RR", front.ride_rate_n_per_m, "22372.6");
    quoted("rear RR", rear.ride_rate_n_per_m, "16163.5");
    quoted(
        "front RR lbf/in",
        front.ride_rate_n_per_m / lbf_in,
        "127.75",
    );
    quoted("rear RR lbf/in", rear.ride_rate_n_per_m / lbf_in, "92.30");
    quoted("front ride Hz", front.ride_hz, "1.143");
    quoted("rear ride Hz", rear.ride_hz, "1.112");
    quoted("front 2-DOF", front.quarter_car_hz[0], "1.142");
    quoted("rear 2-DOF", rear.quarter_car_hz[0], "1.111");
    let r = modes(&m).unwrap();
    quoted("mode 1 (rear)", r.modes[0].undamped_hz, "1.1115");
    quoted("mode 2 (front)", r.modes[1].undamped_hz, "1.1420");
    // Gillespie's 0.159·√(RR·g/W) in his units (g = 386.09 in/s²).
    let g_in = 9.80665 / 0.0254;
    let rr_f = 143.0 * 1198.0 / (143.0 + 1198.0);
    let rr_r = 100.0 * 1198.0 / (100.0 + 1198.0);
    quoted("g in/s²", g_in, "386.09");
    let est_f = 0.159 * (rr_f * g_in / 957.0_f64).sqrt();
    let est_r = 0.159 * (rr_r * g_in / 730.0_f64).sqrt();
    quoted("0.159 front", est_f, "1.141");
    quoted("0.159 rear", est_r, "1.111");
    // Both readings round to the printed 1.14 and 1.11 Hz.
    for (v, p) in [
        (est_f, "1.14"),
        (front.ride_hz, "1.14"),
        (est_r, "1.11"),
        (rear.ride_hz, "1.11"),
    ] {
        quoted("Gillespie's printed fn", v, p);
    }
}

// ---------------------------------------------------------------------------------------------
// 10-DOF full car: Table 1 as printed, seat positions, Table 2

#[test]
fn printed_table_1_stiffness() {
    let m = preset_edited(
        "full-car-10dof",
        &[
            ("\"15 kN/m\"", "\"1500 N/m\""),
            ("\"17 kN/m\"", "\"1700 N/m\""),
        ],
    );
    let r = modes(&m).unwrap();
    let by = |dof: &str| r.modes.iter().find(|md| md.dominant_dof == dof).unwrap();
    for (dof, hz) in [
        ("body.roll", "0.2683"),
        ("body.z", "0.3423"),
        ("body.pitch", "0.3531"),
    ] {
        let md = by(dof);
        quoted(dof, md.undamped_hz, hz);
        assert_eq!(md.kind, ModeKind::Overdamped, "{dof}");
    }
    quoted("rear wheel hop", by("wheel_rl.z").undamped_hz, "11.9030");
    quoted("front wheel hop", by("wheel_fl.z").undamped_hz, "15.9632");
    // The wheel-hop frequencies fix the suspension rates (body still): ks = m·ω² − kt.
    let ks = |mass: f64, f: f64| mass * (2.0 * PI * f).powi(2) - 250_000.0;
    quoted("front ks", ks(25.0, 16.38), "14806");
    quoted("rear ks", ks(45.0, 12.26), "17026");
}

#[test]
fn seat_position_readings() {
    let printed_hz = [
        0.695, 0.823, 1.019, 1.068, 2.147, 2.524, 12.26, 12.26, 16.38, 16.38,
    ];
    let worst = |driver: [f64; 2], rear: [f64; 2]| {
        let m = preset_edited(
            "full-car-10dof",
            &[
                (
                    "seat_driver = [0.25, 0.3, 0.0]",
                    &format!("seat_driver = [{:?}, {:?}, 0.0]", driver[0], driver[1]),
                ),
                (
                    "seat_passenger = [-1.4, 0.0, 0.0]",
                    &format!("seat_passenger = [{:?}, {:?}, 0.0]", rear[0], rear[1]),
                ),
                (
                    "cg = [0.25, 0.3, 0.2]",
                    &format!("cg = [{:?}, {:?}, 0.2]", driver[0], driver[1]),
                ),
                (
                    "cg = [-1.4, 0.0, 0.2]",
                    &format!("cg = [{:?}, {:?}, 0.2]", rear[0], rear[1]),
                ),
            ],
        );
        let r = modes(&m).unwrap();
        r.modes
            .iter()
            .zip(printed_hz)
            .map(|(md, p)| 100.0 * (md.undamped_hz / p - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let (d, e, b) = (0.25, 0.3, 1.4);
    quoted("(+d, +e), (−b, 0)", worst([d, e], [-b, 0.0]), "0.097");
    quoted("(+d, −e), (−b, 0)", worst([d, -e], [-b, 0.0]), "0.097");
    quoted("(+e, +d), (−b, 0)", worst([e, d], [-b, 0.0]), "0.39");
    quoted("(+d, +e), (−d, 0)", worst([d, e], [-d, 0.0]), "12.1");
    quoted("(+d, +e), (−d, −e)", worst([d, e], [-d, -e]), "12.3");
    quoted("both at the CG", worst([0.0, 0.0], [0.0, 0.0]), "13.5");
    // The preset's undamped frequencies as the mode table prints them.
    let r = modes(&preset("full-car-10dof")).unwrap();
    let table = [
        "0.6954", "0.8238", "1.0199", "1.0683", "2.1479", "2.5249", "12.2604", "12.2639",
        "16.3866", "16.3882",
    ];
    for (md, q) in r.modes.iter().zip(table) {
        quoted("undamped Hz", md.undamped_hz, q);
    }
    quoted(
        "lateral closed form",
        (4.0 * 5250.0 / 1100.0_f64).sqrt() / (2.0 * PI),
        "0.6954",
    );
}

#[test]
fn table_2_poles_undamped_and_pole_moduli() {
    let r = modes(&preset("full-car-10dof")).unwrap();
    assert_eq!(r.modes.len(), 10);
    assert!(!r.proportional_damping);
    // S1 Table 2, rows 1–10 as printed.
    let eig = [
        ("-50.1732", "85.2545"),
        ("-50.0541", "88.7848"),
        ("-27.9950", "67.9251"),
        ("-27.9130", "70.9737"),
        ("-2.9204", "15.1975"),
        ("-1.2065", "13.2896"),
        ("-3.7684", "5.9332"),
        ("-2.9495", "6.2609"),
        ("-2.0384", "4.8773"),
        ("0.0000", "4.3693"),
    ];
    let und_rad = [
        "4.3693", "5.1761", "6.4079", "6.7125", "13.4955", "15.8647", "77.0346", "77.0564",
        "102.96", "102.97",
    ];
    let und_hz = [
        "0.695", "0.823", "1.019", "1.068", "2.147", "2.524", "12.26", "12.26", "16.38", "16.38",
    ];
    let damped_rad = [
        "4.369", "5.286", "6.92", "7.0288", "13.344", "15.4755", "73.468", "76.265", "98.92",
        "101.922",
    ];
    let damped_hz = [
        "0.6954", "0.841", "1.1015", "1.118", "2.123", "2.463", "11.692", "12.138", "15.744",
        "16.221",
    ];
    // Eigenvalue column: the upper-half-plane poles in the reverse of jounce's mode order,
    // every one rounding to the printed four decimals.
    for (row, (re, im)) in eig.iter().enumerate() {
        let md = &r.modes[9 - row];
        let pole = md.poles.iter().find(|p| p[1] > 0.0).unwrap();
        quoted("Re λ", pole[0], re);
        quoted("Im λ", pole[1], im);
    }
    // Undamped columns: jounce's modes in order.
    for (row, md) in r.modes.iter().enumerate() {
        printed("undamped rad/s", 2.0 * PI * md.undamped_hz, und_rad[row]);
        printed("undamped Hz", md.undamped_hz, und_hz[row]);
    }
    // Damped columns: |λ| and |λ|/2π of the same poles, sorted ascending by |λ|.
    let mut by_modulus: Vec<usize> = (0..10).collect();
    by_modulus.sort_by(|a, b| {
        r.modes[*a]
            .pole_hz
            .unwrap()
            .total_cmp(&r.modes[*b].pole_hz.unwrap())
    });
    assert_eq!(by_modulus, [0, 1, 2, 3, 4, 5, 7, 6, 9, 8]);
    let ours_rad = [
        "4.3693", "5.2861", "6.9208", "7.0288", "13.3443", "15.4755", "73.4680", "76.2653",
        "98.9226", "101.9223",
    ];
    let ours_hz = [
        "0.6954", "0.8413", "1.1015", "1.1187", "2.1238", "2.4630", "11.6928", "12.1380",
        "15.7440", "16.2214",
    ];
    for (row, k) in by_modulus.iter().enumerate() {
        let md = &r.modes[*k];
        let pole = md.poles.iter().find(|p| p[1] > 0.0).unwrap();
        let modulus = pole[0].hypot(pole[1]);
        assert!((modulus / (2.0 * PI) / md.pole_hz.unwrap() - 1.0).abs() < 1e-12);
        printed("damped rad/s", modulus, damped_rad[row]);
        printed("damped Hz", md.pole_hz.unwrap(), damped_hz[row]);
        quoted("|λ| rad/s", modulus, ours_rad[row]);
        quoted("|λ|/2π Hz", md.pole_hz.unwrap(), ours_hz[row]);
    }
    // |λ| of the rear wheel-hop pair as the text rounds them (mode 8, mode 7).
    let rad = |k: usize| 2.0 * PI * r.modes[k].pole_hz.unwrap();
    quoted("|λ| mode 8", rad(7), "73.47");
    quoted("|λ| mode 7", rad(6), "76.27");
    // The roll mode: |λ|/2π above the undamped frequency with positive damping.
    let roll = &r.modes[1];
    assert_eq!(roll.dominant_dof, "body.roll");
    assert!(roll.pole_hz.unwrap() > roll.undamped_hz && roll.damping_ratio.unwrap() > 0.0);
    quoted("roll damping ratio", roll.damping_ratio.unwrap(), "0.386");
    // Π|λ|² = det K / det M = Π ωn², whatever the damping: the ratios |λ|/ωn multiply to 1.
    let ratio: Vec<f64> = r
        .modes
        .iter()
        .map(|md| md.pole_hz.unwrap() / md.undamped_hz)
        .collect();
    assert!((ratio.iter().product::<f64>() - 1.0).abs() < 1e-12);
    for (k, q) in [(1, "1.0212"), (2, "1.0800"), (3, "1.0471")] {
        quoted("|λ|/ωn above 1", ratio[k], q);
    }
    quoted("lateral |λ|/ωn", ratio[0], "1");
    quoted("lowest of the others", min(&ratio[4..]), "0.9534");
    quoted("highest of the others", max(&ratio[4..]), "0.9900");
    assert!(r.modes.iter().all(|md| md.damping_ratio.unwrap() >= 0.0));
    // Im λ/2π and damping ratios as the mode table prints them.
    let damped = [
        "0.6954", "0.7762", "0.9964", "0.9443", "2.1151", "2.4188", "11.2958", "10.8106",
        "14.1305", "13.5687",
    ];
    let zeta = [
        "0.000", "0.386", "0.426", "0.536", "0.090", "0.189", "0.366", "0.381", "0.491", "0.507",
    ];
    for (k, md) in r.modes.iter().enumerate() {
        quoted("damped Hz", md.damped_hz.unwrap(), damped[k]);
        quoted("damping ratio", md.damping_ratio.unwrap(), zeta[k]);
    }
}

// ---------------------------------------------------------------------------------------------
// 10-DOF on the sinusoidal road (S1 Table 3)

const DOFS: [&str; 10] = [
    "body.y",
    "body.z",
    "body.roll",
    "body.pitch",
    "wheel_fl.z",
    "wheel_fr.z",
    "wheel_rl.z",
    "wheel_rr.z",
    "seat_driver.z",
    "seat_passenger.z",
];

/// Speeds 1, 2, …, 300 km/h in m/s (the paper's grid, as the record argues).
fn speeds_1_to(top_kmh: usize) -> Vec<f64> {
    (1..=top_kmh).map(|v| v as f64 / 3.6).collect()
}

/// (min, max, mean) in the record's units (mm for displacements, rad for angles).
fn stats(amplitude: &[f64], name: &str) -> (f64, f64, f64) {
    let s = if name.ends_with("roll") || name.ends_with("pitch") {
        1.0
    } else {
        1e3
    };
    let a: Vec<f64> = amplitude.iter().map(|x| x * s).collect();
    (min(&a), max(&a), mean(&a))
}

#[test]
fn table_3_road_as_stated() {
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let chans: Vec<_> = DOFS.iter().map(|c| m.channel(c).unwrap()).collect();
    let v = speeds_1_to(300);
    let r = sinusoidal_road(&frf, 4.5, 0.05, &v, TrackCoupling::InPhase, &chans).unwrap();
    let st: Vec<(f64, f64, f64)> = r
        .outputs
        .iter()
        .map(|o| stats(&o.amplitude, &o.name))
        .collect();
    // The sweep library agrees with its own statistics.
    assert!((r.outputs[4].stats.min * 1e3 - st[4].0).abs() < 1e-12);
    let rec: [(&str, [&str; 3]); 9] = [
        ("body.z", ["1.4243", "23.5952", "5.1187"]),
        ("body.roll", ["1.5e-6", "0.0058", "0.00037"]),
        ("body.pitch", ["0.0017", "0.0555", "0.0119"]),
        ("wheel_fl.z", ["40.7853", "58.5035", "53.6044"]),
        ("wheel_fr.z", ["40.7840", "58.4983", "53.6079"]),
        ("wheel_rl.z", ["26.6647", "73.2795", "55.8336"]),
        ("wheel_rr.z", ["26.6656", "73.2814", "55.8279"]),
        ("seat_driver.z", ["0.0315", "101.4484", "6.6532"]),
        ("seat_passenger.z", ["0.0435", "106.8935", "14.7132"]),
    ];
    for (name, q) in rec {
        let k = DOFS.iter().position(|d| *d == name).unwrap();
        quoted(&format!("{name} min"), st[k].0, q[0]);
        quoted(&format!("{name} max"), st[k].1, q[1]);
        quoted(&format!("{name} mean"), st[k].2, q[2]);
    }
    assert_eq!(st[0], (0.0, 0.0, 0.0), "lateral");
    // As the CLI table prints roll (4 decimals).
    quoted("roll min (table)", st[2].0, "0.0000");
    quoted("roll mean (table)", st[2].2, "0.0004");
    // Verdicts against the paper's printed row.
    let (bz, roll, pitch, drv) = (st[1], st[2], st[3], st[8]);
    percent("body mean", bz.2, 5.101, "0.3");
    percent("body max", bz.1, 24.38, "-3.2");
    percent("body min", bz.0, 1.257, "13");
    percent("roll max", roll.1, 0.00667, "-13");
    percent("roll mean", roll.2, 0.000455, "-19");
    percent("pitch max", pitch.1, 0.040, "39");
    percent("driver max", drv.1, 116.8, "-13");
    percent("driver mean", drv.2, 8.375, "-21");
    // Front wheels reproduced: each statistic within half a unit of the printed digits … or,
    // for the mean (which depends on the grid), within 0.02 %.
    let fl = st[4];
    printed("front min", fl.0, "40.78");
    printed("front max", fl.1, "58.5");
    assert!((fl.2 / 53.61 - 1.0).abs() < 2e-4, "front mean {}", fl.2);
    // Rear wheels: every statistic 2.42 × the paper's; ratios paper/jounce.
    let rl = st[6];
    quoted("rear min ratio", 11.02 / rl.0, "0.4133");
    quoted("rear max ratio", 30.29 / rl.1, "0.4133");
    quoted("rear mean ratio", 23.08 / rl.2, "0.4134");
    for (a, p) in [(rl.0, 11.02), (rl.1, 30.29), (rl.2, 23.08)] {
        quoted("rear ×", a / p, "2.42");
    }
    // Passenger: max 2.0 ×, mean 2.3 × the paper's.
    quoted("passenger max ×", st[9].1 / 53.31, "2.0");
    quoted("passenger mean ×", st[9].2 / 6.331, "2.3");
    // Where the maxima and minima sit.
    let kmh = |i: usize| v[i] * 3.6;
    assert_eq!(kmh(argmax(&r.outputs[8].amplitude)).round(), 34.0, "driver");
    assert_eq!(kmh(argmax(&r.outputs[4].amplitude)).round(), 178.0, "front");
    assert_eq!(kmh(argmax(&r.outputs[6].amplitude)).round(), 159.0, "rear");
    let body = &r.outputs[1].amplitude;
    assert_eq!(
        body.iter().cloned().fold(f64::INFINITY, f64::min),
        body[299]
    );
    quoted("2.1 Hz at 34 km/h", 34.0 / 3.6 / 4.5, "2.1");
    quoted("front max at 11.0 Hz", 178.0 / 3.6 / 4.5, "11.0");
    quoted("rear max at 9.8 Hz", 159.0 / 3.6 / 4.5, "9.8");
    // The front-wheel minimum is reached at the top speed and tells where the sweep ended.
    let wheel = [m.channel("wheel_fl.z").unwrap()];
    let at = |kmh: f64| {
        let r = sinusoidal_road(
            &frf,
            4.5,
            0.05,
            &[kmh / 3.6],
            TrackCoupling::InPhase,
            &wheel,
        );
        r.unwrap().outputs[0].amplitude[0] * 1e3
    };
    let to200 = sinusoidal_road(
        &frf,
        4.5,
        0.05,
        &speeds_1_to(200),
        TrackCoupling::InPhase,
        &wheel,
    )
    .unwrap();
    quoted(
        "front min to 200 km/h",
        to200.outputs[0].stats.min * 1e3,
        "50.01",
    );
    quoted("18 Hz on 4.5 m", 18.0 * 4.5 * 3.6, "291.6");
    quoted("291.6 km/h in Hz", 291.6 / 3.6 / 4.5, "18.0");
    quoted("front range", fl.1 - fl.0, "17.7182");
    quoted(
        "driver max at km/h",
        kmh(argmax(&r.outputs[8].amplitude)),
        "34",
    );
    quoted("front at 291.6 km/h", at(291.6), "42.6");
    quoted("front at 300 km/h", at(300.0), "40.7853");
    quoted("front at 300.5 km/h", at(300.5), "40.6777");
    quoted("28 Hz in km/h", 28.0 * 4.5 * 3.6, "453.6");
    quoted("front at 28 Hz", at(453.6), "18.1443");
    quoted("300 km/h in Hz", 300.0 / 3.6 / 4.5, "18.5");
    let from0: Vec<f64> = (0..=300).map(|v| v as f64 / 3.6).collect();
    let r0 = sinusoidal_road(&frf, 4.5, 0.05, &from0, TrackCoupling::InPhase, &wheel).unwrap();
    quoted(
        "front mean, grid from 0 km/h",
        mean(&r0.outputs[0].amplitude) * 1e3,
        "53.5924",
    );
    quoted("300 km/h in Hz", 300.0 / 3.6 / 4.5, "18.52");
    let c = corner_estimates(&m);
    quoted("front wheel hop", c[0].wheel_hop_hz, "16.39");
    // Quasi-static heave: 50 mm·|1.4 + 1.2·e^{−j208°}|/2.6.
    let th = 2.0 * PI * 2.6 / 4.5;
    quoted("delay phase °", th.to_degrees(), "208");
    let closed = 50.0 * ((1.4 + 1.2 * th.cos()).hypot(1.2 * th.sin())) / 2.6;
    quoted("quasi-static heave, closed form", closed, "12.66");
    let r0 = sinusoidal_road(
        &frf,
        4.5,
        0.05,
        &[0.0],
        TrackCoupling::InPhase,
        &[m.channel("body.z").unwrap()],
    )
    .unwrap();
    quoted(
        "heave at 0 km/h",
        r0.outputs[0].amplitude[0] * 1e3,
        "12.6587",
    );
}

/// Amplitudes (record units) of every DOF with the rear road input `r` × the front one, from
/// jounce's single-contact responses: 0.05·|H_fl + H_fr + r·(H_rl + H_rr)|.
fn with_rear_input(frf: &FrequencyResponse, m: &Model, freqs: &[f64], r: c64) -> Vec<Vec<f64>> {
    let chans: Vec<_> = DOFS.iter().map(|c| m.channel(c).unwrap()).collect();
    let contact = |name: &str| {
        let i = m.contacts().iter().position(|c| c.name == name).unwrap();
        frf.response(&Excitation::Contact(i), &chans, freqs, Method::Auto)
            .unwrap()
    };
    let (fl, fr, rl, rr) = (contact("fl"), contact("fr"), contact("rl"), contact("rr"));
    (0..DOFS.len())
        .map(|o| {
            let s = if DOFS[o].ends_with("roll") || DOFS[o].ends_with("pitch") {
                0.05
            } else {
                50.0
            };
            (0..freqs.len())
                .map(|k| {
                    let h =
                        fl.values[o][k] + fr.values[o][k] + r * (rl.values[o][k] + rr.values[o][k]);
                    s * (h.re * h.re + h.im * h.im).sqrt()
                })
                .collect()
        })
        .collect()
}

/// Table 3 with the rear input H·(cos θ − sin θ)·sin ωt, θ = 2π·L/λ the wheelbase phase: what
/// H·sin(ωt − θ) = H·(sin ωt·cos θ − cos ωt·sin θ) becomes with sin ωt written for cos ωt.
#[test]
fn table_3_with_the_rear_input_cos_minus_sin() {
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let freqs: Vec<f64> = speeds_1_to(300).iter().map(|v| v / 4.5).collect();
    let theta = 2.0 * PI * 2.6 / 4.5;
    quoted("θ °", theta.to_degrees(), "208");
    quoted("cos θ", theta.cos(), "-0.88295");
    quoted("sin θ", theta.sin(), "-0.46947");
    let slip = theta.cos() - theta.sin();
    quoted("cos θ − sin θ", slip, "-0.41348");
    quoted("cos θ − sin θ", slip, "-0.4135");
    let a = with_rear_input(&frf, &m, &freqs, c64::new(slip, 0.0));
    let st = |name: &str| {
        let k = DOFS.iter().position(|d| *d == name).unwrap();
        (min(&a[k]), max(&a[k]), mean(&a[k]))
    };
    // The paper's Table 3 (S1), min / max / mean / range as printed; the pitch mean (0.0008) is
    // left out: it is below the printed minimum.
    let paper: [(&str, [&str; 4]); 8] = [
        ("body.z", ["1.257", "24.38", "5.101", "23.12"]),
        ("body.roll", ["1.4e-6", "0.00667", "0.000455", "0.00667"]),
        ("wheel_fl.z", ["40.78", "58.5", "53.61", "17.72"]),
        ("wheel_fr.z", ["40.78", "58.5", "53.61", "17.72"]),
        ("wheel_rl.z", ["11.02", "30.29", "23.08", "19.26"]),
        ("wheel_rr.z", ["11.03", "30.29", "23.08", "19.27"]),
        ("seat_driver.z", ["0.030", "116.8", "8.375", "116.8"]),
        ("seat_passenger.z", ["0.017", "53.31", "6.331", "53.29"]),
    ];
    // Every printed value is jounce's rounded or truncated to the printed digits (as in Table 2).
    // The paper's z3 is the right rear wheel, z4 the left: with the preset's driver on the left
    // (y = +0.3 m) jounce's sides are the mirror image, so z3 is compared with `wheel_rl.z`.
    for (name, p) in paper {
        let (lo, hi, mu) = st(name);
        printed(&format!("{name} min"), lo, p[0]);
        printed(&format!("{name} max"), hi, p[1]);
        printed(&format!("{name} mean"), mu, p[2]);
        printed(&format!("{name} range"), hi - lo, p[3]);
    }
    let (plo, phi, pmu) = st("body.pitch");
    printed("pitch min", plo, "0.0014");
    printed("pitch max", phi, "0.040");
    printed("pitch range", phi - plo, "0.0386");
    // The values the paper truncates, as the record quotes them.
    quoted("pitch min", plo, "0.00146");
    quoted("pitch range", phi - plo, "0.03869");
    quoted("roll max", st("body.roll").1, "0.006676");
    quoted("passenger min", st("seat_passenger.z").0, "0.01797");
    assert!(pmu > 10.0 * 0.0008, "pitch mean {pmu}");
    assert_eq!(st("body.y"), (0.0, 0.0, 0.0));
    // The record's right-hand column.
    let rec: [(&str, [&str; 3]); 9] = [
        ("body.z", ["1.257", "24.38", "5.101"]),
        ("body.roll", ["1.49e-6", "0.00668", "0.000455"]),
        ("body.pitch", ["0.0015", "0.0401", "0.0085"]),
        ("wheel_fl.z", ["40.784", "58.505", "53.612"]),
        ("wheel_rl.z", ["11.0248", "30.286", "23.079"]),
        ("wheel_rr.z", ["11.0254", "30.294", "23.081"]),
        ("seat_driver.z", ["0.0307", "116.79", "8.375"]),
        ("seat_passenger.z", ["0.0180", "53.31", "6.331"]),
        ("body.y", ["0", "0", "0"]),
    ];
    for (name, q) in rec {
        let (lo, hi, mu) = st(name);
        quoted(&format!("{name} min"), lo, q[0]);
        quoted(&format!("{name} max"), hi, q[1]);
        quoted(&format!("{name} mean"), mu, q[2]);
    }
    // The off-centre driver seat makes the rear minima differ by 0.01 mm as printed, larger on
    // the side away from the driver; with the driver on the right (y = −0.3 m) the two swap, so
    // the paper's larger z4 (left) says its driver sits on the right.
    assert!(st("wheel_rr.z").0 > st("wheel_rl.z").0);
    let mirrored = preset_edited(
        "full-car-10dof",
        &[
            (
                "seat_driver = [0.25, 0.3, 0.0]",
                "seat_driver = [0.25, -0.3, 0.0]",
            ),
            ("cg = [0.25, 0.3, 0.2]", "cg = [0.25, -0.3, 0.2]"),
        ],
    );
    let mfrf = FrequencyResponse::new(&mirrored).unwrap();
    let b = with_rear_input(&mfrf, &mirrored, &freqs, c64::new(slip, 0.0));
    let (rl, rr) = (6, 7);
    assert_eq!(DOFS[rl], "wheel_rl.z");
    assert!((min(&b[rl]) - st("wheel_rr.z").0).abs() < 1e-9);
    assert!((min(&b[rr]) - st("wheel_rl.z").0).abs() < 1e-9);
    quoted("driver on the right: left rear min", min(&b[rl]), "11.0254");
    // The driver's amplitude at 34 km/h is the paper's 116.8 mm.
    let drv = &a[8];
    assert_eq!(argmax(drv), 33);
    quoted("driver at 34 km/h", drv[33], "116.8");
    // The fitted factor: r = −0.4134 + 0.0024i is a least-squares minimum of the relative errors
    // of the maxima and means (pitch mean excluded) — no neighbour 0.0005 away does better.
    let targets: [(&str, f64, f64); 7] = [
        ("body.z", 24.38, 5.101),
        ("body.roll", 0.00667, 0.000455),
        ("body.pitch", 0.040, f64::NAN),
        ("wheel_fl.z", 58.5, 53.61),
        ("wheel_rl.z", 30.29, 23.08),
        ("seat_driver.z", 116.8, 8.375),
        ("seat_passenger.z", 53.31, 6.331),
    ];
    let objective = |r: c64| {
        let a = with_rear_input(&frf, &m, &freqs, r);
        targets
            .iter()
            .map(|(name, mx, mu)| {
                let k = DOFS.iter().position(|d| d == name).unwrap();
                let e_max = max(&a[k]) / mx - 1.0;
                let e_mean = if mu.is_nan() {
                    0.0
                } else {
                    mean(&a[k]) / mu - 1.0
                };
                e_max * e_max + e_mean * e_mean
            })
            .sum::<f64>()
    };
    let best = c64::new(last_digit("-0.4134").0, last_digit("0.0024").0);
    let f0 = objective(best);
    for (dre, dim) in [(5e-4, 0.0), (-5e-4, 0.0), (0.0, 5e-4), (0.0, -5e-4)] {
        let f = objective(best + c64::new(dre, dim));
        assert!(f > f0, "neighbour ({dre}, {dim}) fits better: {f} < {f0}");
    }
    quoted("|r|", best.re.hypot(best.im), "0.4134");
    quoted("arg r °", best.im.atan2(best.re).to_degrees(), "179.7");
    // The true road: |r| = 1 at 208°, far from the fit.
    assert!(
        objective(c64::new(
            (-2.0 * PI * 2.6 / 4.5).cos(),
            -(2.0 * PI * 2.6 / 4.5_f64).sin()
        )) > 100.0 * f0
    );
    quoted("rear input mm", -50.0 * slip, "20.7");
    // The fit and the slip agree to the fit's resolution.
    assert!((best - c64::new(slip, 0.0)).norm() < 5e-3);
}

// ---------------------------------------------------------------------------------------------
// Seed S0's 1-DOF random example

#[test]
fn s0_random_example_record() {
    let v = 30.0 / 3.6;
    let s_omega = 100.0 / (2.0 * PI * v); // mm²/(rad/s)
    quoted("Sg(ω)", s_omega, "1.910");
    // |H|² of the base-excited 1-DOF from jounce's frequency response (road contact → body.z).
    let h2 = |m: &Model, omega: &[f64]| -> Vec<f64> {
        let frf = FrequencyResponse::new(m).unwrap();
        let f: Vec<f64> = omega.iter().map(|w| w / (2.0 * PI)).collect();
        let r = frf
            .response(
                &Excitation::Contact(0),
                &[m.channel("body.z").unwrap()],
                &f,
                Method::Auto,
            )
            .unwrap();
        r.values[0]
            .iter()
            .map(|h| h.re * h.re + h.im * h.im)
            .collect()
    };
    let grid = |to: f64, step: f64| -> Vec<f64> {
        let n = (to / step).round() as usize;
        (0..=n).map(|i| i as f64 * step).collect()
    };
    let trapezoid = |w: &[f64], y: &[f64]| -> f64 {
        (1..w.len())
            .map(|i| 0.5 * (y[i] + y[i - 1]) * (w[i] - w[i - 1]))
            .sum()
    };
    let m = preset("sdof-base");
    let fine = grid(20.0, 1e-3);
    let var = trapezoid(&fine, &h2(&m, &fine)) * s_omega;
    quoted("σ² 0–20 rad/s", var, "145.79");
    quoted("σ", var.sqrt(), "12.07");
    quoted("12.25²", 12.25 * 12.25, "150.06");
    percent("printed above the integral", 12.25 * 12.25, var, "2.9");
    // Regular grids: the trapezoid rule and rectangle sums give less, not more.
    let mut rect = Vec::new();
    for (step, q) in [(2.0, "138.3"), (1.0, "145.3"), (0.5, "145.8")] {
        let w = grid(20.0, step);
        let y: Vec<f64> = h2(&m, &w).iter().map(|h| h * s_omega).collect();
        quoted(&format!("trapezoid, step {step}"), trapezoid(&w, &y), q);
        let left: f64 = y[..y.len() - 1].iter().sum::<f64>() * step;
        let right: f64 = y[1..].iter().sum::<f64>() * step;
        rect.extend([left, right]);
    }
    quoted("rectangle sums, lowest", min(&rect), "136.5");
    quoted("rectangle sums, highest", max(&rect), "146.2");
    assert!(max(&rect) < 150.0);
    // Band to 20 Hz (125.7 rad/s), and the infinite band in closed form.
    quoted("20 Hz in rad/s", 20.0 * 2.0 * PI, "125.7");
    let to_20hz = grid(40.0 * PI, 1e-3);
    quoted(
        "σ² 0–20 Hz",
        trapezoid(&to_20hz, &h2(&m, &to_20hz)) * s_omega,
        "146.97",
    );
    let (wn, zeta) = (2.0 * PI * 1.5, 0.1);
    quoted(
        "σ² infinite band",
        PI * wn * (1.0 + 4.0 * zeta * zeta) * s_omega / (4.0 * zeta),
        "147.03",
    );
    // What would give 150 mm² over 0–20 rad/s: ζ = 0.0970, or V = 29.16 km/h.
    let c = 471.238_898_038_468_96_f64;
    let damped = preset_edited(
        "sdof-base",
        &[(
            "damping = 471.23889803846896",
            &format!("damping = {:?}", c * 0.970),
        )],
    );
    let var_z = trapezoid(&fine, &h2(&damped, &fine)) * s_omega;
    quoted("σ² with ζ = 0.0970", var_z, "150.0");
    let v_needed = 30.0 * var / 150.0; // σ² ∝ 1/V for a white Sg(ω)
    quoted("V for 150 mm²", v_needed, "29.16");
}

// ---------------------------------------------------------------------------------------------
// Seeds S1/S4: seats against the ISO 2631:1985 FDP boundaries

#[test]
fn seat_comfort_record() {
    let m = preset("full-car-10dof");
    let frf = FrequencyResponse::new(&m).unwrap();
    let names = ["seat_driver.z.acc", "seat_passenger.z.acc", "seat_driver.z"];
    let chans: Vec<_> = names.iter().map(|c| m.channel(c).unwrap()).collect();
    let v = speeds_1_to(200);
    let r = sinusoidal_road(&frf, 4.5, 0.05, &v, TrackCoupling::InPhase, &chans).unwrap();
    let (drv, pas) = (&r.outputs[0], &r.outputs[1]);
    let (kd, kp) = (argmax(&drv.amplitude), argmax(&pas.amplitude));
    quoted(
        "km/h of the driver's largest acceleration",
        v[kd] * 3.6,
        "34",
    );
    quoted(
        "km/h of the passenger's largest acceleration",
        v[kp] * 3.6,
        "36",
    );
    quoted("driver peak", drv.amplitude[kd], "17.6414");
    quoted("passenger peak", pas.amplitude[kp], "19.4154");
    quoted("driver RMS", drv.rms[kd], "12.47");
    quoted("passenger RMS", pas.rms[kp], "13.73");
    quoted("driver RMS (table)", drv.rms[kd], "12.5");
    quoted("passenger RMS (table)", pas.rms[kp], "13.7");
    quoted("34 km/h", r.frequency_hz[kd], "2.10");
    quoted("36 km/h", r.frequency_hz[kp], "2.22");
    quoted(
        "driver amplitude at 34 km/h",
        r.outputs[2].amplitude[33] * 1e3,
        "101.4484",
    );
    // FDP boundaries from the reference's a_p (24 h 0.14, 1 h 1.18, 1 min 2.80 m/s²), written here
    // independently of jounce's table: a_p·√(4/f) below 4 Hz, a_p above … within 1–80 Hz.
    let fdp = |ap: f64, f: f64| {
        if f < 4.0 {
            ap * (4.0 / f).sqrt()
        } else if f <= 8.0 {
            ap
        } else {
            ap * f / 8.0
        }
    };
    let range = |rms: &[f64], ap: f64| -> (usize, usize) {
        let over: Vec<usize> = (0..v.len())
            .filter(|&i| {
                (1.0..=80.0).contains(&r.frequency_hz[i]) && rms[i] > fdp(ap, r.frequency_hz[i])
            })
            .map(|i| i + 1)
            .collect();
        let (a, b) = (over[0], *over.last().unwrap());
        assert_eq!(over.len(), b - a + 1, "one contiguous range");
        (a, b)
    };
    for (rms, ap, from, to) in [
        (&drv.rms, 0.14, "17", "200"),
        (&drv.rms, 1.18, "21", "43"),
        (&drv.rms, 2.80, "27", "40"),
        (&pas.rms, 0.14, "17", "200"),
        (&pas.rms, 1.18, "17", "173"),
        (&pas.rms, 2.80, "22", "86"),
    ] {
        let (a, b) = range(rms, ap);
        quoted("FDP exceeded from km/h", a as f64, from);
        quoted("FDP exceeded to km/h", b as f64, to);
    }
    // jounce's boundary table agrees at the driver's resonance.
    assert_eq!(
        exceeded(
            Boundary::Fdp,
            Direction::Vertical,
            r.frequency_hz[kd],
            drv.rms[kd]
        )
        .len(),
        9
    );
    // Below 16 km/h the excitation is under 1 Hz.
    assert!(r.frequency_hz[15] < 1.0 && r.frequency_hz[16] > 1.0);
    // The paper's 116.8 mm at the seat resonance.
    let a = (2.0 * PI * 2.1_f64).powi(2) * 0.1168 / 2f64.sqrt();
    quoted("RMS of 116.8 mm at 2.1 Hz", a, "14.4");
    quoted("1 min FDP at 2.1 Hz", fdp(2.8, 2.1), "3.86");
    quoted("times the 1 min FDP", a / fdp(2.8, 2.1), "3.7");
    quoted("24 h FDP at 2.1 Hz", fdp(0.14, 2.1), "0.193");
    quoted("times the 24 h FDP", a / fdp(0.14, 2.1), "74");
}

// ---------------------------------------------------------------------------------------------
// S0 `mkbg`

fn mkbg_run(m: &Model, method: SimMethod) -> SimResult {
    let inch = 0.0254;
    let inputs = Inputs::shape_road(
        jounce::road::shapes::Shape::Sine {
            wavelength: 2.0 * inch,
            amplitude: inch,
        },
        1.0,
        2.0 * inch,
    );
    let spec = SimSpec {
        duration: 8.0,
        dt: 1e-3,
        output_dt: 1e-3,
        method,
        outputs: vec!["support.load".into()],
        initial: None,
        settling_band: 0.02,
    };
    simulate(m, &inputs, &spec, &mut |_| {}).unwrap()
}

#[test]
fn mkbg_record() {
    let m = preset("mkbg");
    assert_eq!(m.gravity(), 9.80665);
    quoted("m·g", 10.0 * m.gravity(), "98.0665");
    let rk4 = mkbg_run(&m, SimMethod::Rk4);
    let s = &rk4.stats[0];
    quoted("min", s.min, "97.418760");
    quoted("max", s.max, "98.719676");
    quoted("rms", s.rms, "98.059924");
    quoted("peak to peak", s.peak_to_peak, "1.300917");
    assert!(s.min > 97.0 && s.max < 99.0, "the slides' 97 … 99 N");
    for method in [
        SimMethod::Exact,
        SimMethod::Dopri5(Tolerance::default()),
        SimMethod::Central,
    ] {
        let o = &mkbg_run(&m, method).stats[0];
        assert!(
            (o.min - s.min).abs() < 1e-6 && (o.max - s.max).abs() < 1e-6,
            "{}: {} … {}",
            method.name(),
            o.min,
            o.max
        );
    }
    // With the seed's g = 9.81 m/s².
    let seed_g = preset_edited(
        "mkbg",
        &[("[model]\n", "[model]\ngravity = \"9.81 m/s^2\"\n")],
    );
    assert_eq!(seed_g.gravity(), 9.81);
    quoted("m·g, seed", 10.0 * seed_g.gravity(), "98.1");
    let s81 = mkbg_run(&seed_g, SimMethod::Rk4);
    let s81 = &s81.stats[0];
    quoted("min, g = 9.81", s81.min, "97.452260");
    quoted("max, g = 9.81", s81.max, "98.753176");
    quoted("peak to peak, g = 9.81", s81.peak_to_peak, "1.300917");
    quoted("shift", s81.min - s.min, "0.0335");
    quoted("shift", s81.max - s.max, "0.0335");
    // Closed-form remarks: 1 Hz base, 0.225 Hz natural frequency, ζ, k·zgo.
    let (mass, k, b): (f64, f64, f64) = (10.0, 20.0, 0.1);
    quoted("fn", (k / mass).sqrt() / (2.0 * PI), "0.225");
    quoted("ζ", b / (2.0 * (k * mass).sqrt()), "0.0035");
    quoted("k·zgo", k * 0.0254, "0.51");
}

// ---------------------------------------------------------------------------------------------
// Other presets

#[test]
fn other_presets_record() {
    // Rao's two-DOF bounce-pitch example: ω printed 5.8593 and 9.4341 rad/s.
    let r = modes(&preset("bounce-pitch")).unwrap();
    printed("bounce ω", 2.0 * PI * r.modes[0].undamped_hz, "5.8593");
    printed("pitch ω", 2.0 * PI * r.modes[1].undamped_hz, "9.4341");
    // The half car's 1500 N·s/m per axle: damping ratios of its body modes.
    let h = modes(&preset("half-car")).unwrap();
    assert_eq!(h.modes[0].dominant_dof, "body.z");
    assert_eq!(h.modes[1].dominant_dof, "body.pitch");
    quoted(
        "half-car heave ζ",
        h.modes[0].damping_ratio.unwrap(),
        "0.304",
    );
    quoted(
        "half-car pitch ζ",
        h.modes[1].damping_ratio.unwrap(),
        "0.362",
    );
}

// ---------------------------------------------------------------------------------------------
// IRI of a sinusoid: ASTM E1926's sample interpolation

#[test]
fn iri_sinusoid_record() {
    let m = preset("golden-car");
    let frf = FrequencyResponse::new(&m).unwrap();
    let rate = m.channel("susp.rate").unwrap();
    let v = 80.0 / 3.6;
    let (lambda, a) = (1.3, 0.002);
    // The steady suspension rate is |H_rate(V/λ)|·A·MA, MA the moving average's gain; the mean
    // of |sinusoid| is 2/π of its amplitude.
    let h = frf
        .response(
            &Excitation::Contact(0),
            &[rate],
            &[v / lambda],
            Method::Direct,
        )
        .unwrap()
        .values[0][0]
        .norm();
    let shortfall = |dx: f64| {
        let n = (3000.0 / dx) as usize;
        let z: Vec<f64> = (0..n)
            .map(|i| a * (2.0 * PI * i as f64 * dx / lambda).sin())
            .collect();
        let r = jounce::ride::iri::iri(&z, dx, Some(500.0)).unwrap();
        let k = (0.25 / dx).round();
        let ma = ((PI * k * dx / lambda).sin() / (k * (PI * dx / lambda).sin())).abs();
        let expect = 1000.0 * (2.0 / PI) * h * a * ma / v;
        100.0 * (1.0 - r.segments.last().unwrap().2 / expect)
    };
    quoted("shortfall at dx = 0.05 m", shortfall(0.05), "0.9");
    assert!(shortfall(0.01).abs() < 0.2, "{}", shortfall(0.01));
    let x = PI * 0.05 / lambda;
    quoted("sinc² loss", 100.0 * (1.0 - (x.sin() / x).powi(2)), "0.5");
}

// ---------------------------------------------------------------------------------------------
// Measured profiles (tests/data/profiles)

fn measured(file: &str, resample: Option<f64>) -> jounce::road::profile::UniformProfile {
    let path = format!(
        "{}/../../tests/data/profiles/{file}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    jounce::road::profile::ProfileData::parse(&text)
        .unwrap()
        .uniform(resample)
        .unwrap()
}

#[test]
fn measured_profiles_record() {
    use jounce::study::road::{ClassifyRequest, IriRequest};
    let a = measured("measured_profile_1.txt", None);
    quoted("length", a.x[a.x.len() - 1] - a.x[0], "544");
    quoted("dx", a.dx, "0.25");
    let ca = ClassifyRequest.run(&a).unwrap();
    assert_eq!(ca.class, 'B');
    quoted("Gd(n0) 1e-6 m³", ca.gd_n0 * 1e6, "49.7");
    quoted("w free", ca.w_free, "2.29");
    quoted("RMS in band mm", ca.rms_band_m * 1e3, "9.87");
    quoted("RMS all mm", ca.rms_m * 1e3, "300.9");
    let b = measured("measured_profile_2.txt", Some(0.25));
    let cb = ClassifyRequest.run(&b).unwrap();
    assert_eq!(cb.class, 'B');
    quoted("Gd(n0) resampled", cb.gd_n0 * 1e6, "42.8");
    quoted("RMS in band resampled", cb.rms_band_m * 1e3, "9.85");
    let ia = IriRequest {
        segment: Some(100.0),
    }
    .run(&a)
    .unwrap();
    quoted("IRI", ia.iri_m_per_km, "3.335");
    let seg: Vec<f64> = ia.tracks[0].1.segments.iter().map(|s| s.2).collect();
    quoted("IRI per 100 m, lowest", min(&seg), "2.442");
    quoted("IRI per 100 m, highest", max(&seg), "4.672");
    let ib = IriRequest { segment: None }.run(&b).unwrap();
    quoted("IRI resampled", ib.iri_m_per_km, "3.118");
    // Elevations are absolute (583 m).
    quoted("first elevation m", a.tracks[0].1[0], "583");
}

/// The measured profile through the golden car: mean |suspension rate| / V against the IRI.
#[test]
fn measured_profile_simulation_record() {
    use jounce::study::road::IriRequest;
    use jounce::study::simulate::{MeasuredProfile, RoadSpec, SimulateRequest};
    let a = measured("measured_profile_1.txt", None);
    let iri = IriRequest { segment: None }.run(&a).unwrap().iri_m_per_km;
    let mut req = SimulateRequest::new(24.4);
    req.road = Some(RoadSpec::Measured(MeasuredProfile {
        x0: a.x[0],
        dx: a.dx,
        tracks: vec![a.tracks[0].1.clone()],
    }));
    req.start = 478.0;
    req.speed = Some("80km/h".parse().unwrap());
    req.outputs = vec!["susp.rate".into()];
    let r = req.run(&preset("golden-car"), &mut |_| {}).unwrap();
    let rate = &r.runs[0].record.values[0];
    let v = 80.0 / 3.6;
    let got = 1e3 * rate.iter().map(|x| x.abs()).sum::<f64>() / rate.len() as f64 / v;
    quoted("mean |rate| / V", got, "3.356");
    quoted("IRI", iri, "3.335");
    percent("apart", got, iri, "0.6");
}

// ---------------------------------------------------------------------------------------------
// Comfort: weighting filters, vector sum, simulated channels

#[test]
fn comfort_record() {
    use jounce::comfort::filter::WeightingFilter;
    use jounce::comfort::weighting::Weighting;
    // Worst |digital/analog − 1| over 0.5–80 Hz of every weighting, and whether each stays in
    // ISO 8041's +12 % / −11 %.
    let worst = |fs: f64| {
        let mut worst: f64 = 0.0;
        let mut ok = true;
        for w in [
            Weighting::Wk,
            Weighting::Wd,
            Weighting::Wc,
            Weighting::We,
            Weighting::Wj,
            Weighting::Wb,
        ] {
            let filt = WeightingFilter::new(w, fs).unwrap();
            for i in 0..=400 {
                let f = 0.5 * 160f64.powf(i as f64 / 400.0);
                let r = filt.response(f).norm() / w.magnitude(f);
                worst = worst.max((r - 1.0).abs());
                ok &= r < 1.12 && r > 0.89;
            }
        }
        (100.0 * worst, ok)
    };
    let (w1k, ok1k) = worst(1000.0);
    let (w400, ok400) = worst(400.0);
    let (_, ok350) = worst(350.0);
    assert!(ok1k && ok400 && !ok350);
    for (fs, within) in [("400", true), ("350", false)] {
        assert_eq!(worst(last_digit(fs).0).1, within, "{fs} Hz");
    }
    // The lowest whole-hertz rate that keeps every weighting in tolerance, and its worst error.
    let lowest = (300..=400).map(f64::from).find(|fs| worst(*fs).1).unwrap();
    assert!(!worst(lowest - 1.0).1);
    quoted("lowest rate within tolerance", lowest, "368");
    quoted("worst at the lowest rate %", worst(lowest).0, "11.0");
    quoted("367 Hz fails", lowest - 1.0, "367");
    quoted("worst at 1 kHz %", w1k, "1.4");
    quoted("worst at 400 Hz %", w400, "9.2");
    // Wk at 4 Hz as the table prints it.
    quoted("Wk(4 Hz)", Weighting::Wk.magnitude(4.0), "0.967");
    // Running RMS falls to 10 % after 2τ·ln 10.
    quoted("2τ ln 10", 2.0 * 10f64.ln(), "4.61");
    let v = jounce::comfort::metrics::vector_sum(&[(1.4, 0.35), (1.4, 0.28), (1.0, 0.62)]);
    quoted("vector sum", v, "0.882");
}

#[test]
fn simulated_comfort_record() {
    use jounce::study::comfort::{ChannelComfort as Model, ComfortRoad, ModelComfortRequest};
    use jounce::study::simulate::{ComfortOptions, SimulateRequest};
    let m = preset("full-car-10dof");
    let mut req = SimulateRequest::new(30.0);
    req.road = Some("sine:wavelength=4.5m,amplitude=50mm".parse().unwrap());
    req.speed = Some("36km/h".parse().unwrap());
    req.outputs = vec!["seat_driver.z.acc".into()];
    req.comfort = Some(ComfortOptions {
        weighting: None,
        skip: 10.0,
    });
    let r = req.run(&m, &mut |_| {}).unwrap();
    let c = &r.runs[0].comfort[0].metrics;
    quoted("a_w time domain", c.a_w, "5.922");
    quoted("crest", c.crest_factor, "1.41");
    let freq = ModelComfortRequest {
        channels: vec!["seat_driver.z.acc".into()],
        road: "sine:wavelength=4.5m,amplitude=50mm".parse().unwrap(),
        speeds: vec![10.0],
        weighting: None,
    }
    .run(&m)
    .unwrap();
    let Model::Sine(s) = &freq.channels[0].1 else {
        panic!("sine road")
    };
    quoted("a_w frequency domain", s.points[0].a_w, "5.925");
    quoted("apart %", 100.0 * (1.0 - c.a_w / s.points[0].a_w), "0.06");
    quoted("2.2 Hz", s.points[0].frequency_hz, "2.2");
    // Random road, class C, independent tracks, 80 km/h, 400 s, seed 7 (5 s left out, as the
    // CLI test): time domain against the spectral path.
    let mut rnd = SimulateRequest::new(400.0);
    rnd.road = Some("iso8608:C".parse().unwrap());
    rnd.seed = 7;
    rnd.speed = Some("80km/h".parse().unwrap());
    rnd.outputs = vec!["seat_driver.z.acc".into()];
    rnd.comfort = Some(ComfortOptions {
        weighting: None,
        skip: 5.0,
    });
    let t = rnd.run(&m, &mut |_| {}).unwrap().runs[0].comfort[0]
        .metrics
        .a_w;
    quoted("a_w random, time domain", t, "0.606");
    let spec = ModelComfortRequest {
        channels: vec!["seat_driver.z.acc".into()],
        road: ComfortRoad::from_str("iso8608:C").unwrap(),
        speeds: vec![80.0 / 3.6],
        weighting: None,
    }
    .run(&m)
    .unwrap();
    let Model::Random(sp) = &spec.channels[0].1 else {
        panic!("random road")
    };
    quoted("a_w random, spectral", sp.per_speed[0].a_w, "0.601");
    percent("apart", t, sp.per_speed[0].a_w, "0.9");
    // The same road under both tracks.
    rnd.tracks = jounce::road::synth::TrackModel::Identical;
    let same = rnd.run(&m, &mut |_| {}).unwrap().runs[0].comfort[0]
        .metrics
        .a_w;
    quoted("a_w random, identical tracks", same, "0.82");
}

// ---------------------------------------------------------------------------------------------
// Benchmark W3 (nonlinear 7-DOF)

#[test]
fn w3_record() {
    let m = preset("full-car-7dof-nonlinear");
    // The workload's chirp: 20 mm, 0.5 → 10 Hz over 200 s at 20 m/s, right track × 0.8.
    let inputs = Inputs::chirp_road(0.02, 0.5, 10.0, 200.0, 20.0, 0.8);
    let corners = ["fl", "fr", "rl", "rr"];
    let mut outputs = vec!["body.z".to_string()];
    outputs.extend(corners.iter().map(|c| format!("tire_{c}.load")));
    let run = |method: SimMethod| {
        let spec = SimSpec {
            duration: 200.0,
            dt: 1e-3,
            output_dt: 1e-3,
            method,
            outputs: outputs.clone(),
            initial: None,
            settling_band: 0.02,
        };
        simulate(&m, &inputs, &spec, &mut |_| {}).unwrap()
    };
    // (method, heave min / max mm, lift-off % FL FR RL RR, peak tire force N FL FR RL RR)
    type Quoted = (
        SimMethod,
        [&'static str; 2],
        [&'static str; 4],
        [&'static str; 4],
    );
    let cases: [Quoted; 2] = [
        (
            SimMethod::Rk4,
            ["-24.38", "24.37"],
            ["4.84", "1.10", "15.40", "10.62"],
            ["7735", "6776", "9042", "8232"],
        ),
        (
            SimMethod::Dopri5(Tolerance::default()),
            ["-24.378", "24.373"],
            ["4.841", "1.103", "15.395", "10.617"],
            ["7735.2", "6776.1", "9041.8", "8232.0"],
        ),
    ];
    // The independent Python DOP853 reference (rtol 1e-10), as BENCHMARKS.md records it.
    let python: ([&str; 2], [&str; 4], [&str; 4]) = (
        ["-24.378", "24.373"],
        ["4.841", "1.103", "15.395", "10.617"],
        ["7735.2", "6776.1", "9041.8", "8232.0"],
    );
    // The workload text.
    let workload: ([&str; 4], [&str; 4]) = (
        ["4.8", "1.1", "15.4", "10.6"],
        ["7736", "6777", "9044", "8234"],
    );
    for (method, heave, lift, peak) in cases {
        let r = run(method);
        let name = method.name();
        quoted(&format!("{name} heave min"), r.stats[0].min * 1e3, heave[0]);
        quoted(&format!("{name} heave max"), r.stats[0].max * 1e3, heave[1]);
        within_one_unit(
            "heave vs the workload's ±24.4",
            -r.stats[0].min * 1e3,
            "24.4",
        );
        within_one_unit(
            "heave vs the workload's ±24.4",
            r.stats[0].max * 1e3,
            "24.4",
        );
        for k in 0..4 {
            let load = &r.values[1 + k];
            let off = 100.0 * load.iter().filter(|f| **f <= 0.0).count() as f64 / load.len() as f64;
            let top = r.stats[1 + k].max;
            quoted(&format!("{name} lift-off {}", corners[k]), off, lift[k]);
            quoted(&format!("{name} peak {}", corners[k]), top, peak[k]);
            if name == "dopri5" {
                quoted("vs Python lift-off", off, python.1[k]);
                quoted("vs Python peak", top, python.2[k]);
            }
            quoted("vs the workload's lift-off", off, workload.0[k]);
            if k < 2 {
                // The front peaks are less than 1 N below the workload's.
                within_one_unit("vs the workload's front peak", top, workload.1[k]);
                assert!(top < last_digit(workload.1[k]).0);
            } else {
                // The rear peaks are 2 N below the workload's.
                let (p, _) = last_digit(workload.1[k]);
                quoted("rear peak below the workload's", p - top, "2");
            }
        }
        if name == "dopri5" {
            quoted("vs Python heave", r.stats[0].min * 1e3, python.0[0]);
            quoted("vs Python heave", r.stats[0].max * 1e3, python.0[1]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// S3: 10 cm step, damping swept

#[test]
fn s3_step_record() {
    let step = Inputs::shape_road(
        jounce::road::shapes::Shape::Ramp {
            height: 0.1,
            length: 0.0,
            at: 1.0,
        },
        1.0,
        10.0,
    );
    let spec = SimSpec {
        duration: 8.0,
        dt: 1e-3,
        output_dt: 1e-3,
        method: SimMethod::Exact,
        outputs: vec!["body.z".into()],
        initial: None,
        settling_band: 0.02,
    };
    // (damping, peak m, overshoot %, settling s); None: not settled in 8 s.
    type Row = (f64, &'static str, Option<(&'static str, &'static str)>);
    let check = |what: &str, m: &Model, rows: &[Row]| {
        for (c, peak, settled) in rows {
            let r = simulate(m, &step, &spec, &mut |_| {}).unwrap();
            let st = &r.stats[0];
            quoted(&format!("{what} {c} peak"), st.max, peak);
            let final_ok = (st.final_value - 0.1).abs() < 0.002;
            match settled {
                Some((over, settle)) => {
                    assert!(final_ok, "{what} {c}: final {}", st.final_value);
                    let o = st.overshoot_percent.unwrap();
                    quoted(&format!("{what} {c} overshoot"), o, over);
                    quoted(
                        &format!("{what} {c} settling"),
                        st.settling_time.unwrap(),
                        settle,
                    );
                }
                None => assert!(st.settling_time.is_none(), "{what} {c} settles"),
            }
        }
    };
    let q = preset("quarter-car");
    for (c, peak, settled) in [
        (0.0, "0.202", None),
        (500.0, "0.183", None),
        (1000.0, "0.169", Some(("69", "4.48"))),
        (2000.0, "0.151", Some(("51", "2.13"))),
        (3000.0, "0.139", Some(("39", "1.56"))),
    ] {
        check(
            "quarter car",
            &q.with_param("susp.damping", c).unwrap(),
            &[(c, peak, settled)],
        );
    }
    let h = preset("half-car");
    for (c, peak, settled) in [
        (0.0, "0.156", None),
        (500.0, "0.140", Some(("41", "4.60"))),
        (1000.0, "0.132", Some(("32", "2.49"))),
        (1500.0, "0.126", Some(("26", "1.69"))),
    ] {
        let m = h
            .with_params(&[("susp_f.damping", c), ("susp_r.damping", c)])
            .unwrap();
        check("half car", &m, &[(c, peak, settled)]);
    }
}

// ---------------------------------------------------------------------------------------------
// Every number of the record is accounted for

/// The S3-style car of `examples/full-car-7dof-s3.toml` (issue 15), 20 mm road sine, right track
/// 0.8×, 20 m/s: the down sweep leaves the low branch where harmonic balance says it ends. Two
/// methods: the fold of the branch continued from 2.2 Hz downwards by harmonic balance (H = 3,
/// AFT, Floquet stability) and the jump of a time-domain stepped-sine sweep (RK4 at 1 ms, 0.02 Hz
/// steps, 20 s dwell, the last 10 s measured) from 2.2 Hz down; the table of the record.
#[test]
fn s3_car_down_jump_brackets_the_hb_fold() {
    use jounce::study::hb::HbRequest;
    use jounce::study::sweep_sine::{SweepDirection, SweepForcing, SweepSineRequest};
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/full-car-7dof-s3.toml"
    ))
    .unwrap();
    let m = Model::from_toml(&src).unwrap();
    let road: SweepForcing = "sine:amplitude=2cm,speed=20m/s,right=0.8".parse().unwrap();
    let mut hb = HbRequest::new(road.clone(), 2.2, 1.85);
    hb.harmonics = 3;
    hb.outputs = vec!["body.z".into()];
    let hb = hb.run(&m).unwrap();
    // One fold in the range: the low branch turns back and goes on unstable.
    assert_eq!(hb.folds.len(), 1, "{:?}", hb.folds);
    let fold = hb.folds[0].frequency_hz;
    quoted("HB fold, Hz", fold, "1.906");
    let at_fold = (hb.frequency_hz.iter())
        .position(|f| (f - fold).abs() < 2e-3)
        .unwrap();
    assert!(hb.stable[..at_fold.saturating_sub(3)].iter().all(|s| *s));
    assert!(hb.stable[at_fold + 3..].iter().any(|s| !*s));
    let step = 0.02;
    let mut req = SweepSineRequest::new(road, 1.8, 2.2, step);
    req.direction = SweepDirection::Down;
    req.dwell = 20.0;
    req.settle = Some(10.0);
    req.outputs = vec!["body.z".into()];
    let sw = req.run(&m).unwrap();
    // One jump, up onto the large response; the last step on the low branch and the first off
    // it bracket the fold: within one sweep step.
    assert_eq!(sw.jumps.len(), 1, "{:?}", sw.jumps);
    let j = &sw.jumps[0];
    quoted("last step on the low branch, Hz", j.frequency_hz, "1.92");
    quoted("first step off it, Hz", j.to_hz, "1.90");
    quoted(
        "sweep max |body.z| before the jump, mm",
        j.from_amplitude * 1e3,
        "11.8",
    );
    quoted(
        "sweep max |body.z| after the jump, mm",
        j.to_amplitude * 1e3,
        "41.5",
    );
    assert!(j.to_hz <= fold && fold <= j.frequency_hz && j.frequency_hz - fold <= step);
    // Along the low branch the two methods give the same max |body.z|: the sweep's steps from
    // 2.2 Hz to the jump against the HB curve interpolated there.
    let down = sw.down.as_ref().unwrap();
    let a_hb = &hb.outputs["body.z"].amplitude;
    let mut worst = 0.0f64;
    let mut hb_at_jump = 0.0;
    for (f, a) in down
        .frequency_hz
        .iter()
        .zip(&down.outputs["body.z"].amplitude)
    {
        if *f < j.frequency_hz - 1e-9 {
            break;
        }
        let k = (1..at_fold)
            .find(|&k| (hb.frequency_hz[k] - f) * (hb.frequency_hz[k - 1] - f) <= 0.0)
            .unwrap();
        let (f0, f1) = (hb.frequency_hz[k - 1], hb.frequency_hz[k]);
        let h = a_hb[k - 1] + (f - f0) / (f1 - f0) * (a_hb[k] - a_hb[k - 1]);
        let d = (a - h).abs() / h;
        // Above 2.0 Hz within 1 %; nearer the fold within 2 % (the transient decays slowly near a
        // fold, so 10 s of settling leave the sweep a little short of the periodic response).
        assert!(
            d < if *f >= 2.0 { 0.01 } else { 0.02 },
            "{f} Hz: sweep {a} m, HB {h} m"
        );
        worst = worst.max(d);
        hb_at_jump = h;
    }
    quoted(
        "HB max |body.z| at the last step, mm",
        hb_at_jump * 1e3,
        "12.0",
    );
    quoted("largest sweep/HB difference, %", worst * 100.0, "1.3");
}

/// The record and this file, as compiled: the check below reads both.
const RECORD: &str = include_str!("../../../docs/validation.md");
const THIS_FILE: &str = include_str!("validation_record.rs");

/// The numbers of one line of the record, unsigned, as written: `1.4243`, `1.49e-6`, `15 000`,
/// `50·10⁻⁶`. Spans in backticks (commands, test names, file names) and numbers glued to a
/// letter or a point before them (S0, W3, n0, `.5`) are skipped.
fn numbers_of_line(line: &str) -> Vec<String> {
    let mut c: Vec<char> = Vec::new();
    let mut in_code = false;
    for ch in line.chars() {
        if ch == '`' {
            in_code = !in_code;
            c.push(' ');
        } else if !in_code {
            c.push(ch);
        }
    }
    let digit = |i: usize| i < c.len() && c[i].is_ascii_digit();
    let digits_from = |mut i: usize| {
        while digit(i) {
            i += 1;
        }
        i
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if !digit(i) {
            i += 1;
            continue;
        }
        let glued = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_' || c[i - 1] == '.');
        let start = i;
        i = digits_from(i);
        // Thousands written with a space: "15 000", "250 000".
        while i - start <= 7
            && c.get(i) == Some(&' ')
            && (1..=3).all(|k| digit(i + k))
            && !digit(i + 4)
            && c.get(i + 4) != Some(&'.')
        {
            i += 4;
        }
        if c.get(i) == Some(&'.') && digit(i + 1) {
            i = digits_from(i + 1);
        }
        if c.get(i) == Some(&'e') && matches!(c.get(i + 1), Some('-' | '−')) && digit(i + 2) {
            i = digits_from(i + 2);
        }
        // "·10⁻⁶", "·10⁹"
        if c.get(i) == Some(&'·') && c.get(i + 1) == Some(&'1') && c.get(i + 2) == Some(&'0') {
            let mut j = i + 3;
            while j < c.len() && "⁻⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c[j]) {
                j += 1;
            }
            if j > i + 3 {
                i = j;
            }
        }
        if !glued {
            out.push(c[start..i].iter().collect::<String>());
        }
    }
    out
}

/// The record as (heading, text, numbers) per section; headings carry no results.
fn record_sections(record: &str) -> Vec<(String, String, Vec<String>)> {
    let mut out: Vec<(String, String, Vec<String>)> = Vec::new();
    for line in record.lines() {
        if line.starts_with('#') {
            out.push((line.to_string(), String::new(), Vec::new()));
        } else if let Some(last) = out.last_mut() {
            last.1.push_str(line);
            last.1.push('\n');
            last.2.extend(numbers_of_line(line));
        }
    }
    out
}

/// The test functions of this file, each with the numeric string literals of its body (the
/// values it asserts against jounce's output or a printed source), unsigned.
fn checked_literals() -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    for line in THIS_FILE.lines() {
        if let Some(rest) = line.strip_prefix("fn ") {
            let name = rest.split(['(', '<']).next().unwrap_or("").trim();
            out.push((name.to_string(), Vec::new()));
        }
        let Some(last) = out.last_mut() else {
            continue;
        };
        // String literals of the line (escapes honoured).
        let mut lit: Option<String> = None;
        let mut chars = line.chars();
        while let Some(ch) = chars.next() {
            match (&mut lit, ch) {
                (None, '"') => lit = Some(String::new()),
                (Some(_), '\\') => {
                    chars.next();
                }
                (Some(s), '"') => {
                    let v = s.trim_start_matches(['-', '−']);
                    if v.starts_with(|d: char| d.is_ascii_digit())
                        && v.chars().all(|d| d.is_ascii_digit() || ".e-".contains(d))
                    {
                        last.1.push(v.to_string());
                    }
                    lit = None;
                }
                (Some(s), _) => s.push(ch),
                (None, '/') if line.trim_start().starts_with("//") => break,
                (None, _) => {}
            }
        }
    }
    out
}

/// Numbers of the record that are not jounce results, by section: the stated inputs (model
/// parameters, roads, speeds, grids), the tolerances and settings of the named tests, labels
/// (row, mode, equation, standard and seed numbers), values printed by the sources that the
/// section compares with, closed-form arithmetic on those, and measurements recorded elsewhere.
/// Each must occur in its section; each is listed with why it needs no check here.
const EXPLAINED: &[(&str, &[(&str, &str)])] = &[
    (
        "## Model elements: series, nodes, frequency-dependent, joints (issue 19)",
        &[
            (TOLERANCE, "0.5, 2e-5, 1e-9, 1e-7, 1e-6"),
            (LABEL, "5, 5, 2, 8, 8"),
        ],
    ),
    (
        "## Nonlinear frequency response: the S3-style car (issue 15)",
        &[
            (INPUT, "20, 0.8, 20, 2.2, 3, 1.85, 1, 0.02, 20, 10, 2.2, 1.92"),
            (TOLERANCE, "1, 2.0, 2"),
        ],
    ),
    (
        "## Modal analysis: two methods",
        &[
            (TOLERANCE, "1e-8, 48, 1e-9, 1e-7, 1e-6, 1e-10, 1e-12"),
            (INPUT, "2.5"),
            (LABEL, "0, 1, 2"),
        ],
    ),
    (
        "## Quarter car of the course notes (S0)",
        &[
            (INPUT, "454.5, 45.45, 22, 176, 1000, 100, 453.59, 45.359"),
            (PRINTED, "1.045, 6.563, 10.54, 66.19, 10.53"),
            (TOLERANCE, "1e-9, 0.2, 0.3"),
            (LABEL, "0, 1, 2"),
        ],
    ),
    (
        "## Gillespie's Mustang (S2, ch. 5 example)",
        &[
            (INPUT, "143, 1198, 100, 957, 730, 80, 110"),
            (PRINTED, "127, 92.3, 0.159"),
            (LABEL, "1, 2, 5, 9"),
        ],
    ),
    (
        "## 10-DOF full car (S1/S4, Table 1 and Table 2)",
        &[
            (
                INPUT,
                "1500, 1700, 2500, 250 000, 25, 15 000, 45, 17 000, 250, 300, 0.3, 5250, 1100",
            ),
            (PRINTED, "12, 16"),
            (TOLERANCE, "0.1, 0.2, 1e-9, 1e-12"),
            (LABEL, "0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10"),
        ],
    ),
    (
        "## Other presets",
        &[
            (TOLERANCE, "1e-9, 1e-4"),
            (INPUT, "1500"),
            (LABEL, "0, 2"),
        ],
    ),
    (
        "## Frequency response",
        &[
            (
                TOLERANCE,
                "1e-10, 1000, 0.01, 100, 1e-9, 20, 4.5, 1e-6, 10, 301, 1e-11, 64, 150, 300, 1e-12, 70",
            ),
            (LABEL, "0, 1, 2, 5, 14, 15, 16"),
        ],
    ),
    (
        "## 10-DOF on a sinusoidal road (S1 Table 3)",
        &[
            (INPUT, "4.5, 50, 1, 200, 300, 300.5, 2.6, 1.2, 1.4, 0.05"),
            (PRINTED, "18, 20, 0.0008, 11, 30, 28"),
            (CLOSED_FORM, "0.01"),
            (LABEL, "2, 3, 4, 10"),
        ],
    ),
    (
        "## Roads and random response",
        &[
            (
                INPUT,
                "1, 0.011, 2.83, 500, 3, 2, 0.05, 7, 9, 30, 100, 20, 80, 6.0, 653, 63.3, 0.15, 250, 11, 1.3, 0.01, 1.5, 0.1, 0.0970",
            ),
            (
                TOLERANCE,
                "1e-12, 1e-6, 15, 5, 1e-9, 25, 0.2, 1e-3, 0.5, 40 000",
            ),
            (CLOSED_FORM, "15.2, 4"),
            (PRINTED, "150, 12.25"),
            (LABEL, "0, 8608"),
        ],
    ),
    (
        "## Comfort: weightings and recording metrics (first part of the comfort issue)",
        &[
            (PRINTED, "628, 528"),
            (
                TOLERANCE,
                "0.1, 80, 0.02, 1, 0.5, 12, 11, 1e-4, 2e-3, 0.05, 5e-4, 1000, 60, 10, 20, 2, 4, 8, 401",
            ),
            (INPUT, "0.35, 0.28, 0.62"),
            (LABEL, "2631, 3, 8041"),
        ],
    ),
    (
        "### Seeds S1/S4: driver and passenger against the ISO 2631:1985 boundaries",
        &[
            (INPUT, "4.5, 50, 1, 200, 2.8, 0.14, 100, 10, 6"),
            (PRINTED, "30, 16, 24, 25, 116.8, 0.1168"),
            (CLOSED_FORM, "4, 8, 2, 3.15, 2.1, 80, 3, 0.707, 3.98"),
            (TOLERANCE, "1e-12"),
            (MEASURED, "2.05, 72, 23.9, 8.6"),
            (LABEL, "1985, 12, 13"),
        ],
    ),
    (
        "## Time domain",
        &[(
            TOLERANCE,
            "1e-12, 1e-13, 1.7, 15, 0.1, 1, 8, 1e-9, 1e-7, 4, 2, 0.3, 1e-6, 50, 100, 1e-8, 200, 20, 1e-10, 2e-4, 0.2, 1e-4, 2000, 100 001, 0.15, 2e-6, 70, 90",
        ), (CLOSED_FORM, "12")],
    ),
    (
        "### Comfort of simulated channels",
        &[
            (INPUT, "4.5, 50, 36, 30, 10, 80, 400, 7"),
            (TOLERANCE, "0.5, 6"),
            (LABEL, "1, 2, 2631, 8608"),
        ],
    ),
    (
        "### A measured profile",
        &[(INPUT, "80, 24.4, 11, 583"), (TOLERANCE, "2")],
    ),
    (
        "### S0 `mkbg`",
        &[
            (INPUT, "8, 1, 9.80665, 9.81, 10"),
            (PRINTED, "97, 99"),
            (CLOSED_FORM, "0.00335"),
            (TOLERANCE, "1e-6"),
        ],
    ),
    (
        "### Benchmark W3 reproduced (nonlinear 7-DOF, cubic springs, lift-off)",
        &[
            (INPUT, "1e-10, 1e-6, 1"),
            (TOLERANCE, "3, 0.05"),
            (LABEL, "9"),
        ],
    ),
    (
        "### S3: 10 cm step, damping swept",
        &[
            (
                INPUT,
                "454.5, 22, 176, 10, 1, 0.1, 8, 2, 0, 500, 1000, 1500, 2000, 3000",
            ),
        ],
    ),
    (
        "## On-board excitation and the road's roll input (S2)",
        &[
            (INPUT, "0.011, 1.5, 0.1, 600, 100, 10, 0.15"),
            (PRINTED, "10, 20"),
            (CLOSED_FORM, "1"),
        ],
    ),
];

/// Why a number of the record needs no check here (see [`EXPLAINED`]).
const INPUT: &str = "a stated input: model parameter, road, speed, grid, duration, method setting";
const TOLERANCE: &str = "a tolerance, grid or setting of the test named beside it";
const LABEL: &str = "a label: row, mode, equation, figure, table, standard or seed number";
const PRINTED: &str = "a value printed by the source the section compares with";
const CLOSED_FORM: &str =
    "arithmetic on stated or printed values (boundary shapes, unit conversions)";
const MEASURED: &str = "a measurement recorded in BENCHMARKS.md (W5), not a computed result";

/// Every number in `docs/validation.md` is either asserted by a test of this file that its
/// section cites (`validation_record::NAME`: a numeric string literal of that test equal to the
/// number as written, which the test compares with jounce's output at its printed digits), or
/// explained in [`EXPLAINED`]; and every explained number is in its section. A new or changed
/// number in the record fails here until a test asserts it or it is explained.
/// What is wrong with `record`'s numbers (empty: every number asserted or explained).
fn record_problems(record: &str) -> Vec<String> {
    let tests = checked_literals();
    let mut problems = Vec::new();
    let sections = record_sections(record);
    for (heading, _) in EXPLAINED {
        if !sections.iter().any(|(h, _, _)| h == heading) {
            problems.push(format!(
                "EXPLAINED has `{heading}`, which is not a heading of the record"
            ));
        }
    }
    for (heading, text, numbers) in sections {
        for cited in text.split("validation_record::").skip(1) {
            let name: String = cited
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !tests.iter().any(|(t, _)| *t == name) {
                problems.push(format!(
                    "{heading}: cites `validation_record::{name}`, which is not a test here"
                ));
            }
        }
        let mut covered: Vec<&str> = Vec::new();
        for (name, lits) in &tests {
            if text.contains(&format!("validation_record::{name}`")) {
                covered.extend(lits.iter().map(String::as_str));
            }
        }
        let explained: Vec<&str> = EXPLAINED
            .iter()
            .filter(|(h, _)| *h == heading)
            .flat_map(|(_, kinds)| kinds.iter().flat_map(|(_, list)| list.split(", ")))
            .filter(|s| !s.is_empty())
            .collect();
        for e in &explained {
            if !numbers.iter().any(|n| n == e) {
                problems.push(format!("{heading}: explained `{e}` is not in the section"));
            }
        }
        let mut missing: Vec<&str> = Vec::new();
        for n in &numbers {
            let n = n.as_str();
            // "14 806" is asserted as "14806", "3.90·10⁹" as "3.90".
            let compact = n.replace(' ', "");
            let mantissa = compact.split('·').next().unwrap_or("");
            let asserted = covered.contains(&compact.as_str()) || covered.contains(&mantissa);
            if !asserted && !explained.contains(&n) && !missing.contains(&n) {
                missing.push(n);
            }
        }
        if !missing.is_empty() {
            problems.push(format!(
                "{heading}: neither asserted by a cited test nor explained: {}",
                missing.join(", ")
            ));
        }
    }
    problems
}

/// Every number in `docs/validation.md` is either asserted by a test of this file that its
/// section cites (`validation_record::NAME`: a numeric string literal of that test equal to the
/// number as written, which the test compares with jounce's output at its printed digits), or
/// explained in [`EXPLAINED`]; every explained number is in its section, every explained heading
/// in the record, every cited test in this file. A new or changed number in the record fails here
/// until a test asserts it or it is explained.
#[test]
fn every_number_of_the_record_is_checked_or_explained() {
    let problems = record_problems(RECORD);
    assert!(
        problems.is_empty(),
        "\n{}\n\nFor each number: assert it in a validation_record test that the section cites \
         (`validation_record::NAME`), with the value as written in a string literal, or list it \
         under the section's heading in EXPLAINED with its reason. A new section needs its \
         heading there too.\n",
        problems.join("\n")
    );
}

/// The check above can fail: the record's numbers are read as written, and a changed result, a
/// new number, a dropped explained number and a citation of a missing test are each caught.
#[test]
fn the_record_check_catches_drift() {
    assert_eq!(
        numbers_of_line(
            "S0 and W3 at 1.4243 mm, 15 000 N/m, 1.49e-6, 50·10⁻⁶ m³, −0.16 % `--to 300km/h` k1 = 653"
        ),
        ["1.4243", "15 000", "1.49e-6", "50·10⁻⁶", "0.16", "653"]
    );
    let edit = |from: &str, to: &str| {
        assert_eq!(
            RECORD.matches(from).count(),
            1,
            "`{from}` once in the record"
        );
        record_problems(&RECORD.replace(from, to))
    };
    // The S3 table's half car at 500 N·s/m back to the value the record once had.
    let p = edit("| 0.140 / 0.132 / 0.126 m |", "| 0.141 / 0.132 / 0.126 m |");
    assert!(p.len() == 1 && p[0].contains("0.141"), "{p:?}");
    // A number nobody checks.
    let p = edit("IRI 3.335 m/km (", "IRI 3.335 m/km (about 7.5 in/mi; ");
    assert!(p.len() == 1 && p[0].contains("7.5"), "{p:?}");
    // An explained input dropped from its section.
    let p = edit("(583 m here)", "(hundreds of metres here)");
    assert!(p.iter().any(|m| m.contains("explained `583`")), "{p:?}");
    // A citation of a test that is not here.
    let p = edit(
        "`validation_record::w3_record`",
        "`validation_record::w3_recrod`",
    );
    assert!(p.iter().any(|m| m.contains("w3_recrod")), "{p:?}");
}

/// The S2 excitation section: roll-input ratios, the mount roll transmissibility, the shake
/// absorber and the tire-force gain at wheel hop, as jounce computes them.
#[test]
fn s2_excitation_record() {
    use jounce::excitation::powertrain::Powertrain;
    use jounce::road::synth::TrackModel;
    use jounce::study::excite::ExciteRequest;
    use jounce::study::frf::Form;
    // Roll input: amplitude ratio √((1 − γ)/(1 + γ)) at 0.011 and 0.1 cycle/ft, T = 1.5 m.
    let t: TrackModel = "width:t=1.5m".parse().unwrap();
    quoted(
        "roll/vertical at 0.011 cycle/ft",
        t.roll_ratio(0.011 / 0.3048).sqrt(),
        "0.100",
    );
    quoted(
        "roll/vertical at 0.1 cycle/ft",
        t.roll_ratio(0.1 / 0.3048).sqrt(),
        "0.940",
    );
    // Mount roll at 10 Hz under 20 Hz firing, rigid support, undamped.
    let car = preset("quarter-car");
    let p: Powertrain = "on=ground,mass=150kg,ixx=8kg·m²,froll=10Hz,fz=14Hz,zeta=0"
        .parse()
        .unwrap();
    let m = p.mount(&car).unwrap();
    let r = ExciteRequest {
        sources: vec!["engine:cylinders=4,rpm=600,torque=50N·m,on=powertrain"
            .parse()
            .unwrap()],
        speed_from: 10.0,
        speed_to: 10.0,
        speeds: 1,
        outputs: vec![
            "powertrain_mount_l.force".into(),
            "powertrain_mount_r.force".into(),
        ],
        ..ExciteRequest::default()
    }
    .run(&m)
    .unwrap();
    let o = &r.orders[0].outputs;
    let moment = (c64::new(o[0].re[0], o[0].im[0]) - c64::new(o[1].re[0], o[1].im[0])) * p.lever();
    quoted("transmitted / firing torque", moment.norm() / 50.0, "0.333");
    // The shake car, rigid and with the powertrain on mounts: cabin acceleration peak.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/shake-car.toml"
    ))
    .unwrap();
    let rigid = Model::from_toml(&text).unwrap();
    let mounted = "on=front,mass=65kg,ixx=0,fz=10Hz,zeta=0.15"
        .parse::<Powertrain>()
        .unwrap()
        .mount(&rigid)
        .unwrap();
    let radius = 0.3;
    let peak = |m: &Model, corner: &str, out: &str, f0: f64, f1: f64| -> (f64, f64) {
        let r = ExciteRequest {
            sources: vec![
                format!("tire:corner={corner},orders=1,radial=100N,radius=0.3m")
                    .parse()
                    .unwrap(),
            ],
            speed_from: 2.0 * PI * radius * f0,
            speed_to: 2.0 * PI * radius * f1,
            speeds: 4001,
            outputs: vec![out.into()],
            form: Form::Acceleration,
            ..ExciteRequest::default()
        }
        .run(m)
        .unwrap();
        let a = &r.orders[0].outputs[0].magnitude;
        let i = argmax(a);
        (r.orders[0].frequency_hz[i], a[i])
    };
    let (f_rigid, a_rigid) = peak(&rigid, "wheel", "cabin.z", 6.0, 14.0);
    let (f_mounted, a_mounted) = peak(&mounted, "wheel", "cabin.z", 6.0, 14.0);
    quoted("rigid shake peak", a_rigid, "3.40");
    quoted("rigid shake frequency", f_rigid, "10.79");
    quoted("mounted shake peak", a_mounted, "0.565");
    quoted("mounted shake frequency", f_mounted, "8.70");
    quoted("reduction", 100.0 * (1.0 - a_mounted / a_rigid), "83");
    // Tire force at the axle of the S0 quarter car: sprung-mass gain ms·|a|/|F| at its peak.
    let (f_gain, a_body) = peak(&preset("quarter-car"), "patch", "body.z", 9.0, 12.0);
    quoted("gain peak frequency", f_gain, "10.28");
    quoted("gain at the peak", 454.5 * a_body / 100.0, "1.006");
}
