//! What can go wrong reading a BVH file, and what is only worth a warning.
//!
//! Every error carries the file name, a 1-based line and a 1-based column
//! counted in characters (not bytes, so non-ASCII joint names do not shift
//! it), and a kind with a stable dotted `code()` that JS and tests match on.

use std::fmt;
use thiserror::Error;

/// A BVH file could not be read. Display: `"{file}:{line}:{column}: {message}"`.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{file}:{line}:{column}: {kind}")]
pub struct BvhError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub kind: BvhErrorKind,
}

impl BvhError {
    pub fn code(&self) -> &'static str {
        self.kind.code()
    }
}

/// The resource a [`crate::motion::bvh::ParseLimits`] bound refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    Joints,
    Channels,
    Frames,
    Values,
}

impl fmt::Display for LimitKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LimitKind::Joints => "joints",
            LimitKind::Channels => "channels",
            LimitKind::Frames => "frames",
            LimitKind::Values => "values (frames x channels)",
        })
    }
}

#[derive(Clone, Debug, PartialEq, Error)]
pub enum BvhErrorKind {
    /// The structure is not BVH: a keyword, name or brace is missing or misplaced.
    #[error("expected {expected}, found {found}")]
    Syntax {
        expected: &'static str,
        found: String,
    },
    #[error("unknown channel name `{name}` (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)")]
    UnknownChannel { name: String },
    #[error("CHANNELS declares {declared} channel(s) but {problem}")]
    ChannelCount { declared: String, problem: String },
    #[error("joint `{joint}` lists channel {channel} twice")]
    DuplicateChannel {
        joint: String,
        channel: &'static str,
    },
    #[error("frame {frame} has {found} value(s) but the hierarchy declares {expected} channel(s)")]
    ValueCount {
        frame: usize,
        expected: usize,
        found: usize,
    },
    #[error("`Frames:` on line {declared_line} declares {declared} frame(s) but the file ends after {found}")]
    FrameCount {
        declared: u64,
        declared_line: usize,
        found: usize,
    },
    #[error("`{token}` is not a number ({what})")]
    NotANumber { token: String, what: &'static str },
    #[error("`{token}` is not a finite number ({what})")]
    NonFinite { token: String, what: &'static str },
    #[error("unbalanced braces: {detail}")]
    UnbalancedBraces { detail: String },
    #[error("the file has no MOTION section (it ends after the hierarchy)")]
    MissingMotion,
    #[error("`Frame Time: {secs}` is not usable: it must be at least {min_secs} seconds")]
    FrameTime { secs: f64, min_secs: f64 },
    #[error("the hierarchy declares no channels at all, so the motion holds no data")]
    NoChannels,
    #[error("too many {what}: {found} exceeds the limit of {limit}")]
    Limit {
        what: LimitKind,
        limit: u64,
        /// As written (or counted), so a 30-digit `Frames:` shows as written.
        found: String,
    },
    #[error("unsupported text encoding: {detail}")]
    Encoding { detail: String },
}

impl BvhErrorKind {
    /// Stable machine-readable code; never renamed once released.
    pub fn code(&self) -> &'static str {
        match self {
            BvhErrorKind::Syntax { .. } => "bvh.syntax",
            BvhErrorKind::UnknownChannel { .. } => "bvh.unknown_channel",
            BvhErrorKind::ChannelCount { .. } => "bvh.channel_count",
            BvhErrorKind::DuplicateChannel { .. } => "bvh.duplicate_channel",
            BvhErrorKind::ValueCount { .. } => "bvh.value_count",
            BvhErrorKind::FrameCount { .. } => "bvh.frame_count",
            BvhErrorKind::NotANumber { .. } => "bvh.not_a_number",
            BvhErrorKind::NonFinite { .. } => "bvh.non_finite",
            BvhErrorKind::UnbalancedBraces { .. } => "bvh.unbalanced_braces",
            BvhErrorKind::MissingMotion => "bvh.missing_motion",
            BvhErrorKind::FrameTime { .. } => "bvh.frame_time",
            BvhErrorKind::NoChannels => "bvh.no_channels",
            BvhErrorKind::Limit { .. } => "bvh.limit",
            BvhErrorKind::Encoding { .. } => "bvh.encoding",
        }
    }
}

/// Something odd that did not stop the file from loading; the UI lists these.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhWarning {
    /// 1-based line the warning is about.
    pub line: usize,
    pub kind: BvhWarningKind,
}

impl fmt::Display for BvhWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.kind)
    }
}

impl BvhWarning {
    pub fn code(&self) -> &'static str {
        self.kind.code()
    }
}

#[derive(Clone, Debug, PartialEq, Error)]
pub enum BvhWarningKind {
    #[error("joint name `{name}` is used again (first on line {first_line}); look-ups by name find the first")]
    DuplicateJointName { name: String, first_line: usize },
    #[error("{lines} non-blank line(s) after the {declared} declared frame(s) were ignored")]
    ExtraData { declared: u64, lines: usize },
    #[error(
        "frame values wrap across lines; read as a stream with each frame starting on a new line"
    )]
    WrappedFrames,
    #[error("the file is not valid UTF-8; invalid bytes were replaced by U+FFFD (only names can be affected: numbers are ASCII)")]
    InvalidUtf8,
    #[error("the file declares 0 frames: only the skeleton was read")]
    NoFrames,
    #[error(
        "`Frame Time: {secs}` is long for motion capture; was frames per second written instead?"
    )]
    LongFrameTime { secs: f64 },
    #[error("joint `{joint}` has no CHANNELS line; read as 0 channels")]
    MissingChannels { joint: String },
    #[error("joint `{joint}` has a second End Site; only the first is kept")]
    ExtraEndSite { joint: String },
}

impl BvhWarningKind {
    pub fn code(&self) -> &'static str {
        match self {
            BvhWarningKind::DuplicateJointName { .. } => "bvh.duplicate_joint_name",
            BvhWarningKind::ExtraData { .. } => "bvh.extra_data",
            BvhWarningKind::WrappedFrames => "bvh.wrapped_frames",
            BvhWarningKind::InvalidUtf8 => "bvh.invalid_utf8",
            BvhWarningKind::NoFrames => "bvh.no_frames",
            BvhWarningKind::LongFrameTime { .. } => "bvh.long_frame_time",
            BvhWarningKind::MissingChannels { .. } => "bvh.missing_channels",
            BvhWarningKind::ExtraEndSite { .. } => "bvh.extra_end_site",
        }
    }
}
