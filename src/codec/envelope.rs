//! The outer layers of a share link: `#f=` / `#r=` fragment, base64url
//! without padding, a 4-byte header (3 magic bytes and a version) and a
//! raw-deflate body.
//!
//! The fragment never reaches a server. Sizes are checked at every layer
//! before the next one allocates: the base64 text against
//! [`MAX_LINK_TEXT`], the inflated body against a per-kind ceiling handed
//! to `decompress_to_vec_with_limit`, so a decompression bomb stops at the
//! ceiling instead of filling memory.

use super::error::CodecError;
use miniz_oxide::inflate::{decompress_to_vec_with_limit, TINFLStatus};

/// Longest fragment text read (512 KiB): an exact paper-preset filter
/// (63 ARD GPs) is about 110 KB of text; browsers carry fragments of a
/// few MB. The bound keeps the decoded buffer small.
pub const MAX_LINK_TEXT: usize = 512 * 1024;

/// What a link carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `#f=`: a filter.
    Filter,
    /// `#r=`: a training recipe.
    Recipe,
}

impl Kind {
    pub fn key(self) -> &'static str {
        match self {
            Kind::Filter => "f",
            Kind::Recipe => "r",
        }
    }

    fn magic(self) -> &'static [u8; 3] {
        match self {
            Kind::Filter => b"SFf",
            Kind::Recipe => b"SFr",
        }
    }
}

/// Finds the `f=` or `r=` value in a link, a fragment (`#f=...`) or the
/// bare `f=...`; other `&`-separated keys in the fragment are ignored.
pub fn split_fragment(link: &str) -> Result<(Kind, &str), CodecError> {
    let fragment = match link.find('#') {
        Some(i) => &link[i + 1..],
        None => link,
    };
    for pair in fragment.split('&') {
        if let Some(v) = pair.strip_prefix("f=") {
            return Ok((Kind::Filter, v));
        }
        if let Some(v) = pair.strip_prefix("r=") {
            return Ok((Kind::Recipe, v));
        }
    }
    Err(CodecError::NoFragment)
}

/// Header + deflated body, as base64url.
pub fn seal(kind: Kind, version: u8, body: &[u8]) -> String {
    let mut bytes = Vec::with_capacity(body.len() / 2 + 4);
    bytes.extend_from_slice(kind.magic());
    bytes.push(version);
    bytes.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(body, 10));
    base64url_encode(&bytes)
}

/// The inverse of [`seal`]: checks magic and reads the version, then
/// inflates at most `max_body` bytes. The version is returned for the
/// caller's dispatch.
pub fn open(kind: Kind, text: &str, max_body: usize) -> Result<(u8, Vec<u8>), CodecError> {
    if text.len() > MAX_LINK_TEXT {
        return Err(CodecError::Oversized {
            bytes: text.len(),
            max: MAX_LINK_TEXT,
        });
    }
    let bytes = base64url_decode(text)?;
    if bytes.len() < 4 {
        return Err(CodecError::Truncated {
            field: "header",
            offset: bytes.len(),
        });
    }
    if &bytes[..3] != kind.magic() {
        return Err(CodecError::Magic);
    }
    let version = bytes[3];
    let body = decompress_to_vec_with_limit(&bytes[4..], max_body).map_err(|e| match e.status {
        TINFLStatus::HasMoreOutput => CodecError::InflatesTooLarge { max: max_body },
        TINFLStatus::FailedCannotMakeProgress => CodecError::Truncated {
            field: "compressed body",
            offset: bytes.len(),
        },
        other => CodecError::Inflate {
            reason: format!("{other:?}"),
        },
    })?;
    Ok((version, body))
}

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// RFC 4648 §5 base64url, no padding.
pub fn base64url_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let chars = chunk.len() + 1;
        for i in 0..chars {
            out.push(ALPHABET[((n >> (18 - 6 * i)) & 63) as usize] as char);
        }
    }
    out
}

/// Strict base64url: only the URL alphabet, no padding, no stray bits.
pub fn base64url_decode(text: &str) -> Result<Vec<u8>, CodecError> {
    let bad = |reason: String| Err(CodecError::Base64 { reason });
    if text.len() % 4 == 1 {
        return bad(format!("{} characters cannot be whole bytes", text.len()));
    }
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    let mut n: u32 = 0;
    let mut held = 0;
    for (i, c) in text.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'-' => 62,
            b'_' => 63,
            _ => {
                let shown = text[i..].chars().next().unwrap_or('?');
                return bad(format!("character {shown:?} at position {i}"));
            }
        };
        n = (n << 6) | u32::from(v);
        held += 6;
        if held >= 8 {
            held -= 8;
            out.push((n >> held) as u8);
            n &= (1 << held) - 1;
        }
    }
    if n != 0 {
        return bad("non-zero padding bits".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64url_matches_rfc4648_vectors_without_padding() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg"),
            ("fo", "Zm8"),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg"),
            ("fooba", "Zm9vYmE"),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64url_encode(plain.as_bytes()), coded);
            assert_eq!(base64url_decode(coded).unwrap(), plain.as_bytes());
        }
        assert_eq!(base64url_encode(&[0xfb, 0xff]), "-_8");
    }

    #[test]
    fn base64url_rejects_padding_foreign_characters_and_stray_bits() {
        for bad in ["Zg==", "Zm9v+", "Z", "Zh", "a b"] {
            let e = base64url_decode(bad).unwrap_err();
            assert_eq!(e.code(), "codec.base64", "{bad}");
        }
    }

    #[test]
    fn sealed_bodies_open_and_bombs_stop_at_the_ceiling() {
        let body = vec![7u8; 10_000];
        let text = seal(Kind::Filter, 1, &body);
        assert!(text.len() < 200, "zeros compress: {}", text.len());
        assert_eq!(open(Kind::Filter, &text, 10_000).unwrap(), (1, body));
        let e = open(Kind::Filter, &text, 9_999).unwrap_err();
        assert_eq!(e.code(), "codec.oversized");
        assert_eq!(
            open(Kind::Recipe, &text, 10_000).unwrap_err(),
            CodecError::Magic
        );
    }

    #[test]
    fn fragments_are_found_in_links() {
        assert_eq!(
            split_fragment("https://h.example/app/#f=abc").unwrap(),
            (Kind::Filter, "abc")
        );
        assert_eq!(split_fragment("#x=1&r=zz").unwrap(), (Kind::Recipe, "zz"));
        assert_eq!(
            split_fragment("https://h/").unwrap_err(),
            CodecError::NoFragment
        );
    }
}
