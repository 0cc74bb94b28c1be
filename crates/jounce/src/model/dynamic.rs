//! Frequency-dependent elements (`type = "dynamic-stiffness"`): a tabulated complex stiffness
//! `K*(f) = |K|(f)·(cos δ(f) + j·sin δ(f))` (a hydraulic engine mount), and its optional fitted
//! rational form.
//!
//! Interpolation: between two rows the magnitude and the loss angle are each linear in `ln f`
//! (a straight line on the log-frequency axis of a mount's data sheet); below the first row and
//! above the last the end row holds. The element's static rate (for statics, K and the time
//! domain's refusal) is the real part of the first row, `|K|₀·cos δ₀`; the direct frequency
//! response adds `K*(ω) − k_static` per frequency on top of it.

use std::ops::Range;

use faer::c64;
use serde::Serialize;
use toml::Spanned;

use super::assemble::Names;
use super::laws::ElementLaw;
use super::spec::{ElementKind, ElementSpec, VehicleSpec};
use super::{Element, Series};
use crate::diagnostic::ModelError;

fn span<T>(s: &Spanned<T>) -> Option<Range<usize>> {
    Some(s.span())
}

/// A tabulated dynamic stiffness: `(frequency Hz, magnitude N/m, loss angle rad)` rows,
/// frequency increasing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicTable {
    /// `(f, |K|, δ)`: Hz, N/m, rad.
    pub rows: Vec<(f64, f64, f64)>,
}

impl DynamicTable {
    /// `K*(ω)` at `omega` rad/s: magnitude and loss angle linear in `ln f` between rows, the end
    /// rows held outside.
    pub fn at(&self, omega: f64) -> c64 {
        let f = omega / (2.0 * std::f64::consts::PI);
        let rows = &self.rows;
        let (mag, loss) = if f <= rows[0].0 {
            (rows[0].1, rows[0].2)
        } else if f >= rows[rows.len() - 1].0 {
            let r = rows[rows.len() - 1];
            (r.1, r.2)
        } else {
            // rows[i].0 < f < rows[i + 1].0 (binary search: no allocation).
            let i = rows.partition_point(|r| r.0 <= f) - 1;
            let (a, b) = (rows[i], rows[i + 1]);
            let t = (f.ln() - a.0.ln()) / (b.0.ln() - a.0.ln());
            (a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2))
        };
        c64::new(mag * loss.cos(), mag * loss.sin())
    }

    /// The static rate: the real part of the first row.
    pub fn static_rate(&self) -> f64 {
        let r = self.rows[0];
        r.1 * r.2.cos()
    }
}

/// The validated table of a dynamic-stiffness element (without a `fit`), or `None` for the
/// other kinds and fitted elements.
pub(super) fn table_from_spec(e: &ElementSpec) -> Result<Option<DynamicTable>, ModelError> {
    if *e.kind.get_ref() != ElementKind::DynamicStiffness {
        return Ok(None);
    }
    let name = e.name.get_ref();
    for (key, at) in [
        ("stiffness", e.stiffness.as_ref().map(|s| s.span())),
        ("damping", e.damping.as_ref().map(|s| s.span())),
    ] {
        if let Some(at) = at {
            return Err(ModelError::at(
                Some(at),
                format!("a dynamic-stiffness element takes no `{key}` (element `{name}`): its stiffness is the `dynamic_table`"),
            )
            .with_help("give the rates in `fit = { stiffness = …, damping = … }` for a fitted form, or use type = \"spring-damper\""));
        }
    }
    let Some(table) = &e.dynamic_table else {
        return Err(ModelError::at(
            span(&e.name),
            format!("dynamic-stiffness element `{name}` needs a `dynamic_table`"),
        )
        .with_help("add dynamic_table = [[f_Hz, magnitude_N_per_m, loss_angle_deg], …], frequency increasing"));
    };
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    for row in table.get_ref() {
        let v = row.get_ref();
        let bad = |msg: String| {
            Err(ModelError::at(span(row), msg).with_help(
                "each row is [frequency Hz > 0, magnitude N/m > 0, loss angle deg in [0, 90)], frequency increasing",
            ))
        };
        if v.len() != 3 {
            return bad(format!(
                "a row of the dynamic_table of `{name}` has {} values; it needs 3 (frequency Hz, magnitude N/m, loss angle deg)",
                v.len()
            ));
        }
        let (f, m, d) = (v[0], v[1], v[2]);
        if !(f > 0.0 && f.is_finite()) {
            return bad(format!(
                "the frequency {f} Hz in the dynamic_table of `{name}` must be positive"
            ));
        }
        if rows.last().is_some_and(|r| r.0 >= f) {
            return bad(format!(
                "the frequencies of the dynamic_table of `{name}` must increase ({f} Hz after {} Hz)",
                rows.last().unwrap().0
            ));
        }
        if !(m > 0.0 && m.is_finite()) {
            return bad(format!(
                "the magnitude {m} N/m in the dynamic_table of `{name}` must be positive"
            ));
        }
        if !(0.0..90.0).contains(&d) {
            return bad(format!(
                "the loss angle {d}° in the dynamic_table of `{name}` must be in [0°, 90°) (a passive element with a stiffness)"
            ));
        }
        rows.push((f, m, d.to_radians()));
    }
    if rows.is_empty() {
        return Err(ModelError::at(
            span(table),
            format!("the dynamic_table of `{name}` is empty"),
        )
        .with_help("give at least one row [f_Hz, magnitude_N_per_m, loss_angle_deg]"));
    }
    if e.fit.is_some() {
        return Ok(None);
    }
    Ok(Some(DynamicTable { rows }))
}

/// The law of a dynamic-stiffness element: its static rate (table) or the fit's parallel
/// spring-damper; `None` for the other kinds.
pub(super) fn law_of(e: &ElementSpec) -> Result<Option<ElementLaw>, ModelError> {
    if *e.kind.get_ref() != ElementKind::DynamicStiffness {
        return Ok(None);
    }
    let table = table_from_spec(e)?;
    Ok(Some(match (table, &e.fit) {
        (Some(t), _) => ElementLaw::linear(t.static_rate(), 0.0),
        (None, Some(fit)) => {
            let f = fit.get_ref();
            let name = e.name.get_ref();
            let k = f.stiffness.0;
            let c = f.damping.0;
            let maxwell = (f.maxwell_stiffness, f.maxwell_damping);
            let ok = k >= 0.0
                && c >= 0.0
                && match maxwell {
                    (None, None) => true,
                    (Some(km), Some(cm)) => km.0 > 0.0 && cm.0 > 0.0,
                    _ => false,
                };
            if !ok || k + c == 0.0 && maxwell.0.is_none() {
                return Err(ModelError::at(
                    span(fit),
                    format!("the fit of `{name}` needs stiffness ≥ 0, damping ≥ 0, and maxwell_stiffness and maxwell_damping both positive or both left out"),
                )
                .with_help("e.g. fit = { stiffness = \"200 kN/m\", damping = \"300 N·s/m\", maxwell_stiffness = \"150 kN/m\", maxwell_damping = \"2 kN·s/m\" }"));
            }
            ElementLaw::linear(k, c)
        }
        (None, None) => unreachable!("table_from_spec returns the table without a fit"),
    }))
}

/// The fitted dynamic-stiffness elements with a Maxwell branch get it as a second element
/// `NAME_maxwell` right after them (the same ends and gradients).
pub(super) fn expand_fits(
    spec: &VehicleSpec,
    elements: Vec<Element>,
    names: &mut Names,
) -> Result<Vec<Element>, ModelError> {
    let mut out = Vec::with_capacity(elements.len());
    for e in elements {
        let fit = spec
            .elements
            .iter()
            .find(|s| *s.name.get_ref() == e.name)
            .and_then(|s| s.fit.as_ref().map(|f| (s.name.span(), f.get_ref().clone())));
        let branch = match (&fit, e.kind) {
            (Some((at, f)), ElementKind::DynamicStiffness) => {
                match (f.maxwell_stiffness, f.maxwell_damping) {
                    (Some(km), Some(cm)) => Some((at.clone(), km.0, cm.0)),
                    _ => None,
                }
            }
            _ => None,
        };
        let extra = match branch {
            Some((at, km, cm)) => {
                let name = format!("{}_maxwell", e.name);
                names.claim(&Spanned::new(at, name.clone()), "element")?;
                Some(Element {
                    name,
                    kind: ElementKind::Maxwell,
                    stiffness: 0.0,
                    damping: 0.0,
                    law: ElementLaw::linear(0.0, 0.0),
                    series: Some(Series {
                        stiffness: km,
                        damping: cm,
                    }),
                    dynamic: None,
                    ..e.clone()
                })
            }
            None => None,
        };
        out.push(e);
        out.extend(extra);
    }
    Ok(out)
}
