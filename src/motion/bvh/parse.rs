//! Entry points, limits, and the `MOTION` section.
//!
//! Decisions (the BVH "spec" is a 1990s Biovision note; these follow what
//! real exporters write):
//! - Text is UTF-8; a UTF-8 byte-order mark is skipped. Invalid UTF-8 is
//!   decoded lossily with a warning rather than refused: numbers and
//!   keywords are ASCII, so only a joint name can be affected, and a name
//!   with a replacement character is better than no file. UTF-16 is refused
//!   with a clear error (it would otherwise look like garbage).
//! - Each frame starts on a new line. If the first frame fits on its line,
//!   the file is line-structured and every other line must hold exactly one
//!   frame, so a short or long line is reported at that line. If the first
//!   frame spills onto more lines, values are read as a stream (warning),
//!   still requiring each frame to start on a fresh line.
//! - Fewer frames than `Frames:` declares is an error. More lines after the
//!   declared frames are ignored with a warning: readers that stop at
//!   `Frames:` see the same clip we do.
//! - `Frame Time:` must be at least [`MIN_FRAME_TIME_SECS`]; 0 or tiny values
//!   would make fps infinite downstream.

use super::error::{BvhError, BvhErrorKind, BvhWarning, BvhWarningKind, LimitKind};
use super::lex::{parse_finite, shorten, words, Lexer, Lines, Pos, Token};
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;

/// 10 kHz; optical mocap runs at 30 to 1000 Hz.
pub const MIN_FRAME_TIME_SECS: f64 = 1e-4;

/// Bounds on the work one file may cause. The defaults are far above any
/// real capture (the largest shared clip has 22 joints, 132 channels and
/// 6,000 frames) and keep a hostile file from allocating gigabytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseLimits {
    pub max_joints: usize,
    /// Total channels over all joints: the width of a frame row.
    pub max_channels: usize,
    pub max_frames: u64,
    /// Frames x channels.
    pub max_values: u64,
}

impl Default for ParseLimits {
    fn default() -> Self {
        ParseLimits {
            max_joints: 1_000,
            max_channels: 6_000,
            max_frames: 1_000_000,
            max_values: 50_000_000,
        }
    }
}

/// A parsed file: the clip, plus what was odd about it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParsedBvh {
    pub clip: Clip,
    pub warnings: Vec<BvhWarning>,
}

/// Parses BVH text with [`ParseLimits::default`]. `file_name` names the clip
/// and prefixes every error.
pub fn parse(file_name: &str, text: &str) -> Result<ParsedBvh, BvhError> {
    parse_with_limits(file_name, text, &ParseLimits::default())
}

/// Parses raw file bytes (see the module notes on encodings).
pub fn parse_bytes(file_name: &str, bytes: &[u8]) -> Result<ParsedBvh, BvhError> {
    parse_bytes_with_limits(file_name, bytes, &ParseLimits::default())
}

pub fn parse_bytes_with_limits(
    file_name: &str,
    bytes: &[u8],
    limits: &ParseLimits,
) -> Result<ParsedBvh, BvhError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return Err(BvhError {
            file: file_name.to_string(),
            line: 1,
            column: 1,
            kind: BvhErrorKind::Encoding {
                detail:
                    "the file is UTF-16 (it starts with a UTF-16 byte-order mark); save it as UTF-8"
                        .into(),
            },
        });
    }
    match std::str::from_utf8(bytes) {
        Ok(text) => parse_with_limits(file_name, text, limits),
        Err(e) => {
            let valid = &bytes[..e.valid_up_to()];
            let line = 1 + valid.iter().filter(|&&b| b == b'\n').count();
            let text = String::from_utf8_lossy(bytes);
            let mut parsed = parse_with_limits(file_name, &text, limits)?;
            parsed.warnings.insert(
                0,
                BvhWarning {
                    line,
                    kind: BvhWarningKind::InvalidUtf8,
                },
            );
            Ok(parsed)
        }
    }
}

pub fn parse_with_limits(
    file_name: &str,
    text: &str,
    limits: &ParseLimits,
) -> Result<ParsedBvh, BvhError> {
    // A BOM-prefixed `&str` (the caller decoded it) reads like one without.
    let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
    let mut reader = Reader {
        file: file_name,
        text,
        lex: Lexer::new(text),
        limits,
        warnings: Vec::new(),
    };
    let joints = reader.read_hierarchy()?;
    let skeleton = Skeleton { joints };
    let (frame_time_secs, values) = reader.read_motion(&skeleton)?;
    Ok(ParsedBvh {
        clip: Clip {
            name: file_name.to_string(),
            skeleton,
            frame_time_secs,
            values,
        },
        warnings: reader.warnings,
    })
}

/// Parser state shared by the hierarchy and motion readers.
pub(crate) struct Reader<'a> {
    pub file: &'a str,
    pub text: &'a str,
    pub lex: Lexer<'a>,
    pub limits: &'a ParseLimits,
    pub warnings: Vec<BvhWarning>,
}

impl<'a> Reader<'a> {
    pub fn error(&self, pos: Pos, kind: BvhErrorKind) -> BvhError {
        BvhError {
            file: self.file.to_string(),
            line: pos.line,
            column: pos.column(self.text),
            kind,
        }
    }

    /// "expected X, found Y" at `found` (or at the end of the file).
    pub fn syntax(&self, found: Option<Token<'_>>, expected: &'static str) -> BvhError {
        match found {
            Some(t) => self.error(
                t.pos,
                BvhErrorKind::Syntax {
                    expected,
                    found: format!("`{}`", shorten(t.text)),
                },
            ),
            None => self.error(
                self.lex.here(),
                BvhErrorKind::Syntax {
                    expected,
                    found: "the end of the file".into(),
                },
            ),
        }
    }

    pub fn warn(&mut self, line: usize, kind: BvhWarningKind) {
        self.warnings.push(BvhWarning { line, kind });
    }

    /// `Frames: N`, `Frame Time: T`, then the frame rows. Rotations are
    /// converted from degrees to radians here, the only place they enter.
    fn read_motion(&mut self, skeleton: &Skeleton) -> Result<(f64, Vec<f64>), BvhError> {
        let width = skeleton.channel_count();
        if width == 0 {
            return Err(self.error(self.lex.here(), BvhErrorKind::NoChannels));
        }
        let frames_token = self.value_after_label("Frames:", "`Frames:`")?;
        let declared: u64 = match frames_token.text.parse() {
            Ok(n) => n,
            Err(_) if frames_token.text.bytes().all(|b| b.is_ascii_digit()) => u64::MAX,
            Err(_) => {
                let kind = BvhErrorKind::NotANumber {
                    token: shorten(frames_token.text),
                    what: "frame count",
                };
                return Err(self.error(frames_token.pos, kind));
            }
        };
        if declared > self.limits.max_frames {
            let kind = BvhErrorKind::Limit {
                what: LimitKind::Frames,
                limit: self.limits.max_frames,
                found: shorten(frames_token.text),
            };
            return Err(self.error(frames_token.pos, kind));
        }
        let total = declared.saturating_mul(width as u64);
        if total > self.limits.max_values {
            let kind = BvhErrorKind::Limit {
                what: LimitKind::Values,
                limit: self.limits.max_values,
                found: total.to_string(),
            };
            return Err(self.error(frames_token.pos, kind));
        }
        let time_token = self.value_after_label("FrameTime:", "`Frame Time:`")?;
        let frame_time_secs = parse_finite(time_token.text, "frame time")
            .map_err(|k| self.error(time_token.pos, k))?;
        if frame_time_secs < MIN_FRAME_TIME_SECS {
            let kind = BvhErrorKind::FrameTime {
                secs: frame_time_secs,
                min_secs: MIN_FRAME_TIME_SECS,
            };
            return Err(self.error(time_token.pos, kind));
        }
        if frame_time_secs >= 1.0 {
            self.warn(
                time_token.pos.line,
                BvhWarningKind::LongFrameTime {
                    secs: frame_time_secs,
                },
            );
        }
        if declared == 0 {
            self.warn(frames_token.pos.line, BvhWarningKind::NoFrames);
        }
        let after_time = Pos {
            byte: time_token.end(),
            ..time_token.pos
        };
        let is_rotation: Vec<bool> = skeleton
            .joints
            .iter()
            .flat_map(|j| j.channels.iter().map(|c| c.is_rotation()))
            .collect();
        let frames = FrameShape {
            declared,
            declared_line: frames_token.pos.line,
            is_rotation: &is_rotation,
        };
        let values = self.read_frames(after_time, &frames)?;
        Ok((frame_time_secs, values))
    }

    /// Reads a label that exporters split or glue differently (`Frames:`,
    /// `Frames :`, `Frame Time:`, `Frame Time:0.033`) and returns the token
    /// of the value after it. `label` is spelt without spaces.
    fn value_after_label(
        &mut self,
        label: &str,
        shown: &'static str,
    ) -> Result<Token<'a>, BvhError> {
        let mut seen = String::new();
        loop {
            let token = self.lex.next_token();
            let token = token.ok_or_else(|| self.syntax(None, shown))?;
            let combined = format!("{seen}{}", token.text);
            let matched = combined
                .get(..label.len().min(combined.len()))
                .is_some_and(|head| label[..head.len()].eq_ignore_ascii_case(head));
            if !matched {
                return Err(self.syntax(Some(token), shown));
            }
            if combined.len() > label.len() {
                let glued = label.len() - seen.len();
                return Ok(Token {
                    text: &token.text[glued..],
                    pos: Pos {
                        byte: token.pos.byte + glued,
                        ..token.pos
                    },
                });
            }
            seen = combined;
            if seen.len() == label.len() {
                let value = self.lex.next_token();
                return value.ok_or_else(|| self.syntax(None, "a number after the label"));
            }
        }
    }

    fn read_frames(&mut self, start: Pos, shape: &FrameShape<'_>) -> Result<Vec<f64>, BvhError> {
        let width = shape.is_rotation.len();
        // Each value takes at least two bytes ("0 "), so the text bounds the
        // allocation however large `Frames:` claims to be.
        let remaining = self.text.len().saturating_sub(start.byte);
        let capacity =
            (shape.declared.saturating_mul(width as u64) as usize).min(remaining / 2 + 1);
        let mut values: Vec<f64> = Vec::with_capacity(capacity);
        let mut lines = Lines::from(self.text, start);
        // The rest of the `Frame Time:` line must be empty.
        if let Some(first) = lines.next() {
            if let Some((offset, word)) = words(first.rest).next() {
                let pos = line_pos(&first, offset);
                let kind = BvhErrorKind::Syntax {
                    expected: "a line break after the frame time",
                    found: format!("`{}`", shorten(word)),
                };
                return Err(self.error(pos, kind));
            }
        }
        let mut frames_read: u64 = 0;
        let mut filled = 0usize;
        let mut frame_start_line = 0;
        let mut line_structured: Option<bool> = None;
        // Where "the file ends": the end of the last non-blank line.
        let mut last_line_end = start;
        for line in lines.by_ref() {
            let line_end = line_pos(&line, line.rest.len());
            if !is_blank(line.rest) {
                last_line_end = line_end;
            }
            if frames_read == shape.declared {
                let extra =
                    usize::from(!is_blank(line.rest)) + lines.filter(|l| !is_blank(l.rest)).count();
                if extra > 0 {
                    let kind = BvhWarningKind::ExtraData {
                        declared: shape.declared,
                        lines: extra,
                    };
                    self.warn(line.number, kind);
                }
                return Ok(values);
            }
            let mut tokens = words(line.rest);
            while let Some((offset, word)) = tokens.next() {
                if filled == 0 {
                    frame_start_line = line.number;
                }
                if filled == width {
                    let kind = BvhErrorKind::ValueCount {
                        frame: frames_read as usize + 1,
                        expected: width,
                        found: width + 1 + tokens.count(),
                    };
                    return Err(self.error(line_pos(&line, offset), kind));
                }
                let v = parse_finite(word, "frame value")
                    .map_err(|k| self.error(line_pos(&line, offset), k))?;
                values.push(if shape.is_rotation[filled] {
                    v.to_radians()
                } else {
                    v
                });
                filled += 1;
            }
            if filled == width {
                filled = 0;
                frames_read += 1;
                line_structured.get_or_insert(frame_start_line == line.number);
            } else if filled > 0 {
                match line_structured {
                    Some(true) => {
                        let kind = BvhErrorKind::ValueCount {
                            frame: frames_read as usize + 1,
                            expected: width,
                            found: filled,
                        };
                        return Err(self.error(line_end, kind));
                    }
                    Some(false) => {}
                    None => {
                        line_structured = Some(false);
                        self.warn(line.number, BvhWarningKind::WrappedFrames);
                    }
                }
            }
        }
        if filled > 0 {
            let kind = BvhErrorKind::ValueCount {
                frame: frames_read as usize + 1,
                expected: width,
                found: filled,
            };
            return Err(self.error(last_line_end, kind));
        }
        if frames_read < shape.declared {
            let kind = BvhErrorKind::FrameCount {
                declared: shape.declared,
                declared_line: shape.declared_line,
                found: frames_read as usize,
            };
            return Err(self.error(last_line_end, kind));
        }
        Ok(values)
    }
}

struct FrameShape<'s> {
    declared: u64,
    declared_line: usize,
    /// One entry per channel of a frame row.
    is_rotation: &'s [bool],
}

fn line_pos(line: &super::lex::Line<'_>, offset_in_rest: usize) -> Pos {
    Pos {
        line: line.number,
        line_start: line.start,
        byte: line.rest_start + offset_in_rest,
    }
}

fn is_blank(s: &str) -> bool {
    words(s).next().is_none()
}
