//! The joint hierarchy of a clip, exactly as a BVH file declares it.
//!
//! Joints are stored depth-first in file order, so every parent precedes its
//! children and a frame row lists channels joint by joint in this order.

use serde::{Deserialize, Serialize};

/// One of the six BVH channel kinds. Rotation channels are radians inside
/// the crate (the BVH edge converts degrees); position channels are in the
/// file's length units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    pub const ALL: [Channel; 6] = [
        Channel::Xposition,
        Channel::Yposition,
        Channel::Zposition,
        Channel::Xrotation,
        Channel::Yrotation,
        Channel::Zrotation,
    ];

    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }

    /// 0 for X, 1 for Y, 2 for Z.
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }

    /// The spelling BVH files use.
    pub fn bvh_name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// Case-insensitive, as several exporters write `XPOSITION` or `xrotation`.
    pub fn from_bvh_name(name: &str) -> Option<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.bvh_name().eq_ignore_ascii_case(name))
    }
}

/// One joint (a `ROOT` or `JOINT` block).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    /// Index of the parent joint; `None` for a root (a file may have several).
    pub parent: Option<usize>,
    /// `OFFSET`: the joint's origin in its parent's frame, in file units.
    pub offset: [f64; 3],
    /// The joint's channels in declared order (0 to 6 of them).
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel in a frame row.
    pub first_channel: usize,
    /// `End Site` offset in this joint's frame, if the joint has one.
    pub end_site: Option<[f64; 3]>,
}

impl Joint {
    /// The rotation channels in declared order: BVH applies them left to
    /// right as intrinsic rotations, `parent_from_joint = R(c0) R(c1) R(c2)`.
    pub fn rotation_order(&self) -> Vec<Channel> {
        self.channels
            .iter()
            .copied()
            .filter(|c| c.is_rotation())
            .collect()
    }

    /// Where `channel` sits in a frame row, if the joint has it.
    pub fn channel_index(&self, channel: Channel) -> Option<usize> {
        self.channels
            .iter()
            .position(|&c| c == channel)
            .map(|i| self.first_channel + i)
    }
}

/// The whole hierarchy.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Skeleton {
    pub joints: Vec<Joint>,
}

impl Skeleton {
    /// Values per frame row.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Why this skeleton could not have come from the BVH parser, if it
    /// could not: a parent that does not precede its joint, a joint with
    /// more than six channels, or a `first_channel` other than the sum of
    /// the channels before it. For skeletons that arrive as data (JSON
    /// from a Worker or a page) before code that indexes rows by them.
    pub fn layout_error(&self) -> Option<String> {
        let mut first = 0;
        for (i, joint) in self.joints.iter().enumerate() {
            if joint.parent.is_some_and(|p| p >= i) {
                return Some(format!(
                    "joint {i} ({}) has a parent that does not precede it",
                    joint.name
                ));
            }
            if joint.channels.len() > 6 {
                return Some(format!(
                    "joint {i} ({}) has {} channels",
                    joint.name,
                    joint.channels.len()
                ));
            }
            if joint.first_channel != first {
                return Some(format!(
                    "joint {i} ({}) starts at channel {}, expected {first}",
                    joint.name, joint.first_channel
                ));
            }
            first += joint.channels.len();
        }
        None
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.parent.is_none())
            .map(|(i, _)| i)
    }

    pub fn children(&self, parent: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, j)| j.parent == Some(parent))
            .map(|(i, _)| i)
    }

    pub fn names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }
}
