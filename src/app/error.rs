//! The crate error. Each module has its own error enum with context; this
//! enum wraps them and gives JS and the CLI a stable dotted `code()`.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum Error {
    /// A parameter set failed validation before any work started.
    #[error("invalid parameter {name}: {reason}")]
    Param { name: &'static str, reason: String },
    #[error(transparent)]
    Bvh(#[from] crate::motion::bvh::BvhError),
    #[error(transparent)]
    Features(#[from] crate::features::FeatureError),
    /// Questionnaire design, result files, analysis or plots.
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
    #[error(transparent)]
    Mgpm(#[from] crate::align::mgpm::MgpmError),
    #[error(transparent)]
    Gp(#[from] crate::gp::GpError),
    #[error(transparent)]
    Filter(#[from] crate::filter::FilterError),
    /// The app session: unknown ids, unreadable filter files.
    #[error(transparent)]
    Workspace(#[from] crate::app::workspace::WorkspaceError),
    /// Share links and QR codes.
    #[error(transparent)]
    Codec(#[from] crate::codec::CodecError),
    /// A frame rate or speed factor the retimer cannot use.
    #[error(transparent)]
    Retime(#[from] crate::motion::retime::RetimeError),
}

impl Error {
    /// Stable machine-readable code, e.g. `param.invalid`.
    pub fn code(&self) -> &'static str {
        match self {
            Error::Param { .. } => "param.invalid",
            Error::Bvh(e) => e.code(),
            Error::Features(e) => e.code(),
            Error::Study(e) => e.code(),
            Error::Mgpm(e) => e.code(),
            Error::Gp(e) => e.code(),
            Error::Filter(e) => e.code(),
            Error::Workspace(e) => e.code(),
            Error::Codec(e) => e.code(),
            Error::Retime(e) => e.code(),
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
