//! How honest the page's "about N s left" is: trains the estimate's test
//! cases natively, stepped as the Worker steps them (a budget sized to
//! about 30 ms a step by `next_budget`, the elapsed time read before each
//! step as www/worker.js reads it), and prints, per training, the stage
//! times and the estimate's error at 10, 25, 50 and 75 % of the run.
//!
//! ```text
//! cargo run --release --example progress_trace -- [DATA_DIR] [--trace] [--calibrate]
//! ```
//!
//! `--calibrate` instead runs each unit of work (a content's phase
//! matching, a GP part) in one step and prints, per unit, the sizes the
//! cost model reads (`Learner::work_plan`), its modelled and its measured
//! nanoseconds: the data the constants in `src/filter/learn/progress.rs`
//! are fitted to. `--calibrate-sizes` times the two optimisers over a
//! range of sizes with every cycle run (tolerances 0): the MGPM fit of the
//! bench walks at several row caps, and GPs on synthetic data at several
//! row counts, tied and ARD; same output format.
//!
//! `DATA_DIR` defaults to `../shared/data/bandai-namco-1/data`. The same
//! cases run in wasm under node: `node scripts/progress-trace.mjs`.
//!
//! The clock is this thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), so
//! other work on a shared machine does not bend the figures: the run as it
//! would go with a core to itself. `--wall` uses the wall clock instead.
//!
//! Error at p % (signed, seconds): the estimate the page shows at time
//! `p · T` (the last report sent by then) minus the time really left then.
//! Positive: the page said more time was left than there was.

use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use std::time::Instant;
use stylefilter::app::demo::{demo_clip, DemoContent, DemoStyle};
use stylefilter::app::protocol::estimate_remaining_secs;
use stylefilter::app::workspace::session::next_budget;
use stylefilter::filter::roles::Role;
use stylefilter::filter::{LearnParams, LearnStage, Learner, Preset, TrainingClip, WorkUnit};
use stylefilter::gp::{MultiGpConfig, MultiGpTrainer, OutputCoupling, Prior, ScgOptions, Widths};

/// The Worker's step target (www/worker.js `TARGET_STEP_MS`).
const TARGET_STEP_MS: f64 = 30.0;
const MARKS: [f64; 4] = [0.10, 0.25, 0.50, 0.75];

/// One progress report: when its step began (the elapsed time the
/// Worker passes), when it ended (when the page sees it), its fraction,
/// and the fraction when the step began (what the estimate pairs with the
/// elapsed time: `ProgressPayload::estimated_from`).
struct Report {
    start_secs: f64,
    end_secs: f64,
    fraction: f64,
    fraction_before: f64,
    stage: LearnStage,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let trace = args.iter().any(|a| a == "--trace");
    let clock = if args.iter().any(|a| a == "--wall") || thread_cpu_secs().is_none() {
        Clock::Wall(Instant::now())
    } else {
        Clock::ThreadCpu
    };
    let data = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../shared/data/bandai-namco-1/data"
            ))
        });
    let cases: [(&str, Vec<TrainingClip>); 3] = [
        ("bench walks (normal, old)", walks(&data, "old", "elderish")),
        ("sad walks (normal, sad)", walks(&data, "sad", "sad")),
        ("demo walks (page)", demo_walks()),
    ];
    if args.iter().any(|a| a == "--calibrate-sizes") {
        calibrate_sizes(&cases[0].1, &clock);
        return;
    }
    if args.iter().any(|a| a == "--calibrate") {
        for (name, clips) in &cases {
            for preset in [Preset::Paper, Preset::Unified] {
                calibrate(name, clips, preset, &clock);
            }
        }
        return;
    }
    println!(
        "clock: {}",
        match clock {
            Clock::ThreadCpu => "thread CPU time",
            Clock::Wall(_) => "wall",
        }
    );
    println!("case | preset | total s | phase s | error at 10/25/50/75 % (s) | mean |error| % of total | estimate from");
    for (name, clips) in &cases {
        for preset in [Preset::Paper, Preset::Unified] {
            let reports = run(clips, preset, &clock);
            let total = reports.last().map_or(0.0, |r| r.end_secs);
            let phase_end = reports
                .iter()
                .find(|r| r.stage != LearnStage::PhaseMatching)
                .map_or(total, |r| r.start_secs);
            for (pairing, label) in [
                (Pairing::StepEnd, "step-end fraction"),
                (Pairing::ClockRead, "fraction at clock read"),
            ] {
                let errors: Vec<Option<f64>> = MARKS
                    .iter()
                    .map(|&p| error_at(&reports, p, pairing))
                    .collect();
                let shown: Vec<String> = errors
                    .iter()
                    .map(|e| e.map_or("-".into(), |e| format!("{e:+.2}")))
                    .collect();
                let known: Vec<f64> = errors.iter().flatten().map(|e| e.abs()).collect();
                let mean = known.iter().sum::<f64>() / known.len().max(1) as f64;
                println!(
                    "{name} | {} | {total:.2} | {phase_end:.2} ({:.0} %) | {} | {:.0} % | {label}",
                    preset.name(),
                    100.0 * phase_end / total.max(1e-9),
                    shown.join(" "),
                    100.0 * mean / total.max(1e-9)
                );
            }
            if trace {
                for r in &reports {
                    println!(
                        "  {:.3} {:.3} {:.4} {:?}",
                        r.start_secs, r.end_secs, r.fraction, r.stage
                    );
                }
            }
        }
    }
}

/// Trains to the end as the Worker does and returns every report.
fn run(clips: &[TrainingClip], preset: Preset, clock: &Clock) -> Vec<Report> {
    let mut learner = Learner::new(clips, LearnParams::preset(preset)).expect("the case trains");
    let started = clock.secs();
    let mut budget = 1;
    let mut reports = Vec::new();
    let mut fraction_before = learner.progress().fraction_done;
    loop {
        let start_secs = clock.secs() - started;
        let p = learner.step(budget).expect("the case trains");
        let end_secs = clock.secs() - started;
        budget = next_budget(budget, 1e3 * (end_secs - start_secs), TARGET_STEP_MS);
        reports.push(Report {
            start_secs,
            end_secs,
            fraction: p.fraction_done,
            fraction_before,
            stage: p.stage,
        });
        fraction_before = p.fraction_done;
        if p.stage == LearnStage::Done {
            return reports;
        }
    }
}

enum Clock {
    ThreadCpu,
    Wall(Instant),
}

impl Clock {
    fn secs(&self) -> f64 {
        match self {
            Clock::ThreadCpu => thread_cpu_secs().unwrap_or(f64::NAN),
            Clock::Wall(origin) => origin.elapsed().as_secs_f64(),
        }
    }
}

/// CPU time this thread has run (64-bit Linux; None elsewhere). schedstat's
/// figure moves only at scheduler ticks, too coarse for 30 ms steps.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn thread_cpu_secs() -> Option<f64> {
    #[repr(C)]
    struct Timespec {
        secs: i64,
        nanos: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, out: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { secs: 0, nanos: 0 };
    // SAFETY: clock_gettime writes one timespec (two 64-bit fields on
    // 64-bit Linux) to a valid pointer and reads nothing else.
    let ok = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    ok.then_some(t.secs as f64 + 1e-9 * t.nanos as f64)
}

#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn thread_cpu_secs() -> Option<f64> {
    None
}

/// One step per unit (`Learner::step` stops at the end of each content's
/// phase matching and each GP part): prints each unit's sizes and its
/// measured nanoseconds, tab-separated.
fn calibrate(name: &str, clips: &[TrainingClip], preset: Preset, clock: &Clock) {
    let mut learner = Learner::new(clips, LearnParams::preset(preset)).expect("the case trains");
    let plan = learner.work_plan().clone();
    let mut units = plan.phase.iter().chain(&plan.regression);
    let mut stage = LearnStage::PhaseMatching;
    while stage != LearnStage::Done {
        let start = clock.secs();
        let p = learner.step(usize::MAX).expect("the case trains");
        let measured_ns = 1e9 * (clock.secs() - start);
        // The step that ends phase matching only builds the GP trainers.
        let setup = stage == LearnStage::PhaseMatching && p.stage != stage;
        stage = p.stage;
        let unit = if setup { None } else { units.next() };
        println!(
            "{name}\t{}\t{measured_ns:.0}\t{}",
            preset.name(),
            sizes(unit)
        );
    }
}

/// A unit's kind and sizes, tab-separated (`setup` for none).
fn sizes(unit: Option<&WorkUnit>) -> String {
    match unit {
        None => "setup".to_string(),
        Some(WorkUnit::Mgpm { rows, dims, cycles }) => format!("mgpm\t{rows}\t{dims}\t{cycles}"),
        Some(WorkUnit::Dtw {
            frames,
            frames_squared,
            cycle_frames,
            dims,
        }) => format!("dtw\t{frames}\t{frames_squared}\t{cycle_frames}\t{dims}"),
        Some(WorkUnit::Gp {
            rows,
            kernel_inputs,
            targets_per_run,
            runs,
            cycles,
        }) => format!("gp\t{rows}\t{kernel_inputs}\t{targets_per_run}\t{runs}\t{cycles}"),
    }
}

/// Phase matching of `clips` at several MGPM row caps, then synthetic GPs
/// at several sizes, every cycle run; one line per run as `calibrate`.
fn calibrate_sizes(clips: &[TrainingClip], clock: &Clock) {
    for max_frames in [60, 100, 150, 200, 260] {
        let mut params = LearnParams::preset(Preset::Paper);
        params.mgpm.max_frames = max_frames;
        params.mgpm.stage1_cycles = 10;
        params.mgpm.cycles = 30;
        params.mgpm.tol_x = 0.0;
        params.mgpm.tol_f = 0.0;
        let mut learner = Learner::new(clips, params).expect("the walks train");
        let Some(WorkUnit::Mgpm { rows, dims, cycles }) =
            learner.work_plan().phase.first().copied()
        else {
            panic!("the paper preset fits an MGPM")
        };
        let start = clock.secs();
        learner.step(usize::MAX).expect("the walks train");
        let measured_ns = 1e9 * (clock.secs() - start);
        println!("sizes\tmgpm\t{measured_ns:.0}\tmgpm\t{rows}\t{dims}\t{cycles}");
    }
    for (widths, inputs) in [(Widths::Tied, 63), (Widths::Ard, 63), (Widths::Ard, 20)] {
        for rows in [32, 64, 128, 200] {
            let (runs, cycles) = (8, 20);
            let mut rng = stylefilter::motion::rng::SplitMix64::new(12345);
            let mut uniform = move || rng.uniform();
            let x = DMatrix::from_fn(rows, inputs, |_, _| uniform());
            let t = DMatrix::from_fn(rows, runs, |r, c| {
                (x.row(r).sum() * (1.0 + c as f64 * 0.1)).sin() + 0.05 * uniform()
            });
            let config = MultiGpConfig {
                widths,
                coupling: OutputCoupling::Independent,
                prior: Prior::None,
                scg: ScgOptions {
                    tol_x: 0.0,
                    tol_f: 0.0,
                    max_cycles: cycles,
                    rel_tol_f: 0.0,
                },
                init: None,
            };
            let mut trainer = MultiGpTrainer::new(x, t, config).expect("a valid GP");
            let start = clock.secs();
            while !trainer.step(usize::MAX).finished {}
            let measured_ns = 1e9 * (clock.secs() - start);
            let w = if widths == Widths::Tied { 1 } else { inputs };
            println!("sizes\tgp\t{measured_ns:.0}\tgp\t{rows}\t{w}\t1\t{runs}\t{cycles}");
        }
    }
}

/// Which fraction the estimate pairs with the elapsed time read before a
/// step: the step's own (before `ProgressPayload::estimated_from`) or the
/// one reached when the clock was read (the Session now).
#[derive(Clone, Copy)]
enum Pairing {
    StepEnd,
    ClockRead,
}

/// The estimate shown at `mark · T` minus the time really left then.
fn error_at(reports: &[Report], mark: f64, pairing: Pairing) -> Option<f64> {
    let total = reports.last()?.end_secs;
    let at = mark * total;
    let shown = reports.iter().rev().find(|r| r.end_secs <= at)?;
    let fraction = match pairing {
        Pairing::StepEnd => shown.fraction,
        Pairing::ClockRead => shown.fraction_before,
    };
    let estimate = estimate_remaining_secs(fraction, shown.start_secs)?;
    Some(estimate - (total - at))
}

fn walks(data: &Path, style: &str, attribute: &str) -> Vec<TrainingClip> {
    let names = [
        ("normal_001", Role::Neutral),
        ("normal_002", Role::Neutral),
        (&format!("{style}_001")[..], styled(attribute)),
        (&format!("{style}_002")[..], styled(attribute)),
    ];
    names
        .into_iter()
        .map(|(take, role)| {
            let file = format!("dataset-1_walk_{take}.bvh");
            let bytes = std::fs::read(data.join(&file)).unwrap_or_else(|e| panic!("{file}: {e}"));
            let clip = stylefilter::motion::bvh::parse_bytes(&file, &bytes)
                .unwrap_or_else(|e| panic!("{e}"))
                .clip;
            TrainingClip {
                clip,
                content: "walk".into(),
                role,
            }
        })
        .collect()
}

/// What the page trains on load (www/app/app.js `DEMO_CLIPS`, 3 cycles).
fn demo_walks() -> Vec<TrainingClip> {
    [
        (DemoStyle::Neutral, Role::Neutral),
        (DemoStyle::Old, styled("elderish")),
    ]
    .into_iter()
    .map(|(style, role)| TrainingClip {
        clip: demo_clip(DemoContent::Walk, style, 3),
        content: "walk".into(),
        role,
    })
    .collect()
}

fn styled(attribute: &str) -> Role {
    Role::Styled {
        attribute: attribute.into(),
    }
}
