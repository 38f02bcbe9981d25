//! `stylefilter study paper-design` and `study analyse` end to end: a design
//! file, a synthetic result file, and the tables and figures they produce.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use stylefilter::motion::rng::SplitMix64;
use stylefilter::study::{write_csv, Response, StudyDesign};

fn scratch(name: &str) -> PathBuf {
    crate::common::fresh_dir(&format!("cli-study-{name}"))
}

#[test]
fn cli_writes_paper_design_and_analyses_results() {
    let dir = scratch("paper");
    let design_path = dir.join("design.json");
    let exe = env!("CARGO_BIN_EXE_stylefilter");
    let out = Command::new(exe)
        .args(["study", "paper-design", "--out"])
        .arg(&design_path)
        .args([
            "--input",
            "walk=https://example.org/walk.bvh",
            "--input",
            "run=https://example.org/run.bvh",
        ])
        .args(["--filter", "old=elderish", "--filter", "fem=feminine@2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let design = StudyDesign::from_json(
        "design.json",
        &std::fs::read_to_string(&design_path).unwrap(),
    )
    .unwrap();
    assert_eq!(design.stimuli.len(), 2 + 2 * 2);

    let mut rng = SplitMix64::new(3);
    let mut rows = Vec::new();
    for p in 0..8u32 {
        for (trial, s) in design.stimuli.iter().enumerate() {
            for scale in &design.scales {
                let level = rng.below(5) as u32;
                rows.push(Response {
                    participant_id: format!("p{p}"),
                    participant_index: p,
                    study_id: design.id.clone(),
                    trial_index: trial as u32,
                    stimulus_id: s.id.clone(),
                    practice: false,
                    scale: scale.id.clone(),
                    score: scale.scores[level as usize],
                    level_index: level,
                    response_time_ms: 900.0,
                    seed: 1,
                    attention_check: false,
                    url_params: BTreeMap::new(),
                });
            }
        }
    }
    let results = dir.join("results.csv");
    std::fs::write(&results, write_csv(&rows)).unwrap();
    let out_dir = dir.join("analysis");
    let out = Command::new(exe)
        .args(["study", "analyse", "--design"])
        .arg(&design_path)
        .arg("--out")
        .arg(&out_dir)
        .arg(&results)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.starts_with("8 participants (0 excluded); "),
        "{stdout}"
    );
    assert!(
        stdout.contains(" of 4 outputs significant at p < 0.05"),
        "{stdout}"
    );
    for f in [
        "means.csv",
        "tests.csv",
        "participants.csv",
        "analysis.json",
        "fig8.svg",
        "fig9.svg",
    ] {
        assert!(out_dir.join(f).is_file(), "{f} written");
    }

    // A malformed result file exits 2 and names the file and line.
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, write_csv(&rows).replacen(",900,", ",soon,", 1)).unwrap();
    let out = Command::new(exe)
        .args(["study", "analyse", "--design"])
        .arg(&design_path)
        .arg("--out")
        .arg(&out_dir)
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.csv:2:"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
