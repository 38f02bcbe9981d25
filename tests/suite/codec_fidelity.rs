//! The share codec's size/fidelity table on the dataset (issue 6): a filter
//! learned from the 4 walk clips of one attribute (`normal` and the style,
//! both takes), encoded with each candidate representation, decoded, and
//! applied next to the full-precision filter to the neutral clip of every
//! test content (`experiment::TEST_CONTENTS`), α = default, timing kept.
//! The tables are printed (`--nocapture`); pinned, for each of the six
//! attributes (unified preset): the exact representation (the links'
//! default) reproduces the full-precision output (within 1e-9°), and
//! 16-bit coefficients stay within 0.5° RMS joint rotation on every test
//! content. Without a noise floor the QR-sized representations do NOT meet
//! 0.5° (measured 4-13° RMS worst, unified; 30-80°, paper): the trained
//! GPs are near-interpolants whose predictions on other contents hang on
//! the training table's low digits (the conditioning rows: moving the
//! training poses by ±1e-4 rad moves the filter's own output about as
//! far). The unified preset's noise floor (0.1 rad) fixes that: its QR
//! form (`CompactOptions::qr`, format 2) fits a QR code within 0.5° (the
//! last test, on two attributes; `stylefilter share table` for all six).
//!
//! `STYLEFILTER_SHARE_FILTER=path.json` measures a filter file instead of
//! training one (the paper preset trains for minutes unoptimised).

use crate::common;

use std::path::Path;
use stylefilter::app::experiment::{PAPER_ATTRIBUTES, TEST_CONTENTS};
use stylefilter::codec::fidelity::{
    candidate_options, format_summary, format_table, measure, AttributeSummary,
};
use stylefilter::codec::{CompactOptions, QR_MAX_BYTES};
use stylefilter::filter::roles::Role;
use stylefilter::filter::{LearnParams, Learner, Preset, StyleFilter, TrainingClip};
use stylefilter::Clip;

/// `https://` + a 25-byte host + `/stylefilter/`: what the table assumes.
const ORIGIN_BYTES: usize = 40;

fn train(dir: &Path, style: &str, attribute: &str, preset: Preset) -> StyleFilter {
    let mut clips = Vec::new();
    for (style, role) in [
        ("normal", Role::Neutral),
        (
            style,
            Role::Styled {
                attribute: attribute.into(),
            },
        ),
    ] {
        for take in ["001", "002"] {
            clips.push(TrainingClip {
                clip: common::read_clip(dir, &format!("dataset-1_walk_{style}_{take}.bvh")),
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
        .map(|c| common::read_clip(dir, &format!("dataset-1_{c}_normal_001.bvh")))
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
            let filter = train(&dir, "old", "elderish", Preset::Unified);
            table_for("walk normal+old, unified", &filter, &clips, true);
        }
    }
}

#[test]
fn every_attributes_walk_filter_shares_exactly_and_16_bit_within_half_a_degree() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let dir = shared.join("data/bandai-namco-1/data");
    let clips = test_clips(&dir);
    let mut summaries = Vec::new();
    for (style, attribute) in PAPER_ATTRIBUTES {
        let filter = train(&dir, style, attribute, Preset::Unified);
        let summary = AttributeSummary::measure(&filter, &clips).expect("measure");
        let form = |name: &str| {
            summary
                .forms
                .iter()
                .find(|r| r.representation == name)
                .unwrap_or_else(|| panic!("no form {name}"))
        };
        let exact = form("exact f64");
        assert!(
            exact.gaps.iter().all(|(_, g)| g.max_deg <= 1e-9),
            "{attribute}: exact link is not lossless: {:?}",
            exact.gaps
        );
        let fine = form("all coefficients 16b");
        assert!(
            fine.within(0.5),
            "{attribute}: 16-bit form off by {:.3}° RMS",
            fine.worst_rms_deg()
        );
        summaries.push(summary);
    }
    println!("{}", format_summary(ORIGIN_BYTES, &summaries));
    for s in &summaries {
        let (qr, faithful) = s.best(ORIGIN_BYTES, 0.5);
        println!(
            "{}: smallest QR-sized form {:?} ({:?}° worst RMS); smallest within 0.5°: {:?} ({:?} link bytes)",
            s.attribute,
            qr.map(|r| &r.representation),
            qr.map(|r| r.worst_rms_deg()),
            faithful.map(|r| &r.representation),
            faithful.map(|r| ORIGIN_BYTES + 3 + r.payload_bytes)
        );
    }
}

/// Issue 6's size goal, pinned on two attributes (elderish, the paper's,
/// and sad-looking, the worst measured; `stylefilter share table` prints
/// all six): the unified preset's walk filter, trained with its noise
/// floor, has a QR form ([`CompactOptions::qr`]) whose link from a 40-byte
/// origin is at most 2,953 bytes and whose decoded output is within 0.5°
/// RMS joint rotation of the full-precision filter's on every test content.
#[test]
fn a_walk_filters_qr_form_fits_a_qr_code_within_half_a_degree() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let dir = shared.join("data/bandai-namco-1/data");
    let clips = test_clips(&dir);
    for (style, attribute) in [("old", "elderish"), ("sad", "sad-looking")] {
        let filter = train(&dir, style, attribute, Preset::Unified);
        assert!(
            LearnParams::preset(Preset::Unified).noise_floor.is_some(),
            "the unified preset trains with a noise floor"
        );
        let row = measure("qr", &filter, &CompactOptions::qr(), &clips).expect("measure");
        let link = ORIGIN_BYTES + 3 + row.payload_bytes;
        println!(
            "{attribute}: QR form link {link} bytes, worst RMS {:.3}°, mean {:.3}°",
            row.worst_rms_deg(),
            row.mean_rms_deg()
        );
        assert!(link <= QR_MAX_BYTES, "{attribute}: link {link} bytes");
        for (clip, gap) in &row.gaps {
            assert!(gap.rms_deg <= 0.5, "{attribute} on {clip}: {gap:?}");
        }
    }
}
