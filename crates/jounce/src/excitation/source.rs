//! On-board sources as data: [`Source`] parsed from text like the road specs
//! (`imbalance:wheel=wheel_fl,me=20g·cm`, `tire:corner=fl,orders=1..4`,
//! `ujoint:angle=8deg,ratio=3.55`, `engine:cylinders=4,rpm=800..6000`), and at an operating point
//! (vehicle speed, engine speed) the set of [`Harmonic`] generalized forces it puts on a model.

use std::f64::consts::PI;
use std::str::FromStr;

use faer::c64;

use super::{driveline, engine, speed, tire};
use crate::diagnostic::InvalidInput;
use crate::model::channels::{point_gradient, rotation_gradient};
use crate::model::{Endpoint, Model};
use crate::units::{parse_quantity, Dimension};

/// Errors of this layer: the bad field (`source.KEY`), what is wrong and how to fix it.
type Result<T> = std::result::Result<T, InvalidInput>;

/// One real generalized-force shape with its complex amplitude: the force on the DOFs is
/// `Re(amplitude · e^{jωt}) · generalized`.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// What it is, e.g. `radial force at wheel_fl`.
    pub what: String,
    /// Unit of `amplitude` (`N` or `N·m`).
    pub unit: &'static str,
    /// `∂(work)/∂q` of a unit force or moment, one entry per DOF.
    pub generalized: Vec<f64>,
    /// Complex amplitude (N or N·m).
    pub amplitude: c64,
}

/// One harmonic of a source at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonic {
    /// Label, e.g. `tire fl ×2` (unique within a source).
    pub label: String,
    /// Multiple of the source's reference rotation (wheel, shaft or engine).
    pub order: f64,
    /// The rotation `order` counts: `wheel`, `shaft`, `engine` or `firing`.
    pub reference: &'static str,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// The forces, each a shape and a complex amplitude.
    pub loads: Vec<Load>,
    /// Components the source has but the model cannot take (the body lacks the DOF), each a
    /// sentence naming the source, the component and the missing DOF.
    pub dropped: Vec<String>,
}

impl Harmonic {
    /// Complex generalized force per DOF: `Σ amplitude · generalized`.
    pub fn per_dof(&self) -> Vec<c64> {
        let n = self.loads.first().map_or(0, |l| l.generalized.len());
        let mut f = vec![c64::new(0.0, 0.0); n];
        for l in &self.loads {
            for (a, g) in f.iter_mut().zip(&l.generalized) {
                *a += l.amplitude * *g;
            }
        }
        f
    }
}

/// Where an operating point is in a sweep: the vehicle speed, and the fraction `0..=1` of the
/// way through the sweep (an engine run-up `rpm=A..B` follows it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Operating {
    /// Vehicle speed, m/s.
    pub speed_mps: f64,
    /// Position in the sweep, 0 at the first point, 1 at the last.
    pub progress: f64,
}

/// Tire/wheel nonuniformity at one corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Tire {
    /// Wheel body or road contact name.
    pub corner: String,
    /// Harmonic orders (1 = wheel rotation frequency).
    pub orders: Vec<u32>,
    /// Radial force amplitudes per order, N.
    pub radial: Vec<f64>,
    /// Tractive (longitudinal) force amplitudes per order, N.
    pub tractive: Vec<f64>,
    /// Lateral force amplitudes per order, N.
    pub lateral: Vec<f64>,
    /// Radial runout, m (adds `0.7·k_t·runout` to the first radial order).
    pub runout: f64,
    /// Rolling radius, m.
    pub radius: f64,
    /// Angular position of the assembly's high point, rad (order k is shifted by k·phase).
    pub phase: f64,
}

/// Mass imbalance of a wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct Imbalance {
    /// Wheel body (or road contact) name.
    pub wheel: String,
    /// Static imbalance m·e, kg·m.
    pub me: f64,
    /// Dynamic imbalance (couple) U, kg·m²: a rotating moment `U·ω²`.
    pub couple: f64,
    /// Rolling radius, m.
    pub radius: f64,
    /// Angular position of the heavy spot, rad.
    pub phase: f64,
}

/// Driveshaft mass imbalance: a rotating force at shaft speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaft {
    /// Where the force acts: `BODY[.POINT]`.
    pub on: String,
    /// m·e, kg·m.
    pub me: f64,
    /// Final-drive ratio (shaft speed / wheel speed).
    pub ratio: f64,
    /// Rolling radius, m.
    pub radius: f64,
    /// Phase, rad.
    pub phase: f64,
}

/// Cross-type universal joint(s): second-order torque variation and secondary couple.
#[derive(Debug, Clone, PartialEq)]
pub struct UJoint {
    /// Joint angle, rad.
    pub angle: f64,
    /// Angle of a second joint, rad (none: one joint).
    pub angle2: Option<f64>,
    /// Whether the two joints are phased (their variations cancel when the angles are equal).
    pub phased: bool,
    /// Final-drive ratio (shaft speed / wheel speed).
    pub ratio: f64,
    /// Driven rotary inertia on the shaft, kg·m² (the torque variation is `J·dω_o/dt`).
    pub inertia: f64,
    /// Mean transmitted torque, N·m (the secondary couple is proportional to it).
    pub torque: f64,
    /// Body that takes the reaction moment.
    pub on: String,
    /// Axis of that moment: 0 = x (roll), 1 = y (pitch), 2 = z (yaw).
    pub axis: usize,
    /// Rolling radius, m.
    pub radius: f64,
    /// Phase, rad.
    pub phase: f64,
}

/// How the engine speed is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EngineSpeed {
    /// Fixed (idle), rpm.
    Fixed(f64),
    /// A run-up from the first rpm to the second across the sweep.
    RunUp(f64, f64),
    /// Through the gear (ratio) and the final drive from the vehicle speed.
    Gear {
        /// Gear ratio.
        gear: f64,
        /// Final-drive ratio.
        final_drive: f64,
    },
}

/// Engine firing torque pulsation.
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    /// Number of cylinders.
    pub cylinders: u32,
    /// Strokes per cycle (4 or 2).
    pub strokes: u32,
    /// Engine speed.
    pub rpm: EngineSpeed,
    /// Firing harmonics (1 = firing frequency).
    pub harmonics: Vec<u32>,
    /// Amplitude of the first firing harmonic of the torque, N·m.
    pub torque: f64,
    /// Ratio of each next harmonic's amplitude to the one before.
    pub decay: f64,
    /// Body that takes the torque (the powertrain).
    pub on: String,
    /// Body that takes the reaction, the opposite torque (the car body the powertrain is
    /// mounted on; empty: none, the torque alone).
    pub reaction: String,
    /// Axis: 0 = x (roll of a north–south engine), 1 = y (a transverse engine).
    pub axis: usize,
    /// Rolling radius, m (for `gear=`).
    pub radius: f64,
    /// Phase, rad.
    pub phase: f64,
}

/// One on-board excitation source.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Tire/wheel force variation by order.
    Tire(Tire),
    /// Wheel mass imbalance.
    Imbalance(Imbalance),
    /// Driveshaft imbalance.
    Shaft(Shaft),
    /// Universal joint(s).
    UJoint(UJoint),
    /// Engine firing.
    Engine(Engine),
}

const HELP: &str = "sources: tire:corner=C[,orders=1..4][,radial=100N|radial=A1/A2/… one per listed order][,decay=0.7]\
[,tractive=N][,lateral=N][,runout=0.5mm][,radius=0.3m][,phase=0deg]; \
imbalance:wheel=B,me=20g·cm[,couple=500g·cm²][,radius=][,phase=]; \
shaft:on=B[.P],me=50g·cm,ratio=3.55[,radius=][,phase=]; \
ujoint:angle=8deg,ratio=3.55[,angle2=8deg][,phased=yes|no][,inertia=0.1kg·m²][,torque=200N·m][,on=body][,axis=x|y|z]; \
engine:cylinders=4[,strokes=4][,rpm=800|rpm=800..6000|gear=1,ratio=3.55][,torque=50N·m][,harmonics=1..3][,decay=0.5][,on=powertrain][,reaction=body][,axis=x|y]";

fn bad(key: &str, msg: impl Into<String>) -> InvalidInput {
    InvalidInput::new(format!("source.{key}"), msg).with_help(HELP)
}

fn quantity(key: &str, v: &str, dim: Dimension) -> Result<f64> {
    parse_quantity(v, dim).map_err(|e| bad(key, format!("`{v}`: {e}")))
}

/// A positive finite number.
fn positive(key: &str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be positive, got {x}")))
    }
}

fn non_negative(key: &str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be zero or positive, got {x}")))
    }
}

fn number(key: &str, v: &str) -> Result<f64> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad(key, format!("`{v}` is not a number")))
}

/// An angle: `8deg`, `8°` or `0.14rad` (a unit is required: a bare number is ambiguous).
fn angle(key: &str, v: &str) -> Result<f64> {
    let v = v.trim();
    for (suffix, f) in [("deg", PI / 180.0), ("°", PI / 180.0), ("rad", 1.0)] {
        if let Some(n) = v.strip_suffix(suffix) {
            return Ok(number(key, n)? * f);
        }
    }
    Err(bad(
        key,
        format!("`{v}` needs a unit: write e.g. 8deg or 0.14rad"),
    ))
}

/// A torque, N·m: `200N·m`, `200Nm`, `0.2kN·m` or a bare number (N·m).
fn torque(key: &str, v: &str) -> Result<f64> {
    let v = v.trim();
    for (suffix, f) in [
        ("kN·m", 1e3),
        ("kN*m", 1e3),
        ("kNm", 1e3),
        ("N·m", 1.0),
        ("N*m", 1.0),
        ("Nm", 1.0),
    ] {
        if let Some(n) = v.strip_suffix(suffix) {
            return Ok(number(key, n)? * f);
        }
    }
    number(key, v)
}

fn split_product(v: &str) -> Option<(&str, &str)> {
    v.split_once('·').or_else(|| v.split_once('*'))
}

/// A mass × length (imbalance `m·e`): `20g·cm`, `0.0002kg·m` or a bare number (kg·m).
fn mass_length(key: &str, v: &str) -> Result<f64> {
    match split_product(v.trim()) {
        Some((m, l)) => {
            let m = quantity(key, m, Dimension::Mass)?;
            let l = quantity(key, &format!("1{l}"), Dimension::Length)?;
            Ok(m * l)
        }
        None => number(key, v).map_err(|_| {
            bad(
                key,
                format!("`{v}`: write mass·length, e.g. 20g·cm (or a number in kg·m)"),
            )
        }),
    }
}

/// A mass × length² (dynamic imbalance, inertia `kg·m²`): `500g·cm²` or a bare number.
fn mass_area(key: &str, v: &str) -> Result<f64> {
    let v = v.trim();
    match split_product(v) {
        Some((m, l)) => {
            let l = l
                .strip_suffix('²')
                .or_else(|| l.strip_suffix("^2"))
                .ok_or_else(|| bad(key, format!("`{v}`: write mass·length², e.g. 500g·cm²")))?;
            let m = quantity(key, m, Dimension::Mass)?;
            let l = quantity(key, &format!("1{l}"), Dimension::Length)?;
            Ok(m * l * l)
        }
        None => number(key, v),
    }
}

/// `1..4`, `2` or `1,2,4` written as `1/2/4`.
fn orders(key: &str, v: &str) -> Result<Vec<u32>> {
    let one = |s: &str| -> Result<u32> {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|k| (1..=64).contains(k))
            .ok_or_else(|| bad(key, format!("`{s}` is not an order 1…64")))
    };
    if let Some((a, b)) = v.split_once("..") {
        let (a, b) = (one(a)?, one(b)?);
        if a > b {
            return Err(bad(key, format!("`{v}`: the range runs backwards")));
        }
        Ok((a..=b).collect())
    } else {
        v.split('/').map(one).collect()
    }
}

fn yes_no(key: &str, v: &str) -> Result<bool> {
    match v {
        "yes" | "true" | "1" => Ok(true),
        "no" | "false" | "0" => Ok(false),
        _ => Err(bad(key, format!("`{v}`: use yes or no"))),
    }
}

fn axis(key: &str, v: &str) -> Result<usize> {
    match v {
        "x" | "roll" => Ok(0),
        "y" | "pitch" => Ok(1),
        "z" | "yaw" => Ok(2),
        _ => Err(bad(key, format!("`{v}`: use x, y or z"))),
    }
}

/// Force amplitudes: `100N` or a table per order `100N/70N/49N`.
fn forces(key: &str, v: &str) -> Result<Vec<f64>> {
    v.split('/')
        .map(|s| quantity(key, s, Dimension::Force).and_then(|x| non_negative(key, x)))
        .collect()
}

struct Keys<'a> {
    kind: &'a str,
    pairs: Vec<(&'a str, &'a str)>,
    used: Vec<bool>,
}

impl<'a> Keys<'a> {
    fn parse(s: &'a str) -> Result<Keys<'a>> {
        let (kind, rest) = s.split_once(':').unwrap_or((s, ""));
        let mut pairs = Vec::new();
        for part in rest.split(',').filter(|p| !p.trim().is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad(kind, format!("`{part}` in `{s}` is not KEY=VALUE")))?;
            if pairs.iter().any(|(p, _)| *p == k.trim()) {
                return Err(bad(k.trim(), format!("given twice in `{s}`")));
            }
            pairs.push((k.trim(), v.trim()));
        }
        let used = vec![false; pairs.len()];
        Ok(Keys { kind, pairs, used })
    }

    fn get(&mut self, key: &str) -> Option<&'a str> {
        let i = self.pairs.iter().position(|(k, _)| *k == key)?;
        self.used[i] = true;
        Some(self.pairs[i].1)
    }

    fn need(&mut self, key: &str) -> Result<&'a str> {
        let kind = self.kind;
        self.get(key)
            .ok_or_else(|| bad(key, format!("`{kind}` needs `{key}=`")))
    }

    fn finish(self) -> Result<()> {
        match self.pairs.iter().zip(&self.used).find(|(_, u)| !**u) {
            Some(((k, _), _)) => Err(bad(k, format!("`{}` has no key `{k}`", self.kind))),
            None => Ok(()),
        }
    }

    fn radius(&mut self) -> Result<f64> {
        match self.get("radius") {
            Some(v) => positive("radius", quantity("radius", v, Dimension::Length)?),
            None => Ok(speed::DEFAULT_ROLLING_RADIUS),
        }
    }

    fn phase(&mut self) -> Result<f64> {
        self.get("phase").map_or(Ok(0.0), |v| angle("phase", v))
    }
}

impl FromStr for Source {
    type Err = InvalidInput;

    fn from_str(s: &str) -> Result<Source> {
        let mut k = Keys::parse(s.trim())?;
        let source = match k.kind {
            "tire" => {
                let corner = k.need("corner")?.to_string();
                let ords = k
                    .get("orders")
                    .map_or(Ok(vec![1, 2, 3, 4]), |v| orders("orders", v))?;
                let decay = match k.get("decay") {
                    Some(v) => non_negative("decay", number("decay", v)?)?,
                    None => tire::DEFAULT_DECAY,
                };
                let table = |k: &mut Keys, key: &str, first: f64| -> Result<Vec<f64>> {
                    let t = k.get(key).map_or(Ok(vec![]), |v| forces(key, v))?;
                    if t.len() > 1 && t.len() != ords.len() {
                        return Err(bad(
                            key,
                            format!(
                                "the table has {} entries for {} orders ({}): give one per listed order, in their order, or one value (the first order's, the others falling by decay=)",
                                t.len(),
                                ords.len(),
                                ords.iter().map(|o| o.to_string()).collect::<Vec<_>>().join(", ")
                            ),
                        ));
                    }
                    Ok(if t.len() == 1 {
                        tire::order_amplitudes(&ords, t[0], decay, &[])
                    } else {
                        tire::order_amplitudes(&ords, first, decay, &t)
                    })
                };
                let radial = table(&mut k, "radial", tire::DEFAULT_RADIAL_N)?;
                let tractive = table(&mut k, "tractive", 0.0)?;
                let lateral = table(&mut k, "lateral", 0.0)?;
                let runout = match k.get("runout") {
                    Some(v) => non_negative("runout", quantity("runout", v, Dimension::Length)?)?,
                    None => 0.0,
                };
                Source::Tire(Tire {
                    corner,
                    orders: ords,
                    radial,
                    tractive,
                    lateral,
                    runout,
                    radius: k.radius()?,
                    phase: k.phase()?,
                })
            }
            "imbalance" => {
                let wheel = k.need("wheel")?.to_string();
                let me = match k.get("me") {
                    Some(v) => non_negative("me", mass_length("me", v)?)?,
                    None => 0.0,
                };
                let couple = match k.get("couple") {
                    Some(v) => non_negative("couple", mass_area("couple", v)?)?,
                    None => 0.0,
                };
                if me == 0.0 && couple == 0.0 {
                    return Err(bad(
                        "me",
                        "`imbalance` needs `me=` (static) or `couple=` (dynamic)",
                    ));
                }
                Source::Imbalance(Imbalance {
                    wheel,
                    me,
                    couple,
                    radius: k.radius()?,
                    phase: k.phase()?,
                })
            }
            "shaft" => Source::Shaft(Shaft {
                on: k.need("on")?.to_string(),
                me: positive("me", mass_length("me", k.need("me")?)?)?,
                ratio: positive("ratio", number("ratio", k.need("ratio")?)?)?,
                radius: k.radius()?,
                phase: k.phase()?,
            }),
            "ujoint" => {
                let a = angle("angle", k.need("angle")?)?;
                let check = |key: &str, a: f64| {
                    if a.is_finite() && (0.0..PI / 3.0).contains(&a.abs()) {
                        Ok(a.abs())
                    } else {
                        Err(bad(key, "a joint angle must be below 60°"))
                    }
                };
                let angle2 = k.get("angle2").map(|v| angle("angle2", v)).transpose()?;
                Source::UJoint(UJoint {
                    angle: check("angle", a)?,
                    angle2: angle2.map(|a| check("angle2", a)).transpose()?,
                    phased: k.get("phased").map_or(Ok(true), |v| yes_no("phased", v))?,
                    ratio: positive("ratio", number("ratio", k.need("ratio")?)?)?,
                    inertia: match k.get("inertia") {
                        Some(v) => {
                            non_negative("inertia", quantity("inertia", v, Dimension::Inertia)?)?
                        }
                        None => 0.1,
                    },
                    torque: match k.get("torque") {
                        Some(v) => non_negative("torque", torque("torque", v)?)?,
                        None => 0.0,
                    },
                    on: k.get("on").unwrap_or("body").to_string(),
                    axis: k.get("axis").map_or(Ok(1), |v| axis("axis", v))?,
                    radius: k.radius()?,
                    phase: k.phase()?,
                })
            }
            "engine" => {
                let cylinders = number("cylinders", k.need("cylinders")?)?;
                if !(1.0..=24.0).contains(&cylinders) || cylinders.fract() != 0.0 {
                    return Err(bad("cylinders", "a whole number 1…24"));
                }
                let strokes = match k.get("strokes") {
                    Some("2") => 2,
                    Some("4") | None => 4,
                    Some(v) => return Err(bad("strokes", format!("`{v}`: 2 or 4"))),
                };
                let rpm = match (k.get("rpm"), k.get("gear")) {
                    (Some(_), Some(_)) => {
                        return Err(bad(
                            "rpm",
                            "give `rpm=` or `gear=` (with `ratio=`), not both",
                        ))
                    }
                    (Some(v), None) => match v.split_once("..") {
                        Some((a, b)) => EngineSpeed::RunUp(
                            positive("rpm", number("rpm", a)?)?,
                            positive("rpm", number("rpm", b)?)?,
                        ),
                        None => EngineSpeed::Fixed(positive("rpm", number("rpm", v)?)?),
                    },
                    (None, Some(g)) => EngineSpeed::Gear {
                        gear: positive("gear", number("gear", g)?)?,
                        final_drive: positive("ratio", number("ratio", k.need("ratio")?)?)?,
                    },
                    (None, None) => {
                        return Err(bad(
                            "rpm",
                            "`engine` needs `rpm=` (fixed or A..B) or `gear=` and `ratio=`",
                        ))
                    }
                };
                Source::Engine(Engine {
                    cylinders: cylinders as u32,
                    strokes,
                    rpm,
                    harmonics: k
                        .get("harmonics")
                        .map_or(Ok(vec![1]), |v| orders("harmonics", v))?,
                    torque: match k.get("torque") {
                        Some(v) => non_negative("torque", torque("torque", v)?)?,
                        None => 50.0,
                    },
                    decay: match k.get("decay") {
                        Some(v) => non_negative("decay", number("decay", v)?)?,
                        None => 0.5,
                    },
                    on: k.get("on").unwrap_or("").to_string(),
                    reaction: k.get("reaction").unwrap_or("").to_string(),
                    axis: k.get("axis").map_or(Ok(0), |v| axis("axis", v))?,
                    radius: k.radius()?,
                    phase: k.phase()?,
                })
            }
            other => {
                return Err(bad(
                    "kind",
                    format!(
                        "unknown source `{other}`: use tire, imbalance, shaft, ujoint or engine"
                    ),
                ))
            }
        };
        k.finish()?;
        Ok(source)
    }
}

/// The wheel body of a corner given as a body name or as a road contact (the body its tire
/// element holds).
fn wheel_body(model: &Model, name: &str, key: &str) -> Result<usize> {
    if let Some(b) = model.body_index(name) {
        return Ok(b);
    }
    if let Some(c) = model.contacts().iter().position(|c| c.name == name) {
        for e in model.elements() {
            let ends = [(&e.from, &e.to), (&e.to, &e.from)];
            for (a, b) in ends {
                if let (Endpoint::Road { contact }, Endpoint::Body { body, .. }) = (a, b) {
                    if *contact == c {
                        return Ok(*body);
                    }
                }
            }
        }
    }
    Err(InvalidInput::new(
        format!("source.{key}"),
        format!(
            "model `{}` has no wheel body or road contact `{name}`",
            model.name()
        ),
    )
    .with_help(format!(
        "bodies: {}; contacts: {}",
        model.body_names(),
        model
            .contacts()
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    )))
}

/// Stiffness of the tire element(s) between a road contact and `body`, N/m.
fn tire_stiffness(model: &Model, body: usize) -> f64 {
    model
        .elements()
        .iter()
        .filter(|e| {
            let on_body = |x: &Endpoint| matches!(x, Endpoint::Body { body: b, .. } if *b == body);
            let on_road = |x: &Endpoint| matches!(x, Endpoint::Road { .. });
            (on_road(&e.from) && on_body(&e.to)) || (on_road(&e.to) && on_body(&e.from))
        })
        .map(|e| e.stiffness)
        .sum()
}

fn body_or_err(model: &Model, name: &str, key: &str) -> Result<usize> {
    model.body_index(name).ok_or_else(|| {
        InvalidInput::new(
            format!("source.{key}"),
            format!("model `{}` has no body `{name}`", model.name()),
        )
        .with_help(format!("bodies: {}", model.body_names()))
    })
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn unit(axis: usize) -> [f64; 3] {
    let mut d = [0.0; 3];
    d[axis] = 1.0;
    d
}

fn phasor(amplitude: f64, phase: f64) -> c64 {
    c64::new(amplitude * phase.cos(), amplitude * phase.sin())
}

/// A moment about `axis` on body `b`, or an error if the body has no such rotation.
fn moment_load(
    model: &Model,
    b: usize,
    axis: usize,
    key: &str,
    what: String,
    amp: c64,
) -> Result<Load> {
    let g = rotation_gradient(&model.bodies()[b], unit(axis), model.n_dofs());
    if g.iter().all(|x| *x == 0.0) {
        return Err(InvalidInput::new(
            format!("source.{key}"),
            format!(
                "body `{}` has no rotation about {} for this moment to act on",
                model.bodies()[b].name,
                AXES[axis]
            ),
        )
        .with_help("choose another body with on= or another axis with axis="));
    }
    Ok(Load {
        what,
        unit: "N·m",
        generalized: g,
        amplitude: amp,
    })
}

/// A force along `axis` at `pos` on body `b` when `wanted` (the source has that component at
/// all, whatever the speed); `None` when not wanted or when the body cannot move along it (then
/// a note naming the source, the component and the missing DOF goes to `dropped`).
#[allow(clippy::too_many_arguments)]
fn force_load(
    model: &Model,
    b: usize,
    pos: [f64; 3],
    axis: usize,
    what: String,
    amp: c64,
    wanted: bool,
    dropped: &mut Vec<String>,
) -> Option<Load> {
    if !wanted {
        return None;
    }
    let g = point_gradient(&model.bodies()[b], pos, unit(axis), model.n_dofs());
    if g.iter().all(|x| *x == 0.0) {
        dropped.push(format!(
            "{what} left out: body `{}` has no {} translation",
            model.bodies()[b].name,
            AXES[axis]
        ));
        return None;
    }
    Some(Load {
        what,
        unit: "N",
        generalized: g,
        amplitude: amp,
    })
}

impl Source {
    /// Short name for labels, e.g. `tire fl`, `ujoint`.
    pub fn name(&self) -> String {
        match self {
            Source::Tire(t) => format!("tire {}", t.corner),
            Source::Imbalance(i) => format!("imbalance {}", i.wheel),
            Source::Shaft(s) => format!("shaft {}", s.on),
            Source::UJoint(_) => "ujoint".into(),
            Source::Engine(_) => "engine".into(),
        }
    }

    /// The same source with its phase set (rad): the corner phasing of a study.
    pub fn with_phase(mut self, phase: f64) -> Source {
        match &mut self {
            Source::Tire(t) => t.phase = phase,
            Source::Imbalance(i) => i.phase = phase,
            Source::Shaft(s) => s.phase = phase,
            Source::UJoint(u) => u.phase = phase,
            Source::Engine(e) => e.phase = phase,
        }
        self
    }

    /// The harmonics this source puts on `model` at `op`. The list (labels, orders, load
    /// shapes) is the same at every operating point; frequencies and amplitudes change. At 0 Hz
    /// (standstill for a wheel-driven source) every amplitude is zero: a rotation that does not
    /// turn shakes nothing. Components the model cannot take are listed in
    /// [`Harmonic::dropped`].
    pub fn harmonics(&self, model: &Model, op: Operating) -> Result<Vec<Harmonic>> {
        let v = op.speed_mps;
        let n = self.name();
        let out = match self {
            Source::Tire(t) => {
                let b = wheel_body(model, &t.corner, "corner")?;
                let body = &model.bodies()[b];
                let fw = speed::wheel_hz(v, t.radius);
                let kt = tire_stiffness(model, b);
                let mut hs = Vec::new();
                for (i, &k) in t.orders.iter().enumerate() {
                    let ph = k as f64 * t.phase;
                    let mut radial = t.radial[i];
                    if k == 1 {
                        radial += tire::RUNOUT_TRANSMISSION * kt * t.runout;
                    }
                    let mut dropped = Vec::new();
                    let loads: Vec<Load> = [
                        (2, radial, ph, "radial"),
                        // Tractive variation of an eccentric wheel comes from its fore-aft
                        // acceleration: a quarter period behind the radial one.
                        (0, t.tractive[i], ph - PI / 2.0, "tractive"),
                        (1, t.lateral[i], ph, "lateral"),
                    ]
                    .into_iter()
                    .filter_map(|(ax, a, p, w)| {
                        force_load(
                            model,
                            b,
                            body.cg,
                            ax,
                            format!("{w} force at {}", body.name),
                            phasor(a, p),
                            a > 0.0,
                            &mut dropped,
                        )
                    })
                    .collect();
                    hs.push(Harmonic {
                        label: format!("{n} ×{k}"),
                        order: k as f64,
                        reference: "wheel",
                        frequency_hz: k as f64 * fw,
                        loads,
                        dropped,
                    });
                }
                hs
            }
            Source::Imbalance(im) => {
                let b = wheel_body(model, &im.wheel, "wheel")?;
                let body = &model.bodies()[b];
                let fw = speed::wheel_hz(v, im.radius);
                let w = 2.0 * PI * fw;
                let f = driveline::imbalance_force(im.me, w);
                let c = im.couple * w * w;
                let p = im.phase;
                let mut dropped = Vec::new();
                // Rolling forward, the heavy spot at the top moves forward: vertical
                // F cos(ωt+p), longitudinal F sin(ωt+p) = F cos(ωt+p−π/2).
                let mut loads: Vec<Load> = [
                    (2, f, p, "imbalance force z"),
                    (0, f, p - PI / 2.0, "imbalance force x"),
                ]
                .into_iter()
                .filter_map(|(ax, a, ph, what)| {
                    force_load(
                        model,
                        b,
                        body.cg,
                        ax,
                        format!("{what} at {}", body.name),
                        phasor(a, ph),
                        im.me > 0.0,
                        &mut dropped,
                    )
                })
                .collect();
                for (ax, ph) in [(0, p), (2, p - PI / 2.0)] {
                    if im.couple == 0.0 {
                        continue;
                    }
                    let what = format!("imbalance couple about {} at {}", AXES[ax], body.name);
                    let g = rotation_gradient(body, unit(ax), model.n_dofs());
                    if g.iter().any(|x| *x != 0.0) {
                        loads.push(Load {
                            what,
                            unit: "N·m",
                            generalized: g,
                            amplitude: phasor(c, ph),
                        });
                    } else {
                        dropped.push(format!(
                            "{what} left out: body `{}` has no rotation about {}",
                            body.name, AXES[ax]
                        ));
                    }
                }
                vec![Harmonic {
                    label: format!("{n} ×1"),
                    order: 1.0,
                    reference: "wheel",
                    frequency_hz: fw,
                    loads,
                    dropped,
                }]
            }
            Source::Shaft(s) => {
                let fp = model.force_point(&s.on, "source.on")?;
                let fs = speed::shaft_hz(v, s.radius, s.ratio);
                let f = driveline::imbalance_force(s.me, 2.0 * PI * fs);
                let mut dropped = Vec::new();
                // The shaft runs along x: its imbalance force rotates in the y–z plane.
                let loads = [(2, s.phase, "z"), (1, s.phase - PI / 2.0, "y")]
                    .into_iter()
                    .filter_map(|(ax, ph, w)| {
                        force_load(
                            model,
                            fp.body,
                            fp.position,
                            ax,
                            format!("shaft imbalance force {w}"),
                            phasor(f, ph),
                            true,
                            &mut dropped,
                        )
                    })
                    .collect();
                vec![Harmonic {
                    label: format!("{n} ×1"),
                    order: s.ratio,
                    reference: "wheel",
                    frequency_hz: fs,
                    loads,
                    dropped,
                }]
            }
            Source::UJoint(u) => {
                let b = body_or_err(model, &u.on, "on")?;
                let fs = speed::shaft_hz(v, u.radius, u.ratio);
                let ws = 2.0 * PI * fs;
                let fraction = match u.angle2 {
                    None => driveline::second_order_speed_fraction(u.angle),
                    Some(a2) => driveline::second_order_fraction_of(|phi| {
                        driveline::two_joint_ratio(u.angle, a2, phi, u.phased)
                    }),
                };
                let tv = driveline::second_order_torque(u.inertia, ws, fraction);
                let ph = 2.0 * u.phase;
                let mut loads = vec![moment_load(
                    model,
                    b,
                    u.axis,
                    "on",
                    format!("u-joint torque variation on {}", u.on),
                    phasor(tv, ph),
                )?];
                if u.torque > 0.0 {
                    // Net secondary couple: each joint's, signed like its speed variation.
                    let sc = match u.angle2 {
                        None => 0.5 * driveline::secondary_couple_peak(u.torque, u.angle),
                        Some(a2) => {
                            let s2 = 0.5 * driveline::secondary_couple_peak(u.torque, a2);
                            let s1 = 0.5 * driveline::secondary_couple_peak(u.torque, u.angle);
                            if u.phased {
                                (s1 - s2).abs()
                            } else {
                                s1 + s2
                            }
                        }
                    };
                    loads.push(moment_load(
                        model,
                        b,
                        u.axis,
                        "on",
                        format!("u-joint secondary couple on {}", u.on),
                        phasor(sc, ph),
                    )?);
                }
                vec![Harmonic {
                    label: format!("{n} ×2"),
                    order: 2.0 * u.ratio,
                    reference: "wheel",
                    frequency_hz: 2.0 * fs,
                    loads,
                    dropped: Vec::new(),
                }]
            }
            Source::Engine(e) => {
                let on = if e.on.is_empty() {
                    ["powertrain", "engine", "body"]
                        .into_iter()
                        .find(|b| model.body_index(b).is_some())
                        .unwrap_or("body")
                } else {
                    e.on.as_str()
                };
                let b = body_or_err(model, on, "on")?;
                let rpm = match e.rpm {
                    EngineSpeed::Fixed(r) => r,
                    EngineSpeed::RunUp(a, z) => a + (z - a) * op.progress,
                    EngineSpeed::Gear { gear, final_drive } => {
                        speed::engine_rpm(v, e.radius, final_drive, gear)
                    }
                };
                let ff = engine::firing_hz(e.cylinders, e.strokes, rpm);
                // The reaction: the same torque, opposite, on the body that carries the mounts.
                let reaction = if e.reaction.is_empty() {
                    None
                } else {
                    let r = body_or_err(model, &e.reaction, "reaction")?;
                    if r == b {
                        return Err(bad(
                            "reaction",
                            format!("`{}` is the body the torque acts on", e.reaction),
                        ));
                    }
                    let g = moment_load(
                        model,
                        r,
                        e.axis,
                        "reaction",
                        String::new(),
                        c64::new(0.0, 0.0),
                    )?;
                    Some(g.generalized)
                };
                let mut hs = Vec::new();
                for &k in &e.harmonics {
                    let a = engine::harmonic_amplitude(e.torque, e.decay, k);
                    let mut load = moment_load(
                        model,
                        b,
                        e.axis,
                        "on",
                        match &reaction {
                            None => format!("firing torque on {on}"),
                            Some(_) => format!("firing torque on {on}, reaction on {}", e.reaction),
                        },
                        phasor(a, k as f64 * e.phase),
                    )?;
                    if let Some(g) = &reaction {
                        for (x, y) in load.generalized.iter_mut().zip(g) {
                            *x -= y;
                        }
                    }
                    hs.push(Harmonic {
                        label: format!("{n} firing ×{k}"),
                        order: k as f64,
                        reference: "firing",
                        frequency_hz: k as f64 * ff,
                        loads: vec![load],
                        dropped: Vec::new(),
                    });
                }
                hs
            }
        };
        // A rotation at standstill is no vibration: a harmonic at 0 Hz (wheel, shaft or engine
        // not turning) has zero amplitude, not a static load.
        let mut out = out;
        for h in out.iter_mut().filter(|h| h.frequency_hz <= 0.0) {
            for l in h.loads.iter_mut() {
                l.amplitude = c64::new(0.0, 0.0);
            }
        }
        // Which DOFs the source acts on depends on the model only, never on the speed: the
        // load shapes are the same at every operating point (a zero amplitude included).
        if out.iter().all(|h| h.loads.is_empty()) {
            return Err(InvalidInput::new("source",
                format!("`{n}` puts no force on any DOF of model `{}`", model.name())).with_help("the body has none of the DOFs the source acts along (tire radial: z; imbalance: z or x)"));
        }
        Ok(out)
    }
}
