//! The crate error. Each module has its own error enum with context; this
//! enum wraps them and gives JS and the CLI a stable dotted `code()`.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum Error {
    /// A parameter set failed validation before any work started.
    #[error("invalid parameter {name}: {reason}")]
    Param { name: &'static str, reason: String },
    #[error(transparent)]
    Gp(#[from] crate::gp::GpError),
}

impl Error {
    /// Stable machine-readable code, e.g. `param.invalid`.
    pub fn code(&self) -> &'static str {
        match self {
            Error::Param { .. } => "param.invalid",
            Error::Gp(e) => e.code(),
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
