//! The app session natively: clip rows, broken files, training as a
//! stepper with cancel, the α cache, skeleton mismatch, the protocol loop.

use super::session::{next_budget, Bulk, Session};
use super::*;
use crate::app::demo::{demo_clip, DemoContent, DemoStyle};
use crate::app::protocol::{Kind, PROTOCOL_VERSION};
use crate::filter::{Preset, StyleFilter};
use serde_json::Value;

fn demo_bvh(content: DemoContent, style: DemoStyle) -> Vec<u8> {
    bvh::write(&demo_clip(content, style, 2)).into_bytes()
}

fn specs() -> Vec<TrainClipSpec> {
    vec![
        TrainClipSpec {
            clip_id: "n".into(),
            role: Role::Neutral,
            content: None,
        },
        TrainClipSpec {
            clip_id: "o".into(),
            role: Role::Styled {
                attribute: "elderish".into(),
            },
            content: None,
        },
    ]
}

/// Quick training: few GP cycles keep the test short; the path is the same.
fn quick() -> TrainParams {
    TrainParams {
        preset: Preset::Unified,
        gp_cycles: Some(3),
        max_gp_rows: Some(60),
    }
}

fn workspace_with_walks() -> Workspace {
    let mut ws = Workspace::new();
    let n = demo_bvh(DemoContent::Walk, DemoStyle::Neutral);
    let o = demo_bvh(DemoContent::Walk, DemoStyle::Old);
    ws.load_clip("n", "demo_walk_neutral.bvh", &n).unwrap();
    ws.load_clip("o", "demo_walk_old.bvh", &o).unwrap();
    ws
}

fn train(ws: &mut Workspace, job: &str) -> (StyleFilter, Vec<u8>, usize) {
    ws.start_training(job, &specs(), &quick()).unwrap();
    for steps in 1..10_000 {
        match ws.step_training(job, 2).unwrap().expect("job exists") {
            TrainingStep::Running(_) => {}
            TrainingStep::Done { filter, bytes, .. } => return (*filter, bytes, steps),
        }
    }
    panic!("training did not finish in 10,000 steps");
}

#[test]
fn a_loaded_clip_gives_its_row_with_the_role_guessed_from_the_name() {
    let mut ws = Workspace::new();
    let bytes = demo_bvh(DemoContent::Walk, DemoStyle::Old);
    let s = ws
        .load_clip("c1", "dataset-1_walk_old_001.bvh", &bytes)
        .unwrap();
    assert_eq!(s.clip_id, "c1");
    assert_eq!(s.name, "dataset-1_walk_old_001.bvh");
    assert_eq!(
        s.role,
        Role::Styled {
            attribute: "elderish".into()
        }
    );
    assert_eq!(s.guess.as_ref().unwrap().content, "walk");
    assert!(s.frame_count > 10);
    assert!((s.duration_secs - s.frame_count as f64 * s.frame_time_secs).abs() < 1e-12);
    assert!((s.fps * s.frame_time_secs - 1.0).abs() < 1e-9);
    assert!(s.skeleton_text.contains("root Hips"), "{}", s.skeleton_text);
    assert!(s.warnings.is_empty());
    // A name with no structure is a test clip until the user says otherwise.
    let s = ws.load_clip("c2", "mocap.bvh", &bytes).unwrap();
    assert_eq!(s.role, Role::Test);
}

#[test]
fn a_broken_file_gives_its_line_and_keeps_the_other_clips() {
    let mut ws = workspace_with_walks();
    let broken = b"HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
    let e = ws.load_clip("bad", "broken.bvh", broken).unwrap_err();
    let p = crate::app::protocol::ErrorPayload::from_error(&e);
    assert_eq!(p.code, "bvh.not_a_number");
    assert_eq!(p.line, Some(4));
    assert_eq!(p.file.as_deref(), Some("broken.bvh"));
    assert!(ws.clip("bad").is_err(), "nothing is kept for a broken file");
    assert!(ws.clip("n").is_ok() && ws.clip("o").is_ok());
}

#[test]
fn training_steps_to_a_filter_file_that_reads_back() {
    let mut ws = workspace_with_walks();
    let (filter, bytes, steps) = train(&mut ws, "j");
    assert!(steps > 2, "small budgets give several steps ({steps})");
    assert_eq!(filter.attribute, "elderish");
    assert_eq!(bytes, files::filter_file_bytes(&filter).unwrap());
    let back = files::read_filter_file("f.json", &bytes).unwrap();
    assert_eq!(
        files::filter_file_bytes(&back).unwrap(),
        bytes,
        "exact round trip"
    );
    assert_eq!(ws.running_jobs(), 0, "a finished job is removed");
    assert!(ws.step_training("j", 1).unwrap().is_none());
}

#[test]
fn a_cancelled_job_stops_between_steps() {
    let mut ws = workspace_with_walks();
    ws.start_training("j", &specs(), &quick()).unwrap();
    assert!(matches!(
        ws.step_training("j", 1).unwrap(),
        Some(TrainingStep::Running(_))
    ));
    let e = ws.start_training("j", &specs(), &quick()).unwrap_err();
    assert_eq!(e.code(), "workspace.duplicate_job");
    assert!(ws.cancel("j"));
    assert!(ws.step_training("j", 1).unwrap().is_none());
    assert!(!ws.cancel("j"));
    // Retraining under the same id starts afresh.
    let (filter, _, _) = train(&mut ws, "j");
    assert_eq!(filter.attribute, "elderish");
}

#[test]
fn alpha_changes_only_the_output_and_zero_gives_the_input_back() {
    let mut ws = workspace_with_walks();
    let (_, bytes, _) = train(&mut ws, "j");
    ws.load_filter("f", &bytes).unwrap();
    let one = ws
        .apply("f", "n", Some(1.0), SpeedMode::Keep, None)
        .unwrap();
    let again = ws
        .apply("f", "n", Some(1.0), SpeedMode::Keep, None)
        .unwrap();
    assert_eq!(
        one.values, again.values,
        "the cached deltas give the same output"
    );
    let zero = ws
        .apply("f", "n", Some(0.0), SpeedMode::Keep, None)
        .unwrap();
    let input = ws.clip("n").unwrap();
    let worst = zero
        .values
        .iter()
        .zip(&input.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // Radians (and file units for the root position): exp-map round trip.
    assert!(worst < 1e-6, "alpha 0 differs from the input by {worst}");
    let moved = one
        .values
        .iter()
        .zip(&zero.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "alpha 1 changes the motion ({moved})");
    let e = ws
        .apply("f", "n", Some(f64::NAN), SpeedMode::Keep, None)
        .unwrap_err();
    assert_eq!(e.code(), "filter.param");
}

#[test]
fn the_session_apply_fills_one_recycled_buffer_with_the_workspace_output_for_every_speed() {
    let mut s = Session::new();
    let n = demo_bvh(DemoContent::Walk, DemoStyle::Neutral);
    let o = demo_bvh(DemoContent::Walk, DemoStyle::Old);
    for (id, name, bytes) in [
        ("n", "demo_walk_neutral.bvh", &n),
        ("o", "demo_walk_old.bvh", &o),
    ] {
        let load = header(
            "loadClip",
            1,
            &format!(r#","clipId":"{id}","name":"{name}""#),
        );
        assert_eq!(s.handle_json(&load, Some(bytes)).kind, Kind::ClipLoaded);
    }
    let mut ws = workspace_with_walks();
    let (_, bytes, _) = train(&mut ws, "j");
    ws.load_filter("f", &bytes).unwrap();
    let load = header("loadFilter", 2, r#","filterId":"f""#);
    assert_eq!(s.handle_json(&load, Some(&bytes)).kind, Kind::FilterLoaded);
    let mut last_buffer = None;
    for (k, (alpha, speed)) in [
        (0.7, "keep"),
        (1.3, "frameTime"),
        (0.4, "resample"),
        (1.0, "keep"),
    ]
    .into_iter()
    .enumerate()
    {
        let apply = header(
            "apply",
            3 + k as u64,
            &format!(r#","filterId":"f","clipId":"n","alpha":{alpha},"speed":"{speed}""#),
        );
        let out = s.handle_json(&apply, None);
        assert_eq!(out.kind, Kind::Applied, "{}", out.json);
        let mode = serde_json::from_value(Value::String(speed.into())).unwrap();
        let expected = ws.apply("f", "n", Some(alpha), mode, None).unwrap();
        let reply = parse(&out.json);
        assert_eq!(reply["frameTimeSecs"], expected.frame_time_secs, "{speed}");
        assert_eq!(reply["frameCount"], expected.frame_count(), "{speed}");
        assert_eq!(reply["channelCount"], expected.channel_count(), "{speed}");
        let Bulk::Frames(frames) = out.bulk else {
            panic!("frames travel as bulk");
        };
        let as_f32: Vec<f32> = expected.values.iter().map(|&v| v as f32).collect();
        assert_eq!(
            frames, as_f32,
            "{speed}: exactly the output's values as f32"
        );
        // What the door does once it copied them out: the next apply of
        // the same size fills this buffer again.
        if speed == "keep" && k > 0 {
            assert_eq!(Some(frames.as_ptr()), last_buffer, "the recycled buffer");
        }
        last_buffer = Some(frames.as_ptr());
        s.recycle_frames(frames);
    }
}

#[test]
fn a_mismatched_skeleton_names_the_joints_it_lacks() {
    let mut ws = workspace_with_walks();
    let (_, bytes, _) = train(&mut ws, "j");
    ws.load_filter("f", &bytes).unwrap();
    let mut other = demo_clip(DemoContent::Run, DemoStyle::Neutral, 1);
    let knee = other.skeleton.find("LeftLeg").expect("demo has LeftLeg");
    other.skeleton.joints[knee].name = "L_Knee".into();
    other.name = "renamed.bvh".into();
    ws.insert_clip("r", other, &[]);
    let e = ws.apply("f", "r", None, SpeedMode::Keep, None).unwrap_err();
    assert_eq!(e.code(), "filter.skeleton_mismatch");
    let p = crate::app::protocol::ErrorPayload::from_error(&e);
    assert_eq!(p.missing_joints, vec!["LeftLeg".to_string()]);
    assert!(p.message.contains("LeftLeg"), "{}", p.message);
    // The other clips still filter.
    assert!(ws.apply("f", "n", None, SpeedMode::Keep, None).is_ok());
}

#[test]
fn the_export_is_the_cli_code_path_for_the_same_filter_file() {
    let mut ws = workspace_with_walks();
    let (_, bytes, _) = train(&mut ws, "j");
    ws.load_filter("f", &bytes).unwrap();
    let (name, text) = ws
        .export_bvh("f", "n", Some(0.7), SpeedMode::FrameTime, None)
        .unwrap();
    assert_eq!(name, "demo_walk_neutral.elderish.bvh");
    // What `stylefilter apply` does: read the filter file, prepare, write.
    let filter = files::read_filter_file("f.json", &bytes).unwrap();
    let clip = ws.clip("n").unwrap();
    let options = files::apply_options(&filter, Some(0.7), SpeedMode::FrameTime, None);
    let applied = crate::filter::FilterPredictor::new(&filter)
        .unwrap()
        .prepare(clip)
        .unwrap();
    assert_eq!(text, files::filtered_bvh(&applied, &options).unwrap());
}

#[test]
fn unknown_ids_are_errors_with_codes() {
    let mut ws = Workspace::new();
    assert_eq!(
        ws.apply("f", "c", None, SpeedMode::Keep, None)
            .unwrap_err()
            .code(),
        "workspace.unknown_filter"
    );
    let e = ws.start_training("j", &specs(), &quick()).unwrap_err();
    assert_eq!(e.code(), "workspace.unknown_clip");
    assert_eq!(
        ws.load_filter("f", b"{}").unwrap_err().code(),
        "filter.file"
    );
}

fn header(kind: &str, id: u64, fields: &str) -> String {
    format!(r#"{{"v":{PROTOCOL_VERSION},"id":{id},"type":"{kind}"{fields}}}"#)
}

fn parse(json: &str) -> Value {
    serde_json::from_str(json).unwrap()
}

#[test]
fn the_session_speaks_the_protocol_end_to_end() {
    let mut s = Session::new();
    let out = s.handle_json(&header("hello", 1, ""), None);
    assert_eq!(out.kind, Kind::Ready);
    assert_eq!(parse(&out.json)["demos"][0], "demo_walk_neutral");

    let out = s.handle_json(
        &header("demoClip", 2, r#","clipId":"n","name":"demo_walk_neutral""#),
        None,
    );
    assert_eq!(out.kind, Kind::ClipLoaded);
    let row = parse(&out.json);
    let (frames, channels) = (
        row["summary"]["frameCount"].as_u64().unwrap() as usize,
        row["summary"]["channelCount"].as_u64().unwrap() as usize,
    );
    let Bulk::Frames(values) = &out.bulk else {
        panic!("frames travel as bulk");
    };
    assert_eq!(values.len(), frames * channels);

    let old = demo_bvh(DemoContent::Walk, DemoStyle::Old);
    let load = header("loadClip", 3, r#","clipId":"o","name":"demo_walk_old.bvh""#);
    assert_eq!(
        s.handle_json(&load, None).kind,
        Kind::Error,
        "bytes are required"
    );
    assert_eq!(s.handle_json(&load, Some(&old)).kind, Kind::ClipLoaded);

    let train = header(
        "train",
        4,
        r#","jobId":"j","params":{"preset":"unified","gpCycles":3,"maxGpRows":60},
        "clips":[{"clipId":"n","role":"neutral"},{"clipId":"o","role":"styled","attribute":"elderish"}]"#,
    );
    let out = s.handle_json(&train, None);
    assert_eq!(out.kind, Kind::Progress, "{}", out.json);
    assert_eq!(out.start_job.as_deref(), Some("j"));
    let mut budget = 1;
    let mut fraction_before = 0.0;
    let filter_bytes = loop {
        let out = s.step("j", budget, 0.5).expect("running");
        let v = parse(&out.json);
        assert_eq!(v["id"], 4, "reports carry the train request's id");
        match out.kind {
            Kind::Progress => {
                let f = v["progress"]["fractionDone"].as_f64().unwrap();
                assert!((fraction_before..=1.0).contains(&f));
                // The elapsed time was read before the step: the estimate
                // pairs it with the fraction reached by then.
                assert_eq!(
                    v["progress"]["estimatedRemainingSecs"].as_f64(),
                    crate::app::protocol::estimate_remaining_secs(fraction_before, 0.5),
                    "{}",
                    out.json
                );
                fraction_before = f;
            }
            Kind::Trained => {
                assert_eq!(v["attribute"], "elderish");
                let Bulk::Bytes(b) = out.bulk else {
                    panic!("filter bytes travel as bulk")
                };
                break b;
            }
            other => panic!("unexpected {other:?}: {}", out.json),
        }
        budget = next_budget(budget, 10.0, 40.0);
    };
    assert!(s.step("j", 1, 0.0).is_none(), "a finished job is gone");

    let load = header("loadFilter", 5, r#","filterId":"f""#);
    assert_eq!(
        s.handle_json(&load, Some(&filter_bytes)).kind,
        Kind::FilterLoaded
    );
    let apply = header(
        "apply",
        6,
        r#","filterId":"f","clipId":"n","alpha":1.5,"speed":"keep""#,
    );
    let out = s.handle_json(&apply, None);
    assert_eq!(out.kind, Kind::Applied, "{}", out.json);
    let Bulk::Frames(values) = &out.bulk else {
        panic!("frames travel as bulk");
    };
    assert_eq!(values.len(), frames * channels);
    assert_eq!(parse(&out.json)["alpha"], 1.5);

    let export = header(
        "exportBvh",
        7,
        r#","filterId":"f","clipId":"n","speed":"frameTime""#,
    );
    let out = s.handle_json(&export, None);
    assert_eq!(out.kind, Kind::Exported);
    let Bulk::Bytes(text) = &out.bulk else {
        panic!("the file travels as bulk");
    };
    assert!(text.starts_with(b"HIERARCHY\n"));

    let out = s.handle_json(
        &header(
            "apply",
            8,
            r#","filterId":"f","clipId":"zz","speed":"keep""#,
        ),
        None,
    );
    let v = parse(&out.json);
    assert_eq!(
        (v["code"].as_str(), v["clipId"].as_str()),
        (Some("workspace.unknown_clip"), Some("zz"))
    );
    let out = s.handle_json(r#"{"v":1,"id":9,"type":"hello"}"#, None);
    assert_eq!(parse(&out.json)["code"], "protocol.version");
    assert_eq!(parse(&out.json)["id"], 9);
}

#[test]
fn a_cancel_message_ends_the_job_before_its_next_step() {
    let mut s = Session::new();
    s.handle_json(
        &header("demoClip", 1, r#","clipId":"n","name":"demo_walk_neutral""#),
        None,
    );
    s.handle_json(
        &header("demoClip", 2, r#","clipId":"o","name":"demo_walk_old""#),
        None,
    );
    let train = header(
        "train",
        3,
        r#","jobId":"j","params":{"preset":"unified"},"clips":[{"clipId":"n","role":"neutral"},{"clipId":"o","role":"styled","attribute":"elderish"}]"#,
    );
    assert_eq!(s.handle_json(&train, None).kind, Kind::Progress);
    assert!(s.step("j", 1, 0.0).is_some());
    let out = s.handle_json(&header("cancel", 4, r#","jobId":"j""#), None);
    assert_eq!(out.kind, Kind::Cancelled);
    assert!(s.step("j", 1, 0.0).is_none(), "no step runs after a cancel");
}

#[test]
fn the_step_budget_follows_the_measured_step_time() {
    assert_eq!(next_budget(4, 20.0, 40.0), 8, "grows at most 2x");
    assert_eq!(next_budget(4, 5.0, 40.0), 8);
    assert_eq!(next_budget(8, 160.0, 40.0), 2, "shrinks in proportion");
    assert_eq!(next_budget(1, 500.0, 40.0), 1, "never below one cycle");
    assert_eq!(next_budget(10_000, 1.0, 40.0), 10_000, "capped");
    assert_eq!(next_budget(5, f64::NAN, 40.0), 1);
    assert_eq!(next_budget(0, 0.0, 40.0), 2);
}

#[test]
fn a_filter_file_that_is_not_utf8_or_not_json_is_an_error_naming_the_file() {
    for (bytes, says) in [
        (&b"{\"format_version\": \xff}"[..], "not UTF-8"),
        (&b"{\"format_version\": 1"[..], "not a style filter file"),
    ] {
        let err = files::read_filter_file("broken.json", bytes).unwrap_err();
        assert_eq!(err.code(), "filter.file");
        let text = err.to_string();
        assert!(
            text.contains("broken.json") && text.contains(says),
            "{text}"
        );
    }
}

#[test]
fn remove_clip_forgets_the_clip_and_its_prepared_outputs_and_keeps_the_rest() {
    let mut s = Session::new();
    for (id, (clip, name)) in [("n", "demo_walk_neutral"), ("o", "demo_walk_old")]
        .into_iter()
        .enumerate()
    {
        let json = format!(r#","clipId":"{clip}","name":"{name}""#);
        let out = s.handle_json(&header("demoClip", id as u64 + 1, &json), None);
        assert_eq!(out.kind, Kind::ClipLoaded);
    }
    let (_, bytes, _) = train(s.workspace_mut(), "j");
    let load = header("loadFilter", 3, r#","filterId":"f""#);
    assert_eq!(s.handle_json(&load, Some(&bytes)).kind, Kind::FilterLoaded);
    for (id, clip) in [(4, "n"), (5, "o")] {
        let json = format!(r#","filterId":"f","clipId":"{clip}""#);
        let out = s.handle_json(&header("prepare", id, &json), None);
        assert_eq!(out.kind, Kind::Prepared, "{}", out.json);
    }
    assert_eq!(s.workspace().prepared_count(), 2);

    let out = s.handle_json(&header("removeClip", 6, r#","clipId":"o""#), None);
    assert_eq!(out.kind, Kind::ClipRemoved, "{}", out.json);
    assert_eq!(out.bulk, Bulk::None);
    let v = parse(&out.json);
    assert_eq!(
        (v["id"].as_u64(), v["clipId"].as_str()),
        (Some(6), Some("o"))
    );
    assert_eq!(v["preparedDropped"], 1, "the removed clip's pair went");
    assert_eq!(s.workspace().clip_count(), 1);
    assert_eq!(s.workspace().prepared_count(), 1, "the other pair stays");
    assert!(s.workspace().summary("o").is_none());
    assert!(s.workspace().filter("f").is_ok(), "the filter stays");

    // The removed clip is refused by every request that names it.
    let apply = header("apply", 7, r#","filterId":"f","clipId":"o","speed":"keep""#);
    let v = parse(&s.handle_json(&apply, None).json);
    assert_eq!(
        (v["code"].as_str(), v["clipId"].as_str()),
        (Some("workspace.unknown_clip"), Some("o"))
    );
    let again = s.handle_json(&header("removeClip", 8, r#","clipId":"o""#), None);
    assert_eq!(again.kind, Kind::Error);
    let v = parse(&again.json);
    assert_eq!(
        (v["code"].as_str(), v["clipId"].as_str(), v["id"].as_u64()),
        (Some("workspace.unknown_clip"), Some("o"), Some(8)),
        "an unknown id is an error naming it"
    );
    assert_eq!(
        s.workspace().clip_count(),
        1,
        "a failed removal changes nothing"
    );

    // The clip that stays still applies.
    let apply = header("apply", 9, r#","filterId":"f","clipId":"n","speed":"keep""#);
    assert_eq!(s.handle_json(&apply, None).kind, Kind::Applied);
}

#[test]
fn a_job_keeps_training_after_its_clips_are_removed() {
    let mut ws = workspace_with_walks();
    ws.start_training("j", &specs(), &quick()).unwrap();
    assert_eq!(ws.drop_clip("n"), Some(0));
    assert_eq!(ws.drop_clip("o"), Some(0));
    assert_eq!(ws.drop_clip("o"), None);
    assert_eq!(ws.clip_count(), 0);
    let filter = loop {
        match ws
            .step_training("j", 2)
            .unwrap()
            .expect("the job is still there")
        {
            TrainingStep::Running(_) => {}
            TrainingStep::Done { filter, .. } => break filter,
        }
    };
    assert_eq!(filter.attribute, "elderish");
    // The same clips trained while loaded give the same filter: the job
    // worked from its own copies, not from what is left in the workspace.
    let (same, _, _) = train(&mut workspace_with_walks(), "k");
    assert_eq!(
        files::filter_file_bytes(&filter).unwrap(),
        files::filter_file_bytes(&same).unwrap()
    );
}

#[test]
fn evaluate_compares_with_the_styled_takes_of_the_clips_content_it_holds() {
    let mut ws = workspace_with_walks();
    let (_, bytes, _) = train(&mut ws, "j");
    ws.load_filter("f", &bytes).unwrap();
    let run = demo_bvh(DemoContent::Run, DemoStyle::Neutral);
    ws.load_clip("r", "demo_run_neutral.bvh", &run).unwrap();
    // No styled run loaded: nothing to compare with.
    let none = ws.evaluate("f", "r", Some(1.0), None).unwrap();
    assert_eq!(none.evaluation, None);
    assert!(none.styled.is_empty());
    // The styled run is found by its name (content run, style old =
    // elderish); the training walks are not counted as takes of it.
    let old_run = demo_bvh(DemoContent::Run, DemoStyle::Old);
    ws.load_clip("ro", "demo_run_old.bvh", &old_run).unwrap();
    let found = ws.evaluate("f", "r", Some(1.0), None).unwrap();
    assert_eq!(found.styled, vec!["demo_run_old.bvh".to_string()]);
    let e = found.evaluation.expect("an evaluation");
    assert!(e.rotation_deg.closure.is_finite() && e.position.closure.is_finite());
    assert_eq!(e.styled_takes, 1);
    // The ghost: the styled run on the output's frames, each frame one of
    // the take's, in time order, and not all the same frame.
    let ghost = found.ghost.as_ref().expect("a ghost with a styled take");
    let input = ws.clip("r").unwrap().clone();
    let take = ws.clip("ro").unwrap().clone();
    assert_eq!(ghost.frame_count(), input.frame_count());
    assert_eq!(ghost.frame_time_secs, input.frame_time_secs);
    assert_eq!(ghost.skeleton, take.skeleton);
    let width = take.channel_count();
    let row_of = |f: usize| {
        let row = &ghost.values[f * width..(f + 1) * width];
        (0..take.frame_count())
            .find(|&j| &take.values[j * width..(j + 1) * width] == row)
            .expect("every ghost frame is a frame of the take")
    };
    let rows: Vec<usize> = (0..ghost.frame_count()).map(row_of).collect();
    assert!(rows.windows(2).all(|w| w[0] <= w[1]), "{rows:?}");
    assert_eq!(rows[0], 0, "fixed ends: the take's first frame first");
    assert!(rows.last() > Some(&(take.frame_count() / 2)), "{rows:?}");
    // At α 0 the output is the input: no closure.
    let still = ws
        .evaluate("f", "r", Some(0.0), None)
        .unwrap()
        .evaluation
        .unwrap();
    assert!(
        still.rotation_deg.closure.abs() < 1e-6,
        "{}",
        still.rotation_deg.closure
    );
    // Through the protocol: an evaluated reply with both closures.
    let mut session = Session::new();
    *session.workspace_mut() = ws;
    let out = session.handle_json(
        &format!(r#"{{"v":{PROTOCOL_VERSION},"id":7,"type":"evaluate","filterId":"f","clipId":"r","alpha":1}}"#),
        None,
    );
    let reply: Value = serde_json::from_str(&out.json).unwrap();
    assert_eq!(reply["type"], "evaluated");
    assert_eq!(reply["styled"][0], "demo_run_old.bvh");
    assert!(reply["rotationClosure"].as_f64().is_some());
    assert_eq!(reply["ghost"]["name"], "demo_run_old.bvh");
    let Bulk::Frames(frames) = &out.bulk else {
        panic!("the ghost's frames ride as the bulk");
    };
    assert_eq!(frames.len(), ghost.values.len());
}
