//! `jounce excite` after the third review: `--simulate` with `--plot`, CSV comfort, one speed,
//! its own option names in errors and the nonlinear note; `--phasing`; notes on stderr.

mod common;

use common::jounce;

const QNL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/quarter-car-nonlinear.toml"
);

fn sim(extra: &[&str]) -> (bool, String, String) {
    let mut args = vec![
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel,orders=1",
        "--speed",
        "25",
        "--simulate",
        "3s",
        "--sim-output",
        "body.z.acc",
    ];
    args.extend_from_slice(extra);
    jounce(&args)
}

#[test]
fn simulate_plot_draws_the_recorded_channels() {
    let dir = std::env::temp_dir().join(format!("jounce-excite3-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("sim.svg");
    let (ok, _, err) = sim(&["--plot", svg.to_str().unwrap()]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<svg") && text.contains("time (s)"),
        "{text:.300}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_csv_carries_the_comfort_metrics() {
    let (ok, csv, err) = sim(&["--comfort", "--format", "csv"]);
    assert!(ok, "{err}");
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("rms") && header.contains("a_w [m/s²]"),
        "{header}"
    );
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let cols: Vec<&str> = header.split(',').collect();
    let a_w: f64 = row[cols.iter().position(|c| *c == "a_w [m/s²]").unwrap()]
        .parse()
        .unwrap();
    // The same run as JSON gives the same a_w.
    let (ok, json, err) = sim(&["--comfort", "--format", "json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let j = v["outputs"]["body.z.acc"]["comfort"]["a_w"]
        .as_f64()
        .unwrap();
    assert!(a_w > 0.0 && (a_w - j).abs() <= 1e-9 * j, "{a_w} vs {j}");
}

#[test]
fn simulate_refuses_a_speed_range_and_names_its_own_option() {
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel",
        "--speed",
        "10..20",
        "--simulate",
        "3s",
    ]);
    assert!(
        !ok && err.contains("--speed") && err.contains("one speed"),
        "{err}"
    );
    let (ok, _, err) = sim(&["--simulate", "-5s"]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("--simulate") && !err.contains("--duration"),
        "{err}"
    );
}

#[test]
fn simulate_of_a_nonlinear_model_does_not_claim_the_linearisation() {
    let (ok, _, err) = jounce(&[
        "excite",
        QNL,
        "--source",
        "tire:corner=wheel,orders=1",
        "--speed",
        "20",
        "--simulate",
        "2s",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    assert!(!err.contains("linearisation"), "{err}");
    // The order tracking still says it.
    let (ok, _, err) = jounce(&[
        "excite",
        QNL,
        "--source",
        "tire:corner=wheel,orders=1",
        "--speeds",
        "3",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("linearisation"), "{err}");
}

#[test]
fn dropped_components_are_noted_on_stderr_and_phasing_names_are_checked() {
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel,orders=1,tractive=20N",
        "--speeds",
        "3",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("note:") && err.contains("tractive") && err.contains("no x"),
        "{err}"
    );
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel",
        "--phasing",
        "best",
    ]);
    assert!(
        !ok && err.contains("--phasing") && err.contains("inphase"),
        "{err}"
    );
}

#[test]
fn simulate_with_sources_equals_excite_simulate() {
    let src = "imbalance:wheel=wheel,me=40g·cm";
    let v_sim = common::json(&[
        "simulate",
        "quarter-car",
        "--source",
        src,
        "--source",
        "tire:corner=wheel,orders=1..2,radial=60N/30N,phase=40deg",
        "--speed",
        "22",
        "--duration",
        "3s",
        "--output",
        "body.z.acc",
        "--output",
        "wheel.z",
        "--format",
        "json",
    ]);
    let v_exc = common::json(&[
        "excite",
        "quarter-car",
        "--source",
        src,
        "--source",
        "tire:corner=wheel,orders=1..2,radial=60N/30N,phase=40deg",
        "--speed",
        "22",
        "--simulate",
        "3s",
        "--sim-output",
        "body.z.acc",
        "--sim-output",
        "wheel.z",
        "--phasing",
        "inphase",
        "--format",
        "json",
    ]);
    for ch in ["body.z.acc", "wheel.z"] {
        let a = &v_sim["outputs"][ch];
        let b = &v_exc["outputs"][ch];
        assert!(a["rms"].as_f64().unwrap() > 0.0, "{a}");
        assert_eq!(a, b, "{ch}");
    }
    // Without sources the same run is at rest: the sources are what moves the car.
    let quiet = common::json(&[
        "simulate",
        "quarter-car",
        "--duration",
        "1s",
        "--output",
        "wheel.z",
        "--format",
        "json",
    ]);
    let shaken = v_sim["outputs"]["wheel.z"]["rms"].as_f64().unwrap();
    assert!(quiet["outputs"]["wheel.z"]["rms"].as_f64().unwrap() < 1e-9 * shaken);
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--source",
        src,
        "--duration",
        "1s",
    ]);
    assert!(
        !ok && err.contains("--source") && err.contains("--speed"),
        "{err}"
    );
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--source",
        "imbalance:wheel=hub,me=1g·cm",
        "--speed",
        "20",
        "--duration",
        "1s",
    ]);
    assert!(
        !ok && err.contains("source.wheel") && err.contains("hub"),
        "{err}"
    );
}
