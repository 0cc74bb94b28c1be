//! Validation of a [`VehicleSpec`] and assembly of M, C, K and the road-input matrices.

use std::collections::{BTreeMap, HashMap};
use std::ops::Range;

use faer::Mat;
use toml::Spanned;

use super::channels::{build_channels, point_gradient, rotation_gradient};
use super::laws::{Curve, DamperLaw, ElementLaw, Interpolation, SpringLaw, Stop};
use super::spec::{BodySpec, ElementSpec, Position, StopSpec, VehicleSpec};
use super::{
    element_matrices, Body, Contact, Dof, DofRef, Element, ElementKind, ElementMatrices, Endpoint,
    Model, ModelMatrix, Series, Track,
};
use crate::diagnostic::ModelError;
use crate::linalg::eigen::undamped;
use crate::linalg::sparse::Csc;
use crate::units::{parse_quantity, Dimension, STANDARD_GRAVITY};

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

const RESERVED: [&str; 2] = ["ground", "road"];
const CHANNEL_WORDS: [&str; 11] = [
    "x",
    "y",
    "z",
    "roll",
    "pitch",
    "yaw",
    "vel",
    "acc",
    "deflection",
    "rate",
    "force",
];

fn check_identifier(name: &Spanned<String>, what: &str) -> Result<(), ModelError> {
    let n = name.get_ref();
    let ok = !n.is_empty()
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !ok {
        return Err(ModelError::at(
            span(name),
            format!("invalid {what} name `{n}`"),
        )
        .with_help("names use letters, digits, `_` and `-` only (a `.` separates parts of a reference)"));
    }
    Ok(())
}

pub(super) struct Names {
    seen: HashMap<String, (Range<usize>, &'static str)>,
}

impl Names {
    pub(super) fn claim(
        &mut self,
        name: &Spanned<String>,
        what: &'static str,
    ) -> Result<(), ModelError> {
        check_identifier(name, what)?;
        let n = name.get_ref();
        if RESERVED.contains(&n.as_str()) {
            return Err(ModelError::at(
                span(name),
                format!("`{n}` is a reserved word and cannot name a {what}"),
            )
            .with_help("`ground` and `road` are used in element references; choose another name"));
        }
        if let Some((_, other)) = self.seen.get(n) {
            return Err(ModelError::at(
                span(name),
                format!("the name `{n}` is already used by a {other}"),
            )
            .with_help("bodies, contacts and elements share one namespace (channel names start with it); rename one"));
        }
        self.seen.insert(n.clone(), (name.span(), what));
        Ok(())
    }
}

/// Body masses jounce computes with, kg: a milligram to a million tonnes. Beyond them the mass
/// matrix's range (and products with arms and stiffnesses) leaves too few digits, or underflows
/// (a mass of 5e-324 kg is subnormal: its energy fractions vanish and a DOF has no name in
/// messages).
const MASS_RANGE: (f64, f64) = (1e-6, 1e9);

fn body_from_spec(b: &BodySpec, gravity: f64, first_dof: usize) -> Result<Body, ModelError> {
    let name = b.name.get_ref().clone();
    let mass = match (&b.mass, &b.weight) {
        (Some(m), None) => {
            let v = m.get_ref().0;
            if v <= 0.0 {
                return Err(ModelError::at(
                    span(m),
                    format!("mass of body `{name}` must be positive, got {v} kg"),
                )
                .with_help("give the mass in kg or with a unit, e.g. mass = \"454.5 kg\""));
            }
            if !(MASS_RANGE.0..=MASS_RANGE.1).contains(&v) {
                return Err(ModelError::at(
                    span(m),
                    format!(
                        "mass of body `{name}` is {v:e} kg, outside what jounce computes with ({:e} to {:e} kg)",
                        MASS_RANGE.0, MASS_RANGE.1
                    ),
                )
                .with_help("check the value and its unit; a massless link is a joint or a stiff element, not a tiny body"));
            }
            v
        }
        (None, Some(w)) => {
            let v = w.get_ref().0;
            if v <= 0.0 {
                return Err(ModelError::at(
                    span(w),
                    format!("weight of body `{name}` must be positive, got {v} N"),
                )
                .with_help("give the weight as a force, e.g. weight = \"957 lbf\""));
            }
            v / gravity
        }
        (Some(m), Some(_)) => {
            return Err(ModelError::at(
                span(m),
                format!("body `{name}` gives both `mass` and `weight`"),
            )
            .with_help("keep one of them"))
        }
        (None, None) => {
            return Err(ModelError::at(
                span(&b.name),
                format!("body `{name}` has neither `mass` nor `weight`"),
            )
            .with_help("add mass = \"... kg\" or weight = \"... N\" (or lbf)"))
        }
    };

    let mut dofs: Vec<Dof> = Vec::new();
    for d in b.dofs.get_ref() {
        if dofs.contains(d.get_ref()) {
            return Err(ModelError::at(
                span(d),
                format!("DOF `{}` is listed twice for body `{name}`", d.get_ref()),
            )
            .with_help("list each degree of freedom once"));
        }
        dofs.push(*d.get_ref());
    }
    if dofs.is_empty() {
        return Err(ModelError::at(
            span(&b.dofs),
            format!("body `{name}` has no degrees of freedom"),
        )
        .with_help("list at least one of x, y, z, roll, pitch, yaw, e.g. dofs = [\"z\"]"));
    }
    dofs.sort();

    let mut inertia = [[0.0; 3]; 3];
    let principal = [
        (&b.ixx, "ixx", Dof::Roll),
        (&b.iyy, "iyy", Dof::Pitch),
        (&b.izz, "izz", Dof::Yaw),
    ];
    for (k, (value, key, dof)) in principal.iter().enumerate() {
        match value {
            Some(v) => {
                let x = v.get_ref().0;
                if x <= 0.0 {
                    return Err(ModelError::at(
                        span(v),
                        format!("moment of inertia `{key}` of body `{name}` must be positive, got {x} kg·m²"),
                    )
                    .with_help("give it in kg·m² or with a unit, e.g. \"550 kg·m²\" or \"13000 lb·ft²\""));
                }
                inertia[k][k] = x;
            }
            None if dofs.contains(dof) => {
                return Err(ModelError::at(
                    span(&b.dofs),
                    format!("body `{name}` has the {dof} DOF but no `{key}`"),
                )
                .with_help(format!("add {key} = \"... kg·m²\" to the body")));
            }
            None => {}
        }
    }
    let products = [(&b.ixy, 0, 1), (&b.ixz, 0, 2), (&b.iyz, 1, 2)];
    for (value, i, j) in products {
        if let Some(v) = value {
            inertia[i][j] = -v.get_ref().0;
            inertia[j][i] = -v.get_ref().0;
        }
    }
    // The rotational part that is active must be positive definite.
    let rot: Vec<usize> = dofs
        .iter()
        .filter(|d| d.is_rotation())
        .map(|d| d.index() - 3)
        .collect();
    if !rot.is_empty() {
        let j = Mat::<f64>::from_fn(rot.len(), rot.len(), |a, c| inertia[rot[a]][rot[c]]);
        if j.llt(faer::Side::Lower).is_err() {
            let s = b
                .ixy
                .as_ref()
                .or(b.ixz.as_ref())
                .or(b.iyz.as_ref())
                .map(|s| s.span());
            return Err(ModelError::at(
                s.or(Some(b.name.span())),
                format!("inertia tensor of body `{name}` is not positive definite"),
            )
            .with_help(
                "products of inertia are too large for the moments; check their values and signs",
            ));
        }
    }

    let cg = b.cg.as_ref().map(|c| c.get_ref().0).unwrap_or([0.0; 3]);
    let mut points = Vec::new();
    for (pname, pos) in &b.points {
        check_identifier(pname, "point")?;
        if CHANNEL_WORDS.contains(&pname.get_ref().as_str()) {
            return Err(ModelError::at(
                span(pname),
                format!(
                    "point name `{}` clashes with a channel suffix",
                    pname.get_ref()
                ),
            )
            .with_help(format!(
                "do not use {} as point names",
                CHANNEL_WORDS.join(", ")
            )));
        }
        points.push((pname.get_ref().clone(), pos.get_ref().0));
    }
    let dof_map = (0..dofs.len())
        .map(|k| vec![(first_dof + k, 1.0)])
        .collect();
    Ok(Body {
        name,
        mass,
        inertia,
        cg,
        dofs,
        first_dof,
        dof_map,
        points,
    })
}

pub(super) struct Resolver<'a> {
    pub(super) bodies: &'a [Body],
    pub(super) contacts: &'a [Contact],
    pub(super) ground_points: &'a BTreeMap<Spanned<String>, Spanned<Position>>,
    /// `[[node]]` names: massless series nodes (ends of springs and dampers only).
    pub(super) nodes: &'a [super::spec::NodeSpec],
}

impl Resolver<'_> {
    /// Whether `r` names a massless node (exactly, no point).
    pub(super) fn is_node(&self, r: &Spanned<String>) -> bool {
        self.nodes.iter().any(|n| n.name.get_ref() == r.get_ref())
    }

    fn available(&self) -> String {
        let mut v: Vec<String> = self.bodies.iter().map(|b| b.name.clone()).collect();
        v.extend(self.contacts.iter().map(|c| format!("road.{}", c.name)));
        v.push("ground".into());
        v.join(", ")
    }

    pub(super) fn resolve(&self, r: &Spanned<String>) -> Result<Endpoint, ModelError> {
        let text = r.get_ref().as_str();
        let (head, tail) = match text.split_once('.') {
            Some((h, t)) => (h, Some(t)),
            None => (text, None),
        };
        if head == "ground" {
            return match tail {
                None => Ok(Endpoint::Ground),
                Some(t) if self.ground_points.keys().any(|k| k.get_ref() == t) => Ok(Endpoint::Ground),
                Some(t) => Err(ModelError::at(span(r), format!("unknown ground point `{t}`"))
                    .with_help(format!(
                        "define it under [ground.points] or write just \"ground\"; ground points: {}",
                        list_or_none(self.ground_points.keys().map(|k| k.get_ref().clone()))
                    ))),
            };
        }
        if head == "road" {
            let Some(t) = tail else {
                return Err(
                    ModelError::at(span(r), "`road` needs a contact name, e.g. `road.fl`")
                        .with_help(format!(
                            "contacts: {}",
                            list_or_none(self.contacts.iter().map(|c| c.name.clone()))
                        )),
                );
            };
            return match self.contacts.iter().position(|c| c.name == t) {
                Some(i) => Ok(Endpoint::Road { contact: i }),
                None => Err(
                    ModelError::at(span(r), format!("unknown road contact `{t}`")).with_help(
                        format!(
                            "define it in a [[contact]] table; contacts: {}",
                            list_or_none(self.contacts.iter().map(|c| c.name.clone()))
                        ),
                    ),
                ),
            };
        }
        if self.nodes.iter().any(|n| n.name.get_ref() == head) {
            return Err(ModelError::at(
                span(r),
                format!("`{text}` is a massless node: only springs, dampers and spring-dampers may end on it"),
            )
            .with_help("write the node's name alone as the `from` or `to` of a linear spring, damper or spring-damper; give the point a mass as a [[body]] to use it here"));
        }
        let Some(bi) = self.bodies.iter().position(|b| b.name == head) else {
            return Err(ModelError::at(
                span(r),
                format!("no body, contact or ground named `{head}`"),
            )
            .with_help(format!(
                "references are BODY, BODY.POINT, ground or road.CONTACT; available: {}",
                self.available()
            )));
        };
        let body = &self.bodies[bi];
        match tail {
            None => Ok(Endpoint::Body {
                body: bi,
                position: body.cg,
            }),
            Some(p) => match body.points.iter().find(|(n, _)| n == p) {
                Some((_, pos)) => Ok(Endpoint::Body {
                    body: bi,
                    position: *pos,
                }),
                None => Err(
                    ModelError::at(span(r), format!("body `{head}` has no point `{p}`")).with_help(
                        format!(
                            "add it under [body.points] of `{head}`; its points: {}",
                            list_or_none(body.points.iter().map(|(n, _)| n.clone()))
                        ),
                    ),
                ),
            },
        }
    }
}

fn list_or_none(it: impl Iterator<Item = String>) -> String {
    let v: Vec<String> = it.collect();
    if v.is_empty() {
        "(none)".into()
    } else {
        v.join(", ")
    }
}

fn quantity_of(v: &toml::Value, dim: Dimension) -> Result<f64, String> {
    match v {
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::Float(f) if f.is_finite() => Ok(*f),
        toml::Value::String(s) => parse_quantity(s, dim).map_err(|e| e.to_string()),
        other => Err(format!(
            "expected a number or a string with a unit, got {}",
            other.type_str()
        )),
    }
}

fn points_of(v: &toml::Value, xdim: Dimension) -> Result<Vec<(f64, f64)>, String> {
    let Some(arr) = v.as_array() else {
        return Err("expected an array of [x, force] pairs".into());
    };
    arr.iter()
        .enumerate()
        .map(|(i, p)| match p.as_array().map(|a| a.as_slice()) {
            Some([x, f]) => Ok((
                quantity_of(x, xdim).map_err(|e| format!("point {}: {e}", i + 1))?,
                quantity_of(f, Dimension::Force).map_err(|e| format!("point {}: {e}", i + 1))?,
            )),
            _ => Err(format!("point {} is not a pair [x, force]", i + 1)),
        })
        .collect()
}

/// A force table: `[[x, F], …]` across zero or `{ bump = […], rebound = […] }` (magnitudes).
fn curve_from_spec(
    v: &Spanned<toml::Value>,
    key: &str,
    xdim: Dimension,
    interpolation: Interpolation,
    name: &str,
) -> Result<Curve, ModelError> {
    let err = |msg: String| {
        ModelError::at(span(v), format!("`{key}` of element `{name}`: {msg}")).with_help(format!(
            "write {key} = [[x, F], …] with x increasing through zero, or {key} = {{ bump = [[x, F], …], rebound = [[x, F], …] }} with positive x and F; x in {}, F in N (units allowed)",
            xdim.si_unit()
        ))
    };
    let points = match v.get_ref() {
        toml::Value::Table(t) => {
            for k in t.keys() {
                if k != "bump" && k != "rebound" {
                    return Err(err(format!("unknown key `{k}` (expected bump, rebound)")));
                }
            }
            let branch = |b: &str| -> Result<Vec<(f64, f64)>, ModelError> {
                let Some(pv) = t.get(b) else {
                    return Err(err(format!("the `{b}` branch is missing")));
                };
                let p = points_of(pv, xdim).map_err(|e| err(format!("{b}: {e}")))?;
                if p.iter().any(|(x, f)| *x < 0.0 || *f < 0.0) {
                    return Err(err(format!(
                        "{b}: give magnitudes (x ≥ 0, F ≥ 0); the sign comes from the branch"
                    )));
                }
                Ok(p)
            };
            let bump = branch("bump")?;
            let rebound = branch("rebound")?;
            let mut pts: Vec<(f64, f64)> = rebound.iter().rev().map(|(x, f)| (-x, -f)).collect();
            let has_zero = bump.iter().chain(&rebound).any(|(x, _)| *x == 0.0);
            if !has_zero {
                pts.push((0.0, 0.0));
            }
            for p in bump {
                if p.0 == 0.0 && pts.last().is_some_and(|l| l.0 == 0.0) {
                    if pts.last().unwrap().1 != -p.1 && !(p.1 == 0.0) {
                        return Err(err("bump and rebound disagree at x = 0".into()));
                    }
                    continue;
                }
                pts.push(p);
            }
            pts
        }
        other => points_of(other, xdim).map_err(err)?,
    };
    if points.len() < 2 {
        return Err(err("a table needs at least two points".into()));
    }
    for w in points.windows(2) {
        if w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater) {
            return Err(err(format!(
                "x must increase strictly, but {} follows {}",
                w[1].0, w[0].0
            )));
        }
    }
    let (x, y) = points.into_iter().unzip();
    Ok(Curve::new(x, y, interpolation))
}

fn positive(
    v: &Option<Spanned<impl Copy + Into<f64>>>,
    what: &str,
    unit: &str,
    name: &str,
    allow_zero: bool,
) -> Result<Option<f64>, ModelError> {
    let Some(s) = v else { return Ok(None) };
    let x: f64 = (*s.get_ref()).into();
    let ok = if allow_zero { x >= 0.0 } else { x > 0.0 };
    if !ok {
        return Err(ModelError::at(
            span(s),
            format!(
                "{what} of element `{name}` must {}, got {x} {unit}",
                if allow_zero {
                    "not be negative"
                } else {
                    "be positive"
                }
            ),
        )
        .with_help(if allow_zero {
            "a negative damper adds energy and makes the model unstable; use 0 or more"
        } else {
            "give it in SI or with a unit, e.g. \"22 kN/m\" or \"143 lbf/in\""
        }));
    }
    Ok(Some(x))
}

/// The law of a linear element that is not axial: a spring and/or a damper on its deflection.
fn linear_law(e: &ElementSpec) -> Result<ElementLaw, ModelError> {
    let name = e.name.get_ref().as_str();
    let kind = *e.kind.get_ref();
    let unit = |lin: &'static str, rot: &'static str| {
        if matches!(kind, ElementKind::Torsional | ElementKind::AntiRollBar) {
            rot
        } else {
            lin
        }
    };
    let k = positive(
        &e.stiffness,
        "stiffness",
        unit("N/m", "N·m/rad"),
        name,
        false,
    )?;
    let c = positive(
        &e.damping,
        "damping",
        unit("N·s/m", "N·m·s/rad"),
        name,
        true,
    )?;
    match kind {
        ElementKind::Inerter => {
            let Some(b) = &e.inertance else {
                return Err(ModelError::at(
                    span(&e.name),
                    format!("inerter `{name}` needs an `inertance`"),
                )
                .with_help(
                    "add inertance = \"... kg\" (force = inertance × relative acceleration)",
                ));
            };
            let v = b.get_ref().0;
            if !(v > 0.0 && v <= 1e9) {
                return Err(ModelError::at(
                    span(b),
                    format!("inertance of inerter `{name}` must be positive (and at most 1e9 kg), got {v} kg"),
                )
                .with_help("give it in kg, e.g. inertance = \"150 kg\""));
            }
        }
        ElementKind::Maxwell if k.is_none() || !c.is_some_and(|c| c > 0.0) => {
            let missing = if k.is_none() { "stiffness" } else { "damping" };
            let at = match (&e.damping, k) {
                (Some(d), Some(_)) => span(d),
                _ => span(&e.name),
            };
            return Err(ModelError::at(
                at,
                format!("Maxwell element `{name}` needs a positive `{missing}` (a spring in series with a damper)"),
            )
            .with_help("give both, e.g. stiffness = \"200 kN/m\" and damping = \"1.5 kN·s/m\"; for a spring alone use type = \"spring\""));
        }
        ElementKind::AntiRollBar if k.is_none() => {
            return Err(ModelError::at(
                span(&e.name),
                format!("anti-roll bar `{name}` needs a `stiffness`"),
            )
            .with_help("add stiffness = \"... N·m/rad\" (the bar's torsional rate)"));
        }
        _ if k.is_none() && c.is_none() => {
            return Err(ModelError::at(
                span(&e.name),
                format!(
                    "{} `{name}` needs a `stiffness` or a `damping`",
                    kind.name()
                ),
            )
            .with_help(format!(
                "add stiffness = \"... {}\" and/or damping = \"... {}\"",
                unit("N/m", "N·m/rad"),
                unit("N·s/m", "N·m·s/rad")
            )));
        }
        _ => {}
    }
    Ok(ElementLaw {
        preload: 0.0,
        spring: k.map_or(SpringLaw::None, |k| SpringLaw::Linear { k }),
        damper: match c {
            Some(c) if c > 0.0 => DamperLaw::Linear { c },
            _ => DamperLaw::None,
        },
        bump_stop: None,
        rebound_stop: None,
        lift_off: false,
    })
}

fn law_from_spec(e: &ElementSpec) -> Result<ElementLaw, ModelError> {
    let name = e.name.get_ref().as_str();
    let kind = *e.kind.get_ref();
    super::kinds::refuse_foreign_keys(e)?;
    if let Some(law) = super::dynamic::law_of(e)? {
        return Ok(law);
    }
    if !kind.is_axial() {
        return linear_law(e);
    }
    let interpolation = e
        .interpolation
        .as_ref()
        .map_or(Interpolation::Monotone, |i| *i.get_ref());
    let spring_kind = matches!(
        kind,
        ElementKind::Spring | ElementKind::SpringDamper | ElementKind::Tire
    );
    let needs_c = matches!(kind, ElementKind::Damper | ElementKind::SpringDamper);
    let not_for = |what: &str, s: Option<Range<usize>>| {
        ModelError::at(s, format!("a {} has no {what}", kind.name()))
            .with_help("use type = \"spring-damper\" for a spring and damper in parallel")
    };

    // Spring part.
    let k = positive(&e.stiffness, "stiffness", "N/m", name, false)?;
    let spring = match (&e.spring_table, k) {
        (Some(t), _) if !spring_kind => return Err(not_for("spring", span(t))),
        (_, Some(_)) if !spring_kind => {
            return Err(not_for("stiffness", span(e.stiffness.as_ref().unwrap())))
        }
        (Some(t), Some(_)) => {
            return Err(ModelError::at(
                span(t),
                format!("element `{name}` gives both `stiffness` and `spring_table`"),
            )
            .with_help("the table defines the spring; remove `stiffness`"))
        }
        (Some(t), None) => {
            if let Some(c) = &e.cubic {
                return Err(ModelError::at(
                    span(c),
                    "`cubic` applies to a linear `stiffness`, not to a table",
                )
                .with_help("put the progression into the table, or use stiffness + cubic"));
            }
            SpringLaw::Table(curve_from_spec(
                t,
                "spring_table",
                Dimension::Length,
                interpolation,
                name,
            )?)
        }
        (None, Some(k)) => match &e.cubic {
            Some(c) => SpringLaw::Cubic {
                k,
                epsilon: c.get_ref().0,
            },
            None => SpringLaw::Linear { k },
        },
        (None, None) if spring_kind => {
            return Err(ModelError::at(
                span(&e.name),
                format!("{} `{name}` needs a `stiffness`", kind.name()),
            )
            .with_help("add stiffness = \"... N/m\" (or a spring_table)"))
        }
        (None, None) => {
            if let Some(c) = &e.cubic {
                return Err(not_for("spring (`cubic`)", span(c)));
            }
            SpringLaw::None
        }
    };

    // Damper part.
    let c = positive(&e.damping, "damping", "N·s/m", name, true)?;
    let cr = positive(&e.rebound_damping, "rebound damping", "N·s/m", name, true)?;
    if kind == ElementKind::Spring {
        let given = [
            e.damping.as_ref().map(|s| s.span()),
            e.rebound_damping.as_ref().map(|s| s.span()),
            e.damper_table.as_ref().map(|s| s.span()),
        ]
        .into_iter()
        .flatten()
        .next();
        if let Some(s) = given {
            return Err(ModelError::at(Some(s), "a spring has no damping")
                .with_help("use type = \"spring-damper\" for a spring and damper in parallel"));
        }
    }
    let damper = match (&e.damper_table, c, cr) {
        (Some(t), None, None) => DamperLaw::Table(curve_from_spec(
            t,
            "damper_table",
            Dimension::Speed,
            interpolation,
            name,
        )?),
        (Some(t), _, _) => {
            return Err(ModelError::at(
                span(t),
                format!("element `{name}` gives both `damping` and `damper_table`"),
            )
            .with_help("the table defines the damper; remove `damping` / `rebound_damping`"))
        }
        (None, Some(c), None) => DamperLaw::Linear { c },
        (None, Some(c), Some(r)) => DamperLaw::TwoRate {
            bump: c,
            rebound: r,
        },
        (None, None, Some(_)) => {
            return Err(ModelError::at(
                span(e.rebound_damping.as_ref().unwrap()),
                format!("element `{name}` has `rebound_damping` but no `damping` (the bump rate)"),
            )
            .with_help("add damping = \"... N·s/m\" for compression"))
        }
        (None, None, None) if needs_c => {
            return Err(ModelError::at(
                span(&e.name),
                format!("{} `{name}` needs a `damping`", kind.name()),
            )
            .with_help("add damping = \"... N·s/m\" (0 is allowed) or a damper_table"))
        }
        (None, None, None) => DamperLaw::None,
    };
    let damper = match damper {
        DamperLaw::Linear { c: 0.0 } => DamperLaw::None,
        d => d,
    };

    let stop = |s: &Option<Spanned<StopSpec>>| -> Result<Option<Stop>, ModelError> {
        let Some(st) = s else { return Ok(None) };
        let v = st.get_ref();
        let valid = v.gap.0 >= 0.0 && v.stiffness.0 > 0.0;
        if !valid {
            return Err(ModelError::at(
                span(st),
                format!("stop of element `{name}` needs gap ≥ 0 and stiffness > 0"),
            )
            .with_help("e.g. bump_stop = { gap = \"40 mm\", stiffness = \"250 kN/m\" }"));
        }
        Ok(Some(Stop {
            gap: v.gap.0,
            stiffness: v.stiffness.0,
        }))
    };
    Ok(ElementLaw {
        preload: e.preload.as_ref().map_or(0.0, |p| p.get_ref().0),
        spring,
        damper,
        bump_stop: stop(&e.bump_stop)?,
        rebound_stop: stop(&e.rebound_stop)?,
        lift_off: e.lift_off,
    })
}

fn axis_of(e: &ElementSpec, default: [f64; 3]) -> Result<[f64; 3], ModelError> {
    match &e.axis {
        None => Ok(default),
        Some(a) => {
            let v = a.get_ref().0;
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if !(len > 0.0 && len.is_finite()) {
                return Err(ModelError::at(
                    span(a),
                    format!("axis of element `{}` has zero length", e.name.get_ref()),
                )
                .with_help("give a direction such as \"z\" or [0, 0, 1]"));
            }
            Ok([v[0] / len, v[1] / len, v[2] / len])
        }
    }
}

fn element_from_spec(e: &ElementSpec, res: &Resolver, n: usize) -> Result<Element, ModelError> {
    let name = e.name.get_ref().clone();
    let kind = *e.kind.get_ref();
    let mut law = law_from_spec(e)?;
    // A Maxwell element carries no static force and adds nothing to K or C: its spring and
    // damper act through the internal state (`Element::series`).
    let series = (kind == ElementKind::Maxwell).then(|| {
        let (k, c) = law.linearized(0.0);
        law = ElementLaw::linear(0.0, 0.0);
        Series {
            stiffness: k,
            damping: c,
        }
    });
    let (stiffness, damping) = law.linearized(0.0);
    let dynamic = super::dynamic::table_from_spec(e)?;
    let nc = res.contacts.len();
    let mut on_node = false;
    let kin = match kind {
        ElementKind::AntiRollBar => {
            if let Some(a) = &e.axis {
                return Err(not_here(a, "axis", &name, kind));
            }
            super::kinds::anti_roll_bar(e, res, n)?
        }
        ElementKind::Coupling => {
            if let Some(a) = &e.axis {
                return Err(not_here(a, "axis", &name, kind));
            }
            super::kinds::coupling(e, res, n)?
        }
        ElementKind::Torsional => {
            let (f, t) = super::kinds::ends(e)?;
            same_ends(f, t, &name)?;
            super::kinds::torsional(e, res, n, axis_of(e, [1.0, 0.0, 0.0])?)?
        }
        _ => {
            let (f, t) = super::kinds::ends(e)?;
            same_ends(f, t, &name)?;
            // A massless node is a placeholder end here (no motion of its own): the series
            // pair through it is condensed after every element is built (nodes.rs).
            let series_kind = matches!(
                kind,
                ElementKind::Spring | ElementKind::Damper | ElementKind::SpringDamper
            );
            let mut end = |r: &Spanned<String>| -> Result<Endpoint, ModelError> {
                if series_kind && res.is_node(r) {
                    on_node = true;
                    Ok(Endpoint::Ground)
                } else {
                    res.resolve(r)
                }
            };
            let from = end(f)?;
            let to = end(t)?;
            if kind == ElementKind::Tire {
                let on_road = |p: &Endpoint| matches!(p, Endpoint::Road { .. } | Endpoint::Ground);
                if !on_road(&from) && !on_road(&to) {
                    return Err(ModelError::at(
                        span(f),
                        format!("tire `{name}` must have one end on a road contact (or ground)"),
                    )
                    .with_help("write from = \"road.CONTACT\", to = \"WHEEL\""));
                }
            }
            if kind == ElementKind::Inerter {
                for (end, r) in [(&from, f), (&to, t)] {
                    if matches!(end, Endpoint::Road { .. }) {
                        return Err(ModelError::at(
                            span(r),
                            format!("inerter `{name}` cannot end on a road contact: its force needs the road's acceleration, which is not an input"),
                        )
                        .with_help("connect it between two bodies, or a body and ground"));
                    }
                }
            }
            let axis = axis_of(e, [0.0, 0.0, 1.0])?;
            let mut g = vec![0.0; n];
            let mut h = vec![0.0; nc];
            for (end, sign) in [(&from, 1.0), (&to, -1.0)] {
                match end {
                    Endpoint::Ground => {}
                    Endpoint::Body { body, position } => {
                        let pg = point_gradient(&res.bodies[*body], *position, axis, n);
                        for (gi, pi) in g.iter_mut().zip(pg) {
                            *gi += sign * pi;
                        }
                    }
                    Endpoint::Road { contact } => h[*contact] += sign * axis[2],
                }
            }
            super::kinds::Kinematics {
                from,
                to,
                from_ref: f.get_ref().clone(),
                to_ref: t.get_ref().clone(),
                axis,
                g,
                h,
                angular: false,
            }
        }
    };
    let moves = |v: &[f64]| v.iter().any(|x| x.abs() > 1e-12);
    // (An element on a massless node moves with the node: judged after condensation.)
    if !moves(&kin.g) && !on_node {
        let what = match kind {
            ElementKind::Coupling => "none of its terms is a motion of the model",
            ElementKind::Torsional => "neither end can rotate about its axis",
            _ => "neither end can move along its axis",
        };
        return Err(ModelError::at(
            span(&e.name),
            format!("element `{name}` has no effect: {what}"),
        )
        .with_help(
            "check the ends, the axis, and that the bodies have the DOFs the element acts on",
        ));
    }
    Ok(Element {
        name,
        kind,
        from_ref: kin.from_ref,
        to_ref: kin.to_ref,
        from: kin.from,
        to: kin.to,
        axis: kin.axis,
        angular: kin.angular,
        inertance: e.inertance.as_ref().map_or(0.0, |b| b.get_ref().0),
        stiffness,
        damping,
        law,
        static_deflection: 0.0,
        static_force: 0.0,
        dof_gradient: kin.g,
        road_gradient: kin.h,
        series,
        dynamic,
    })
}

fn not_here<T>(s: &Spanned<T>, key: &str, name: &str, kind: ElementKind) -> ModelError {
    ModelError::at(
        span(s),
        format!("{} has no `{key}` (element `{name}`)", kind.with_article()),
    )
    .with_help(match kind {
        ElementKind::AntiRollBar => "the bar's twist is fixed by body, left and right; remove it",
        _ => "the terms define the deflection; remove it",
    })
}

fn same_ends(f: &Spanned<String>, t: &Spanned<String>, name: &str) -> Result<(), ModelError> {
    if f.get_ref() == t.get_ref() {
        return Err(ModelError::at(
            span(t),
            format!("element `{name}` connects `{}` to itself", t.get_ref()),
        )
        .with_help("an element needs two different ends"));
    }
    Ok(())
}

fn contact_from_spec(c: &super::spec::ContactSpec) -> Result<Contact, ModelError> {
    let y = c.y.0;
    let derived = if y > 0.0 {
        Track::Left
    } else if y < 0.0 {
        Track::Right
    } else {
        Track::Center
    };
    let track = c.track.unwrap_or(derived);
    let conflict = matches!(
        (track, derived),
        (Track::Left, Track::Right) | (Track::Right, Track::Left)
    );
    if conflict {
        return Err(ModelError::at(
            span(&c.name),
            format!(
                "contact `{}` is on the {:?} track but y = {y} m puts it on the other side",
                c.name.get_ref(),
                track
            )
            .to_lowercase(),
        )
        .with_help("y is positive to the left (ISO 8855); fix the sign of y or the track"));
    }
    Ok(Contact {
        name: c.name.get_ref().clone(),
        x: c.x.get_ref().0,
        y,
        track,
    })
}

/// Every problem of a description at once, in file order: each body, contact, element and joint
/// is validated on its own (an element that refers to a body with a problem is skipped, so one
/// mistake is reported once), and the whole-model checks (joints, rigid-body modes, finiteness)
/// run when the parts are sound. Empty when [`assemble`] succeeds.
pub(super) fn problems(spec: &VehicleSpec) -> Vec<ModelError> {
    let mut out = Vec::new();
    let gravity = match &spec.model.gravity {
        Some(g) if g.get_ref().0 <= 0.0 => {
            out.push(
                ModelError::at(span(g), "gravity must be positive")
                    .with_help("leave it out for 9.80665 m/s²"),
            );
            STANDARD_GRAVITY
        }
        Some(g) => g.get_ref().0,
        None => STANDARD_GRAVITY,
    };
    if spec.bodies.is_empty() {
        out.push(
            ModelError::at(Some(0..0), "the model has no bodies")
                .with_help("add at least one [[body]] table with name, mass and dofs"),
        );
        return out;
    }
    let mut names = Names {
        seen: HashMap::new(),
    };
    let mut bodies = Vec::new();
    let mut broken: Vec<&str> = Vec::new();
    let mut n_full = 0;
    for b in &spec.bodies {
        let claimed = names.claim(&b.name, "body");
        match claimed.and_then(|_| body_from_spec(b, gravity, n_full)) {
            Ok(body) => {
                n_full += body.dofs.len();
                bodies.push(body);
            }
            Err(e) => {
                out.push(e);
                broken.push(b.name.get_ref());
            }
        }
    }
    for p in spec.ground.points.keys() {
        if let Err(e) = check_identifier(p, "ground point") {
            out.push(e);
        }
    }
    let mut contacts = Vec::new();
    for c in &spec.contacts {
        match names
            .claim(&c.name, "contact")
            .and_then(|_| contact_from_spec(c))
        {
            Ok(k) => contacts.push(k),
            Err(e) => {
                out.push(e);
                broken.push(c.name.get_ref());
            }
        }
    }
    let refers_to_broken = |r: &Option<Spanned<String>>| {
        r.as_ref().is_some_and(|r| {
            let t = r.get_ref();
            let head = t.split('.').next().unwrap_or("");
            let tail = t.split('.').nth(1).unwrap_or("");
            broken.contains(&head) || (head == "road" && broken.contains(&tail))
        })
    };
    {
        let resolver = Resolver {
            bodies: &bodies,
            contacts: &contacts,
            ground_points: &spec.ground.points,
            nodes: &spec.nodes,
        };
        for e in &spec.elements {
            if let Err(err) = names.claim(&e.name, "element") {
                out.push(err);
                continue;
            }
            let terms_broken = e.terms.as_ref().is_some_and(|t| {
                t.get_ref().keys().any(|k| {
                    let mut parts = k.get_ref().split('.');
                    let head = parts.next().unwrap_or("");
                    let tail = parts.next().unwrap_or("");
                    broken.contains(&head) || (head == "road" && broken.contains(&tail))
                })
            });
            let skip = [&e.from, &e.to, &e.body, &e.left, &e.right]
                .into_iter()
                .any(refers_to_broken)
                || terms_broken;
            if skip {
                continue;
            }
            if let Err(err) = element_from_spec(e, &resolver, n_full) {
                out.push(err);
            }
        }
        for node in &spec.nodes {
            if let Err(err) = names.claim(&node.name, "node") {
                out.push(err);
            }
        }
        for j in &spec.joints {
            let skip = [&j.a, &j.b].into_iter().any(|r| {
                let head = r.get_ref().split('.').next().unwrap_or("");
                broken.contains(&head)
            });
            if skip {
                continue;
            }
            if let Some(err) = joint_problem(j, &resolver, &mut names) {
                out.push(err);
            }
        }
    }
    if out.is_empty() {
        if let Err(e) = assemble(spec) {
            out.push(e);
        }
    }
    out
}

/// A joint's own problems (its name, its points, its directions), without eliminating it.
fn joint_problem(
    j: &super::spec::JointSpec,
    res: &Resolver,
    names: &mut Names,
) -> Option<ModelError> {
    if let Err(e) = names.claim(&j.name, "joint") {
        return Some(e);
    }
    for r in [&j.a, &j.b] {
        match res.resolve(r) {
            Err(e) => return Some(e),
            Ok(Endpoint::Road { .. }) => {
                return Some(
                    ModelError::at(
                        span(r),
                        format!(
                            "joint `{}` cannot hold a road contact (its motion is an input)",
                            j.name.get_ref()
                        ),
                    )
                    .with_help("join bodies, or a body and ground"),
                )
            }
            Ok(_) => {}
        }
    }
    None
}

pub(super) fn assemble(spec: &VehicleSpec) -> Result<Model, ModelError> {
    // Before the first faer call of any analysis of this model (see the function).
    crate::par::faer_sequential_by_default();
    let gravity = match &spec.model.gravity {
        Some(g) if g.get_ref().0 <= 0.0 => {
            return Err(ModelError::at(span(g), "gravity must be positive")
                .with_help("leave it out for 9.80665 m/s²"))
        }
        Some(g) => g.get_ref().0,
        None => STANDARD_GRAVITY,
    };
    if spec.bodies.is_empty() {
        return Err(ModelError::at(Some(0..0), "the model has no bodies")
            .with_help("add at least one [[body]] table with name, mass and dofs"));
    }
    let mut names = Names {
        seen: HashMap::new(),
    };
    let mut bodies = Vec::new();
    let mut dofs = Vec::new();
    for b in &spec.bodies {
        names.claim(&b.name, "body")?;
        let body = body_from_spec(b, gravity, dofs.len())?;
        for d in &body.dofs {
            dofs.push(DofRef {
                body: bodies.len(),
                dof: *d,
                name: format!("{}.{}", body.name, d),
            });
        }
        bodies.push(body);
    }
    for p in spec.ground.points.keys() {
        check_identifier(p, "ground point")?;
    }
    let mut contacts = Vec::new();
    for c in &spec.contacts {
        names.claim(&c.name, "contact")?;
        contacts.push(contact_from_spec(c)?);
    }
    let n_full = dofs.len();
    let (dofs, eliminated, joined) = apply_joints(spec, &mut bodies, &contacts, dofs, &mut names)?;
    let n = dofs.len();
    let nc = contacts.len();
    let resolver = Resolver {
        bodies: &bodies,
        contacts: &contacts,
        ground_points: &spec.ground.points,
        nodes: &spec.nodes,
    };
    let mut elements = Vec::new();
    for e in &spec.elements {
        names.claim(&e.name, "element")?;
        elements.push(element_from_spec(e, &resolver, n)?);
    }
    for node in &spec.nodes {
        names.claim(&node.name, "node")?;
    }
    let elements = super::nodes::condense(spec, elements, &mut names)?;
    let mut elements = super::dynamic::expand_fits(spec, elements, &mut names)?;

    // Static equilibrium under gravity (Newton on the element laws); K and C are the
    // linearisation about it.
    let fg = super::statics::gravity_of(&bodies, gravity, n);
    // Kept with its reason when there is none: the studies that need it refuse with that.
    let equilibrium = super::statics::solve(&elements, &fg);
    if let Ok(eq) = &equilibrium {
        for (k, e) in elements.iter_mut().enumerate() {
            let (ks, cs) = e.law.linearized(eq.element_deflection[k]);
            e.stiffness = ks;
            e.damping = cs;
            e.static_deflection = eq.element_deflection[k];
            e.static_force = eq.element_force[k];
        }
    }

    // M, K, C and the road-input matrices: dense for a small model (the dense kernels' input,
    // as before), sparse from each element's non-zero entries for a large one (O(non-zeros),
    // densified only when a dense consumer asks: `ModelMatrix`).
    let [mass, damping, stiffness, road_stiffness, road_damping] =
        if n >= super::SPARSE_ASSEMBLY_MIN_DOFS {
            let m = sparse_matrices(&bodies, &elements, n, nc);
            for (mname, a) in ["M", "C", "K", "Ku", "Cu"].iter().zip(&m) {
                if let Some((i, j, _)) = a.iter().find(|(_, _, v)| !v.is_finite()) {
                    return Err(non_finite(mname, i, j));
                }
            }
            m.map(ModelMatrix::from_sparse)
        } else {
            let m = dense_matrices(&bodies, &elements, n_full, n, nc);
            for (mname, a) in ["M", "C", "K", "Ku", "Cu"].iter().zip(&m) {
                // Values too large to compute with (a 1e308 kg mass, a point 1e308 m away)
                // overflow to infinity or NaN in the products: refuse the model instead of
                // computing with them.
                if let Some((i, j)) = (0..a.nrows())
                    .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
                    .find(|&(i, j)| !a[(i, j)].is_finite())
                {
                    return Err(non_finite(mname, i, j));
                }
                if mname.starts_with('K') && mname.len() > 1 || *mname == "Cu" {
                    continue;
                }
                for i in 0..n {
                    for j in 0..i {
                        let (x, y) = (a[(i, j)], a[(j, i)]);
                        assert!(
                            (x - y).abs() <= 1e-12 * (x.abs() + y.abs()),
                            "{mname} is not symmetric at ({i},{j}): assembly bug"
                        );
                    }
                }
            }
            m.map(ModelMatrix::from_dense)
        };

    // A body that no element touches.
    for (bi, b) in bodies.iter().enumerate() {
        let touched = joined.contains(&bi)
            || elements.iter().any(|e| {
                [&e.from, &e.to]
                    .iter()
                    .any(|p| matches!(p, Endpoint::Body { body, .. } if *body == bi))
                    || b.dof_map
                        .iter()
                        .flatten()
                        .any(|&(j, _)| e.dof_gradient[j] != 0.0)
            });
        if !touched && !spec.model.allow_rigid_body_modes {
            return Err(ModelError::at(
                span(&spec.bodies[bi].name),
                format!("body `{}` is not connected to anything", b.name),
            )
            .with_help("connect it with an element (from/to = its name or one of its points), or remove it"));
        }
    }

    // A Maxwell element's force is its spring's, k·s with s the internal state (the `s` row of
    // its channel's form).
    let channels = build_channels(&bodies, &elements, n, nc);
    let model = Model {
        name: spec.model.name.clone().unwrap_or_default(),
        description: spec.model.description.clone().unwrap_or_default(),
        source: spec.model.source.clone(),
        gravity,
        allow_rigid_body_modes: spec.model.allow_rigid_body_modes,
        bodies,
        contacts,
        elements,
        dofs,
        eliminated,
        warnings: Vec::new(),
        mass,
        damping,
        stiffness,
        road_stiffness,
        road_damping,
        channels,
        equilibrium,
        spec: std::sync::Arc::new(spec.clone()),
    };

    let mut model = model;
    if !spec.model.allow_rigid_body_modes {
        model.warnings = check_rigid_body_modes(&model, spec)?;
    }
    model.warnings.extend(model_warnings(&model));
    Ok(model)
}

fn non_finite(mname: &str, i: usize, j: usize) -> ModelError {
    ModelError::at(
        None,
        format!(
            "the assembled {mname} matrix has a non-finite entry at ({}, {}): a mass, inertia, stiffness, damping or position in the model is too large to compute with",
            i + 1,
            j + 1
        ),
    )
    .with_help("check the units and magnitudes of the values (e.g. 1e308, or a position in mm written as m)")
}

/// M, C, K, Kᵤ, Cᵤ assembled dense (`n_full` DOFs before the joints, `n` after).
///
/// Mass: per body, translations m·I at the CG, rotations the inertia tensor (in the full DOFs,
/// then reduced by the joints: Tᵀ M T), plus the inerters' b·g·gᵀ.
pub(crate) fn dense_matrices(
    bodies: &[Body],
    elements: &[Element],
    n_full: usize,
    n: usize,
    nc: usize,
) -> [Mat<f64>; 5] {
    let mut mass = Mat::<f64>::zeros(n_full, n_full);
    for b in bodies {
        for (i, di) in b.dofs.iter().enumerate() {
            for (j, dj) in b.dofs.iter().enumerate() {
                mass[(b.first_dof + i, b.first_dof + j)] = body_mass_entry(b, *di, *dj);
            }
        }
    }
    if n != n_full {
        let mut t = Mat::<f64>::zeros(n_full, n);
        for b in bodies {
            for (k, row) in b.dof_map.iter().enumerate() {
                for &(j, c) in row {
                    t[(b.first_dof + k, j)] = c;
                }
            }
        }
        mass = t.transpose() * &mass * &t;
        // Exact symmetry (the products round differently above and below the diagonal).
        for i in 0..n {
            for j in 0..i {
                let v = 0.5 * (mass[(i, j)] + mass[(j, i)]);
                mass[(i, j)] = v;
                mass[(j, i)] = v;
            }
        }
    }
    for e in elements.iter().filter(|e| e.inertance != 0.0) {
        let g = &e.dof_gradient;
        for i in 0..n {
            for j in 0..n {
                mass[(i, j)] += e.inertance * g[i] * g[j];
            }
        }
    }
    let ElementMatrices {
        stiffness,
        damping,
        road_stiffness,
        road_damping,
    } = element_matrices(elements.iter().map(|e| (e, e.stiffness, e.damping)), n, nc);
    [mass, damping, stiffness, road_stiffness, road_damping]
}

/// Entry `(di, dj)` of a body's mass block: m on the translations' diagonal, the inertia tensor
/// on the rotations.
fn body_mass_entry(b: &Body, di: Dof, dj: Dof) -> f64 {
    match (di.is_rotation(), dj.is_rotation()) {
        (false, false) if di == dj => b.mass,
        (true, true) => b.inertia[di.index() - 3][dj.index() - 3],
        _ => 0.0,
    }
}

/// M, C, K, Kᵤ, Cᵤ assembled sparse from the bodies' mass blocks (reduced by the joints through
/// each DOF's `dof_map`) and each element's non-zero gradient entries: O(non-zeros), where the
/// dense assembly allocates and scans `n × n`. The symmetric matrices are summed on the lower
/// triangle and mirrored (exactly symmetric). Equal to [`dense_matrices`] to rounding (test).
pub(crate) fn sparse_matrices(
    bodies: &[Body],
    elements: &[Element],
    n: usize,
    nc: usize,
) -> [Csc; 5] {
    let mut lower = Vec::new();
    for b in bodies {
        for (i, di) in b.dofs.iter().enumerate() {
            for (j, dj) in b.dofs.iter().enumerate() {
                let v = body_mass_entry(b, *di, *dj);
                if v == 0.0 {
                    continue;
                }
                for &(a, ca) in &b.dof_map[i] {
                    for &(c, cc) in &b.dof_map[j] {
                        if a >= c {
                            lower.push((a, c, ca * v * cc));
                        }
                    }
                }
            }
        }
    }
    for e in elements.iter().filter(|e| e.inertance != 0.0) {
        let g = sparse_gradient(&e.dof_gradient);
        for &(i, gi) in &g {
            for &(j, gj) in &g {
                if i >= j {
                    lower.push((i, j, e.inertance * gi * gj));
                }
            }
        }
    }
    let mass = Csc::symmetric_from_lower(n, lower);
    let [stiffness, damping, road_stiffness, road_damping] =
        sparse_element_matrices(elements.iter().map(|e| (e, e.stiffness, e.damping)), n, nc);
    [mass, damping, stiffness, road_stiffness, road_damping]
}

/// An element gradient's non-zero entries `(index, value)`.
pub(crate) fn sparse_gradient(g: &[f64]) -> Vec<(usize, f64)> {
    g.iter()
        .enumerate()
        .filter(|(_, x)| **x != 0.0)
        .map(|(i, x)| (i, *x))
        .collect()
}

/// [`element_matrices`] sparse: `[K, C, Kᵤ, Cᵤ]` from each element's non-zero gradient entries
/// (K and C summed on the lower triangle and mirrored).
pub(crate) fn sparse_element_matrices<'a>(
    elements: impl IntoIterator<Item = (&'a Element, f64, f64)>,
    n: usize,
    nc: usize,
) -> [Csc; 4] {
    let (mut k_low, mut c_low, mut ku, mut cu) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (e, k, c) in elements {
        let g = sparse_gradient(&e.dof_gradient);
        let h = sparse_gradient(&e.road_gradient);
        for &(i, gi) in &g {
            for &(j, gj) in &g {
                if i >= j {
                    if k != 0.0 {
                        k_low.push((i, j, k * gi * gj));
                    }
                    if c != 0.0 {
                        c_low.push((i, j, c * gi * gj));
                    }
                }
            }
            for &(j, hj) in h.iter().filter(|(j, _)| *j < nc) {
                if k != 0.0 {
                    ku.push((i, j, -(k * gi * hj)));
                }
                if c != 0.0 {
                    cu.push((i, j, -(c * gi * hj)));
                }
            }
        }
    }
    [
        Csc::symmetric_from_lower(n, k_low),
        Csc::symmetric_from_lower(n, c_low),
        Csc::from_triplets(n, nc, ku),
        Csc::from_triplets(n, nc, cu),
    ]
}

/// The joints: each direction a constraint row in the full DOFs, eliminated master–slave. Sets
/// every body's `dof_map`; returns the remaining DOFs, the eliminated ones with their joint, and
/// the bodies a joint holds.
#[allow(clippy::type_complexity)]
fn apply_joints(
    spec: &VehicleSpec,
    bodies: &mut [Body],
    contacts: &[Contact],
    dofs: Vec<DofRef>,
    names: &mut Names,
) -> Result<(Vec<DofRef>, Vec<(String, String)>, Vec<usize>), ModelError> {
    if spec.joints.is_empty() {
        return Ok((dofs, Vec::new(), Vec::new()));
    }
    let n_full = dofs.len();
    let mut constraints = Vec::new();
    let mut joined = Vec::new();
    {
        let res = Resolver {
            bodies,
            contacts,
            ground_points: &spec.ground.points,
            nodes: &spec.nodes,
        };
        for (ji, j) in spec.joints.iter().enumerate() {
            names.claim(&j.name, "joint")?;
            let jname = j.name.get_ref();
            if j.a.get_ref() == j.b.get_ref() {
                return Err(ModelError::at(
                    span(&j.b),
                    format!("joint `{jname}` joins `{}` to itself", j.b.get_ref()),
                )
                .with_help("a joint needs two different points"));
            }
            let mut ends = Vec::new();
            for r in [&j.a, &j.b] {
                match res.resolve(r)? {
                    Endpoint::Road { .. } => {
                        return Err(ModelError::at(
                            span(r),
                            format!(
                            "joint `{jname}` cannot hold a road contact (its motion is an input)"
                        ),
                        )
                        .with_help("join bodies, or a body and ground"))
                    }
                    Endpoint::Ground => ends.push(None),
                    Endpoint::Body { body, position } => {
                        joined.push(body);
                        ends.push(Some((body, position)));
                    }
                }
            }
            if ends.iter().all(|e| e.is_none()) {
                return Err(ModelError::at(
                    span(&j.a),
                    format!("joint `{jname}` joins ground to ground"),
                )
                .with_help("one end must be a body or a point of one"));
            }
            let dirs = j.directions.get_ref();
            if dirs.is_empty() {
                return Err(ModelError::at(
                    span(&j.directions),
                    format!("joint `{jname}` shares no direction"),
                )
                .with_help("list the shared motions, e.g. directions = [\"x\", \"z\"] (rotations not listed stay free)"));
            }
            for (k, d) in dirs.iter().enumerate() {
                if dirs[..k].iter().any(|o| o.get_ref() == d.get_ref()) {
                    return Err(ModelError::at(
                        span(d),
                        format!(
                            "direction `{}` is listed twice for joint `{jname}`",
                            d.get_ref()
                        ),
                    )
                    .with_help("list each direction once"));
                }
                let dof = *d.get_ref();
                let mut unit = [0.0; 3];
                unit[dof.index() % 3] = 1.0;
                let mut row = vec![0.0; n_full];
                for (end, sign) in ends.iter().zip([1.0, -1.0]) {
                    let Some((body, position)) = end else {
                        continue;
                    };
                    let g = if dof.is_rotation() {
                        rotation_gradient(&bodies[*body], unit, n_full)
                    } else {
                        point_gradient(&bodies[*body], *position, unit, n_full)
                    };
                    for (r, x) in row.iter_mut().zip(g) {
                        *r += sign * x;
                    }
                }
                let prefer = ends[1]
                    .or(ends[0])
                    .map(|(b, _)| {
                        let b = &bodies[b];
                        (b.first_dof..b.first_dof + b.dofs.len()).collect()
                    })
                    .unwrap_or_default();
                constraints.push(super::joints::Constraint {
                    row,
                    joint: ji,
                    prefer,
                    span: d.span(),
                    direction: dof.name(),
                });
            }
        }
    }
    let red = super::joints::reduce(n_full, &constraints).map_err(|p| match p {
        super::joints::JointProblem::Inert { constraint } => {
            let c = &constraints[constraint];
            let jname = spec.joints[c.joint].name.get_ref();
            ModelError::at(
                Some(c.span.clone()),
                format!(
                    "joint `{jname}` has no effect in {}: neither end can move that way",
                    c.direction
                ),
            )
            .with_help("remove the direction, or give the bodies the DOF it constrains")
        }
    })?;
    if red.masters.is_empty() {
        return Err(ModelError::at(
            span(&spec.joints[0].name),
            "the joints leave the model no degree of freedom",
        )
        .with_help("a joint to ground removes the DOFs it fixes; free some directions"));
    }
    for b in bodies.iter_mut() {
        b.dof_map = (0..b.dofs.len())
            .map(|k| red.map[b.first_dof + k].clone())
            .collect();
    }
    let eliminated = red
        .slaves
        .iter()
        .map(|&(f, j)| (dofs[f].name.clone(), spec.joints[j].name.get_ref().clone()))
        .collect();
    let kept = red.masters.iter().map(|&f| dofs[f].clone()).collect();
    Ok((kept, eliminated, joined))
}

/// Error if K is singular: some combination of DOFs has no stiffness path to ground. Returns
/// the warnings about conditioning otherwise.
///
/// Singularity is judged on the Jacobi-scaled stiffness `K̃ = D K D`, `D = diag(K)^-½`, whose
/// eigenvalues lie in `[0, n]` whatever the units, against the **rounding level of K̃ itself**:
/// an eigenpair `(λ, φ)` is a mechanism when `λ` is within what assembling and decomposing `K̃`
/// can get wrong, `64·n·ε·(‖|K̃|ₑ·|φ|‖ + λ_max)`, with `|K̃|ₑ = Σₑ |kₑ|·|D gₑ|·|D gₑ|ᵀ` the
/// element terms in absolute value (what cancels in a mechanism). A stiff model — a 1e16 N/m
/// hitch over 3e5 N/m suspensions, λ ≈ 1e-11 — is well above that and is a model, with a
/// conditioning warning naming the elements; a fixed threshold (1e-9) called it a mechanism.
fn check_rigid_body_modes(model: &Model, spec: &VehicleSpec) -> Result<Vec<String>, ModelError> {
    if !model.stiffness.is_dense() && sparse_stiffness_is_definite(model) {
        return Ok(Vec::new());
    }
    let k = &model.stiffness;
    let n = k.nrows();
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let kii = k[(i, i)];
            if kii > 0.0 {
                1.0 / kii.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    let scaled = Mat::<f64>::from_fn(n, n, |i, j| d[i] * k[(i, j)] * d[j]);
    let mut abs_terms = Mat::<f64>::zeros(n, n);
    for e in &model.elements {
        let g: Vec<f64> = e
            .dof_gradient
            .iter()
            .zip(&d)
            .map(|(g, d)| (g * d).abs())
            .collect();
        let ke = e.stiffness.abs();
        for i in 0..n {
            if g[i] == 0.0 {
                continue;
            }
            for j in 0..n {
                abs_terms[(i, j)] += ke * g[i] * g[j];
            }
        }
    }
    // The usual case in one Cholesky (n³/3) instead of the eigen-decomposition (about 30× the
    // work: seconds at 2,000 DOFs), which only runs to name a mechanism's DOFs or to warn: if
    // K̃ − τ·I is positive definite, every eigenvalue exceeds τ. With τ at least the largest
    // rounding bound below (‖|K̃|ₑ‖_F bounds ‖|K̃|ₑ·|φ|‖; Gershgorin's largest absolute row sum
    // G bounds λ_max) and at least 1e-8·G (the spread warning's threshold), neither can apply.
    let frobenius = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| abs_terms[(i, j)].powi(2))
        .sum::<f64>()
        .sqrt();
    let gershgorin = (0..n)
        .map(|i| (0..n).map(|j| scaled[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let rounding = 64.0 * n as f64 * f64::EPSILON * (frobenius + gershgorin);
    let tau = rounding.max(1e-8 * gershgorin);
    if crate::linalg::sparse::shifted_is_positive_definite(&scaled, tau) {
        return Ok(Vec::new());
    }
    let modes = undamped(&Mat::<f64>::identity(n, n), &scaled).map_err(|e| {
        ModelError::at(
            None,
            format!("modal analysis failed while checking the model: {e}"),
        )
    })?;
    let lambda_max = modes.omega2.iter().fold(0.0f64, |m, x| m.max(*x));
    let mut warnings = Vec::new();
    for (m, lambda) in modes.omega2.iter().enumerate() {
        let bound = {
            let r: f64 = (0..n)
                .map(|i| {
                    let s: f64 = (0..n)
                        .map(|j| abs_terms[(i, j)] * modes.shapes[(j, m)].abs())
                        .sum();
                    s * s
                })
                .sum::<f64>()
                .sqrt();
            64.0 * n as f64 * f64::EPSILON * (r + lambda_max)
        };
        if *lambda > bound {
            if *lambda < 1e-8 * lambda_max && warnings.is_empty() {
                warnings.push(stiffness_spread_warning(model, *lambda / lambda_max));
            }
            continue;
        }
        // The null vector in model coordinates, and each DOF's share of its kinetic energy.
        let phi: Vec<f64> = (0..n).map(|i| d[i] * modes.shapes[(i, m)]).collect();
        let mphi: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| model.mass[(i, j)] * phi[j]).sum())
            .collect();
        let total: f64 = phi.iter().zip(&mphi).map(|(a, b)| a * b).sum();
        let energy: Vec<f64> = phi
            .iter()
            .zip(&mphi)
            .map(|(a, b)| if total > 0.0 { a * b / total } else { 0.0 })
            .collect();
        let mut involved: Vec<(usize, f64)> = energy
            .iter()
            .enumerate()
            .filter(|(_, e)| **e > 0.05)
            .map(|(i, e)| (i, *e))
            .collect();
        involved.sort_by(|a, b| b.1.total_cmp(&a.1));
        let dof_list: Vec<String> = involved
            .iter()
            .map(|(i, _)| format!("`{}`", model.dofs[*i].name))
            .collect();
        let first = &model.dofs[involved.first().map_or(0, |x| x.0)];
        let body_spec = &spec.bodies[first.body];
        let at = body_spec
            .dofs
            .get_ref()
            .iter()
            .find(|d| *d.get_ref() == first.dof)
            .map(|d| d.span())
            .unwrap_or(body_spec.dofs.span());
        return Err(ModelError::at(
            Some(at),
            format!(
                "DOF {} has no stiffness path to ground (a rigid-body mode at 0 Hz)",
                dof_list.join(" + ")
            ),
        )
        .with_help("add a spring or tire that resists this motion, remove the DOF, or set allow_rigid_body_modes = true under [model]"));
    }
    Ok(warnings)
}

/// The usual case of [`check_rigid_body_modes`] on a sparse-assembled model, in O(non-zeros):
/// the same scaled `K̃`, `|K̃|ₑ`, rounding bound and shift `τ`, and faer's sparse Cholesky of
/// `K̃ − τ·I`. `false` sends the model to the dense check (which names the mechanism or warns).
fn sparse_stiffness_is_definite(model: &Model) -> bool {
    let k = model.stiffness_sparse();
    let n = k.nrows();
    let d: Vec<f64> = k
        .diagonal()
        .into_iter()
        .map(|kii| if kii > 0.0 { 1.0 / kii.sqrt() } else { 1.0 })
        .collect();
    let mut lower = Vec::new();
    for e in &model.elements {
        let g: Vec<(usize, f64)> = sparse_gradient(&e.dof_gradient)
            .into_iter()
            .map(|(i, g)| (i, (g * d[i]).abs()))
            .collect();
        let ke = e.stiffness.abs();
        for &(i, gi) in &g {
            for &(j, gj) in &g {
                if i >= j {
                    lower.push((i, j, ke * gi * gj));
                }
            }
        }
    }
    let abs_terms = Csc::symmetric_from_lower(n, lower);
    let frobenius = abs_terms.values().iter().map(|v| v * v).sum::<f64>().sqrt();
    // K̃ is symmetric: its absolute row sums are its column sums.
    let gershgorin = (0..n)
        .map(|j| k.col(j).map(|(i, v)| (d[i] * v * d[j]).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let rounding = 64.0 * n as f64 * f64::EPSILON * (frobenius + gershgorin);
    let tau = rounding.max(1e-8 * gershgorin);
    let mut shifted: Vec<(usize, usize, f64)> = k
        .iter()
        .filter(|&(i, j, _)| i >= j)
        .map(|(i, j, v)| (i, j, d[i] * v * d[j]))
        .collect();
    shifted.extend((0..n).map(|i| (i, i, -tau)));
    crate::linalg::sparse::SparseLlt::new(n, &shifted).is_some()
}

/// The stiffness spread of a stiff model, with the stiffest and softest elements named.
fn stiffness_spread_warning(model: &Model, ratio: f64) -> String {
    let rated: Vec<(&str, f64, &str)> = model
        .elements
        .iter()
        .filter(|e| e.stiffness > 0.0)
        .map(|e| {
            (
                e.name.as_str(),
                e.stiffness,
                if e.angular { "N·m/rad" } else { "N/m" },
            )
        })
        .collect();
    let stiff = rated.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    let soft = rated.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let names = match (stiff, soft) {
        (Some(a), Some(b)) => format!(
            ": `{}` ({:e} {}) against `{}` ({:e} {})",
            a.0, a.1, a.2, b.0, b.1, b.2
        ),
        _ => String::new(),
    };
    format!(
        "ill-conditioned stiffness: the smallest eigenvalue of the diagonally scaled K is {ratio:.1e} of the largest{names}; about {:.0} of 16 digits are left in the softest motions. A stiff element standing in for a rigid link is better written as a [[joint]] (exact)",
        (16.0 + ratio.log10()).max(0.0)
    )
}

/// Warnings that do not stop a model: masses over a wide range (a helper body of a gram under a
/// trailer of tonnes) and implausible static deflections (a trailer sagging metres).
fn model_warnings(model: &Model) -> Vec<String> {
    let mut out = Vec::new();
    let heavy = model.bodies.iter().max_by(|a, b| a.mass.total_cmp(&b.mass));
    let light = model.bodies.iter().min_by(|a, b| a.mass.total_cmp(&b.mass));
    if let (Some(h), Some(l)) = (heavy, light) {
        if h.mass > 1e6 * l.mass {
            out.push(format!(
                "ill-conditioned masses: body `{}` ({:e} kg) is {:.0e} times body `{}` ({:e} kg); a helper body for a massless link is better written as a [[joint]] or a series element",
                h.name,
                h.mass,
                h.mass / l.mass,
                l.name,
                l.mass
            ));
        }
    }
    if let Ok(eq) = &model.equilibrium {
        for b in &model.bodies {
            for (k, dof) in b.dofs.iter().enumerate() {
                let v: f64 = b.dof_map[k]
                    .iter()
                    .map(|&(j, t)| t * eq.displacement[j])
                    .sum();
                let (limit, unit) = if dof.is_rotation() {
                    (0.3, "rad")
                } else {
                    (0.5, "m")
                };
                if v.abs() > limit {
                    out.push(format!(
                        "implausible static deflection: `{}.{dof}` moves {v:.3} {unit} under gravity (more than {limit} {unit}); check the stiffness values and their units",
                        b.name
                    ));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod sparse_assembly_tests {
    use super::{dense_matrices, sparse_matrices};
    use crate::model::{presets, Model};

    /// The sparse assembly equals the dense one to 1e-12 (relative to each matrix's largest
    /// entry) on M, C, K, Kᵤ and Cᵤ of `model`.
    fn sparse_equals_dense(model: &Model) {
        let (n, nc) = (model.n_dofs(), model.contacts.len());
        let n_full: usize = model.bodies.iter().map(|b| b.dofs.len()).sum();
        let dense = dense_matrices(&model.bodies, &model.elements, n_full, n, nc);
        let sparse = sparse_matrices(&model.bodies, &model.elements, n, nc);
        let stored = [
            &model.mass,
            &model.damping,
            &model.stiffness,
            &model.road_stiffness,
            &model.road_damping,
        ];
        for (k, name) in ["M", "C", "K", "Ku", "Cu"].iter().enumerate() {
            let (d, s) = (&dense[k], &sparse[k]);
            assert_eq!((d.nrows(), d.ncols()), (s.nrows(), s.ncols()), "{name}");
            let scale = (0..d.nrows())
                .flat_map(|i| (0..d.ncols()).map(move |j| (i, j)))
                .map(|(i, j)| d[(i, j)].abs())
                .fold(0.0, f64::max);
            for i in 0..d.nrows() {
                for j in 0..d.ncols() {
                    let tol = 1e-12 * scale;
                    assert!(
                        (d[(i, j)] - s.get(i, j)).abs() <= tol,
                        "{} {name}({i},{j}): dense {} sparse {}",
                        model.name(),
                        d[(i, j)],
                        s.get(i, j)
                    );
                    // What the model holds (dense or sparse, by its size) is the same matrix.
                    assert!(
                        (d[(i, j)] - stored[k].sparse().get(i, j)).abs() <= tol,
                        "{} stored {name}({i},{j})",
                        model.name()
                    );
                }
            }
        }
    }

    #[test]
    fn sparse_assembly_equals_dense_on_presets_examples_and_a_chain() {
        for name in presets::names() {
            sparse_equals_dense(&presets::load(name).unwrap().unwrap());
        }
        // Joints (Tᵀ M T), inerters (b·g·gᵀ in M), nodes, Maxwell and dynamic fits, ARBs.
        for src in [
            include_str!("../../../../examples/semitrailer.toml"),
            include_str!("../../../../examples/quarter-car-inerter.toml"),
            include_str!("../../../../examples/truck-cab-seat.toml"),
            include_str!("../../../../examples/seat-cushion-node.toml"),
            include_str!("../../../../examples/quarter-car-maxwell.toml"),
            include_str!("../../../../examples/full-car-7dof-arb.toml"),
            include_str!("../../../../examples/engine-mount-dynamic.toml"),
        ] {
            sparse_equals_dense(&Model::from_toml(src).unwrap());
        }
        let chain = crate::model::builder::test_chain(150, 300.0);
        assert!(
            !chain.stiffness.is_dense(),
            "a 150-DOF chain is assembled sparse"
        );
        sparse_equals_dense(&chain);
    }

    /// A large chain assembled sparse holds the closed-form matrices: M = diag(mᵢ); K, C
    /// tridiagonal with `Kᵢᵢ = kᵢ + kᵢ₊₁`, `Kᵢ,ᵢ₋₁ = −kᵢ` (k₀ the tyre); Kᵤ = k₀·e₀ (the tyre
    /// carries the road); nothing dense was made by assembly and its checks.
    #[test]
    fn large_chain_is_assembled_sparse_with_the_closed_form_matrices() {
        let n = 300;
        let m = crate::model::builder::test_chain(n, 300.0);
        let k = |i: usize| {
            if i == 0 {
                2e5
            } else if i < n {
                1e5 * (1.0 + 0.1 * ((i * 5) % 13) as f64 / 13.0)
            } else {
                0.0
            }
        };
        let c = |i: usize| {
            if i == 0 || i >= n {
                0.0
            } else {
                300.0 * (1.0 + 0.5 * ((i * 3) % 7) as f64 / 7.0)
            }
        };
        let (ks, cs, ms) = (m.stiffness_sparse(), m.damping_sparse(), m.mass_sparse());
        assert_eq!(ks.nnz(), 3 * n - 2);
        assert_eq!(ms.nnz(), n);
        for i in 0..n {
            let mi = 50.0 * (1.0 + 0.1 * ((i * 7) % 11) as f64 / 11.0);
            assert!((ms.get(i, i) - mi).abs() <= 1e-12 * mi);
            let kii = k(i) + k(i + 1);
            assert!((ks.get(i, i) - kii).abs() <= 1e-12 * kii, "K({i},{i})");
            let cii = c(i) + c(i + 1);
            assert!((cs.get(i, i) - cii).abs() <= 1e-12 * cii, "C({i},{i})");
            if i > 0 {
                for (a, v) in [(ks, -k(i)), (cs, -c(i))] {
                    assert!((a.get(i, i - 1) - v).abs() <= 1e-12 * v.abs());
                    assert!((a.get(i - 1, i) - v).abs() <= 1e-12 * v.abs());
                }
            }
        }
        let ku = m.road_stiffness_sparse();
        assert_eq!((ku.nrows(), ku.ncols(), ku.nnz()), (n, 1, 1));
        assert!((ku.get(0, 0) - 2e5).abs() <= 1e-9);
        assert_eq!(m.road_damping_sparse().nnz(), 0);
        for a in [&m.mass, &m.damping, &m.stiffness, &m.road_stiffness] {
            assert!(!a.is_dense(), "assembly densified a matrix");
        }
        // On demand, the dense form is the same matrix.
        assert_eq!(m.stiffness()[(5, 4)], ks.get(5, 4));
    }

    /// The sparse rigid-body check of a large model still finds a mechanism (a chain without
    /// its tyre floats) and names its DOFs through the dense path.
    #[test]
    fn large_free_chain_is_refused_as_a_mechanism() {
        let mut spec = crate::model::builder::test_chain(100, 300.0).spec().clone();
        spec.elements.retain(|e| e.name.get_ref() != "tire");
        let err = Model::from_spec(&spec).unwrap_err();
        assert!(
            err.message.contains("no stiffness path to ground"),
            "{}",
            err.message
        );
    }
}
