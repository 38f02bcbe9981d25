//! The cost model's structure: shares, growth with size, monotone
//! fractions, and the planned GP sizes against a trained filter.

use super::*;
use crate::app::demo::{demo_clip, DemoContent, DemoStyle};
use crate::filter::roles::Role;
use crate::filter::{Preset, TrainingClip};

/// The demo walks the page trains on load, `cycles` cycles each.
fn demo_walks(cycles: usize) -> Vec<TrainingClip> {
    [
        (DemoStyle::Neutral, Role::Neutral),
        (
            DemoStyle::Old,
            Role::Styled {
                attribute: "old".into(),
            },
        ),
    ]
    .into_iter()
    .map(|(style, role)| TrainingClip {
        clip: demo_clip(DemoContent::Walk, style, cycles),
        content: "walk".into(),
        role,
    })
    .collect()
}

fn plan(cycles: usize, params: LearnParams) -> WorkPlan {
    Learner::new(&demo_walks(cycles), params)
        .expect("the demo walks train")
        .work_plan()
        .clone()
}

fn shares(plan: &WorkPlan) -> Vec<f64> {
    let total = plan.total_ns();
    plan.phase
        .iter()
        .chain(&plan.regression)
        .map(|u| u.cost_ns() / total)
        .collect()
}

#[test]
fn shares_are_positive_and_sum_to_one_for_every_preset() {
    for preset in Preset::ALL {
        let plan = plan(3, LearnParams::preset(preset));
        let shares = shares(&plan);
        assert!(shares.iter().all(|s| *s > 0.0), "{preset:?}: {shares:?}");
        let sum: f64 = shares.iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "{preset:?}: {sum}");
        let phase: f64 = shares[..plan.phase.len()].iter().sum();
        assert!((plan.phase_share() - phase).abs() < 1e-12);
    }
}

#[test]
fn the_larger_problem_gets_the_larger_share() {
    let params = LearnParams::preset(Preset::Paper);
    let base = plan(3, params.clone());
    // Twice the GP cycles: the regression's share grows.
    let more_gp = plan(
        3,
        LearnParams {
            gp_cycles: 2 * params.gp_cycles,
            ..params.clone()
        },
    );
    assert!(more_gp.phase_share() < base.phase_share());
    // A longer MGPM fit: phase matching's share grows.
    let mut longer = params.clone();
    longer.mgpm.cycles *= 2;
    assert!(plan(3, longer).phase_share() > base.phase_share());
    // Cubic in the rows: twice the MGPM rows cost well over twice.
    let rows = |u: &WorkUnit| match u {
        WorkUnit::Mgpm { rows, .. } => *rows,
        other => panic!("not an MGPM unit: {other:?}"),
    };
    let mut wide = params;
    wide.mgpm.max_frames = 0;
    let (short, long) = (plan(2, wide.clone()), plan(4, wide));
    assert!(rows(&long.phase[0]) >= 2 * rows(&short.phase[0]) - 1);
    assert!(long.phase[0].cost_ns() > 4.0 * short.phase[0].cost_ns());
    // DTW is cheap next to an MGPM fit of the same clips.
    let dtw = plan(3, LearnParams::preset(Preset::Unified));
    assert!(dtw.phase_share() < base.phase_share());
}

#[test]
fn fractions_rise_through_every_unit_to_one() {
    let plan = plan(3, LearnParams::preset(Preset::Unified));
    let mut points = Vec::new();
    for g in 0..=plan.phase.len() {
        for w in [0.0, 0.5, 1.0] {
            points.push(plan.phase_fraction(g, w));
        }
    }
    for p in 0..=plan.regression.len() {
        for w in [0.0, 0.5, 1.0] {
            points.push(plan.regression_fraction(p, w));
        }
    }
    assert_eq!(points[0], 0.0);
    assert!(points.windows(2).all(|w| w[0] <= w[1]), "{points:?}");
    assert!((points.last().unwrap() - 1.0).abs() < 1e-12);
    assert!((plan.regression_fraction(0, 0.0) - plan.phase_share()).abs() < 1e-12);
}

/// The plan sizes the GP as `start_regression` builds it: the same
/// parts, and the rows of the mean motions (exact with DTW; within a
/// few rows with the MGPM, whose fitted cycle moves from its start).
#[test]
fn planned_gp_sizes_match_the_trained_filter() {
    let mut quick = LearnParams::preset(Preset::Paper);
    quick.gp_cycles = 2;
    quick.mgpm.stage1_cycles = 5;
    quick.mgpm.cycles = 10;
    let mut unified = LearnParams::preset(Preset::Unified);
    unified.gp_cycles = 2;
    for (params, slack) in [(unified, 0), (quick, 3)] {
        let mut learner = Learner::new(&demo_walks(3), params).unwrap();
        let plan = learner.work_plan().clone();
        learner.run().unwrap();
        let filter = learner.finish().unwrap();
        assert_eq!(filter.model.parts.len(), plan.regression.len());
        for (part, unit) in filter.model.parts.iter().zip(&plan.regression) {
            let WorkUnit::Gp { rows, runs, .. } = *unit else {
                panic!("not a GP unit: {unit:?}")
            };
            let trained = part.gp.x_train().nrows();
            assert!(trained.abs_diff(rows) <= slack, "{trained} vs {rows}");
            assert_eq!(runs, part.output_dims.len());
        }
    }
}
