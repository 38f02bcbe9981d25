//! Which joints the pose vector holds, and which joint is the motion root.

use super::FeatureError;
use crate::motion::kinematics::local_transform;
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;

/// Largest local rotation, in degrees, of a joint that counts as still
/// when the motion root is picked. Principle: the threshold sits far above
/// capture and export noise (a fixed root carries 1e-4° of it, six-digit
/// BVH text rounds to 1e-6°) and far below any rotation that means
/// something (a turn or tilt of a body is degrees): 0.01° tilts a 1 m
/// limb by 0.17 mm. Skipping a still joint loses nothing either way: its
/// rotation stays in the motion root's world transform (`world_from_parent`)
/// and the inverse writes its channels back from the template.
pub const STILL_ROTATION_DEG: f64 = 0.01;

/// Which joints the pose vector holds, three exp-map dimensions each.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseLayout {
    /// The joint that carries heading and path.
    pub motion_root: usize,
    /// The motion root's ancestors, outermost first (identity rotation in
    /// every frame); their channels are copied from the template.
    pub root_ancestors: Vec<usize>,
    /// Whether dimensions `0..3` are the motion root's tilt.
    pub include_root_tilt: bool,
    /// Every other joint with at least one rotation channel, in file order.
    pub joints: Vec<usize>,
}

impl PoseLayout {
    /// Picks the motion root as the module doc describes and lists the rest.
    /// A clip without frames has no evidence of rotation, so the descent
    /// runs down to the first joint with several children (or none): give
    /// layouts for training sets from clips with frames, and compare them
    /// with `==` before mixing clips.
    pub fn for_clip(clip: &Clip, include_root_tilt: bool) -> Result<PoseLayout, FeatureError> {
        let skeleton = &clip.skeleton;
        let Some(mut root) = skeleton.roots().next() else {
            return Err(FeatureError::EmptySkeleton {
                clip: clip.name.clone(),
            });
        };
        let mut root_ancestors = Vec::new();
        loop {
            let mut children = skeleton.children(root);
            let (Some(only), None) = (children.next(), children.next()) else {
                break;
            };
            if !stays_still(clip, root) {
                break;
            }
            root_ancestors.push(root);
            root = only;
        }
        Ok(PoseLayout::below(
            skeleton,
            root,
            root_ancestors,
            include_root_tilt,
        ))
    }

    /// The layout with the motion root given by name (a filter's, or the
    /// one a training set agreed on): the joint must be the skeleton's
    /// first root or on its chain of only children below it. The joints
    /// above it are skipped whether or not they rotate: their rotation
    /// stays in the root's world transform, so the features are exact.
    pub fn with_motion_root(
        clip: &Clip,
        include_root_tilt: bool,
        name: &str,
    ) -> Result<PoseLayout, FeatureError> {
        let skeleton = &clip.skeleton;
        let Some(mut root) = skeleton.roots().next() else {
            return Err(FeatureError::EmptySkeleton {
                clip: clip.name.clone(),
            });
        };
        let mut root_ancestors = Vec::new();
        while skeleton.joints[root].name != name {
            let mut children = skeleton.children(root);
            let (Some(only), None) = (children.next(), children.next()) else {
                return Err(FeatureError::MotionRoot {
                    clip: clip.name.clone(),
                    root: name.to_string(),
                });
            };
            root_ancestors.push(root);
            root = only;
        }
        Ok(PoseLayout::below(
            skeleton,
            root,
            root_ancestors,
            include_root_tilt,
        ))
    }

    /// The layout with `root` as motion root: every other joint with a
    /// rotation channel, in file order, except the root's ancestors.
    fn below(
        skeleton: &Skeleton,
        root: usize,
        root_ancestors: Vec<usize>,
        include_root_tilt: bool,
    ) -> PoseLayout {
        let joints = (0..skeleton.joints.len())
            .filter(|&j| j != root && !root_ancestors.contains(&j))
            .filter(|&j| skeleton.joints[j].channels.iter().any(|c| c.is_rotation()))
            .collect();
        PoseLayout {
            motion_root: root,
            root_ancestors,
            include_root_tilt,
            joints,
        }
    }

    /// Dimensions of one pose vector.
    pub fn dim(&self) -> usize {
        3 * (self.joints.len() + usize::from(self.include_root_tilt))
    }

    /// First pose dimension of joint slot `slot` (an index into `joints`).
    pub(crate) fn joint_offset(&self, slot: usize) -> usize {
        3 * (slot + usize::from(self.include_root_tilt))
    }

    /// A name per dimension, e.g. `Hips.tilt.x`, `Spine.y`, for reports and UI.
    pub fn dim_names(&self, skeleton: &Skeleton) -> Vec<String> {
        let mut names = Vec::with_capacity(self.dim());
        let mut push = |base: String| names.extend(["x", "y", "z"].map(|a| format!("{base}.{a}")));
        if self.include_root_tilt {
            push(format!("{}.tilt", skeleton.joints[self.motion_root].name));
        }
        for &j in &self.joints {
            push(skeleton.joints[j].name.clone());
        }
        names
    }
}

/// True when `joint`'s local rotation stays within [`STILL_ROTATION_DEG`]
/// of the identity in every frame (a joint without rotation channels never
/// rotates; its translation does not count).
fn stays_still(clip: &Clip, joint: usize) -> bool {
    let j = &clip.skeleton.joints[joint];
    if !j.channels.iter().any(|c| c.is_rotation()) {
        return true;
    }
    let limit = STILL_ROTATION_DEG.to_radians();
    (0..clip.frame_count()).all(|f| {
        let row = clip.frame(f);
        let values = row
            .get(j.first_channel..j.first_channel + j.channels.len())
            .unwrap_or(&[]);
        local_transform(j, values).rotation.angle() <= limit
    })
}
