//! The model's channels and its matrices (M, C, K, Kᵤ, Cᵤ, the state-space form) as data; the
//! presets and a model's summary.

use serde::Serialize;

use super::table::{Table, Tabular};
use crate::error::Result;
use crate::model::channels::{Channel, Quantity};
use crate::model::presets::PresetInfo;
use crate::model::state_space::StateSpace;
use crate::model::{mat_rows, Contact, Model};

/// The snake_case name of a quantity (as in JSON).
pub fn quantity_name(q: Quantity) -> &'static str {
    match q {
        Quantity::Displacement => "displacement",
        Quantity::Velocity => "velocity",
        Quantity::Acceleration => "acceleration",
        Quantity::Deflection => "deflection",
        Quantity::Rate => "rate",
        Quantity::Force => "force",
    }
}

/// The output channels of a model (JSON: a list of `{name, unit, quantity}`).
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct Channels(pub Vec<Channel>);

impl Channels {
    /// Every channel of `model`.
    pub fn of(model: &Model) -> Self {
        Channels(model.channels.clone())
    }
}

impl Tabular for Channels {
    fn tables(&self) -> Vec<Table> {
        let c = &self.0;
        vec![Table::new("channels", "output channels")
            .text(
                "name",
                "channel",
                c.iter().map(|x| x.name.clone()).collect(),
            )
            .text(
                "unit",
                "unit",
                c.iter().map(|x| x.unit.to_string()).collect(),
            )
            .text(
                "quantity",
                "quantity",
                c.iter().map(|x| quantity_name(x.quantity).into()).collect(),
            )]
    }
}

/// The built-in presets (JSON: a list of `{name, description}`).
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct Presets(pub Vec<PresetInfo>);

impl Presets {
    /// Every built-in preset.
    pub fn all() -> Self {
        Presets(crate::model::presets::list())
    }
}

impl Tabular for Presets {
    fn tables(&self) -> Vec<Table> {
        let p = &self.0;
        vec![Table::new("presets", "built-in preset models")
            .text(
                "name",
                "preset",
                p.iter().map(|x| x.name.to_string()).collect(),
            )
            .text(
                "description",
                "description",
                p.iter().map(|x| x.description.clone()).collect(),
            )]
    }
}

/// How big a model is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ModelSummary {
    /// Rigid bodies.
    pub bodies: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Road contacts.
    pub contacts: usize,
    /// Force elements.
    pub elements: usize,
    /// Output channels.
    pub channels: usize,
}

impl ModelSummary {
    /// The counts of `model`.
    pub fn of(model: &Model) -> Self {
        ModelSummary {
            bodies: model.bodies.len(),
            dofs: model.n_dofs(),
            contacts: model.contacts.len(),
            elements: model.elements.len(),
            channels: model.channels.len(),
        }
    }
}

/// One channel with its linear form and its state-space rows.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelRows {
    /// Channel name.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// What it measures.
    pub quantity: Quantity,
    /// Coefficients on q.
    pub q: Vec<f64>,
    /// Coefficients on q̇.
    pub qd: Vec<f64>,
    /// Coefficients on q̈.
    pub qdd: Vec<f64>,
    /// Coefficients on the road displacements.
    pub w: Vec<f64>,
    /// Coefficients on the road velocities.
    pub wd: Vec<f64>,
    /// Row on the state x = [q; q̇].
    pub state_row: Vec<f64>,
    /// Row on the input u = [w; ẇ].
    pub input_row: Vec<f64>,
}

/// The first-order form `x' = A x + B u`.
#[derive(Debug, Clone, Serialize)]
pub struct StateSpaceRows {
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// A, row-major.
    pub a: Vec<Vec<f64>>,
    /// B, row-major.
    pub b: Vec<Vec<f64>>,
}

/// Everything needed to rebuild the model's linear equations elsewhere (SI units, matrices as
/// lists of rows).
#[derive(Debug, Clone, Serialize)]
pub struct Matrices {
    /// Model name.
    pub model: String,
    /// The equations the matrices belong to.
    pub equation: &'static str,
    /// The units.
    pub units: &'static str,
    /// Gravity, m/s².
    pub gravity_m_per_s2: f64,
    /// DOF names (row and column order of M, C, K).
    pub dofs: Vec<String>,
    /// Road contacts (column order of Kᵤ, Cᵤ).
    pub contacts: Vec<Contact>,
    /// M.
    pub mass: Vec<Vec<f64>>,
    /// C.
    pub damping: Vec<Vec<f64>>,
    /// K.
    pub stiffness: Vec<Vec<f64>>,
    /// Kᵤ.
    pub road_stiffness: Vec<Vec<f64>>,
    /// Cᵤ.
    pub road_damping: Vec<Vec<f64>>,
    /// A and B.
    pub state_space: StateSpaceRows,
    /// Every channel's rows.
    pub channels: Vec<ChannelRows>,
}

impl ChannelRows {
    /// One channel's rows: its linear form and its output row on the state space `ss` of the
    /// channel's model.
    pub fn of(ss: &StateSpace, c: &Channel) -> Self {
        let (state_row, input_row) = ss.output_row(c);
        ChannelRows {
            name: c.name.clone(),
            unit: c.unit,
            quantity: c.quantity,
            q: c.form.q.to_dense(),
            qd: c.form.qd.to_dense(),
            qdd: c.form.qdd.to_dense(),
            w: c.form.w.to_dense(),
            wd: c.form.wd.to_dense(),
            state_row,
            input_row,
        }
    }
}

impl Matrices {
    /// The matrices of `model` (the state space needs a positive-definite mass matrix).
    pub fn of(model: &Model) -> Result<Self> {
        let (mut m, ss) = Self::without_channels(model)?;
        m.channels = model
            .channels
            .iter()
            .map(|c| ChannelRows::of(&ss, c))
            .collect();
        Ok(m)
    }

    /// The matrices with `channels` left empty, and the state space that gives each channel's
    /// rows ([`ChannelRows::of`]), for a writer that streams them one at a time: the rows are
    /// dense (5 N + 4 contacts numbers per channel, and there are several channels per element),
    /// so holding all of them is O(N²): 800 MB for the 1,000-DOF ladder of benchmark W6 (13,020
    /// channels, 668 road contacts).
    pub fn without_channels(model: &Model) -> Result<(Self, StateSpace)> {
        let ss = StateSpace::from_model(model)
            .map_err(|e| crate::Error::from(e).context("cannot form the state space"))?;
        let m = Matrices {
            model: model.name.clone(),
            equation: "M q'' + C q' + K q = Ku w + Cu w'; x = [q; q'], u = [w; w']; x' = A x + B u; keys: M = mass, C = damping, K = stiffness, Ku = road_stiffness, Cu = road_damping, A = state_space.a, B = state_space.b",
            units: "SI: kg, kg m^2, N/m, N s/m, m, rad, s",
            gravity_m_per_s2: model.gravity,
            dofs: model.dof_names(),
            contacts: model.contacts.clone(),
            mass: mat_rows(&model.mass),
            damping: mat_rows(&model.damping),
            stiffness: mat_rows(&model.stiffness),
            road_stiffness: mat_rows(&model.road_stiffness),
            road_damping: mat_rows(&model.road_damping),
            state_space: StateSpaceRows {
                states: ss.state_names.clone(),
                inputs: ss.input_names.clone(),
                a: mat_rows(&ss.a),
                b: mat_rows(&ss.b),
            },
            channels: Vec::new(),
        };
        Ok((m, ss))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::presets;

    #[test]
    fn matrices_are_the_model_s() {
        let model = presets::load("half-car").unwrap().unwrap();
        let m = Matrices::of(&model).unwrap();
        assert_eq!(m.stiffness, mat_rows(&model.stiffness));
        let n = model.n_dofs();
        assert_eq!(m.state_space.a.len(), 2 * n);
        assert_eq!(m.state_space.b[0].len(), 2 * model.contacts.len());
        // The displacement channel of the first DOF picks that state.
        let c = m.channels.iter().find(|c| c.name == m.dofs[0]).unwrap();
        assert_eq!(c.state_row[0], 1.0);
        assert_eq!(c.state_row.iter().filter(|x| **x != 0.0).count(), 1);
    }

    #[test]
    fn listings_tabulate_and_serialise() {
        let model = presets::load("quarter-car").unwrap().unwrap();
        let c = Channels::of(&model);
        let t = &c.tables()[0];
        assert_eq!(t.n_rows(), model.channels.len());
        let json = serde_json::to_value(&c).unwrap();
        for (i, ch) in model.channels.iter().enumerate() {
            assert_eq!(json[i]["quantity"], quantity_name(ch.quantity));
        }
        let p = Presets::all();
        assert!(p.0.iter().any(|x| x.name == "quarter-car"));
        assert_eq!(p.tables()[0].n_rows(), p.0.len());
        let s = ModelSummary::of(&model);
        assert_eq!((s.bodies, s.dofs, s.contacts), (2, 2, 1)); // body and wheel over one patch
    }
}
