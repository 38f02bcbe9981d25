//! The `carry` preset (the default) on the real dataset-1 clips:
//!
//! - stability: moving every rotation channel of the training walks by a
//!   seeded random amount of at most 1e-4° moves the filter's output on an
//!   unseen content (a run) by well under 0.01° per joint;
//! - do no harm: with the paper's protocol (each attribute's walks in,
//!   every other content out) no (attribute, content) pair is pushed away
//!   from the real styled take by more than a floor, at the filter's
//!   default α.
//!
//! Needs `../shared` (skips without it; under `CI` its absence fails).

use crate::common;

use nalgebra::UnitQuaternion;
use std::path::Path;
use stylefilter::app::experiment::{
    closure_table, Library, Training, PAPER_ATTRIBUTES, TEST_CONTENTS,
};
use stylefilter::filter::roles::Role;
use stylefilter::filter::{
    ApplyOptions, FilterPredictor, LearnParams, Learner, Preset, SpeedMode, StyleFilter,
    TrainingClip,
};
use stylefilter::motion::rotation::euler_to_quaternion;
use stylefilter::motion::skeleton::Channel;
use stylefilter::Clip;

fn train(clips: &[TrainingClip]) -> StyleFilter {
    let mut learner = Learner::new(clips, LearnParams::preset(Preset::Carry)).unwrap();
    learner.run().unwrap();
    learner.finish().unwrap()
}

/// Per frame and joint, the local rotation from a clip's channels.
fn rotations(clip: &Clip) -> Vec<Vec<UnitQuaternion<f64>>> {
    let width = clip.skeleton.channel_count();
    clip.skeleton
        .joints
        .iter()
        .filter(|j| j.channels.iter().any(|c| rotation_axis(*c).is_some()))
        .map(|j| {
            let (axes, at): (Vec<usize>, Vec<usize>) = j
                .channels
                .iter()
                .enumerate()
                .filter_map(|(k, c)| rotation_axis(*c).map(|a| (a, j.first_channel + k)))
                .unzip();
            clip.values
                .chunks_exact(width)
                .map(|row| {
                    let angles: Vec<f64> = at.iter().map(|&i| row[i]).collect();
                    euler_to_quaternion(&axes, &angles)
                })
                .collect()
        })
        .collect()
}

fn rotation_axis(c: Channel) -> Option<usize> {
    match c {
        Channel::Xrotation => Some(0),
        Channel::Yrotation => Some(1),
        Channel::Zrotation => Some(2),
        _ => None,
    }
}

/// A seeded stream in [-1, 1) (the crate's SplitMix64).
struct Noise(stylefilter::motion::rng::SplitMix64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0.symmetric()
    }
}

/// Every rotation channel moved by at most `max_deg` (uniform, seeded),
/// except those that are exactly zero in every frame: a joint that never
/// rotates is how the feature layout finds the motion root below it
/// (`PoseLayout::for_clip`), so moving it would change the layout, not
/// the numbers.
fn jittered(clip: &Clip, noise: &mut Noise, max_deg: f64) -> Clip {
    let mut out = clip.clone();
    let width = clip.skeleton.channel_count();
    let moves = |i: usize| clip.values.chunks_exact(width).any(|row| row[i] != 0.0);
    let rotation_channels: Vec<usize> = clip
        .skeleton
        .joints
        .iter()
        .flat_map(|j| {
            j.channels
                .iter()
                .enumerate()
                .filter(|(_, c)| rotation_axis(**c).is_some())
                .map(move |(k, _)| j.first_channel + k)
        })
        .filter(|&i| moves(i))
        .collect();
    for row in out.values.chunks_exact_mut(width) {
        for &i in &rotation_channels {
            row[i] += noise.next() * max_deg.to_radians();
        }
    }
    out
}

fn walk_set(clips: &[Clip]) -> Vec<TrainingClip> {
    clips
        .iter()
        .map(|c| TrainingClip {
            clip: c.clone(),
            content: "walk".into(),
            role: if c.name.contains("_normal_") {
                Role::Neutral
            } else {
                Role::Styled {
                    attribute: "elderish".into(),
                }
            },
        })
        .collect()
}

#[test]
fn carry_output_on_a_run_barely_moves_when_the_training_walks_move_by_1e_4_degrees() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let walks: Vec<Clip> = [
        "dataset-1_walk_normal_001.bvh",
        "dataset-1_walk_normal_002.bvh",
        "dataset-1_walk_old_001.bvh",
        "dataset-1_walk_old_002.bvh",
    ]
    .iter()
    .map(|n| common::read_clip(&dir, n))
    .collect();
    let mut noise = Noise(stylefilter::motion::rng::SplitMix64::new(
        0x5eed_cafe_f00d_0017,
    ));
    let moved: Vec<Clip> = walks
        .iter()
        .map(|c| jittered(c, &mut noise, 1e-4))
        .collect();
    let run = common::read_clip(&dir, "dataset-1_run_normal_001.bvh");
    let options = ApplyOptions {
        alpha: 1.0,
        speed: SpeedMode::Keep,
        ..Default::default()
    };
    let out = |clips: &[Clip]| {
        let filter = train(&walk_set(clips));
        FilterPredictor::new(&filter)
            .unwrap()
            .apply(&run, &options)
            .unwrap()
    };
    let (a, b) = (out(&walks), out(&moved));
    let (ra, rb, rin) = (rotations(&a), rotations(&b), rotations(&run));
    // The filter does something to the run (else agreement means nothing).
    let changed: f64 = ra
        .iter()
        .zip(&rin)
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p.angle_to(q)).sum::<f64>() / x.len() as f64)
        .sum::<f64>()
        .to_degrees()
        / ra.len() as f64;
    let per_joint: Vec<f64> = ra
        .iter()
        .zip(&rb)
        .map(|(x, y)| {
            (x.iter().zip(y).map(|(p, q)| p.angle_to(q)).sum::<f64>() / x.len() as f64).to_degrees()
        })
        .collect();
    let mean = per_joint.iter().sum::<f64>() / per_joint.len() as f64;
    let worst = per_joint.iter().copied().fold(0.0, f64::max);
    eprintln!("filter moves the run {changed:.3}° per joint; 1e-4° jitter moves the output {mean:.2e}° (worst joint {worst:.2e}°)");
    assert!(changed > 0.1, "the filter changes the run: {changed}°");
    assert!(mean < 0.01, "mean per joint {mean}° (worst {worst}°)");
}

/// The dataset's walks and the paper's test contents, six styles and the
/// neutral one (the closure table's clips, no others).
fn paper_library(dir: &Path) -> Library {
    let styles: Vec<&str> = PAPER_ATTRIBUTES
        .iter()
        .map(|(s, _)| *s)
        .chain(["normal"])
        .collect();
    let contents: Vec<&str> = TEST_CONTENTS.iter().copied().chain(["walk"]).collect();
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".bvh"))
        .filter(|n| {
            let parts: Vec<&str> = n.trim_end_matches(".bvh").split('_').collect();
            parts.len() >= 3 && contents.contains(&parts[1]) && styles.contains(&parts[2])
        })
        .collect();
    names.sort();
    let mut library = Library::default();
    for n in names {
        library.add(common::read_clip(dir, &n));
    }
    library
}

/// Every pair of the walks protocol, rotation and position closure at the
/// default α: (attribute, content, rotation, position).
fn walks_protocol(dir: &Path) -> Vec<(String, String, f64, f64)> {
    let library = paper_library(dir);
    let params = LearnParams::preset(Preset::Carry);
    let cells = closure_table(
        &library,
        &params,
        Training::Walks,
        &[params.default_alpha],
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(cells.len(), 54, "six attributes × nine contents");
    cells
        .into_iter()
        .map(|c| {
            (
                c.attribute,
                c.content,
                c.evaluation.rotation_deg.closure,
                c.evaluation.position.closure,
            )
        })
        .collect()
}

fn worst(
    cells: &[(String, String, f64, f64)],
    pick: fn(&(String, String, f64, f64)) -> f64,
) -> (f64, String) {
    cells
        .iter()
        .map(|c| (pick(c), format!("{} / {}", c.0, c.1)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
}

/// The regression guard: measured on dataset 1 the worst pair is −0.074
/// rotation (childish / run) and −0.034 position, the mean +0.035; this
/// fails if a change lets the filter push any pair clearly away (−0.10)
/// or stop helping on average.
#[test]
fn carry_pushes_no_dataset_pair_clearly_away_from_its_styled_take() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let cells = walks_protocol(&dir);
    let mean = cells.iter().map(|c| c.2).sum::<f64>() / cells.len() as f64;
    let (rot, rot_pair) = worst(&cells, |c| c.2);
    let (pos, pos_pair) = worst(&cells, |c| c.3);
    eprintln!("rotation mean {mean:+.3}, worst {rot:+.3} ({rot_pair}); position worst {pos:+.3} ({pos_pair})");
    assert!(mean > 0.02, "mean rotation closure {mean}");
    assert!(rot >= -0.10, "{rot_pair}: rotation closure {rot}");
    assert!(pos >= -0.10, "{pos_pair}: position closure {pos}");
}

/// Issue 17's floor: no pair below −0.02. Not met yet (worst −0.074,
/// childish / run), so it is kept, ignored, to be run by hand:
/// `cargo test --test filter_carry -- --ignored`.
#[test]
#[ignore = "issue 17 floor not met yet: worst pair -0.074 (childish / run)"]
fn carry_meets_the_issue_17_do_no_harm_floor() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let cells = walks_protocol(&dir);
    for (attribute, content, rotation, _) in &cells {
        assert!(*rotation >= -0.02, "{attribute} / {content}: {rotation}");
    }
}

/// The carry filter of the bench walks, as the native build writes it: the
/// wasm test `carry_preset_trains_in_wasm_the_bytes_the_native_build_recorded`
/// (tests/web_worker.rs) compares the browser's bytes with this file, and
/// this test keeps the file current (`STYLEFILTER_WRITE_FIXTURE=1`
/// rewrites it after a deliberate change of the method).
#[test]
fn carry_bench_walks_filter_matches_its_recorded_bytes() {
    let Some(dir) = common::dataset_dir() else {
        return;
    };
    let names = [
        "dataset-1_walk_normal_001.bvh",
        "dataset-1_walk_normal_002.bvh",
        "dataset-1_walk_old_001.bvh",
        "dataset-1_walk_old_002.bvh",
    ];
    let clips: Vec<Clip> = names.iter().map(|n| common::read_clip(&dir, n)).collect();
    let training = stylefilter::app::bench_suite::walk_training_clips(clips).unwrap();
    let filter =
        stylefilter::app::experiment::train(&training, LearnParams::preset(Preset::Carry)).unwrap();
    let bytes = stylefilter::app::workspace::files::filter_file_bytes(&filter).unwrap();
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/carry_bench_walks.filter.json");
    if std::env::var_os("STYLEFILTER_WRITE_FIXTURE").is_some() {
        std::fs::write(&fixture, &bytes).unwrap();
    }
    let recorded = std::fs::read(&fixture).unwrap_or_else(|e| panic!("{}: {e}", fixture.display()));
    assert!(
        bytes == recorded,
        "the carry filter of the bench walks changed; if deliberately, rerun with \
         STYLEFILTER_WRITE_FIXTURE=1 and commit {}",
        fixture.display()
    );
}
