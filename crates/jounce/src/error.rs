//! The crate-level error: one enum for every study, each layer's own error as its source. It
//! sits at the top of the module graph (it names every layer's error type); the input
//! diagnostics it wraps live in [`crate::diagnostic`], the lowest layer.

pub use crate::diagnostic::{line_col, DataError, ModelError};

/// Every way a study ([`crate::study`]) can fail: one enum for the crate, each layer's own error
/// kept as the [`std::error::Error::source`]. Messages name request fields (`speed`, `tracks`),
/// never a front end's flags; a front end maps [`Error::Invalid::field`] to its own argument name.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The model description is invalid (file position in the span).
    #[error(transparent)]
    Model(#[from] crate::diagnostic::ModelError),
    /// A text input (profile, recording, spectrum table) is malformed.
    #[error(transparent)]
    Data(#[from] crate::diagnostic::DataError),
    /// A request value is invalid: `field` names it, `message` says why, `help` gives the fix.
    #[error("{field}: {message}")]
    Invalid {
        /// The request field (snake_case, as in the request struct).
        field: String,
        /// What is wrong with it.
        message: String,
        /// How to fix it.
        help: Option<String>,
    },
    /// A parameter path, family or edit is invalid.
    #[error(transparent)]
    Param(#[from] crate::ride::params::ParamError),
    /// A quantity string could not be read.
    #[error(transparent)]
    Unit(#[from] crate::units::UnitError),
    /// Modal analysis failed.
    #[error("modal analysis failed: {0}")]
    Modal(#[from] crate::modal::ModalError),
    /// Frequency response failed.
    #[error(transparent)]
    Frequency(#[from] crate::frequency::FrfError),
    /// Time-domain simulation failed.
    #[error(transparent)]
    Simulation(#[from] crate::time::integrators::SimError),
    /// Exact (Lyapunov) covariance failed.
    #[error(transparent)]
    Covariance(#[from] crate::spectral::covariance::CovarianceError),
    /// A road spectrum, synthesis, shape, profile or profile analysis failed.
    #[error(transparent)]
    Road(#[from] crate::road::RoadError),
    /// The PSD estimate of a profile failed.
    #[error(transparent)]
    Welch(#[from] crate::spectral::welch::WelchError),
    /// The IRI of a profile failed.
    #[error(transparent)]
    Iri(#[from] crate::ride::iri::IriError),
    /// The model has no static equilibrium.
    #[error(transparent)]
    Statics(#[from] crate::model::statics::NoEquilibrium),
    /// A result that would hold non-finite or untrustworthy numbers (a study never returns
    /// NaN or ±∞ as an answer): what went wrong and the likely cause.
    #[error("{message}")]
    Unreliable {
        /// What is not finite (or not trustworthy), where.
        message: String,
        /// The likely cause and the fix.
        help: String,
    },
    /// A failure with the study's context (what it was doing) around the cause.
    #[error("{context}: {source}")]
    Context {
        /// What the study was doing.
        context: String,
        /// Why it failed.
        #[source]
        source: Box<Error>,
    },
}

impl Error {
    /// A bad request value.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
            help: None,
        }
    }

    /// A bad request value with the fix.
    pub fn invalid_with_help(
        field: impl Into<String>,
        message: impl Into<String>,
        help: impl Into<String>,
    ) -> Self {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
            help: Some(help.into()),
        }
    }

    /// Wrap with what the study was doing.
    pub fn context(self, context: impl Into<String>) -> Self {
        Error::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }

    /// The fix, if this error (or its innermost cause) carries one.
    pub fn help(&self) -> Option<&str> {
        match self {
            Error::Model(e) => e.help.as_deref(),
            Error::Data(e) => e.help.as_deref(),
            Error::Invalid { help, .. } => help.as_deref(),
            Error::Unreliable { help, .. } => Some(help),
            Error::Context { source, .. } => source.help(),
            _ => None,
        }
    }
}

impl From<crate::diagnostic::InvalidInput> for Error {
    fn from(e: crate::diagnostic::InvalidInput) -> Self {
        Error::Invalid {
            field: e.field,
            message: e.message,
            help: e.help,
        }
    }
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
