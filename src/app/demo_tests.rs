use super::*;

fn all_clips() -> Vec<Clip> {
    DEMO_CATALOG
        .into_iter()
        .map(|(c, s)| demo_clip(c, s, 2))
        .collect()
}

#[test]
fn demo_skeleton_has_bvh_like_channels_root_six_then_zxy() {
    let skeleton = demo_skeleton();
    assert_eq!(skeleton.joints.len(), 21);
    assert_eq!(skeleton.roots().count(), 1);
    assert_eq!(skeleton.joints[0].channels, ROOT.to_vec());
    for joint in &skeleton.joints[1..] {
        assert_eq!(joint.channels, ROT.to_vec(), "{}", joint.name);
    }
    assert_eq!(skeleton.channel_count(), 6 + 20 * 3);
    for (i, joint) in skeleton.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            assert!(p < i, "{} precedes its parent", joint.name);
        }
    }
    let expected_first: Vec<usize> = (0..21)
        .map(|i| if i == 0 { 0 } else { 3 + 3 * i })
        .collect();
    let first: Vec<usize> = skeleton.joints.iter().map(|j| j.first_channel).collect();
    assert_eq!(first, expected_first);
}

#[test]
fn demo_clips_are_well_formed_and_finite() {
    for clip in all_clips() {
        let n = find_demo(&clip.name)
            .map(|(c, s)| frames_per_cycle(c, s))
            .unwrap();
        assert_eq!(clip.frame_count(), 2 * n, "{}", clip.name);
        assert_eq!(clip.values.len(), clip.frame_count() * clip.channel_count());
        assert!(clip.values.iter().all(|v| v.is_finite()), "{}", clip.name);
        assert_eq!(clip.frame_time_secs, 1.0 / DEMO_FPS);
        // Radians: no joint turns more than a full circle.
        assert!(clip.values.iter().enumerate().all(|(i, v)| {
            let ch = i % clip.channel_count();
            ch < 3 || v.abs() < TAU
        }));
    }
}

#[test]
fn demo_clips_repeat_after_one_cycle_except_forward_travel() {
    for (content, style) in DEMO_CATALOG {
        let clip = demo_clip(content, style, 2);
        let n = frames_per_cycle(content, style);
        let first = clip.frame(0);
        let again = clip.frame(n);
        for (i, (a, b)) in first.iter().zip(again).enumerate() {
            if i != 2 {
                assert!(
                    (a - b).abs() < 1e-12,
                    "{} channel {i}: {a} vs {b}",
                    clip.name
                );
            }
        }
        let travel_cm = again[2] - first[2];
        match content {
            DemoContent::Wave => assert_eq!(travel_cm, 0.0),
            _ => assert!(travel_cm > 30.0, "{} travels {travel_cm} cm", clip.name),
        }
    }
}

#[test]
fn demo_forward_travel_is_smooth_across_the_cycle_seam() {
    // The root speeds up and slows with the stance sweep, but neighbouring
    // steps (the seam's included) differ by under 30% of the mean step, or
    // the walker would visibly jump when the cycle wraps.
    let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    let z: Vec<f64> = (0..clip.frame_count()).map(|f| clip.frame(f)[2]).collect();
    let steps: Vec<f64> = z.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    assert!(steps.iter().all(|&s| s > 0.0));
    for (i, w) in steps.windows(2).enumerate() {
        assert!(
            (w[1] - w[0]).abs() < 0.3 * mean,
            "step {i}: {} then {}",
            w[0],
            w[1]
        );
    }
}

#[test]
fn demo_styles_differ_as_their_names_say() {
    let neutral = gait(DemoContent::Walk, DemoStyle::Neutral);
    let old = gait(DemoContent::Walk, DemoStyle::Old);
    let sad = gait(DemoContent::Walk, DemoStyle::Sad);
    let happy = gait(DemoContent::Walk, DemoStyle::Happy);
    assert!(
        old.cycle_secs > neutral.cycle_secs && old.hip_amplitude_rad < neutral.hip_amplitude_rad
    );
    assert!(old.stoop_rad > neutral.stoop_rad);
    assert!(sad.head_down_rad > neutral.head_down_rad && sad.cycle_secs > neutral.cycle_secs);
    assert!(happy.arm_swing_rad > neutral.arm_swing_rad && happy.cycle_secs < neutral.cycle_secs);
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
    let slow = demo_clip(DemoContent::Walk, DemoStyle::Old, 1);
    let speed = |c: &Clip| (c.frame(c.frame_count() - 1)[2] - c.frame(0)[2]) / c.duration_secs();
    assert!(
        speed(&slow) < 0.7 * speed(&walk),
        "{} vs {}",
        speed(&slow),
        speed(&walk)
    );
}

#[test]
fn demo_walk_speed_is_human() {
    let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
    let n = clip.frame_count();
    let speed_cm_per_s =
        (clip.frame(n - 1)[2] - clip.frame(0)[2]) / ((n - 1) as f64 * clip.frame_time_secs);
    assert!(
        (90.0..160.0).contains(&speed_cm_per_s),
        "{speed_cm_per_s} cm/s"
    );
}

#[test]
fn find_demo_round_trips_every_catalog_name() {
    for (c, s) in DEMO_CATALOG {
        assert_eq!(find_demo(&demo_name(c, s)), Some((c, s)));
    }
    assert_eq!(find_demo("demo_walk_angry"), None);
}

/// Lowest toe height (the sole) and highest head end site per frame.
fn sole_and_head_heights(clip: &Clip) -> Vec<(f64, f64)> {
    let sk = &clip.skeleton;
    let toes = [sk.find("LeftToe").unwrap(), sk.find("RightToe").unwrap()];
    let head = sk.find("Head").unwrap();
    (0..clip.frame_count())
        .map(|f| {
            let pose = crate::motion::kinematics::pose_at(clip, f);
            let sole = toes
                .iter()
                .map(|&t| pose.world_from_joint[t].translation.vector.y)
                .fold(f64::INFINITY, f64::min);
            (sole, pose.end_site_positions[head].unwrap().y)
        })
        .collect()
}

#[test]
fn demo_feet_touch_the_ground_every_frame() {
    // By construction the stance sole is at y = 0 and the swing sole above
    // it; 1e-9 cm covers rounding.
    for clip in all_clips() {
        for (frame, (sole, _)) in sole_and_head_heights(&clip).into_iter().enumerate() {
            assert!(
                sole.abs() < 1e-9,
                "{} frame {frame}: sole at {sole} cm",
                clip.name
            );
        }
    }
}

#[test]
fn demo_stance_toe_stays_planted() {
    // The root travel is derived from the planted toe, so it stays put to
    // rounding (1e-9 cm) for the whole stance.
    let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
    let toe = clip.skeleton.find("LeftToe").unwrap();
    let mut planted_z = Vec::new();
    for f in 0..clip.frame_count() {
        let pose = crate::motion::kinematics::pose_at(&clip, f);
        let p = pose.world_from_joint[toe].translation.vector;
        if p.y.abs() < 1e-9 {
            planted_z.push(p.z);
        }
    }
    assert!(planted_z.len() > clip.frame_count() / 4);
    let drift = planted_z.iter().cloned().fold(f64::MIN, f64::max)
        - planted_z.iter().cloned().fold(f64::MAX, f64::min);
    assert!(drift < 1e-9, "stance toe drifts {drift} cm");
}

#[test]
fn demo_old_and_sad_carry_the_head_lower_than_neutral() {
    let mean_head = |s: DemoStyle| {
        let h = sole_and_head_heights(&demo_clip(DemoContent::Walk, s, 1));
        h.iter().map(|(_, head)| head).sum::<f64>() / h.len() as f64
    };
    let neutral = mean_head(DemoStyle::Neutral);
    assert!((150.0..190.0).contains(&neutral), "head at {neutral} cm");
    assert!(mean_head(DemoStyle::Old) < neutral - 3.0);
    assert!(mean_head(DemoStyle::Sad) < neutral - 1.0);
}

#[test]
fn demo_wave_raises_the_right_hand_above_the_head() {
    let clip = demo_clip(DemoContent::Wave, DemoStyle::Neutral, 1);
    let sk = &clip.skeleton;
    let (hand, head) = (sk.find("RightHand").unwrap(), sk.find("Head").unwrap());
    for f in 0..clip.frame_count() {
        let pose = crate::motion::kinematics::pose_at(&clip, f);
        let hand_y = pose.end_site_positions[hand].unwrap().y;
        let head_y = pose.world_from_joint[head].translation.vector.y;
        assert!(hand_y > head_y, "frame {f}: hand {hand_y} head {head_y}");
    }
}
