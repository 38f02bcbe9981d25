//! Why a share link was refused. Every variant has a stable dotted code
//! (`codec.*`) that the page and the CLI show next to the message.

use thiserror::Error;

#[derive(Clone, Debug, Error, PartialEq)]
pub enum CodecError {
    #[error("the link has no #f= or #r= part")]
    NoFragment,
    #[error("the link's data is not base64url: {reason}")]
    Base64 { reason: String },
    #[error("not a style filter link (wrong magic bytes)")]
    Magic,
    #[error("share format version {found} is not one this program reads (1..={supported})")]
    Version { found: u8, supported: u8 },
    #[error("the link's data is {bytes} bytes; at most {max} are read")]
    Oversized { bytes: usize, max: usize },
    #[error(
        "the link's data inflates to more than {max} bytes (a decompression bomb or not a filter)"
    )]
    InflatesTooLarge { max: usize },
    #[error("the link's data does not inflate: {reason}")]
    Inflate { reason: String },
    #[error("the link's data is cut short while reading {field} (at byte {offset})")]
    Truncated { field: &'static str, offset: usize },
    #[error("{field}: {found} is more than the {max} allowed")]
    TooLarge {
        field: &'static str,
        found: u64,
        max: u64,
    },
    #[error("{field}: not a finite number")]
    NonFinite { field: &'static str },
    #[error("{field}: {reason}")]
    Invalid { field: &'static str, reason: String },
    #[error("{field}: {value:?} is not allowed ({reason})")]
    BadText {
        field: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error("{bytes} bytes follow the end of the filter data")]
    Trailing { bytes: usize },
    #[error("the filter cannot be shared compactly: {reason}")]
    Unsupported { reason: String },
    #[error("the decoded model is unusable: {reason}")]
    Model { reason: String },
}

impl CodecError {
    pub fn code(&self) -> &'static str {
        match self {
            CodecError::NoFragment => "codec.no_fragment",
            CodecError::Base64 { .. } => "codec.base64",
            CodecError::Magic => "codec.magic",
            CodecError::Version { .. } => "codec.version",
            CodecError::Oversized { .. } => "codec.oversized",
            CodecError::InflatesTooLarge { .. } => "codec.oversized",
            CodecError::Inflate { .. } => "codec.inflate",
            CodecError::Truncated { .. } => "codec.truncated",
            CodecError::TooLarge { .. } => "codec.too_large",
            CodecError::NonFinite { .. } => "codec.non_finite",
            CodecError::Invalid { .. } => "codec.invalid",
            CodecError::BadText { .. } => "codec.bad_text",
            CodecError::Trailing { .. } => "codec.trailing",
            CodecError::Unsupported { .. } => "codec.unsupported",
            CodecError::Model { .. } => "codec.model",
        }
    }
}

/// Checks a name or label shown in the page: non-empty, at most
/// `max_bytes`, no control characters and none of `<>&"'` so it can never
/// read as markup even where someone forgets to show it as text.
pub fn check_text(field: &'static str, value: &str, max_bytes: usize) -> Result<(), CodecError> {
    let bad = |reason| {
        Err(CodecError::BadText {
            field,
            value: value.chars().take(80).collect(),
            reason,
        })
    };
    if value.is_empty() {
        return bad("empty");
    }
    if value.len() > max_bytes {
        return bad("too long");
    }
    if value.chars().any(char::is_control) {
        return bad("control characters");
    }
    if value
        .chars()
        .any(|c| matches!(c, '<' | '>' | '&' | '"' | '\''))
    {
        return bad("markup characters");
    }
    Ok(())
}
