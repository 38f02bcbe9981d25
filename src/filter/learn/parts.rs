//! Body parts for per-part regression.
//!
//! A GP over the whole 63-dim pose sees a run or a bow as far from every
//! walking pose and falls back to its constant. A part's GP reads only its
//! own joints (plus the root tilt, the global posture), so a leg pose in a
//! run can still resemble a leg pose in a walk. Parts come from joint names,
//! the conventions of the common exporters (`Left`/`_L`/`L` prefixes,
//! `Arm`/`Leg`/`Foot`, ...); unknown names join the torso.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Part {
    Torso,
    LeftArm,
    RightArm,
    LeftLeg,
    RightLeg,
}

const PARTS: [Part; 5] = [
    Part::Torso,
    Part::LeftArm,
    Part::RightArm,
    Part::LeftLeg,
    Part::RightLeg,
];

/// The part each joint of a layout belongs to.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyParts {
    include_root_tilt: bool,
    joint_parts: Vec<Part>,
}

/// `Left`/`Right` from a joint name, if it says.
fn side(name: &str) -> Option<bool> {
    let lower = name.to_ascii_lowercase();
    let base = lower.rsplit([':', '|']).next().unwrap_or(&lower);
    if base.contains("left") || base.ends_with("_l") || base.ends_with(".l") {
        return Some(true);
    }
    if base.contains("right") || base.ends_with("_r") || base.ends_with(".r") {
        return Some(false);
    }
    // CMU-style `LHipJoint`, `RThumb`, `lShldr`: one side letter, then a capital.
    let original = name.rsplit([':', '|']).next().unwrap_or(name);
    let mut chars = original.chars();
    match (chars.next(), chars.next()) {
        (Some('L' | 'l'), Some(c)) if c.is_ascii_uppercase() => Some(true),
        (Some('R' | 'r'), Some(c)) if c.is_ascii_uppercase() => Some(false),
        _ => None,
    }
}

fn is_leg(lower: &str) -> bool {
    [
        "leg", "hip", "knee", "ankle", "foot", "toe", "thigh", "shin", "calf",
    ]
    .iter()
    .any(|w| lower.contains(w))
}

fn is_arm(lower: &str) -> bool {
    [
        "arm", "shoulder", "collar", "clavicle", "elbow", "wrist", "hand", "finger", "thumb",
        "index", "middle", "ring", "pinky", "shldr",
    ]
    .iter()
    .any(|w| lower.contains(w))
}

/// The part a joint name belongs to.
pub fn part_of(name: &str) -> Part {
    let lower = name.to_ascii_lowercase();
    match (side(name), is_leg(&lower), is_arm(&lower)) {
        (Some(true), true, _) => Part::LeftLeg,
        (Some(false), true, _) => Part::RightLeg,
        (Some(true), false, true) => Part::LeftArm,
        (Some(false), false, true) => Part::RightArm,
        _ => Part::Torso,
    }
}

impl BodyParts {
    pub fn for_layout(joint_names: &[String], include_root_tilt: bool) -> BodyParts {
        BodyParts {
            include_root_tilt,
            joint_parts: joint_names.iter().map(|n| part_of(n)).collect(),
        }
    }

    /// Per non-empty part: (input dims, output dims). Inputs are the part's
    /// own dims plus the root tilt; the tilt's own outputs go with the torso.
    pub fn dims(&self) -> Vec<(Vec<usize>, Vec<usize>)> {
        let tilt = usize::from(self.include_root_tilt);
        let tilt_dims: Vec<usize> = (0..3 * tilt).collect();
        PARTS
            .iter()
            .filter_map(|&part| {
                let mut own: Vec<usize> = self
                    .joint_parts
                    .iter()
                    .enumerate()
                    .filter(|(_, &p)| p == part)
                    .flat_map(|(slot, _)| (0..3).map(move |a| 3 * (slot + tilt) + a))
                    .collect();
                if part == Part::Torso {
                    let mut with_tilt = tilt_dims.clone();
                    with_tilt.append(&mut own);
                    own = with_tilt;
                }
                if own.is_empty() {
                    return None;
                }
                let mut inputs = own.clone();
                if part != Part::Torso {
                    inputs.splice(0..0, tilt_dims.iter().copied());
                }
                Some((inputs, own))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exporter_names_fall_into_parts() {
        assert_eq!(part_of("UpperLeg_L"), Part::LeftLeg);
        assert_eq!(part_of("mixamorig:RightForeArm"), Part::RightArm);
        assert_eq!(part_of("LHipJoint"), Part::LeftLeg);
        assert_eq!(part_of("RThumb"), Part::RightArm);
        assert_eq!(part_of("LeftCollar"), Part::LeftArm);
        assert_eq!(part_of("Chest2"), Part::Torso);
        assert_eq!(part_of("Head"), Part::Torso);
        assert_eq!(part_of("LowerBack"), Part::Torso);
    }

    #[test]
    fn dims_cover_every_output_once() {
        let names: Vec<String> = ["Spine", "Hand_L", "Foot_R", "Head"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let parts = BodyParts::for_layout(&names, true).dims();
        let mut outputs: Vec<usize> = parts.iter().flat_map(|(_, o)| o.clone()).collect();
        outputs.sort_unstable();
        assert_eq!(outputs, (0..15).collect::<Vec<_>>());
        for (inputs, _) in &parts {
            assert_eq!(&inputs[..3], &[0, 1, 2], "every part reads the root tilt");
        }
    }
}
