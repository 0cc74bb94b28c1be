//! The kinematics of the elements that are not a force along an axis between two points:
//! torsional elements, inerters' checks, anti-roll bars and general couplings. Each gives the
//! gradient of its deflection with respect to the DOFs (and road inputs); K, C, M, channels,
//! statics and the time domain then treat it like any other element.

use std::ops::Range;

use toml::Spanned;

use super::assemble::Resolver;
use super::channels::{point_gradient, rotation_gradient};
use super::spec::ElementSpec;
use super::{Dof, ElementKind, Endpoint};
use crate::diagnostic::ModelError;
use crate::units::RateKind;

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

/// What a non-axial element's geometry resolves to.
pub(super) struct Kinematics {
    pub from: Endpoint,
    pub to: Endpoint,
    pub from_ref: String,
    pub to_ref: String,
    pub axis: [f64; 3],
    pub g: Vec<f64>,
    pub h: Vec<f64>,
    pub angular: bool,
}

/// Keys of an element table that belong to other kinds: refused with their place.
pub(super) fn refuse_foreign_keys(e: &ElementSpec) -> Result<(), ModelError> {
    let kind = *e.kind.get_ref();
    let name = e.name.get_ref();
    let nonlinear: [(&str, Option<Range<usize>>); 9] = [
        (
            "rebound_damping",
            e.rebound_damping.as_ref().map(|s| s.span()),
        ),
        ("preload", e.preload.as_ref().map(|s| s.span())),
        ("cubic", e.cubic.as_ref().map(|s| s.span())),
        ("spring_table", e.spring_table.as_ref().map(|s| s.span())),
        ("damper_table", e.damper_table.as_ref().map(|s| s.span())),
        ("interpolation", e.interpolation.as_ref().map(|s| s.span())),
        ("bump_stop", e.bump_stop.as_ref().map(|s| s.span())),
        ("rebound_stop", e.rebound_stop.as_ref().map(|s| s.span())),
        ("lift_off", e.lift_off.then(|| e.name.span())),
    ];
    type KeyOwners<'k> = (&'k str, Option<Range<usize>>, &'k [ElementKind]);
    let geometry: [KeyOwners; 9] = [
        (
            "dynamic_table",
            e.dynamic_table.as_ref().map(|s| s.span()),
            &[ElementKind::DynamicStiffness],
        ),
        (
            "fit",
            e.fit.as_ref().map(|s| s.span()),
            &[ElementKind::DynamicStiffness],
        ),
        (
            "from",
            e.from.as_ref().map(|s| s.span()),
            &[
                ElementKind::Spring,
                ElementKind::Damper,
                ElementKind::SpringDamper,
                ElementKind::Tire,
                ElementKind::Torsional,
                ElementKind::Inerter,
                ElementKind::Maxwell,
                ElementKind::DynamicStiffness,
            ],
        ),
        (
            "to",
            e.to.as_ref().map(|s| s.span()),
            &[
                ElementKind::Spring,
                ElementKind::Damper,
                ElementKind::SpringDamper,
                ElementKind::Tire,
                ElementKind::Torsional,
                ElementKind::Inerter,
                ElementKind::Maxwell,
                ElementKind::DynamicStiffness,
            ],
        ),
        (
            "body",
            e.body.as_ref().map(|s| s.span()),
            &[ElementKind::AntiRollBar],
        ),
        (
            "left",
            e.left.as_ref().map(|s| s.span()),
            &[ElementKind::AntiRollBar],
        ),
        (
            "right",
            e.right.as_ref().map(|s| s.span()),
            &[ElementKind::AntiRollBar],
        ),
        (
            "terms",
            e.terms.as_ref().map(|s| s.span()),
            &[ElementKind::Coupling],
        ),
        (
            "inertance",
            e.inertance.as_ref().map(|s| s.span()),
            &[ElementKind::Inerter],
        ),
    ];
    for (key, at, kinds) in geometry {
        if let Some(at) = at {
            if !kinds.contains(&kind) {
                let owners: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
                return Err(ModelError::at(
                    Some(at),
                    format!("{} has no `{key}` (element `{name}`)", kind.with_article()),
                )
                .with_help(format!("`{key}` belongs to: {}", owners.join(", "))));
            }
        }
    }
    if !kind.is_axial() {
        if let Some((key, at)) = nonlinear.into_iter().find_map(|(k, s)| s.map(|s| (k, s))) {
            return Err(ModelError::at(
                Some(at),
                format!(
                    "{} is linear: it takes no `{key}` (element `{name}`)",
                    kind.with_article()
                ),
            )
            .with_help(
                "give `stiffness` and/or `damping`; nonlinear laws are for spring, damper, spring-damper and tire",
            ));
        }
    }
    // Units of the wrong kind.
    let torsional_only = matches!(kind, ElementKind::Torsional | ElementKind::AntiRollBar);
    let rates = [
        (
            "stiffness",
            e.stiffness.as_ref().map(|s| (s.span(), s.get_ref().1)),
            "N/m",
            "N·m/rad",
        ),
        (
            "damping",
            e.damping.as_ref().map(|s| (s.span(), s.get_ref().1)),
            "N·s/m",
            "N·m·s/rad",
        ),
    ];
    for (key, rate, lin, rot) in rates {
        let Some((at, rk)) = rate else { continue };
        if (kind.is_axial() || matches!(kind, ElementKind::Maxwell | ElementKind::DynamicStiffness))
            && rk == RateKind::Torsional
        {
            return Err(ModelError::at(
                Some(at),
                format!(
                    "`{key}` of {} `{name}` is in {rot}, but its deflection is a length",
                    kind.name()
                ),
            )
            .with_help(format!(
                "give it in {lin}; for a twist use type = \"torsional\" or \"anti-roll-bar\""
            )));
        }
        if torsional_only && rk == RateKind::Translational {
            return Err(ModelError::at(
                Some(at),
                format!(
                    "`{key}` of {} `{name}` is in {lin}, but its deflection is a twist (rad)",
                    kind.name()
                ),
            )
            .with_help(format!(
                "give it in {rot}, e.g. \"25 kN·m/rad\"; the equivalent at the wheels of a bar is k/(y_left − y_right)² in N/m"
            )));
        }
        if kind == ElementKind::Inerter {
            return Err(ModelError::at(
                Some(at),
                format!("an inerter has no `{key}` (element `{name}`)"),
            )
            .with_help("put a spring or damper in parallel as its own element"));
        }
    }
    if let (Some(k), Some(c)) = (&e.stiffness, &e.damping) {
        let (a, b) = (k.get_ref().1, c.get_ref().1);
        let mixed = matches!(
            (a, b),
            (RateKind::Torsional, RateKind::Translational)
                | (RateKind::Translational, RateKind::Torsional)
        );
        if mixed {
            return Err(ModelError::at(
                span(c),
                format!("`stiffness` and `damping` of element `{name}` use different kinds of unit (one per length, one per radian)"),
            )
            .with_help("the deflection is one quantity: write both per metre or both per radian"));
        }
    }
    Ok(())
}

fn need<'a>(
    v: &'a Option<Spanned<String>>,
    key: &str,
    e: &ElementSpec,
    example: &str,
) -> Result<&'a Spanned<String>, ModelError> {
    v.as_ref().ok_or_else(|| {
        ModelError::at(
            span(&e.name),
            format!(
                "{} `{}` needs `{key}`",
                e.kind.get_ref().name(),
                e.name.get_ref()
            ),
        )
        .with_help(format!("add {key} = {example}"))
    })
}

/// `from` and `to` of an axial element, an inerter or a torsional element.
pub(super) fn ends(e: &ElementSpec) -> Result<(&Spanned<String>, &Spanned<String>), ModelError> {
    Ok((
        need(&e.from, "from", e, "\"BODY\" or \"BODY.POINT\"")?,
        need(&e.to, "to", e, "\"BODY\", \"BODY.POINT\" or \"ground\"")?,
    ))
}

fn body_end(
    res: &Resolver,
    r: &Spanned<String>,
    what: &str,
    name: &str,
) -> Result<(usize, [f64; 3]), ModelError> {
    match res.resolve(r)? {
        Endpoint::Body { body, position } => Ok((body, position)),
        _ => Err(ModelError::at(
            span(r),
            format!("the {what} of element `{name}` must be a body or a point of one"),
        )
        .with_help("write BODY or BODY.POINT")),
    }
}

/// A torsional element: twist `axis·(θ_from − θ_to)`, `axis` a rotation axis (default x: roll).
pub(super) fn torsional(
    e: &ElementSpec,
    res: &Resolver,
    n: usize,
    axis: [f64; 3],
) -> Result<Kinematics, ModelError> {
    let name = e.name.get_ref();
    let (f, t) = ends(e)?;
    let mut g = vec![0.0; n];
    let mut resolved = Vec::new();
    for (r, sign) in [(f, 1.0), (t, -1.0)] {
        let end = res.resolve(r)?;
        match &end {
            Endpoint::Ground => {}
            Endpoint::Body { body, .. } => {
                let rg = rotation_gradient(&res.bodies[*body], axis, n);
                for (gi, x) in g.iter_mut().zip(rg) {
                    *gi += sign * x;
                }
            }
            Endpoint::Road { .. } => {
                return Err(ModelError::at(
                    span(r),
                    format!("torsional element `{name}` cannot end on a road contact (the road has no rotation)"),
                )
                .with_help("connect two bodies, or a body and ground"))
            }
        }
        resolved.push(end);
    }
    let to = resolved.pop().unwrap_or(Endpoint::Ground);
    let from = resolved.pop().unwrap_or(Endpoint::Ground);
    Ok(Kinematics {
        from,
        to,
        from_ref: f.get_ref().clone(),
        to_ref: t.get_ref().clone(),
        axis,
        g,
        h: vec![0.0; res.contacts.len()],
        angular: true,
    })
}

/// An anti-roll bar: twist = body roll − (z_left − z_right)/(y_left − y_right).
pub(super) fn anti_roll_bar(
    e: &ElementSpec,
    res: &Resolver,
    n: usize,
) -> Result<Kinematics, ModelError> {
    let name = e.name.get_ref();
    let body_ref = need(&e.body, "body", e, "\"BODY\" (the one that rolls)")?;
    let left_ref = need(&e.left, "left", e, "\"LEFT_WHEEL\"")?;
    let right_ref = need(&e.right, "right", e, "\"RIGHT_WHEEL\"")?;
    let (bi, _) = body_end(res, body_ref, "body", name)?;
    let body = &res.bodies[bi];
    if !body.dofs.contains(&Dof::Roll) {
        return Err(ModelError::at(
            span(body_ref),
            format!(
                "anti-roll bar `{name}` is mounted on `{}`, which has no roll DOF",
                body.name
            ),
        )
        .with_help(format!(
            "add \"roll\" (and ixx) to the dofs of `{}`: the bar resists roll",
            body.name
        )));
    }
    let (li, lp) = body_end(res, left_ref, "left wheel", name)?;
    let (ri, rp) = body_end(res, right_ref, "right wheel", name)?;
    let track = lp[1] - rp[1];
    if track <= 0.0 {
        return Err(ModelError::at(
            span(right_ref),
            format!(
                "anti-roll bar `{name}`: the left end is at y = {} m and the right end at y = {} m; the left must be further left (larger y)",
                lp[1], rp[1]
            ),
        )
        .with_help("y is positive to the left (ISO 8855): swap `left` and `right`, or check the wheels' cg"));
    }
    let z = [0.0, 0.0, 1.0];
    let mut g = rotation_gradient(body, [1.0, 0.0, 0.0], n);
    let gl = point_gradient(&res.bodies[li], lp, z, n);
    let gr = point_gradient(&res.bodies[ri], rp, z, n);
    for ((gi, l), r) in g.iter_mut().zip(gl).zip(gr) {
        *gi -= (l - r) / track;
    }
    Ok(Kinematics {
        from: Endpoint::Body {
            body: bi,
            position: body.cg,
        },
        to: Endpoint::Body {
            body: li,
            position: lp,
        },
        from_ref: body_ref.get_ref().clone(),
        to_ref: format!("{} / {}", left_ref.get_ref(), right_ref.get_ref()),
        axis: [0.0; 3],
        g,
        h: vec![0.0; res.contacts.len()],
        angular: true,
    })
}

/// A coupling: deflection = Σ coefficient · motion over its terms.
pub(super) fn coupling(
    e: &ElementSpec,
    res: &Resolver,
    n: usize,
) -> Result<Kinematics, ModelError> {
    let name = e.name.get_ref();
    let Some(terms) = &e.terms else {
        return Err(ModelError::at(
            span(&e.name),
            format!("coupling `{name}` needs `terms`"),
        )
        .with_help("add terms = { \"cab.roll\" = 1.0, \"frame.roll\" = -1.0 } (DOFs, BODY.POINT.z, road.CONTACT)"));
    };
    if terms.get_ref().is_empty() {
        return Err(
            ModelError::at(span(terms), format!("coupling `{name}` has no terms"))
                .with_help("list at least one motion, e.g. terms = { \"cab.roll\" = 1.0 }"),
        );
    }
    let nc = res.contacts.len();
    let mut g = vec![0.0; n];
    let mut h = vec![0.0; nc];
    let mut all_rotations = true;
    let mut first_body = None;
    for (key, coef) in terms.get_ref() {
        let c = *coef.get_ref();
        if !c.is_finite() {
            return Err(ModelError::at(
                span(coef),
                format!(
                    "coefficient of `{}` in coupling `{name}` is not finite",
                    key.get_ref()
                ),
            )
            .with_help("give a finite number"));
        }
        let text = key.get_ref().as_str();
        let parts: Vec<&str> = text.split('.').collect();
        let bad = |why: String| {
            ModelError::at(
                span(key),
                format!("term `{text}` of coupling `{name}`: {why}"),
            )
            .with_help("terms are BODY.DOF (e.g. cab.roll), BODY.POINT.x|y|z or road.CONTACT")
        };
        if parts[0] == "road" {
            let [_, contact] = parts[..] else {
                return Err(bad("write road.CONTACT".into()));
            };
            let Some(j) = res.contacts.iter().position(|k| k.name == contact) else {
                return Err(bad(format!("no road contact `{contact}`")));
            };
            h[j] += c;
            all_rotations = false;
            continue;
        }
        let Some(bi) = res.bodies.iter().position(|b| b.name == parts[0]) else {
            return Err(bad(format!("no body `{}`", parts[0])));
        };
        let body = &res.bodies[bi];
        first_body.get_or_insert((bi, body.cg));
        let dir_of = |s: &str| match s {
            "x" => Some([1.0, 0.0, 0.0]),
            "y" => Some([0.0, 1.0, 0.0]),
            "z" => Some([0.0, 0.0, 1.0]),
            _ => None,
        };
        let tg = match parts[..] {
            [_, d] => {
                let Some(dof) = Dof::ALL.into_iter().find(|x| x.name() == d) else {
                    return Err(bad(format!(
                        "`{d}` is not a DOF (x, y, z, roll, pitch, yaw)"
                    )));
                };
                if !body.dofs.contains(&dof) {
                    return Err(bad(format!(
                        "body `{}` has no {dof} DOF (its DOFs: {})",
                        body.name,
                        body.dofs
                            .iter()
                            .map(|d| d.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
                all_rotations &= dof.is_rotation();
                let mut per = [0.0; 3];
                if dof.is_rotation() {
                    per[dof.index() - 3] = 1.0;
                    rotation_gradient(body, per, n)
                } else {
                    per[dof.index()] = 1.0;
                    point_gradient(body, body.cg, per, n)
                }
            }
            [_, p, d] => {
                let Some((_, pos)) = body.points.iter().find(|(pn, _)| pn == p) else {
                    return Err(bad(format!("body `{}` has no point `{p}`", body.name)));
                };
                let Some(dir) = dir_of(d) else {
                    return Err(bad(format!("a point moves along x, y or z, not `{d}`")));
                };
                all_rotations = false;
                point_gradient(body, *pos, dir, n)
            }
            _ => return Err(bad("too many parts".into())),
        };
        for (gi, x) in g.iter_mut().zip(tg) {
            *gi += c * x;
        }
    }
    let kinds = [
        e.stiffness.as_ref().map(|s| s.get_ref().1),
        e.damping.as_ref().map(|s| s.get_ref().1),
    ];
    let angular = if kinds.contains(&Some(RateKind::Torsional)) {
        true
    } else if kinds.contains(&Some(RateKind::Translational)) {
        false
    } else {
        all_rotations
    };
    let at = first_body.map_or(Endpoint::Ground, |(body, position)| Endpoint::Body {
        body,
        position,
    });
    Ok(Kinematics {
        from: at.clone(),
        to: at,
        from_ref: String::new(),
        to_ref: String::new(),
        axis: [0.0; 3],
        g,
        h,
        angular,
    })
}
