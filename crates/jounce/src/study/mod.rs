//! Studies: one typed request and one result per analysis. A front end (CLI, Python, report,
//! web explorer) parses its inputs into a request, calls `run` once and hands the result to a
//! writer; nothing a second front end would have to copy lives outside this module.
//!
//! Every result is plain data (`Serialize`) and implements [`Tabular`], so one writer per format
//! serves every study. Requests take typed values (parse strings with the `FromStr` impls of
//! the road, excitation and parameter types); errors are [`crate::Error`], naming request fields.

pub mod comfort;
pub mod frf;
pub mod limits;
pub mod matrices;
pub mod modes;
pub mod random;
pub mod road;
pub mod simulate;
pub mod statics;
pub mod sweep;
pub mod table;

pub use table::{Column, Display, Meta, PlotHint, Table, Tabular, Values};
