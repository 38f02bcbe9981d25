//! Errors of the questionnaire core. Everything here comes from a file or a
//! user (a design, a result file), so each variant carries where it happened:
//! the file name, and for CSV the line and column.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum StudyError {
    /// A study design failed validation.
    #[error("invalid study design: {reason}")]
    Design { reason: String },
    /// A CSV result file is malformed.
    #[error("{file}:{line}:{column}: {reason}")]
    Csv {
        file: String,
        line: usize,
        column: usize,
        reason: String,
    },
    /// A JSON design or result file is malformed.
    #[error("{file}:{line}:{column}: {reason}")]
    Json {
        file: String,
        line: usize,
        column: usize,
        reason: String,
    },
    /// A response row is well-formed but inconsistent with the study.
    #[error("{file}: {reason}")]
    Response { file: String, reason: String },
    /// A shared study link cannot be read.
    #[error("study link: {reason}")]
    Link { reason: String },
    /// A participant action that the session's state does not allow.
    #[error("session: {reason}")]
    Session { reason: String },
    /// The analysis was asked for something the data cannot give.
    #[error("analysis: {reason}")]
    Analysis { reason: String },
    /// A plot was asked for scales the study does not have.
    #[error("plot: {reason}")]
    Plot { reason: String },
}

impl StudyError {
    /// Stable machine-readable code for JS and the CLI.
    pub fn code(&self) -> &'static str {
        match self {
            StudyError::Design { .. } => "study.design",
            StudyError::Csv { .. } => "study.csv",
            StudyError::Json { .. } => "study.json",
            StudyError::Response { .. } => "study.response",
            StudyError::Link { .. } => "study.link",
            StudyError::Session { .. } => "study.session",
            StudyError::Analysis { .. } => "study.analysis",
            StudyError::Plot { .. } => "study.plot",
        }
    }

    pub(crate) fn json(file: &str, e: &serde_json::Error) -> StudyError {
        StudyError::Json {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            reason: e.to_string(),
        }
    }
}
