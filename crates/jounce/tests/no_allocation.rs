//! "No allocation per step": a counting allocator around the system one; a run twice as long
//! must make exactly as many allocations (the output buffers are sized up front), for every
//! integrator, linear and nonlinear.

use jounce::model::presets;
use jounce::time::inputs::Inputs;
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimSpec};

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

/// Allocations of one run; `acc` adds an acceleration channel, which takes the exact method off
/// its modal path (outputs linear in the state only) onto the dense step.
fn allocations(model: &str, method: Method, duration: f64, acc: bool) -> usize {
    let m = presets::load(model).unwrap().unwrap();
    let inputs = Inputs::chirp_road(0.005, 0.5, 3.0, 10.0, 20.0, 0.8);
    let mut outputs = m.dof_names();
    if acc {
        outputs.push(format!("{}.acc", m.dof_names()[0]));
    }
    let spec = SimSpec {
        duration,
        dt: 1e-3,
        output_dt: 1e-3,
        method,
        outputs,
        initial: None,
        settling_band: 0.02,
    };
    let mut events = 0;
    let n = count(|| {
        events = simulate(&m, &inputs, &spec, &mut |_| {})
            .unwrap()
            .events
            .len()
    });
    assert_eq!(
        events, 0,
        "{model}: events allocate; keep this run free of them"
    );
    n
}

#[test]
fn integrators_do_not_allocate_per_step() {
    // The tests of this file run in one thread so that counts are not mixed.
    let dp = Method::Dopri5(Tolerance::default());
    for (model, methods) in [
        (
            "full-car-10dof",
            vec![Method::Exact, Method::Rk4, dp, Method::Central],
        ),
        (
            "full-car-7dof-nonlinear",
            vec![Method::Rk4, dp, Method::Central],
        ),
    ] {
        for method in methods {
            // The exact method also without the acceleration channel: its modal path, with
            // 4 and 8 blocks of recorded samples.
            let variants: &[bool] = if method == Method::Exact {
                &[true, false]
            } else {
                &[true]
            };
            for &acc in variants {
                allocations(model, method, 1.0, acc); // one-time initialisation (thread pools)
                let short = allocations(model, method, 2.0, acc);
                let long = allocations(model, method, 4.0, acc);
                assert_eq!(
                    short,
                    long,
                    "{model} {} (acceleration channel: {acc}): {short} vs {long} allocations",
                    method.name()
                );
            }
        }
    }
}
