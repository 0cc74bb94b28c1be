//! Criterion benchmarks of the time-domain workloads W2 (linear 10-DOF, exact discretisation)
//! and W3 (nonlinear 7-DOF, Dormand–Prince and RK4) of BENCHMARKS.md. The peer comparison
//! (scipy lsim, python-control, solve_ivp, numpy RK4) is bench/peers/w2_w3_time.py.

use criterion::{criterion_group, criterion_main, Criterion};
use jounce::model::presets;
use jounce::time::inputs::Inputs;
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimSpec};
use std::hint::black_box;

fn spec(method: Method, duration: f64, outputs: Vec<String>) -> SimSpec {
    SimSpec {
        duration,
        dt: 1e-3,
        output_dt: 1e-3,
        method,
        outputs,
        initial: None,
        settling_band: 0.02,
    }
}

fn w2(c: &mut Criterion) {
    let m = presets::load("full-car-10dof").unwrap().unwrap();
    let inputs = Inputs::chirp_road(0.01, 0.5, 10.0, 100.0, 20.0, 0.8);
    let s = spec(Method::Exact, 100.0, m.dof_names());
    let mut g = c.benchmark_group("w2_linear_10dof_100s");
    g.sample_size(20);
    g.bench_function("exact_foh", |b| {
        b.iter(|| black_box(simulate(&m, &inputs, &s, &mut |_| {}).unwrap()))
    });
    g.finish();
}

fn w3(c: &mut Criterion) {
    let m = presets::load("full-car-7dof-nonlinear").unwrap().unwrap();
    let inputs = Inputs::chirp_road(0.02, 0.5, 10.0, 200.0, 20.0, 0.8);
    let mut outputs = m.dof_names();
    outputs.extend(["fl", "fr", "rl", "rr"].map(|k| format!("tire_{k}.load")));
    let mut g = c.benchmark_group("w3_nonlinear_7dof_200s");
    g.sample_size(10);
    for (name, method) in [
        (
            "dopri5_rtol1e-5",
            Method::Dopri5(Tolerance {
                rtol: 1e-5,
                atol: 1e-8,
                max_step: f64::INFINITY,
            }),
        ),
        ("rk4_1ms", Method::Rk4),
    ] {
        let s = spec(method, 200.0, outputs.clone());
        g.bench_function(name, |b| {
            b.iter(|| black_box(simulate(&m, &inputs, &s, &mut |_| {}).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, w2, w3);
criterion_main!(benches);
