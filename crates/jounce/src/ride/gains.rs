//! Named ride gains, so users need not know channel algebra. Each is defined per corner (a tyre,
//! its wheel and the suspension above it, found from the model's topology):
//!
//! | gain | output | natural input |
//! |---|---|---|
//! | `isolation` | sprung displacement above the wheel | road displacement under the tyre |
//! | `isolation-acc` | sprung acceleration above the wheel | road displacement |
//! | `travel` | suspension deflection (rattle space) | road displacement |
//! | `tire-deflection` | tyre deflection (road holding) | road displacement |
//! | `tire-load` | dynamic tyre load / static tyre load | road displacement (1/m) |
//! | `axle-force` | sprung displacement above the wheel | vertical force on the wheel |
//! | `body-force` | sprung displacement above the wheel | vertical force on the body at the suspension point |

use serde::Serialize;

use super::corners::{find_corners, Corner};
use crate::frequency::Excitation;
use crate::model::channels::{point_gradient, Channel, LinearForm, Quantity};
use crate::model::statics::static_state;
use crate::model::Model;

/// A named gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RideGain {
    /// Sprung displacement / road displacement.
    Isolation,
    /// Sprung acceleration / road displacement.
    IsolationAcc,
    /// Suspension deflection / road displacement.
    Travel,
    /// Tyre deflection / road displacement.
    TireDeflection,
    /// Dynamic tyre load / static tyre load, per metre of road.
    TireLoad,
    /// Sprung displacement / force at the axle.
    AxleForce,
    /// Sprung displacement / force on the body.
    BodyForce,
}

impl RideGain {
    /// All gains.
    pub const ALL: [RideGain; 7] = [
        RideGain::Isolation,
        RideGain::IsolationAcc,
        RideGain::Travel,
        RideGain::TireDeflection,
        RideGain::TireLoad,
        RideGain::AxleForce,
        RideGain::BodyForce,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RideGain::Isolation => "isolation",
            RideGain::IsolationAcc => "isolation-acc",
            RideGain::Travel => "travel",
            RideGain::TireDeflection => "tire-deflection",
            RideGain::TireLoad => "tire-load",
            RideGain::AxleForce => "axle-force",
            RideGain::BodyForce => "body-force",
        }
    }

    /// Parse a command-line name.
    pub fn parse(s: &str) -> Option<RideGain> {
        RideGain::ALL.iter().copied().find(|g| g.name() == s)
    }

    /// Whether the gain's input is a force rather than the road.
    pub fn is_force_input(self) -> bool {
        matches!(self, RideGain::AxleForce | RideGain::BodyForce)
    }
}

/// A gain resolved on a model: the output channel and the input that defines it.
#[derive(Debug, Clone)]
pub struct ResolvedGain {
    /// `GAIN:TIRE`, e.g. `travel:tire_fl`.
    pub name: String,
    /// The output (possibly a derived, scaled channel).
    pub channel: Channel,
    /// The input that defines the gain.
    pub excitation: Excitation,
}

/// Why a gain is not defined for a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct GainError(pub String);

fn sprung_channel(model: &Model, corner: &Corner, acc: bool) -> Result<Channel, GainError> {
    let (body, pos) = corner.sprung.ok_or_else(|| {
        GainError(format!(
            "tire `{}`: its wheel has no suspension to a sprung body",
            model.elements[corner.tire].name
        ))
    })?;
    let g = point_gradient(&model.bodies[body], pos, [0.0, 0.0, 1.0], model.n_dofs());
    let mut form = LinearForm::zeros(model.n_dofs(), model.contacts.len());
    if acc {
        form.qdd = g.into();
    } else {
        form.q = g.into();
    }
    Ok(Channel {
        name: format!(
            "{}@{}.z{}",
            model.bodies[body].name,
            model.elements[corner.tire].name,
            if acc { ".acc" } else { "" }
        ),
        unit: if acc { "m/s²" } else { "m" },
        quantity: if acc {
            Quantity::Acceleration
        } else {
            Quantity::Displacement
        },
        form,
    })
}

/// Resolve `gain` for every corner of the model.
pub fn resolve(model: &Model, gain: RideGain) -> Result<Vec<ResolvedGain>, GainError> {
    let corners = find_corners(model);
    if corners.is_empty() {
        return Err(GainError(
            "the model has no corner (a `tire` element under a wheel body); named gains need one"
                .into(),
        ));
    }
    let mut out = Vec::new();
    for c in &corners {
        let tire = &model.elements[c.tire];
        let road = || {
            c.contact.map(Excitation::Contact).ok_or_else(|| {
                GainError(format!(
                    "tire `{}` does not stand on a road contact",
                    tire.name
                ))
            })
        };
        let by_name = |n: &str| model.channel(n).cloned().expect("element channels exist");
        let (channel, excitation) = match gain {
            RideGain::Isolation => (sprung_channel(model, c, false)?, road()?),
            RideGain::IsolationAcc => (sprung_channel(model, c, true)?, road()?),
            RideGain::Travel => {
                let s = c.suspension.first().ok_or_else(|| {
                    GainError(format!("tire `{}`: no suspension element", tire.name))
                })?;
                (
                    by_name(&format!("{}.deflection", model.elements[*s].name)),
                    road()?,
                )
            }
            RideGain::TireDeflection => (by_name(&format!("{}.deflection", tire.name)), road()?),
            RideGain::TireLoad => {
                let statics = static_state(model)
                    .map_err(|e| GainError(format!("no static tire load: {e}")))?;
                let w = statics.element_force[c.tire];
                if w <= 0.0 {
                    return Err(GainError(format!(
                        "tire `{}` carries no static load",
                        tire.name
                    )));
                }
                let mut ch = by_name(&format!("{}.force", tire.name));
                let scale = |v: &mut crate::model::Coeffs| v.map_values(|x| x / w);
                scale(&mut ch.form.q);
                scale(&mut ch.form.qd);
                scale(&mut ch.form.qdd);
                scale(&mut ch.form.w);
                scale(&mut ch.form.wd);
                ch.name = format!("{}.load_ratio", tire.name);
                ch.unit = "1";
                (ch, road()?)
            }
            RideGain::AxleForce => {
                let wb = &model.bodies[c.wheel];
                (
                    sprung_channel(model, c, false)?,
                    Excitation::force_at(model, c.wheel, wb.cg, [0.0, 0.0, 1.0]),
                )
            }
            RideGain::BodyForce => {
                let (body, pos) = c
                    .sprung
                    .ok_or_else(|| GainError(format!("tire `{}`: no sprung body", tire.name)))?;
                (
                    sprung_channel(model, c, false)?,
                    Excitation::force_at(model, body, pos, [0.0, 0.0, 1.0]),
                )
            }
        };
        out.push(ResolvedGain {
            name: format!("{}:{}", gain.name(), tire.name),
            channel,
            excitation,
        });
    }
    Ok(out)
}
