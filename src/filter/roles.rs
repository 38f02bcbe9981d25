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

/// The content of clips whose names say nothing usable about it: they
/// phase-match with each other.
pub const UNNAMED_CONTENT: &str = "default";

/// The content each clip of one training performs, decided over the whole
/// set: `clips` holds (file name, role, content the user gave).
///
/// What the user says decides. A content read from a file name holds only
/// where the set has both a neutral and a styled clip under it: a name such
/// as `me_walking2.bvh` or Xia's `old_13_000.bvh` parses as
/// `content_style[_take]` but does not name a content that pairs with
/// anything, and trusting it would split clips the user meant to train
/// together. Every clip left without a content joins [`UNNAMED_CONTENT`],
/// so neutral and styled clips with uninformative names train together,
/// while the dataset's `walk`/`run` names still group by content.
pub fn training_contents(clips: &[(&str, &Role, Option<&str>)]) -> Vec<String> {
    let given = |c: Option<&str>| {
        c.map(str::trim)
            .filter(|c| !c.is_empty())
            .map(str::to_string)
    };
    // Candidate content per clip: given, else the name's, else none.
    let candidates: Vec<(Option<String>, bool)> = clips
        .iter()
        .map(|(name, _, content)| match given(*content) {
            Some(c) => (Some(c), true),
            None => (guess_from_file_name(name).map(|g| g.content), false),
        })
        .collect();
    let paired = |content: &str| {
        let mut neutral = false;
        let mut styled = false;
        for ((_, role, _), (candidate, _)) in clips.iter().zip(&candidates) {
            if candidate.as_deref() != Some(content) {
                continue;
            }
            match role {
                Role::Neutral => neutral = true,
                Role::Styled { .. } => styled = true,
                Role::Test => {}
            }
        }
        neutral && styled
    };
    candidates
        .iter()
        .map(|(candidate, is_given)| match candidate {
            Some(c) if *is_given || paired(c) => c.clone(),
            _ => UNNAMED_CONTENT.to_string(),
        })
        .collect()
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

    fn contents(clips: &[(&str, Role, Option<&str>)]) -> Vec<String> {
        let refs: Vec<(&str, &Role, Option<&str>)> =
            clips.iter().map(|(n, r, c)| (*n, r, *c)).collect();
        training_contents(&refs)
    }

    fn styled(attribute: &str) -> Role {
        Role::Styled {
            attribute: attribute.into(),
        }
    }

    #[test]
    fn uninformative_names_train_as_one_content() {
        let got = contents(&[
            ("me_walking.bvh", Role::Neutral, None),
            ("me_walking2.bvh", Role::Neutral, None),
            ("grandpa.bvh", styled("elderly"), None),
        ]);
        assert_eq!(got, vec![UNNAMED_CONTENT; 3]);
        // Xia's naming parses as content_style_take, but "neutral" and
        // "old" are not contents that pair.
        let got = contents(&[
            ("neutral_01_000.bvh", Role::Neutral, None),
            ("old_13_000.bvh", styled("old"), None),
        ]);
        assert_eq!(got, vec![UNNAMED_CONTENT; 2]);
    }

    #[test]
    fn dataset_names_still_group_by_content_and_given_contents_win() {
        let got = contents(&[
            ("dataset-1_walk_normal_001.bvh", Role::Neutral, None),
            ("dataset-1_walk_old_001.bvh", styled("elderish"), None),
            ("dataset-1_run_normal_001.bvh", Role::Neutral, None),
            ("dataset-1_run_old_001.bvh", styled("elderish"), None),
            // A lone take of a content joins the unnamed content.
            ("dataset-1_bow_normal_001.bvh", Role::Neutral, None),
        ]);
        assert_eq!(got, ["walk", "walk", "run", "run", UNNAMED_CONTENT]);
        let got = contents(&[
            ("a.bvh", Role::Neutral, Some(" stroll ")),
            ("b.bvh", styled("sad"), Some("stroll")),
            ("dataset-1_walk_normal_001.bvh", Role::Neutral, Some("")),
            ("dataset-1_walk_sad_001.bvh", styled("sad"), None),
        ]);
        assert_eq!(got, ["stroll", "stroll", "walk", "walk"]);
    }
}
