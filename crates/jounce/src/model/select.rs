//! Looking up channels, contacts and points of a model by name, with the names that were meant
//! ("did you mean") in the error's help.

use super::{Channel, Model};
use crate::diagnostic::InvalidInput;

type Result<T> = std::result::Result<T, InvalidInput>;

fn invalid_with_help(
    field: &str,
    message: impl Into<String>,
    help: impl Into<String>,
) -> InvalidInput {
    InvalidInput::new(field, message).with_help(help)
}

/// A comma-separated list of names for help texts (`(none)` when empty).
pub fn name_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let v: Vec<&str> = names.into_iter().collect();
    if v.is_empty() {
        "(none)".into()
    } else {
        v.join(", ")
    }
}

/// The help of an unknown channel: channels that start with the same body or element.
fn channel_help(model: &Model, name: &str) -> String {
    let close: Vec<&str> = model
        .channels
        .iter()
        .map(|c| c.name.as_str())
        .filter(|c| c.starts_with(name.split('.').next().unwrap_or("")))
        .take(12)
        .collect();
    if close.is_empty() {
        "channels are BODY.DOF[.vel|.acc], BODY.POINT.z, ELEMENT.deflection|rate|force".into()
    } else {
        format!("similar: {}", close.join(", "))
    }
}

/// A point force target: the body, the point's position and the unit direction.
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePoint {
    /// Body index.
    pub body: usize,
    /// Position of the point (absolute), m.
    pub position: [f64; 3],
    /// Unit direction of the force.
    pub direction: [f64; 3],
    /// The axis as written (`x`, `y`, `z`).
    pub axis: String,
    /// `BODY` or `BODY.POINT` as written.
    pub target: String,
}

impl Model {
    /// The channel of that name, or an error (field `field`) whose help lists similar names.
    pub fn channel_or_suggest(&self, name: &str, field: &str) -> Result<&Channel> {
        self.channel(name).ok_or_else(|| {
            invalid_with_help(
                field,
                format!("model `{}` has no channel `{name}`", self.name),
                channel_help(self, name),
            )
        })
    }

    /// The channels of these names, or every DOF's displacement when `names` is empty.
    pub fn channels_or_dofs(&self, names: &[String], field: &str) -> Result<Vec<Channel>> {
        if names.is_empty() {
            return Ok(self
                .dofs
                .iter()
                .map(|d| {
                    self.channel(&d.name)
                        .expect("every DOF has a channel")
                        .clone()
                })
                .collect());
        }
        names
            .iter()
            .map(|n| self.channel_or_suggest(n, field).cloned())
            .collect()
    }

    /// Index of the road contact of that name, or an error (field `field`) listing them.
    pub fn contact_or_suggest(&self, name: &str, field: &str) -> Result<usize> {
        self.contacts
            .iter()
            .position(|x| x.name == name)
            .ok_or_else(|| {
                invalid_with_help(
                    field,
                    format!("no road contact `{name}`"),
                    format!(
                        "contacts: {}",
                        name_list(self.contacts.iter().map(|c| c.name.as_str()))
                    ),
                )
            })
    }

    /// `BODY[.POINT][:x|y|z]` (default `z`) → the point force target; errors name `field`.
    pub fn force_point(&self, spec: &str, field: &str) -> Result<ForcePoint> {
        let (target, axis) = spec.rsplit_once(':').unwrap_or((spec, "z"));
        let direction = match axis {
            "x" => [1.0, 0.0, 0.0],
            "y" => [0.0, 1.0, 0.0],
            "z" => [0.0, 0.0, 1.0],
            _ => {
                return Err(InvalidInput::new(
                    field,
                    format!("unknown direction `{axis}`; use x, y or z"),
                ))
            }
        };
        let (bname, point) = match target.split_once('.') {
            Some((b, p)) => (b, Some(p)),
            None => (target, None),
        };
        let body = self.body_index(bname).ok_or_else(|| {
            invalid_with_help(
                field,
                format!("no body `{bname}`"),
                format!(
                    "bodies: {}",
                    name_list(self.bodies.iter().map(|b| b.name.as_str()))
                ),
            )
        })?;
        let b = &self.bodies[body];
        let position = match point {
            None => b.cg,
            Some(p) => b
                .points
                .iter()
                .find(|(n, _)| n == p)
                .map(|(_, x)| *x)
                .ok_or_else(|| {
                    InvalidInput::new(field, format!("body `{bname}` has no point `{p}`"))
                })?,
        };
        // A force acts through the body's translations along it and its moment about the CG on
        // the rotations: if the body has none of those DOFs, the force would do nothing (an
        // all-zero response, not an error, before this check).
        let arm = [
            position[0] - b.cg[0],
            position[1] - b.cg[1],
            position[2] - b.cg[2],
        ];
        let moment = [
            arm[1] * direction[2] - arm[2] * direction[1],
            arm[2] * direction[0] - arm[0] * direction[2],
            arm[0] * direction[1] - arm[1] * direction[0],
        ];
        let moves = b.dofs.iter().any(|d| {
            let i = d.index();
            if d.is_rotation() {
                moment[i - 3] != 0.0
            } else {
                direction[i] != 0.0
            }
        });
        if !moves {
            return Err(invalid_with_help(
                field,
                format!(
                    "a force along {axis} at `{target}` moves none of the DOFs of `{bname}` ({})",
                    name_list(b.dofs.iter().map(|d| d.name()))
                ),
                "choose a direction (:x, :y or :z) or a point the body can move in",
            ));
        }
        Ok(ForcePoint {
            body,
            position,
            direction,
            axis: axis.to_string(),
            target: target.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::model::presets;

    #[test]
    fn unknown_names_suggest_the_close_ones() {
        let m = presets::load("quarter-car").unwrap().unwrap();
        assert_eq!(
            m.channel_or_suggest("body.z", "outputs").unwrap().name,
            "body.z"
        );
        let e = m.channel_or_suggest("body.q", "outputs").unwrap_err();
        assert_eq!(
            e.help.as_deref(),
            Some("similar: body.z, body.z.vel, body.z.acc")
        );
        assert_eq!(e.field, "outputs");
        assert_eq!(m.contact_or_suggest("patch", "c").unwrap(), 0);
        assert_eq!(
            m.contact_or_suggest("x", "c").unwrap_err().help.as_deref(),
            Some("contacts: patch")
        );
        let dofs = m.channels_or_dofs(&[], "outputs").unwrap();
        assert_eq!(dofs.len(), m.n_dofs());
    }

    #[test]
    fn force_points_read_body_point_and_axis() {
        let m = presets::load("quarter-car").unwrap().unwrap();
        let f = m.force_point("wheel", "force").unwrap();
        assert_eq!(
            (f.body, f.direction, f.axis.as_str()),
            (1, [0.0, 0.0, 1.0], "z")
        );
        assert_eq!(f.position, m.bodies[1].cg);
        let f = m.force_point("body:z", "force").unwrap();
        assert_eq!(
            (f.body, f.direction, f.target.as_str()),
            (0, [0.0, 0.0, 1.0], "body")
        );
        let e = m.force_point("body:q", "force").unwrap_err();
        assert_eq!(e.to_string(), "force: unknown direction `q`; use x, y or z");
        let e = m.force_point("body.nopoint", "force").unwrap_err();
        assert_eq!(e.to_string(), "force: body `body` has no point `nopoint`");
        assert_eq!(
            m.force_point("nobody", "force")
                .unwrap_err()
                .help
                .as_deref(),
            Some("bodies: body, wheel")
        );
    }

    /// A force that cannot move its body is refused (it gave an all-zero response).
    #[test]
    fn a_force_the_body_cannot_feel_is_refused() {
        let m = presets::load("quarter-car").unwrap().unwrap();
        let e = m.force_point("body:x", "input").unwrap_err();
        assert!(
            e.message.contains("moves none of the DOFs of `body` (z)"),
            "{}",
            e.message
        );
        assert!(m.force_point("body:z", "input").is_ok());
    }
}
