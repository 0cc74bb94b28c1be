//! Seed S3's damping study: quarter car and half car over a 10 cm step while the suspension
//! damping is swept (0 … 3000 N·s/m for the quarter car, 0 … 1500 for the half car). Prints
//! the peak body heave, the overshoot above the final value and the 2 % settling time.
//!
//! `cargo run --release -p jounce --example s3_damping`

use jounce::model::{presets, Model};
use jounce::road::shapes::Shape;
use jounce::time::inputs::Inputs;
use jounce::time::simulate::{simulate, Method, SimSpec};

/// The preset with each named damper set to `c` (N·s/m): parameter edits, re-assembled.
fn with_damping(base: &Model, dampers: &[&str], c: f64) -> Model {
    let edits: Vec<(String, f64)> = dampers
        .iter()
        .map(|d| (format!("{d}.damping"), c))
        .collect();
    let edits: Vec<(&str, f64)> = edits.iter().map(|(p, v)| (p.as_str(), *v)).collect();
    base.with_params(&edits).expect("valid model")
}

fn main() {
    let step = Inputs::shape_road(
        Shape::Ramp {
            height: 0.1,
            length: 0.0,
            at: 1.0,
        },
        1.0,
        10.0,
    );
    let spec = SimSpec {
        duration: 8.0,
        dt: 1e-3,
        output_dt: 1e-3,
        method: Method::Exact,
        outputs: vec!["body.z".into()],
        initial: None,
        settling_band: 0.02,
    };
    println!(
        "{:<12} {:>8} {:>10} {:>11} {:>10}",
        "model", "c N·s/m", "peak m", "overshoot %", "settling s"
    );
    for (preset, dampers, values) in [
        (
            "quarter-car",
            vec!["susp"],
            vec![0.0, 500.0, 1000.0, 2000.0, 3000.0],
        ),
        (
            "half-car",
            vec!["susp_f", "susp_r"],
            vec![0.0, 500.0, 1000.0, 1500.0],
        ),
    ] {
        let base = presets::load(preset)
            .expect("preset")
            .expect("valid preset");
        for c in values {
            let m = with_damping(&base, &dampers, c);
            let r = simulate(&m, &step, &spec, &mut |_| {}).expect("simulation runs");
            let s = &r.stats[0];
            println!(
                "{:<12} {:>8.0} {:>10.4} {:>11} {:>10}",
                preset,
                c,
                s.max,
                s.overshoot_percent
                    .map_or("-".into(), |o| format!("{o:.1}")),
                s.settling_time
                    .map_or("not settled".into(), |t| format!("{t:.2}"))
            );
        }
    }
}
