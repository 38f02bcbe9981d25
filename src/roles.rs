//! What a clip is for in training, guessed from its file name.
//!
//! Datasets name their files by content and style, e.g. the Bandai Namco
//! Research Motion Dataset's `dataset-1_walk_old_001.bvh`. The browser's clip
//! list and the CLI both start from this guess; the user can change it.

use serde::{Deserialize, Serialize};

/// The part a clip plays.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "role", rename_all = "camelCase")]
pub enum Role {
    /// A neutral (base) performance of some content: the paper's group B.
    Neutral,
    /// A performance in the style of `attribute`: the paper's group A.
    Styled { attribute: String },
    /// A clip to filter, not to train on.
    Test,
}

/// What a file name says about a clip.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NameGuess {
    /// The kind of motion (`walk`, `run`, ...): the paper's `g_m`.
    pub content: String,
    /// The style word as the file spells it (`old`, `normal`, ...).
    pub style: String,
    /// The take number, if the name ends in one.
    pub take: Option<u32>,
    pub role: Role,
}

/// Dataset style words and the paper's attribute names. Words not listed
/// keep their own spelling as the attribute.
const ATTRIBUTE_NAMES: [(&str, &str); 7] = [
    ("masculinity", "masculine"),
    ("masculine", "masculine"),
    ("feminine", "feminine"),
    ("old", "elderish"),
    ("childish", "childish"),
    ("sad", "sad-looking"),
    ("happy", "happy-looking"),
];

/// Style words that mean "no particular style".
const NEUTRAL_WORDS: [&str; 3] = ["normal", "neutral", "base"];

/// The paper's attribute name for a dataset style word (`old` -> `elderish`).
pub fn attribute_for_style(style: &str) -> String {
    let lower = style.to_ascii_lowercase();
    ATTRIBUTE_NAMES
        .iter()
        .find(|(word, _)| *word == lower)
        .map(|(_, attribute)| attribute.to_string())
        .unwrap_or(lower)
}

/// Guesses content, style, take and role from a file name of the form
/// `[prefix_]content_style[_take].ext`. Returns `None` when the name has no
/// such structure; the caller then asks the user.
pub fn guess_from_file_name(file_name: &str) -> Option<NameGuess> {
    // Keep only the last path component and drop the extension.
    let base = file_name.rsplit(['/', '\\']).next().unwrap_or(file_name);
    let stem = base.rsplit_once('.').map_or(base, |(stem, _)| stem);
    let mut parts: Vec<&str> = stem.split('_').filter(|p| !p.is_empty()).collect();
    let take = match parts.last() {
        Some(last) if last.chars().all(|c| c.is_ascii_digit()) => {
            let take = last.parse().ok();
            parts.pop();
            take
        }
        _ => None,
    };
    if parts.len() < 2 {
        return None;
    }
    let style = parts[parts.len() - 1].to_ascii_lowercase();
    let content = parts[parts.len() - 2].to_ascii_lowercase();
    let role = if NEUTRAL_WORDS.contains(&style.as_str()) {
        Role::Neutral
    } else {
        Role::Styled {
            attribute: attribute_for_style(&style),
        }
    };
    Some(NameGuess {
        content,
        style,
        take,
        role,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dataset_names_give_content_style_take_and_role() {
        let g = guess_from_file_name("data/dataset-1_walk_old_001.bvh").unwrap();
        assert_eq!(g.content, "walk");
        assert_eq!(g.style, "old");
        assert_eq!(g.take, Some(1));
        assert_eq!(
            g.role,
            Role::Styled {
                attribute: "elderish".into()
            }
        );
        let n = guess_from_file_name("dataset-1_walk-back_normal_001.bvh").unwrap();
        assert_eq!(n.content, "walk-back");
        assert_eq!(n.role, Role::Neutral);
    }

    #[test]
    fn unknown_styles_keep_their_word_and_plain_names_give_none() {
        let g = guess_from_file_name("x_run_giant.bvh").unwrap();
        assert_eq!(
            g.role,
            Role::Styled {
                attribute: "giant".into()
            }
        );
        assert_eq!(g.take, None);
        assert!(guess_from_file_name("mocap.bvh").is_none());
        assert!(guess_from_file_name("").is_none());
    }

    #[test]
    fn paper_attribute_names() {
        assert_eq!(attribute_for_style("masculinity"), "masculine");
        assert_eq!(attribute_for_style("sad"), "sad-looking");
        assert_eq!(attribute_for_style("Happy"), "happy-looking");
    }
}
