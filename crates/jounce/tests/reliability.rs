//! Reliability (issue 12): simultaneous events, refused non-finite results, sized requests.

use jounce::model::presets;
use jounce::study::simulate::{MethodChoice, SimulateRequest, SpeedSpec};

/// A bump across the whole width lifts every tire of the (left-right symmetric) full car: each
/// tire's load reaches zero, so each must report its own lift-off, the two of an axle at the
/// same instant (mirror images), the rear after the front by wheelbase / speed.
#[test]
fn a_symmetric_bump_lists_every_tire_lift_off() {
    let model = presets::load("full-car-7dof-nonlinear").unwrap().unwrap();
    let mut req = SimulateRequest::new(2.0);
    req.road = Some(
        "bump:half-sine,height=15cm,length=1m,at=2m"
            .parse()
            .unwrap(),
    );
    req.speed = Some(SpeedSpec::Constant(15.0));
    req.method = MethodChoice::Dopri5;
    let tires = ["tire_fl", "tire_fr", "tire_rl", "tire_rr"];
    req.outputs = tires.iter().map(|t| format!("{t}.load")).collect();
    let r = req.run(&model, &mut |_| {}).unwrap();
    let run = &r.runs[0];
    let lift = |t: &str| {
        run.events
            .iter()
            .find(|e| e.kind == "lift-off" && e.element.as_deref() == Some(t))
            .map(|e| e.time)
    };
    for (i, t) in tires.iter().enumerate() {
        assert_eq!(run.record.stats[i].min, 0.0, "{t} leaves the road");
        assert!(lift(t).is_some(), "{t}: {:?}", run.events);
    }
    let (fl, fr, rl, rr) = (
        lift("tire_fl").unwrap(),
        lift("tire_fr").unwrap(),
        lift("tire_rl").unwrap(),
        lift("tire_rr").unwrap(),
    );
    assert!((fl - fr).abs() < 1e-9 && (rl - rr).abs() < 1e-9);
    let xs: Vec<f64> = model.contacts.iter().map(|c| c.x).collect();
    let wheelbase =
        xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        ((rl - fl) - wheelbase / 15.0).abs() < 0.01,
        "rear {rl} front {fl}"
    );
}
