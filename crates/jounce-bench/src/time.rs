//! Time-domain workloads of BENCHMARKS.md: W2 (linear 10-DOF, 100 s chirp, exact discretisation)
//! and W3 (nonlinear 7-DOF with cubic springs and lift-off tires, 200 s chirp).

use jounce::time::inputs::Inputs;
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimSpec};
use serde_json::json;

use crate::{preset, time_it};

/// `jounce-bench w2|w3 [--method …]`: prints JSON with the timings and the workload's results.
pub fn run(workload: &str, repeat: usize, method: &str) -> Result<(), String> {
    let err = |e: String| format!("error: {e}");
    let (model, inputs, spec) = match workload {
        "w2" => {
            let m = preset("full-car-10dof")?;
            // Rear delayed 0.13 s = wheelbase 2.6 m / 20 m/s.
            let inputs = Inputs::chirp_road(0.01, 0.5, 10.0, 100.0, 20.0, 0.8);
            let spec = SimSpec {
                duration: 100.0,
                dt: 1e-3,
                output_dt: 1e-3,
                method: Method::Exact,
                outputs: m.dof_names(),
                initial: None,
                settling_band: 0.02,
            };
            (m, inputs, spec)
        }
        "w3" => {
            let m = preset("full-car-7dof-nonlinear")?;
            let inputs = Inputs::chirp_road(0.02, 0.5, 10.0, 200.0, 20.0, 0.8);
            let method = match method {
                "rk4" | "modal" => Method::Rk4,
                "dopri5" => Method::Dopri5(Tolerance {
                    rtol: 1e-6,
                    atol: 1e-9,
                    max_step: f64::INFINITY,
                }),
                "dopri5-tight" => Method::Dopri5(Tolerance {
                    rtol: 1e-9,
                    atol: 1e-12,
                    max_step: f64::INFINITY,
                }),
                "central" => Method::Central,
                m if m.starts_with("dopri5:") => {
                    let rtol: f64 = m["dopri5:".len()..].parse().map_err(|_| {
                        err(format!(
                            "w3 method `{m}`: write dopri5:RTOL, e.g. dopri5:1e-5"
                        ))
                    })?;
                    Method::Dopri5(Tolerance {
                        rtol,
                        atol: rtol * 1e-3,
                        max_step: f64::INFINITY,
                    })
                }
                m => {
                    return Err(err(format!(
                        "w3 method `{m}`: use rk4, dopri5, dopri5:RTOL, dopri5-tight or central"
                    )))
                }
            };
            let mut outputs = m.dof_names();
            for c in ["fl", "fr", "rl", "rr"] {
                outputs.push(format!("tire_{c}.load"));
            }
            let dt = if method == Method::Central {
                2.5e-4
            } else {
                1e-3
            };
            let spec = SimSpec {
                duration: 200.0,
                dt,
                output_dt: 1e-3,
                method,
                outputs,
                initial: None,
                settling_band: 0.02,
            };
            (m, inputs, spec)
        }
        _ => return Err(err(format!("unknown time-domain workload `{workload}`"))),
    };
    let mut last = None;
    let (min_s, median_s) = time_it(repeat, || {
        last = Some(simulate(&model, &inputs, &spec, &mut |_| {}));
    });
    let r = last
        .expect("ran at least once")
        .map_err(|e| err(e.to_string()))?;
    let mut results = serde_json::Map::new();
    let iz = r.names.iter().position(|n| n == "body.z").unwrap_or(0);
    let heave = &r.stats[iz];
    results.insert("body_z_range_m".into(), json!([heave.min, heave.max]));
    if workload == "w3" {
        let n = model.n_dofs();
        for (k, c) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
            let load = &r.values[n + k];
            let off = load.iter().filter(|f| **f <= 0.0).count() as f64 / load.len() as f64;
            results.insert(format!("lift_off_percent_{c}"), json!(100.0 * off));
            results.insert(format!("max_tire_force_n_{c}"), json!(r.stats[n + k].max));
        }
    }
    let doc = json!({
        "workload": workload,
        "model": model.name(),
        "method": r.method,
        "samples": r.time.len(),
        "steps": r.integrator.steps,
        "rejected_steps": r.integrator.rejected,
        "evaluations": r.evaluations,
        "min_s": min_s,
        "median_s": median_s,
        "repeat": repeat,
        "results": results,
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&doc).map_err(|e| err(e.to_string()))?
    );
    Ok(())
}
