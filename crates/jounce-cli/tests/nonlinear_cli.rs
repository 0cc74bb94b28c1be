//! `jounce sweep-sine`, `hb` and `duffing`: the JSON shapes outside checks rely on, and errors.

use std::process::Command;

const DUFFING: &str = r#"[model]
name = "duffing"

[[body]]
name = "mass"
mass = "1 kg"
dofs = ["z"]

[[element]]
name = "spring"
type = "spring-damper"
from = "ground"
to = "mass"
stiffness = 39.47841760435743
damping = 0.6283185307179586
cubic = 100
preload = 9.80665
"#;

fn model() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("jounce-nonlinear-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("duffing.toml");
    std::fs::write(&p, DUFFING).unwrap();
    p
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn sweep_sine_json_has_up_down_and_jumps() {
    let m = model();
    let (ok, out, err) = run(&[
        "sweep-sine",
        m.to_str().unwrap(),
        "--force",
        "mass.z=0.5N",
        "--from",
        "1.0",
        "--to",
        "1.4",
        "--step",
        "0.01",
        "--dwell",
        "60",
        "--dt",
        "0.02",
        "--direction",
        "both",
        "--output",
        "mass.z",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for d in ["up", "down"] {
        assert_eq!(v[d]["frequency_hz"].as_array().unwrap().len(), 41);
        assert_eq!(
            v[d]["outputs"]["mass.z"]["amplitude"]
                .as_array()
                .unwrap()
                .len(),
            41
        );
    }
    let jumps = v["jumps"].as_array().unwrap();
    assert_eq!(jumps.len(), 2, "{jumps:?}");
    assert!(jumps
        .iter()
        .any(|j| j["direction"] == "up" && j["channel"] == "mass.z"));
    assert!(jumps
        .iter()
        .any(|j| j["direction"] == "down" && j["frequency_hz"].as_f64().is_some()));
}

#[test]
fn hb_json_has_the_curve_stability_and_folds() {
    let m = model();
    let (ok, out, err) = run(&[
        "hb",
        m.to_str().unwrap(),
        "--force",
        "mass.z=0.5N",
        "--from",
        "0.8",
        "--to",
        "1.6",
        "--harmonics",
        "3",
        "--output",
        "mass.z",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let n = v["frequency_hz"].as_array().unwrap().len();
    assert_eq!(
        v["outputs"]["mass.z"]["amplitude"]
            .as_array()
            .unwrap()
            .len(),
        n
    );
    assert_eq!(v["stable"].as_array().unwrap().len(), n);
    assert_eq!(v["folds"].as_array().unwrap().len(), 2);
    assert!(v["folds"][0]["frequency_hz"].as_f64().unwrap() > 1.0);
}

#[test]
fn duffing_writes_both_series_and_refuses_bad_pulses() {
    let (ok, out, err) = run(&[
        "duffing",
        "--gamma",
        "0.1",
        "--omega",
        "1",
        "--epsilon",
        "0.6",
        "--pulse",
        "cosine:a=2,duration=1.5",
        "--lambda",
        "0,0.5",
        "--duration",
        "5",
        "--format",
        "csv",
    ]);
    assert!(ok, "{err}");
    let header = out.lines().next().unwrap();
    assert!(
        header.starts_with("time_s,force,rk4,ultraspherical_lambda_0,ultraspherical_lambda_0.5"),
        "{header}"
    );
    let (ok, _, err) = run(&["duffing", "--pulse", "cosine:duration=1"]);
    assert!(
        !ok && err.contains("--pulse") && err.contains("a=…"),
        "{err}"
    );
    let (ok, _, err) = run(&["duffing", "--pulse", "step", "--lambda", "-1"]);
    assert!(!ok && err.contains("--lambda"), "{err}");
}

#[test]
fn sweep_sine_refuses_a_missing_excitation_and_a_bad_step() {
    let m = model();
    let (ok, _, err) = run(&[
        "sweep-sine",
        m.to_str().unwrap(),
        "--from",
        "1",
        "--to",
        "2",
        "--step",
        "0.1",
    ]);
    assert!(!ok && err.contains("--force"), "{err}");
    let (ok, _, err) = run(&[
        "sweep-sine",
        m.to_str().unwrap(),
        "--force",
        "mass.z=1N",
        "--from",
        "1",
        "--to",
        "2",
        "--step",
        "0",
    ]);
    assert!(!ok && err.contains("--step"), "{err}");
}

/// `--plot` of the three commands: the sweep's up and down curves with the jumps, harmonic
/// balance's stable and unstable branches with the folds, Duffing's series and its differences
/// against ε, each labelled (SVG texts) and written as PNG too.
#[test]
fn sweeps_hb_and_duffing_plot_what_they_found() {
    let m = model();
    let dir = m.parent().unwrap().to_path_buf();
    let svg_texts = |p: &std::path::Path| {
        let s = std::fs::read_to_string(p).unwrap();
        assert!(
            s.starts_with("<svg") || s.contains("<svg"),
            "{}",
            p.display()
        );
        s
    };
    let sweep = dir.join("sweep.svg");
    let (ok, _, err) = run(&[
        "sweep-sine",
        m.to_str().unwrap(),
        "--force",
        "mass.z=0.5N",
        "--from",
        "1.0",
        "--to",
        "1.4",
        "--step",
        "0.01",
        "--dwell",
        "60",
        "--dt",
        "0.02",
        "--output",
        "mass.z",
        "--plot",
        sweep.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let s = svg_texts(&sweep);
    for want in [
        "mass.z up",
        "mass.z down",
        "jumps ↑ (up)",
        "jumps ↓ (down)",
        "frequency (Hz)",
        "amplitude (m)",
    ] {
        assert!(s.contains(want), "no `{want}` in the sweep plot");
    }
    for ext in ["svg", "png"] {
        let hb = dir.join(format!("hb.{ext}"));
        let (ok, _, err) = run(&[
            "hb",
            m.to_str().unwrap(),
            "--force",
            "mass.z=0.5N",
            "--from",
            "0.8",
            "--to",
            "1.6",
            "--harmonics",
            "3",
            "--output",
            "mass.z",
            "--plot",
            hb.to_str().unwrap(),
            "--format",
            "json",
        ]);
        assert!(ok, "{err}");
        if ext == "svg" {
            let s = svg_texts(&hb);
            // The Duffing curve between its two folds is unstable.
            for want in ["mass.z stable", "mass.z unstable", "mass.z folds"] {
                assert!(s.contains(want), "no `{want}` in the HB plot");
            }
        } else {
            let png = std::fs::read(&hb).unwrap();
            assert_eq!(&png[1..4], b"PNG");
            assert!(png.len() > 10_000);
        }
    }
    let scan = dir.join("duffing.svg");
    let (ok, _, err) = run(&[
        "duffing",
        "--pulse",
        "cosine:a=2,duration=1.5",
        "--duration",
        "10",
        "--epsilon-scan",
        "0.1,0.3,0.6",
        "--plot",
        scan.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let s = svg_texts(&scan);
    for want in ["λ = 0", "λ = 0.5", "ε", "relative difference"] {
        assert!(s.contains(want), "no `{want}` in the Duffing plot");
    }
}
