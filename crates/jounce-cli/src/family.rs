//! `--vary`: parameter families (S0's figures), one model per value, through
//! [`jounce::ride::params::Family`]; family errors with the CLI's flag.

use jounce::ride::params::{Family, ParamError, PATHS_HELP};
use jounce::Model;

use crate::io::CliError;

/// `KEY=v1,v2,…` → one model per value, tagged `KEY=v`.
pub fn variants(arg: &str, model: &Model, vary: &str) -> Result<Vec<(String, Model)>, CliError> {
    let family: Family = vary.parse().map_err(|e| error(&e, arg))?;
    family.variants(model).map_err(|e| error(&e, arg))
}

/// A family error as the CLI writes it (`--vary` in place of the library's field).
pub fn error(e: &ParamError, arg: &str) -> CliError {
    CliError::new(match e {
        ParamError::Syntax => {
            "error: --vary takes KEY=v1,v2,… e.g. damping-ratio=0.1,0.3,0.5".to_string()
        }
        ParamError::NoValues => format!("error: --vary: {e}"),
        ParamError::Unknown(_) => format!("error: --vary: {e}\n  = help: {PATHS_HELP}"),
        ParamError::Model { key, value, source } => format!(
            "{arg}: error: with --vary {key}={value}: {}",
            source.message
        ),
        _ => format!("error: --vary {e}"),
    })
}
