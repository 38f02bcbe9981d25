//! Synthetic ground truth for learning and applying a style filter
//! (issue 4; method.md §0-§2, §6): walks made from sinusoids on a small
//! skeleton, with styled clips that differ from the neutral ones by a known
//! constant offset (spine lean +15°, head +10°), a known phase-dependent
//! change (left hip swing amplitude ×1.3) and a known speed ratio (0.8:
//! fewer phase radians per frame). The learned filter, applied to a
//! held-out neutral walk of the same gait, must reproduce them.

use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;
use stylefilter::filter::roles::Role;
use stylefilter::filter::{
    ApplyOptions, FilterPredictor, LearnParams, LearnStage, Learner, Preset, SpeedMode,
    StyleFilter, TrainingClip,
};
use stylefilter::motion::bvh;
use stylefilter::Clip;

/// Neutral phase step: a 32-frame gait cycle.
const NEUTRAL_STEP_RAD: f64 = TAU / 32.0;
const SPEED_RATIO: f64 = 0.8;
const LEAN_OFFSET_DEG: f64 = 15.0;
const HEAD_OFFSET_DEG: f64 = 10.0;
const HIP_SWING_DEG: f64 = 30.0;
const HIP_SWING_GAIN: f64 = 1.3;

/// What differs between neutral and styled walks.
#[derive(Clone, Copy)]
struct Gait {
    step_rad: f64,
    lean_deg: f64,
    head_deg: f64,
    left_swing_deg: f64,
}

const NEUTRAL: Gait = Gait {
    step_rad: NEUTRAL_STEP_RAD,
    lean_deg: 0.0,
    head_deg: 0.0,
    left_swing_deg: HIP_SWING_DEG,
};

const STYLED: Gait = Gait {
    step_rad: NEUTRAL_STEP_RAD * SPEED_RATIO,
    lean_deg: LEAN_OFFSET_DEG,
    head_deg: HEAD_OFFSET_DEG,
    left_swing_deg: HIP_SWING_DEG * HIP_SWING_GAIN,
};

/// Joints after the root, with parent and offset; `Tail` only when asked.
const JOINTS: [(&str, &str, [f64; 3]); 6] = [
    ("Spine", "Hips", [0.0, 10.0, 0.0]),
    ("Head", "Spine", [0.0, 40.0, 0.0]),
    ("UpperLeg_L", "Hips", [10.0, -5.0, 0.0]),
    ("LowerLeg_L", "UpperLeg_L", [0.0, -40.0, 0.0]),
    ("UpperLeg_R", "Hips", [-10.0, -5.0, 0.0]),
    ("LowerLeg_R", "UpperLeg_R", [0.0, -40.0, 0.0]),
];

/// Rotation channels of each joint, `[Z, X, Y]` degrees, at gait phase `phi`.
fn joint_angles_deg(name: &str, g: &Gait, phi: f64) -> [f64; 3] {
    match name {
        "Spine" => [5.0 * phi.sin(), g.lean_deg, 8.0 * phi.sin()],
        "Head" => [-3.0 * phi.sin(), g.head_deg, 0.0],
        "UpperLeg_L" => [2.0, g.left_swing_deg * phi.sin(), 0.0],
        "LowerLeg_L" => [0.0, 25.0 - 25.0 * (phi + 0.5).cos(), 0.0],
        "UpperLeg_R" => [-2.0, HIP_SWING_DEG * (phi + PI).sin(), 0.0],
        "LowerLeg_R" => [0.0, 25.0 - 25.0 * (phi + PI + 0.5).cos(), 0.0],
        "Tail" => [0.0, 10.0 * phi.cos(), 0.0],
        _ => [0.0; 3],
    }
}

/// A walk as BVH text: `frames` frames at 30 fps from phase `phi0`, with
/// `skip` left out of the skeleton and a `Tail` joint added when `tail`.
fn walk_bvh(g: &Gait, phi0: f64, frames: usize, skip: Option<&str>, tail: bool) -> String {
    let mut joints: Vec<(&str, &str, [f64; 3])> = JOINTS
        .iter()
        .copied()
        .filter(|(n, p, _)| Some(*n) != skip && Some(*p) != skip)
        .collect();
    if tail {
        joints.push(("Tail", "Hips", [0.0, 0.0, -10.0]));
    }
    let mut text = String::from("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n");
    text += "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    // Children written depth-first; a joint with no children gets an end site.
    fn write_children(text: &mut String, parent: &str, joints: &[(&str, &str, [f64; 3])]) {
        for (name, _, off) in joints.iter().filter(|(_, p, _)| *p == parent) {
            text.push_str(&format!(
                "JOINT {name}\n{{\nOFFSET {} {} {}\nCHANNELS 3 Zrotation Xrotation Yrotation\n",
                off[0], off[1], off[2]
            ));
            if joints.iter().any(|(_, q, _)| q == name) {
                write_children(text, name, joints);
            } else {
                text.push_str("End Site\n{\nOFFSET 0 -5 0\n}\n");
            }
            text.push_str("}\n");
        }
    }
    write_children(&mut text, "Hips", &joints);
    text += &format!("}}\nMOTION\nFrames: {frames}\nFrame Time: {}\n", 1.0 / 30.0);
    // Ground speed follows the phase rate: 60 units per gait cycle.
    let units_per_rad = 60.0 / TAU;
    for f in 0..frames {
        let phi = phi0 + g.step_rad * f as f64;
        let mut row = vec![
            0.0,
            90.0 + 2.0 * (2.0 * phi).cos(),
            units_per_rad * g.step_rad * f as f64,
            3.0 * phi.sin(),
            0.0,
            0.0,
        ];
        for (name, _, _) in &joints {
            row.extend(joint_angles_deg(name, g, phi));
        }
        let row: Vec<String> = row.iter().map(|v| format!("{v:.9}")).collect();
        text += &row.join(" ");
        text.push('\n');
    }
    text
}

fn parse(name: &str, text: &str) -> Clip {
    bvh::parse_bytes(name, text.as_bytes())
        .unwrap_or_else(|e| panic!("synthetic BVH {name} parses: {e}"))
        .clip
}

fn training_clips() -> Vec<TrainingClip> {
    let styled = Role::Styled {
        attribute: "leaning".into(),
    };
    [
        ("n1.bvh", NEUTRAL, 0.0, 128, Role::Neutral),
        ("n2.bvh", NEUTRAL, 1.1, 128, Role::Neutral),
        ("s1.bvh", STYLED, 0.4, 160, styled.clone()),
        ("s2.bvh", STYLED, 2.3, 160, styled),
    ]
    .into_iter()
    .map(|(name, g, phi0, frames, role)| TrainingClip {
        clip: parse(name, &walk_bvh(&g, phi0, frames, None, false)),
        content: "walk".into(),
        role,
    })
    .collect()
}

/// Trained once per preset for all tests of this file.
fn train(preset: Preset) -> StyleFilter {
    static PAPER: OnceLock<StyleFilter> = OnceLock::new();
    static UNIFIED: OnceLock<StyleFilter> = OnceLock::new();
    static CARRY: OnceLock<StyleFilter> = OnceLock::new();
    let cell = match preset {
        Preset::Paper => &PAPER,
        Preset::Unified => &UNIFIED,
        Preset::Carry => &CARRY,
    };
    cell.get_or_init(|| train_uncached(preset)).clone()
}

fn train_uncached(preset: Preset) -> StyleFilter {
    let mut learner = Learner::new(&training_clips(), LearnParams::preset(preset))
        .expect("synthetic training clips are valid");
    // Stepped as the Worker steps it: the fraction the progress bar shows
    // never goes back (it did when the MGPM fit freed Δθ and its own cycle
    // count started again at 0) and ends at 1.
    let mut last = 0.0;
    loop {
        let p = learner.step(7).expect("training runs");
        assert!(
            p.fraction_done >= last,
            "{preset:?}: progress went back from {last} to {} ({:?} cycle {})",
            p.fraction_done,
            p.stage,
            p.cycle
        );
        last = p.fraction_done;
        if p.stage == LearnStage::Done {
            break;
        }
    }
    assert_eq!(last, 1.0);
    learner.finish().expect("training finished")
}

const HELD_OUT_PHI0: f64 = 0.7;
const HELD_OUT_FRAMES: usize = 96;

fn held_out() -> Clip {
    parse(
        "held_out.bvh",
        &walk_bvh(&NEUTRAL, HELD_OUT_PHI0, HELD_OUT_FRAMES, None, false),
    )
}

/// Value of `joint`'s `channel_slot`-th channel (0 = Z, 1 = X, 2 = Y
/// rotation for non-root joints) in every frame, radians.
fn channel_track(clip: &Clip, joint: &str, channel_slot: usize) -> Vec<f64> {
    let j = clip.skeleton.find(joint).expect("joint exists");
    let c = clip.skeleton.joints[j].first_channel + channel_slot;
    (0..clip.frame_count()).map(|f| clip.frame(f)[c]).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Amplitude of the first harmonic of `track` at the held-out clip's known
/// phase, by least squares on `a sin φ + b cos φ + c`.
fn first_harmonic_amplitude(track: &[f64]) -> f64 {
    let phis: Vec<f64> = (0..track.len())
        .map(|f| HELD_OUT_PHI0 + NEUTRAL_STEP_RAD * f as f64)
        .collect();
    let design = nalgebra::DMatrix::from_fn(track.len(), 3, |r, k| match k {
        0 => phis[r].sin(),
        1 => phis[r].cos(),
        _ => 1.0,
    });
    let y = nalgebra::DVector::from_column_slice(track);
    let coef = design
        .svd(true, true)
        .solve(&y, 1e-12)
        .expect("least squares solves");
    coef[0].hypot(coef[1])
}

fn keep(alpha: f64) -> ApplyOptions {
    ApplyOptions {
        alpha,
        speed: SpeedMode::Keep,
        ..Default::default()
    }
}

/// Step ratio within 3 %; spine and head offsets within 0.02 rad of
/// 15° and 10°; left hip swing gain within 0.05 of 1.3 while the right hip
/// keeps its amplitude within 0.05 (ratio); the whole output within
/// 0.03 rad (mean absolute, all rotation channels) of the true styled walk
/// at the same phases.
fn check_recovers_ground_truth(preset: Preset) {
    check_filter_recovers(&train(preset), &format!("{preset:?}"), true);
}

/// The checks of [`check_recovers_ground_truth`] on any filter; without
/// `swing`, the swing gains are only reported (a posture-only filter).
fn check_filter_recovers(filter: &StyleFilter, preset: &str, swing: bool) {
    let input = held_out();
    let out = FilterPredictor::new(filter)
        .expect("filter factors")
        .apply(&input, &keep(1.0))
        .expect("filter applies");
    let truth = parse(
        "truth.bvh",
        &walk_bvh(
            &STYLED_AT_NEUTRAL_RATE,
            HELD_OUT_PHI0,
            HELD_OUT_FRAMES,
            None,
            false,
        ),
    );

    let ratio_err = (filter.step_ratio / SPEED_RATIO - 1.0).abs();
    let lean: Vec<f64> = channel_track(&out, "Spine", 1)
        .iter()
        .zip(channel_track(&input, "Spine", 1))
        .map(|(o, i)| o - i)
        .collect();
    let head: Vec<f64> = channel_track(&out, "Head", 1)
        .iter()
        .zip(channel_track(&input, "Head", 1))
        .map(|(o, i)| o - i)
        .collect();
    let gain_l = first_harmonic_amplitude(&channel_track(&out, "UpperLeg_L", 1))
        / first_harmonic_amplitude(&channel_track(&input, "UpperLeg_L", 1));
    let gain_r = first_harmonic_amplitude(&channel_track(&out, "UpperLeg_R", 1))
        / first_harmonic_amplitude(&channel_track(&input, "UpperLeg_R", 1));
    let mut abs_err = Vec::new();
    for j in 1..out.skeleton.joints.len() {
        let first = out.skeleton.joints[j].first_channel;
        for f in 0..out.frame_count() {
            for c in first..first + 3 {
                abs_err.push((out.frame(f)[c] - truth.frame(f)[c]).abs());
            }
        }
    }
    let report = format!(
        "{preset}: step ratio {:.4} (truth {SPEED_RATIO}), spine offset {:.4} rad (truth {:.4}), \
         head offset {:.4} rad (truth {:.4}), left swing gain {gain_l:.4} (truth {HIP_SWING_GAIN}), \
         right swing gain {gain_r:.4} (truth 1), mean |out - truth| {:.4} rad",
        filter.step_ratio,
        mean(&lean),
        LEAN_OFFSET_DEG.to_radians(),
        mean(&head),
        HEAD_OFFSET_DEG.to_radians(),
        mean(&abs_err),
    );
    eprintln!("{report}");
    assert!(ratio_err < 0.03, "step ratio off by > 3%: {report}");
    assert!(
        (mean(&lean) - LEAN_OFFSET_DEG.to_radians()).abs() < 0.02,
        "spine offset: {report}"
    );
    assert!(
        (mean(&head) - HEAD_OFFSET_DEG.to_radians()).abs() < 0.02,
        "head offset: {report}"
    );
    if swing {
        assert!(
            (gain_l - HIP_SWING_GAIN).abs() < 0.05,
            "left gain: {report}"
        );
        assert!((gain_r - 1.0).abs() < 0.05, "right gain: {report}");
        assert!(mean(&abs_err) < 0.03, "output vs truth: {report}");
    }
}

/// The carry preset (the default) learns the constant offsets and the
/// speed ratio; with its amplitude gain on, the swing gain as well.
#[test]
fn carry_preset_recovers_offsets_and_speed_ratio_and_with_amplitude_the_swing_gain() {
    for amplitude in [false, true] {
        let mut params = LearnParams::preset(Preset::Carry);
        params.carry_amplitude = amplitude;
        let mut learner = Learner::new(&training_clips(), params).unwrap();
        learner.run().unwrap();
        let filter = learner.finish().unwrap();
        assert!(filter.model.carry.is_some() && filter.model.parts.is_empty());
        check_filter_recovers(&filter, &format!("carry, amplitude {amplitude}"), amplitude);
    }
}

/// The styled gait's poses at the neutral phase rate: the pose part of the
/// truth for an output that keeps the input's timing.
const STYLED_AT_NEUTRAL_RATE: Gait = Gait {
    step_rad: NEUTRAL_STEP_RAD,
    ..STYLED
};

#[test]
fn paper_preset_recovers_offset_swing_gain_and_speed_ratio() {
    check_recovers_ground_truth(Preset::Paper);
}

#[test]
fn unified_preset_recovers_offset_swing_gain_and_speed_ratio() {
    check_recovers_ground_truth(Preset::Unified);
}

#[test]
fn alpha_zero_returns_the_input_and_poses_are_linear_in_alpha() {
    // The paper's absolute exp-map chart (the preset itself now uses the
    // relative chart, where output poses compose rather than add).
    let params = LearnParams {
        relative_to_reference: false,
        ..LearnParams::preset(Preset::Paper)
    };
    let mut learner = Learner::new(&training_clips(), params).expect("valid clips");
    learner.run().expect("training runs");
    let filter = learner.finish().expect("finished");
    let input = held_out();
    let applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&input)
        .unwrap();
    let out = applied.output(&keep(0.0)).unwrap();
    assert_eq!(out.values.len(), input.values.len());
    let worst = out
        .values
        .iter()
        .zip(&input.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "alpha 0 changed a channel by {worst}");
    // Timing follows the strength as poses do (speed factor ratio^α): at
    // α 0 every speed mode keeps the input's frame time and frame count.
    assert!((filter.step_ratio - 1.0).abs() > 1e-3, "the filter retimes");
    for speed in [SpeedMode::FrameTime, SpeedMode::Resample, SpeedMode::Keep] {
        let still = applied
            .output(&ApplyOptions {
                alpha: 0.0,
                speed,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(still.frame_time_secs, input.frame_time_secs, "{speed:?}");
        assert_eq!(still.values, out.values, "{speed:?}");
    }
    for alpha in [0.5, 1.0, 2.0] {
        let timed = applied
            .output(&ApplyOptions {
                alpha,
                speed: SpeedMode::FrameTime,
                ..Default::default()
            })
            .unwrap();
        let want = input.frame_time_secs / filter.step_ratio.powf(alpha);
        assert!((timed.frame_time_secs - want).abs() < 1e-12, "α {alpha}");
    }
    // Pose vectors (the paper preset's absolute exp-maps) are affine in α.
    let (p0, p1, p_half, p2) = (
        applied.poses(0.0),
        applied.poses(1.0),
        applied.poses(0.5),
        applied.poses(2.0),
    );
    for i in 0..p0.len() {
        assert!(
            (p_half[i] - 0.5 * (p0[i] + p1[i])).abs() < 1e-9,
            "dim {i} at 0.5"
        );
        assert!((p2[i] - (2.0 * p1[i] - p0[i])).abs() < 1e-9, "dim {i} at 2");
    }
    // And α = 1 does change the clip.
    let moved = applied.poses(1.0);
    assert!(moved.iter().zip(&p0).any(|(a, b)| (a - b).abs() > 0.1));
}

#[test]
fn frame_time_speed_mode_divides_frame_time_by_the_step_ratio() {
    let filter = train(Preset::Paper);
    let input = held_out();
    let out = FilterPredictor::new(&filter)
        .unwrap()
        .apply(
            &input,
            &ApplyOptions {
                alpha: 1.0,
                speed: SpeedMode::FrameTime,
                ..Default::default()
            },
        )
        .unwrap();
    let expected = input.frame_time_secs / filter.step_ratio;
    assert!((out.frame_time_secs - expected).abs() < 1e-12);
    assert_eq!(out.frame_count(), input.frame_count());
}

/// Applies a filter and the same filter read back from its JSON; the
/// largest channel difference (rad).
fn round_trip_gap(preset: Preset) -> f64 {
    let filter = train(preset);
    let json = serde_json::to_string(&filter).unwrap();
    let back: StyleFilter = serde_json::from_str(&json).unwrap();
    let input = held_out();
    let a = FilterPredictor::new(&filter)
        .unwrap()
        .apply(&input, &keep(1.0))
        .unwrap();
    let b = FilterPredictor::new(&back)
        .unwrap()
        .apply(&input, &keep(1.0))
        .unwrap();
    assert_eq!(a.values.len(), b.values.len());
    a.values
        .iter()
        .zip(&b.values)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// What holds today: a filter read back from JSON gives the same output
/// within 1e-6 rad per channel (catches lost or misread fields).
#[test]
fn filter_json_round_trip_gives_the_same_output_within_1e_6() {
    for preset in Preset::ALL {
        let gap = round_trip_gap(preset);
        assert!(
            gap < 1e-6,
            "{preset:?}: round trip moved a channel by {gap}"
        );
    }
}

/// Issue 4 asks for identical output. serde_json's default parser reads
/// some f64 one ulp off (0.999998838137642 -> 0.9999988381376419) and the
/// nearly noise-free GPs amplify it (2.5e-8 rad), so Cargo.toml enables its
/// `float_roundtrip` feature.
#[test]
fn filter_json_round_trip_gives_identical_output() {
    for preset in Preset::ALL {
        let filter = train(preset);
        let json = serde_json::to_string(&filter).unwrap();
        let back: StyleFilter = serde_json::from_str(&json).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), json, "{preset:?}");
        assert_eq!(round_trip_gap(preset), 0.0, "{preset:?}");
    }
}

#[test]
fn a_clip_lacking_joints_is_a_skeleton_mismatch_listing_them() {
    let filter = train(Preset::Paper);
    let lacking = parse(
        "lacking.bvh",
        &walk_bvh(&NEUTRAL, 0.3, 64, Some("UpperLeg_R"), false),
    );
    let err = FilterPredictor::new(&filter)
        .unwrap()
        .apply(&lacking, &keep(1.0))
        .unwrap_err();
    assert_eq!(err.code(), "filter.skeleton_mismatch");
    let message = err.to_string();
    assert!(
        message.contains("lacking.bvh")
            && message.contains("UpperLeg_R")
            && message.contains("LowerLeg_R"),
        "{message}"
    );
    assert!(!message.contains("Spine"), "{message}");
}

#[test]
fn a_clip_with_extra_joints_is_filtered_and_keeps_them() {
    let filter = train(Preset::Paper);
    let extra = parse("extra.bvh", &walk_bvh(&NEUTRAL, 0.3, 64, None, true));
    let out = FilterPredictor::new(&filter)
        .unwrap()
        .apply(&extra, &keep(1.0))
        .expect("extra joints are allowed");
    let tail_in = channel_track(&extra, "Tail", 1);
    let tail_out = channel_track(&out, "Tail", 1);
    for (a, b) in tail_in.iter().zip(&tail_out) {
        assert!((a - b).abs() < 1e-9, "the unfiltered Tail joint moved");
    }
    let lean: Vec<f64> = channel_track(&out, "Spine", 1)
        .iter()
        .zip(channel_track(&extra, "Spine", 1))
        .map(|(o, i)| o - i)
        .collect();
    assert!((mean(&lean) - LEAN_OFFSET_DEG.to_radians()).abs() < 0.02);
}

/// A stage that stops at its cycle cap is named in the filter's
/// provenance (on these noise-free clips the shipped paper preset's MGPM
/// full stage itself reaches its cap: the objective keeps falling as the
/// noise shrinks).
#[test]
fn stages_stopped_at_their_cycle_cap_are_named_in_the_provenance() {
    let mut params = LearnParams::preset(Preset::Paper);
    params.gp_cycles = 2;
    params.mgpm.stage1_cycles = 2;
    params.mgpm.cycles = 2;
    let mut learner = Learner::new(&training_clips(), params).expect("valid clips");
    learner.run().expect("training runs");
    let notes = learner.finish().expect("finished").provenance.notes;
    let joined = notes.join("\n");
    assert!(joined.contains("MGPM stage FixedStep"), "{joined}");
    assert!(joined.contains("MGPM stage Full"), "{joined}");
    assert!(
        joined.contains("GPs stopped at the 2-cycle cap"),
        "{joined}"
    );
}
