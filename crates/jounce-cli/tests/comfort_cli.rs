//! `jounce comfort RECORDING.csv` on generated recordings.

mod common;

use std::f64::consts::PI;
use std::io::Write;

use common::{jounce, json};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jounce-comfort-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A 4 Hz sine of amplitude 1 m/s² on z, 1 kHz, with a time column.
fn sine_file(name: &str, seconds: usize) -> std::path::PathBuf {
    let p = tmp(name);
    let mut f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
    writeln!(f, "time_s,z").unwrap();
    for i in 0..seconds * 1000 {
        let t = i as f64 / 1000.0;
        writeln!(f, "{t},{}", (2.0 * PI * 4.0 * t).sin()).unwrap();
    }
    p
}

#[test]
fn comfort_json_interface_on_a_sine() {
    let p = sine_file("sine.csv", 40);
    let v = json(&[
        "comfort",
        p.to_str().unwrap(),
        "--axes",
        "z",
        "--weighting",
        "wk",
        "--skip",
        "10",
        "--format",
        "json",
    ]);
    let z = &v["axes"]["z"];
    // Wk(4 Hz) = 0.967 (ISO 2631-1 Table 3): a_w = W·A/√2, VDV = W·A·(3T/8)^¼, crest √2.
    let w = 0.967;
    let a_w = z["a_w"].as_f64().unwrap();
    assert!((a_w / (w / 2f64.sqrt()) - 1.0).abs() < 2e-3, "{a_w}");
    let vdv = z["vdv"].as_f64().unwrap();
    assert!(
        (vdv / (w * (3.0 * 30.0f64 / 8.0).powf(0.25)) - 1.0).abs() < 2e-3,
        "{vdv}"
    );
    assert!((z["crest_factor"].as_f64().unwrap() - 2f64.sqrt()).abs() < 2e-3);
    assert!((v["fs_hz"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    let m = z["mtvv"].as_f64().unwrap();
    assert!(m >= a_w && m < 1.01 * a_w);
    // Health: A(8) = a_w·√(T/8 h) for the given exposure; 0.68 m/s² over 2 h → 0.34, below action.
    let args = [
        "comfort",
        p.to_str().unwrap(),
        "--skip",
        "10",
        "--exposure",
        "2h",
        "--format",
        "json",
    ];
    let v = json(&args);
    let h = &v["health"];
    assert!((h["a8_m_per_s2"].as_f64().unwrap() - a_w * 0.5).abs() < 1e-12);
    assert_eq!(h["directive_2002_44_a8"], "below-action");
    // One-third-octave spectrum: the 4 Hz band carries the whole sine, RMS 1/√2 (unweighted).
    let bands = v["third_octave"]["z"].as_array().unwrap();
    let b4 = bands
        .iter()
        .find(|b| (b["centre_hz"].as_f64().unwrap() - 3.981).abs() < 1e-3)
        .unwrap();
    assert!(
        (b4["rms"].as_f64().unwrap() - 0.5f64.sqrt()).abs() < 0.01,
        "{b4}"
    );
    assert!(v["motion_sickness"]["msdv_m_per_s1_5"].as_f64().unwrap() > 0.0);
    let plot = tmp("bands.svg");
    let (ok, _, err) = jounce(&[
        "comfort",
        p.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(std::fs::read_to_string(&plot).unwrap().contains("FDP 24 h"));
    // 0.684 m/s² lies only in the 0.5–1 m/s² band.
    assert_eq!(
        v["comfort"]["reactions"],
        serde_json::json!(["fairly uncomfortable"])
    );
    // --no-spectra: the same metrics and guidance, no bands; no plot of the bands it leaves out.
    let mut lean = json(&[&args[..], &["--no-spectra"]].concat());
    assert_eq!(lean["third_octave"], serde_json::json!({}));
    let mut full = v.clone();
    for r in [&mut lean, &mut full] {
        let o = r.as_object_mut().unwrap();
        o.remove("third_octave");
        o.remove("peak_rss_kib");
    }
    assert_eq!(lean, full);
    let (ok, _, err) = jounce(&[
        "comfort",
        p.to_str().unwrap(),
        "--no-spectra",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("--no-spectra"), "{err}");
}

#[test]
fn memory_does_not_grow_with_the_recording() {
    // Both past the reader's fixed chunk buffers (two halves of 4 MiB parsed in parallel): the
    // 400 s file is ≈ 10 MB of text, the 1,600 s one ≈ 40 MB.
    let small = sine_file("short.csv", 400);
    let long = sine_file("long.csv", 1600);
    let rss = |p: &std::path::Path| {
        json(&["comfort", p.to_str().unwrap(), "--format", "json"])["peak_rss_kib"]
            .as_f64()
            .unwrap()
    };
    let (a, b) = (rss(&small), rss(&long));
    // 4× the samples: 30 MB more text, whose numbers held in memory would be 20 MB of f64. The
    // reader holds two blocks of rows (the one being filtered, the next being parsed on another
    // thread), so the peak depends on how glibc's per-thread arenas place them, not on the
    // length: measured 25.9 vs 25.9 MB before the overlap, 26.4 vs 28.6 MB and, on 10, 40 and
    // 94 MB files, 33.4, 32.7 and 37.4 MB after it. 8 MB is well below any growth with the
    // length (the old test's 20 s file stayed inside the first chunk, 11 MB).
    assert!(b - a < 8192.0, "{a} KiB vs {b} KiB");
}

#[test]
fn malformed_recordings_get_clear_errors() {
    let cases = [
        (
            "text.csv",
            "time_s,z\n0,1\n0.001,abc\n",
            ":3: error: `abc` in column `z`",
        ),
        ("axis.csv", "time_s,z\n0,1\n0.001,2\n", "no column `x`"),
        (
            "uneven.csv",
            "time_s,z\n0,1\n0.001,2\n0.002,1\n0.0035,3\n",
            ":5: error: uneven time column",
        ),
        ("empty.csv", "", "empty"),
        ("nofs.csv", "z\n1\n2\n", "no sample rate"),
    ];
    for (name, body, want) in cases {
        let p = tmp(name);
        std::fs::write(&p, body).unwrap();
        let axes = if name == "axis.csv" { "x,z" } else { "z" };
        let (ok, _, err) = jounce(&["comfort", p.to_str().unwrap(), "--axes", axes]);
        assert!(!ok, "{name} accepted");
        assert!(err.contains(want), "{name}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn model_comfort_on_sinusoidal_and_random_roads() {
    let v = json(&[
        "comfort",
        "full-car-10dof",
        "--channel",
        "seat_driver.z.acc",
        "--road",
        "sine:wavelength=4.5m,amplitude=50mm",
        "--speed",
        "1km/h..200km/h",
        "--points",
        "200",
        "--format",
        "json",
    ]);
    let ch = &v["channels"]["seat_driver.z.acc"];
    let pts = ch["points"].as_array().unwrap();
    assert_eq!(pts.len(), 200);
    // a_w = Wk(f)·RMS at every point; at 34 km/h the 1-minute FDP boundary is exceeded.
    let p34 = &pts[33];
    let f = p34["frequency_hz"].as_f64().unwrap();
    assert!((f - 34.0 / 3.6 / 4.5).abs() < 1e-9);
    assert!(p34["fdp_exceeded"]
        .as_array()
        .unwrap()
        .iter()
        .any(|x| x == "1 min"));
    assert!(ch["fdp_exceeded_speed_ranges"]["24 h"].is_array());
    let r = json(&[
        "comfort",
        "quarter-car",
        "--channel",
        "body.z.acc",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
        "--format",
        "json",
    ]);
    let e = &r["channels"]["body.z.acc"]["per_speed"][0];
    assert!(
        e["a_w"].as_f64().unwrap() > 0.0
            && e["a_w"].as_f64().unwrap() < e["rms"].as_f64().unwrap() * 1.1
    );
    assert_eq!(e["bands"].as_array().unwrap().len(), 20);
    let (ok, _, err) = jounce(&[
        "comfort",
        "quarter-car",
        "--channel",
        "body.z",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
    ]);
    assert!(!ok && err.contains("acceleration channel"), "{err}");
}

/// A Parquet recording (written here by the `parquet` crate: `time_s`, x, y, z as DOUBLE in
/// three row groups) gives the metrics of the same numbers as CSV, and a 4 Hz sine on z its
/// closed-form a_w = Wk(4 Hz)·A/√2.
#[cfg(feature = "parquet")]
#[test]
fn parquet_recording_equals_the_csv() {
    use std::sync::Arc;

    use parquet::basic::{Repetition, Type as Physical};
    use parquet::data_type::DoubleType;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;

    let n = 30_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / 1000.0).collect();
    let cols: Vec<Vec<f64>> = vec![
        t.clone(),
        t.iter().map(|t| 0.3 * (2.0 * PI * 1.1 * t).sin()).collect(),
        t.iter().map(|t| 0.2 * (2.0 * PI * 6.3 * t).cos()).collect(),
        t.iter().map(|t| (2.0 * PI * 4.0 * t).sin()).collect(),
    ];
    let names = ["time_s", "x", "y", "z"];
    let csv = tmp("rec.csv");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&csv).unwrap());
    writeln!(f, "time_s,x,y,z").unwrap();
    for i in 0..n {
        let row: Vec<String> = cols.iter().map(|c| c[i].to_string()).collect();
        writeln!(f, "{}", row.join(",")).unwrap();
    }
    drop(f);
    let pq = tmp("rec.parquet");
    let fields = names
        .iter()
        .map(|n| {
            Arc::new(
                Type::primitive_type_builder(n, Physical::DOUBLE)
                    .with_repetition(Repetition::REQUIRED)
                    .build()
                    .unwrap(),
            )
        })
        .collect();
    let schema = Arc::new(
        Type::group_type_builder("rec")
            .with_fields(fields)
            .build()
            .unwrap(),
    );
    let props = Arc::new(WriterProperties::builder().build());
    let mut w =
        SerializedFileWriter::new(std::fs::File::create(&pq).unwrap(), schema, props).unwrap();
    for (a, b) in [(0, 10_000), (10_000, 25_000), (25_000, n)] {
        let mut g = w.next_row_group().unwrap();
        let mut k = 0;
        while let Some(mut c) = g.next_column().unwrap() {
            c.typed::<DoubleType>()
                .write_batch(&cols[k][a..b], None, None)
                .unwrap();
            c.close().unwrap();
            k += 1;
        }
        g.close().unwrap();
    }
    w.close().unwrap();
    let run = |p: &std::path::Path| {
        json(&[
            "comfort",
            p.to_str().unwrap(),
            "--axes",
            "x,y,z",
            "--format",
            "json",
        ])
    };
    let (a, b) = (run(&csv), run(&pq));
    assert!((b["fs_hz"].as_f64().unwrap() - 1000.0).abs() < 1e-6);
    assert_eq!(b["samples"], n);
    for ax in ["x", "y", "z"] {
        for m in ["a_w", "vdv", "mtvv", "crest_factor"] {
            let (p, q) = (
                a["axes"][ax][m].as_f64().unwrap(),
                b["axes"][ax][m].as_f64().unwrap(),
            );
            assert!((p - q).abs() <= 1e-12 * q.abs(), "{ax} {m}: {p} vs {q}");
        }
    }
    let a_w = b["axes"]["z"]["a_w"].as_f64().unwrap();
    assert!((a_w / (0.967 / 2f64.sqrt()) - 1.0).abs() < 3e-3, "{a_w}");
    // A missing axis names the columns.
    let (ok, _, err) = jounce(&["comfort", pq.to_str().unwrap(), "--axes", "q"]);
    assert!(
        !ok && err.contains("no column `q`") && err.contains("time_s, x, y, z"),
        "{err}"
    );
}

/// Without the feature a Parquet recording is refused with the rebuild to do.
#[cfg(not(feature = "parquet"))]
#[test]
fn parquet_recording_without_the_feature_says_how_to_get_it() {
    let p = tmp("none.parquet");
    std::fs::write(&p, b"PAR1").unwrap();
    let (ok, _, err) = jounce(&["comfort", p.to_str().unwrap()]);
    assert!(!ok && err.contains("--features parquet"), "{err}");
}
