//! The project's own demo motions: a procedural humanoid and its gaits.
//!
//! The app needs a motion to show before the user loads any file, and tests
//! need clips whose properties are known by construction. Everything here is
//! a closed-form function of the frame index, so a clip is deterministic and
//! exactly periodic: frame `k + frames_per_cycle` equals frame `k` except the
//! root's forward position.
//!
//! Units and frames follow BVH: centimetres, Y up, the walker faces +Z, +X is
//! its left. Every joint but the root has `Zrotation Xrotation Yrotation`
//! (so `parent_from_joint = Rz Rx Ry`); the root adds the three positions.
//!
//! Legs use compass-gait geometry. With thigh flexion `h` (forward positive)
//! and knee flexion `k`, the ankle hangs `L1 cos h + L2 cos(h - k)` below the
//! hip, and the ankle counter-rotates by `h - k` so the foot stays flat. The
//! root height puts the stance foot's sole exactly on the ground and the
//! root travel keeps that toe planted (see [`root_travel_cm`]); the swing
//! knee bends enough that the other foot stays at or above the ground.

use crate::motion::math::Libm;
use crate::motion::skeleton::{Channel, Joint, Skeleton};
use crate::motion::Clip;
use std::f64::consts::{PI, TAU};

/// Frames per second of every demo clip (the Bandai-Namco data's rate).
pub const DEMO_FPS: f64 = 30.0;

const THIGH_CM: f64 = 42.0;
const SHIN_CM: f64 = 42.0;
/// Hip joints sit this far below the root.
const HIP_DROP_CM: f64 = 2.0;
/// Ankle to sole (the toe joint lies on the sole).
const ANKLE_HEIGHT_CM: f64 = 6.0;

/// What the demo character does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DemoContent {
    Walk,
    /// A jog: one foot always down (flight phases are not modelled).
    Run,
    /// Standing, waving the right hand.
    Wave,
}

/// How it does it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DemoStyle {
    Neutral,
    /// Shorter stride, stooped, slower, knees bent.
    Old,
    /// Bouncy, faster, high arm swing, chest up.
    Happy,
    /// Head down, slow, little arm swing.
    Sad,
}

/// Every demo clip the app offers, in menu order.
pub const DEMO_CATALOG: [(DemoContent, DemoStyle); 7] = [
    (DemoContent::Walk, DemoStyle::Neutral),
    (DemoContent::Walk, DemoStyle::Old),
    (DemoContent::Walk, DemoStyle::Happy),
    (DemoContent::Walk, DemoStyle::Sad),
    (DemoContent::Run, DemoStyle::Neutral),
    (DemoContent::Wave, DemoStyle::Neutral),
    (DemoContent::Wave, DemoStyle::Happy),
];

impl DemoContent {
    pub fn name(self) -> &'static str {
        match self {
            DemoContent::Walk => "walk",
            DemoContent::Run => "run",
            DemoContent::Wave => "wave",
        }
    }
}

impl DemoStyle {
    pub fn name(self) -> &'static str {
        match self {
            DemoStyle::Neutral => "neutral",
            DemoStyle::Old => "old",
            DemoStyle::Happy => "happy",
            DemoStyle::Sad => "sad",
        }
    }
}

/// The clip name the catalog uses, e.g. `demo_walk_old`.
pub fn demo_name(content: DemoContent, style: DemoStyle) -> String {
    format!("demo_{}_{}", content.name(), style.name())
}

/// Looks a catalog entry up by [`demo_name`].
pub fn find_demo(name: &str) -> Option<(DemoContent, DemoStyle)> {
    DEMO_CATALOG
        .into_iter()
        .find(|&(c, s)| demo_name(c, s) == name)
}

/// Shape of one gait, all angles in radians.
#[derive(Clone, Copy, Debug)]
struct Gait {
    cycle_secs: f64,
    hip_amplitude_rad: f64,
    /// Knee flexion kept through the whole cycle.
    knee_base_rad: f64,
    /// Extra knee flexion at mid-swing.
    knee_swing_rad: f64,
    arm_swing_rad: f64,
    elbow_base_rad: f64,
    /// Forward lean split over Spine and Chest.
    stoop_rad: f64,
    /// Head pitch, forward (down) positive.
    head_down_rad: f64,
    pelvis_twist_rad: f64,
}

fn gait(content: DemoContent, style: DemoStyle) -> Gait {
    let walk = Gait {
        cycle_secs: 1.1,
        hip_amplitude_rad: 0.40,
        knee_base_rad: 0.05,
        knee_swing_rad: 0.95,
        arm_swing_rad: 0.30,
        elbow_base_rad: 0.20,
        stoop_rad: 0.04,
        head_down_rad: 0.0,
        pelvis_twist_rad: 0.10,
    };
    let base = match content {
        DemoContent::Walk | DemoContent::Wave => walk,
        DemoContent::Run => Gait {
            cycle_secs: 0.72,
            hip_amplitude_rad: 0.55,
            knee_base_rad: 0.25,
            knee_swing_rad: 1.45,
            arm_swing_rad: 0.55,
            elbow_base_rad: 1.35,
            stoop_rad: 0.15,
            pelvis_twist_rad: 0.14,
            ..walk
        },
    };
    match style {
        DemoStyle::Neutral => base,
        DemoStyle::Old => Gait {
            cycle_secs: base.cycle_secs * 1.3,
            hip_amplitude_rad: base.hip_amplitude_rad * 0.6,
            knee_base_rad: base.knee_base_rad + 0.2,
            knee_swing_rad: base.knee_swing_rad * 0.6,
            arm_swing_rad: base.arm_swing_rad * 0.4,
            stoop_rad: base.stoop_rad + 0.35,
            head_down_rad: 0.0,
            ..base
        },
        DemoStyle::Happy => Gait {
            cycle_secs: base.cycle_secs * 0.85,
            hip_amplitude_rad: base.hip_amplitude_rad * 1.15,
            knee_swing_rad: base.knee_swing_rad * 1.25,
            arm_swing_rad: base.arm_swing_rad * 2.2,
            elbow_base_rad: base.elbow_base_rad + 0.4,
            stoop_rad: base.stoop_rad - 0.1,
            head_down_rad: -0.15,
            ..base
        },
        DemoStyle::Sad => Gait {
            cycle_secs: base.cycle_secs * 1.25,
            hip_amplitude_rad: base.hip_amplitude_rad * 0.75,
            arm_swing_rad: base.arm_swing_rad * 0.3,
            stoop_rad: base.stoop_rad + 0.15,
            head_down_rad: 0.5,
            ..base
        },
    }
}

const ROT: [Channel; 3] = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
const ROOT: [Channel; 6] = [
    Channel::Xposition,
    Channel::Yposition,
    Channel::Zposition,
    Channel::Zrotation,
    Channel::Xrotation,
    Channel::Yrotation,
];

/// Joint name, parent name, offset (cm), end site.
type JointSpec = (
    &'static str,
    Option<&'static str>,
    [f64; 3],
    Option<[f64; 3]>,
);

const JOINTS: [JointSpec; 21] = [
    ("Hips", None, [0.0, 0.0, 0.0], None),
    ("Spine", Some("Hips"), [0.0, 10.0, 0.0], None),
    ("Chest", Some("Spine"), [0.0, 15.0, 0.0], None),
    ("Neck", Some("Chest"), [0.0, 20.0, 0.0], None),
    (
        "Head",
        Some("Neck"),
        [0.0, 9.0, 1.0],
        Some([0.0, 18.0, 0.0]),
    ),
    ("LeftShoulder", Some("Chest"), [4.0, 16.0, 0.0], None),
    ("LeftUpperArm", Some("LeftShoulder"), [13.0, 0.0, 0.0], None),
    ("LeftForearm", Some("LeftUpperArm"), [0.0, -28.0, 0.0], None),
    (
        "LeftHand",
        Some("LeftForearm"),
        [0.0, -25.0, 0.0],
        Some([0.0, -16.0, 0.0]),
    ),
    ("RightShoulder", Some("Chest"), [-4.0, 16.0, 0.0], None),
    (
        "RightUpperArm",
        Some("RightShoulder"),
        [-13.0, 0.0, 0.0],
        None,
    ),
    (
        "RightForearm",
        Some("RightUpperArm"),
        [0.0, -28.0, 0.0],
        None,
    ),
    (
        "RightHand",
        Some("RightForearm"),
        [0.0, -25.0, 0.0],
        Some([0.0, -16.0, 0.0]),
    ),
    ("LeftUpLeg", Some("Hips"), [9.0, -HIP_DROP_CM, 0.0], None),
    ("LeftLeg", Some("LeftUpLeg"), [0.0, -THIGH_CM, 0.0], None),
    ("LeftFoot", Some("LeftLeg"), [0.0, -SHIN_CM, 0.0], None),
    (
        "LeftToe",
        Some("LeftFoot"),
        [0.0, -ANKLE_HEIGHT_CM, 13.0],
        Some([0.0, 0.0, 5.0]),
    ),
    ("RightUpLeg", Some("Hips"), [-9.0, -HIP_DROP_CM, 0.0], None),
    ("RightLeg", Some("RightUpLeg"), [0.0, -THIGH_CM, 0.0], None),
    ("RightFoot", Some("RightLeg"), [0.0, -SHIN_CM, 0.0], None),
    (
        "RightToe",
        Some("RightFoot"),
        [0.0, -ANKLE_HEIGHT_CM, 13.0],
        Some([0.0, 0.0, 5.0]),
    ),
];

/// The demo humanoid: 21 joints, root 6 channels, the rest 3 (ZXY).
pub fn demo_skeleton() -> Skeleton {
    let mut joints: Vec<Joint> = Vec::with_capacity(JOINTS.len());
    let mut first_channel = 0;
    for (name, parent, offset, end_site) in JOINTS {
        let channels = if parent.is_none() {
            ROOT.to_vec()
        } else {
            ROT.to_vec()
        };
        let parent = parent.map(|p| {
            joints
                .iter()
                .position(|j| j.name == p)
                .expect("JOINTS lists parents before children")
        });
        let width = channels.len();
        joints.push(Joint {
            name: name.to_string(),
            parent,
            offset,
            channels,
            first_channel,
            end_site,
        });
        first_channel += width;
    }
    Skeleton { joints }
}

/// Whole frames in one cycle; the clip's true cycle is this over [`DEMO_FPS`].
pub fn frames_per_cycle(content: DemoContent, style: DemoStyle) -> usize {
    (gait(content, style).cycle_secs * DEMO_FPS)
        .round()
        .max(2.0) as usize
}

/// A demo clip of `cycles` whole cycles (at least one).
pub fn demo_clip(content: DemoContent, style: DemoStyle, cycles: usize) -> Clip {
    let skeleton = demo_skeleton();
    let g = gait(content, style);
    let n = frames_per_cycle(content, style);
    let cycle_secs = n as f64 / DEMO_FPS;
    let width = skeleton.channel_count();
    let frames = n * cycles.max(1);
    let mut values = vec![0.0; frames * width];
    for (frame, row) in values.chunks_exact_mut(width).enumerate() {
        let phase_rad = TAU * (frame % n) as f64 / n as f64;
        let cycles_done = (frame / n) as f64;
        let pose = match content {
            DemoContent::Walk | DemoContent::Run => walk_pose(&g, phase_rad, cycle_secs),
            DemoContent::Wave => wave_pose(&g, style, phase_rad),
        };
        let advance_cm = pose.speed_cm_per_s * cycle_secs;
        for (name, angles) in pose.rotations {
            let joint = &skeleton.joints[skeleton.find(name).expect("pose names demo joints")];
            let base = joint.first_channel + joint.channels.len() - 3;
            row[base..base + 3].copy_from_slice(&angles);
        }
        row[0] = 0.0;
        row[1] = pose.root_height_cm;
        row[2] = pose.root_forward_cm + advance_cm * cycles_done;
    }
    Clip {
        name: demo_name(content, style),
        skeleton,
        frame_time_secs: 1.0 / DEMO_FPS,
        values,
    }
}

/// One frame: the ZXY rotation triples of the joints that move.
struct FramePose {
    root_height_cm: f64,
    /// Forward position within the current cycle.
    root_forward_cm: f64,
    speed_cm_per_s: f64,
    rotations: Vec<(&'static str, [f64; 3])>,
}

/// `[z, x, y]` in channel order.
fn zxy(z: f64, x: f64, y: f64) -> [f64; 3] {
    [z, x, y]
}

/// Thigh and knee flexion of a leg at `phase_rad`; swing is `cos(phase) > 0`.
///
/// In late swing the thigh is forward (`h > 0`), and the swing ankle hangs
/// no lower than the stance ankle (`h' = -h`, knee `base`) only while
/// `k >= 2h + base`; the second term of the max keeps that, with a clearance
/// that vanishes at heel strike (`phase = pi/2`), so the swing foot never
/// dips through the ground.
fn leg_flexion(g: &Gait, phase_rad: f64) -> (f64, f64) {
    let hip = g.hip_amplitude_rad * phase_rad.sin_libm();
    let swing = phase_rad.cos_libm().max(0.0);
    let lift = g.knee_base_rad + g.knee_swing_rad * swing * swing;
    let clear = 2.0 * hip + g.knee_base_rad + SWING_CLEARANCE_RAD * swing;
    let knee = if swing > 0.0 {
        lift.max(clear)
    } else {
        g.knee_base_rad
    };
    (hip, knee)
}

/// Extra swing-knee flexion at mid-swing beyond the no-contact minimum.
const SWING_CLEARANCE_RAD: f64 = 0.15;
/// The toe joint's forward offset from the ankle (foot kept flat).
const TOE_FORWARD_CM: f64 = 13.0;

fn ankle_drop_cm(hip: f64, knee: f64) -> f64 {
    THIGH_CM * hip.cos_libm() + SHIN_CM * (hip - knee).cos_libm()
}

/// How far ahead of the hip a flat foot's toe sits.
fn toe_ahead_cm(hip: f64, knee: f64) -> f64 {
    THIGH_CM * hip.sin_libm() + SHIN_CM * (hip - knee).sin_libm() + TOE_FORWARD_CM
}

/// Leg rotations: a forward thigh is a negative X rotation (it swings the
/// downward bone towards +Z); the knee bends back with positive X.
fn leg_rotations(hip: f64, knee: f64) -> [[f64; 3]; 3] {
    [
        zxy(0.0, -hip, 0.0),
        zxy(0.0, knee, 0.0),
        zxy(0.0, hip - knee, 0.0),
    ]
}

/// Root travel that keeps the stance toe planted, and the distance covered
/// per cycle.
///
/// The left leg stands for `phase` in `[pi/2, 3pi/2)`, the right for the
/// other half. While a toe is planted the root is that toe's world position
/// minus `toe_ahead`, so the root advances by the stance sweep
/// `D = toe_ahead(A) - toe_ahead(-A)` per half cycle; measuring `psi` from
/// the left heel strike and subtracting `2D` before it keeps the travel
/// continuous through `phase = 0`.
fn root_travel_cm(g: &Gait, phase_rad: f64) -> (f64, f64) {
    let a = g.hip_amplitude_rad;
    let b = g.knee_base_rad;
    let sweep_cm = toe_ahead_cm(a, b) - toe_ahead_cm(-a, b);
    let quarter = PI / 2.0;
    let psi = if phase_rad < quarter {
        phase_rad + TAU
    } else {
        phase_rad
    };
    let travel = if psi < 3.0 * quarter {
        toe_ahead_cm(a, b) - toe_ahead_cm(a * psi.sin_libm(), b)
    } else {
        sweep_cm + toe_ahead_cm(a, b) - toe_ahead_cm(-a * psi.sin_libm(), b)
    };
    let unwrapped = if phase_rad < quarter {
        travel - 2.0 * sweep_cm
    } else {
        travel
    };
    (unwrapped, 2.0 * sweep_cm)
}

fn walk_pose(g: &Gait, phase_rad: f64, cycle_secs: f64) -> FramePose {
    let (left_hip, left_knee) = leg_flexion(g, phase_rad);
    let (right_hip, right_knee) = leg_flexion(g, phase_rad + PI);
    let left_stands = phase_rad.cos_libm() <= 0.0;
    let stance_ankle_cm = if left_stands {
        ankle_drop_cm(left_hip, left_knee)
    } else {
        ankle_drop_cm(right_hip, right_knee)
    };
    let (root_forward_cm, cycle_travel_cm) = root_travel_cm(g, phase_rad);
    let s = phase_rad.sin_libm();
    let left_leg = leg_rotations(left_hip, left_knee);
    let right_leg = leg_rotations(right_hip, right_knee);
    // Arms swing against the same-side leg; a forward arm is negative X.
    let left_arm = g.arm_swing_rad * s;
    // The elbow bends most as the arm passes its extremes.
    let elbow = -(g.elbow_base_rad + 0.5 * g.arm_swing_rad * s * s);
    // The torso twists above a square pelvis, so the legs stay in their
    // sagittal plane and the planted toe cannot slide sideways.
    let twist = g.pelvis_twist_rad * s;
    FramePose {
        root_height_cm: HIP_DROP_CM + stance_ankle_cm + ANKLE_HEIGHT_CM,
        root_forward_cm,
        speed_cm_per_s: cycle_travel_cm / cycle_secs,
        rotations: vec![
            ("Spine", zxy(0.0, 0.5 * g.stoop_rad, twist)),
            ("Chest", zxy(0.0, 0.5 * g.stoop_rad, -2.0 * twist)),
            ("Neck", zxy(0.0, 0.5 * g.head_down_rad, 0.5 * twist)),
            ("Head", zxy(0.0, 0.5 * g.head_down_rad, 0.5 * twist)),
            ("LeftUpperArm", zxy(0.12, left_arm, 0.0)),
            ("LeftForearm", zxy(0.0, elbow, 0.0)),
            ("RightUpperArm", zxy(-0.12, -left_arm, 0.0)),
            ("RightForearm", zxy(0.0, elbow, 0.0)),
            ("LeftUpLeg", left_leg[0]),
            ("LeftLeg", left_leg[1]),
            ("LeftFoot", left_leg[2]),
            ("RightUpLeg", right_leg[0]),
            ("RightLeg", right_leg[1]),
            ("RightFoot", right_leg[2]),
        ],
    }
}

/// Standing on straight legs, right arm raised sideways, forearm waving.
fn wave_pose(g: &Gait, style: DemoStyle, phase_rad: f64) -> FramePose {
    let s = phase_rad.sin_libm();
    let (raise_rad, wave_rad) = match style {
        DemoStyle::Happy => (2.7, 0.6),
        DemoStyle::Old | DemoStyle::Sad => (1.9, 0.25),
        DemoStyle::Neutral => (2.4, 0.4),
    };
    let knee = g.knee_base_rad;
    let standing = leg_rotations(0.0, knee);
    FramePose {
        root_height_cm: HIP_DROP_CM + ankle_drop_cm(0.0, knee) + ANKLE_HEIGHT_CM,
        root_forward_cm: 0.0,
        speed_cm_per_s: 0.0,
        rotations: vec![
            ("Hips", zxy(0.0, 0.0, 0.05 * s)),
            ("Spine", zxy(0.02 * s, 0.5 * g.stoop_rad, 0.0)),
            ("Chest", zxy(0.02 * s, 0.5 * g.stoop_rad, 0.0)),
            ("Neck", zxy(0.0, 0.5 * g.head_down_rad, 0.0)),
            ("Head", zxy(-0.05 * s, 0.5 * g.head_down_rad, 0.0)),
            ("LeftUpperArm", zxy(0.12, 0.0, 0.0)),
            ("LeftForearm", zxy(0.0, -g.elbow_base_rad, 0.0)),
            // Negative Z lifts the right arm out to the right (-X) and up.
            ("RightUpperArm", zxy(-raise_rad, 0.0, 0.0)),
            ("RightForearm", zxy(-0.5 + wave_rad * s, 0.0, 0.0)),
            ("RightHand", zxy(0.3 * wave_rad * s, 0.0, 0.0)),
            ("LeftUpLeg", standing[0]),
            ("LeftLeg", standing[1]),
            ("LeftFoot", standing[2]),
            ("RightUpLeg", standing[0]),
            ("RightLeg", standing[1]),
            ("RightFoot", standing[2]),
        ],
    }
}

/// A filter trained on the neutral and old demo walks (3 cycles each), the
/// styled one labelled `attribute`: the unit tests' small real filter.
#[cfg(test)]
pub(crate) fn demo_walk_filter(
    attribute: &str,
    params: crate::filter::LearnParams,
) -> crate::filter::StyleFilter {
    use crate::filter::roles::Role;
    use crate::filter::{Learner, TrainingClip};
    let clip = |style, role| TrainingClip {
        content: "walk".into(),
        role,
        clip: demo_clip(DemoContent::Walk, style, 3),
    };
    let clips = [
        clip(DemoStyle::Neutral, Role::Neutral),
        clip(
            DemoStyle::Old,
            Role::Styled {
                attribute: attribute.into(),
            },
        ),
    ];
    let mut learner = Learner::new(&clips, params).expect("the demo walks train");
    learner.run().expect("the demo walks train");
    learner.finish().expect("the demo walks train")
}

#[cfg(test)]
#[path = "demo_tests.rs"]
mod tests;
