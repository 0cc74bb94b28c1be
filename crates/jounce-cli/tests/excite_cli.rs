//! `jounce excite`: sources parsed from the command line, the study called once, written as
//! JSON / CSV, and bad sources refused with the option named.

mod common;

use common::{jounce, json};

#[test]
fn excite_json_tracks_the_imbalance_order_against_speed() {
    let v = json(&[
        "excite",
        "quarter-car",
        "--source",
        "imbalance:wheel=wheel,me=20g·cm",
        "--speed",
        "36km/h..108km/h",
        "--speeds",
        "3",
        "--output",
        "body.z",
        "--format",
        "json",
    ]);
    let speeds: Vec<f64> = v["speed_mps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(speeds.len(), 3);
    assert!((speeds[0] - 10.0).abs() < 1e-9 && (speeds[2] - 30.0).abs() < 1e-9);
    // First order at the wheel rotation frequency V/(2π·0.3 m): 10 m/s → 5.305 Hz.
    let f0 = v["orders"][0]["frequency_hz"][0].as_f64().unwrap();
    assert!((f0 - 10.0 / (2.0 * std::f64::consts::PI * 0.3)).abs() < 1e-9);
    assert!(!v["modes"].as_array().unwrap().is_empty());
}

#[test]
fn excite_csv_has_unit_carrying_columns_and_bad_sources_name_the_key() {
    let (ok, text, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=patch,orders=1..2",
        "--speeds",
        "4",
        "--output",
        "wheel.z",
        "--format",
        "csv",
    ]);
    assert!(ok, "{err}");
    let header = text.lines().next().unwrap();
    assert!(
        header.contains("speed_mps") && header.contains("wheel.z:amplitude [m]"),
        "{header}"
    );
    assert_eq!(text.lines().count(), 1 + 2 * 4);
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "ujoint:angle=8,ratio=3.55",
    ]);
    assert!(!ok);
    assert!(
        err.contains("--source ujoint:angle=8,ratio=3.55") && err.contains("8deg"),
        "{err}"
    );
}
