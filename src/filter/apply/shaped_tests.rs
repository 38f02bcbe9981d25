//! The shaping controls against the plain filter: strengths 1 give
//! today's output to the bit, a masked part is the input to the bit, kept
//! contacts put the feet where the input's were.

use super::super::{Applied, ApplyOptions, FilterPredictor, SpeedMode};
use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
use crate::features::{FeatureError, InversePlan};
use crate::filter::shaping::{joint_regions, BodyRegion, ContactMode, PartStrengths, Shaping};
use crate::filter::{LearnParams, Preset, Strengths, StyleFilter};
use crate::motion::kinematics::clip_joint_positions;
use crate::motion::rotation::exp_from_parts;
use crate::motion::trig::{atan2_slice, sin_cos_slice};
use crate::motion::Clip;
use nalgebra::Vector3;

/// `Applied::output_values_into` as it was before the shaping controls
/// (issue 19), verbatim but for its name: the reference "today's output"
/// means.
fn values_before_shaping(
    applied: &Applied,
    alpha: f64,
    values: &mut Vec<f64>,
) -> Result<(), FeatureError> {
    const CHUNK_FRAMES: usize = 32;
    let plan: &InversePlan = &applied.plan;
    let width = plan.width();
    values.clear();
    values.extend_from_slice(plan.base());
    let filter_dim = 3 * applied.slots.len();
    if filter_dim == 0 || width == 0 {
        return Ok(());
    }
    let n = applied.slots.len();
    let chunk = CHUNK_FRAMES.min(plan.frame_count()).max(1);
    let mut vs = vec![Vector3::zeros(); chunk * n];
    let (mut norms, mut halves) = (vec![0.0; chunk * n], vec![0.0; chunk * n]);
    let (mut sines, mut cosines) = (vec![0.0; chunk * n], vec![0.0; chunk * n]);
    let mut ys = vec![0.0; 3 * chunk * n];
    let (mut xs, mut angles) = (ys.clone(), ys.clone());
    let mut closed = vec![false; chunk * n];
    let rows = values
        .chunks_mut(chunk * width)
        .zip(applied.inputs.chunks(chunk * filter_dim))
        .zip(applied.deltas.chunks(chunk * filter_dim));
    for (c, ((rows, q_in), delta)) in rows.enumerate() {
        let first = c * chunk;
        let m = rows.len() / width * n;
        for (k, ((v, norm), half)) in vs[..m]
            .iter_mut()
            .zip(&mut norms)
            .zip(&mut halves)
            .enumerate()
        {
            let d = 3 * k;
            *v = Vector3::new(
                q_in[d] + alpha * delta[d],
                q_in[d + 1] + alpha * delta[d + 1],
                q_in[d + 2] + alpha * delta[d + 2],
            );
            *norm = v.norm();
            *half = 0.5 * *norm;
        }
        sin_cos_slice(&halves[..m], &mut sines, &mut cosines);
        for (f, row) in rows.chunks_exact_mut(width).enumerate() {
            for (s, slot) in applied.slots.iter().enumerate() {
                let k = f * n + s;
                let q = exp_from_parts(&vs[k], norms[k], sines[k], cosines[k]);
                let q = match &slot.reference {
                    Some(r) => r * q,
                    None => q,
                };
                let rotation = plan.slot_rotation(first + f, slot.clip_slot, &q);
                let at = 3 * k..3 * k + 3;
                closed[k] = plan.euler_inputs(
                    slot.clip_slot,
                    &rotation,
                    &mut ys[at.clone()],
                    &mut xs[at],
                    row,
                );
            }
        }
        atan2_slice(&ys[..3 * m], &xs[..3 * m], &mut angles);
        for (f, row) in rows.chunks_exact_mut(width).enumerate() {
            for (s, slot) in applied.slots.iter().enumerate() {
                let k = f * n + s;
                if closed[k] {
                    plan.write_angles(slot.clip_slot, &angles[3 * k..3 * k + 3], row);
                }
            }
        }
    }
    Ok(())
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

fn filters() -> Vec<StyleFilter> {
    // Absolute and relative charts, the carry model and the GPs.
    Preset::ALL
        .iter()
        .map(|&p| demo_walk_filter("elderish", LearnParams::preset(p)))
        .collect()
}

fn options(alpha: f64, shaping: Shaping) -> ApplyOptions {
    ApplyOptions {
        alpha,
        speed: SpeedMode::Keep,
        shaping,
    }
}

fn output(applied: &Applied, alpha: f64, shaping: Shaping) -> Vec<f64> {
    let mut values = Vec::new();
    applied
        .output_into(&options(alpha, shaping), &mut values)
        .unwrap();
    values
}

#[test]
fn strengths_of_one_give_todays_output_bit_for_bit() {
    let run = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
    for filter in filters() {
        let applied = FilterPredictor::new(&filter)
            .unwrap()
            .prepare(&run)
            .unwrap();
        let mut today = Vec::new();
        for alpha in [0.0, 0.5, 1.0, 2.0, -1.0] {
            values_before_shaping(&applied, alpha, &mut today).unwrap();
            let plain = output(&applied, alpha, Shaping::default());
            assert!(bits(&plain) == bits(&today), "α {alpha}: plain output");
            let explicit = Shaping {
                strengths: Strengths {
                    posture: 1.0,
                    dynamics: 1.0,
                },
                parts: PartStrengths::default(),
                contacts: ContactMode::Off,
            };
            assert!(bits(&output(&applied, alpha, explicit)) == bits(&today));
        }
        // The test compares outputs that move with α.
        values_before_shaping(&applied, 1.0, &mut today).unwrap();
        assert!(bits(&output(&applied, 0.0, Shaping::default())) != bits(&today));
    }
}

#[test]
fn posture_and_dynamics_add_up_to_the_delta() {
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Unified));
    let applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&walk)
        .unwrap();
    let dim = applied.posture_deltas().len();
    let frames = applied.frame_count();
    assert_eq!(applied.deltas().len(), frames * dim);
    let posture = Strengths {
        posture: 1.0,
        dynamics: 0.0,
    };
    let dynamics = Strengths {
        posture: 0.0,
        dynamics: 1.0,
    };
    let mut dynamics_sum = vec![0.0; dim];
    let mut moves = 0.0f64;
    for (f, row) in applied.deltas().chunks_exact(dim).enumerate() {
        for (k, (&d, &m)) in row.iter().zip(applied.posture_deltas()).enumerate() {
            let (p, r) = (posture.shaped(d, m), dynamics.shaped(d, m));
            // The posture part is the clip's mean, the same every frame.
            assert_eq!(p, m, "frame {f} dim {k}");
            assert!((p + r - d).abs() <= 4.0 * f64::EPSILON * d.abs().max(m.abs()));
            assert_eq!(Strengths::default().shaped(d, m).to_bits(), d.to_bits());
            dynamics_sum[k] += r;
            moves = moves.max(r.abs());
        }
    }
    assert!(moves > 1e-3, "the filter's delta changes over the walk");
    for s in dynamics_sum {
        assert!(
            s.abs() < 1e-9 * frames as f64,
            "the dynamics part has mean 0: {s}"
        );
    }
    // Posture alone and dynamics alone are different outputs, both away
    // from the full one.
    let only = |strengths| {
        output(
            &applied,
            1.0,
            Shaping {
                strengths,
                ..Shaping::default()
            },
        )
    };
    let (full, p, d) = (
        output(&applied, 1.0, Shaping::default()),
        only(posture),
        only(dynamics),
    );
    assert!(full != p && full != d && p != d);
}

#[test]
fn a_masked_part_keeps_the_input_bit_for_bit() {
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    let width = walk.channel_count();
    let regions = joint_regions(&walk.skeleton);
    for filter in filters() {
        let applied = FilterPredictor::new(&filter)
            .unwrap()
            .prepare(&walk)
            .unwrap();
        let full = output(&applied, 1.5, Shaping::default());
        for region in BodyRegion::ALL {
            let mut parts = PartStrengths::default();
            parts.set(region, 0.0);
            let shaping = Shaping {
                parts,
                ..Shaping::default()
            };
            let masked = output(&applied, 1.5, shaping);
            // And with contacts kept: a masked leg is still the input's.
            let kept = output(
                &applied,
                1.5,
                Shaping {
                    contacts: ContactMode::Keep,
                    ..shaping
                },
            );
            let mut changed_elsewhere = false;
            for (j, joint) in walk.skeleton.joints.iter().enumerate() {
                let channels = joint.first_channel..joint.first_channel + joint.channels.len();
                for f in 0..walk.frame_count() {
                    let at = |v: &[f64], c: usize| v[f * width + c].to_bits();
                    for c in channels.clone() {
                        if regions[j] == region {
                            assert_eq!(at(&masked, c), at(&walk.values, c), "{}", joint.name);
                            if region == BodyRegion::Legs {
                                assert_eq!(at(&kept, c), at(&walk.values, c), "{}", joint.name);
                            }
                        } else {
                            // Other parts are the full filter's.
                            assert_eq!(at(&masked, c), at(&full, c), "{}", joint.name);
                            changed_elsewhere |= at(&masked, c) != at(&walk.values, c);
                        }
                    }
                }
            }
            assert!(changed_elsewhere, "{region:?}: the rest is filtered");
        }
    }
}

#[test]
fn part_strengths_scale_their_joints_only() {
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Carry));
    let applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&walk)
        .unwrap();
    // Doubling the left arm at α 1 is the left arm of α 2.
    let parts = PartStrengths {
        left_arm: 2.0,
        ..PartStrengths::default()
    };
    let doubled = output(
        &applied,
        1.0,
        Shaping {
            parts,
            ..Shaping::default()
        },
    );
    let at_two = output(&applied, 2.0, Shaping::default());
    let at_one = output(&applied, 1.0, Shaping::default());
    let regions = joint_regions(&walk.skeleton);
    let width = walk.channel_count();
    for (j, joint) in walk.skeleton.joints.iter().enumerate() {
        for f in 0..walk.frame_count() {
            for c in joint.first_channel..joint.first_channel + joint.channels.len() {
                let (got, two, one) = (
                    doubled[f * width + c],
                    at_two[f * width + c],
                    at_one[f * width + c],
                );
                let want = if regions[j] == BodyRegion::LeftArm {
                    two
                } else {
                    one
                };
                assert!((got - want).abs() < 1e-12, "{} {got} {want}", joint.name);
            }
        }
    }
    let e = applied
        .output_into(
            &options(
                1.0,
                Shaping {
                    parts: PartStrengths {
                        legs: 3.0,
                        ..PartStrengths::default()
                    },
                    ..Shaping::default()
                },
            ),
            &mut Vec::new(),
        )
        .unwrap_err();
    assert_eq!(e.code(), "filter.param", "{e}");
}

/// The demo walk filtered with contacts pinned to the input: on every
/// contact frame each foot joint is where the input's was; far from contacts the frames are
/// the plain output's.
#[test]
fn kept_contacts_put_the_feet_where_the_input_had_them() {
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 3);
    let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Carry));
    let applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&walk)
        .unwrap();
    let legs: Vec<_> = applied.foot_plan().legs().copied().collect();
    assert_eq!(legs.len(), 2, "both demo legs have contacts");
    let clip = |values: Vec<f64>| Clip {
        values,
        ..walk.clone()
    };
    let alpha = 2.0;
    let off = clip(output(&applied, alpha, Shaping::default()));
    let kept = clip(output(
        &applied,
        alpha,
        Shaping {
            contacts: ContactMode::Input,
            ..Shaping::default()
        },
    ));
    // `keep` places each contact where the filter puts the foot, moving as
    // the input's: it skates as the input does, where the plain output
    // skates more.
    let placed = clip(output(
        &applied,
        alpha,
        Shaping {
            contacts: ContactMode::Keep,
            ..Shaping::default()
        },
    ));
    let skate = crate::filter::contacts::foot_skate(&walk, &placed, &Vector3::y()).unwrap();
    let plain = crate::filter::contacts::foot_skate(&walk, &off, &Vector3::y()).unwrap();
    assert!(skate.input.contact_pairs > 0);
    // The demo's stance leg is straight: at α 2 the filtered hip often
    // sits further than the leg reaches, the foot straightens toward its
    // target and slides (here more than the plain output: 0.091 against
    // 0.076 cm/frame). On the dataset, where stance knees bend, `keep`
    // skates as the input does (the `foot_contacts` suite); here only
    // that it stays finite.
    assert!(skate.output.slide_per_frame.is_finite() && plain.output.slide_per_frame > 0.0);
    let (p_in, p_off, p_kept) = (
        clip_joint_positions(&walk),
        clip_joint_positions(&off),
        clip_joint_positions(&kept),
    );
    let joints = walk.skeleton.joints.len();
    let contacts = crate::filter::contacts::detect_contacts(&walk, &Vector3::y());
    let mut pinned = 0;
    let mut moved_off = 0.0f64;
    let mut reachable = 0;
    for foot in &contacts {
        let c = foot.chain;
        let reach = (p_in[c.knee] - p_in[c.hip]).norm() + (p_in[c.ankle] - p_in[c.knee]).norm();
        for (j, flags) in c.foot_joints().zip(&foot.joint_contacts) {
            for (f, _) in flags.iter().enumerate().filter(|(_, &c)| c) {
                let i = f * joints + j;
                // The demo's stance leg is straight: where the filtered
                // hip is further than the leg reaches, the foot may miss
                // by that much (straightened toward the target).
                let ankle_from_hip = p_in[f * joints + c.ankle] - p_kept[f * joints + c.hip];
                let excess = (ankle_from_hip.norm() - reach).max(0.0);
                reachable += usize::from(excess == 0.0);
                assert!(
                    (p_kept[i] - p_in[i]).norm() < 1e-6 + 2.0 * excess,
                    "frame {f} {}: {} cm off, {excess} cm out of reach",
                    walk.skeleton.joints[j].name,
                    (p_kept[i] - p_in[i]).norm()
                );
                moved_off = moved_off.max((p_off[i] - p_in[i]).norm());
                pinned += 1;
            }
        }
    }
    assert!(pinned > 20, "{pinned} contact frames");
    assert!(reachable > pinned / 4, "{reachable} of {pinned} reachable");
    assert!(
        moved_off > 0.5,
        "the plain filter moves the feet ({moved_off} cm)"
    );
    // Frames far from every contact of a leg keep that leg as filtered.
    let width = walk.channel_count();
    let mut untouched = 0;
    for foot in &contacts {
        let near = |f: usize| {
            (f.saturating_sub(6)..(f + 7).min(walk.frame_count())).any(|g| foot.foot_in_contact(g))
        };
        for f in (0..walk.frame_count()).filter(|&f| !near(f)) {
            for j in [foot.chain.hip, foot.chain.knee, foot.chain.ankle] {
                let joint = &walk.skeleton.joints[j];
                for c in joint.first_channel..joint.first_channel + joint.channels.len() {
                    assert_eq!(kept.values[f * width + c], off.values[f * width + c]);
                }
            }
            untouched += 1;
        }
    }
    assert!(
        untouched > 0,
        "the walk has swing frames away from contacts"
    );
}
