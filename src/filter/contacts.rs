//! Foot contacts of a clip, and how much a clip's feet skate over them
//! (issue 19).
//!
//! A filter adds a pose difference to every frame: the legs move, and a
//! foot that stood still in the input slides in the output. Contacts are
//! found on the input only: a foot joint (the ankle, and the toes where the
//! skeleton has them) is in contact while it is low and slow:
//!
//! - low: within a height band above the joint's own floor, the
//!   [`ContactParams::floor_percentile`] of its height over the clip (the
//!   clip's floor, whatever the file's origin; per joint, since an ankle
//!   stands higher than its toes);
//! - slow: its speed below a threshold;
//!
//! both thresholds in leg lengths (hip to knee to ankle), so they follow
//! the clip's scale and units. Entering needs the tighter pair, leaving
//! the looser (hysteresis, so noise at a threshold does not chatter), and
//! a contact shorter than [`ContactParams::min_contact_secs`] is dropped.
//!
//! The skate of a clip over the input's contacts ([`foot_skate`]) is the
//! horizontal distance each contact joint travels between consecutive
//! contact frames, per unit of the motion root's horizontal travel over the
//! same frames (dimensionless: a walk's feet should not travel at all while
//! the body moves on), and per frame in file units.

use crate::features::PoseLayout;
use crate::filter::learn::{part_of, Part};
use crate::filter::FilterError;
use crate::motion::kinematics::clip_joint_positions;
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use crate::Error;
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// One leg's joints by index: the chain the leg IK turns and the foot
/// joints whose contacts are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LegChain {
    /// True for the left leg (as the names say).
    pub left: bool,
    /// The thigh's joint (its origin is the hip).
    pub hip: usize,
    /// The shin's joint (its origin is the knee).
    pub knee: usize,
    /// The foot's joint (its origin is the ankle).
    pub ankle: usize,
    /// The foot's child, when the skeleton has one (a toe or ball joint).
    pub toes: Option<usize>,
}

impl LegChain {
    /// The foot joints whose contacts count: the ankle, then the toes.
    pub fn foot_joints(&self) -> impl Iterator<Item = usize> {
        std::iter::once(self.ankle).chain(self.toes)
    }
}

/// The skeleton's legs, left first: per side, the first joint whose name
/// says `foot` or `ankle` on a leg of that side ([`part_of`]), with its
/// parent as the knee and the knee's parent as the hip. A skeleton whose
/// names say no such thing has no legs here (no contacts, no IK).
pub fn leg_chains(skeleton: &Skeleton) -> Vec<LegChain> {
    let mut chains = Vec::new();
    for (side, left) in [(Part::LeftLeg, true), (Part::RightLeg, false)] {
        let found = skeleton.joints.iter().enumerate().find_map(|(i, j)| {
            let lower = j.name.to_ascii_lowercase();
            if part_of(&j.name) != side || !(lower.contains("foot") || lower.contains("ankle")) {
                return None;
            }
            let knee = j.parent.filter(|&p| p < i)?;
            let hip = skeleton.joints[knee].parent.filter(|&p| p < knee)?;
            let mut children = skeleton.children(i);
            let first = children.next();
            let toes = std::iter::once(first)
                .flatten()
                .chain(children)
                .find(|&c| skeleton.joints[c].name.to_ascii_lowercase().contains("toe"))
                .or(first);
            Some(LegChain {
                left,
                hip,
                knee,
                ankle: i,
                toes,
            })
        });
        chains.extend(found);
    }
    chains
}

/// Contact thresholds; lengths in leg lengths, so they hold for any unit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ContactParams {
    /// The fraction of a joint's heights that lie below its floor: low
    /// enough that a foot resting most of a clip still finds the floor
    /// under it, high enough that one noisy frame does not set it.
    pub floor_percentile: f64,
    /// Heights above the floor (leg lengths) to enter and to stay.
    pub height_enter_legs: f64,
    pub height_exit_legs: f64,
    /// Speeds (leg lengths per second) to enter and to stay.
    pub speed_enter_legs_per_sec: f64,
    pub speed_exit_legs_per_sec: f64,
    /// Shorter contacts are noise (a swing foot slowing at its turn).
    pub min_contact_secs: f64,
}

impl Default for ContactParams {
    /// For an 80 cm leg: enter within 6.4 cm of the floor below 20 cm/s,
    /// leave above 9.6 cm or 32 cm/s; a stance lasts 0.3 to 0.7 s, a
    /// contact under 0.1 s is dropped. Measured on the dataset walks (the
    /// test `contacts_on_dataset_walks_follow_the_gait`): a stance foot's
    /// joints move below 10 cm/s and a swing foot's above 1 m/s.
    fn default() -> Self {
        ContactParams {
            floor_percentile: 0.05,
            height_enter_legs: 0.08,
            height_exit_legs: 0.12,
            speed_enter_legs_per_sec: 0.25,
            speed_exit_legs_per_sec: 0.4,
            min_contact_secs: 0.1,
        }
    }
}

/// A leg's contacts on one clip, per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FootContacts {
    pub chain: LegChain,
    /// Per foot joint ([`LegChain::foot_joints`] order), per frame: whether
    /// that joint is in contact.
    pub joint_contacts: Vec<Vec<bool>>,
}

impl FootContacts {
    /// Per frame: whether any of the foot's joints is in contact (the IK
    /// pins the whole foot then, so its heel and toes both stay).
    pub fn foot_in_contact(&self, frame: usize) -> bool {
        self.joint_contacts.iter().any(|c| c[frame])
    }

    /// Contact intervals of the whole foot as `start..end` frame ranges.
    pub fn intervals(&self) -> Vec<std::ops::Range<usize>> {
        let frames = self.joint_contacts.first().map_or(0, Vec::len);
        runs(
            &(0..frames)
                .map(|f| self.foot_in_contact(f))
                .collect::<Vec<_>>(),
        )
    }
}

/// `true` runs of `flags` as ranges.
fn runs(flags: &[bool]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (f, &on) in flags.iter().chain(std::iter::once(&false)).enumerate() {
        match (on, start) {
            (true, None) => start = Some(f),
            (false, Some(s)) => {
                out.push(s..f);
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// The leg length of `chain` at frame 0 of `positions` (hip to knee plus
/// knee to ankle): the clip's scale.
fn leg_length(positions: &[Point3<f64>], chain: &LegChain) -> f64 {
    (positions[chain.knee] - positions[chain.hip]).norm()
        + (positions[chain.ankle] - positions[chain.knee]).norm()
}

/// The `p` quantile (0..1) of `values`, by the nearest rank.
fn quantile(values: &[f64], p: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = (p * (sorted.len() - 1) as f64).round() as usize;
    sorted[rank.min(sorted.len() - 1)]
}

/// Contacts of one joint's track (`heights` above any origin, `speeds`).
fn joint_contacts(
    heights: &[f64],
    speeds: &[f64],
    leg_length: f64,
    min_frames: usize,
    params: &ContactParams,
) -> Vec<bool> {
    let floor = quantile(heights, params.floor_percentile);
    let mut in_contact = false;
    let mut flags: Vec<bool> = heights
        .iter()
        .zip(speeds)
        .map(|(&h, &v)| {
            let (height, speed) = ((h - floor) / leg_length, v / leg_length);
            in_contact = if in_contact {
                height < params.height_exit_legs && speed < params.speed_exit_legs_per_sec
            } else {
                height < params.height_enter_legs && speed < params.speed_enter_legs_per_sec
            };
            in_contact
        })
        .collect();
    for run in runs(&flags) {
        if run.len() < min_frames {
            flags[run].fill(false);
        }
    }
    flags
}

/// Contacts of every leg of `clip` ([`leg_chains`]), from its joints'
/// world positions (`clip_joint_positions`, frame-major), with `up_axis`
/// the world up (need not be unit length). A clip without frames, legs or
/// a finite frame time has no contacts.
pub fn detect_contacts_from_positions(
    clip: &Clip,
    positions: &[Point3<f64>],
    up_axis: &Vector3<f64>,
    params: &ContactParams,
) -> Vec<FootContacts> {
    let frames = clip.frame_count();
    let joints = clip.skeleton.joints.len();
    let up = up_axis.try_normalize(0.0).unwrap_or_else(Vector3::y);
    let dt = clip.frame_time_secs;
    if frames == 0 || positions.len() != frames * joints || !(dt.is_finite() && dt > 0.0) {
        return Vec::new();
    }
    let min_frames = ((params.min_contact_secs / dt).round() as usize).max(2);
    leg_chains(&clip.skeleton)
        .into_iter()
        .filter_map(|chain| {
            let length = leg_length(positions, &chain);
            if !(length.is_finite() && length > 0.0) {
                return None;
            }
            let joint_contacts = chain
                .foot_joints()
                .map(|j| {
                    let at = |f: usize| positions[f * joints + j];
                    let heights: Vec<f64> = (0..frames).map(|f| at(f).coords.dot(&up)).collect();
                    let speeds: Vec<f64> = (0..frames)
                        .map(|f| {
                            let (a, b) = (f.saturating_sub(1), (f + 1).min(frames - 1));
                            if a == b {
                                0.0
                            } else {
                                (at(b) - at(a)).norm() / ((b - a) as f64 * dt)
                            }
                        })
                        .collect();
                    joint_contacts(&heights, &speeds, length, min_frames, params)
                })
                .collect();
            Some(FootContacts {
                chain,
                joint_contacts,
            })
        })
        .collect()
}

/// [`detect_contacts_from_positions`] with the positions computed here.
pub fn detect_contacts(clip: &Clip, up_axis: &Vector3<f64>) -> Vec<FootContacts> {
    let positions = clip_joint_positions(clip);
    detect_contacts_from_positions(clip, &positions, up_axis, &ContactParams::default())
}

/// How much a clip's feet slide over a set of contact frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Skate {
    /// Consecutive frame pairs in contact, summed over the foot joints.
    pub contact_pairs: usize,
    /// Mean horizontal travel of a contact joint per contact frame pair,
    /// file units (cm in the Bandai Namco files); 0 without contacts.
    pub slide_per_frame: f64,
    /// The contact joints' horizontal travel per unit of the motion root's
    /// horizontal travel over the same frame pairs (dimensionless); `None`
    /// where the root stays put (under 1e-6 leg lengths a pair: a bow),
    /// which makes the ratio meaningless.
    pub per_root_travel: Option<f64>,
}

/// The skate of an input and of its output over the input's contacts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SkateComparison {
    pub input: Skate,
    pub output: Skate,
}

impl SkateComparison {
    /// Output skate over input skate, by the ratio to root travel where it
    /// is defined, else by the slide per frame; `None` without contacts or
    /// where the input does not slide at all.
    pub fn output_over_input(&self) -> Option<f64> {
        let pick = |s: &Skate| s.per_root_travel.unwrap_or(s.slide_per_frame);
        if self.input.contact_pairs == 0 || pick(&self.input) <= 0.0 {
            return None;
        }
        Some(pick(&self.output) / pick(&self.input))
    }
}

/// The skate of `positions` (a clip's joints, frame-major) over
/// `contacts`, with the motion root `root` and up axis `up` (unit).
fn skate_of(
    positions: &[Point3<f64>],
    joints: usize,
    root: usize,
    contacts: &[FootContacts],
    up: &Vector3<f64>,
) -> Skate {
    let horizontal = |d: Vector3<f64>| (d - up * d.dot(up)).norm();
    let (mut pairs, mut slide, mut root_travel, mut legs) = (0usize, 0.0, 0.0, 0.0);
    for foot in contacts {
        legs += leg_length(positions, &foot.chain);
        for (j, flags) in foot.chain.foot_joints().zip(&foot.joint_contacts) {
            for f in 1..flags.len() {
                if flags[f - 1] && flags[f] {
                    let at = |f: usize, j: usize| positions[f * joints + j];
                    pairs += 1;
                    slide += horizontal(at(f, j) - at(f - 1, j));
                    root_travel += horizontal(at(f, root) - at(f - 1, root));
                }
            }
        }
    }
    let leg = legs / contacts.len().max(1) as f64;
    Skate {
        contact_pairs: pairs,
        slide_per_frame: if pairs == 0 {
            0.0
        } else {
            slide / pairs as f64
        },
        per_root_travel: (pairs > 0 && root_travel > 1e-6 * leg * pairs as f64)
            .then(|| slide / root_travel),
    }
}

/// Foot skate of `input` and `output` (a filtered `input`: the same
/// skeleton and frame count) over the input's contacts, `up_axis` the
/// world up. The motion root is the input's (`PoseLayout::for_clip`).
pub fn foot_skate(
    input: &Clip,
    output: &Clip,
    up_axis: &Vector3<f64>,
) -> Result<SkateComparison, Error> {
    let bad = |reason: String| FilterError::BadClip {
        clip: output.name.clone(),
        reason,
    };
    if output.skeleton.joints.len() != input.skeleton.joints.len()
        || output.channel_count() != input.channel_count()
    {
        return Err(
            bad("its skeleton differs from the input's: no skate to compare".into()).into(),
        );
    }
    if output.frame_count() != input.frame_count() {
        return Err(bad(format!(
            "{} frames against the input's {}: skate compares frame by frame (apply with --speed keep)",
            output.frame_count(),
            input.frame_count()
        ))
        .into());
    }
    let up = up_axis.try_normalize(0.0).ok_or(FilterError::Param {
        name: "up_axis",
        reason: "must be finite and non-zero".into(),
    })?;
    let root = PoseLayout::for_clip(input, true)?.motion_root;
    let joints = input.skeleton.joints.len();
    let input_positions = clip_joint_positions(input);
    let output_positions = clip_joint_positions(output);
    let contacts =
        detect_contacts_from_positions(input, &input_positions, &up, &ContactParams::default());
    Ok(SkateComparison {
        input: skate_of(&input_positions, joints, root, &contacts, &up),
        output: skate_of(&output_positions, joints, root, &contacts, &up),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, DemoContent, DemoStyle};

    #[test]
    fn the_demo_skeleton_has_two_legs_with_toes() {
        let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
        let legs = leg_chains(&clip.skeleton);
        assert_eq!(legs.len(), 2);
        let name = |j: usize| clip.skeleton.joints[j].name.as_str();
        assert_eq!(
            [name(legs[0].hip), name(legs[0].knee), name(legs[0].ankle)],
            ["LeftUpLeg", "LeftLeg", "LeftFoot"]
        );
        assert_eq!(legs[0].toes.map(name), Some("LeftToe"));
        assert!(!legs[1].left);
    }

    #[test]
    fn hysteresis_and_minimum_duration() {
        // A joint at the floor, slow, for 10 frames, a one-frame blip in
        // the middle just over the entry height but under the exit one,
        // then up; a 1-frame dip later is too short to count.
        let mut heights = vec![0.0; 10];
        heights[5] = 0.1;
        heights.extend([1.0, 1.0, 0.0, 1.0, 1.0]);
        let speeds = vec![0.0; heights.len()];
        let flags = joint_contacts(&heights, &speeds, 1.0, 2, &ContactParams::default());
        assert_eq!(&flags[..10], &[true; 10]);
        assert!(flags[10..].iter().all(|&c| !c), "{flags:?}");
    }

    #[test]
    fn a_clip_compared_with_itself_skates_the_same() {
        let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 3);
        let s = foot_skate(&clip, &clip, &Vector3::y()).unwrap();
        assert!(s.input.contact_pairs > 0);
        assert_eq!(s.input, s.output);
        let mut short = clip.clone();
        short
            .values
            .truncate(short.values.len() - short.channel_count());
        let e = foot_skate(&clip, &short, &Vector3::y()).unwrap_err();
        assert!(e.to_string().contains("frames"), "{e}");
    }
}
