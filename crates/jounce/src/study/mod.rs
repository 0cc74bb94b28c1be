//! Studies: one typed request and one result per analysis. A front end (CLI, Python, report,
//! web explorer) parses its inputs into a request, calls `run` once and hands the result to a
//! writer; nothing a second front end would have to copy lives outside this module.
//!
//! Every result is plain data (`Serialize`) and implements [`Tabular`], so one writer per format
//! serves every study. Requests take typed values (parse strings with the `FromStr` impls of
//! the road, excitation and parameter types); errors are [`crate::Error`], naming request fields.

pub mod comfort;
pub mod duffing;
pub mod excite;
pub mod frf;
pub mod hb;
pub mod limits;
pub mod matrices;
pub mod modes;
pub mod random;
pub mod report;
pub mod road;
pub mod simulate;
pub mod statics;
pub mod sweep;
pub mod sweep_sine;
pub mod table;

pub use table::{Column, Display, Meta, PlotHint, Table, Tabular, Values};

use crate::error::{Error, Result};
use crate::model::Model;

/// Refuse a nonlinear model without a static equilibrium: its K and C are meant to be the
/// linearisation about one, and are instead the tangents at the file's geometry. A model with
/// `allow_rigid_body_modes` legitimately has none and is let through (linearised about the
/// file's geometry, as documented).
pub(crate) fn require_linearisation(model: &Model, study: &str) -> Result<()> {
    if model.is_nonlinear() && !model.allow_rigid_body_modes() {
        refuse_without_equilibrium(
            model,
            format!("{study} uses the linearisation about the static equilibrium"),
        )?;
    }
    Ok(())
}

/// Refuse any model without a static equilibrium (but a rigid-body one): a simulation starts at
/// rest in it and reports deviations from it; from the file's geometry the model would fall.
pub(crate) fn require_static_start(model: &Model) -> Result<()> {
    if !model.allow_rigid_body_modes() {
        refuse_without_equilibrium(
            model,
            "a simulation starts at rest in the static equilibrium",
        )?;
    }
    Ok(())
}

fn refuse_without_equilibrium(model: &Model, context: impl Into<String>) -> Result<()> {
    model
        .require_equilibrium()
        .map(|_| ())
        .map_err(|e| Error::Context {
            context: context.into(),
            source: Box::new(Error::Statics(e)),
        })
}
