//! Models built in code (`ModelBuilder`) against the same models from files, and the refusal of
//! studies that need a static equilibrium the model does not have.

use jounce::model::{presets, Dof, Model, ModelBuilder};
use jounce::study::comfort::{ComfortRoad, ModelComfortRequest};
use jounce::study::frf::FrfRequest;
use jounce::study::random::RandomRequest;
use jounce::study::simulate::SimulateRequest;
use jounce::study::sweep::SpeedSweepRequest;

/// The `quarter-car` preset written with the builder, from the numbers in its file.
fn quarter_car() -> ModelBuilder {
    ModelBuilder::new("quarter-car")
        .body("body", 454.5)
        .dofs([Dof::Z])
        .cg([0.0, 0.0, 0.6])
        .body("wheel", 45.45)
        .dofs([Dof::Z])
        .cg([0.0, 0.0, 0.3])
        .contact("patch", 0.0)
        .tire("tire", "road.patch", "wheel", 176e3)
        .spring_damper("susp", "wheel", "body", 22e3, 1897.2717253993956)
}

#[test]
fn builder_quarter_car_equals_the_preset_exactly() {
    let built = quarter_car().build().unwrap();
    let preset = presets::load("quarter-car").unwrap().unwrap();
    assert_eq!(built.name(), preset.name());
    assert_eq!(built.dof_names(), preset.dof_names());
    assert_eq!(built.mass(), preset.mass());
    assert_eq!(built.stiffness(), preset.stiffness());
    assert_eq!(built.damping(), preset.damping());
    assert_eq!(built.road_stiffness(), preset.road_stiffness());
    assert_eq!(built.road_damping(), preset.road_damping());
    let names = |m: &Model| {
        m.channels()
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&built), names(&preset));
    let (a, b) = (built.equilibrium().unwrap(), preset.equilibrium().unwrap());
    assert_eq!(a.displacement, b.displacement);
    // And the numbers are the inputs: K = [[ks, −ks], [−ks, ks + kt]], M = diag(ms, mus).
    assert_eq!(built.stiffness()[(1, 1)], 22e3 + 176e3);
    assert_eq!(built.stiffness()[(0, 1)], -22e3);
    assert_eq!(built.mass()[(1, 1)], 45.45);
}

#[test]
fn builder_errors_are_a_files_errors() {
    let from_builder = ModelBuilder::new("m")
        .body("body", -1.0)
        .dofs([Dof::Z])
        .spring("s", "ground", "body", 1e3)
        .build()
        .unwrap_err();
    let src = r#"
        [[body]]
        name = "body"
        mass = -1.0
        dofs = ["z"]
        [[element]]
        name = "s"
        type = "spring"
        from = "ground"
        to = "body"
        stiffness = 1e3
    "#;
    let from_file = Model::from_toml(src).unwrap_err();
    assert_eq!(from_builder.message, from_file.message);
    assert_eq!(from_builder.help, from_file.help);
    assert!(from_file.span.is_some());
    assert_eq!(from_builder.span, None, "no source text to point into");
    // An option before anything it applies to.
    let e = ModelBuilder::new("m").dofs([Dof::Z]).build().unwrap_err();
    assert_eq!(e.message, "`.dofs` has no body to apply to");
}

/// A softening cubic suspension, F = k·(δ + ε·δ³) with ε < 0, peaks at δ = 1/√(3|ε|) with
/// F = (2/3)·k·δ: with ε = −50 1/m² that is 1197 N, less than the 454.5 kg body's 4457 N.
fn sagging(epsilon: f64, rigid: bool) -> Model {
    quarter_car()
        .cubic(epsilon)
        .allow_rigid_body_modes(rigid)
        .build()
        .unwrap()
}

#[test]
fn a_spring_that_cannot_carry_its_load_has_no_equilibrium_and_says_why() {
    let (k, eps, g) = (22e3, -50.0f64, 9.80665);
    let peak = 2.0 / 3.0 * k / (3.0 * eps.abs()).sqrt();
    assert!(peak < 454.5 * g);
    let m = sagging(eps, false);
    assert!(m.equilibrium().is_none());
    let why = m.require_equilibrium().unwrap_err().to_string();
    assert!(
        why.starts_with("the model has no static equilibrium: "),
        "{why}"
    );

    // The same law with a load it can carry: the equilibrium solves k·(δ + ε·δ³) = ms·g.
    let soft = sagging(-1.0, false);
    let s = soft.require_equilibrium().unwrap();
    let susp = soft.element_index("susp").unwrap();
    let d = s.element_deflection[susp];
    assert!((k * (d - d * d * d) - 454.5 * g).abs() < 1e-6 * 454.5 * g);
}

#[test]
fn studies_that_need_the_equilibrium_refuse_without_one() {
    let m = sagging(-50.0, false);
    let why = m.require_equilibrium().unwrap_err().to_string();
    let refused = |r: Result<(), jounce::Error>, context: &str| {
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with(context), "{e}");
        assert!(e.ends_with(&why), "{e}");
    };
    let mut sim = SimulateRequest::new(0.1);
    sim.forces = vec!["body=step:force=100N".parse().unwrap()];
    refused(
        sim.run(&m, &mut |_| {}).map(|_| ()),
        "a simulation starts at rest in the static equilibrium: ",
    );
    refused(
        jounce::study::modes::run(&m).map(|_| ()),
        "modal analysis uses the linearisation about the static equilibrium: ",
    );
    refused(
        FrfRequest::default().run(&m).map(|_| ()),
        "the frequency response uses",
    );
    refused(
        RandomRequest::default().run(&m).map(|_| ()),
        "the random response uses",
    );
    refused(
        SpeedSweepRequest::default().run(&m).map(|_| ()),
        "the speed sweep uses",
    );
    let comfort = ModelComfortRequest {
        channels: vec!["body.z.acc".into()],
        road: ComfortRoad::Sine {
            wavelength: 5.0,
            amplitude: 0.01,
        },
        speeds: vec![10.0, 20.0],
        weighting: None,
    };
    refused(comfort.run(&m).map(|_| ()), "the comfort of a model uses");

    // With the equilibrium there (a stiffening spring) the same requests run.
    let ok = sagging(50.0, false);
    assert!(sim.run(&ok, &mut |_| {}).is_ok());
    assert!(jounce::study::modes::run(&ok).is_ok());
    assert!(FrfRequest::default().run(&ok).is_ok());
    assert!(comfort.run(&ok).is_ok());
}

#[test]
fn rigid_body_models_keep_their_linearisation_about_the_geometry() {
    // allow_rigid_body_modes: no equilibrium is legitimate; modes use K at the file's geometry
    // (the cubic's tangent at δ = 0 is k), as before.
    let m = sagging(-50.0, true);
    assert!(m.equilibrium().is_none());
    let r = jounce::study::modes::run(&m).unwrap();
    let linear = presets::load("quarter-car").unwrap().unwrap();
    assert_eq!(m.stiffness(), linear.stiffness());
    let hz = |r: &jounce::study::modes::ModesResult| {
        r.modal
            .modes
            .iter()
            .map(|x| x.undamped_hz)
            .collect::<Vec<_>>()
    };
    assert_eq!(hz(&r), hz(&jounce::study::modes::run(&linear).unwrap()));
}
