//! Static equilibrium under gravity and the characteristic curves of element laws.

use std::collections::BTreeMap;

use serde::{Serialize, Serializer};

use super::table::{Display, Meta, Table, Tabular};
use crate::error::{Error, Result};
use crate::model::statics::static_state;
use crate::model::Model;
use crate::study::limits;

/// The static displacement of one DOF.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DofDisplacement {
    /// DOF name.
    pub name: String,
    /// Displacement from the geometry of the model file.
    pub value: f64,
    /// `m` or `rad`.
    pub unit: &'static str,
}

/// The static load of one element.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElementLoad {
    /// Element name.
    pub name: String,
    /// Its law, described.
    pub law: String,
    /// Compression (sag), m.
    pub deflection_m: f64,
    /// Force carried (positive in compression), N.
    pub force_n: f64,
    /// Tangent stiffness at the equilibrium, N/m.
    pub tangent_stiffness_n_per_m: f64,
    /// Linearised damping at the equilibrium, N·s/m.
    pub linearized_damping_n_s_per_m: f64,
}

/// Static equilibrium of a model under gravity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticsResult {
    /// Model name.
    pub model: String,
    /// Gravity, m/s².
    pub gravity_m_per_s2: f64,
    /// Per DOF (JSON: an object DOF name → value).
    #[serde(serialize_with = "dof_map")]
    pub displacement: Vec<DofDisplacement>,
    /// Per element.
    pub elements: Vec<ElementLoad>,
    /// Largest remaining force imbalance, N.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
}

fn dof_map<S: Serializer>(v: &[DofDisplacement], s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(
        v.iter()
            .map(|d| (&d.name, d.value))
            .collect::<BTreeMap<_, _>>(),
    )
}

/// Static equilibrium ([`static_state`]) with every element's sag and load.
pub fn statics(model: &Model) -> Result<StaticsResult> {
    let s = static_state(model)?;
    Ok(StaticsResult {
        model: model.name.clone(),
        gravity_m_per_s2: model.gravity,
        displacement: model
            .dofs
            .iter()
            .zip(&s.displacement)
            .map(|(d, x)| DofDisplacement {
                name: d.name.clone(),
                value: *x,
                unit: if d.dof.is_rotation() { "rad" } else { "m" },
            })
            .collect(),
        elements: model
            .elements
            .iter()
            .enumerate()
            .map(|(i, e)| ElementLoad {
                name: e.name.clone(),
                law: e.law.describe(),
                deflection_m: s.element_deflection[i],
                force_n: s.element_force[i],
                tangent_stiffness_n_per_m: e.stiffness,
                linearized_damping_n_s_per_m: e.damping,
            })
            .collect(),
        residual: s.residual,
        iterations: s.iterations,
    })
}

impl Tabular for StaticsResult {
    /// The elements (main table) and the DOF displacements.
    fn tables(&self) -> Vec<Table> {
        let e = &self.elements;
        let col = |f: fn(&ElementLoad) -> f64| e.iter().map(f).collect::<Vec<f64>>();
        let elements = Table::new("statics", "static sag and load of every element")
            .text(
                "element",
                "element",
                e.iter().map(|x| x.name.clone()).collect(),
            )
            .text("law", "law", e.iter().map(|x| x.law.clone()).collect())
            .real(
                "deflection_m",
                "sag (compression)",
                "m",
                Display::Fixed(6),
                col(|x| x.deflection_m),
            )
            .real(
                "force_n",
                "load",
                "N",
                Display::Fixed(3),
                col(|x| x.force_n),
            )
            .real(
                "tangent_n_per_m",
                "tangent",
                "N/m",
                Display::Fixed(1),
                col(|x| x.tangent_stiffness_n_per_m),
            )
            .real(
                "damping_n_s_per_m",
                "damping",
                "N·s/m",
                Display::Fixed(1),
                col(|x| x.linearized_damping_n_s_per_m),
            )
            .with_meta("model", Meta::Text(self.model.clone()))
            .with_meta("residual", Meta::Real(self.residual));
        let d = &self.displacement;
        let dofs = Table::new("displacement", "static displacement of every DOF")
            .text("dof", "DOF", d.iter().map(|x| x.name.clone()).collect())
            .real(
                "displacement",
                "static displacement",
                "",
                Display::Fixed(6),
                d.iter().map(|x| x.value).collect(),
            )
            .text("unit", "unit", d.iter().map(|x| x.unit.into()).collect());
        vec![elements, dofs]
    }
}

/// The abscissa of an element curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Abscissa {
    /// Force at rest against compression.
    #[default]
    Deflection,
    /// Damper force against compression rate, at the static deflection.
    Velocity,
}

impl std::str::FromStr for Abscissa {
    type Err = String;

    /// `deflection` or `velocity`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "deflection" => Ok(Abscissa::Deflection),
            "velocity" => Ok(Abscissa::Velocity),
            v => Err(format!("`{v}`: use deflection or velocity")),
        }
    }
}

/// The characteristic curve of one element's law.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveRequest {
    /// Element name.
    pub element: String,
    /// What the curve is against.
    pub abscissa: Abscissa,
    /// From and to (m or m/s); `None`: ±100 mm around the static deflection, or ±1 m/s.
    pub range: Option<(f64, f64)>,
    /// Evenly spaced points (≥ 2).
    pub points: usize,
}

/// An element curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElementCurve {
    /// Element name.
    pub element: String,
    /// Its law, described.
    pub law: String,
    /// Static deflection, m.
    pub static_deflection_m: f64,
    /// Static force, N.
    pub static_force_n: f64,
    /// Abscissa values when against deflection, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deflection_m: Option<Vec<f64>>,
    /// Abscissa values when against rate, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_m_per_s: Option<Vec<f64>>,
    /// Force at each abscissa, N (against rate: the damper part, force minus the force at rest).
    pub force_n: Vec<f64>,
}

impl ElementCurve {
    /// The abscissa values, whichever it is.
    pub fn x(&self) -> &[f64] {
        self.deflection_m
            .as_deref()
            .or(self.rate_m_per_s.as_deref())
            .unwrap_or_default()
    }
}

impl CurveRequest {
    /// The curve; the element must exist, the range be increasing and the points at least 2.
    pub fn run(&self, model: &Model) -> Result<ElementCurve> {
        let Some(i) = model.element_index(&self.element) else {
            let names: Vec<&str> = model.elements.iter().map(|e| e.name.as_str()).collect();
            return Err(Error::invalid_with_help(
                "element",
                format!("no element `{}`", self.element),
                format!(
                    "elements: {}",
                    if names.is_empty() {
                        "(none)".into()
                    } else {
                        names.join(", ")
                    }
                ),
            ));
        };
        let e = &model.elements[i];
        let velocity = self.abscissa == Abscissa::Velocity;
        let (centre, half) = if velocity {
            (0.0, 1.0)
        } else {
            (e.static_deflection, 0.1)
        };
        let (lo, hi) = self.range.unwrap_or((centre - half, centre + half));
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(Error::invalid(
                "range",
                format!("needs finite A < B, got {lo}..{hi}"),
            ));
        }
        if self.points < 2 {
            return Err(Error::invalid(
                "points",
                format!("needs at least 2 points, got {}", self.points),
            ));
        }
        limits::count(
            "points",
            "curve points",
            self.points as f64,
            limits::MAX_POINTS as f64,
            "use fewer points (a few hundred draw any law)",
        )?;
        let n = self.points;
        let xs: Vec<f64> = (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect();
        let force_n = xs
            .iter()
            .map(|&x| {
                if velocity {
                    e.law.force(e.static_deflection, x) - e.law.force(e.static_deflection, 0.0)
                } else {
                    e.law.force(x, 0.0)
                }
            })
            .collect();
        Ok(ElementCurve {
            element: e.name.clone(),
            law: e.law.describe(),
            static_deflection_m: e.static_deflection,
            static_force_n: e.static_force,
            deflection_m: (!velocity).then(|| xs.clone()),
            rate_m_per_s: velocity.then_some(xs),
            force_n,
        })
    }
}

impl Tabular for ElementCurve {
    fn tables(&self) -> Vec<Table> {
        let (name, label, unit) = if self.deflection_m.is_some() {
            ("deflection [m]", "deflection", "m")
        } else {
            ("rate [m/s]", "rate", "m/s")
        };
        vec![
            Table::new("element_curve", "characteristic curve of an element")
                .real(name, label, unit, Display::Plain, self.x().to_vec())
                .real(
                    "force [N]",
                    "force",
                    "N",
                    Display::Plain,
                    self.force_n.clone(),
                )
                .with_meta("element", Meta::Text(self.element.clone())),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn the_spring_of_a_linear_quarter_car_carries_the_body() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let s = statics(&model).unwrap();
        let direct = static_state(&model).unwrap();
        assert_eq!(s.elements[1].force_n, direct.element_force[1]);
        assert_eq!(s.displacement[0].value, direct.displacement[0]);
        // The tyre carries everything above the road: the sum of the body weights.
        let g = model.gravity;
        let weight: f64 = model.bodies.iter().map(|b| b.mass * g).sum();
        let tire = s.elements.iter().find(|e| e.name == "tire").unwrap();
        assert!(
            (tire.force_n / weight - 1.0).abs() < 1e-9,
            "{} vs {weight}",
            tire.force_n
        );
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["displacement"]["body.z"], direct.displacement[0]);
        assert_eq!(s.tables()[0].n_rows(), model.elements.len());
    }

    #[test]
    fn a_linear_spring_curve_is_a_line_through_the_static_point() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let e = &model.elements[model.element_index("susp").unwrap()];
        let c = CurveRequest {
            element: "susp".into(),
            abscissa: Abscissa::Deflection,
            range: None,
            points: 5,
        }
        .run(&model)
        .unwrap();
        let x = c.x();
        assert!((x[2] - e.static_deflection).abs() < 1e-15);
        for (x, f) in x.iter().zip(&c.force_n) {
            assert!((f - e.stiffness * x).abs() < 1e-6 * e.stiffness, "{x} {f}");
        }
        let json = serde_json::to_value(&c).unwrap();
        assert!(json.get("rate_m_per_s").is_none() && json["deflection_m"].is_array());
        let v = CurveRequest {
            abscissa: "velocity".parse().unwrap(),
            range: Some((-1.0, 1.0)),
            points: 3,
            ..CurveRequest {
                element: "susp".into(),
                abscissa: Abscissa::Deflection,
                range: None,
                points: 2,
            }
        }
        .run(&model)
        .unwrap();
        assert!((v.force_n[2] - e.damping).abs() < 1e-9 * e.damping);
        let bad = CurveRequest {
            element: "nope".into(),
            abscissa: Abscissa::Deflection,
            range: None,
            points: 2,
        };
        assert!(
            matches!(bad.run(&model), Err(Error::Invalid { ref field, .. }) if field == "element")
        );
    }
}
