//! The `HIERARCHY` section: one or more `ROOT` blocks of nested `JOINT`s and
//! `End Site`s, each with an `OFFSET` and (joints only) a `CHANNELS` list.
//!
//! Read with an explicit stack instead of recursion, so a hostile file with
//! deep nesting cannot overflow the call stack (the Worker has a small one).
//! Keywords are matched case-insensitively (`Joint`, `End site` occur in the
//! wild). A joint's name is the rest of its line, so names with spaces, `:`,
//! `.` or non-ASCII letters survive intact.

use super::error::{BvhErrorKind, BvhWarningKind, LimitKind};
use super::lex::{parse_finite, Pos, Token};
use super::parse::Reader;
use crate::motion::skeleton::{Channel, Joint};
use std::collections::HashMap;

/// One open `{ ... }` block.
struct Open {
    /// The joint this block belongs to; `None` for an `End Site`.
    joint: Option<usize>,
    /// Index of the joint an End Site belongs to.
    owner: usize,
    brace: Pos,
    offset: Option<[f64; 3]>,
    has_channels: bool,
}

impl Reader<'_> {
    /// Reads up to and including the `MOTION` keyword.
    pub(crate) fn read_hierarchy(&mut self) -> Result<Vec<Joint>, crate::motion::bvh::BvhError> {
        let first = self.lex.next_token();
        match first {
            Some(t) if t.is("HIERARCHY") => {}
            other => return Err(self.syntax(other, "`HIERARCHY` at the start of the file")),
        }
        let mut joints: Vec<Joint> = Vec::new();
        let mut first_line_of_name: HashMap<String, usize> = HashMap::new();
        loop {
            match self.lex.next_token() {
                Some(t) if t.is("ROOT") => {
                    self.read_root(t, &mut joints, &mut first_line_of_name)?
                }
                Some(t) if t.is("MOTION") && !joints.is_empty() => break,
                Some(t) if t.text == "}" => {
                    return Err(self.error(
                        t.pos,
                        BvhErrorKind::UnbalancedBraces {
                            detail: "`}` closes nothing".into(),
                        },
                    ))
                }
                None if !joints.is_empty() => {
                    return Err(self.error(self.lex.here(), BvhErrorKind::MissingMotion))
                }
                other if joints.is_empty() => return Err(self.syntax(other, "`ROOT`")),
                other => return Err(self.syntax(other, "`ROOT` or `MOTION`")),
            }
        }
        // Frame rows list channels joint by joint in file (depth-first) order.
        let mut first_channel = 0;
        for joint in &mut joints {
            joint.first_channel = first_channel;
            first_channel += joint.channels.len();
        }
        Ok(joints)
    }

    fn read_root(
        &mut self,
        keyword: Token<'_>,
        joints: &mut Vec<Joint>,
        first_line_of_name: &mut HashMap<String, usize>,
    ) -> Result<(), crate::motion::bvh::BvhError> {
        let mut stack = vec![self.open_joint(keyword, None, joints, first_line_of_name)?];
        let mut channel_total: usize = joints.iter().map(|j| j.channels.len()).sum();
        while let Some(top) = stack.last_mut() {
            let Some(token) = self.lex.next_token() else {
                let detail = format!("the file ends while {}", self.unclosed(top, joints));
                return Err(self.error(self.lex.here(), BvhErrorKind::UnbalancedBraces { detail }));
            };
            if token.is("OFFSET") {
                if top.offset.is_some() {
                    return Err(self.syntax(Some(token), "one OFFSET per block"));
                }
                let mut offset = [0.0; 3];
                for v in &mut offset {
                    let t = self.lex.next_token();
                    let t = t.ok_or_else(|| self.syntax(None, "three OFFSET numbers"))?;
                    if is_keyword(t.text) {
                        return Err(self.syntax(Some(t), "three OFFSET numbers"));
                    }
                    *v = parse_finite(t.text, "OFFSET").map_err(|k| self.error(t.pos, k))?;
                }
                let top = stack.last_mut().expect("stack is non-empty in the loop");
                top.offset = Some(offset);
            } else if token.is("CHANNELS") {
                let Some(joint) = top.joint else {
                    return Err(self.syntax(Some(token), "OFFSET or `}` in an End Site"));
                };
                if top.has_channels {
                    return Err(self.syntax(Some(token), "one CHANNELS line per joint"));
                }
                top.has_channels = true;
                let channels = self.read_channels(token, &joints[joint].name, channel_total)?;
                channel_total += channels.len();
                joints[joint].channels = channels;
            } else if token.is("JOINT") {
                let Some(parent) = top.joint else {
                    return Err(self.syntax(Some(token), "OFFSET or `}` in an End Site"));
                };
                let open = self.open_joint(token, Some(parent), joints, first_line_of_name)?;
                stack.push(open);
            } else if token.is("End") {
                let Some(owner) = top.joint else {
                    return Err(self.syntax(Some(token), "OFFSET or `}` in an End Site"));
                };
                match self.lex.next_token() {
                    Some(t) if t.is("Site") => {}
                    other => return Err(self.syntax(other, "`Site` after `End`")),
                }
                let brace = self.expect_open_brace()?;
                stack.push(Open {
                    joint: None,
                    owner,
                    brace,
                    offset: None,
                    has_channels: false,
                });
            } else if token.text == "}" {
                let closed = stack.pop().expect("stack is non-empty in the loop");
                let Some(offset) = closed.offset else {
                    return Err(self.syntax(Some(token), "OFFSET before the block's `}`"));
                };
                match closed.joint {
                    Some(joint) => {
                        joints[joint].offset = offset;
                        if !closed.has_channels {
                            let joint = joints[joint].name.clone();
                            self.warn(closed.brace.line, BvhWarningKind::MissingChannels { joint });
                        }
                    }
                    None if joints[closed.owner].end_site.is_some() => {
                        let joint = joints[closed.owner].name.clone();
                        self.warn(closed.brace.line, BvhWarningKind::ExtraEndSite { joint });
                    }
                    None => joints[closed.owner].end_site = Some(offset),
                }
            } else if token.is("MOTION") || token.is("ROOT") {
                let detail = format!(
                    "`{}` appears while {}",
                    token.text,
                    self.unclosed(top, joints)
                );
                return Err(self.error(token.pos, BvhErrorKind::UnbalancedBraces { detail }));
            } else {
                let expected = if top.joint.is_some() {
                    "OFFSET, CHANNELS, JOINT, End Site or `}`"
                } else {
                    "OFFSET or `}` in an End Site"
                };
                return Err(self.syntax(Some(token), expected));
            }
        }
        Ok(())
    }

    /// After `ROOT` or `JOINT`: the name (rest of the line) and the `{`.
    fn open_joint(
        &mut self,
        keyword: Token<'_>,
        parent: Option<usize>,
        joints: &mut Vec<Joint>,
        first_line_of_name: &mut HashMap<String, usize>,
    ) -> Result<Open, crate::motion::bvh::BvhError> {
        if joints.len() >= self.limits.max_joints {
            let kind = BvhErrorKind::Limit {
                what: LimitKind::Joints,
                limit: self.limits.max_joints as u64,
                found: (joints.len() + 1).to_string(),
            };
            return Err(self.error(keyword.pos, kind));
        }
        let mut name_span: Option<(usize, usize)> = None;
        while let Some(t) = self.lex.peek() {
            if t.pos.line != keyword.pos.line || t.text == "{" || t.text == "}" {
                break;
            }
            self.lex.next_token();
            let start = name_span.map_or(t.pos.byte, |(s, _)| s);
            name_span = Some((start, t.end()));
        }
        let Some((start, end)) = name_span else {
            let end_of_keyword = Pos {
                byte: keyword.end(),
                ..keyword.pos
            };
            let kind = BvhErrorKind::Syntax {
                expected: "a joint name on the same line as the keyword",
                found: "the end of the line".into(),
            };
            return Err(self.error(end_of_keyword, kind));
        };
        let name = self.text[start..end].to_string();
        match first_line_of_name.get(&name) {
            Some(&first_line) => self.warn(
                keyword.pos.line,
                BvhWarningKind::DuplicateJointName {
                    name: name.clone(),
                    first_line,
                },
            ),
            None => {
                first_line_of_name.insert(name.clone(), keyword.pos.line);
            }
        }
        let brace = self.expect_open_brace()?;
        joints.push(Joint {
            name,
            parent,
            offset: [0.0; 3],
            channels: Vec::new(),
            first_channel: 0,
            end_site: None,
        });
        Ok(Open {
            joint: Some(joints.len() - 1),
            owner: joints.len() - 1,
            brace,
            offset: None,
            has_channels: false,
        })
    }

    fn expect_open_brace(&mut self) -> Result<Pos, crate::motion::bvh::BvhError> {
        match self.lex.next_token() {
            Some(t) if t.text == "{" => Ok(t.pos),
            other => Err(self.syntax(other, "`{`")),
        }
    }

    /// `CHANNELS n name...`: exactly `n` known, distinct channel names.
    fn read_channels(
        &mut self,
        keyword: Token<'_>,
        joint: &str,
        channel_total: usize,
    ) -> Result<Vec<Channel>, crate::motion::bvh::BvhError> {
        let count_token = self.lex.next_token();
        let count_token = count_token.ok_or_else(|| self.syntax(None, "a channel count"))?;
        let all_digits = count_token.text.bytes().all(|b| b.is_ascii_digit());
        let declared: u64 = match count_token.text.parse() {
            Ok(n) => n,
            Err(_) if all_digits => u64::MAX,
            Err(_) => {
                let kind = BvhErrorKind::NotANumber {
                    token: super::lex::shorten(count_token.text),
                    what: "channel count",
                };
                return Err(self.error(count_token.pos, kind));
            }
        };
        if declared > 6 {
            let kind = BvhErrorKind::ChannelCount {
                declared: super::lex::shorten(count_token.text),
                problem: "a joint has at most 6 (3 positions, 3 rotations)".into(),
            };
            return Err(self.error(count_token.pos, kind));
        }
        let new_total = channel_total + declared as usize;
        if new_total > self.limits.max_channels {
            let kind = BvhErrorKind::Limit {
                what: LimitKind::Channels,
                limit: self.limits.max_channels as u64,
                found: new_total.to_string(),
            };
            return Err(self.error(keyword.pos, kind));
        }
        let mut channels = Vec::with_capacity(declared as usize);
        for listed in 0..declared {
            let token = self.lex.peek();
            let channel = token.and_then(|t| Channel::from_bvh_name(t.text));
            let Some(channel) = channel else {
                return Err(match token {
                    Some(t) if !is_structure_word(t.text) => self.error(
                        t.pos,
                        BvhErrorKind::UnknownChannel {
                            name: super::lex::shorten(t.text),
                        },
                    ),
                    _ => {
                        let kind = BvhErrorKind::ChannelCount {
                            declared: declared.to_string(),
                            problem: format!("lists only {listed}"),
                        };
                        self.error(keyword.pos, kind)
                    }
                });
            };
            let token = self.lex.next_token().expect("peeked a channel name");
            if channels.contains(&channel) {
                let kind = BvhErrorKind::DuplicateChannel {
                    joint: joint.to_string(),
                    channel: channel.bvh_name(),
                };
                return Err(self.error(token.pos, kind));
            }
            channels.push(channel);
        }
        if let Some(t) = self.lex.peek() {
            if t.pos.line == keyword.pos.line && Channel::from_bvh_name(t.text).is_some() {
                let kind = BvhErrorKind::ChannelCount {
                    declared: declared.to_string(),
                    problem: "the line lists more".into(),
                };
                return Err(self.error(t.pos, kind));
            }
        }
        Ok(channels)
    }

    fn unclosed(&self, open: &Open, joints: &[Joint]) -> String {
        let what = match open.joint {
            Some(j) => format!("joint `{}`", joints[j].name),
            None => format!("the End Site of `{}`", joints[open.owner].name),
        };
        format!(
            "the `{{` on line {} ({what}) is still open",
            open.brace.line
        )
    }
}

/// Words that end a list early (rather than being a misspelt item).
fn is_keyword(word: &str) -> bool {
    [
        "{", "}", "OFFSET", "CHANNELS", "JOINT", "End", "ROOT", "MOTION",
    ]
    .iter()
    .any(|w| word.eq_ignore_ascii_case(w))
}

fn is_structure_word(word: &str) -> bool {
    is_keyword(word) || word.parse::<f64>().is_ok()
}
