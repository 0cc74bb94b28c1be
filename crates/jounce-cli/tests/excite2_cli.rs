//! `jounce excite` options of the on-board excitation's second part: `--powertrain` (the
//! powertrain on mounts), `--plot` (a Campbell diagram, or the total RMS), `--simulate` (the
//! sources in the time domain, with ISO 2631 comfort), and `--tracks width:` of the road
//! commands.

mod common;

use common::{jounce, json};

const SHAKE_CAR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/shake-car.toml");

fn cabin_peak(extra: &[&str]) -> (f64, usize) {
    let mut args = vec![
        "excite",
        SHAKE_CAR,
        "--source",
        "tire:corner=wheel,orders=1,radial=100N",
        "--speed",
        "7.5..37.7",
        "--speeds",
        "401",
        "--output",
        "cabin.z",
        "--form",
        "acceleration",
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    let v = json(&args);
    let peak = v["orders"][0]["outputs"][0]["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .fold(0.0, f64::max);
    (peak, v["modes"].as_array().unwrap().len())
}

#[test]
fn powertrain_on_mounts_lowers_the_shake_peak() {
    let (rigid, modes_rigid) = cabin_peak(&[]);
    let (mounted, modes_mounted) =
        cabin_peak(&["--powertrain", "on=front,mass=65kg,ixx=0,fz=10Hz,zeta=0.15"]);
    assert_eq!((modes_rigid, modes_mounted), (3, 4));
    // The library test solves the same models by hand: 3.40 → 0.565 m/s² (about 83 % lower).
    assert!(mounted / rigid < 0.2, "{rigid} → {mounted}");
    let (ok, _, err) = jounce(&[
        "excite",
        SHAKE_CAR,
        "--source",
        "tire:corner=wheel",
        "--powertrain",
        "on=chassis,mass=65kg",
    ]);
    assert!(
        !ok && err.contains("powertrain.on") && err.contains("chassis"),
        "{err}"
    );
    let (ok, _, err) = jounce(&[
        "excite",
        SHAKE_CAR,
        "--source",
        "tire:corner=wheel",
        "--powertrain",
        "on=front,mass=65kg,fz=-1Hz",
    ]);
    assert!(!ok && err.contains("powertrain.fz"), "{err}");
}

#[test]
fn plot_draws_a_campbell_diagram_or_the_totals() {
    let dir = std::env::temp_dir().join(format!("jounce-excite2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("campbell.svg");
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel,orders=1..2",
        "--speeds",
        "40",
        "--output",
        "wheel.z",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "frequency (Hz)",
        "speed (km/h)",
        "Campbell",
        "wheel.z",
        "tire wheel ×2",
    ] {
        assert!(text.contains(want), "no `{want}` in the Campbell SVG");
    }
    let total = dir.join("total.svg");
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel,orders=1..2",
        "--speeds",
        "40",
        "--output",
        "wheel.z",
        "--plot-kind",
        "total",
        "--plot",
        total.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&total).unwrap();
    assert!(text.contains("RMS") && !text.contains("frequency (Hz)"));
    let png = dir.join("campbell.png");
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_runs_the_sources_in_the_time_domain_with_comfort() {
    let v = json(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel,orders=1..2,radial=100N/70N",
        "--speed",
        "25",
        "--simulate",
        "12s",
        "--sim-output",
        "body.z.acc",
        "--comfort",
        "--comfort-skip",
        "4s",
        "--format",
        "json",
    ]);
    let a_w = v["outputs"]["body.z.acc"]["comfort"]["a_w"]
        .as_f64()
        .unwrap();
    // The library test compares a_w with the tracked harmonics weighted by Wk (1 %); here the
    // CLI's wiring: the same request through the library gives the same number.
    let req = jounce::study::excite::ExciteRequest {
        sources: vec!["tire:corner=wheel,orders=1..2,radial=100N/70N"
            .parse()
            .unwrap()],
        speed_from: 25.0,
        speed_to: 25.0,
        speeds: 1,
        ..Default::default()
    };
    let mut sim = jounce::study::simulate::SimulateRequest::new(12.0);
    sim.outputs = vec!["body.z.acc".into()];
    sim.comfort = Some(jounce::study::simulate::ComfortOptions {
        weighting: None,
        skip: 4.0,
    });
    let m = jounce::model::presets::load("quarter-car")
        .unwrap()
        .unwrap();
    let run = req.simulate(&m, 25.0, 0.0, &sim, &mut |_| {}).unwrap();
    assert!(
        (a_w - run.comfort[0].metrics.a_w).abs() <= 1e-12 * a_w,
        "{a_w}"
    );
    assert!(a_w > 0.0);
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel",
        "--comfort",
    ]);
    assert!(!ok && err.contains("--simulate"), "{err}");
    let (ok, _, err) = jounce(&[
        "excite",
        "quarter-car",
        "--source",
        "tire:corner=wheel",
        "--speed",
        "25",
    ]);
    assert!(!ok && err.contains("A..B"), "{err}");
}

#[test]
fn road_synth_takes_the_width_track_model() {
    let (ok, text, err) = jounce(&[
        "road",
        "synth",
        "--psd",
        "iso8608:C",
        "--length",
        "100m",
        "--tracks",
        "width:t=1.5m",
    ]);
    assert!(ok, "{err}");
    assert!(text.lines().count() > 100);
    let (ok, _, err) = jounce(&[
        "road",
        "synth",
        "--psd",
        "iso8608:C",
        "--length",
        "100m",
        "--tracks",
        "width:t=0m",
    ]);
    assert!(!ok && err.contains("width.t"), "{err}");
}
