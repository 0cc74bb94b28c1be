//! `jounce road …` and `jounce random` on synthetic and measured profiles.

mod common;

use common::{jounce, json};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jounce-road-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn data(name: &str) -> String {
    format!(
        "{}/../../tests/data/profiles/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

#[test]
fn synth_then_classify_interface() {
    let f = tmp("c.csv");
    let (ok, _, err) = jounce(&[
        "road",
        "synth",
        "--psd",
        "iso8608:C",
        "--length",
        "2000m",
        "--dx",
        "0.05m",
        "--seed",
        "7",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.starts_with("x_m,z_left_m,z_right_m\n"));
    assert_eq!(text.lines().count(), 40_002);
    let v = json(&["road", "classify", f.to_str().unwrap(), "--format", "json"]);
    assert_eq!(v["class"], "C");
    let gd = v["gd_n0"].as_f64().unwrap();
    assert!((gd / 256e-6 - 1.0).abs() < 0.25, "{gd}");
    assert_eq!(v["tracks"].as_object().unwrap().len(), 2);
}

#[test]
fn measured_profiles_uniform_and_resampled() {
    let a = json(&[
        "road",
        "classify",
        &data("measured_profile_1.txt"),
        "--format",
        "json",
    ]);
    let b = json(&[
        "road",
        "classify",
        &data("measured_profile_2.txt"),
        "--resample",
        "0.25m",
        "--format",
        "json",
    ]);
    assert!((a["length_m"].as_f64().unwrap() - 544.0).abs() < 1e-9);
    // The same road, sampled twice: the same class and a close Gd(n0).
    assert_eq!(a["class"], b["class"]);
    let (ga, gb) = (a["gd_n0"].as_f64().unwrap(), b["gd_n0"].as_f64().unwrap());
    assert!((ga / gb - 1.0).abs() < 0.3, "{ga} vs {gb}");
    let (ok, _, err) = jounce(&["road", "classify", &data("measured_profile_2.txt")]);
    assert!(
        !ok && err.contains("not evenly spaced") && err.contains("--resample"),
        "{err}"
    );
}

#[test]
fn bad_profile_files_get_clear_errors() {
    let cases = [
        ("one_column.txt", "0\n1\n2\n", "two columns"),
        (
            "backwards.txt",
            "0 1\n1 1\n0.5 1\n2 1\n3 1\n4 1\n5 1\n6 1\n7 1\n",
            "positions must increase",
        ),
        (
            "nan.txt",
            "0 1\n1 nan\n2 1\n3 1\n4 1\n5 1\n6 1\n7 1\n",
            "not a finite number",
        ),
        (
            "text.txt",
            "x,z\n0,1\n1,abc\n",
            ":3: error: `abc` is not a number",
        ),
        ("empty.txt", "# nothing\n", "no data rows"),
    ];
    for (name, body, want) in cases {
        let f = tmp(name);
        std::fs::write(&f, body).unwrap();
        let (ok, _, err) = jounce(&["road", "classify", f.to_str().unwrap()]);
        assert!(!ok, "{name} accepted");
        assert!(err.contains(want), "{name}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn random_json_interface() {
    let v = json(&[
        "random",
        "full-car-10dof",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
        "--output",
        "body.z.acc",
        "--format",
        "json",
    ]);
    let rms = v["outputs"]["body.z.acc"]["rms"].as_f64().unwrap();
    assert!(rms > 0.1 && rms < 10.0, "{rms}");
    let (ok, _, err) = jounce(&[
        "random",
        "quarter-car",
        "--road",
        "iso8608:Q",
        "--speed",
        "10",
    ]);
    assert!(!ok && err.contains("class"), "{err}");
}

#[test]
fn psd_plot_is_written() {
    let p = tmp("psd.svg");
    let (ok, _, err) = jounce(&[
        "road",
        "psd",
        &data("measured_profile_1.txt"),
        "--plot",
        p.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(roxmltree::Document::parse(&svg).is_ok());
    assert!(svg.contains("ISO 8608 B/C boundary") && svg.contains("spatial frequency (cycles/m)"));
}

#[test]
fn iri_json_interface_and_flat_road() {
    let v = json(&[
        "road",
        "iri",
        &data("measured_profile_1.txt"),
        "--segment",
        "100m",
        "--format",
        "json",
    ]);
    let iri = v["iri_m_per_km"].as_f64().unwrap();
    assert!(iri > 0.5 && iri < 10.0, "{iri}");
    let segs = v["tracks"]["z"]["segments"].as_array().unwrap();
    assert_eq!(segs.len(), 6);
    let f = tmp("flat.csv");
    let body: String = (0..400)
        .map(|i| format!("{},{}\n", i as f64 * 0.25, 100.0))
        .collect();
    std::fs::write(&f, body).unwrap();
    let v = json(&["road", "iri", f.to_str().unwrap(), "--format", "json"]);
    assert!(v["iri_m_per_km"].as_f64().unwrap().abs() < 1e-9);
}

#[test]
fn shapes_and_tabulated_spectra() {
    let (ok, out, err) = jounce(&[
        "road",
        "shape",
        "--shape",
        "bump:half-sine,height=10cm,length=0.5m,at=1m",
        "--length",
        "3m",
        "--dx",
        "0.25m",
    ]);
    assert!(ok, "{err}");
    assert_eq!(out.lines().count(), 14);
    assert!(out.contains("\n1.25,0.1\n"));
    let (ok, _, err) = jounce(&["road", "shape", "--shape", "wall", "--length", "3m"]);
    assert!(!ok && err.contains("unknown road shape"), "{err}");
    // A table sampled from the ISO class C power law interpolates it exactly (log-log), so the
    // random response must match `iso8608:C`.
    let f = tmp("c_table.csv");
    let rows: String = [0.001f64, 0.01, 0.1, 1.0, 10.0, 100.0]
        .iter()
        .map(|n| format!("{n},{}\n", 256e-6 * (n / 0.1).powi(-2)))
        .collect();
    std::fs::write(&f, format!("n,gd\n{rows}")).unwrap();
    let args = |road: &str| {
        json(&[
            "random",
            "quarter-car",
            "--road",
            road,
            "--speed",
            "20",
            "--output",
            "body.z.acc",
            "--format",
            "json",
        ])
    };
    let a = args(&format!("table:{}", f.display()))["outputs"]["body.z.acc"]["rms"]
        .as_f64()
        .unwrap();
    let b = args("iso8608:C")["outputs"]["body.z.acc"]["rms"]
        .as_f64()
        .unwrap();
    assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
    std::fs::write(&f, "n,gd\n0.1,1e-4\n0.05,1e-3\n").unwrap();
    let (ok, _, err) = jounce(&[
        "random",
        "quarter-car",
        "--road",
        &format!("table:{}", f.display()),
        "--speed",
        "20",
    ]);
    assert!(!ok && err.contains("increasing"), "{err}");
}
