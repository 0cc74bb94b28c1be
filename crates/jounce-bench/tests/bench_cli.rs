//! Smoke tests of the harness: each kind of workload runs (tiny sizes) and prints the JSON that
//! `bench/peers/*.py` read.

use std::process::Command;

fn run(args: &[&str]) -> (bool, serde_json::Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_jounce-bench"))
        .args(args)
        .output()
        .expect("jounce-bench runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let v = serde_json::from_str(&stdout).unwrap_or(serde_json::Value::Null);
    (
        out.status.success(),
        v,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn frequency_and_comfort_workloads_print_their_json() {
    let (ok, v, err) = run(&["w1", "--points", "50", "--repeat", "1"]);
    assert!(ok, "{err}");
    assert_eq!(v["workload"], "w1");
    assert_eq!(v["outputs"], 10);
    assert_eq!(v["method"], "modal");
    assert!(v["min_s"].as_f64().unwrap() > 0.0);

    let (ok, v, err) = run(&["random", "--points", "50", "--repeat", "1"]);
    assert!(ok, "{err}");
    assert_eq!(v["points"], 50);

    let (ok, v, err) = run(&["w5", "--points", "5000"]);
    assert!(ok, "{err}");
    assert_eq!(v["samples_per_axis"], 5000);
    assert_eq!(v["a_w"].as_array().unwrap().len(), 3);
}

#[test]
fn unknown_workloads_and_methods_are_errors() {
    let (ok, _, err) = run(&["w9"]);
    assert!(!ok && err.contains("unknown workload `w9`"), "{err}");
    let (ok, _, err) = run(&["w1", "--points", "10", "--method", "fast"]);
    assert!(!ok && err.contains("unknown method `fast`"), "{err}");
    let (ok, _, err) = run(&["w3", "--method", "euler"]);
    assert!(!ok && err.contains("w3 method `euler`"), "{err}");
}
