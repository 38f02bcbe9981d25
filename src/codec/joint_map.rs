//! Mapping another skeleton's joints onto a filter's layout by name.
//!
//! A shared filter names the joints it expects (`Hips`, `UpperLeg_L`, ...
//! in the Bandai Namco files); a dropped clip may come from Mixamo
//! (`mixamorig:LeftUpLeg`), the CMU set (`LeftUpLeg`, `LowerBack`) or an
//! older exporter (`LeftHip`, `LeftCollar`). Names are pinned first by
//! exact match, then both skeletons' names are read as a body part with a
//! side (`Shoulder_L`, `LeftShoulder`, `l_shoulder` alike) and parts are
//! assigned in a fixed order from ordered alias lists: the first alias a
//! skeleton has wins, so `LeftCollar` + `LeftShoulder` read as clavicle +
//! upper arm while Mixamo's `LeftShoulder` + `LeftArm` read the same way.

use crate::motion::Clip;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
}

/// Body parts in assignment order, each with its aliases in preference
/// order (lower case, separators removed, side removed).
const CENTRE: &[(&str, &[&str])] = &[
    ("hips", &["hips", "hip", "pelvis"]),
    ("spine", &["spine", "lowerback", "abdomen", "spine1"]),
    (
        "chest",
        &[
            "chest",
            "spine2",
            "spine1",
            "upperchest",
            "chest2",
            "thorax",
        ],
    ),
    ("neck", &["neck", "neck1"]),
    ("head", &["head"]),
];

const SIDED: &[(&str, &[&str])] = &[
    ("clavicle", &["collar", "clavicle", "shoulder"]),
    ("upper arm", &["upperarm", "arm", "humerus", "shoulder"]),
    ("lower arm", &["lowerarm", "forearm", "elbow"]),
    ("hand", &["hand", "wrist"]),
    ("upper leg", &["upleg", "upperleg", "thigh", "hip"]),
    ("lower leg", &["lowerleg", "leg", "knee", "shin", "calf"]),
    ("foot", &["foot", "ankle"]),
    ("toes", &["toes", "toebase", "toe"]),
];

/// `(side, word)` readings of a joint name, e.g. `mixamorig:LeftUpLeg` →
/// `(Left, "upleg")`, `Shoulder_L` → `(Left, "shoulder")`, `Hips` →
/// `(None, "hips")`.
fn readings(name: &str) -> Vec<(Option<Side>, String)> {
    let local = name.rsplit(':').next().unwrap_or(name);
    let word: String = local
        .chars()
        .filter(|c| c.is_alphanumeric())
        .flat_map(char::to_lowercase)
        .collect();
    let mut out = vec![(None, word.clone())];
    for (side, tags) in [(Side::Left, ["left", "l"]), (Side::Right, ["right", "r"])] {
        for tag in tags {
            if let Some(rest) = word.strip_prefix(tag) {
                out.push((Some(side), rest.to_string()));
            }
            if let Some(rest) = word.strip_suffix(tag) {
                out.push((Some(side), rest.to_string()));
            }
        }
    }
    out
}

/// Which of `names` plays each body part (`"left upper leg"`, ...).
fn assign(names: &[String]) -> Vec<(String, usize)> {
    let parsed: Vec<Vec<(Option<Side>, String)>> = names.iter().map(|n| readings(n)).collect();
    let mut used = vec![false; names.len()];
    let mut out = Vec::new();
    let mut pick = |part: String, side: Option<Side>, aliases: &[&str]| {
        for alias in aliases {
            let found = (0..names.len())
                .find(|&i| !used[i] && parsed[i].iter().any(|(s, w)| *s == side && w == alias));
            if let Some(i) = found {
                used[i] = true;
                out.push((part, i));
                return;
            }
        }
    };
    for (part, aliases) in CENTRE {
        pick(part.to_string(), None, aliases);
    }
    for side in [Side::Left, Side::Right] {
        for (part, aliases) in SIDED {
            let label = format!(
                "{} {part}",
                if side == Side::Left { "left" } else { "right" }
            );
            pick(label, Some(side), aliases);
        }
    }
    out
}

/// How a clip's joints stand in for a filter's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JointMapping {
    /// `(filter joint, clip joint)` for every filter joint found.
    pub pairs: Vec<(String, String)>,
    /// Filter joints the clip has no counterpart for.
    pub unmapped: Vec<String>,
}

impl JointMapping {
    /// Every filter joint found under its own name.
    pub fn is_identity(&self) -> bool {
        self.unmapped.is_empty() && self.pairs.iter().all(|(a, b)| a == b)
    }
}

/// Maps the filter's motion root and layout joints onto `clip_joints`.
pub fn map_joints(filter_joints: &[String], clip_joints: &[String]) -> JointMapping {
    let mut pairs = Vec::new();
    let mut pending = Vec::new();
    for name in filter_joints {
        if clip_joints.contains(name) {
            pairs.push((name.clone(), name.clone()));
        } else {
            pending.push(name.clone());
        }
    }
    let free: Vec<String> = clip_joints
        .iter()
        .filter(|c| !filter_joints.contains(c))
        .cloned()
        .collect();
    let clip_parts = assign(&free);
    let filter_parts = assign(filter_joints);
    let mut unmapped = Vec::new();
    for name in pending {
        let part = filter_parts
            .iter()
            .find(|(_, i)| filter_joints[*i] == name)
            .map(|(p, _)| p);
        let partner = part.and_then(|p| clip_parts.iter().find(|(q, _)| q == p));
        match partner {
            Some((_, i)) => pairs.push((name, free[*i].clone())),
            None => unmapped.push(name),
        }
    }
    JointMapping { pairs, unmapped }
}

/// [`map_joints`] for a clip's skeleton onto `expected` (a filter's motion
/// root first, then its layout: `codec::page::expected_joints`).
pub fn map_clip_joints(expected: &[String], clip: &Clip) -> JointMapping {
    let names: Vec<String> = clip
        .skeleton
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    map_joints(expected, &names)
}

/// A copy of `clip` whose mapped joints carry the filter's names, so the
/// filter finds them (channels, offsets and motion are untouched).
pub fn rename_for_filter(clip: &Clip, mapping: &JointMapping) -> Clip {
    let mut out = clip.clone();
    for joint in &mut out.skeleton.joints {
        if let Some((filter_name, _)) = mapping.pairs.iter().find(|(_, c)| *c == joint.name) {
            joint.name = filter_name.clone();
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &str) -> Vec<String> {
        list.split_whitespace().map(String::from).collect()
    }

    const BANDAI: &str = "Hips Spine Chest Neck Head Shoulder_L UpperArm_L LowerArm_L Hand_L \
        Shoulder_R UpperArm_R LowerArm_R Hand_R UpperLeg_L LowerLeg_L Foot_L Toes_L \
        UpperLeg_R LowerLeg_R Foot_R Toes_R";

    fn partner<'a>(m: &'a JointMapping, filter_joint: &str) -> Option<&'a str> {
        m.pairs
            .iter()
            .find(|(f, _)| f == filter_joint)
            .map(|(_, c)| c.as_str())
    }

    #[test]
    fn mixamo_names_map_onto_the_bandai_layout() {
        let clip = names(
            "mixamorig:Hips mixamorig:Spine mixamorig:Spine1 mixamorig:Spine2 mixamorig:Neck \
             mixamorig:Head mixamorig:LeftShoulder mixamorig:LeftArm mixamorig:LeftForeArm \
             mixamorig:LeftHand mixamorig:RightShoulder mixamorig:RightArm mixamorig:RightForeArm \
             mixamorig:RightHand mixamorig:LeftUpLeg mixamorig:LeftLeg mixamorig:LeftFoot \
             mixamorig:LeftToeBase mixamorig:RightUpLeg mixamorig:RightLeg mixamorig:RightFoot \
             mixamorig:RightToeBase",
        );
        let m = map_joints(&names(BANDAI), &clip);
        assert!(m.unmapped.is_empty(), "{:?}", m.unmapped);
        assert_eq!(partner(&m, "Hips"), Some("mixamorig:Hips"));
        assert_eq!(partner(&m, "Chest"), Some("mixamorig:Spine2"));
        assert_eq!(partner(&m, "Shoulder_L"), Some("mixamorig:LeftShoulder"));
        assert_eq!(partner(&m, "UpperArm_L"), Some("mixamorig:LeftArm"));
        assert_eq!(partner(&m, "UpperLeg_R"), Some("mixamorig:RightUpLeg"));
        assert_eq!(partner(&m, "Toes_R"), Some("mixamorig:RightToeBase"));
    }

    #[test]
    fn collar_and_hip_dialects_map_and_missing_joints_are_listed() {
        let clip = names(
            "hip Chest Chest2 LeftCollar LeftShoulder LeftElbow LeftWrist RightCollar \
             RightShoulder RightElbow RightWrist Neck Head LeftHip LeftKnee LeftAnkle \
             RightHip RightKnee RightAnkle",
        );
        let m = map_joints(&names(BANDAI), &clip);
        assert_eq!(partner(&m, "Hips"), Some("hip"));
        assert_eq!(partner(&m, "Shoulder_L"), Some("LeftCollar"));
        assert_eq!(partner(&m, "UpperArm_L"), Some("LeftShoulder"));
        assert_eq!(partner(&m, "UpperLeg_L"), Some("LeftHip"));
        assert_eq!(partner(&m, "LowerLeg_R"), Some("RightKnee"));
        assert_eq!(partner(&m, "Chest"), Some("Chest"));
        // No toes in this dialect; its Chest2 is not a spine.
        assert_eq!(m.unmapped, names("Spine Toes_L Toes_R"));
    }

    #[test]
    fn identical_skeletons_map_to_themselves() {
        let m = map_joints(&names(BANDAI), &names(BANDAI));
        assert!(m.is_identity());
        let m = map_joints(&names("Hips pelvis_extra"), &names("pelvis"));
        assert_eq!(partner(&m, "Hips"), Some("pelvis"));
        assert_eq!(m.unmapped, names("pelvis_extra"));
    }
}
