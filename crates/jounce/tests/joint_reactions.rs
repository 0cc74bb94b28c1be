//! Joint reaction forces at the static equilibrium (issue 19): the fifth wheel of
//! `examples/semitrailer.toml` against the free-body balance of the trailer by hand. The trailer
//! rests on the kingpin and its axle spring only, so its weight splits by the lever rule,
//! whatever the stiffnesses: the axle spring carries `W·(x_cg − x_kp)/(x_axle − x_kp)` and the
//! kingpin the rest.

use jounce::model::statics::joint_reactions;
use jounce::Model;

const SEMITRAILER: &str = include_str!("../../../examples/semitrailer.toml");

#[test]
fn fifth_wheel_reaction_equals_the_trailer_free_body_balance() {
    let m = Model::from_toml(SEMITRAILER).unwrap();
    let g = m.gravity();
    // The file's trailer: 25 t, CG at x = −9 m, kingpin at −3.5 m, axle point at −13 m.
    let (mass, x_cg, x_kp, x_axle) = (25000.0, -9.0, -3.5, -13.0);
    let w = mass * g;
    let spring = w * (x_cg - x_kp) / (x_axle - x_kp);
    let kingpin = w - spring;
    // The axle spring's static force from the equilibrium (compression positive).
    let e = m.element_index("susp_t").unwrap();
    let f = m.elements()[e].static_force;
    assert!(
        (f - spring).abs() < 1e-6 * w,
        "susp_t {f} N vs lever rule {spring} N"
    );
    let r = joint_reactions(&m).unwrap();
    assert_eq!(r.len(), 1);
    assert_eq!((r[0].joint.as_str(), r[0].direction), ("fifth_wheel", "z"));
    // The joint pushes the trailer (b) up by the kingpin load, so the tractor (a) down.
    assert!(
        (r[0].force + kingpin).abs() < 1e-6 * w,
        "fifth wheel on the tractor {} N vs −{kingpin} N",
        r[0].force
    );
}

/// A pinned beam: a 100 kg bar with heave and pitch, pinned to ground in z at its left end and
/// held by a spring at its right end, CG in the middle: the pin and the spring each carry half
/// the weight; with the CG at a quarter of the span the pin carries three quarters.
#[test]
fn ground_pin_reaction_is_the_lever_rule() {
    for (x_cg, pin_share) in [(1.0, 0.5), (0.5, 0.75)] {
        let src = format!(
            r#"
[[body]]
name = "bar"
mass = "100 kg"
iyy = "30 kg m^2"
dofs = ["z", "pitch"]
cg = [{x_cg}, 0.0, 0.0]
[body.points]
left = [0.0, 0.0, 0.0]
right = [2.0, 0.0, 0.0]

[[element]]
name = "spring"
type = "spring"
from = "ground"
to = "bar.right"
stiffness = "50 kN/m"

[[joint]]
name = "pin"
a = "bar.left"
b = "ground"
directions = ["z"]
"#
        );
        let m = Model::from_toml(&src).unwrap();
        let w = 100.0 * m.gravity();
        let r = joint_reactions(&m).unwrap();
        assert!(
            (r[0].force - pin_share * w).abs() < 1e-9 * w,
            "pin {} N vs {} N",
            r[0].force,
            pin_share * w
        );
    }
    // Without joints: nothing to report.
    let none =
        Model::from_toml(include_str!("../../../examples/quarter-car-maxwell.toml")).unwrap();
    assert!(joint_reactions(&none).unwrap().is_empty());
}
