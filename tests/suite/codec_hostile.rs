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

    // And it applies: a clip of the skeleton it expects comes out moved
    // (finite, every frame), and at α 0 unchanged.
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 \
         Zrotation Xrotation Yrotation\n  JOINT Head\n  {\n   OFFSET 0 10 0\n   CHANNELS 3 \
         Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 5 0\n   }\n  }\n }\n}\n\
         MOTION\nFrames: 12\nFrame Time: 0.0333333\n",
    );
    for f in 0..12 {
        let s = (f as f64 * 0.5).sin();
        text += &format!(
            "{:.3} 90 0 {:.3} {:.3} 0 {:.3} 2 0 {:.3} 0 1\n",
            f as f64 * 2.0,
            3.0 * s,
            2.0 * s,
            5.0 * s,
            -4.0 * s
        );
    }
    let clip = stylefilter::motion::bvh::parse("hips_spine_head.bvh", &text)
        .unwrap()
        .clip;
    let predictor = FilterPredictor::new(&filter).unwrap();
    let apply = |alpha: f64| {
        predictor
            .apply(
                &clip,
                &stylefilter::filter::ApplyOptions {
                    alpha,
                    speed: stylefilter::filter::SpeedMode::Keep,
                    ..Default::default()
                },
            )
            .expect("the v1 vector's filter applies to a Hips/Spine/Head clip")
    };
    let rotations = |c: &stylefilter::Clip| -> Vec<f64> {
        (0..c.frame_count())
            .flat_map(|f| c.frame(f)[3..].to_vec())
            .collect()
    };
    let (input, still, moved) = (
        rotations(&clip),
        rotations(&apply(0.0)),
        rotations(&apply(1.0)),
    );
    assert_eq!(moved.len(), input.len());
    assert!(moved.iter().all(|v| v.is_finite()), "{moved:?}");
    let most = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(most(&still, &input) < 1e-9, "α 0 moved the clip");
    // Channel values are radians inside; the filter's deltas are a few
    // hundredths of a radian.
    let m = most(&moved, &input);
    assert!(m > 0.01, "α 1 left the clip as it was: {m} rad at most");
}
