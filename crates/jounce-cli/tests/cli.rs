//! The command-line interface used by outside checks.

mod common;

use common::{floats, jounce, json};

#[test]
fn presets_json_lists_every_required_preset() {
    let v = json(&["presets", "--format", "json"]);
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    for want in [
        "sdof-base",
        "quarter-car",
        "bounce-pitch",
        "half-car",
        "full-car-7dof",
        "full-car-10dof",
        "golden-car",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    for p in v.as_array().unwrap() {
        assert!(!p["description"].as_str().unwrap().is_empty());
    }
}

#[test]
fn modes_json_interface() {
    let v = json(&["modes", "full-car-10dof", "--format", "json"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 10);
    let mut last = 0.0;
    for m in modes {
        let f = m["undamped_hz"].as_f64().unwrap();
        assert!(f >= last, "not sorted");
        last = f;
        assert!(m["damped_hz"].is_f64() || m["damped_hz"].is_null());
        assert!(m["damping_ratio"].is_f64());
        assert!(m["dominant_dof"].is_string());
    }
    // Lateral mode: sqrt(4·5250/1100)/2π.
    let lat = (4.0 * 5250.0 / 1100.0_f64).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((modes[0]["undamped_hz"].as_f64().unwrap() - lat).abs() < 1e-9);
}

#[test]
fn modes_of_a_file_path_and_csv() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/gillespie-mustang.toml"
    );
    let v = json(&["modes", path, "--format", "json"]);
    assert_eq!(v["corners"].as_array().unwrap().len(), 2);
    let (ok, out, _) = jounce(&["modes", "quarter-car", "--format", "csv"]);
    assert!(ok);
    let header = out.lines().next().unwrap();
    assert!(header.starts_with(
        "mode,undamped_hz,damped_hz,damping_ratio,kind,dominant_dof,energy_fraction:body.z"
    ));
    assert_eq!(out.lines().count(), 3);
}

#[test]
fn channels_json_interface() {
    let v = json(&["channels", "quarter-car", "--format", "json"]);
    let list = v.as_array().unwrap();
    let find = |n: &str| {
        list.iter()
            .find(|c| c["name"] == n)
            .map(|c| c["unit"].as_str().unwrap().to_string())
    };
    assert_eq!(find("body.z").as_deref(), Some("m"));
    assert_eq!(find("body.z.acc").as_deref(), Some("m/s²"));
    assert_eq!(find("susp.deflection").as_deref(), Some("m"));
    assert_eq!(find("tire.force").as_deref(), Some("N"));
}

#[test]
fn matrices_export_is_symmetric_and_complete() {
    let v = json(&["matrices", "full-car-10dof", "--format", "json"]);
    assert_eq!(v["dofs"].as_array().unwrap().len(), 10);
    for key in ["mass", "damping", "stiffness"] {
        let m = v[key].as_array().unwrap();
        for (i, row) in m.iter().enumerate() {
            for (j, x) in row.as_array().unwrap().iter().enumerate() {
                assert_eq!(*x, m[j][i], "{key} not symmetric");
            }
        }
    }
    assert_eq!(v["road_stiffness"][0].as_array().unwrap().len(), 4);
    assert_eq!(v["state_space"]["a"].as_array().unwrap().len(), 20);
    assert_eq!(v["state_space"]["b"][0].as_array().unwrap().len(), 8);
}

#[test]
fn show_prints_a_file_that_loads_back() {
    let (ok, out, _) = jounce(&["show", "half-car"]);
    assert!(ok);
    let dir = std::env::temp_dir().join(format!("jounce-show-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("half.toml");
    std::fs::write(&f, &out).unwrap();
    let a = json(&["modes", f.to_str().unwrap(), "--format", "json"]);
    let b = json(&["modes", "half-car", "--format", "json"]);
    assert_eq!(a["modes"], b["modes"]);
    // --out writes the file; it refuses to overwrite the input model.
    let o = dir.join("modes.json");
    let (ok, stdout, _) = jounce(&[
        "modes",
        f.to_str().unwrap(),
        "--format",
        "json",
        "--out",
        o.to_str().unwrap(),
    ]);
    assert!(ok && stdout.is_empty());
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&o).unwrap()).unwrap();
    assert_eq!(written["modes"], b["modes"]);
    let (ok, _, err) = jounce(&["modes", f.to_str().unwrap(), "--out", f.to_str().unwrap()]);
    assert!(
        !ok && err.contains("refusing to overwrite the input"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&f).unwrap(),
        out,
        "input was modified"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp-")
        })
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn weighting_json_interface() {
    let v = json(&[
        "weighting",
        "wk",
        "--frequencies",
        "1,4,8,16",
        "--format",
        "json",
    ]);
    let m = floats(&v["magnitude"]);
    // ISO 2631-1 Table 3: 0.482, 0.967, 1.036, 0.768.
    for (got, want) in m.iter().zip([0.482, 0.967, 1.036, 0.768]) {
        assert!((got - want).abs() < 0.0015, "{got} vs {want}");
    }
    assert_eq!(v["frequency_hz"].as_array().unwrap().len(), 4);
    assert_eq!(v["phase_deg"].as_array().unwrap().len(), 4);
    // The digital filter at 1 kHz is within 1.5 % of the analog weighting.
    let v = json(&[
        "weighting",
        "wk",
        "--frequencies",
        "1,4,8,16",
        "--fs",
        "1000",
        "--format",
        "json",
    ]);
    let d = v["digital"]["magnitude"].as_array().unwrap();
    for (a, b) in m.iter().zip(d) {
        assert!((b.as_f64().unwrap() / a - 1.0).abs() < 0.015);
    }
    assert_eq!(v["digital"]["sos"][0].as_array().unwrap().len(), 6);
    let (ok, _, err) = jounce(&["weighting", "wz"]);
    assert!(!ok && err.contains("wk, wd"), "{err}");
}
