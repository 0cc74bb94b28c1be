//! `jounce simulate`: the outside-check interface, the time-series CSV, and clear refusals.

mod common;

use common::{floats, jounce, json};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jounce-sim-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn simulate_json_interface_and_csv_series() {
    let csv = tmp("series.csv");
    let v = json(&[
        "simulate",
        "full-car-10dof",
        "--road",
        "sine:wavelength=4.5m,amplitude=50mm",
        "--speed",
        "36km/h",
        "--duration",
        "20s",
        "--method",
        "exact",
        "--dt",
        "1ms",
        "--output",
        "body.z",
        "--format",
        "json",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let o = &v["outputs"]["body.z"];
    let (min, max, rms) = (
        o["min"].as_f64().unwrap(),
        o["max"].as_f64().unwrap(),
        o["rms"].as_f64().unwrap(),
    );
    // Steady-state amplitude from the FRF at f = V/λ = 10/4.5 Hz.
    let f = json(&[
        "frf",
        "full-car-10dof",
        "--input",
        "road",
        "--speed",
        "36km/h",
        "--output",
        "body.z",
        "--frequencies",
        "2.2222222222222223",
        "--format",
        "json",
    ]);
    let amp = 0.05 * f["outputs"]["body.z"]["magnitude"][0].as_f64().unwrap();
    assert!(
        max >= 0.99 * amp && max < 1.5 * amp,
        "max {max} vs steady amplitude {amp}"
    );
    assert!(min <= -0.99 * amp, "min {min} vs {amp}");
    // After the start-up transient the motion is a sine: RMS close to amp/√2.
    assert!(
        (rms / (amp / 2f64.sqrt()) - 1.0).abs() < 0.1,
        "rms {rms} vs {amp}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time_s,body.z [m]");
    assert_eq!(lines.count(), 20001);
}

#[test]
fn simulate_refuses_with_reasons() {
    let (ok, _, err) = jounce(&[
        "simulate",
        "full-car-7dof-nonlinear",
        "--road",
        "step:height=5cm,at=1m",
        "--speed",
        "10m/s",
        "--duration",
        "2s",
        "--method",
        "exact",
    ]);
    assert!(
        !ok && err.contains("exact method needs a linear model"),
        "{err}"
    );
    let (ok, _, err) = jounce(&[
        "simulate",
        "full-car-10dof",
        "--road",
        "step:height=5cm,at=1m",
        "--speed",
        "10m/s",
        "--duration",
        "2s",
        "--method",
        "rk4",
        "--dt",
        "50ms",
    ]);
    assert!(
        !ok && err.contains("stability limit") && err.contains("--dt"),
        "{err}"
    );
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--road",
        "step:height=5cm",
        "--speed",
        "10m/s",
        "--duration",
        "1s",
        "--output",
        "body.zz",
    ]);
    assert!(!ok && err.contains("no channel `body.zz`"), "{err}");
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--road",
        "step:height=5cm",
        "--duration",
        "1s",
    ]);
    assert!(!ok && err.contains("--speed"), "{err}");
    // A run too long to keep in memory is refused before it allocates (no out-of-memory abort).
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--road",
        "step:height=5cm",
        "--speed",
        "10m/s",
        "--duration",
        "1e7s",
    ]);
    assert!(!ok && err.contains("larger --output-dt"), "{err}");
}

#[test]
fn lift_off_events_are_reported() {
    let v = json(&[
        "simulate",
        "full-car-7dof-nonlinear",
        "--road",
        "bump:half-sine,height=15cm,length=1m,at=2m",
        "--speed",
        "15m/s",
        "--duration",
        "2s",
        "--method",
        "dopri5",
        "--output",
        "tire_fl.load",
        "--format",
        "json",
    ]);
    let events = v["events"].as_array().unwrap();
    assert!(
        events
            .iter()
            .any(|e| e["kind"] == "lift-off" && e["element"] == "tire_fl"),
        "{v}"
    );
    assert_eq!(v["outputs"]["tire_fl.load"]["min"].as_f64().unwrap(), 0.0);
}

#[test]
fn statics_and_element_curves_of_the_nonlinear_example() {
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/quarter-car-nonlinear.toml"
    );
    let s = json(&["statics", model, "--format", "json"]);
    let susp = s["elements"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "susp")
        .unwrap()
        .clone();
    let (d, f) = (
        susp["deflection_m"].as_f64().unwrap(),
        susp["force_n"].as_f64().unwrap(),
    );
    // The spring carries the body's weight (the damper carries nothing at rest).
    assert!((f - 454.5 * 9.80665).abs() < 1e-6, "{f}");
    // The curve passes through the static point and rises monotonically.
    let c = json(&[
        "element-curve",
        model,
        "susp",
        "--range=-80mm..320mm",
        "--points",
        "401",
        "--format",
        "json",
    ]);
    let xs = floats(&c["deflection_m"]);
    let ys = floats(&c["force_n"]);
    assert!(ys.windows(2).all(|w| w[1] > w[0]));
    let k = xs.iter().position(|x| *x >= d).unwrap();
    let interp = ys[k - 1] + (ys[k] - ys[k - 1]) * (d - xs[k - 1]) / (xs[k] - xs[k - 1]);
    assert!((interp - f).abs() < 5.0, "{interp} vs {f}");
    // The damper is asymmetric: more force in rebound than in bump at the same speed.
    let c = json(&[
        "element-curve",
        model,
        "shock",
        "--vs",
        "velocity",
        "--range=-0.3..0.3",
        "--points",
        "3",
        "--format",
        "json",
    ]);
    let ys = floats(&c["force_n"]);
    assert!(
        (ys[0] + 1400.0).abs() < 1e-6 && (ys[2] - 450.0).abs() < 1e-6,
        "{ys:?}"
    );
}

/// Comfort of a simulated seat acceleration (digital weighting filter on the time series) equals
/// the frequency-domain answer (analog weighting × FRF amplitude / √2) for a sine road.
#[test]
fn simulated_comfort_equals_the_frequency_domain_answer() {
    let road = "sine:wavelength=4.5m,amplitude=50mm";
    let sim = json(&[
        "simulate",
        "full-car-10dof",
        "--road",
        road,
        "--speed",
        "36km/h",
        "--duration",
        "30s",
        "--output",
        "seat_driver.z.acc",
        "--comfort",
        "--comfort-skip",
        "10s",
        "--format",
        "json",
    ]);
    let c = &sim["outputs"]["seat_driver.z.acc"]["comfort"];
    assert_eq!(c["weighting"], "wk");
    let a_time = c["a_w"].as_f64().unwrap();
    assert!((c["crest_factor"].as_f64().unwrap() - 2f64.sqrt()).abs() < 0.02);
    let freq = json(&[
        "comfort",
        "full-car-10dof",
        "--channel",
        "seat_driver.z.acc",
        "--road",
        road,
        "--speed",
        "36km/h",
        "--format",
        "json",
    ]);
    let a_freq = freq["channels"]["seat_driver.z.acc"]["points"][0]["a_w"]
        .as_f64()
        .unwrap();
    assert!(
        (a_time / a_freq - 1.0).abs() < 5e-3,
        "time {a_time} vs frequency {a_freq}"
    );
}

/// Time domain against spectral: a synthesised ISO 8608 class C road (independent tracks) under
/// `full-car-10dof` at 80 km/h gives the driver's-seat a_w that the spectral comfort path
/// computes from the PSD (same PSD, same weighting), within the scatter of a 400 s record.
#[test]
fn random_road_comfort_time_domain_equals_spectral() {
    let sim = json(&[
        "simulate",
        "full-car-10dof",
        "--road",
        "iso8608:C",
        "--tracks",
        "independent",
        "--seed",
        "7",
        "--speed",
        "80km/h",
        "--duration",
        "400s",
        "--output",
        "seat_driver.z.acc",
        "--comfort",
        "--comfort-skip",
        "5s",
        "--format",
        "json",
    ]);
    let a_time = sim["outputs"]["seat_driver.z.acc"]["comfort"]["a_w"]
        .as_f64()
        .unwrap();
    let spec = json(&[
        "comfort",
        "full-car-10dof",
        "--channel",
        "seat_driver.z.acc",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
        "--format",
        "json",
    ]);
    let ch = &spec["channels"]["seat_driver.z.acc"];
    let a_spec = ch["per_speed"][0]["a_w"].as_f64().unwrap();
    assert!(
        (a_time / a_spec - 1.0).abs() < 0.06,
        "time {a_time} vs spectral {a_spec}"
    );
}

/// `--out FILE.parquet` (feature `parquet`) holds the same columns and numbers as the CSV.
#[cfg(feature = "parquet")]
#[test]
fn parquet_series_equals_the_csv() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let (pq, csv) = (tmp("series.parquet"), tmp("series_pq.csv"));
    let base = [
        "simulate",
        "quarter-car",
        "--road",
        "bump:half-sine,height=5cm,length=0.5m,at=1m",
        "--speed",
        "10m/s",
        "--duration",
        "2s",
        "--output",
        "body.z",
        "--output",
        "tire.force",
        "--format",
        "json",
        "--out",
    ];
    for out in [&pq, &csv] {
        let mut args: Vec<&str> = base.to_vec();
        args.push(out.to_str().unwrap());
        json(&args);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let reader = SerializedFileReader::new(std::fs::File::open(&pq).unwrap()).unwrap();
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names, ["time_s", "body.z [m]", "tire.force [N]"]);
    let mut n = 0;
    for (k, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        for (c, (_, f)) in row.get_column_iter().enumerate() {
            let Field::Double(v) = f else {
                panic!("not a double")
            };
            assert!((v - rows[k][c]).abs() <= 1e-12 * v.abs().max(1e-300) * 10.0 + 1e-15);
        }
        n += 1;
    }
    assert_eq!(n, rows.len());
}

#[test]
fn parquet_without_the_feature_says_how_to_get_it() {
    if cfg!(feature = "parquet") {
        return;
    }
    let out = tmp("nope.parquet");
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--road",
        "step:height=5cm",
        "--speed",
        "10m/s",
        "--duration",
        "1s",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("--features parquet"), "{err}");
}

#[test]
fn bad_simulation_inputs_name_the_option_and_the_fix() {
    let base = ["simulate", "quarter-car", "--duration", "1s"];
    let cases: &[(&[&str], &str)] = &[
        (&["--initial", "nosuch.z=1cm"], "no DOF `nosuch.z`"),
        (&["--initial", "body.z"], "DOF=VALUE"),
        (&["--force", "nobody=step:force=1N"], "no body `nobody`"),
        (&["--force", "body=boom"], "unknown pulse"),
        (
            &["--road", "file:/no/such/profile.csv", "--speed", "10m/s"],
            "cannot read",
        ),
        (
            &["--road", "wall", "--speed", "10m/s"],
            "unknown road shape",
        ),
        (
            &["--road", "step:height=1cm", "--speed=-3m/s"],
            "must not be negative",
        ),
        (
            &[
                "--road",
                "step:height=1cm",
                "--speed",
                "10m/s",
                "--dt",
                "2ms",
                "--output-dt",
                "3ms",
                "--method",
                "rk4",
            ],
            "multiple of the step",
        ),
        (
            &[
                "--road",
                "step:height=1cm",
                "--speed",
                "10m/s",
                "--method",
                "dopri5",
                "--rtol",
                "0",
            ],
            "must be positive",
        ),
        (
            &[
                "--road",
                "step:height=1cm",
                "--speed",
                "10m/s",
                "--comfort",
                "--output",
                "body.z",
            ],
            "no acceleration channel",
        ),
    ];
    for (extra, want) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        let (ok, _, err) = jounce(&args);
        assert!(!ok, "{extra:?} should fail");
        assert!(err.contains(want), "{extra:?}: `{err}` lacks `{want}`");
        assert!(!err.contains("panicked"), "{extra:?}: {err}");
    }
}

/// A measured profile (`file:`, absolute elevations) through the golden car at 80 km/h: the mean
/// suspension rate over the speed is the IRI, which `jounce road iri` computes by its own ASTM
/// E1926 path (250 mm moving average, slope initialisation over 11 m). They agree within 2 %;
/// the difference is the start (from rest here).
#[test]
fn measured_profile_through_the_golden_car_gives_the_iri() {
    let profile = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/profiles/measured_profile_1.txt"
    );
    let iri = json(&["road", "iri", profile, "--format", "json"]);
    let want = iri["iri_m_per_km"].as_f64().unwrap();
    let csv = tmp("golden.csv");
    json(&[
        "simulate",
        "golden-car",
        "--road",
        &format!("file:{profile}"),
        "--start",
        "478m",
        "--speed",
        "80km/h",
        "--duration",
        "24.4s",
        "--output",
        "susp.rate",
        "--out",
        csv.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rates: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap().abs())
        .collect();
    let got = 1000.0 * rates.iter().sum::<f64>() / rates.len() as f64 / (80.0 / 3.6);
    assert!(
        (got / want - 1.0).abs() < 0.02,
        "simulated {got} vs IRI {want} m/km"
    );
}
