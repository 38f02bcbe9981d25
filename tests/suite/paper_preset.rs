//! The paper preset as a deterministic, well-conditioned function of its
//! data (issue 17): capture-noise-sized changes of the training clips
//! (every rotation channel moved by at most 1e-4°) move its outputs on an
//! unseen clip by far less than 0.01° per joint; noise on a static root
//! (1e-4°, 1e-4 cm) changes neither the motion root nor the joints a
//! filter needs, and filters trained on noisy or clean clips apply to
//! the other kind.

use crate::common;

use std::path::Path;
use std::sync::OnceLock;
use stylefilter::app::bench_suite::walk_training_clips;
use stylefilter::app::dataset::BENCH_WALKS;
use stylefilter::app::experiment::{joint_rotation_difference_deg, perturb_rotations, train};
use stylefilter::features::PoseLayout;
use stylefilter::filter::StyleFilter;
use stylefilter::filter::{ApplyOptions, FilterPredictor, LearnParams, Preset, SpeedMode};
use stylefilter::Clip;

const UNSEEN: &str = "dataset-1_run_normal_001.bvh";

fn walks(dir: &Path) -> Vec<Clip> {
    BENCH_WALKS
        .iter()
        .map(|n| common::read_clip(dir, n))
        .collect()
}

fn paper_filter(clips: Vec<Clip>) -> StyleFilter {
    let set = walk_training_clips(clips).expect("four walks");
    train(&set, LearnParams::preset(Preset::Paper)).expect("training")
}

/// The paper filter on the clean bench walks, trained once for the file.
fn clean_filter(dir: &Path) -> &'static StyleFilter {
    static FILTER: OnceLock<StyleFilter> = OnceLock::new();
    FILTER.get_or_init(|| paper_filter(walks(dir)))
}

fn output(filter: &StyleFilter, clip: &Clip) -> Clip {
    FilterPredictor::new(filter)
        .and_then(|p| p.prepare(clip))
        .and_then(|a| {
            a.output(&ApplyOptions {
                alpha: 1.0,
                speed: SpeedMode::Keep,
                ..Default::default()
            })
        })
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
}

#[test]
fn paper_outputs_move_under_a_hundredth_of_a_degree_when_training_moves_1e4_deg() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let clean = clean_filter(&dir);
    let noisy: Vec<Clip> = walks(&dir)
        .iter()
        .enumerate()
        .map(|(i, c)| perturb_rotations(c, 1e-4, 17 + i as u64))
        .collect();
    let noisy = paper_filter(noisy);
    let unseen = common::read_clip(&dir, UNSEEN);
    let (mean, worst) =
        joint_rotation_difference_deg(&output(clean, &unseen), &output(&noisy, &unseen)).unwrap();
    eprintln!("output moved {mean:.6}° mean per joint, {worst:.6}° worst frame");
    assert!(mean < 0.01, "outputs moved {mean}° mean per joint");
    assert!(worst < 0.05, "outputs moved {worst}° in the worst frame");
    // The filter does something: its output is not the input.
    let (effect, _) = joint_rotation_difference_deg(&output(clean, &unseen), &unseen).unwrap();
    assert!(effect > 0.5, "the filter moves the clip by only {effect}°");
}

/// A copy whose `joint_Root` (static in the dataset) carries capture
/// noise: at most 1e-4° on its rotation channels, 1e-4 cm on its
/// translation channels.
fn noisy_root(clip: &Clip, seed: u64) -> Clip {
    let mut out = clip.clone();
    let root = &clip.skeleton.joints[0];
    assert_eq!(root.name, "joint_Root");
    let width = clip.channel_count();
    let mut rng = stylefilter::motion::rng::SplitMix64::new(seed);
    for f in 0..clip.frame_count() {
        for (i, c) in root.channels.iter().enumerate() {
            let u = rng.symmetric();
            let amount = if c.is_rotation() {
                1e-4_f64.to_radians()
            } else {
                1e-4
            };
            out.values[f * width + root.first_channel + i] += amount * u;
        }
    }
    out
}

#[test]
fn root_noise_changes_neither_motion_root_nor_joints_and_filters_apply_both_ways() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let clean_walks = walks(&dir);
    let noisy_walks: Vec<Clip> = clean_walks
        .iter()
        .enumerate()
        .map(|(i, c)| noisy_root(c, i as u64))
        .collect();
    for (c, n) in clean_walks.iter().zip(&noisy_walks) {
        let clean = PoseLayout::for_clip(c, true).unwrap();
        assert_eq!(PoseLayout::for_clip(n, true).unwrap(), clean, "{}", c.name);
        assert_eq!(c.skeleton.joints[clean.motion_root].name, "Hips");
    }
    let clean = clean_filter(&dir);
    // Training clips agree on one motion root by name, noisy and clean mixed.
    let mixed: Vec<Clip> = vec![
        noisy_walks[0].clone(),
        clean_walks[1].clone(),
        clean_walks[2].clone(),
        noisy_walks[3].clone(),
    ];
    let mixed = paper_filter(mixed);
    let noisy = paper_filter(noisy_walks);
    for f in [&noisy, &mixed] {
        assert_eq!(f.motion_root, clean.motion_root);
        assert_eq!(f.joints, clean.joints);
    }
    let unseen = common::read_clip(&dir, UNSEEN);
    let unseen_noisy = noisy_root(&unseen, 99);
    // Noisy-trained on clean input and clean-trained on noisy input.
    let a = output(&noisy, &unseen);
    let b = output(clean, &unseen_noisy);
    let reference = output(clean, &unseen);
    for (what, o) in [
        ("noisy filter, clean clip", &a),
        ("clean filter, noisy clip", &b),
    ] {
        let (mean, _) = joint_rotation_difference_deg(o, &reference).unwrap();
        assert!(mean < 0.01, "{what}: output {mean}° from the clean pair's");
    }
}

/// The same stability property for the unified preset (carry has its own
/// in tests/filter_carry.rs): every preset is a well-conditioned function
/// of its training clips.
#[test]
fn unified_outputs_move_under_a_hundredth_of_a_degree_when_training_moves_1e4_deg() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let unified = |clips: Vec<Clip>| {
        let set = walk_training_clips(clips).expect("four walks");
        train(&set, LearnParams::preset(Preset::Unified)).expect("training")
    };
    let clean = unified(walks(&dir));
    let noisy = unified(
        walks(&dir)
            .iter()
            .enumerate()
            .map(|(i, c)| perturb_rotations(c, 1e-4, 41 + i as u64))
            .collect(),
    );
    let unseen = common::read_clip(&dir, UNSEEN);
    let (mean, worst) =
        joint_rotation_difference_deg(&output(&clean, &unseen), &output(&noisy, &unseen)).unwrap();
    eprintln!("unified output moved {mean:.6}° mean per joint, {worst:.6}° worst frame");
    assert!(mean < 0.01, "outputs moved {mean}° mean per joint");
    let (effect, _) = joint_rotation_difference_deg(&output(&clean, &unseen), &unseen).unwrap();
    assert!(effect > 0.5, "the filter moves the clip by only {effect}°");
}
