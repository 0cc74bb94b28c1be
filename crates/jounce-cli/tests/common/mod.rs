//! Helpers shared by the CLI tests.
#![allow(dead_code)]

use std::process::Command;

/// Run the `jounce` binary: (success, stdout, stderr).
pub fn jounce(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// Run and parse standard output as JSON; panics with stderr on failure.
pub fn json(args: &[&str]) -> serde_json::Value {
    let (ok, out, err) = jounce(args);
    assert!(ok, "{args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: bad JSON {e}: {out}"))
}

/// A JSON array of numbers as a vector; panics if it is not one.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}
