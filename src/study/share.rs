//! A study design as a link fragment: `#study=sfs1.<base64url(JSON)>`. The
//! stimuli travel as filter links plus clip URLs, or with their BVH embedded
//! when the designer keeps the study small; the page decides which from
//! [`fragment_len`]. base64url (RFC 4648 §5, no padding) because it survives
//! URL fragments, chat apps and e-mail unescaped. The version prefix lets a
//! later build read old links or refuse them plainly.

use super::design::StudyDesign;
use super::StudyError;

/// Prefix of every design fragment; the digit is the link format version.
pub const FRAGMENT_PREFIX: &str = "sfs1.";

/// Above this many characters a link is likely to be cut by mail clients and
/// link shorteners; the designer should share clip URLs instead of
/// embedding clips (a guideline for the page, not enforced here).
pub const RECOMMENDED_MAX_FRAGMENT_CHARS: usize = 8_000;

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// The design's link fragment (without `#`).
pub fn design_to_fragment(design: &StudyDesign) -> String {
    let json =
        serde_json::to_string(design).expect("a design holds only strings, numbers and lists");
    format!("{FRAGMENT_PREFIX}{}", base64url_encode(json.as_bytes()))
}

/// Length of the fragment [`design_to_fragment`] would give.
pub fn fragment_len(design: &StudyDesign) -> usize {
    let json_len = serde_json::to_string(design).map_or(0, |s| s.len());
    FRAGMENT_PREFIX.len() + (json_len * 4).div_ceil(3)
}

/// Reads and validates a design from a fragment (a leading `#` is allowed).
pub fn design_from_fragment(fragment: &str) -> Result<StudyDesign, StudyError> {
    let fragment = fragment.strip_prefix('#').unwrap_or(fragment);
    let fragment = fragment.strip_prefix("study=").unwrap_or(fragment);
    let Some(body) = fragment.strip_prefix(FRAGMENT_PREFIX) else {
        return Err(link_error(format!(
            "not a study link (expected it to start with {FRAGMENT_PREFIX})"
        )));
    };
    let bytes = base64url_decode(body)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| link_error("the link does not hold UTF-8 text".into()))?;
    StudyDesign::from_json("study link", &text)
}

fn link_error(reason: String) -> StudyError {
    StudyError::Link { reason }
}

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
        for k in 0..chars {
            out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
        }
    }
    out
}

/// Strict decoding: only the base64url alphabet, no padding, and a length
/// that a real encoding can have (not 1 mod 4).
pub fn base64url_decode(text: &str) -> Result<Vec<u8>, StudyError> {
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let digits: Vec<u32> = text
        .bytes()
        .enumerate()
        .map(|(i, c)| {
            ALPHABET
                .iter()
                .position(|&a| a == c)
                .map(|v| v as u32)
                .ok_or_else(|| {
                    link_error(format!("character {} of the link is not base64url", i + 1))
                })
        })
        .collect::<Result<_, _>>()?;
    if digits.len() % 4 == 1 {
        return Err(link_error("the link is truncated".into()));
    }
    for chunk in digits.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (k, d)| n | (d << (18 - 6 * k)));
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..chunk.len() - 1]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design::{paper_design, ClipRef, FilterSpec, InputSpec};

    #[test]
    fn base64url_matches_rfc4648_vectors_without_padding() {
        let vectors = [
            ("", ""),
            ("f", "Zg"),
            ("fo", "Zm8"),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg"),
            ("fooba", "Zm9vYmE"),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, coded) in vectors {
            assert_eq!(base64url_encode(plain.as_bytes()), coded);
            assert_eq!(base64url_decode(coded).unwrap(), plain.as_bytes());
        }
        assert_eq!(base64url_encode(&[0xfb, 0xff]), "-_8", "url-safe alphabet");
        assert_eq!(base64url_decode("-_8").unwrap(), vec![0xfb, 0xff]);
    }

    #[test]
    fn base64url_rejects_foreign_characters_and_impossible_lengths() {
        assert!(matches!(
            base64url_decode("Zm9v+"),
            Err(StudyError::Link { .. })
        ));
        assert!(base64url_decode("Zm9v=").is_err(), "no padding");
        assert!(
            base64url_decode("Zm9vY").is_err(),
            "5 digits cannot be an encoding"
        );
    }

    #[test]
    fn design_round_trips_through_a_fragment() {
        let inputs = [InputSpec {
            id: "walk".into(),
            label: "walk ä <&>".into(),
            clip: ClipRef {
                name: "walk.bvh".into(),
                url: Some("https://example.org/walk.bvh?x=1&y=2".into()),
                embedded_bvh: Some("HIERARCHY\nROOT Hips\n".into()),
            },
        }];
        let filters = [FilterSpec {
            id: "old".into(),
            attribute: "elderish".into(),
            alpha: 1.5,
            link: Some("sf1.AAAA".into()),
        }];
        let d = paper_design(&inputs, &filters).unwrap();
        let fragment = design_to_fragment(&d);
        assert_eq!(fragment.len(), fragment_len(&d));
        assert!(fragment
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b)));
        assert_eq!(design_from_fragment(&fragment).unwrap(), d);
        assert_eq!(
            design_from_fragment(&format!("#study={fragment}")).unwrap(),
            d
        );
        let e = design_from_fragment("sfs9.abc").unwrap_err();
        assert_eq!(e.code(), "study.link");
        let e = design_from_fragment(&fragment[..fragment.len() - 8]).unwrap_err();
        assert!(
            matches!(e, StudyError::Json { .. } | StudyError::Link { .. }),
            "{e:?}"
        );
    }
}
