//! The Bandai Namco Research motion dataset 1: which of its files the app
//! fetches, where the public copy lives, and the licence text the page must
//! show. The browser loader (`www/app/dataset.js`) mirrors [`paper_clip_names`]
//! literally so it runs without wasm; `tests/dataset_names.rs` checks that the
//! two lists agree and that every name exists in `../shared/data`.
//!
//! Upstream history: the first commit shipped `data.zip`; commit 3c23012
//! ("Unzip motion data", 2022-05-01) replaced it with loose `.bvh` files
//! stored as plain git blobs (not LFS), so raw.githubusercontent.com serves
//! each file directly, with CORS `*`. No zip reader is needed.

use crate::app::experiment::{PAPER_ATTRIBUTES, TEST_CONTENTS};

/// The folder URL (ending in `/`) the app fetches from by default: the
/// dataset's public raw-file location on GitHub (branch `master`).
pub const DEFAULT_BASE_URL: &str = "https://raw.githubusercontent.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset/master/dataset/Bandai-Namco-Research-Motiondataset-1/data/";

/// Where people can read about the dataset.
pub const SOURCE_URL: &str =
    "https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset";

/// SPDX-style licence name of dataset 1.
pub const LICENCE: &str = "CC BY-NC 4.0";

/// The licence's public text.
pub const LICENCE_URL: &str = "https://creativecommons.org/licenses/by-nc/4.0/";

/// What the page shows beside the clips it fetched (CC BY-NC asks for
/// credit, a link to the licence, and no commercial use).
pub const ATTRIBUTION: &str = "Motion data: Bandai Namco Research Motion Dataset 1, \
© Bandai Namco Research Inc., licensed CC BY-NC 4.0 \
(https://creativecommons.org/licenses/by-nc/4.0/); non-commercial use only. \
Described in Kobayashi et al., \"Motion Capture Dataset for Practical Use of \
AI-based Motion Editing and Stylization\", 2023.";

/// The neutral style word in the dataset's file names.
pub const NEUTRAL_STYLE: &str = "normal";

/// Takes of each walk the dataset holds per style (`_001`, `_002`); the test
/// contents have one take each.
pub const WALK_TAKES: u32 = 2;

/// File name of one clip: `dataset-1_{content}_{style}_{take:03}.bvh`.
pub fn clip_file_name(content: &str, style: &str, take: u32) -> String {
    format!("dataset-1_{content}_{style}_{take:03}.bvh")
}

/// The files the paper's experiment needs, in a stable order: the walks
/// (neutral first, then the six styles of [`PAPER_ATTRIBUTES`], two takes
/// each), then each of [`TEST_CONTENTS`] in neutral and the six styles (the
/// neutral clip is filtered; the styled ones judge the result). 77 files.
pub fn paper_clip_names() -> Vec<String> {
    let styles: Vec<&str> = std::iter::once(NEUTRAL_STYLE)
        .chain(PAPER_ATTRIBUTES.iter().map(|(style, _)| *style))
        .collect();
    let mut names = Vec::new();
    for style in &styles {
        for take in 1..=WALK_TAKES {
            names.push(clip_file_name("walk", style, take));
        }
    }
    for content in TEST_CONTENTS {
        for style in &styles {
            names.push(clip_file_name(content, style, 1));
        }
    }
    names
}

/// The four walks the benchmarks train one filter on (the paper's elderish
/// filter): neutral 001/002, old 001/002.
pub const BENCH_WALKS: [&str; 4] = [
    "dataset-1_walk_normal_001.bvh",
    "dataset-1_walk_normal_002.bvh",
    "dataset-1_walk_old_001.bvh",
    "dataset-1_walk_old_002.bvh",
];

/// For the crate's own tests: the local copy of the dataset's BVH folder
/// (`../shared`), or `None` with a note when it is missing. Under CI (`CI`
/// set to anything but empty, `false` or `0`: the rule of every test that
/// reads `../shared`) a missing copy fails the test: CI must provide it.
#[cfg(test)]
pub(crate) fn local_data_dir() -> Option<&'static str> {
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data"
    );
    if std::path::Path::new(dir).is_dir() {
        return Some(dir);
    }
    let under_ci = std::env::var("CI").is_ok_and(|v| !matches!(v.trim(), "" | "false" | "0"));
    assert!(!under_ci, "the dataset is missing at {dir}");
    eprintln!("note: {dir} missing; skipping");
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::roles::guess_from_file_name;

    #[test]
    fn paper_clip_names_are_77_distinct_parseable_names_walks_first() {
        let names = paper_clip_names();
        assert_eq!(names.len(), 7 * 2 + TEST_CONTENTS.len() * 7);
        let distinct: std::collections::BTreeSet<&String> = names.iter().collect();
        assert_eq!(distinct.len(), names.len());
        assert_eq!(names[0], "dataset-1_walk_normal_001.bvh");
        assert_eq!(names[1], "dataset-1_walk_normal_002.bvh");
        for name in &names {
            let guess = guess_from_file_name(name)
                .unwrap_or_else(|| panic!("{name} does not parse as content_style_take"));
            assert!(name.contains(&format!("_{}_", guess.content)), "{name}");
        }
        for walk in BENCH_WALKS {
            assert!(names.iter().any(|n| n == walk), "{walk} not in the list");
        }
    }

    #[test]
    fn default_base_url_is_an_https_folder() {
        assert!(DEFAULT_BASE_URL.starts_with("https://"));
        assert!(DEFAULT_BASE_URL.ends_with("/data/"));
    }
}
