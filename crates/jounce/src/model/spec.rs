//! The model file format as serde structs (`VehicleSpec`), read from TOML with source spans.
//!
//! Coordinates follow ISO 8855: x forward, y left, z up; roll, pitch and yaw are right-handed
//! rotations about x, y and z (positive pitch lowers the nose). Positions are absolute vehicle
//! coordinates; a point's lever arm is its position minus the body's centre of gravity.
//!
//! See `docs/model-format.md` for the user-facing reference.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};
use toml::Spanned;

pub use super::laws::Interpolation;
use crate::diagnostic::ModelError;
use crate::units::{
    Acceleration, DamperRate, Damping, Force, Inertia, InverseArea, Length, Mass, SpringRate,
    Stiffness,
};

/// A whole model file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// `[model]`: name, description, options.
    #[serde(default)]
    pub model: ModelMeta,
    /// `[[body]]` tables.
    #[serde(default, rename = "body")]
    pub bodies: Vec<BodySpec>,
    /// `[ground]`: named fixed points.
    #[serde(default)]
    pub ground: GroundSpec,
    /// `[[contact]]` tables: road-input points.
    #[serde(default, rename = "contact")]
    pub contacts: Vec<ContactSpec>,
    /// `[[element]]` tables.
    #[serde(default, rename = "element")]
    pub elements: Vec<ElementSpec>,
    /// `[[joint]]` tables: exact constraints between two points (eliminated, not springs).
    #[serde(default, rename = "joint")]
    pub joints: Vec<JointSpec>,
    /// `[[node]]` tables: massless points joining two elements in series (condensed, no DOF).
    #[serde(default, rename = "node")]
    pub nodes: Vec<NodeSpec>,
}

/// `[[node]]`: a massless point that two linear springs, dampers or spring-dampers name as an
/// end (`from`/`to = "NODE"`), in series along one axis. It adds no DOF: two springs condense
/// to one spring `k₁k₂/(k₁ + k₂)` exactly; with damping the pair becomes a spring-damper and a
/// Maxwell element (one first-order state) between the two outer ends, with the same dynamic
/// stiffness `Z₁Z₂/(Z₁ + Z₂)`, `Z = k + jωc`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Unique name (shares the namespace of bodies, contacts and elements): the equivalent
    /// element's name (its channels `NODE.deflection`, `NODE.force`, …).
    pub name: Spanned<String>,
    /// Free text.
    pub description: Option<String>,
}

/// `[[joint]]`: two points share their displacement in the listed directions (rotations not
/// listed stay free: a pin or a ball joint). Solved exactly by eliminating one DOF per direction
/// (master–slave), so the model has fewer DOFs and no stiff spring.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name (shares the namespace of bodies, contacts and elements).
    pub name: Spanned<String>,
    /// First point: `BODY`, `BODY.POINT` or `ground[.NAME]`.
    pub a: Spanned<String>,
    /// Second point.
    pub b: Spanned<String>,
    /// The shared motions: any of `x`, `y`, `z` (displacement of the points) and `roll`, `pitch`,
    /// `yaw` (rotation of the two bodies), e.g. `["x", "z"]` for a fifth wheel in the pitch plane.
    pub directions: Spanned<Vec<Spanned<Dof>>>,
    /// Free text.
    pub description: Option<String>,
}

/// `[model]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    /// Short name.
    pub name: Option<String>,
    /// One-line description (shown by `jounce presets`).
    pub description: Option<String>,
    /// Where the numbers come from.
    pub source: Option<String>,
    /// Acceleration of gravity for static loads (default 9.80665 m/s²).
    pub gravity: Option<Spanned<Acceleration>>,
    /// Accept DOFs with no stiffness path to ground (rigid-body modes). Default false.
    #[serde(default)]
    pub allow_rigid_body_modes: bool,
}

/// `[[body]]`: a rigid body with some of its six degrees of freedom active.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name; also the prefix of its output channels.
    pub name: Spanned<String>,
    /// Free text.
    pub description: Option<String>,
    /// Mass (give this or `weight`).
    pub mass: Option<Spanned<Mass>>,
    /// Weight, converted to mass with the model's gravity (give this or `mass`).
    pub weight: Option<Spanned<Force>>,
    /// Moment of inertia about x through the CG (needed for roll).
    pub ixx: Option<Spanned<Inertia>>,
    /// Moment of inertia about y through the CG (needed for pitch).
    pub iyy: Option<Spanned<Inertia>>,
    /// Moment of inertia about z through the CG (needed for yaw).
    pub izz: Option<Spanned<Inertia>>,
    /// Product of inertia Ixy = ∫ x·y dm (default 0).
    pub ixy: Option<Spanned<Inertia>>,
    /// Product of inertia Ixz = ∫ x·z dm (default 0).
    pub ixz: Option<Spanned<Inertia>>,
    /// Product of inertia Iyz = ∫ y·z dm (default 0).
    pub iyz: Option<Spanned<Inertia>>,
    /// Centre of gravity `[x, y, z]` (default `[0, 0, 0]`).
    pub cg: Option<Spanned<Position>>,
    /// Active degrees of freedom, any of x, y, z, roll, pitch, yaw.
    pub dofs: Spanned<Vec<Spanned<Dof>>>,
    /// Named attachment points, absolute coordinates.
    #[serde(default)]
    pub points: BTreeMap<Spanned<String>, Spanned<Position>>,
}

/// `[ground]`
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// Named fixed points (referenced as `ground.NAME`; plain `ground` is also accepted).
    #[serde(default)]
    pub points: BTreeMap<Spanned<String>, Spanned<Position>>,
}

/// `[[contact]]`: a point where the road (or a shaker) prescribes vertical displacement.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Unique name, referenced as `road.NAME`.
    pub name: Spanned<String>,
    /// Longitudinal position (sets the wheelbase delay: a contact at smaller x meets the road later).
    pub x: Spanned<Length>,
    /// Lateral position (default 0).
    #[serde(default)]
    pub y: Length,
    /// Which wheel track the contact runs in; default from the sign of y.
    pub track: Option<Track>,
    /// Free text.
    pub description: Option<String>,
}

/// `[[element]]`: a force element between two points, acting along an axis.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementSpec {
    /// Unique name; prefix of its output channels.
    pub name: Spanned<String>,
    /// spring, damper, spring-damper, tire, torsional, inerter, anti-roll-bar or coupling.
    #[serde(rename = "type")]
    pub kind: Spanned<ElementKind>,
    /// First end (the lower one for a vertical element): `BODY`, `BODY.POINT`, `ground[.NAME]`
    /// or `road.CONTACT` (not for an anti-roll bar or a coupling).
    pub from: Option<Spanned<String>>,
    /// Second end.
    pub to: Option<Spanned<String>>,
    /// Anti-roll bar: the body whose roll twists the bar (it needs the roll DOF).
    pub body: Option<Spanned<String>>,
    /// Anti-roll bar: the left wheel (`BODY` or `BODY.POINT`; its y is the arm).
    pub left: Option<Spanned<String>>,
    /// Anti-roll bar: the right wheel.
    pub right: Option<Spanned<String>>,
    /// Coupling: the deflection as a linear combination of motions, `{ "BODY.DOF" = c, … }`;
    /// keys are DOFs (`cab.roll`), point motions (`frame.rear.z`) or road inputs (`road.fl`).
    pub terms: Option<Spanned<BTreeMap<Spanned<String>, Spanned<f64>>>>,
    /// Inerter: the inertance b, kg (force = b · relative acceleration).
    pub inertance: Option<Spanned<Mass>>,
    /// Direction of action from `from` to `to`: `"x"`, `"y"`, `"z"` or `[ux, uy, uz]` (default z);
    /// for a torsional element the rotation axis (`"roll"` = x, `"pitch"` = y, `"yaw"` = z;
    /// default roll).
    pub axis: Option<Spanned<Axis>>,
    /// Stiffness (spring, spring-damper, tire: N/m; anti-roll bar, torsional: N·m/rad;
    /// coupling: per unit of its deflection).
    pub stiffness: Option<Spanned<SpringRate>>,
    /// Viscous damping (damper, spring-damper, optional for a tire: N·s/m; torsional:
    /// N·m·s/rad).
    pub damping: Option<Spanned<DamperRate>>,
    /// Rebound damping for a two-rate damper (`damping` is then the bump rate).
    pub rebound_damping: Option<Spanned<Damping>>,
    /// Force at zero deflection (compression positive), e.g. the static load so that the file's
    /// geometry is the static ride position.
    pub preload: Option<Spanned<Force>>,
    /// Cubic coefficient ε of the spring: `F = k·(δ + ε·δ³)`, 1/m² (e.g. `"50 1/m²"`).
    pub cubic: Option<Spanned<InverseArea>>,
    /// Tabulated force–deflection: `[[δ, F], …]` across zero, or `{ bump = [[δ, F], …],
    /// rebound = [[δ, F], …] }` with positive magnitudes. Replaces `stiffness`.
    pub spring_table: Option<Spanned<toml::Value>>,
    /// Tabulated force–velocity, same two forms as `spring_table`. Replaces `damping`.
    pub damper_table: Option<Spanned<toml::Value>>,
    /// Interpolation of the tables: `"monotone"` (default) or `"linear"`.
    pub interpolation: Option<Spanned<Interpolation>>,
    /// A stop that engages when the compression exceeds `gap`.
    pub bump_stop: Option<Spanned<StopSpec>>,
    /// A stop that engages when the extension exceeds `gap`.
    pub rebound_stop: Option<Spanned<StopSpec>>,
    /// Unilateral contact: the element pushes but never pulls (a tire lifting off the road).
    #[serde(default)]
    pub lift_off: bool,
    /// Dynamic-stiffness element: rows `[frequency Hz, magnitude N/m, loss angle deg]` with the
    /// frequency increasing (a hydraulic engine mount's measured `K*(f)`).
    pub dynamic_table: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
    /// Dynamic-stiffness element: a fitted rational form (a spring-damper in parallel with a
    /// Maxwell branch) used instead of the table everywhere, so modes and the time domain work.
    pub fit: Option<Spanned<FitSpec>>,
    /// Free text.
    pub description: Option<String>,
}

/// `fit = { stiffness = "…", damping = "…", maxwell_stiffness = "…", maxwell_damping = "…" }`:
/// `K*(ω) = k + jωc + k_m·c_m·jω/(k_m + c_m·jω)` (the Maxwell pair optional, both or neither).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Parallel spring k, N/m.
    pub stiffness: Stiffness,
    /// Parallel damper c, N·s/m (default 0).
    #[serde(default)]
    pub damping: Damping,
    /// The Maxwell branch's spring k_m, N/m.
    pub maxwell_stiffness: Option<Stiffness>,
    /// The Maxwell branch's damper c_m, N·s/m.
    pub maxwell_damping: Option<Damping>,
}

/// `bump_stop = { gap = "40 mm", stiffness = "250 kN/m" }`
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Free travel before the stop engages.
    pub gap: Length,
    /// Stiffness of the stop once engaged.
    pub stiffness: Stiffness,
}

/// A degree of freedom of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Dof {
    /// Longitudinal translation.
    #[serde(alias = "surge", alias = "longitudinal")]
    X,
    /// Lateral translation.
    #[serde(alias = "sway", alias = "lateral")]
    Y,
    /// Vertical translation.
    #[serde(alias = "heave", alias = "bounce")]
    Z,
    /// Rotation about x.
    Roll,
    /// Rotation about y.
    Pitch,
    /// Rotation about z.
    Yaw,
}

impl Dof {
    /// All six, in canonical order.
    pub const ALL: [Dof; 6] = [Dof::X, Dof::Y, Dof::Z, Dof::Roll, Dof::Pitch, Dof::Yaw];

    /// Index 0..6 in the canonical order x, y, z, roll, pitch, yaw.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Canonical lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            Dof::X => "x",
            Dof::Y => "y",
            Dof::Z => "z",
            Dof::Roll => "roll",
            Dof::Pitch => "pitch",
            Dof::Yaw => "yaw",
        }
    }

    /// True for roll, pitch and yaw.
    pub fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Kind of force element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ElementKind {
    /// Linear spring (needs `stiffness`).
    Spring,
    /// Viscous damper (needs `damping`).
    Damper,
    /// Spring and damper in parallel.
    SpringDamper,
    /// Tyre: spring (and optional damper) to a road contact.
    Tire,
    /// Torsion spring and/or rotational damper between the rotations of two bodies (or a body
    /// and ground) about `axis`: twist = axis·(θ_from − θ_to), N·m/rad and N·m·s/rad.
    Torsional,
    /// Inerter: force = inertance · relative acceleration along the axis (enters M).
    Inerter,
    /// Anti-roll bar: twist = body roll − (z_left − z_right)/(y_left − y_right), N·m/rad.
    AntiRollBar,
    /// A spring and/or damper on any linear combination of motions (`terms`).
    Coupling,
    /// Maxwell element: a damper (`damping`) in series with a spring (`stiffness`) along an axis
    /// between two points, through a massless node whose motion is one first-order state.
    Maxwell,
    /// A tabulated dynamic stiffness `K*(f)` (magnitude and loss angle against frequency)
    /// along an axis between two points: frequency domain only, unless a `fit` is given.
    DynamicStiffness,
}

impl ElementKind {
    /// The spelling used in model files.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Spring => "spring",
            ElementKind::Damper => "damper",
            ElementKind::SpringDamper => "spring-damper",
            ElementKind::Tire => "tire",
            ElementKind::Torsional => "torsional",
            ElementKind::Inerter => "inerter",
            ElementKind::AntiRollBar => "anti-roll-bar",
            ElementKind::Coupling => "coupling",
            ElementKind::Maxwell => "maxwell",
            ElementKind::DynamicStiffness => "dynamic-stiffness",
        }
    }

    /// The kind with its article, for messages: "a spring", "an inerter", "a torsional
    /// element", "an anti-roll bar".
    pub fn with_article(self) -> &'static str {
        match self {
            ElementKind::Spring => "a spring",
            ElementKind::Damper => "a damper",
            ElementKind::SpringDamper => "a spring-damper",
            ElementKind::Tire => "a tire",
            ElementKind::Torsional => "a torsional element",
            ElementKind::Inerter => "an inerter",
            ElementKind::AntiRollBar => "an anti-roll bar",
            ElementKind::Coupling => "a coupling",
            ElementKind::Maxwell => "a Maxwell element",
            ElementKind::DynamicStiffness => "a dynamic-stiffness element",
        }
    }

    /// Spring, damper, spring-damper or tire: a force along an axis between two points, with
    /// any force law.
    pub fn is_axial(self) -> bool {
        matches!(
            self,
            ElementKind::Spring
                | ElementKind::Damper
                | ElementKind::SpringDamper
                | ElementKind::Tire
        )
    }
}

/// Wheel track of a road contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Track {
    /// Left wheel track (y > 0).
    Left,
    /// Right wheel track (y < 0).
    Right,
    /// On the centreline (single-track models).
    Center,
}

/// The largest coordinate a model point may have, m: 10 km (a vehicle-train is some 100 m long;
/// beyond this the products of arms overflow or lose all precision).
pub const MAX_COORDINATE: f64 = 1e4;

/// A position `[x, y, z]`, each a length.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Position(pub [f64; 3]);

impl<'de> Deserialize<'de> for Position {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: Vec<Length> = Vec::deserialize(d)?;
        if v.len() != 3 {
            return Err(serde::de::Error::custom(format!(
                "a position is an array [x, y, z] of three lengths, got {} value{}",
                v.len(),
                if v.len() == 1 { "" } else { "s" }
            )));
        }
        if let Some(x) = v.iter().map(|l| l.0).find(|x| x.abs() > MAX_COORDINATE) {
            return Err(serde::de::Error::custom(format!(
                "a coordinate of {x:e} m is not plausible for a point of a vehicle (at most {MAX_COORDINATE:e} m from the origin); check the unit"
            )));
        }
        Ok(Position([v[0].0, v[1].0, v[2].0]))
    }
}

/// The direction an element acts in (normalised when the model is assembled).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Axis(pub [f64; 3]);

impl<'de> Deserialize<'de> for Axis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Axis;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"x\", \"y\", \"z\" or a direction [ux, uy, uz]")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Axis, E> {
                match s {
                    "x" | "roll" => Ok(Axis([1.0, 0.0, 0.0])),
                    "y" | "pitch" => Ok(Axis([0.0, 1.0, 0.0])),
                    "z" | "yaw" => Ok(Axis([0.0, 0.0, 1.0])),
                    _ => Err(E::custom(format!(
                        "unknown axis `{s}`; expected \"x\", \"y\", \"z\" or [ux, uy, uz]"
                    ))),
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Axis, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                if v.len() != 3 {
                    return Err(serde::de::Error::custom(format!(
                        "an axis direction has three components [ux, uy, uz], got {}",
                        v.len()
                    )));
                }
                Ok(Axis([v[0], v[1], v[2]]))
            }
        }
        d.deserialize_any(V)
    }
}

impl VehicleSpec {
    /// Parse a model file. Syntax, unknown keys, wrong types and unknown units are reported here
    /// with their place; the physical checks happen when the model is assembled.
    pub fn from_toml(source: &str) -> Result<VehicleSpec, ModelError> {
        toml::from_str(source).map_err(ModelError::from)
    }
}
