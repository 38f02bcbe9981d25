//! The browser's export path and the CLI write the same bytes: a filter
//! trained in a [`Workspace`] (as the Worker does), exported as a filter
//! file and a filtered BVH, equals what `stylefilter apply` writes for that
//! filter file and clip file.

use std::process::Command;
use stylefilter::app::demo::{demo_clip, DemoContent, DemoStyle};
use stylefilter::app::protocol::{TrainClipSpec, TrainParams};
use stylefilter::app::workspace::{TrainingStep, Workspace};
use stylefilter::filter::roles::Role;
use stylefilter::filter::{
    ContactMode, PartStrengths, Preset, Shaping, SpeedMode, Strengths, StyleFilter,
};

fn bvh_bytes(content: DemoContent, style: DemoStyle) -> Vec<u8> {
    stylefilter::motion::bvh::write(&demo_clip(content, style, 2)).into_bytes()
}

/// A workspace as the page's Worker holds one: the demo walks trained
/// into filter `f` with `params`, and `test` loaded as clip `t`; returns it
/// with the filter file's bytes.
fn trained_workspace(test: (&str, &[u8]), params: &TrainParams) -> (Workspace, Vec<u8>) {
    let mut ws = Workspace::new();
    let neutral = bvh_bytes(DemoContent::Walk, DemoStyle::Neutral);
    let old = bvh_bytes(DemoContent::Walk, DemoStyle::Old);
    ws.load_clip("n", "demo_walk_neutral.bvh", &neutral)
        .unwrap();
    ws.load_clip("o", "demo_walk_old.bvh", &old).unwrap();
    ws.load_clip("t", test.0, test.1).unwrap();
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
    let filter_bytes = worker_filter(&mut ws, &specs, params);
    ws.load_filter("f", &filter_bytes).unwrap();
    (ws, filter_bytes)
}

#[test]
fn exported_bvh_is_byte_identical_to_the_cli_apply_output() {
    let dir = crate::common::fresh_dir("app-cli");
    let run = bvh_bytes(DemoContent::Run, DemoStyle::Neutral);
    let params = TrainParams {
        preset: Preset::Unified,
        gp_cycles: Some(5),
        max_gp_rows: Some(60),
    };
    let (mut ws, filter_bytes) = trained_workspace(("demo_run_neutral.bvh", &run), &params);
    for (alpha, speed, flag) in [
        (Some(1.5), SpeedMode::FrameTime, "frametime"),
        (None, SpeedMode::Resample, "resample"),
    ] {
        // The page sends its controls; their default keeps the contacts,
        // as the CLI's does.
        let page = Shaping {
            contacts: ContactMode::Keep,
            ..Default::default()
        };
        let (name, text) = ws.export_bvh("f", "t", alpha, speed, Some(page)).unwrap();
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

/// The page's shaping row (posture, dynamics, parts, contacts) exports
/// what the CLI writes with the same flags, and a filter file that stores
/// strengths and parts applies them where no flag is given.
#[test]
fn shaped_export_is_byte_identical_to_the_cli_with_the_same_flags_or_file_defaults() {
    let dir = crate::common::fresh_dir("app-cli-shaped");
    let test_clip = bvh_bytes(DemoContent::Walk, DemoStyle::Neutral);
    let params = TrainParams {
        preset: Preset::Carry,
        gp_cycles: None,
        max_gp_rows: None,
    };
    let (mut ws, filter_bytes) = trained_workspace(("demo_stroll.bvh", &test_clip), &params);
    let shaping = Shaping {
        strengths: Strengths {
            posture: 0.5,
            dynamics: 1.5,
        },
        parts: PartStrengths::parse("left-arm=0,legs=1.2").unwrap(),
        contacts: ContactMode::Keep,
    };
    let (_, plain) = ws
        .export_bvh("f", "t", None, SpeedMode::Keep, None)
        .unwrap();
    let (_, shaped) = ws
        .export_bvh("f", "t", None, SpeedMode::Keep, Some(shaping))
        .unwrap();
    assert_ne!(plain, shaped, "the shaping changes the export");
    let input_path = dir.join("demo_stroll.bvh");
    std::fs::write(&input_path, &test_clip).unwrap();
    let filter_path = dir.join("f.json");
    std::fs::write(&filter_path, &filter_bytes).unwrap();
    let run_cli = |filter: &std::path::Path, flags: &[&str]| {
        let out_path = dir.join("out.bvh");
        let status = Command::new(env!("CARGO_BIN_EXE_stylefilter"))
            .arg("apply")
            .arg(filter)
            .arg(&input_path)
            .arg("-o")
            .arg(&out_path)
            .args(["--speed", "keep"])
            .args(flags)
            .status()
            .unwrap();
        assert!(status.success(), "stylefilter apply {flags:?} failed");
        std::fs::read_to_string(&out_path).unwrap()
    };
    let flags = [
        "--posture",
        "0.5",
        "--dynamics",
        "1.5",
        "--parts",
        "left-arm=0,legs=1.2",
        "--contacts",
        "keep",
    ];
    assert!(
        run_cli(&filter_path, &flags) == shaped,
        "flags: CLI differs"
    );

    // The same strengths and parts stored in the file, contacts by flag.
    let mut stored: StyleFilter = serde_json::from_slice(&filter_bytes).unwrap();
    stored.set_default_shaping(&shaping);
    let stored_path = dir.join("stored.json");
    std::fs::write(&stored_path, serde_json::to_vec(&stored).unwrap()).unwrap();
    assert!(
        run_cli(&stored_path, &["--contacts", "keep"]) == shaped,
        "file defaults: CLI differs"
    );
    // Plain defaults are stored as absent: the file is the trained one.
    let mut unshaped = stored.clone();
    unshaped.set_default_shaping(&Shaping::default());
    assert_eq!(unshaped.default_strengths, None);
    assert_eq!(unshaped.default_parts, None);
    std::fs::remove_dir_all(&dir).ok();
}

// Links as good as files: every CLI door that takes a filter file takes its
// link, `share decode -o` writes the file back, and a recipe link retrains
// from local copies of its clips to the bytes the page's Worker writes.

/// A filter trained as the Worker trains one, as (filter file bytes).
fn worker_filter(ws: &mut Workspace, specs: &[TrainClipSpec], params: &TrainParams) -> Vec<u8> {
    ws.start_training("j", specs, params).unwrap();
    loop {
        match ws.step_training("j", 7).unwrap().expect("job exists") {
            TrainingStep::Running(_) => {}
            TrainingStep::Done { bytes, .. } => return bytes,
        }
    }
}

fn cli(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stylefilter"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_filter_link_applies_like_its_file_and_decodes_back_to_the_same_bytes() {
    use stylefilter::app::workspace::files::read_filter_file;
    use stylefilter::codec::{filter_link_with, CompactOptions};
    let dir = crate::common::fresh_dir("links");
    let mut ws = Workspace::new();
    ws.load_clip(
        "n",
        "n.bvh",
        &bvh_bytes(DemoContent::Walk, DemoStyle::Neutral),
    )
    .unwrap();
    ws.load_clip("o", "o.bvh", &bvh_bytes(DemoContent::Walk, DemoStyle::Old))
        .unwrap();
    let specs = [
        TrainClipSpec {
            clip_id: "n".into(),
            role: Role::Neutral,
            content: Some("walk".into()),
        },
        TrainClipSpec {
            clip_id: "o".into(),
            role: Role::Styled {
                attribute: "elderish".into(),
            },
            content: Some("walk".into()),
        },
    ];
    // Unified: GP parts and an offset, every block of the link format.
    let params = TrainParams {
        preset: Preset::Unified,
        gp_cycles: Some(5),
        max_gp_rows: Some(60),
    };
    let bytes = worker_filter(&mut ws, &specs, &params);
    let filter = read_filter_file("f.json", &bytes).unwrap();
    let link = filter_link_with("https://example.org/sf/", &filter, &CompactOptions::exact())
        .unwrap()
        .link;
    let file = dir.join("f.json");
    let run = dir.join("run.bvh");
    std::fs::write(&file, &bytes).unwrap();
    std::fs::write(&run, bvh_bytes(DemoContent::Run, DemoStyle::Neutral)).unwrap();

    // apply: from the file, the whole link, its fragment and the bare value.
    let apply = |filter_arg: &std::ffi::OsStr, out: &str| {
        let out = dir.join(out);
        let o = cli(&[
            "apply".as_ref(),
            filter_arg,
            run.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(out).unwrap()
    };
    let from_file = apply(file.as_os_str(), "file.bvh");
    let fragment = &link[link.find('#').unwrap()..];
    for (arg, name) in [
        (link.as_str(), "link.bvh"),
        (fragment, "fragment.bvh"),
        (&fragment[1..], "bare.bvh"),
    ] {
        assert!(
            apply(arg.as_ref(), name) == from_file,
            "apply from {name} differs from apply from the file"
        );
    }
    // The link also stands in for the file in evaluate.
    let o = cli(&[
        "evaluate".as_ref(),
        "--input".as_ref(),
        run.as_os_str(),
        "--filter".as_ref(),
        link.as_ref(),
        "--styled".as_ref(),
        run.as_os_str(),
        "--alpha".as_ref(),
        "1".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // share decode -o writes a filter file that applies as the original
    // does, bit for bit, and encodes back to the same link. (A link leaves
    // out what only training used: per-clip phase steps, notes, the GP
    // hyperparameter prior; see docs/share.md.)
    let decoded = dir.join("decoded.stf");
    let o = cli(&[
        "share".as_ref(),
        "decode".as_ref(),
        link.as_ref(),
        "-o".as_ref(),
        decoded.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        apply(decoded.as_os_str(), "decoded.bvh") == from_file,
        "apply from the decoded file differs from apply from the trained file"
    );
    let o = cli(&[
        "share".as_ref(),
        "encode".as_ref(),
        decoded.as_os_str(),
        "--origin".as_ref(),
        "https://example.org/sf/".as_ref(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim_end(),
        link,
        "decode -o then encode is not the same link"
    );

    // A damaged link is refused, says what it was given, writes nothing.
    let broken = &link[..link.len() - 40];
    let out = dir.join("broken.bvh");
    let o = cli(&[
        "apply".as_ref(),
        broken.as_ref(),
        run.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("reading the link https://example.org/sf/"),
        "{err}"
    );
    assert!(!out.exists());
    let o = cli(&[
        "share".as_ref(),
        "decode".as_ref(),
        broken.as_ref(),
        "-o".as_ref(),
        decoded.as_os_str(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("reading the link"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_recipe_link_retrains_from_local_clips_to_the_workers_bytes() {
    use stylefilter::codec::recipe::{self, Recipe, RecipeClip, RecipeRole};
    use stylefilter::codec::{Kind, ShareLink};
    let dir = crate::common::fresh_dir("recipe");
    std::fs::create_dir_all(dir.join("walks")).unwrap();
    let clips = [
        (
            "walks/me_walking.bvh",
            DemoStyle::Neutral,
            RecipeRole::Neutral,
        ),
        (
            "walks/me_walking_again.bvh",
            DemoStyle::Neutral,
            RecipeRole::Neutral,
        ),
        ("walks/grandpa.bvh", DemoStyle::Old, RecipeRole::Styled),
    ];
    let mut ws = Workspace::new();
    let mut specs = Vec::new();
    for (i, (path, style, role)) in clips.iter().enumerate() {
        let bytes = bvh_bytes(DemoContent::Walk, *style);
        std::fs::write(dir.join(path), &bytes).unwrap();
        // The page names each downloaded clip by its path's last segment.
        let id = format!("c{i}");
        ws.load_clip(&id, path.rsplit('/').next().unwrap(), &bytes)
            .unwrap();
        specs.push(TrainClipSpec {
            clip_id: id,
            role: match role {
                RecipeRole::Neutral => Role::Neutral,
                RecipeRole::Styled => Role::Styled {
                    attribute: "elderly".into(),
                },
            },
            content: Some("stroll".into()),
        });
    }
    for preset in [Preset::Carry, Preset::Paper] {
        let r = Recipe {
            attribute: "elderly".into(),
            preset,
            gp_cycles: None,
            base_url: "https://example.org/clips/".into(),
            clips: clips
                .iter()
                .map(|(path, _, role)| RecipeClip {
                    path: path.to_string(),
                    content: "stroll".into(),
                    role: *role,
                })
                .collect(),
        };
        let link = ShareLink::new(
            "https://example.org/sf/",
            Kind::Recipe,
            &recipe::encode(&r).unwrap(),
        )
        .link;
        let params = TrainParams {
            preset,
            gp_cycles: None,
            max_gp_rows: None,
        };
        let worker = worker_filter(&mut ws, &specs, &params);
        let out = dir.join(format!("{}.json", preset.name()));
        let o = cli(&[
            "train".as_ref(),
            "--recipe".as_ref(),
            link.as_ref(),
            "--data".as_ref(),
            dir.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            std::fs::read(&out).unwrap() == worker,
            "{}: the CLI's retrained filter differs from the Worker's",
            preset.name()
        );
        // A filter link is not a recipe; apply is not a place for a recipe.
        let o = cli(&[
            "apply".as_ref(),
            link.as_ref(),
            dir.join(clips[0].0).as_os_str(),
            "-o".as_ref(),
            dir.join("x.bvh").as_os_str(),
        ]);
        assert!(String::from_utf8_lossy(&o.stderr)
            .contains("is a recipe link (3 clips under https://example.org/clips/)"));
        if preset == Preset::Carry {
            // Found by file name too, in a flat folder; a missing clip is named.
            let flat = dir.join("flat");
            std::fs::create_dir_all(&flat).unwrap();
            for (path, _, _) in &clips[..2] {
                std::fs::copy(dir.join(path), flat.join(path.rsplit('/').next().unwrap())).unwrap();
            }
            let o = cli(&[
                "train".as_ref(),
                "--recipe".as_ref(),
                link.as_ref(),
                "--data".as_ref(),
                flat.as_os_str(),
                "-o".as_ref(),
                dir.join("flat.json").as_os_str(),
            ]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success());
            assert!(
                err.contains("clip 3 of 3 of the recipe, grandpa.bvh (https://example.org/clips/walks/grandpa.bvh), is not in"),
                "{err}"
            );
            std::fs::copy(dir.join(clips[2].0), flat.join("grandpa.bvh")).unwrap();
            let o = cli(&[
                "train".as_ref(),
                "--recipe".as_ref(),
                link.as_ref(),
                "--data".as_ref(),
                flat.as_os_str(),
                "-o".as_ref(),
                dir.join("flat.json").as_os_str(),
            ]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert!(std::fs::read(dir.join("flat.json")).unwrap() == worker);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
