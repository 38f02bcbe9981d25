//! Feet kept on their contacts after filtering (issue 19): an analytic
//! two-bone leg IK, per frame, in world space.
//!
//! For a leg hip `a` – knee `b` – ankle `c` (world positions of the
//! filtered frame, by forward kinematics of its channels) and a target `t`
//! for the ankle:
//!
//! 1. the knee: the law of cosines gives the interior knee angle at which
//!    the ankle is `|t − a|` from the hip (clamped into the leg's reach
//!    `[|l1 − l2|, l1 + l2]`, so an unreachable target straightens the leg
//!    toward it, never a NaN); the shin turns about the knee's current
//!    bending axis `(a − b) × (c − b)`, so the knee stays in the filtered
//!    leg's bending plane;
//! 2. the hip: the smallest rotation about the hip taking the new ankle
//!    onto the line to `t` (the bending plane turns only as much as the
//!    target asks);
//! 3. the foot: its world rotation is the target's (the input's foot),
//!    so heel and toes both stay where the input put them.
//!
//! The new local rotations go back into the joints' Euler channels by the
//! inverse plan's own writer ([`InversePlan::write_slot`]). A contact pins
//! the foot fully; its target blends from the filtered foot to the input's
//! over a few frames before the contact and back after it (smoothstep), so
//! the legs do not snap. Frames away from every contact keep the filtered
//! channels untouched.

use crate::features::{InversePlan, PoseLayout};
use crate::filter::contacts::{detect_contacts_from_positions, ContactParams, LegChain};
use crate::motion::kinematics::{local_transform, pose_into, Pose};
use crate::motion::math::Libm;
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};

/// How long the blend into and out of a contact lasts: long enough that
/// the leg does not visibly snap, short enough that the swing stays the
/// filter's (4 frames at 30 fps).
pub const CONTACT_BLEND_SECS: f64 = 0.12;

/// World rotations that solve a two-bone chain: turn the lower bone by
/// `knee` about the knee, then the whole chain by `hip` about the hip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneTurn {
    pub knee: UnitQuaternion<f64>,
    pub hip: UnitQuaternion<f64>,
}

impl TwoBoneTurn {
    /// Where the ankle goes under this turn.
    pub fn ankle(&self, hip: &Point3<f64>, knee: &Point3<f64>, ankle: &Point3<f64>) -> Point3<f64> {
        let new_ankle = knee + self.knee * (ankle - knee);
        hip + self.hip * (new_ankle - hip)
    }
}

/// A unit vector perpendicular to `u` (non-zero), nearest `hint` where the
/// hint is not along `u`.
fn perpendicular(u: &Vector3<f64>, hint: &Vector3<f64>) -> Unit<Vector3<f64>> {
    let unit = u.normalize();
    for candidate in [*hint, Vector3::x(), Vector3::y(), Vector3::z()] {
        let p = candidate - unit * candidate.dot(&unit);
        if p.norm() > 1e-6 * candidate.norm().max(f64::MIN_POSITIVE) {
            return Unit::new_normalize(p);
        }
    }
    Unit::new_normalize(Vector3::x())
}

/// Solves hip `a`, knee `b`, ankle `c` toward `target` (world positions).
/// `bend_hint` is the knee's bending axis to use where the leg is straight
/// (the filtered frame's own axis is then undefined). Reachable targets
/// are met to rounding; others leave the ankle on the line from the hip
/// to the target at the nearest reachable distance. Degenerate legs (a
/// bone of zero length) or a target on the hip give the identity turn.
pub fn solve_two_bone(
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
    target: &Point3<f64>,
    bend_hint: &Vector3<f64>,
) -> TwoBoneTurn {
    let identity = TwoBoneTurn {
        knee: UnitQuaternion::identity(),
        hip: UnitQuaternion::identity(),
    };
    let (u, v) = (a - b, c - b);
    let (l1, l2) = (u.norm(), v.norm());
    let wanted = (target - a).norm();
    if !(l1 > 0.0 && l2 > 0.0 && l1.is_finite() && l2.is_finite() && wanted.is_finite()) {
        return identity;
    }
    let d = wanted.clamp((l1 - l2).abs(), l1 + l2);
    let interior = |cos: f64| cos.clamp(-1.0, 1.0).acos_libm();
    let wanted_angle = interior((l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2));
    let normal = u.cross(&v);
    // By atan2, not acos: near a straight knee acos of the cosine loses
    // half its digits (1e-8 rad, a micrometre at the ankle).
    let current_angle = normal.norm().atan2_libm(u.dot(&v));
    // Rotating `v` about `u × v` by a positive angle moves it away from
    // `u`: it opens the knee.
    let axis = if normal.norm() > 1e-9 * l1 * l2 {
        Unit::new_normalize(normal)
    } else {
        perpendicular(&u, bend_hint)
    };
    let knee = UnitQuaternion::from_axis_angle(&axis, wanted_angle - current_angle);
    let from = (b + knee * v) - a;
    let to = target - a;
    let hip = if from.norm() <= 1e-12 * (l1 + l2) || to.norm() <= 1e-12 * (l1 + l2) {
        UnitQuaternion::identity()
    } else {
        // The angle by atan2 (nalgebra's `rotation_between` takes the acos
        // of the dot product, which loses half its digits at the small
        // angles a nearly solved leg turns by: a micrometre at the ankle).
        let across = from.cross(&to);
        let angle = across.norm().atan2_libm(from.dot(&to));
        match Unit::try_new(across, 1e-15 * from.norm() * to.norm()) {
            Some(axis) => UnitQuaternion::from_axis_angle(&axis, angle),
            None if from.dot(&to) > 0.0 => UnitQuaternion::identity(),
            // Exactly opposite: half a turn about any axis across `from`.
            None => {
                UnitQuaternion::from_axis_angle(&perpendicular(&from, &axis), std::f64::consts::PI)
            }
        }
    };
    TwoBoneTurn { knee, hip }
}

/// `world_from_joint` of `joint` for one frame row: its ancestors' local
/// transforms composed, outermost first.
fn world_from_joint(skeleton: &Skeleton, row: &[f64], joint: usize) -> Isometry3<f64> {
    let mut chain = vec![joint];
    let mut j = joint;
    while let Some(p) = skeleton.joints[j].parent.filter(|&p| p < j) {
        chain.push(p);
        j = p;
    }
    chain.iter().rev().fold(Isometry3::identity(), |world, &j| {
        world * local(skeleton, row, j)
    })
}

fn local(skeleton: &Skeleton, row: &[f64], joint: usize) -> Isometry3<f64> {
    let j = &skeleton.joints[joint];
    let values = row
        .get(j.first_channel..j.first_channel + j.channels.len())
        .unwrap_or(&[]);
    local_transform(j, values)
}

/// One leg, ready to pin on every output.
#[derive(Clone, Debug)]
struct PlannedLeg {
    chain: LegChain,
    /// Pose slots (for [`InversePlan::write_slot`]) of hip, knee, ankle.
    slots: [usize; 3],
    /// Per frame, how far the ankle goes to its target (0 leaves the
    /// filtered frame, 1 pins it).
    weights: Vec<f64>,
    /// The foot's contacts: frame ranges and the middle frame of each.
    contacts: Vec<std::ops::Range<usize>>,
    /// Per frame with a weight, the contact its target comes from (the
    /// nearest).
    nearest_contact: Vec<usize>,
    /// Per frame, the input's `world_from_ankle`.
    input_ankles: Vec<Isometry3<f64>>,
    /// Per frame, the input's knee bending axis (world; may be zero).
    input_bend_axes: Vec<Vector3<f64>>,
}

/// The input's contacts and foot placements, found once per clip.
#[derive(Clone, Debug, Default)]
pub struct FootPlan {
    legs: Vec<PlannedLeg>,
    up_axis: Vector3<f64>,
}

/// Where a kept contact's foot stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FootPlacement {
    /// Exactly where the input's foot was, frame by frame.
    Input,
    /// The input's foot motion over the contact, turned about the up axis
    /// and shifted along the ground onto the filtered foot at the
    /// contact's middle: no more slide than the input's, in the filter's
    /// stride and toe-out.
    Filtered,
}

/// The turn about `up` and the horizontal shift taking `input` (a foot's
/// `world_from_ankle`) onto `filtered` in the ground plane: heights and
/// the foot's tilt stay the input's.
fn ground_move(
    input: &Isometry3<f64>,
    filtered: &Isometry3<f64>,
    up: &Unit<Vector3<f64>>,
) -> Isometry3<f64> {
    let turn = filtered.rotation * input.rotation.inverse();
    let yaw_rad = 2.0 * turn.imag().dot(up).atan2_libm(turn.w);
    let yaw = UnitQuaternion::from_axis_angle(up, yaw_rad);
    let shift = filtered.translation.vector - yaw * input.translation.vector;
    let shift = shift - up.into_inner() * shift.dot(up);
    Isometry3::from_parts(shift.into(), yaw)
}

/// Smoothstep blend weights: 1 on contact frames, easing to 0 over
/// `blend_frames` frames on either side.
fn blend_weights(contact: &[bool], blend_frames: usize) -> Vec<f64> {
    let n = contact.len();
    let mut distance = vec![usize::MAX; n];
    let mut last = None;
    for f in 0..n {
        if contact[f] {
            last = Some(f);
        }
        if let Some(l) = last {
            distance[f] = f - l;
        }
    }
    last = None;
    for f in (0..n).rev() {
        if contact[f] {
            last = Some(f);
        }
        if let Some(l) = last {
            distance[f] = distance[f].min(l - f);
        }
    }
    distance
        .iter()
        .map(|&k| {
            if k > blend_frames {
                0.0
            } else {
                let x = 1.0 - k as f64 / (blend_frames + 1) as f64;
                x * x * (3.0 - 2.0 * x)
            }
        })
        .collect()
}

impl FootPlan {
    /// Contacts of `clip` (the input) and its feet per frame; `layout` is
    /// its pose layout (the slots the IK writes), `up_axis` the world up.
    /// Legs whose joints are not all pose slots (a joint without rotation
    /// channels) are left out.
    pub fn new(clip: &Clip, layout: &PoseLayout, up_axis: &Vector3<f64>) -> FootPlan {
        let skeleton = &clip.skeleton;
        let frames = clip.frame_count();
        let joints = skeleton.joints.len();
        let mut positions = Vec::with_capacity(frames * joints);
        let mut worlds = Vec::with_capacity(frames * joints);
        let mut pose = Pose::with_capacity_for(skeleton);
        for f in 0..frames {
            pose_into(clip, f, &mut pose);
            positions.extend(pose.joint_positions());
            worlds.extend_from_slice(&pose.world_from_joint);
        }
        let contacts =
            detect_contacts_from_positions(clip, &positions, up_axis, &ContactParams::default());
        let tilt = usize::from(layout.include_root_tilt);
        let slot = |j: usize| layout.joints.iter().position(|&k| k == j).map(|s| s + tilt);
        let blend_frames = if clip.frame_time_secs > 0.0 {
            ((CONTACT_BLEND_SECS / clip.frame_time_secs).round() as usize).max(1)
        } else {
            1
        };
        let legs = contacts
            .into_iter()
            .filter_map(|foot| {
                let chain = foot.chain;
                let slots = [slot(chain.hip)?, slot(chain.knee)?, slot(chain.ankle)?];
                let contact: Vec<bool> = (0..frames).map(|f| foot.foot_in_contact(f)).collect();
                let at = |f: usize, j: usize| positions[f * joints + j];
                let contacts = foot.intervals();
                let nearest_contact = (0..frames)
                    .map(|f| {
                        let gap = |r: &std::ops::Range<usize>| {
                            r.start.saturating_sub(f).max(f.saturating_sub(r.end - 1))
                        };
                        (0..contacts.len())
                            .min_by_key(|&k| gap(&contacts[k]))
                            .unwrap_or(0)
                    })
                    .collect();
                Some(PlannedLeg {
                    chain,
                    slots,
                    weights: blend_weights(&contact, blend_frames),
                    contacts,
                    nearest_contact,
                    input_ankles: (0..frames)
                        .map(|f| worlds[f * joints + chain.ankle])
                        .collect(),
                    input_bend_axes: (0..frames)
                        .map(|f| {
                            let b = at(f, chain.knee);
                            (at(f, chain.hip) - b).cross(&(at(f, chain.ankle) - b))
                        })
                        .collect(),
                })
            })
            .collect();
        FootPlan {
            legs,
            up_axis: *up_axis,
        }
    }

    /// Legs with contacts (their joint indices), for reports and tests.
    pub fn legs(&self) -> impl Iterator<Item = &LegChain> {
        self.legs.iter().map(|l| &l.chain)
    }

    /// Pins the feet of `values` (the filtered channels, `frames × width`
    /// as the plan lays them, radians) to the input's on contact frames.
    /// `skip_leg` names legs left alone (a masked part: its channels stay
    /// the input's). Frames past the plan's are left alone.
    pub fn pin(
        &self,
        skeleton: &Skeleton,
        plan: &InversePlan,
        values: &mut [f64],
        placement: FootPlacement,
        skip_leg: impl Fn(&LegChain) -> bool,
    ) {
        let width = plan.width();
        if width == 0 {
            return;
        }
        let up = Unit::new_normalize(self.up_axis);
        for leg in self.legs.iter().filter(|l| !skip_leg(&l.chain)) {
            let c = leg.chain;
            // Per contact, the rigid move (a turn about the up axis and a
            // horizontal shift) from the input's foot to the filtered one
            // at the contact's middle frame: the input's foot motion, moved
            // there, is the target, so the foot slides exactly as much as
            // the input's did while standing where the filter put it.
            let moves: Vec<Isometry3<f64>> = leg
                .contacts
                .iter()
                .map(|r| {
                    let f = (r.start + r.end) / 2;
                    let row = values.get(f * width..(f + 1) * width);
                    match (placement, row) {
                        (FootPlacement::Filtered, Some(row)) => {
                            let filtered = world_from_joint(skeleton, row, c.ankle);
                            ground_move(&leg.input_ankles[f], &filtered, &up)
                        }
                        _ => Isometry3::identity(),
                    }
                })
                .collect();
            for (f, row) in values.chunks_exact_mut(width).enumerate() {
                let Some(&w) = leg.weights.get(f) else {
                    break;
                };
                if w == 0.0 {
                    continue;
                }
                let world_from_hip_parent = match skeleton.joints[c.hip].parent {
                    Some(p) if p < c.hip => world_from_joint(skeleton, row, p),
                    _ => Isometry3::identity(),
                };
                let hip_local = local(skeleton, row, c.hip);
                let knee_local = local(skeleton, row, c.knee);
                let ankle_local = local(skeleton, row, c.ankle);
                let world_from_hip = world_from_hip_parent * hip_local;
                let world_from_knee = world_from_hip * knee_local;
                let world_from_ankle = world_from_knee * ankle_local;
                let input = &match moves.get(leg.nearest_contact[f]) {
                    Some(m) => m * leg.input_ankles[f],
                    None => leg.input_ankles[f],
                };
                let filtered_at = Point3::from(world_from_ankle.translation.vector);
                let input_at = Point3::from(input.translation.vector);
                let (target_at, target_rotation) = if w == 1.0 {
                    (input_at, input.rotation)
                } else {
                    (
                        filtered_at + (input_at - filtered_at) * w,
                        world_from_ankle
                            .rotation
                            .try_slerp(&input.rotation, w, 1e-9)
                            .unwrap_or(input.rotation),
                    )
                };
                let turn = solve_two_bone(
                    &Point3::from(world_from_hip.translation.vector),
                    &Point3::from(world_from_knee.translation.vector),
                    &filtered_at,
                    &target_at,
                    &leg.input_bend_axes[f],
                );
                let hip_world = turn.hip * world_from_hip.rotation;
                let hip_new = world_from_hip_parent.rotation.inverse() * hip_world;
                let knee_new =
                    world_from_hip.rotation.inverse() * turn.knee * world_from_knee.rotation;
                let ankle_new = (hip_world * knee_new).inverse() * target_rotation;
                for (slot, q) in leg.slots.iter().zip([hip_new, knee_new, ankle_new]) {
                    plan.write_slot(f, *slot, &q, row);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded draws (the crate's SplitMix64): the same targets on every run.
    struct Rng(crate::motion::rng::SplitMix64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0.uniform()
        }
        fn unit(&mut self) -> Vector3<f64> {
            loop {
                let v = Vector3::new(self.next(), self.next(), self.next()) * 2.0
                    - Vector3::repeat(1.0);
                if v.norm() > 0.1 && v.norm() <= 1.0 {
                    return v.normalize();
                }
            }
        }
    }

    #[test]
    fn reachable_targets_are_met_within_a_micrometre() {
        let mut rng = Rng(crate::motion::rng::SplitMix64::new(0x5eed_f00d));
        for _ in 0..2000 {
            let a = Point3::from(rng.unit() * 50.0 * rng.next());
            let (l1, l2) = (20.0 + 30.0 * rng.next(), 20.0 + 30.0 * rng.next());
            let b = a + rng.unit() * l1;
            let c = b + rng.unit() * l2;
            // Strictly inside the reach, so the target is reachable.
            let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
            let d = lo + (hi - lo) * (0.001 + 0.998 * rng.next());
            let target = a + rng.unit() * d;
            let turn = solve_two_bone(&a, &b, &c, &target, &Vector3::x());
            let reached = turn.ankle(&a, &b, &c);
            assert!(
                (reached - target).norm() < 1e-6,
                "missed by {} cm",
                (reached - target).norm()
            );
            // The bones keep their lengths.
            let knee = a + turn.hip * (b - a);
            assert!(((knee - a).norm() - l1).abs() < 1e-9);
            assert!(((reached - knee).norm() - l2).abs() < 1e-9);
        }
    }

    #[test]
    fn unreachable_targets_straighten_toward_them_without_nan() {
        let mut rng = Rng(crate::motion::rng::SplitMix64::new(42));
        let a = Point3::origin();
        for _ in 0..500 {
            let b = a + rng.unit() * 40.0;
            let c = b + rng.unit() * 41.0;
            let dir = rng.unit();
            for d in [81.0 + 100.0 * rng.next(), 1e6, 0.5 * rng.next(), 0.0] {
                let target = a + dir * d;
                let turn = solve_two_bone(&a, &b, &c, &target, &Vector3::z());
                let reached = turn.ankle(&a, &b, &c);
                assert!(reached.coords.iter().all(|x| x.is_finite()), "{reached:?}");
                let r = (reached - a).norm();
                if d > 81.0 {
                    assert!((r - 81.0).abs() < 1e-6, "straight: {r}");
                    assert!((reached - a).normalize().dot(&dir) > 1.0 - 1e-9);
                } else if d > 0.0 {
                    assert!((r - 1.0).abs() < 1e-6, "folded: {r}");
                }
            }
        }
        // A straight leg with the target closer: bends about the hint.
        let (b, c) = (Point3::new(0.0, -40.0, 0.0), Point3::new(0.0, -80.0, 0.0));
        let target = Point3::new(0.0, -70.0, 0.0);
        let turn = solve_two_bone(&a, &b, &c, &target, &Vector3::x());
        assert!((turn.ankle(&a, &b, &c) - target).norm() < 1e-6);
        // NaN in, identity out (no NaN spreads into the channels).
        let turn = solve_two_bone(&a, &b, &c, &Point3::new(f64::NAN, 0.0, 0.0), &Vector3::x());
        assert_eq!(turn.knee, UnitQuaternion::identity());
    }

    #[test]
    fn blend_weights_ease_in_and_out() {
        let mut contact = vec![false; 12];
        contact[5..7].fill(true);
        let w = blend_weights(&contact, 2);
        assert_eq!(&w[5..7], &[1.0, 1.0]);
        assert_eq!(w[2], 0.0);
        assert_eq!(w[9], 0.0);
        assert!(w[3] > 0.0 && w[3] < w[4] && w[4] < 1.0);
        assert_eq!(w[4], w[7]);
    }
}
