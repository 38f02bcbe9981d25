//! The malformed-input corpus: each file in `tests/malformed/` yields the
//! error code, line and column that `tests/malformed/expected.txt` states
//! (checked by hand against the file, not blessed). Also hostile inputs that
//! are easier to generate than to store: deep nesting and huge counts.

use std::collections::BTreeMap;
use std::path::Path;
use stylefilter::motion::bvh::{self, ParseLimits};

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/malformed");

/// `file -> (code, line, column)` from the manifest.
fn manifest() -> BTreeMap<String, (String, usize, usize)> {
    let text = std::fs::read_to_string(Path::new(CORPUS).join("expected.txt")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f.len(), 4, "manifest line `{l}`: file code line column");
            let line = f[2].parse().unwrap();
            let column = f[3].parse().unwrap();
            (f[0].to_string(), (f[1].to_string(), line, column))
        })
        .collect()
}

#[test]
fn every_malformed_file_yields_its_expected_error_code_line_and_column() {
    let expected = manifest();
    let mut on_disk: Vec<String> = std::fs::read_dir(CORPUS)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".bvh"))
        .collect();
    on_disk.sort();
    let listed: Vec<String> = expected.keys().cloned().collect();
    assert_eq!(on_disk, listed, "corpus files and manifest entries differ");
    assert!(listed.len() >= 25, "the corpus needs at least 25 files");
    let mut mismatches = Vec::new();
    for (file, (code, line, column)) in &expected {
        let bytes = std::fs::read(Path::new(CORPUS).join(file)).unwrap();
        match bvh::parse_bytes(file, &bytes) {
            Ok(_) => mismatches.push(format!("{file}: parsed without error")),
            Err(e) => {
                assert!(e
                    .to_string()
                    .starts_with(&format!("{file}:{}:{}: ", e.line, e.column)));
                if (e.code(), e.line, e.column) != (code.as_str(), *line, *column) {
                    mismatches.push(format!(
                        "{file} {} {} {}   # got: {e}",
                        e.code(),
                        e.line,
                        e.column
                    ));
                }
            }
        }
    }
    assert!(
        mismatches.is_empty(),
        "mismatches:\n{}",
        mismatches.join("\n")
    );
}

/// A valid header with `joints` nested one inside the other.
fn nested_joints(joints: usize) -> String {
    let mut text = String::from(
        "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n",
    );
    for i in 1..joints {
        text.push_str(&format!(
            "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n"
        ));
    }
    for _ in 0..joints {
        text.push_str("}\n");
    }
    text
}

#[test]
fn deep_nesting_hits_the_joint_limit_without_overflowing_the_stack() {
    // 200,000 levels would overflow a recursive parser's stack.
    let text = nested_joints(200_000);
    let err = bvh::parse("deep.bvh", &text).unwrap_err();
    assert_eq!(err.code(), "bvh.limit");
    // The 1,001st joint is the 1,000th JOINT keyword: 5 header lines, 4 per joint.
    assert_eq!(err.line, 5 + 4 * 999 + 1, "{err}");
}

#[test]
fn unclosed_deep_nesting_is_reported_not_overflowed() {
    let limits = ParseLimits {
        max_joints: 1_000_000,
        max_channels: 1_000_000,
        ..ParseLimits::default()
    };
    let mut text = nested_joints(100_000);
    text.truncate(text.find("}\n").unwrap());
    let err = bvh::parse_with_limits("open.bvh", &text, &limits).unwrap_err();
    assert_eq!(err.code(), "bvh.unbalanced_braces", "{err}");
}

#[test]
fn channel_total_over_the_limit_is_reported_at_its_channels_line() {
    let limits = ParseLimits {
        max_channels: 10,
        ..ParseLimits::default()
    };
    // 3 + 1 + 1 + ... : the 9th joint brings the total to 11.
    let text = nested_joints(20);
    let err = bvh::parse_with_limits("wide.bvh", &text, &limits).unwrap_err();
    assert_eq!(err.code(), "bvh.limit");
    assert_eq!(err.line, 5 + 4 * 8, "{err}");
}

#[test]
fn declared_values_over_the_limit_fail_before_reading_frames() {
    let limits = ParseLimits {
        max_values: 1_000,
        ..ParseLimits::default()
    };
    let mut text = nested_joints(2);
    text.push_str("MOTION\nFrames: 300\nFrame Time: 0.01\n");
    let err = bvh::parse_with_limits("long.bvh", &text, &limits).unwrap_err();
    assert_eq!(err.code(), "bvh.limit");
    assert_eq!((err.line, err.column), (13, 9), "{err}");
}

#[test]
fn a_huge_declared_frame_count_with_little_data_is_an_error_not_an_allocation() {
    // 1,000,000 frames x 6,000 channels would be 48 GB if reserved up front;
    // within the limits it must fail on the missing frames instead.
    let limits = ParseLimits {
        max_values: u64::MAX,
        ..ParseLimits::default()
    };
    let mut text = nested_joints(2);
    text.push_str("MOTION\nFrames: 1000000\nFrame Time: 0.01\n0 0 0 0\n");
    let err = bvh::parse_with_limits("claims.bvh", &text, &limits).unwrap_err();
    assert_eq!(err.code(), "bvh.frame_count", "{err}");
    assert_eq!(err.line, 15);
}

#[test]
fn a_garbage_token_of_megabytes_gives_a_short_message() {
    let text = format!(
        "HIERARCHY\nROOT a\n{{\nOFFSET 0 {} 0\n",
        "x".repeat(5_000_000)
    );
    let err = bvh::parse("junk.bvh", &text).unwrap_err();
    assert_eq!(err.code(), "bvh.not_a_number");
    assert!(err.to_string().len() < 200, "{}", err.to_string().len());
}
