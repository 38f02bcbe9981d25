//! A study design as a link fragment: `#s=sfs2.<base64url(deflate(JSON))>`.
//! The stimuli travel as filter links plus clip URLs, or with their BVH
//! embedded when the designer keeps the study small; the page decides which
//! from [`fragment_len`]. base64url (RFC 4648 §5, no padding, the codec's
//! strict one) because it survives URL fragments, chat apps and e-mail
//! unescaped. The version prefix lets a later build read old links or
//! refuse them plainly: `sfs1.` (plain JSON, no compression) still opens.
//!
//! Why version 2: the paper's design has 36 outputs of 6 filters, and each
//! output carried its filter's whole `#f=` link, so a study link held every
//! filter six times. Version 2 lists each distinct filter link once
//! (`filterLinks`) and each stimulus names its entry (`@0`, `@1`, ...), and
//! deflates the JSON.

use super::design::{StimulusKind, StudyDesign};
use super::StudyError;
use crate::codec::envelope::{base64url_decode, base64url_encode};
use miniz_oxide::inflate::{decompress_to_vec_with_limit, TINFLStatus};
use serde::{Deserialize, Serialize};

/// Prefix of the fragments this build writes; the digit is the version.
pub const FRAGMENT_PREFIX: &str = "sfs2.";
/// The first version's prefix (plain base64url JSON), still read.
pub const FRAGMENT_PREFIX_V1: &str = "sfs1.";

/// Above this many characters a link is likely to be cut by mail clients and
/// link shorteners; the designer should share clip URLs instead of
/// embedding clips (a guideline for the page, not enforced here).
pub const RECOMMENDED_MAX_FRAGMENT_CHARS: usize = 8_000;

/// Longest fragment read (8 MiB of text): six exact paper filters are
/// about 660 KB; browsers carry fragments of a few MB. Checked before
/// decoding, so a hostile link cannot make the page allocate more.
pub const MAX_FRAGMENT_CHARS: usize = 8 << 20;

/// Most JSON a version-2 fragment may inflate to (16 MiB): the inflater
/// stops there, so a decompression bomb cannot fill memory.
pub const MAX_DESIGN_JSON_BYTES: usize = 16 << 20;

/// Version 2's body: the design with each filter link replaced by `@k`.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct WireV2 {
    design: StudyDesign,
    filter_links: Vec<String>,
}

/// The design's link fragment (without `#`).
pub fn design_to_fragment(design: &StudyDesign) -> String {
    let mut wire = WireV2 {
        design: design.clone(),
        filter_links: Vec::new(),
    };
    for s in &mut wire.design.stimuli {
        if let StimulusKind::Filtered {
            filter_link: Some(link),
            ..
        } = &mut s.kind
        {
            let k = match wire.filter_links.iter().position(|l| l == link) {
                Some(k) => k,
                None => {
                    wire.filter_links.push(std::mem::take(link));
                    wire.filter_links.len() - 1
                }
            };
            *link = format!("@{k}");
        }
    }
    let json =
        serde_json::to_string(&wire).expect("a design holds only strings, numbers and lists");
    let deflated = miniz_oxide::deflate::compress_to_vec(json.as_bytes(), 10);
    format!("{FRAGMENT_PREFIX}{}", base64url_encode(&deflated))
}

/// Length of the fragment [`design_to_fragment`] gives.
pub fn fragment_len(design: &StudyDesign) -> usize {
    design_to_fragment(design).len()
}

/// Reads and validates a design from a fragment (a leading `#`, `s=` or
/// `study=` is allowed), either version.
pub fn design_from_fragment(fragment: &str) -> Result<StudyDesign, StudyError> {
    let fragment = fragment.strip_prefix('#').unwrap_or(fragment);
    let fragment = fragment
        .strip_prefix("study=")
        .or_else(|| fragment.strip_prefix("s="))
        .unwrap_or(fragment);
    if fragment.len() > MAX_FRAGMENT_CHARS {
        return Err(link_error(format!(
            "the link has {} characters, more than the {MAX_FRAGMENT_CHARS} a study link may have",
            fragment.len()
        )));
    }
    if let Some(body) = fragment.strip_prefix(FRAGMENT_PREFIX) {
        let deflated = decode_base64(body)?;
        let json = decompress_to_vec_with_limit(&deflated, MAX_DESIGN_JSON_BYTES).map_err(|e| {
            link_error(match e.status {
                TINFLStatus::HasMoreOutput => {
                    format!("the link inflates to more than {MAX_DESIGN_JSON_BYTES} bytes")
                }
                TINFLStatus::FailedCannotMakeProgress => "the link is truncated".into(),
                other => format!("the link's compressed data is damaged ({other:?})"),
            })
        })?;
        let text = String::from_utf8(json)
            .map_err(|_| link_error("the link does not hold UTF-8 text".into()))?;
        let wire: WireV2 =
            serde_json::from_str(&text).map_err(|e| StudyError::json("study link", &e))?;
        let mut design = wire.design;
        for s in &mut design.stimuli {
            if let StimulusKind::Filtered {
                filter_link: Some(link),
                ..
            } = &mut s.kind
            {
                let k: Option<usize> = link.strip_prefix('@').and_then(|k| k.parse().ok());
                let Some(resolved) = k.and_then(|k| wire.filter_links.get(k)) else {
                    return Err(link_error(format!(
                        "stimulus {:?} names filter link {link:?}, which the link does not hold",
                        s.id
                    )));
                };
                *link = resolved.clone();
            }
        }
        design.validate()?;
        return Ok(design);
    }
    let Some(body) = fragment.strip_prefix(FRAGMENT_PREFIX_V1) else {
        return Err(link_error(format!(
            "not a study link (expected it to start with {FRAGMENT_PREFIX} or {FRAGMENT_PREFIX_V1})"
        )));
    };
    let bytes = decode_base64(body)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| link_error("the link does not hold UTF-8 text".into()))?;
    StudyDesign::from_json("study link", &text)
}

fn decode_base64(body: &str) -> Result<Vec<u8>, StudyError> {
    base64url_decode(body).map_err(|e| link_error(format!("the link is damaged: {e}")))
}

fn link_error(reason: String) -> StudyError {
    StudyError::Link { reason }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design::{paper_design, ClipRef, FilterSpec, InputSpec};

    fn input(id: &str) -> InputSpec {
        InputSpec {
            id: id.into(),
            label: format!("{id} ä <&>"),
            clip: ClipRef {
                name: format!("{id}.bvh"),
                url: Some(format!("https://example.org/{id}.bvh?x=1&y=2")),
                embedded_bvh: None,
            },
        }
    }

    /// A stand-in for a `#f=` link: incompressible text of `len` characters,
    /// as real links (base64 of deflated bytes) are.
    fn noisy_link(seed: u64, len: usize) -> String {
        let mut rng = crate::motion::rng::SplitMix64::new(seed);
        let alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
        let body: String = (0..len)
            .map(|_| alphabet[rng.below(64) as usize] as char)
            .collect();
        format!("http://127.0.0.1/#f={body}")
    }

    fn paper_like(link_len: usize) -> StudyDesign {
        let inputs: Vec<_> = ["walk", "run", "dash", "kick", "bow", "dance"]
            .iter()
            .map(|i| input(i))
            .collect();
        let filters: Vec<_> = (0..6)
            .map(|k| FilterSpec {
                id: format!("f{k}"),
                attribute: format!("attribute{k}"),
                alpha: 1.5,
                link: Some(noisy_link(k, link_len)),
            })
            .collect();
        paper_design(&inputs, &filters).unwrap()
    }

    #[test]
    fn design_round_trips_through_a_fragment() {
        let d = paper_like(3_000);
        let fragment = design_to_fragment(&d);
        assert!(fragment.starts_with(FRAGMENT_PREFIX));
        assert_eq!(fragment.len(), fragment_len(&d));
        assert!(fragment
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b)));
        assert_eq!(design_from_fragment(&fragment).unwrap(), d);
        assert_eq!(
            design_from_fragment(&format!("#study={fragment}")).unwrap(),
            d
        );
        assert_eq!(design_from_fragment(&format!("s={fragment}")).unwrap(), d);
    }

    #[test]
    fn each_filter_link_travels_once() {
        // 36 outputs of 6 filters with 3,000-character links: version 1
        // carried 36 copies (over 108,000 characters in links alone).
        let d = paper_like(3_000);
        let fragment = design_to_fragment(&d);
        let links_once = 6 * 3_000 * 4 / 3; // base64 of the deflated (incompressible) links
        assert!(
            fragment.len() < links_once + 4_000,
            "fragment {} characters, links alone {links_once}",
            fragment.len()
        );
    }

    #[test]
    fn version_1_links_still_open() {
        let d = paper_like(40);
        let json = serde_json::to_string(&d).unwrap();
        let v1 = format!("{FRAGMENT_PREFIX_V1}{}", base64url_encode(json.as_bytes()));
        assert_eq!(design_from_fragment(&v1).unwrap(), d);
    }

    #[test]
    fn damaged_links_are_refused_with_a_reason() {
        let d = paper_like(40);
        let fragment = design_to_fragment(&d);
        let code = |f: &str| design_from_fragment(f).unwrap_err().code();
        assert_eq!(code("sfs9.abc"), "study.link");
        assert_eq!(
            code(&fragment[..fragment.len() - 8]),
            "study.link",
            "truncated"
        );
        assert_eq!(code("sfs2.Zm9v+"), "study.link", "not base64url");
        // A filter reference the link does not hold.
        let wire = r#"{"design":DESIGN,"filterLinks":[]}"#
            .replace("DESIGN", &serde_json::to_string(&d).unwrap());
        let wire = wire.replacen("http://127.0.0.1/#f=", "@7 ", 1);
        let bad = format!(
            "{FRAGMENT_PREFIX}{}",
            base64url_encode(&miniz_oxide::deflate::compress_to_vec(wire.as_bytes(), 6))
        );
        let e = design_from_fragment(&bad).unwrap_err();
        assert_eq!(e.code(), "study.link", "{e}");
    }

    #[test]
    fn a_decompression_bomb_stops_at_the_cap() {
        let zeros = vec![b' '; MAX_DESIGN_JSON_BYTES + 1024];
        let bomb = format!(
            "{FRAGMENT_PREFIX}{}",
            base64url_encode(&miniz_oxide::deflate::compress_to_vec(&zeros, 10))
        );
        assert!(bomb.len() < 100_000, "the bomb is small: {}", bomb.len());
        let e = design_from_fragment(&bomb).unwrap_err();
        assert!(e.to_string().contains("inflates to more than"), "{e}");
        let long = "A".repeat(MAX_FRAGMENT_CHARS + 1);
        let e = design_from_fragment(&format!("{FRAGMENT_PREFIX}{long}")).unwrap_err();
        assert!(e.to_string().contains("characters"), "{e}");
    }
}
