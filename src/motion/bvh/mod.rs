//! BVH (Biovision Hierarchy) text in and out: the only place degrees exist.
//!
//! [`parse`] / [`parse_bytes`] turn a file into a [`crate::Clip`] (rotations
//! in radians) plus warnings; every error names file, line and column.
//! [`write`] turns a clip back into text that parses to the same values
//! within 1e-6. The notes at the top of `parse.rs` and `write.rs` record the
//! decisions on encodings, line structure, frame counts and number format.

mod error;
mod hierarchy;
mod lex;
mod parse;
mod write;

pub use error::{BvhError, BvhErrorKind, BvhWarning, BvhWarningKind, LimitKind};
pub use parse::{
    parse, parse_bytes, parse_bytes_with_limits, parse_with_limits, ParseLimits, ParsedBvh,
    MIN_FRAME_TIME_SECS,
};
pub use write::write;
