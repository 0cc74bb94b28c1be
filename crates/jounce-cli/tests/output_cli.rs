//! Writing results: standard output errors, and profile files the reliability campaign found.

mod common;

use std::io::Read;
use std::process::{Command, Stdio};

use common::{jounce, json};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jounce-output-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// `> /dev/full`: the write fails, and the command must say so and fail.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_write_to_standard_output_is_an_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["modes", "full-car-10dof", "--format", "json"])
        .stdout(full)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("cannot write to standard output"), "{err}");
}

/// A reader that closes the pipe after the first bytes (`| head -c 10`) is not an error.
#[test]
fn a_closed_pipe_is_not_an_error() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["matrices", "full-car-10dof"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 10];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // stdout is dropped here: the pipe is closed.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(out.status.success(), "{err}");
    assert!(err.is_empty(), "{err}");
}

/// The same profile written four ways (BOM, CR-only, CRLF, semicolons) classifies the same.
#[test]
fn profile_encodings_give_the_same_class() {
    let rows: String = (0..2000)
        .map(|i| {
            let x = i as f64 * 0.25;
            format!("{x},{}\n", 0.002 * (0.37 * i as f64).sin())
        })
        .collect();
    let plain = format!("x,z\n{rows}");
    let variants = [
        ("plain.csv", plain.clone()),
        ("bom.csv", format!("\u{feff}{rows}")),
        ("cr.csv", plain.replace('\n', "\r")),
        ("crlf.csv", plain.replace('\n', "\r\n")),
        ("semi.csv", plain.replace(',', ";")),
    ];
    let mut gd = Vec::new();
    for (name, body) in variants {
        let f = tmp(name);
        std::fs::write(&f, body).unwrap();
        let v = json(&["road", "classify", f.to_str().unwrap(), "--format", "json"]);
        assert_eq!(v["length_m"].as_f64(), Some(1999.0 * 0.25), "{name}");
        gd.push(v["gd_n0"].as_f64().unwrap());
    }
    assert!(gd.iter().all(|g| *g == gd[0]), "{gd:?}");
}

#[test]
fn malformed_rows_name_their_line() {
    let cases = [
        (
            "decimal.csv",
            "0,001;0,0314\n0,002;0,0315\n",
            ":1: error: `0,001`",
            "decimal point",
        ),
        (
            "wide.csv",
            "x,z\n0,1\n1,2,3\n",
            ":3: error: 3 fields",
            "header",
        ),
    ];
    for (name, body, want, also) in cases {
        let f = tmp(name);
        std::fs::write(&f, body).unwrap();
        let (ok, _, err) = jounce(&["road", "classify", f.to_str().unwrap()]);
        assert!(
            !ok && err.contains(want) && err.contains(also),
            "{name}: {err}"
        );
    }
}

/// `--plot` on a profile command that draws none is refused, not ignored.
#[test]
fn plot_is_refused_where_nothing_is_drawn() {
    let f = tmp("unused.svg");
    let (ok, _, err) = jounce(&["road", "classify", "x.csv", "--plot", f.to_str().unwrap()]);
    assert!(!ok && err.contains("--plot"), "{err}");
    assert!(!f.exists());
}
