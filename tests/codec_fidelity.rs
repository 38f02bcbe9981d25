//! The share codec's size/fidelity table on the dataset (issue 6): a filter
//! learned from the 4 walk clips of one attribute (`normal` and `old`, the
//! paper's "elderish"), encoded with each candidate representation,
//! decoded, and applied next to the full-precision filter to the neutral
//! clip of every test content (`experiment::TEST_CONTENTS`), α = default,
//! timing kept. The table is printed (`--nocapture`); pinned: the exact
//! representation (the links' default) reproduces the full-precision
//! output (within 1e-9°), and for the unified preset 16-bit coefficients
//! stay within 0.5° RMS joint rotation on every test content. The
//! QR-sized representations do NOT meet 0.5° (measured 3-12° RMS): the
//! trained GPs are near-interpolants whose predictions on other contents
//! hang on the training table's low digits; the table shows it.
//!
//! `STYLEFILTER_SHARE_FILTER=path.json` measures a filter file instead of
//! training one (the paper preset trains for minutes unoptimised).

mod common;

use std::path::Path;
use stylefilter::codec::fidelity::{candidate_options, format_table, measure};
use stylefilter::codec::{CompactOptions, QR_MAX_BYTES};
use stylefilter::experiment::TEST_CONTENTS;
use stylefilter::filter::{LearnParams, Learner, Preset, StyleFilter, TrainingClip};
use stylefilter::roles::Role;
use stylefilter::{bvh, Clip};

/// `https://` + a 25-byte host + `/stylefilter/`: what the table assumes.
const ORIGIN_BYTES: usize = 40;

fn read(dir: &Path, name: &str) -> Clip {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    bvh::parse_bytes(name, &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .clip
}

fn train(dir: &Path, preset: Preset) -> StyleFilter {
    let mut clips = Vec::new();
    for (style, role) in [
        ("normal", Role::Neutral),
        (
            "old",
            Role::Styled {
                attribute: "elderish".into(),
            },
        ),
    ] {
        for take in ["001", "002"] {
            clips.push(TrainingClip {
                clip: read(dir, &format!("dataset-1_walk_{style}_{take}.bvh")),
                content: "walk".into(),
                role: role.clone(),
            });
        }
    }
    let mut learner = Learner::new(&clips, LearnParams::preset(preset)).expect("learner");
    learner.run().expect("training");
    learner.finish().expect("filter")
}

fn test_clips(dir: &Path) -> Vec<Clip> {
    TEST_CONTENTS
        .iter()
        .map(|c| read(dir, &format!("dataset-1_{c}_normal_001.bvh")))
        .collect()
}

fn table_for(name: &str, filter: &StyleFilter, clips: &[Clip], pin_fine: bool) {
    let mut rows = Vec::new();
    for (label, options) in candidate_options() {
        rows.push(measure(&label, filter, &options, clips).expect("measure"));
    }
    println!("{}", format_table(name, ORIGIN_BYTES, &rows));
    let exact = measure("exact", filter, &CompactOptions::exact(), clips).expect("exact");
    for (clip, gap) in &exact.gaps {
        assert!(gap.max_deg <= 1e-9, "{name} exact on {clip}: {gap:?}");
    }
    if pin_fine {
        let fine = measure("fine", filter, &CompactOptions::fine(), clips).expect("fine");
        for (clip, gap) in &fine.gaps {
            assert!(gap.rms_deg <= 0.5, "{name} 16-bit on {clip}: {gap:?}");
        }
    }
    let compact = measure("compact", filter, &CompactOptions::default(), clips).expect("compact");
    println!(
        "default compact form: {} payload bytes, link {} (QR limit {QR_MAX_BYTES}), worst RMS {:.3}°",
        compact.payload_bytes,
        ORIGIN_BYTES + 3 + compact.payload_bytes,
        compact.worst_rms_deg()
    );
}

#[test]
fn share_links_of_a_walk_filter_reproduce_its_output_table_printed() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let dir = shared.join("data/bandai-namco-1/data");
    let clips = test_clips(&dir);
    match std::env::var_os("STYLEFILTER_SHARE_FILTER") {
        Some(path) => {
            let bytes = std::fs::read(&path).expect("filter file");
            let filter: StyleFilter = serde_json::from_slice(&bytes).expect("filter JSON");
            table_for(
                &Path::new(&path).display().to_string(),
                &filter,
                &clips,
                false,
            );
        }
        None => {
            let filter = train(&dir, Preset::Unified);
            table_for("walk normal+old, unified", &filter, &clips, true);
        }
    }
}
