//! A clip's poses in world space, computed once, for drawing.
//!
//! The preview redraws the filtered output on every α change, so building a
//! track must be cheap: one reused [`Pose`] buffer, two flat arrays, no
//! allocation per frame (the `preview_track` bench workload times 1,000
//! frames of 22 joints).

use super::geometry::Aabb;
use crate::features::PoseLayout;
use crate::motion::kinematics::{pose_into, Pose};
use crate::motion::Clip;
use nalgebra::Point3;

/// Every frame's joint and end-site positions, frame-major.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseTrack {
    pub parents: Vec<Option<usize>>,
    pub frame_time_secs: f64,
    frame_count: usize,
    /// `frame * joints + joint`.
    joints_world: Vec<Point3<f64>>,
    /// `frame * joints + joint`; `None` where the joint has no end site.
    end_sites_world: Vec<Option<Point3<f64>>>,
    /// The drawn joints over every frame: what a still camera fits.
    pub bounds: Aabb,
    /// The drawn joints relative to the figure's ground point
    /// ([`PoseTrack::follow_point`]) over every frame: what a camera that
    /// follows the figure fits, however far the figure travels.
    pub figure_bounds: Aabb,
    /// Per joint, whether it is drawn. The motion root's ancestors are not:
    /// they only carry translation (a BVH root left at the floor origin
    /// while the hips carry the motion), and drawn they add a long bone
    /// from the origin and a box that dwarfs the figure.
    shown: Vec<bool>,
    /// The motion root (`features::PoseLayout`): its path is the trail and
    /// what the camera follows.
    root: Option<usize>,
}

/// One frame of a track, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct PoseView<'a> {
    pub parents: &'a [Option<usize>],
    pub joints_world: &'a [Point3<f64>],
    pub end_sites_world: &'a [Option<Point3<f64>>],
    /// Per joint, whether it is drawn (see [`PoseTrack`]).
    pub shown: &'a [bool],
}

impl PoseView<'_> {
    /// Bones between drawn joints and to their end sites.
    pub fn bones(&self) -> Vec<[Point3<f64>; 2]> {
        let shown = |j: usize| self.shown.get(j).copied().unwrap_or(true);
        let to_parent = self.parents.iter().enumerate().filter_map(|(i, parent)| {
            let parent = (*parent)?;
            (shown(i) && shown(parent))
                .then(|| Some([*self.joints_world.get(parent)?, *self.joints_world.get(i)?]))?
        });
        let to_end = self
            .end_sites_world
            .iter()
            .enumerate()
            .filter_map(|(i, end)| {
                shown(i).then(|| Some([*self.joints_world.get(i)?, (*end)?]))?
            });
        to_parent.chain(to_end).collect()
    }

    /// The drawn joints' positions.
    pub fn shown_joints(&self) -> Vec<Point3<f64>> {
        self.joints_world
            .iter()
            .enumerate()
            .filter(|(j, _)| self.shown.get(*j).copied().unwrap_or(true))
            .map(|(_, p)| *p)
            .collect()
    }
}

impl PoseTrack {
    /// Forward kinematics of every frame of `clip`.
    pub fn from_clip(clip: &Clip) -> PoseTrack {
        let mut track = PoseTrack {
            parents: Vec::new(),
            frame_time_secs: clip.frame_time_secs,
            frame_count: 0,
            joints_world: Vec::new(),
            end_sites_world: Vec::new(),
            bounds: Aabb::default(),
            figure_bounds: Aabb::default(),
            shown: Vec::new(),
            root: None,
        };
        track.refill(clip, &mut Pose::with_capacity_for(&clip.skeleton));
        track
    }

    /// [`PoseTrack::from_clip`] into this track's buffers, `pose` the
    /// per-frame scratch: no allocation once the buffers have the size
    /// (the α slider refills the output track on every move).
    pub fn refill(&mut self, clip: &Clip, pose: &mut Pose) {
        let joints = clip.skeleton.joints.len();
        let frames = clip.frame_count();
        self.joints_world.clear();
        self.end_sites_world.clear();
        self.joints_world.reserve(frames * joints);
        self.end_sites_world.reserve(frames * joints);
        for frame in 0..frames {
            pose_into(clip, frame, pose);
            self.joints_world.extend(
                pose.world_from_joint
                    .iter()
                    .map(|t| Point3::from(t.translation.vector)),
            );
            self.end_sites_world
                .extend_from_slice(&pose.end_site_positions);
        }
        self.parents.clear();
        self.parents
            .extend(clip.skeleton.joints.iter().map(|j| j.parent));
        self.frame_time_secs = clip.frame_time_secs;
        self.frame_count = frames;
        // The layout's descent reads only the root chain's channels: cheap
        // beside the forward kinematics above.
        let layout = PoseLayout::for_clip(clip, false).ok();
        self.root = layout.as_ref().map(|l| l.motion_root);
        self.shown.clear();
        self.shown.resize(joints, true);
        for &a in layout.iter().flat_map(|l| &l.root_ancestors) {
            self.shown[a] = false;
        }
        let mut bounds = Aabb::default();
        let mut figure_bounds = Aabb::default();
        for frame in 0..frames {
            let ground = self.follow_point(frame).coords;
            let range = frame * joints..(frame + 1) * joints;
            let points = self.joints_world[range.clone()]
                .iter()
                .zip(&self.shown)
                .filter(|(_, &shown)| shown)
                .map(|(p, _)| p)
                .chain(self.end_sites_world[range].iter().flatten());
            for p in points {
                bounds.include(p);
                figure_bounds.include(&(p - ground));
            }
        }
        self.bounds = bounds;
        self.figure_bounds = figure_bounds;
    }

    /// The motion root's point on the ground plane (`y = 0`) at `frame`
    /// (clamped): a following camera's target moves with it. The origin
    /// for an empty track.
    pub fn follow_point(&self, frame: usize) -> Point3<f64> {
        let (Some(root), Some(last)) = (self.root, self.frame_count.checked_sub(1)) else {
            return Point3::origin();
        };
        let p = self.joints_world[frame.min(last) * self.joint_count() + root];
        if p.iter().all(|c| c.is_finite()) {
            Point3::new(p.x, 0.0, p.z)
        } else {
            Point3::origin()
        }
    }

    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    pub fn joint_count(&self) -> usize {
        self.parents.len()
    }

    pub fn duration_secs(&self) -> f64 {
        self.frame_count as f64 * self.frame_time_secs
    }

    /// Frame `frame`, clamped to the track; `None` for an empty track.
    pub fn pose(&self, frame: usize) -> Option<PoseView<'_>> {
        let last = self.frame_count.checked_sub(1)?;
        let j = self.joint_count();
        let range = frame.min(last) * j..(frame.min(last) + 1) * j;
        Some(PoseView {
            parents: &self.parents,
            joints_world: &self.joints_world[range.clone()],
            end_sites_world: &self.end_sites_world[range],
            shown: &self.shown,
        })
    }

    /// The frame showing at `time_secs` into the clip (clamped, not looped).
    pub fn frame_at_time(&self, time_secs: f64) -> usize {
        let index = (time_secs / self.frame_time_secs + 1e-9).floor();
        if index.is_finite() && index > 0.0 {
            (index as usize).min(self.frame_count.saturating_sub(1))
        } else {
            0
        }
    }

    /// The root's path on the ground plane `y = ground_y`, one segment per
    /// frame step: a trail on the floor reads as a path at any camera pitch.
    pub fn root_trail(&self, ground_y: f64) -> Vec<[Point3<f64>; 2]> {
        let Some(root) = self.root else {
            return Vec::new();
        };
        let j = self.joint_count();
        let on_ground = |f: usize| {
            let p = self.joints_world[f * j + root];
            Point3::new(p.x, ground_y, p.z)
        };
        (1..self.frame_count)
            .map(|f| [on_ground(f - 1), on_ground(f)])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, DEMO_CATALOG};
    use crate::motion::kinematics::pose_at;

    fn walker() -> Clip {
        let (content, style) = DEMO_CATALOG[0];
        demo_clip(content, style, 2)
    }

    #[test]
    fn track_poses_equal_per_frame_forward_kinematics() {
        let clip = walker();
        let track = PoseTrack::from_clip(&clip);
        assert_eq!(track.frame_count(), clip.frame_count());
        for frame in [0, 7, clip.frame_count() - 1] {
            let expected = pose_at(&clip, frame);
            let view = track.pose(frame).unwrap();
            for (a, b) in view.joints_world.iter().zip(expected.joint_positions()) {
                assert!((a - b).norm() < 1e-12, "frame {frame}");
            }
            assert_eq!(view.end_sites_world, &expected.end_site_positions[..]);
        }
    }

    #[test]
    fn a_refilled_track_equals_a_fresh_one_and_keeps_its_buffers() {
        let long = walker();
        let (content, style) = DEMO_CATALOG[1];
        let other = demo_clip(content, style, 1);
        let mut track = PoseTrack::from_clip(&long);
        let capacity = track.joints_world.capacity();
        let at = track.joints_world.as_ptr();
        let mut pose = Pose::with_capacity_for(&other.skeleton);
        track.refill(&other, &mut pose);
        assert_eq!(track, PoseTrack::from_clip(&other));
        assert!(other.frame_count() <= long.frame_count());
        assert_eq!(track.joints_world.capacity(), capacity, "no reallocation");
        assert_eq!(track.joints_world.as_ptr(), at, "the same buffer");
    }

    #[test]
    fn track_bounds_hold_every_joint_of_every_frame() {
        let track = PoseTrack::from_clip(&walker());
        for frame in 0..track.frame_count() {
            for p in track.pose(frame).unwrap().joints_world {
                for axis in 0..3 {
                    assert!(p[axis] >= track.bounds.min[axis] - 1e-12);
                    assert!(p[axis] <= track.bounds.max[axis] + 1e-12);
                }
            }
        }
    }

    #[test]
    fn frame_at_time_floors_and_clamps() {
        let track = PoseTrack::from_clip(&walker());
        let ft = track.frame_time_secs;
        assert_eq!(track.frame_at_time(0.0), 0);
        assert_eq!(track.frame_at_time(-1.0), 0);
        assert_eq!(track.frame_at_time(3.0 * ft), 3);
        assert_eq!(track.frame_at_time(3.5 * ft), 3);
        assert_eq!(track.frame_at_time(1e9), track.frame_count() - 1);
        assert_eq!(track.frame_at_time(f64::NAN), 0);
    }

    #[test]
    fn root_trail_follows_the_root_on_the_ground() {
        let clip = walker();
        let track = PoseTrack::from_clip(&clip);
        let trail = track.root_trail(-5.0);
        assert_eq!(trail.len(), clip.frame_count() - 1);
        let root_last = pose_at(&clip, clip.frame_count() - 1).world_from_joint[0];
        let end = trail.last().unwrap()[1];
        assert_eq!(end.y, -5.0);
        assert!((end.x - root_last.translation.x).abs() < 1e-12);
        assert!((end.z - root_last.translation.z).abs() < 1e-12);
    }

    #[test]
    fn an_empty_clip_gives_an_empty_track() {
        let mut clip = walker();
        clip.values.clear();
        let track = PoseTrack::from_clip(&clip);
        assert_eq!(track.frame_count(), 0);
        assert!(track.pose(0).is_none());
        assert!(track.root_trail(0.0).is_empty());
        assert!(track.bounds.is_empty());
    }

    /// A BVH root left at the origin (all channels zero) whose child, the
    /// hips, walks 4 m along x: the Bandai Namco files' shape.
    fn anchored_walker() -> Clip {
        let mut text = String::from(
            "HIERARCHY\nROOT joint_Root\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\
             JOINT Hips\n {\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\
             JOINT Spine\n  {\n   OFFSET 0 50 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 60 0\n   }\n  }\n\
             JOINT Leg\n  {\n   OFFSET 0 -10 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 -80 0\n   }\n  }\n }\n}\n\
             MOTION\nFrames: 41\nFrame Time: 0.0333333\n",
        );
        for f in 0..41 {
            let x = 10.0 * f as f64;
            let swing = 20.0 * (f as f64 * 0.3).sin();
            text.push_str(&format!(
                "0 0 0 0 0 0 {x} 95 0 0 0 0 0 {swing} 0 0 {swing} 0\n"
            ));
        }
        crate::motion::bvh::parse_bytes("anchored.bvh", text.as_bytes())
            .unwrap()
            .clip
    }

    #[test]
    fn a_root_left_at_the_origin_is_not_drawn_nor_framed() {
        let track = PoseTrack::from_clip(&anchored_walker());
        let view = track.pose(20).unwrap();
        assert_eq!(view.shown, &[false, true, true, true]);
        // No bone from the origin to the hips: hips-spine, hips-leg and
        // their two end sites.
        assert_eq!(view.bones().len(), 4);
        assert_eq!(view.shown_joints().len(), 3);
        assert!(
            track.bounds.min.x >= -1e-9,
            "the origin root is not in the bounds"
        );
        assert!((track.bounds.max.y - 205.0).abs() < 1e-9);
        // The figure about its ground point: the body, not the 4 m path.
        let f = track.figure_bounds;
        let width = f.max.x - f.min.x;
        assert!(width < 60.0, "figure width {width} (the path is 400)");
        assert!((f.max.y - f.min.y - 200.0).abs() < 1.0, "{f:?}");
        assert!((track.follow_point(40).x - 400.0).abs() < 1e-9);
        assert_eq!(track.follow_point(40).y, 0.0);
        // The trail is the hips' path.
        let trail = track.root_trail(0.0);
        assert!((trail.last().unwrap()[1].x - 400.0).abs() < 1e-9);
    }
}
