//! Every link in `tests/hostile_links/` (made by `generate.py` there from
//! the format's description) is refused with the code and message that
//! `expected.txt` lists for it: a value, never a panic, and nothing
//! allocated past the codec's ceilings. The frozen valid vector
//! `tests/share_vectors/v1_tiny.link` (same generator) still decodes, so
//! version 1 keeps reading after the format moves on.

use std::collections::BTreeMap;
use std::path::PathBuf;
use stylefilter::codec::{decode_link, Shared};
use stylefilter::filter::FilterPredictor;

fn dir(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests")).join(name)
}

/// `name<TAB>code<TAB>message` per line; `#` starts a comment.
fn expected() -> BTreeMap<String, (String, String)> {
    let text = std::fs::read_to_string(dir("hostile_links/expected.txt")).expect("expected.txt");
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let mut parts = l.splitn(3, '\t');
            let name = parts.next().unwrap().to_string();
            let code = parts.next().expect("code").to_string();
            let message = parts.next().expect("message").to_string();
            (name, (code, message))
        })
        .collect()
}

#[test]
fn every_hostile_link_is_refused_with_its_expected_message() {
    let expected = expected();
    let mut seen = 0;
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir("hostile_links"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "link"))
        .collect();
    entries.sort();
    let mut failures = Vec::new();
    for path in entries {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let link = std::fs::read_to_string(&path).unwrap();
        let got = match decode_link(link.trim_end()) {
            Ok(_) => ("accepted".to_string(), String::new()),
            Err(e) => (e.code().to_string(), e.to_string()),
        };
        println!("{name}\t{}\t{}", got.0, got.1);
        match expected.get(&name) {
            Some((code, message)) if *code == got.0 && got.1.contains(message.as_str()) => {}
            other => failures.push(format!("{name}: expected {other:?}, got {got:?}")),
        }
        seen += 1;
    }
    assert!(seen >= 20, "only {seen} hostile links");
    assert_eq!(seen, expected.len(), "every expected entry has a link file");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_frozen_v1_vector_decodes_to_its_filter_and_applies() {
    let link = std::fs::read_to_string(dir("share_vectors/v1_tiny.link")).unwrap();
    let Shared::Filter(filter) = decode_link(link.trim_end()).expect("v1 vector decodes") else {
        panic!("not a filter link");
    };
    assert_eq!(filter.attribute, "elderish");
    assert_eq!(filter.motion_root, "Hips");
    assert_eq!(filter.joints, ["Spine", "Head"]);
    assert!(filter.include_root_tilt);
    assert_eq!(filter.step_ratio, 0.8);
    assert_eq!(filter.provenance.preset, "unified");
    assert_eq!(filter.provenance.clips[1].1, "styled:elderish");
    assert_eq!(filter.model.dim, 9);
    assert_eq!(filter.model.offset[4], 0.04);
    // Exact f64 blocks: the generator's sin() values come back bit for bit.
    let x = filter.model.parts[0].gp.x_train();
    assert_eq!(x.shape(), (6, 9));
    assert_eq!(x[(1, 0)], 0.3 * (std::f64::consts::TAU / 6.0).sin());
    // And the rebuilt GP predicts finite deltas.
    FilterPredictor::new(&filter).expect("filter predictor");
    let predictor = filter.model.predictor().expect("model predictor");
    let mut delta = vec![0.0; 9];
    predictor.delta_into(&[0.1; 9], &mut delta).unwrap();
    assert!(delta.iter().all(|v| v.is_finite()), "{delta:?}");
}
