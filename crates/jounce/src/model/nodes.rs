//! Massless series nodes (`[[node]]`): two linear springs, dampers or spring-dampers in series
//! through a point without mass, condensed exactly into elements between the two outer ends.
//!
//! With the node's motion `u` along the common axis, element `i`'s compression is
//! `δᵢ = dᵢ + nᵢ·u` (`dᵢ = gᵢ·q + hᵢ·w` from its other end, `nᵢ = ±1`). The massless node
//! balances `n₁F₁ + n₂F₂ = 0`, so with `σ = −n₁/n₂` the pair carries `F = F₁ = σF₂` over the
//! outer deflection `D = δ₁ + σδ₂ = d₁ + σd₂` (u drops out), whose gradient is `g₁ + σg₂`, and
//! `D = F/Z₁ + F/Z₂`: the pair is one element of dynamic stiffness `Z = Z₁Z₂/(Z₁ + Z₂)`,
//! `Zᵢ = kᵢ + s·cᵢ`. Written as partial fractions (C = c₁ + c₂, K = k₁ + k₂, p = K/C):
//!
//! ```text
//! Z(s) = k₀ + c∞·s + k'·s/(s + p),   k₀ = k₁k₂/K,   c∞ = c₁c₂/C,
//! k' = (k₁c₂ + k₂c₁ − c₁c₂·p)/C − k₀,   c' = k'/p
//! ```
//!
//! i.e. a spring-damper (k₀, c∞) in parallel with a Maxwell element (k', c') — each left out
//! when zero: two springs give one spring, a spring and a damper one Maxwell element. Exact in
//! every domain (the same transfer function; the Maxwell state is the node's one first-order
//! state). Two dampers alone leave the node's position undetermined and are refused.

use std::ops::Range;

use toml::Spanned;

use super::assemble::Names;
use super::laws::ElementLaw;
use super::spec::{ElementKind, VehicleSpec};
use super::{Element, Endpoint, Series};
use crate::diagnostic::ModelError;

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

/// The model's elements with every `[[node]]` pair replaced by its equivalent elements (named
/// after the node; a second, Maxwell, part `NODE_maxwell`), in the place of the first of the
/// pair. Errors name the node and the elements.
pub(super) fn condense(
    spec: &VehicleSpec,
    mut elements: Vec<Element>,
    names: &mut Names,
) -> Result<Vec<Element>, ModelError> {
    let element_span = |name: &str| {
        spec.elements
            .iter()
            .find(|e| e.name.get_ref() == name)
            .map(|e| e.name.span())
    };
    for node in &spec.nodes {
        let nn = node.name.get_ref().as_str();
        let on: Vec<usize> = (0..elements.len())
            .filter(|&i| elements[i].from_ref == nn || elements[i].to_ref == nn)
            .collect();
        let listed = |v: &[usize]| {
            v.iter()
                .map(|&i| format!("`{}`", elements[i].name))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match on.len() {
            2 => {}
            0 => {
                return Err(ModelError::at(
                    span(&node.name),
                    format!("node `{nn}` is joined by no element"),
                )
                .with_help(format!(
                    "a massless node joins two springs or dampers in series: write from/to = \"{nn}\" in both, or remove the node"
                )))
            }
            1 => {
                return Err(ModelError::at(
                    span(&node.name),
                    format!(
                        "node `{nn}` is joined by one element only ({}): a massless node at the end of a single element has no defined motion",
                        listed(&on)
                    ),
                )
                .with_help(format!(
                    "connect a second element to `{nn}` (the series partner), or end the element on a body or ground"
                )))
            }
            _ => {
                return Err(ModelError::at(
                    span(&node.name),
                    format!(
                        "node `{nn}` joins {} elements ({}); a massless node joins exactly two, in series",
                        on.len(),
                        listed(&on)
                    ),
                )
                .with_help("give the junction a mass as a [[body]], or combine the parallel elements into one"))
            }
        }
        let (i1, i2) = (on[0], on[1]);
        for &i in &on {
            let e = &elements[i];
            let linear_kind = matches!(
                e.kind,
                ElementKind::Spring | ElementKind::Damper | ElementKind::SpringDamper
            );
            if !linear_kind || !e.law.is_linear() || e.law.preload != 0.0 || e.inertance != 0.0 {
                return Err(ModelError::at(
                    element_span(&e.name),
                    format!(
                        "element `{}` ends on the massless node `{nn}` but is not a linear spring, damper or spring-damper without preload",
                        e.name
                    ),
                )
                .with_help("a node's series pair is condensed exactly only for linear elements: remove the table, cubic term, stops, lift-off or preload, or give the node a mass as a [[body]]"));
            }
        }
        let (e1, e2) = (&elements[i1], &elements[i2]);
        // Coefficient of the node's motion (along e1's axis) in each compression.
        let a = e1.axis;
        let coef = |e: &Element| -> f64 {
            let dot = e.axis[0] * a[0] + e.axis[1] * a[1] + e.axis[2] * a[2];
            let end = if e.from_ref == nn { 1.0 } else { -1.0 };
            end * dot
        };
        let (n1, n2) = (coef(e1), coef(e2));
        if (n2.abs() - 1.0).abs() > 1e-9 {
            return Err(ModelError::at(
                element_span(&e2.name),
                format!(
                    "elements `{}` and `{}` in series through node `{nn}` act along different axes; a massless node carries force along one line",
                    e1.name, e2.name
                ),
            )
            .with_help("give both the same `axis`, or give the node a mass as a [[body]] with the DOFs it moves in"));
        }
        let (k1, c1, k2, c2) = (e1.stiffness, e1.damping, e2.stiffness, e2.damping);
        let (kk, cc) = (k1 + k2, c1 + c2);
        if kk <= 0.0 {
            return Err(ModelError::at(
                span(&node.name),
                format!(
                    "node `{nn}` is joined by dampers only (`{}`, `{}`): its position is undetermined (the static problem is singular)",
                    e1.name, e2.name
                ),
            )
            .with_help(format!(
                "give one of them a stiffness, or write the pair as one damper of c₁c₂/(c₁ + c₂) = {:.6e} N·s/m",
                c1 * c2 / cc
            )));
        }
        let k0 = k1 * k2 / kk;
        let (c_inf, k_relax, c_relax) = if cc > 0.0 {
            let p = kk / cc;
            let c_inf = c1 * c2 / cc;
            let k_hi = (k1 * c2 + k2 * c1 - c1 * c2 * p) / cc;
            let kr = k_hi - k0;
            // Proportional damping (c₁/k₁ = c₂/k₂) leaves no relaxation: kr is rounding.
            if kr > 1e-12 * kk {
                (c_inf, kr, kr / p)
            } else {
                (c_inf, 0.0, 0.0)
            }
        } else {
            (0.0, 0.0, 0.0)
        };
        let sigma = -n1 / n2;
        let g: Vec<f64> = e1
            .dof_gradient
            .iter()
            .zip(&e2.dof_gradient)
            .map(|(x, y)| x + sigma * y)
            .collect();
        let h: Vec<f64> = e1
            .road_gradient
            .iter()
            .zip(&e2.road_gradient)
            .map(|(x, y)| x + sigma * y)
            .collect();
        if !g.iter().any(|x| x.abs() > 1e-12) {
            return Err(ModelError::at(
                span(&node.name),
                format!(
                    "the series pair through node `{nn}` (`{}`, `{}`) has no effect: neither outer end can move along its axis",
                    e1.name, e2.name
                ),
            )
            .with_help("check the outer ends, the axis and the bodies' DOFs"));
        }
        // D = −n₁·a·(u_from − u_to) with from = e1's outer end and to = e2's.
        let outer = |e: &Element| -> (String, Endpoint) {
            if e.from_ref == nn {
                (e.to_ref.clone(), e.to.clone())
            } else {
                (e.from_ref.clone(), e.from.clone())
            }
        };
        let ((from_ref, from), (to_ref, to)) = (outer(e1), outer(e2));
        let axis = [-n1 * a[0], -n1 * a[1], -n1 * a[2]];
        let template = Element {
            name: nn.to_string(),
            kind: ElementKind::SpringDamper,
            from_ref,
            to_ref,
            from,
            to,
            axis,
            angular: false,
            inertance: 0.0,
            stiffness: 0.0,
            damping: 0.0,
            law: ElementLaw::linear(0.0, 0.0),
            static_deflection: 0.0,
            static_force: 0.0,
            dof_gradient: g,
            road_gradient: h,
            series: None,
            dynamic: None,
        };
        let mut parts = Vec::new();
        if k0 > 0.0 || c_inf > 0.0 {
            parts.push(Element {
                kind: match (k0 > 0.0, c_inf > 0.0) {
                    (true, false) => ElementKind::Spring,
                    (false, true) => ElementKind::Damper,
                    _ => ElementKind::SpringDamper,
                },
                stiffness: k0,
                damping: c_inf,
                law: ElementLaw::linear(k0, c_inf),
                ..template.clone()
            });
        }
        if k_relax > 0.0 {
            let name = if parts.is_empty() {
                nn.to_string()
            } else {
                let name = format!("{nn}_maxwell");
                names.claim(&Spanned::new(node.name.span(), name.clone()), "element")?;
                name
            };
            parts.push(Element {
                name,
                kind: ElementKind::Maxwell,
                series: Some(Series {
                    stiffness: k_relax,
                    damping: c_relax,
                }),
                ..template
            });
        }
        let (lo, hi) = (i1.min(i2), i1.max(i2));
        elements.remove(hi);
        elements.splice(lo..lo + 1, parts);
    }
    Ok(elements)
}
