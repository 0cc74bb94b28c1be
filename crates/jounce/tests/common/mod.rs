//! Fixtures shared by the element tests: S0's quarter car with a suspension of the test's
//! choosing, and a road input. (Each test file uses part of it.)
#![allow(dead_code)]

use jounce::frequency::{Excitation, RoadSpeed, TrackCoupling};
use jounce::Model;

/// S0's quarter car: body, wheel and tire.
pub const MB: f64 = 454.5;
pub const MW: f64 = 45.45;
pub const KT: f64 = 176e3;

/// A model from TOML text, panicking with the rendered diagnostic.
pub fn load(text: &str) -> Model {
    Model::from_toml(text).unwrap_or_else(|e| panic!("{}", e.render("model", text)))
}

/// The quarter car (body over wheel over a tire on one contact) with `suspension` (TOML:
/// elements, nodes) appended.
pub fn quarter_car(suspension: &str) -> String {
    format!(
        r#"
[[body]]
name = "body"
mass = "{MB} kg"
dofs = ["z"]
cg = [0.0, 0.0, 0.6]

[[body]]
name = "wheel"
mass = "{MW} kg"
dofs = ["z"]
cg = [0.0, 0.0, 0.3]

[[contact]]
name = "patch"
x = 0.0

[[element]]
name = "tire"
type = "tire"
from = "road.patch"
to = "wheel"
stiffness = "{KT} N/m"
{suspension}
"#
    )
}

/// A road input at 10 m/s, both tracks alike.
pub fn road() -> Excitation {
    Excitation::Road {
        speed: RoadSpeed::Fixed(10.0),
        tracks: TrackCoupling::InPhase,
    }
}
