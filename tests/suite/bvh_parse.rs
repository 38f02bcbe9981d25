//! What the BVH reader accepts and how it reads it; the writer's layout and
//! round trip on generated clips. Malformed inputs: `bvh_malformed.rs`.

use proptest::prelude::*;
use stylefilter::motion::bvh::{self, BvhWarningKind};
use stylefilter::{Channel, Clip, Error, Joint, Skeleton};

const TWO_ROOTS: &str = include_str!("../../fuzz/seeds/two_roots_mixed_orders.bvh");

#[test]
fn parse_converts_rotation_degrees_to_radians_and_keeps_positions() {
    let clip = bvh::parse("two.bvh", TWO_ROOTS).unwrap().clip;
    assert_eq!(clip.frame_count(), 2);
    assert_eq!(clip.channel_count(), 12);
    let row = clip.frame(0);
    assert_eq!(&row[..3], &[1.0, 2.0, 3.0]);
    for (k, &v) in row.iter().enumerate().skip(3) {
        let degrees = (k + 1) as f64;
        assert!((v - degrees.to_radians()).abs() < 1e-15, "column {k}");
    }
    assert!((clip.frame_time_secs - 0.0083333).abs() < 1e-18);
}

#[test]
fn parse_reads_multiple_roots_per_joint_rotation_orders_and_end_sites() {
    let skeleton = bvh::parse("two.bvh", TWO_ROOTS).unwrap().clip.skeleton;
    assert_eq!(skeleton.names(), ["Hips", "mixamorig:Spine.1", "Prop"]);
    assert_eq!(skeleton.roots().collect::<Vec<_>>(), [0, 2]);
    use Channel::*;
    assert_eq!(
        skeleton.joints[0].rotation_order(),
        [Zrotation, Xrotation, Yrotation]
    );
    assert_eq!(
        skeleton.joints[1].rotation_order(),
        [Xrotation, Yrotation, Zrotation]
    );
    assert_eq!(
        skeleton.joints[2].channels,
        [Yrotation, Zrotation, Xrotation]
    );
    assert_eq!(skeleton.joints[1].offset, [0.0, 10.5, -1e-16]);
    assert_eq!(skeleton.joints[1].end_site, Some([0.0, 0.5, 0.0]));
    assert_eq!(skeleton.joints[2].parent, None);
    let firsts: Vec<usize> = skeleton.joints.iter().map(|j| j.first_channel).collect();
    assert_eq!(firsts, [0, 6, 9]);
}

#[test]
fn parse_accepts_crlf_tabs_trailing_spaces_case_and_glued_labels() {
    let text = "\u{FEFF}hierarchy \r\nRoot   Root With Spaces\t\r\n{ \r\n\tOffset\t0\t0\t0  \r\n\
                \tchannels 3 XROTATION yrotation Zrotation\r\n\tEnd site\r\n\t{\r\n\t\tOFFSET 0 1 0\r\n\t}\r\n}\r\n\
                Motion\r\nFrames:1\r\nFrame   Time:.5\r\n\r\n  1E-16\t-0 +3.  \r\n\r\n";
    let parsed = bvh::parse("crlf.bvh", text).unwrap();
    assert!(parsed.warnings.is_empty(), "{:?}", parsed.warnings);
    let clip = parsed.clip;
    assert_eq!(clip.skeleton.names(), ["Root With Spaces"]);
    assert_eq!(clip.frame_time_secs, 0.5);
    assert_eq!(clip.values, [1e-16f64.to_radians(), 0.0, 3f64.to_radians()]);
}

#[test]
fn parse_keeps_non_ascii_names_and_counts_columns_in_characters() {
    let text = "HIERARCHY\nROOT 腰ボーン\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT Ärm.L\n{ OFFSET é 0 0 }\n}\n";
    let err = bvh::parse("jp.bvh", text).unwrap_err();
    assert_eq!((err.line, err.column), (7, 10), "{err}");
    let ok = text.replace('é', "1") + "MOTION\nFrames: 0\nFrame Time: 0.04\n";
    let parsed = bvh::parse("jp.bvh", &ok).unwrap();
    assert_eq!(parsed.clip.skeleton.names(), ["腰ボーン", "Ärm.L"]);
}

#[test]
fn parse_warns_on_zero_frames_and_on_joints_without_channels() {
    let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT b\n{\nOFFSET 0 1 0\n}\n}\n\
                MOTION\nFrames: 0\nFrame Time: 0.04\n";
    let parsed = bvh::parse("zero.bvh", text).unwrap();
    let codes: Vec<&str> = parsed.warnings.iter().map(|w| w.code()).collect();
    assert_eq!(codes, ["bvh.missing_channels", "bvh.no_frames"]);
    assert_eq!(parsed.warnings[0].line, 7);
    assert_eq!(parsed.clip.frame_count(), 0);
}

fn one_joint(frames_line: &str, data: &str) -> String {
    format!(
        "HIERARCHY\nROOT a\n{{\nOFFSET 0 0 0\nCHANNELS 4 Xposition Zrotation Xrotation Yrotation\n}}\n\
         MOTION\n{frames_line}\nFrame Time: 0.01\n{data}"
    )
}

#[test]
fn parse_reads_wrapped_frames_as_a_stream_with_a_warning() {
    let parsed = bvh::parse("wrap.bvh", &one_joint("Frames: 2", "1 0\n0 0\n2 0 0\n0\n")).unwrap();
    assert_eq!(parsed.clip.frame_count(), 2);
    assert_eq!(parsed.clip.frame(1)[0], 2.0);
    assert_eq!(parsed.warnings.len(), 1);
    assert_eq!(parsed.warnings[0].kind, BvhWarningKind::WrappedFrames);
    assert_eq!(parsed.warnings[0].line, 10);
}

#[test]
fn parse_ignores_lines_after_the_declared_frames_with_a_warning() {
    let data = "1 0 0 0\n2 0 0 0\n\n3 0 0 0\nnot even numbers\n";
    let parsed = bvh::parse("extra.bvh", &one_joint("Frames: 2", data)).unwrap();
    assert_eq!(parsed.clip.frame_count(), 2);
    let w = &parsed.warnings[0];
    assert_eq!(w.code(), "bvh.extra_data");
    assert_eq!((w.line, parsed.warnings.len()), (12, 1));
    assert_eq!(
        w.kind,
        BvhWarningKind::ExtraData {
            declared: 2,
            lines: 2
        }
    );
}

#[test]
fn parse_warns_on_duplicate_joint_names_and_long_frame_time() {
    let text =
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT a\n{\nOFFSET 0 1 0\n\
                CHANNELS 1 Yrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 30\n1 2\n";
    let parsed = bvh::parse("dup.bvh", text).unwrap();
    let got: Vec<(&str, usize)> = parsed.warnings.iter().map(|w| (w.code(), w.line)).collect();
    assert_eq!(
        got,
        [("bvh.duplicate_joint_name", 6), ("bvh.long_frame_time", 14)]
    );
}

#[test]
fn parse_bytes_decodes_invalid_utf8_lossily_and_says_on_which_line() {
    let mut bytes = b"\xEF\xBB\xBFHIERARCHY\nROOT caf".to_vec();
    bytes.extend_from_slice(
        b"\xE9\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n5\n",
    );
    let parsed = bvh::parse_bytes("latin1.bvh", &bytes).unwrap();
    assert_eq!(parsed.clip.skeleton.names(), ["caf\u{FFFD}"]);
    assert_eq!(parsed.warnings[0].code(), "bvh.invalid_utf8");
    assert_eq!(parsed.warnings[0].line, 2);
}

#[test]
fn errors_display_file_line_column_and_map_to_crate_codes() {
    let err = bvh::parse(
        "x.bvh",
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Qrotation\n",
    )
    .unwrap_err();
    assert_eq!(err.to_string().split(": ").next(), Some("x.bvh:5:12"));
    let crate_error: Error = err.into();
    assert_eq!(crate_error.code(), "bvh.unknown_channel");
}

#[test]
fn write_keeps_layout_end_sites_roots_and_is_deterministic() {
    let clip = bvh::parse("two.bvh", TWO_ROOTS).unwrap().clip;
    let text = bvh::write(&clip);
    assert_eq!(text, bvh::write(&clip.clone()));
    let expected_head = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\
                         \tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\
                         \tJOINT mixamorig:Spine.1\n\t{\n\t\tOFFSET 0 10.5 0\n\
                         \t\tCHANNELS 3 Xrotation Yrotation Zrotation\n\
                         \t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 0.5 0\n\t\t}\n\t}\n}\n\
                         ROOT Prop\n{\n\tOFFSET 1 2 3\n\tCHANNELS 3 Yrotation Zrotation Xrotation\n}\n\
                         MOTION\nFrames: 2\nFrame Time: 0.0083333\n1 2 3 4 5 6 7 8 9 10 11 12\n";
    assert!(text.starts_with(expected_head), "{text}");
}

/// A random forest of joints in depth-first order with random channel lists.
fn arb_clip() -> impl Strategy<Value = Clip> {
    let joint = (
        prop::sample::subsequence(Channel::ALL.to_vec(), 0..=6).prop_shuffle(),
        prop::array::uniform3(-1e3f64..1e3),
        prop::option::of(prop::array::uniform3(-10f64..10.0)),
        any::<prop::sample::Index>(),
    );
    (prop::collection::vec(joint, 1..8), 0usize..5, 1e-3f64..0.5)
        .prop_flat_map(|(specs, frames, frame_time_secs)| {
            let mut joints: Vec<Joint> = Vec::new();
            let mut first_channel = 0;
            for (i, (channels, offset, end_site, parent)) in specs.into_iter().enumerate() {
                // Parent among earlier joints (or a new root): keeps DFS order
                // only when the parent is the most recent open ancestor, so
                // pick the previous joint or its ancestors.
                let mut chain = Vec::new();
                let mut p = i.checked_sub(1);
                while let Some(q) = p {
                    chain.push(q);
                    p = joints[q].parent;
                }
                let choice = parent.index(chain.len() + 1);
                let parent = chain.get(choice).copied();
                joints.push(Joint {
                    name: format!("j{i}"),
                    parent,
                    offset,
                    channels: channels.clone(),
                    first_channel,
                    end_site,
                });
                first_channel += channels.len();
            }
            // A file needs at least one channel; give the root one if none.
            if first_channel == 0 {
                joints[0].channels = vec![Channel::Xrotation];
                for joint in &mut joints[1..] {
                    joint.first_channel = 1;
                }
            }
            let width = first_channel.max(1);
            let values = prop::collection::vec(-720f64..720.0, width * frames);
            (Just(joints), values, Just(frame_time_secs))
        })
        .prop_map(|(joints, values, frame_time_secs)| Clip {
            name: "gen".into(),
            skeleton: Skeleton { joints },
            frame_time_secs,
            values,
        })
}

proptest! {
    #[test]
    fn write_then_parse_gives_the_same_clip_within_1e_6(clip in arb_clip()) {
        let text = bvh::write(&clip);
        let parsed = bvh::parse("gen", &text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let again = parsed.clip;
        prop_assert_eq!(&again.skeleton.names(), &clip.skeleton.names());
        for (a, b) in clip.skeleton.joints.iter().zip(&again.skeleton.joints) {
            prop_assert_eq!(&a.channels, &b.channels);
            prop_assert_eq!(a.parent, b.parent);
            prop_assert_eq!(a.first_channel, b.first_channel);
            prop_assert_eq!(a.end_site.is_some(), b.end_site.is_some());
        }
        prop_assert_eq!(again.frame_time_secs, clip.frame_time_secs);
        prop_assert_eq!(again.values.len(), clip.values.len());
        for (a, b) in clip.values.iter().zip(&again.values) {
            prop_assert!((a - b).abs() <= 1e-6, "{} vs {}", a, b);
        }
    }
}
