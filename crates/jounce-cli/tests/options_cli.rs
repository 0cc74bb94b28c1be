//! `--format`, `--out` and `--plot` mean the same on every command, or are refused.

mod common;

use common::{floats, jounce, json};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jounce-options-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `element-curve --format table` is an aligned table (it printed CSV): the quarter car's linear
/// spring (22 kN/m) gives F = k·δ on every row.
#[test]
fn element_curve_as_a_table() {
    let (ok, out, err) = jounce(&[
        "element-curve",
        "quarter-car",
        "susp",
        "--range=0mm..10mm",
        "--points",
        "3",
    ]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert!(
        lines[0].contains("susp") && !lines[0].contains(','),
        "{out}"
    );
    assert!(
        lines[2].contains("deflection m") && lines[2].contains("force N"),
        "{out}"
    );
    let rows: Vec<(f64, f64)> = lines[4..]
        .iter()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect();
    assert_eq!(rows.len(), 3, "{out}");
    for (i, (d, f)) in rows.iter().enumerate() {
        let want = 0.005 * i as f64;
        assert!((d - want).abs() < 1e-12, "{d} vs {want}");
        assert!(
            (f - 22_000.0 * want).abs() < 1e-6,
            "{f} vs {}",
            22_000.0 * want
        );
    }
}

/// `statics --format csv` carries the full-precision values of the JSON (it was rounded).
#[test]
fn statics_csv_is_full_precision() {
    let v = json(&["statics", "quarter-car", "--format", "json"]);
    let (ok, csv, err) = jounce(&["statics", "quarter-car", "--format", "csv"]);
    assert!(ok, "{err}");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "element,law,deflection_m,force_n,tangent_n_per_m,damping_n_s_per_m"
    );
    let elements = v["elements"].as_array().unwrap();
    for (line, e) in lines.zip(elements) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], e["name"].as_str().unwrap());
        // serde_json parses to within an ulp; the CSV's rounding would be far coarser.
        for (cell, key) in [(cells[2], "deflection_m"), (cells[3], "force_n")] {
            let (x, j): (f64, f64) = (cell.parse().unwrap(), e[key].as_f64().unwrap());
            assert!((x - j).abs() <= 1e-15 * j.abs(), "{line}: {key} {j}");
        }
    }
}

/// `--out` writes what standard output would show, on commands that gained it too.
#[test]
fn out_writes_what_standard_output_shows() {
    for args in [
        &[
            "weighting",
            "wk",
            "--frequencies",
            "1,4,8",
            "--format",
            "csv",
        ][..],
        &["presets"][..],
        &["channels", "quarter-car", "--format", "json"][..],
    ] {
        let (ok, stdout, err) = jounce(args);
        assert!(ok, "{err}");
        let f = tmp(&format!("{}.out", args[0]));
        let out = f.to_str().unwrap();
        let (ok, shown, err) = jounce(&[args, &["--out", out]].concat());
        assert!(ok && shown.is_empty(), "{err}");
        assert_eq!(std::fs::read_to_string(&f).unwrap(), stdout, "{args:?}");
    }
    // The weighting's curve at the frequencies asked for.
    let v = json(&[
        "weighting",
        "wk",
        "--frequencies",
        "1,4,8",
        "--format",
        "json",
    ]);
    assert_eq!(floats(&v["frequency_hz"]), [1.0, 4.0, 8.0]);
}

/// Options a command does not honour are refused, and nothing is written.
#[test]
fn options_a_command_does_not_honour_are_refused() {
    let f = tmp("series.json");
    let (ok, _, err) = jounce(&[
        "simulate",
        "quarter-car",
        "--duration",
        "0.1s",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("CSV or Parquet"), "{err}");
    assert!(!f.exists());
    let f = tmp("comfort.svg");
    let (ok, _, err) = jounce(&[
        "comfort",
        "quarter-car",
        "--channel",
        "body.z.acc",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
        "--plot",
        f.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("--plot"), "{err}");
    assert!(!f.exists());
    let (ok, _, err) = jounce(&["matrices", "quarter-car", "--format", "csv"]);
    assert!(!ok && err.contains("JSON only"), "{err}");
}

/// A channel that does not exist is named by the option it came from.
#[test]
fn comfort_names_its_channel_option() {
    let (ok, _, err) = jounce(&[
        "comfort",
        "quarter-car",
        "--channel",
        "nope",
        "--road",
        "iso8608:C",
        "--speed",
        "80km/h",
    ]);
    assert!(
        !ok && err.contains("--channel") && !err.contains("--output"),
        "{err}"
    );
}
