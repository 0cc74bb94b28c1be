//! Vehicle-domain helpers on top of the analyses: corners found from a model's topology and their
//! ride estimates ([`corners`]), named ride gains per corner for the frequency response
//! ([`gains`]), the International Roughness Index, the golden car driven over a profile
//! ([`iri`]), and parameter edits and families ([`params`]: `susp.damping`, `damping-ratio`).
//!
//! This layer sits above `model`, `modal`, `frequency`, `road` and `time` and nothing below
//! depends on it (`tools/module-cycles.py` checks the module graph).

pub mod corners;
pub mod gains;
pub mod iri;
pub mod params;
