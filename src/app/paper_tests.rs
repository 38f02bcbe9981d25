use super::*;
use crate::app::demo::{demo_clip, DemoContent, DemoStyle};
use crate::filter::Preset;

#[test]
fn the_grid_needs_44_distinct_files_walks_first() {
    let styles: Vec<&str> = PAPER_ATTRIBUTES.iter().map(|(s, _)| *s).collect();
    let names = grid_file_names(&styles);
    // 2 neutral walks + 6 x 2 styled walks + 6 neutral inputs + 6 x 4
    // styled takes of the contents that have them.
    assert_eq!(names.len(), 2 + 12 + 6 + 24);
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len());
    assert!(names[..14].iter().all(|n| n.starts_with("dataset-1_walk_")));
    assert!(names.contains(&"dataset-1_kick_normal_001.bvh".to_string()));
    assert!(!names.iter().any(|n| n.starts_with("dataset-1_kick_old")));
    assert!(names.contains(&"dataset-1_bow_masculinity_001.bvh".to_string()));
    // One row needs only its own styled files.
    assert_eq!(grid_file_names(&["old"]).len(), 2 + 2 + 6 + 4);
}

#[test]
fn every_grid_file_is_in_the_dataset() {
    let Some(dir) = crate::app::dataset::local_data_dir() else {
        return;
    };
    let styles: Vec<&str> = PAPER_ATTRIBUTES.iter().map(|(s, _)| *s).collect();
    for name in grid_file_names(&styles) {
        assert!(
            std::path::Path::new(dir).join(&name).is_file(),
            "{name} missing from the dataset"
        );
    }
    // The contents said to lack styled takes really do (else the grid would
    // hide closures it could show).
    for c in GRID_CONTENTS.iter().filter(|c| !c.has_styled_takes) {
        let styled = clip_file_name(c.content, "old", 1);
        assert!(!std::path::Path::new(dir).join(styled).exists());
    }
}

fn named(content: DemoContent, style: DemoStyle, cycles: usize, name: &str) -> Clip {
    let mut clip = demo_clip(content, style, cycles);
    clip.name = name.to_string();
    clip
}

/// The project's own demo motions under dataset names: walks to train the
/// happy-looking row, a run with no happy take, and the wave (as "bow")
/// with one. The other contents are missing.
fn demo_library() -> Library {
    let mut library = Library::default();
    let clips = [
        (
            DemoContent::Walk,
            DemoStyle::Neutral,
            2,
            "dataset-1_walk_normal_001.bvh",
        ),
        (
            DemoContent::Walk,
            DemoStyle::Happy,
            2,
            "dataset-1_walk_happy_001.bvh",
        ),
        (
            DemoContent::Run,
            DemoStyle::Neutral,
            2,
            "dataset-1_run_normal_001.bvh",
        ),
        (
            DemoContent::Wave,
            DemoStyle::Neutral,
            2,
            "dataset-1_bow_normal_001.bvh",
        ),
        (
            DemoContent::Wave,
            DemoStyle::Happy,
            2,
            "dataset-1_bow_happy_001.bvh",
        ),
    ];
    for (content, style, cycles, name) in clips {
        assert!(library.add(named(content, style, cycles, name)));
    }
    library
}

/// The paper's method with short optimiser runs: the test pins the grid's
/// bookkeeping, not the fit quality.
fn quick_params() -> LearnParams {
    let mut params = LearnParams::preset(Preset::Paper);
    params.gp_cycles = 3;
    params.max_gp_rows = 30;
    params.mgpm.cycles = 5;
    params.mgpm.stage1_cycles = 2;
    params.mgpm.max_frames = 40;
    params
}

#[test]
fn a_row_gives_six_cells_closure_only_where_a_styled_take_exists() {
    let happy_row = PAPER_ATTRIBUTES
        .iter()
        .position(|(s, _)| *s == "happy")
        .unwrap();
    let mut run = PaperRun::new(demo_library(), quick_params(), &[happy_row]).unwrap();
    let mut steps = 0;
    let mut saw_training = false;
    let mut cells = Vec::new();
    loop {
        let progress = run.step(2);
        saw_training |= progress.learn.is_some();
        cells.extend(run.take_cells());
        steps += 1;
        assert!(steps < 10_000, "the run must end");
        if progress.done {
            assert_eq!(progress.cells_done, 6);
            assert_eq!(progress.rows_done, 1);
            break;
        }
    }
    assert!(saw_training, "training progress is reported");
    assert!(run.filter("happy-looking").is_some());
    assert!(run.filter("elderish").is_none());
    assert_eq!(cells.len(), GRID_CONTENTS.len());
    for (cell, column) in cells.iter().zip(GRID_CONTENTS) {
        match (column.content, cell) {
            ("run", Ok(c)) => {
                assert_eq!(c.attribute, "happy-looking");
                assert!(c.evaluation.is_none(), "no happy run to compare with");
                assert_eq!(c.output.frame_count(), c.input.frame_count());
                assert_ne!(
                    c.output.values, c.input.values,
                    "the filter changes the run"
                );
            }
            ("bow", Ok(c)) => {
                let e = c.evaluation.as_ref().expect("a happy take exists");
                assert!(e.rotation_deg.closure.is_finite());
                assert_eq!(e.styled_takes, 1);
            }
            (content, Err(f)) => {
                assert!(!["run", "bow"].contains(&content), "{f:?}");
                assert_eq!(f.content, content);
                assert_eq!(f.code, "param.invalid");
                assert!(f.message.contains(content), "{}", f.message);
            }
            (content, Ok(_)) => panic!("{content} has no input clip, yet a cell came back"),
        }
    }
}

#[test]
fn a_row_without_training_walks_fails_all_its_cells_and_the_run_goes_on() {
    let rows = [0, 5]; // masculine: no walks in the library; happy: trains.
    let mut run = PaperRun::new(demo_library(), quick_params(), &rows).unwrap();
    let cells = run.run(50);
    assert_eq!(cells.len(), 12);
    assert!(cells[..6]
        .iter()
        .all(|c| c.as_ref().is_err_and(|f| f.attribute == "masculine")));
    assert!(cells[6..].iter().any(|c| c.is_ok()));
    assert!(run.progress().done);
}

#[test]
fn rows_outside_the_six_attributes_are_rejected() {
    let err = PaperRun::new(demo_library(), quick_params(), &[6])
        .err()
        .unwrap();
    assert_eq!(err.code(), "param.invalid");
}

#[test]
fn the_grid_study_has_the_papers_42_stimuli_with_dataset_urls_and_links() {
    let links: Vec<(String, String)> = PAPER_ATTRIBUTES
        .iter()
        .map(|(_, a)| {
            (
                a.to_string(),
                format!("http://127.0.0.1:8000/#f=link-of-{a}"),
            )
        })
        .collect();
    let design = grid_study_design("http://127.0.0.1:8000/dataset", &links).unwrap();
    assert_eq!(design.stimuli.len(), 42);
    let first = &design.stimuli[0];
    assert_eq!(first.id, "walk-left");
    match &first.kind {
        crate::study::design::StimulusKind::Input { clip } => assert_eq!(
            clip.url.as_deref(),
            Some("http://127.0.0.1:8000/dataset/dataset-1_walk-left_normal_001.bvh")
        ),
        other => panic!("first stimulus is an input, got {other:?}"),
    }
    let out = design.stimulus("dance-short+sad-looking").unwrap();
    match &out.kind {
        crate::study::design::StimulusKind::Filtered {
            filter_link,
            alpha,
            attribute,
            ..
        } => {
            assert_eq!(
                filter_link.as_deref(),
                Some("http://127.0.0.1:8000/#f=link-of-sad-looking")
            );
            assert_eq!(*alpha, 1.5, "the paper's alpha");
            assert_eq!(attribute, "sad-looking");
        }
        other => panic!("a filtered stimulus, got {other:?}"),
    }
    // Every attribute lies at one end of one of the paper's scales, so the
    // analysis knows which direction each one-tailed test looks.
    for (_, a) in PAPER_ATTRIBUTES {
        assert!(design.scales.iter().any(|s| s.end_for(a).is_some()), "{a}");
    }
}
