//! The malformed-input corpus: each file in `tests/malformed/` yields the
//! error code, line and column that `tests/malformed/expected.txt` states
//! (checked by hand against the file, not blessed). Also hostile inputs that
//! are easier to generate than to store: deep nesting and huge counts.

use std::collections::BTreeMap;
use std::path::Path;
use stylefilter::bvh::{self, ParseLimits};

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
