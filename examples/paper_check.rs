//! The paper preset's health on the dataset (issue 17): training time,
//! stability under capture-noise-sized changes of the training clips,
//! closure on the held-out walk take, and optionally the bench-walk filter
//! written as a reference file for a wasm-trained filter to match:
//!
//! ```text
//! cargo run --release --example paper_check -- [--write tests/fixtures/paper_bench_walks.filter.json]
//! ```
//!
//! - time and reference filter: the paper preset (`LearnParams::preset(Paper)`,
//!   nothing changed) on `dataset::BENCH_WALKS` (walk normal 001/002
//!   neutral, walk old 001/002 styled `elderish`, content `walk`);
//! - stability: the same training on copies whose every rotation channel
//!   moved by a seeded amount of at most 1e-4° (`perturb_rotations`, seed
//!   = clip index), outputs (α = 1) compared on unseen neutral clips;
//! - held-out take: per attribute, train on walk normal_001 + STYLE_001,
//!   apply to walk normal_002, rotation closure against STYLE_002.

use std::path::{Path, PathBuf};
use std::time::Instant;
use stylefilter::app::bench_suite::walk_training_clips;
use stylefilter::app::dataset::BENCH_WALKS;
use stylefilter::app::experiment::{
    joint_rotation_difference_deg, perturb_rotations, train, PAPER_ATTRIBUTES,
};
use stylefilter::filter::evaluate::{evaluate, EvalOptions};
use stylefilter::filter::roles::Role;
use stylefilter::filter::{
    ApplyOptions, FilterPredictor, LearnParams, Preset, SpeedMode, StyleFilter, TrainingClip,
};
use stylefilter::Clip;

const UNSEEN: [&str; 4] = [
    "dataset-1_run_normal_001.bvh",
    "dataset-1_walk-back_normal_001.bvh",
    "dataset-1_bow_normal_001.bvh",
    "dataset-1_guide_normal_001.bvh",
];

fn read(dir: &Path, name: &str) -> Clip {
    let bytes = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    stylefilter::motion::bvh::parse_bytes(name, &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .clip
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
        .expect("apply")
}

/// Experiment knobs (unset: the preset as is): `PAPER_MGPM_TOL`,
/// `PAPER_GP_TOL` (relative SCG tolerances), `PAPER_NOISE=STD_RAD[,LOG_VAR]`
/// or `none`, `PAPER_WIDTHS=ard`, `PAPER_MAX_FRAMES=N`, `PAPER_MATCHER=dtw`.
fn knobs(params: &mut LearnParams) {
    let var = |k: &str| std::env::var(k).ok();
    if let Some(v) = var("PAPER_MGPM_TOL") {
        params.mgpm.rel_tol_f = v.parse().expect("PAPER_MGPM_TOL");
    }
    if let Some(v) = var("PAPER_MGPM_TOL1") {
        params.mgpm.stage1_rel_tol_f = v.parse().expect("PAPER_MGPM_TOL1");
    }
    if let Some(v) = var("PAPER_MGPM_ABS") {
        params.mgpm.tol_x = v.parse().expect("PAPER_MGPM_ABS");
        params.mgpm.tol_f = params.mgpm.tol_x;
    }
    if var("PAPER_NO_PROFILE").is_some() {
        params.mgpm.profile_scale = false;
    }
    if let Some(v) = var("PAPER_GP_TOL") {
        params.gp_rel_tol = v.parse().expect("PAPER_GP_TOL");
    }
    if let Some(v) = var("PAPER_MAX_FRAMES") {
        params.mgpm.max_frames = v.parse().expect("PAPER_MAX_FRAMES");
    }
    if let Some(v) = var("PAPER_NOISE") {
        params.noise_floor = match v.as_str() {
            "none" => None,
            v => {
                let mut it = v.split(',').map(|x| x.parse::<f64>().expect("PAPER_NOISE"));
                Some(stylefilter::filter::NoiseFloor {
                    std_rad: it.next().expect("PAPER_NOISE"),
                    log_var: it.next().unwrap_or(0.01),
                })
            }
        };
    }
    if var("PAPER_MATCHER").as_deref() == Some("dtw") {
        params.phase_matcher = stylefilter::filter::learn::PhaseMatcher::Dtw;
    }
    if var("PAPER_WIDTHS").as_deref() == Some("ard") {
        params.widths = stylefilter::gp::Widths::Ard;
    }
    eprintln!(
        "mgpm tol {:e}, gp tol {:e}, noise {:?}, widths {:?}, max frames {}",
        params.mgpm.rel_tol_f,
        params.gp_rel_tol,
        params.noise_floor,
        params.widths,
        params.mgpm.max_frames
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let write = args
        .iter()
        .position(|a| a == "--write")
        .map(|i| PathBuf::from(&args[i + 1]));
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data"
    ));
    let mut params = LearnParams::preset(Preset::Paper);
    knobs(&mut params);
    let walks: Vec<Clip> = BENCH_WALKS.iter().map(|n| read(&dir, n)).collect();
    let clips = walk_training_clips(walks.clone()).expect("walks");
    let started = Instant::now();
    let filter = train(&clips, params.clone()).expect("train");
    let secs = started.elapsed().as_secs_f64();
    println!("train 2+2 bench walks: {secs:.3} s");
    if std::env::var_os("PAPER_CHECK_QUICK").is_some() {
        return;
    }
    println!("notes: {:?}", filter.provenance.notes);
    if let Some(path) = write {
        let bytes = stylefilter::app::workspace::files::filter_file_bytes(&filter).expect("json");
        std::fs::write(&path, &bytes).expect("write");
        println!("wrote {} ({} bytes)", path.display(), bytes.len());
    }
    // PAPER_CHECK_KEEP_ROOT=1: leave the first root's channels clean (a
    // build whose motion root needs exact zeros cannot take noise there).
    let keep_root = std::env::var_os("PAPER_CHECK_KEEP_ROOT").is_some();
    let noisy: Vec<Clip> = walks
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut p = perturb_rotations(c, 1e-4, i as u64);
            if keep_root {
                let j = &c.skeleton.joints[0];
                let width = c.channel_count();
                for f in 0..c.frame_count() {
                    for k in j.first_channel..j.first_channel + j.channels.len() {
                        p.values[f * width + k] = c.values[f * width + k];
                    }
                }
            }
            p
        })
        .collect();
    let noisy_filter =
        train(&walk_training_clips(noisy).expect("walks"), params.clone()).expect("train");
    println!("noisy notes: {:?}", noisy_filter.provenance.notes);
    let (mut worst, mut means) = (0.0f64, Vec::new());
    for name in UNSEEN {
        let clip = read(&dir, name);
        let (mean, max) =
            joint_rotation_difference_deg(&output(&filter, &clip), &output(&noisy_filter, &clip))
                .expect("compare");
        println!("  {name}: output moved {mean:.5} deg mean, {max:.5} deg worst frame");
        worst = worst.max(max);
        means.push(mean);
    }
    let mean = means.iter().sum::<f64>() / means.len() as f64;
    println!("stability: mean {mean:.5} deg, max {worst:.5} deg");

    let take = |s: &str, t: u32| read(&dir, &format!("dataset-1_walk_{s}_{t:03}.bvh"));
    for (style, attribute) in PAPER_ATTRIBUTES {
        let mut set = Vec::new();
        for t in [1, 2] {
            set.push(TrainingClip {
                clip: take("normal", t),
                content: "walk".into(),
                role: Role::Neutral,
            });
        }
        for t in [1, 2] {
            set.push(TrainingClip {
                clip: take(style, t),
                content: "walk".into(),
                role: Role::Styled {
                    attribute: attribute.into(),
                },
            });
        }
        let started = Instant::now();
        let f = train(&set, params.clone()).expect("train");
        println!(
            "  walks filter {attribute}: {:.3} s, notes {:?}",
            started.elapsed().as_secs_f64(),
            f.provenance.notes
        );
    }

    let eval = EvalOptions {
        up_axis: params.up_axis,
        subsequence: false,
    };
    let mut closures = Vec::new();
    for (style, attribute) in PAPER_ATTRIBUTES {
        let set = vec![
            TrainingClip {
                clip: take("normal", 1),
                content: "walk".into(),
                role: Role::Neutral,
            },
            TrainingClip {
                clip: take(style, 1),
                content: "walk".into(),
                role: Role::Styled {
                    attribute: attribute.into(),
                },
            },
        ];
        let f = train(&set, params.clone()).expect("train");
        let input = take("normal", 2);
        let e = evaluate(&input, &output(&f, &input), &[take(style, 2)], &eval).expect("eval");
        println!(
            "  held-out take {attribute}: rotation closure {:+.3}  notes {:?}",
            e.rotation_deg.closure, f.provenance.notes
        );
        closures.push(e.rotation_deg.closure);
    }
    let mean = closures.iter().sum::<f64>() / closures.len() as f64;
    let min = closures.iter().copied().fold(f64::INFINITY, f64::min);
    println!("held-out take closure: mean {mean:+.3}, min {min:+.3}");
}
