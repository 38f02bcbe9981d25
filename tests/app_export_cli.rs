//! The browser's export path and the CLI write the same bytes: a filter
//! trained in a [`Workspace`] (as the Worker does), exported as a filter
//! file and a filtered BVH, equals what `stylefilter apply` writes for that
//! filter file and clip file.

use std::process::Command;
use stylefilter::demo::{demo_clip, DemoContent, DemoStyle};
use stylefilter::filter::{Preset, SpeedMode};
use stylefilter::protocol::{TrainClipSpec, TrainParams};
use stylefilter::roles::Role;
use stylefilter::workspace::{TrainingStep, Workspace};

fn bvh_bytes(content: DemoContent, style: DemoStyle) -> Vec<u8> {
    stylefilter::bvh::write(&demo_clip(content, style, 2)).into_bytes()
}

#[test]
fn exported_bvh_is_byte_identical_to_the_cli_apply_output() {
    let dir = std::env::temp_dir().join(format!("stylefilter-app-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut ws = Workspace::new();
    let neutral = bvh_bytes(DemoContent::Walk, DemoStyle::Neutral);
    let old = bvh_bytes(DemoContent::Walk, DemoStyle::Old);
    let run = bvh_bytes(DemoContent::Run, DemoStyle::Neutral);
    ws.load_clip("n", "demo_walk_neutral.bvh", &neutral)
        .unwrap();
    ws.load_clip("o", "demo_walk_old.bvh", &old).unwrap();
    ws.load_clip("t", "demo_run_neutral.bvh", &run).unwrap();
    let specs = [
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
    ];
    let params = TrainParams {
        preset: Preset::Unified,
        gp_cycles: Some(5),
        max_gp_rows: Some(60),
    };
    ws.start_training("j", &specs, &params).unwrap();
    let filter_bytes = loop {
        match ws.step_training("j", 3).unwrap().expect("job exists") {
            TrainingStep::Running(_) => {}
            TrainingStep::Done { bytes, .. } => break bytes,
        }
    };
    ws.load_filter("f", &filter_bytes).unwrap();
    for (alpha, speed, flag) in [
        (Some(1.5), SpeedMode::FrameTime, "frametime"),
        (None, SpeedMode::Resample, "resample"),
    ] {
        let (name, text) = ws.export_bvh("f", "t", alpha, speed).unwrap();
        assert_eq!(name, "demo_run_neutral.elderish.bvh");
        let filter_path = dir.join("f.json");
        let input_path = dir.join("demo_run_neutral.bvh");
        let out_path = dir.join("out.bvh");
        std::fs::write(&filter_path, &filter_bytes).unwrap();
        std::fs::write(&input_path, &run).unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_stylefilter"));
        cmd.arg("apply")
            .arg(&filter_path)
            .arg(&input_path)
            .arg("-o")
            .arg(&out_path)
            .args(["--speed", flag]);
        if let Some(a) = alpha {
            cmd.args(["--alpha", &a.to_string()]);
        }
        let status = cmd.status().unwrap();
        assert!(status.success(), "stylefilter apply failed");
        let cli = std::fs::read_to_string(&out_path).unwrap();
        assert!(cli == text, "export differs from the CLI for speed {flag}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
