//! Which joints the pose vector holds, and which joint is the motion root.

use super::FeatureError;
use crate::motion::Clip;
use crate::skeleton::Skeleton;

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
            if !never_rotates(clip, root) {
                break;
            }
            root_ancestors.push(root);
            root = only;
        }
        let joints = (0..skeleton.joints.len())
            .filter(|&j| j != root && !root_ancestors.contains(&j))
            .filter(|&j| skeleton.joints[j].channels.iter().any(|c| c.is_rotation()))
            .collect();
        Ok(PoseLayout {
            motion_root: root,
            root_ancestors,
            include_root_tilt,
            joints,
        })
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

/// True when every rotation channel of `joint` is zero in every frame (a
/// joint without rotation channels never rotates).
fn never_rotates(clip: &Clip, joint: usize) -> bool {
    let j = &clip.skeleton.joints[joint];
    (0..clip.frame_count()).all(|f| {
        let row = clip.frame(f);
        j.channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_rotation())
            .all(|(i, _)| row.get(j.first_channel + i).is_some_and(|&v| v == 0.0))
    })
}
