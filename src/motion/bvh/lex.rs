//! Tokens with positions, and number parsing, shared by the hierarchy and
//! motion readers.
//!
//! Line breaks are `\n`, `\r\n` or a lone `\r` (old Mac exporters), counted
//! the same way everywhere so line numbers in errors match any editor.
//! Columns are computed only when an error or warning needs one: a hostile
//! file with one enormous line must not make every token cost O(line length).

use super::error::BvhErrorKind;

/// Where a token starts: enough to compute a line and a character column later.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Pos {
    /// 1-based line number.
    pub line: usize,
    /// Byte offset where that line starts.
    pub line_start: usize,
    /// Byte offset of the token (or of the point the message is about).
    pub byte: usize,
}

impl Pos {
    /// 1-based column in characters.
    pub fn column(&self, text: &str) -> usize {
        text.get(self.line_start..self.byte)
            .map_or(1, |prefix| prefix.chars().count() + 1)
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Token<'a> {
    pub text: &'a str,
    pub pos: Pos,
}

impl<'a> Token<'a> {
    pub fn is(&self, keyword: &str) -> bool {
        self.text.eq_ignore_ascii_case(keyword)
    }

    /// Byte offset just past the token.
    pub fn end(&self) -> usize {
        self.pos.byte + self.text.len()
    }
}

/// Whitespace-separated tokens; `{` and `}` are tokens of their own even
/// when glued to a word (`Hips{`), as some exporters write them that way.
pub(crate) struct Lexer<'a> {
    text: &'a str,
    byte: usize,
    line: usize,
    line_start: usize,
    peeked: Option<Option<Token<'a>>>,
}

impl<'a> Lexer<'a> {
    pub fn new(text: &'a str) -> Self {
        Lexer {
            text,
            byte: 0,
            line: 1,
            line_start: 0,
            peeked: None,
        }
    }

    pub fn peek(&mut self) -> Option<Token<'a>> {
        if self.peeked.is_none() {
            let token = self.scan();
            self.peeked = Some(token);
        }
        self.peeked.flatten()
    }

    pub fn next_token(&mut self) -> Option<Token<'a>> {
        match self.peeked.take() {
            Some(token) => token,
            None => self.scan(),
        }
    }

    /// Where the lexer stands (after the last token taken, or at the end of
    /// the text). Only meaningful when nothing is peeked.
    pub fn here(&self) -> Pos {
        Pos {
            line: self.line,
            line_start: self.line_start,
            byte: self.byte,
        }
    }

    fn scan(&mut self) -> Option<Token<'a>> {
        let bytes = self.text.as_bytes();
        // Skip whitespace, tracking line breaks.
        while self.byte < bytes.len() {
            match bytes[self.byte] {
                b'\n' => self.new_line(self.byte + 1),
                b'\r' => {
                    if bytes.get(self.byte + 1) != Some(&b'\n') {
                        self.new_line(self.byte + 1);
                    } else {
                        self.byte += 1;
                    }
                }
                b' ' | b'\t' | 0x0b | 0x0c => self.byte += 1,
                b if b < 0x80 => break,
                _ => match self.text[self.byte..].chars().next() {
                    Some(c) if c.is_whitespace() => self.byte += c.len_utf8(),
                    _ => break,
                },
            }
        }
        if self.byte >= bytes.len() {
            return None;
        }
        let start = self.byte;
        let pos = self.here();
        if matches!(bytes[start], b'{' | b'}') {
            self.byte += 1;
        } else {
            for (offset, c) in self.text[start..].char_indices() {
                if c.is_whitespace() || c == '{' || c == '}' {
                    self.byte = start + offset;
                    break;
                }
                self.byte = start + offset + c.len_utf8();
            }
        }
        Some(Token {
            text: &self.text[start..self.byte],
            pos,
        })
    }

    fn new_line(&mut self, next_line_start: usize) {
        self.line += 1;
        self.line_start = next_line_start;
        self.byte = next_line_start;
    }
}

/// One line of the text, without its terminator.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line<'a> {
    pub number: usize,
    pub start: usize,
    /// The part of the line still to read (all of it but for the first line
    /// handed out, which may start mid-line).
    pub rest: &'a str,
    pub rest_start: usize,
}

/// Lines from a byte offset on, numbered consistently with [`Lexer`].
pub(crate) struct Lines<'a> {
    text: &'a str,
    byte: usize,
    number: usize,
    line_start: usize,
}

impl<'a> Lines<'a> {
    /// Start at `pos` (mid-line is fine: the first line is its remainder).
    pub fn from(text: &'a str, pos: Pos) -> Self {
        Lines {
            text,
            byte: pos.byte,
            number: pos.line,
            line_start: pos.line_start,
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        let bytes = self.text.as_bytes();
        if self.byte > bytes.len() || (self.byte == bytes.len() && self.byte != self.line_start) {
            return None;
        }
        if self.byte == bytes.len() {
            // The final line, empty: yield it once so end-of-file positions exist.
            self.byte += 1;
            return Some(Line {
                number: self.number,
                start: self.line_start,
                rest: "",
                rest_start: bytes.len(),
            });
        }
        let rest_start = self.byte;
        let end = bytes[rest_start..]
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .map_or(bytes.len(), |i| rest_start + i);
        let line = Line {
            number: self.number,
            start: self.line_start,
            rest: &self.text[rest_start..end],
            rest_start,
        };
        let next_start = match bytes.get(end) {
            None => bytes.len() + 1,
            Some(b'\r') if bytes.get(end + 1) == Some(&b'\n') => end + 2,
            Some(_) => end + 1,
        };
        if next_start > bytes.len() {
            self.byte = next_start;
        } else {
            self.byte = next_start;
            self.line_start = next_start;
            self.number += 1;
        }
        Some(line)
    }
}

/// Splits a data line into whitespace-separated words with their byte offsets.
/// Only ASCII whitespace separates values: numbers are ASCII, and anything
/// else glued to a number makes it a non-number, reported with its column.
pub(crate) fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = line.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() && is_ascii_blank(bytes[i]) {
            i += 1;
        }
        if i >= bytes.len() {
            return None;
        }
        let start = i;
        while i < bytes.len() && !is_ascii_blank(bytes[i]) {
            i += 1;
        }
        // Blank bytes are ASCII, so `start..i` is on char boundaries.
        Some((start, &line[start..i]))
    })
}

fn is_ascii_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | 0x0b | 0x0c)
}

/// A finite `f64`. Accepts what Rust's parser does (`.0083333`, `1E-16`,
/// `+3`, `5.`); `nan`, `inf` and exporter spellings such as `-1.#IND` or
/// `1.#QNAN` are reported as non-finite rather than as garbage.
pub(crate) fn parse_finite(token: &str, what: &'static str) -> Result<f64, BvhErrorKind> {
    if let Some(v) = parse_plain_decimal(token.as_bytes()) {
        return Ok(v);
    }
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(BvhErrorKind::NonFinite {
            token: shorten(token),
            what,
        }),
        Err(_) => {
            let lower = token.to_ascii_lowercase();
            let body = lower.trim_start_matches(['+', '-']);
            let msvc_spelling = body.split_once('#').is_some_and(|(head, tail)| {
                head.bytes().all(|b| b.is_ascii_digit() || b == b'.')
                    && ["ind", "qnan", "snan", "inf"]
                        .iter()
                        .any(|w| tail.starts_with(w))
            });
            if body.starts_with("nan(") || msvc_spelling {
                Err(BvhErrorKind::NonFinite {
                    token: shorten(token),
                    what,
                })
            } else {
                Err(BvhErrorKind::NotANumber {
                    token: shorten(token),
                    what,
                })
            }
        }
    }
}

/// Clinger's fast path for the short decimals that make up nearly all BVH
/// data (`-12.5`, `0.000322201`, `5.1072e-06`): with at most 15 significant
/// digits and a net power of ten within 10^±22, mantissa and power are exact
/// `f64`s and one correctly rounded multiply or divide gives exactly what
/// `str::parse` would, about twice as fast. Anything else returns `None`.
fn parse_plain_decimal(bytes: &[u8]) -> Option<f64> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let (negative, digits) = match bytes.first()? {
        b'-' => (true, &bytes[1..]),
        b'+' => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    let mut mantissa: u64 = 0;
    let mut significant = 0usize;
    let mut decimals = 0usize;
    let mut seen_digit = false;
    let mut seen_point = false;
    let mut exponent_at = None;
    for (i, &b) in digits.iter().enumerate() {
        match b {
            b'0'..=b'9' => {
                seen_digit = true;
                mantissa = mantissa * 10 + u64::from(b - b'0');
                if mantissa != 0 {
                    significant += 1;
                }
                if seen_point {
                    decimals += 1;
                }
                if significant > 15 || decimals > 22 {
                    return None;
                }
            }
            b'.' if !seen_point => seen_point = true,
            b'e' | b'E' => {
                exponent_at = Some(i);
                break;
            }
            _ => return None,
        }
    }
    if !seen_digit {
        return None;
    }
    let mut power = -(decimals as i64);
    if let Some(i) = exponent_at {
        let (sign, rest) = match digits.get(i + 1)? {
            b'-' => (-1, &digits[i + 2..]),
            b'+' => (1, &digits[i + 2..]),
            _ => (1, &digits[i + 1..]),
        };
        if rest.is_empty() || rest.len() > 3 || !rest.iter().all(u8::is_ascii_digit) {
            return None;
        }
        let e: i64 = rest.iter().fold(0, |e, &b| e * 10 + i64::from(b - b'0'));
        power += sign * e;
    }
    let magnitude = match power {
        0..=22 => mantissa as f64 * POW10[power as usize],
        -22..=-1 => mantissa as f64 / POW10[(-power) as usize],
        _ => return None,
    };
    Some(if negative { -magnitude } else { magnitude })
}

/// Tokens quoted in messages are cut so a 10 MB garbage word cannot make a
/// 10 MB error message.
pub(crate) fn shorten(token: &str) -> String {
    const MAX_CHARS: usize = 40;
    // Control bytes (binary junk) are shown escaped, as `\u{0}`, not raw.
    let shown: String = token
        .chars()
        .take(MAX_CHARS)
        .flat_map(|c| c.escape_debug())
        .collect();
    if token.chars().nth(MAX_CHARS).is_some() {
        format!("{shown}...")
    } else {
        shown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_tokens(text: &str) -> Vec<(String, usize, usize)> {
        let mut lexer = Lexer::new(text);
        std::iter::from_fn(|| lexer.next_token())
            .map(|t| (t.text.to_string(), t.pos.line, t.pos.column(text)))
            .collect()
    }

    #[test]
    fn lexer_counts_lf_crlf_and_lone_cr_as_one_break_each() {
        let tokens = all_tokens("a\nb\r\nc\rd\r\n\r\n é{f}");
        let expected = [
            ("a", 1, 1),
            ("b", 2, 1),
            ("c", 3, 1),
            ("d", 4, 1),
            ("é", 6, 2),
            ("{", 6, 3),
            ("f", 6, 4),
            ("}", 6, 5),
        ];
        let got: Vec<(&str, usize, usize)> = tokens
            .iter()
            .map(|(t, l, c)| (t.as_str(), *l, *c))
            .collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn lines_number_like_the_lexer_and_yield_a_final_empty_line() {
        let text = "x\r\ny\rz\n";
        let got: Vec<(usize, &str)> = Lines::from(
            text,
            Pos {
                line: 1,
                line_start: 0,
                byte: 0,
            },
        )
        .map(|l| (l.number, l.rest))
        .collect();
        assert_eq!(got, [(1, "x"), (2, "y"), (3, "z"), (4, "")]);
    }

    #[test]
    fn plain_decimal_fast_path_matches_str_parse_bit_for_bit() {
        // A deterministic spread of mantissas and decimal counts (seed 1).
        let mut rng = crate::motion::rng::SplitMix64::new(1);
        for _ in 0..20_000 {
            let state = rng.next_u64();
            let digits = 1 + (state >> 60) as usize % 15;
            let mantissa = (state >> 8) % 10u64.pow(digits as u32);
            let decimals = (state >> 4) as usize % (digits + 3);
            let mut text = format!("{mantissa:0width$}", width = decimals + 1);
            text.insert(text.len() - decimals, '.');
            if state & 1 == 1 {
                text.insert(0, '-');
            }
            if state & 2 == 2 {
                // Net power stays within 10^±22: decimals <= 17, exponent in -5..=5.
                let exponent = ((state >> 20) % 11) as i64 - 5;
                text.push_str(&format!("e{exponent:+03}"));
            }
            let expected: f64 = text.parse().unwrap();
            let got = parse_plain_decimal(text.as_bytes()).unwrap();
            assert_eq!(got.to_bits(), expected.to_bits(), "{text}");
        }
        for text in [
            "0",
            "-0",
            "5.",
            ".5",
            "+3",
            "0.000322201",
            "-452.225",
            "5.1072e-06",
            "1E-16",
            "-1.5e+3",
            "7e22",
            "123.456e-19",
        ] {
            let expected: f64 = text.parse().unwrap();
            assert_eq!(
                parse_plain_decimal(text.as_bytes()).map(f64::to_bits),
                Some(expected.to_bits())
            );
        }
        for text in [
            "",
            "-",
            ".",
            "1.2.3",
            "1e",
            "1e+",
            "1e5.0",
            "1e-23",
            "1e1000",
            "1234567890123456",
            "--1",
            "1-",
            "e5",
            "inf",
        ] {
            assert_eq!(parse_plain_decimal(text.as_bytes()), None, "{text}");
        }
    }

    #[test]
    fn parse_finite_classifies_exporter_nan_spellings_as_non_finite() {
        for token in [
            "nan", "NaN", "-inf", "infinity", "1e999", "-1.#IND", "1.#QNAN",
        ] {
            let err = parse_finite(token, "test").unwrap_err();
            assert_eq!(err.code(), "bvh.non_finite", "{token}");
        }
        for token in ["abc", "1,5", "--1", "0x10", "info"] {
            let err = parse_finite(token, "test").unwrap_err();
            assert_eq!(err.code(), "bvh.not_a_number", "{token}");
        }
        assert_eq!(parse_finite(".0083333", "t"), Ok(0.0083333));
        assert_eq!(parse_finite("1E-16", "t"), Ok(1e-16));
        assert_eq!(parse_finite("+3", "t"), Ok(3.0));
    }
}
