//! Preset models embedded in the library. Each is an ordinary model file (see `presets/*.toml`);
//! `jounce show NAME` prints it so a user can copy and edit it.

use super::Model;
use crate::diagnostic::ModelError;

/// (name, TOML text) of every preset, in the order `jounce presets` lists them.
pub const PRESETS: &[(&str, &str)] = &[
    ("sdof-base", include_str!("presets/sdof-base.toml")),
    ("quarter-car", include_str!("presets/quarter-car.toml")),
    ("bounce-pitch", include_str!("presets/bounce-pitch.toml")),
    ("half-car", include_str!("presets/half-car.toml")),
    ("full-car-7dof", include_str!("presets/full-car-7dof.toml")),
    (
        "full-car-10dof",
        include_str!("presets/full-car-10dof.toml"),
    ),
    ("golden-car", include_str!("presets/golden-car.toml")),
    ("mkbg", include_str!("presets/mkbg.toml")),
    (
        "full-car-7dof-nonlinear",
        include_str!("presets/full-car-7dof-nonlinear.toml"),
    ),
];

/// Name and one-line description of a preset.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PresetInfo {
    /// Preset name.
    pub name: &'static str,
    /// The `[model] description` of its file.
    pub description: String,
}

/// The TOML text of a preset.
pub fn source(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// Names of all presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Assemble a preset.
pub fn load(name: &str) -> Option<Result<Model, ModelError>> {
    source(name).map(|src| {
        let m = Model::from_toml(src)?;
        Ok(if m.name.is_empty() {
            m.with_name(name)
        } else {
            m
        })
    })
}

/// Every preset with its description.
pub fn list() -> Vec<PresetInfo> {
    PRESETS
        .iter()
        .map(|(name, src)| PresetInfo {
            name,
            description: super::VehicleSpec::from_toml(src)
                .ok()
                .and_then(|s| s.model.description)
                .unwrap_or_default(),
        })
        .collect()
}
