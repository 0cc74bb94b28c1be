//! What a simulation records: each output channel compiled to a probe of the state, the
//! accelerations, the road or an element law.

use super::super::integrators::SimError;
use crate::model::{Coeffs, Model, Quantity};

/// The stored coefficients of a form row.
fn nonzeros(c: &Coeffs) -> Vec<(usize, f64)> {
    c.nonzeros().collect()
}

/// One recorded channel compiled against the state (also the nonlinear sweeps' outputs).
#[derive(Debug, Clone)]
pub(crate) enum Probe {
    /// `x[index] + offset` (a DOF displacement or velocity).
    State { index: usize, offset: f64 },
    /// `c0 + Σ q·(q) + qd·(v) + qdd·(a) + w·(w) + wd·(ẇ)`, sparse.
    Linear {
        c0: f64,
        q: Vec<(usize, f64)>,
        qd: Vec<(usize, f64)>,
        qdd: Vec<(usize, f64)>,
        w: Vec<(usize, f64)>,
        wd: Vec<(usize, f64)>,
    },
    /// Force of element `e` from its law, minus `offset`.
    Force { e: usize, offset: f64 },
    /// `scale·x[index]`: an internal state past `[q; q̇]` (a Maxwell element's force `k·s`).
    Internal { index: usize, scale: f64 },
}

impl Probe {
    /// True if the value needs the accelerations.
    pub(crate) fn needs_accel(&self) -> bool {
        matches!(self, Probe::Linear { qdd, .. } if !qdd.is_empty())
    }

    /// True if the value needs the road at the contacts.
    pub(crate) fn needs_road(&self) -> bool {
        match self {
            Probe::Linear { w, wd, .. } => !(w.is_empty() && wd.is_empty()),
            Probe::Force { .. } => true,
            Probe::State { .. } | Probe::Internal { .. } => false,
        }
    }

    /// The channel's value at state `x = [q; q̇]` (then the Maxwell states, if any) with
    /// accelerations `acc` and road `w`, `ẇ`.
    #[inline(always)]
    pub(crate) fn value(
        &self,
        model: &Model,
        x: &[f64],
        acc: &[f64],
        w: &[f64],
        wd: &[f64],
    ) -> f64 {
        let n = model.n_dofs();
        match self {
            Probe::State { index, offset } => x[*index] + offset,
            Probe::Internal { index, scale } => scale * x[*index],
            Probe::Linear {
                c0,
                q,
                qd,
                qdd,
                w: cw,
                wd: cwd,
            } => {
                let mut s = *c0;
                for &(i, a) in q {
                    s += a * x[i];
                }
                for &(i, a) in qd {
                    s += a * x[n + i];
                }
                for &(i, a) in qdd {
                    s += a * acc[i];
                }
                for &(j, a) in cw {
                    s += a * w[j];
                }
                for &(j, a) in cwd {
                    s += a * wd[j];
                }
                s
            }
            Probe::Force { e, offset } => {
                let el = &model.elements[*e];
                let (q, v) = (&x[..n], &x[n..2 * n]);
                el.law.force(el.compression(q, w), el.compression(v, wd)) - offset
            }
        }
    }
}

/// Channel names a simulation can record: the model's channels plus `ELEMENT.load`.
pub fn channel_names(model: &Model) -> Vec<String> {
    let mut v: Vec<String> = model.channels.iter().map(|c| c.name.clone()).collect();
    v.extend(model.elements.iter().map(|e| format!("{}.load", e.name)));
    v
}

/// The probes of `names` (channels and `ELEMENT.load`) with their units, channels relative to
/// the static displacement `qs`.
pub(crate) fn probes(
    model: &Model,
    names: &[String],
    qs: &[f64],
) -> Result<(Vec<Probe>, Vec<String>), SimError> {
    let mut out = Vec::new();
    let mut units = Vec::new();
    // A Maxwell element's force (dynamic = total: it carries no static force) is k·s, s its
    // internal state at 2n + (its rank among the Maxwell elements).
    let maxwell = |name: &str| -> Option<Probe> {
        let base = name
            .strip_suffix(".force")
            .or_else(|| name.strip_suffix(".load"))?;
        let e = model.element_index(base)?;
        let n = model.n_dofs();
        model
            .series_elements()
            .enumerate()
            .find(|(_, (i, _))| *i == e)
            .map(|(k, (_, s))| Probe::Internal {
                index: 2 * n + k,
                scale: s.stiffness,
            })
    };
    for name in names {
        if let Some(p) = maxwell(name) {
            out.push(p);
            units.push("N".to_string());
            continue;
        }
        if let Some(e) = name
            .strip_suffix(".load")
            .and_then(|b| model.element_index(b))
        {
            out.push(Probe::Force { e, offset: 0.0 });
            units.push("N".to_string());
            continue;
        }
        let Some(ch) = model.channel(name) else {
            return Err(SimError::Invalid(format!(
                "no channel `{name}` among the model's channels (plus ELEMENT.load for total element forces)"
            )));
        };
        units.push(ch.unit.to_string());
        if ch.quantity == Quantity::Force {
            let e = model
                .element_index(name.strip_suffix(".force").unwrap_or(name))
                .ok_or_else(|| SimError::Invalid(format!("channel `{name}` names no element")))?;
            out.push(Probe::Force {
                e,
                offset: model.elements[e].static_force,
            });
            continue;
        }
        let f = &ch.form;
        let c0 = -f.q.iter().zip(qs).map(|(a, b)| a * b).sum::<f64>();
        let n = f.q.len();
        let (sq, sqd) = (nonzeros(&f.q), nonzeros(&f.qd));
        let rest_zero = f.qdd.iter().chain(&f.w).chain(&f.wd).all(|v| *v == 0.0);
        if rest_zero {
            match (sq.as_slice(), sqd.as_slice()) {
                ([(i, a)], []) if *a == 1.0 => {
                    out.push(Probe::State {
                        index: *i,
                        offset: c0,
                    });
                    continue;
                }
                ([], [(i, a)]) if *a == 1.0 => {
                    out.push(Probe::State {
                        index: n + i,
                        offset: 0.0,
                    });
                    continue;
                }
                _ => {}
            }
        }
        out.push(Probe::Linear {
            c0,
            q: sq,
            qd: sqd,
            qdd: nonzeros(&f.qdd),
            w: nonzeros(&f.w),
            wd: nonzeros(&f.wd),
        });
    }
    Ok((out, units))
}

/// Output rows `(c0, c)` with `y = c0 + c·x` over the state `x = [q; q̇; s]` (`len` values), if
/// every probe is linear in the state alone (no accelerations, road values or element laws).
pub(super) fn state_rows(probes: &[Probe], n: usize, len: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    probes
        .iter()
        .map(|p| match p {
            Probe::State { index, offset } => {
                let mut c = vec![0.0; len];
                c[*index] = 1.0;
                Some((*offset, c))
            }
            Probe::Internal { index, scale } => {
                let mut c = vec![0.0; len];
                c[*index] = *scale;
                Some((0.0, c))
            }
            Probe::Linear {
                c0,
                q,
                qd,
                qdd,
                w,
                wd,
            } if qdd.is_empty() && w.is_empty() && wd.is_empty() => {
                let mut c = vec![0.0; len];
                for &(i, a) in q {
                    c[i] += a;
                }
                for &(i, a) in qd {
                    c[n + i] += a;
                }
                Some((*c0, c))
            }
            _ => None,
        })
        .collect()
}
