//! Seed S0's `mkbg`: a 1-DOF mass on a spring and damper whose base follows a sinusoidal ground,
//! integrated with fixed-step RK4 at 1 ms for 8 s from the static position.
//!
//! `cargo run --release -p jounce --example mkbg` prints the contact force range (the course
//! slides show it between about 97 and 99 N) and a few samples.

use jounce::model::presets;
use jounce::road::shapes::Shape;
use jounce::time::inputs::Inputs;
use jounce::time::simulate::{simulate, Method, SimSpec};

fn main() {
    let model = presets::load("mkbg")
        .expect("preset")
        .expect("valid preset");
    let inch = 0.0254;
    // zg = zgo·sin(2πx/Lg), Lg = 2 in, zgo = 1 in, vx = 2 in/s.
    let road = Inputs::shape_road(
        Shape::Sine {
            wavelength: 2.0 * inch,
            amplitude: 1.0 * inch,
        },
        1.0,
        2.0 * inch,
    );
    let spec = SimSpec {
        duration: 8.0,
        dt: 1e-3,
        output_dt: 1e-3,
        method: Method::Rk4,
        outputs: vec!["mass.z".into(), "support.load".into()],
        initial: None,
        settling_band: 0.02,
    };
    let r = simulate(&model, &road, &spec, &mut |_| {}).expect("simulation runs");
    let force = &r.stats[1];
    println!(
        "contact force between {:.2} and {:.2} N (m·g = {:.2} N)",
        force.min,
        force.max,
        10.0 * model.gravity()
    );
    println!("{:>6}  {:>12}  {:>10}", "t [s]", "z - z_s [m]", "force [N]");
    for k in (0..r.time.len()).step_by(1000) {
        println!(
            "{:>6.1}  {:>12.6}  {:>10.4}",
            r.time[k], r.values[0][k], r.values[1][k]
        );
    }
}
