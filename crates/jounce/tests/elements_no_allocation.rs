//! The issue-19 elements keep the hot paths allocation-free (a counting allocator around the
//! system one): a Maxwell model's integration twice as long makes exactly as many allocations
//! for every method that carries its state, and the direct frequency response of a tabulated
//! dynamic-stiffness element (and of a Maxwell element's force) over 4× the frequencies, in
//! one chunk, as many as over the first ones.

use jounce::frequency::{
    Excitation, FrequencyResponse, Method as FrfMethod, Response, RoadSpeed, TrackCoupling,
};
use jounce::road::shapes::Shape;
use jounce::time::inputs::{Inputs, Profile, RoadInput, SpeedProfile};
use jounce::time::integrators::Tolerance;
use jounce::time::simulate::{simulate, Method, SimSpec};
use jounce::Model;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

const MAXWELL_QC: &str = include_str!("../../../examples/quarter-car-maxwell.toml");

// One test function: the counts of parallel tests would mix.
#[test]
fn maxwell_integration_and_dynamic_stiffness_frf_do_not_allocate_per_step() {
    let m = Model::from_toml(MAXWELL_QC).unwrap();
    let inputs = Inputs {
        road: Some(RoadInput {
            left: Profile::Shape(Shape::Sine {
                wavelength: 5.0,
                amplitude: 0.01,
            }),
            right: Profile::Flat,
            speed: SpeedProfile::Constant(10.0),
            start: 0.0,
        }),
        forces: vec![],
    };
    for method in [
        Method::Exact,
        Method::Rk4,
        Method::Dopri5(Tolerance::default()),
    ] {
        for acc in [false, true] {
            let run = |duration: f64| {
                let mut outputs = vec!["body.z".to_string(), "damper.force".to_string()];
                if acc {
                    outputs.push("body.z.acc".into());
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
                count(|| {
                    simulate(&m, &inputs, &spec, &mut |_| {}).unwrap();
                })
            };
            run(1.0); // one-time initialisation (thread pools)
            let (a, b) = (run(2.0), run(4.0));
            assert_eq!(
                a,
                b,
                "{} (acc {acc}): {a} vs {b} allocations",
                method.name()
            );
        }
    }
    // The direct FRF, into reused buffers: 100 and 400 frequencies (one chunk each).
    let d = Model::from_toml(&MAXWELL_QC.replace(
        "type = \"spring\"\nfrom = \"wheel\"\nto = \"body\"\nstiffness = \"22 kN/m\"",
        "type = \"dynamic-stiffness\"\nfrom = \"wheel\"\nto = \"body\"\ndynamic_table = [[1.0, 22e3, 5.0], [10.0, 40e3, 30.0]]",
    ))
    .unwrap();
    assert!(d.frequency_dependent().is_some());
    let frf = FrequencyResponse::new(&d).unwrap();
    let outs = [
        d.channel("body.z").unwrap(),
        d.channel("damper.force").unwrap(),
        d.channel("spring.force").unwrap(),
    ];
    let exc = Excitation::Road {
        speed: RoadSpeed::Fixed(10.0),
        tracks: TrackCoupling::InPhase,
    };
    let mut out: Response = frf
        .response(&exc, &outs, &[1.0], FrfMethod::Direct)
        .unwrap();
    let grid = |k: usize| -> Vec<f64> { (0..k).map(|i| 0.1 + 0.07 * i as f64).collect() };
    let (g1, g4) = (grid(100), grid(400));
    // Size the buffers for the larger grid first, then compare.
    frf.response_into(&exc, &outs, &g4, FrfMethod::Direct, &mut out)
        .unwrap();
    let a = count(|| {
        frf.response_into(&exc, &outs, &g1, FrfMethod::Direct, &mut out)
            .unwrap()
    });
    let b = count(|| {
        frf.response_into(&exc, &outs, &g4, FrfMethod::Direct, &mut out)
            .unwrap()
    });
    assert_eq!(a, b, "direct FRF: {a} vs {b} allocations");
}
