//! A user's own files train with the roles the user gives, whatever their
//! names: in the CLI (`stylefilter train`) and in the Worker's door (the
//! `Workspace` the page drives). Names that do say a content (the dataset's
//! `<set>_<content>_<style>_<take>`) still group by it.

use std::path::Path;
use std::process::Command;
use stylefilter::app::demo::{demo_clip, DemoContent, DemoStyle};
use stylefilter::app::protocol::{TrainClipSpec, TrainParams};
use stylefilter::app::workspace::{TrainingStep, Workspace};
use stylefilter::filter::roles::Role;
use stylefilter::filter::Preset;

fn bvh(content: DemoContent, style: DemoStyle, cycles: usize) -> Vec<u8> {
    stylefilter::motion::bvh::write(&demo_clip(content, style, cycles)).into_bytes()
}

/// Writes the files and runs `stylefilter train --preset unified` on them.
fn cli_train(
    dir: &Path,
    neutral: &[(&str, Vec<u8>)],
    styled: &[(&str, Vec<u8>)],
    extra: &[&str],
) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_stylefilter"));
    cmd.current_dir(dir).arg("train").arg("--neutral");
    for (name, bytes) in neutral {
        std::fs::write(dir.join(name), bytes).unwrap();
        cmd.arg(name);
    }
    cmd.arg("--styled");
    for (name, bytes) in styled {
        std::fs::write(dir.join(name), bytes).unwrap();
        cmd.arg(name);
    }
    cmd.args(["--preset", "unified", "-o", "out.filter.json"])
        .args(extra)
        .output()
        .unwrap()
}

fn attribute_of(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("out.filter.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["attribute"].as_str().unwrap().to_string()
}

#[test]
fn cli_trains_files_whose_names_say_nothing_with_the_roles_given() {
    let dir = crate::common::fresh_dir("own-files");
    let out = cli_train(
        &dir,
        &[
            (
                "me_walking.bvh",
                bvh(DemoContent::Walk, DemoStyle::Neutral, 2),
            ),
            (
                "me_walking2.bvh",
                bvh(DemoContent::Walk, DemoStyle::Neutral, 3),
            ),
        ],
        &[("grandpa.bvh", bvh(DemoContent::Walk, DemoStyle::Old, 2))],
        &["--attribute", "elderly"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(attribute_of(&dir), "elderly");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_trains_the_xia_naming() {
    let dir = crate::common::fresh_dir("xia-names");
    let out = cli_train(
        &dir,
        &[(
            "neutral_01_000.bvh",
            bvh(DemoContent::Walk, DemoStyle::Neutral, 2),
        )],
        &[("old_13_000.bvh", bvh(DemoContent::Walk, DemoStyle::Old, 2))],
        &["--attribute", "old"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_content_flag_groups_by_hand_and_a_split_says_what_is_missing() {
    let dir = crate::common::fresh_dir("content-flag");
    let neutral = [("a.bvh", bvh(DemoContent::Walk, DemoStyle::Neutral, 2))];
    let styled = [("b.bvh", bvh(DemoContent::Walk, DemoStyle::Old, 2))];
    // One content for every clip.
    let out = cli_train(&dir, &neutral, &styled, &["--content", "stroll"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Per clip: two contents, each with one kind only, cannot train; the
    // message names each content and what it lacks.
    let out = cli_train(
        &dir,
        &neutral,
        &styled,
        &["--content", "a.bvh=walk", "b.bvh=run"],
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("content \"walk\" has only neutral clips (a.bvh)")
            && err.contains("content \"run\" has only styled clips (b.bvh)")
            && err.contains("--content"),
        "{err}"
    );
    // A FILE=CONTENT entry naming no clip is refused, not ignored.
    let out = cli_train(&dir, &neutral, &styled, &["--content", "c.bvh=walk"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("c.bvh is not one of"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn train_in_workspace(ws: &mut Workspace, specs: &[TrainClipSpec]) -> Result<String, String> {
    let params = TrainParams {
        preset: Preset::Unified,
        gp_cycles: Some(5),
        max_gp_rows: Some(60),
    };
    ws.start_training("j", specs, &params)
        .map_err(|e| e.to_string())?;
    loop {
        match ws.step_training("j", 5).map_err(|e| e.to_string())? {
            Some(TrainingStep::Running(_)) => {}
            Some(TrainingStep::Done { filter, .. }) => return Ok(filter.attribute.clone()),
            None => return Err("job vanished".into()),
        }
    }
}

fn spec(id: &str, role: Role, content: Option<&str>) -> TrainClipSpec {
    TrainClipSpec {
        clip_id: id.into(),
        role,
        content: content.map(str::to_string),
    }
}

#[test]
fn the_workers_door_trains_own_files_and_still_groups_dataset_names() {
    let mut ws = Workspace::new();
    let elderly = Role::Styled {
        attribute: "elderly".into(),
    };
    ws.load_clip(
        "n1",
        "me_walking.bvh",
        &bvh(DemoContent::Walk, DemoStyle::Neutral, 2),
    )
    .unwrap();
    ws.load_clip(
        "n2",
        "me_walking2.bvh",
        &bvh(DemoContent::Walk, DemoStyle::Neutral, 3),
    )
    .unwrap();
    ws.load_clip(
        "s",
        "grandpa.bvh",
        &bvh(DemoContent::Walk, DemoStyle::Old, 2),
    )
    .unwrap();
    let got = train_in_workspace(
        &mut ws,
        &[
            spec("n1", Role::Neutral, None),
            spec("n2", Role::Neutral, None),
            spec("s", elderly.clone(), None),
        ],
    );
    assert_eq!(got.as_deref(), Ok("elderly"));

    // The dataset's names: walks and runs each pair up by content.
    let old = Role::Styled {
        attribute: "elderish".into(),
    };
    for (id, name, content, style) in [
        (
            "wn",
            "dataset-1_walk_normal_001.bvh",
            DemoContent::Walk,
            DemoStyle::Neutral,
        ),
        (
            "wo",
            "dataset-1_walk_old_001.bvh",
            DemoContent::Walk,
            DemoStyle::Old,
        ),
        (
            "rn",
            "dataset-1_run_normal_001.bvh",
            DemoContent::Run,
            DemoStyle::Neutral,
        ),
        (
            "ro",
            "dataset-1_run_old_001.bvh",
            DemoContent::Run,
            DemoStyle::Old,
        ),
    ] {
        ws.load_clip(id, name, &bvh(content, style, 2)).unwrap();
    }
    let got = train_in_workspace(
        &mut ws,
        &[
            spec("wn", Role::Neutral, None),
            spec("rn", Role::Neutral, None),
            spec("wo", old.clone(), None),
            spec("ro", old.clone(), None),
        ],
    );
    assert_eq!(got.as_deref(), Ok("elderish"));

    // Contents set by hand that split neutral from styled: the message says so.
    let err = train_in_workspace(
        &mut ws,
        &[
            spec("n1", Role::Neutral, Some("walk")),
            spec("s", elderly, Some("run")),
        ],
    )
    .unwrap_err();
    assert!(
        err.contains("content \"walk\" has only neutral clips (me_walking.bvh)"),
        "{err}"
    );
}

#[test]
fn cli_evaluate_with_a_filter_gives_closure_across_alpha() {
    let dir = crate::common::fresh_dir("evaluate-alphas");
    let out = cli_train(
        &dir,
        &[(
            "walk_neutral.bvh",
            bvh(DemoContent::Walk, DemoStyle::Neutral, 2),
        )],
        &[("walk_old.bvh", bvh(DemoContent::Walk, DemoStyle::Old, 2))],
        &[],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(
        dir.join("run_neutral.bvh"),
        bvh(DemoContent::Run, DemoStyle::Neutral, 2),
    )
    .unwrap();
    std::fs::write(
        dir.join("run_old.bvh"),
        bvh(DemoContent::Run, DemoStyle::Old, 2),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_stylefilter"))
        .current_dir(&dir)
        .args([
            "evaluate",
            "--filter",
            "out.filter.json",
            "--input",
            "run_neutral.bvh",
            "--styled",
            "run_old.bvh",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert_eq!(rows.len(), 5, "{text}");
    // α 0 is the input itself: no closure.
    assert!(
        rows[0].split_whitespace().nth(1) == Some("-0.000")
            || rows[0].split_whitespace().nth(1) == Some("+0.000"),
        "{text}"
    );
    assert!(text.contains("rotation closure peaks at alpha"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}
