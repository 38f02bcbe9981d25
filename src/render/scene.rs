//! What the preview shows in one frame: the input clip and, when there is
//! one, the filtered output, overlaid in one view or side by side in two
//! panes, each with the ground grid and optional root trails. Pure: the
//! player hands the panes to the GPU, tests count their vertices.
//!
//! Side by side splits the canvas into two viewports that share one orbit
//! camera (framed for half the width), so a drag turns both alike and the
//! two skeletons stay comparable pose for pose.
//!
//! Following (the default): the camera's target is relative to the
//! figure's ground point ([`PoseTrack::follow_point`]) and is framed on the
//! figure's own extent ([`figure_bounds`]), so a walker that crosses the
//! room stays in view at the size of its body, whatever the user orbited,
//! panned or zoomed. Each pane follows its own figure.

use super::camera::OrbitCamera;
use super::geometry::{
    clip_from_world, ground_grid, push_point_squares, push_segment_quads, Aabb, LineStyle, Vertex,
    Viewport, PALETTE,
};
use super::track::{PoseTrack, PoseView};

/// Colours of one skeleton (sRGB, 0..1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkeletonColors {
    pub bone: [f32; 4],
    pub joint: [f32; 4],
    pub trail: [f32; 4],
}

/// The input keeps the original palette (the first e2e test counts it).
pub const INPUT_COLORS: SkeletonColors = SkeletonColors {
    bone: PALETTE.bone,
    joint: PALETTE.joint,
    trail: [0.60, 0.35, 0.12, 1.0],
};

/// The filtered output: green bones, pink joints, far from every input
/// colour in each pixel check's tolerance (40 per channel).
pub const OUTPUT_COLORS: SkeletonColors = SkeletonColors {
    bone: [0.47, 0.86, 0.35, 1.0],
    joint: [0.90, 0.31, 0.78, 1.0],
    trail: [0.25, 0.50, 0.20, 1.0],
};

/// The "real take" ghost: a pale lilac at 40 % opacity, drawn before
/// (under) the skeletons it is compared with.
pub const GHOST_COLORS: SkeletonColors = SkeletonColors {
    bone: [0.78, 0.74, 1.0, 0.4],
    joint: [0.78, 0.74, 1.0, 0.4],
    trail: [0.78, 0.74, 1.0, 0.25],
};

/// A foot joint in contact: a yellow square over the joint, larger than
/// the joint's own, far from every skeleton colour.
pub const CONTACT_COLOR: [f32; 4] = [1.0, 0.93, 0.15, 1.0];
const CONTACT_SIZE: f64 = 2.4;

/// Which skeleton a pane draws: its colours and what it gets (the output
/// anchors the ghost; the ghost gets no trail, marks or camera).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Figure {
    Input,
    Output,
    Ghost,
}

impl Figure {
    fn colors(self) -> &'static SkeletonColors {
        match self {
            Figure::Input => &INPUT_COLORS,
            Figure::Output => &OUTPUT_COLORS,
            Figure::Ghost => &GHOST_COLORS,
        }
    }
}

/// Trails are thinner than bones so they never read as a limb.
const TRAIL_WIDTH_PX: f64 = 2.5;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    Overlay,
    SideBySide,
}

impl Layout {
    /// `"overlay"` or `"side"` (the page's names).
    pub fn parse(text: &str) -> Option<Layout> {
        match text {
            "overlay" => Some(Layout::Overlay),
            "side" | "side-by-side" => Some(Layout::SideBySide),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Layout::Overlay => "overlay",
            Layout::SideBySide => "side",
        }
    }
}

/// A rectangle of the canvas in device pixels, origin top left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaneRect {
    pub x_px: f64,
    pub y_px: f64,
    pub width_px: f64,
    pub height_px: f64,
}

/// One viewport's triangles, in that viewport's NDC.
#[derive(Clone, Debug, PartialEq)]
pub struct Pane {
    pub rect: PaneRect,
    pub vertices: Vec<Vertex>,
}

/// One skeleton to draw: its track and the frame on show.
#[derive(Clone, Copy, Debug)]
pub struct Shown<'a> {
    pub track: &'a PoseTrack,
    pub frame: usize,
}

/// The canvas layout for `layout` with or without an output: side by side
/// only splits when there is a second skeleton.
pub fn pane_rects(layout: Layout, has_output: bool, canvas: &Viewport) -> Vec<PaneRect> {
    let full = PaneRect {
        x_px: 0.0,
        y_px: 0.0,
        width_px: canvas.width_px,
        height_px: canvas.height_px,
    };
    if layout == Layout::SideBySide && has_output {
        let half = (canvas.width_px / 2.0).floor();
        vec![
            PaneRect {
                width_px: half,
                ..full
            },
            PaneRect {
                x_px: half,
                width_px: canvas.width_px - half,
                ..full
            },
        ]
    } else {
        vec![full]
    }
}

/// The box auto-framing fits: both skeletons over all their frames.
pub fn scene_bounds(input: &PoseTrack, output: Option<&PoseTrack>) -> Aabb {
    let mut bounds = input.bounds;
    if let Some(out) = output.filter(|o| !o.bounds.is_empty()) {
        bounds.include(&out.bounds.min);
        bounds.include(&out.bounds.max);
    }
    bounds
}

/// The box a following camera fits: both figures' extents about their
/// ground points over all their frames.
pub fn figure_bounds(input: &PoseTrack, output: Option<&PoseTrack>) -> Aabb {
    let mut bounds = input.figure_bounds;
    if let Some(out) = output.filter(|o| !o.figure_bounds.is_empty()) {
        bounds.include(&out.figure_bounds.min);
        bounds.include(&out.figure_bounds.max);
    }
    bounds
}

/// The aspect ratio the camera should be framed for.
pub fn framing_aspect(layout: Layout, has_output: bool, canvas: &Viewport) -> f64 {
    let rect = pane_rects(layout, has_output, canvas)[0];
    rect.width_px / rect.height_px.max(1.0)
}

/// Options for [`scene_panes`].
#[derive(Clone, Copy, Debug)]
pub struct SceneOptions<'a> {
    pub layout: Layout,
    pub trails: bool,
    /// The camera's target is relative to each pane's figure (see the
    /// module doc); off, it is in world space.
    pub follow: bool,
    pub style: &'a LineStyle,
    /// Joints (of the input's skeleton, which the output shares) marked
    /// as in contact in the frame on show.
    pub marked_joints: &'a [usize],
    /// A real styled take drawn faintly under the output, its ground
    /// point on the output's (pose against pose, wherever it walked).
    pub ghost: Option<Shown<'a>>,
}

/// Every pane of one frame: grid, trails, bones, joints, back to front.
pub fn scene_panes(
    input: Shown<'_>,
    output: Option<Shown<'_>>,
    camera: &OrbitCamera,
    canvas: &Viewport,
    options: &SceneOptions<'_>,
) -> Vec<Pane> {
    let bounds = scene_bounds(input.track, output.map(|o| o.track));
    let rects = pane_rects(options.layout, output.is_some(), canvas);
    let mut groups: Vec<Vec<(Shown<'_>, Figure)>> = vec![vec![(input, Figure::Input)]];
    if let Some(out) = output {
        // The ghost goes first in the output's pane: drawn under it.
        let ghost = options.ghost.map(|g| (g, Figure::Ghost));
        if rects.len() == 2 {
            groups.push(ghost.into_iter().chain([(out, Figure::Output)]).collect());
        } else {
            groups[0].splice(0..0, ghost);
            groups[0].push((out, Figure::Output));
        }
    }
    rects
        .into_iter()
        .zip(groups)
        .map(|(rect, shown)| {
            let viewport = Viewport {
                width_px: rect.width_px.max(1.0),
                height_px: rect.height_px.max(1.0),
            };
            let mut camera = *camera;
            if options.follow {
                // The pane's own skeleton, not the ghost under it.
                let (first, _) = shown
                    .iter()
                    .find(|(_, f)| *f != Figure::Ghost)
                    .unwrap_or(&shown[0]);
                camera.target_world += first.track.follow_point(first.frame).coords;
            }
            Pane {
                rect,
                vertices: pane_vertices(&shown, &bounds, &camera, &viewport, options),
            }
        })
        .collect()
}

fn pane_vertices(
    shown: &[(Shown<'_>, Figure)],
    bounds: &Aabb,
    camera: &OrbitCamera,
    viewport: &Viewport,
    options: &SceneOptions<'_>,
) -> Vec<Vertex> {
    let m = clip_from_world(&camera.camera(), viewport.aspect());
    let style = options.style;
    let mut out = Vec::new();
    push_segment_quads(
        &mut out,
        &ground_grid(bounds),
        &m,
        viewport,
        style.grid_width_px,
        PALETTE.grid,
    );
    if options.trails && !bounds.is_empty() {
        for (s, figure) in shown.iter().filter(|(_, f)| *f != Figure::Ghost) {
            let trail = s.track.root_trail(bounds.min.y);
            let color = figure.colors().trail;
            push_segment_quads(&mut out, &trail, &m, viewport, TRAIL_WIDTH_PX, color);
        }
    }
    // The ghost stands where the output stands, frame by frame.
    let anchor = shown
        .iter()
        .find(|(_, f)| *f == Figure::Output)
        .map(|(s, _)| s.track.follow_point(s.frame));
    for &(s, figure) in shown {
        let Some(pose) = s.track.pose(s.frame) else {
            continue;
        };
        let ghost = figure == Figure::Ghost;
        let shift = match (ghost, anchor) {
            (true, Some(a)) => a - s.track.follow_point(s.frame),
            _ => nalgebra::Vector3::zeros(),
        };
        push_skeleton(&mut out, &pose, shift, &m, viewport, style, figure.colors());
        if !ghost && !options.marked_joints.is_empty() {
            let marks: Vec<_> = options
                .marked_joints
                .iter()
                .filter_map(|&j| pose.joints_world.get(j).copied())
                .collect();
            push_point_squares(
                &mut out,
                &marks,
                &m,
                viewport,
                style.joint_size_px * CONTACT_SIZE,
                CONTACT_COLOR,
            );
        }
    }
    out
}

fn push_skeleton(
    out: &mut Vec<Vertex>,
    pose: &PoseView<'_>,
    shift: nalgebra::Vector3<f64>,
    m: &nalgebra::Matrix4<f64>,
    viewport: &Viewport,
    style: &LineStyle,
    colors: &SkeletonColors,
) {
    let mut bones = pose.bones();
    let mut joints = pose.shown_joints();
    if shift != nalgebra::Vector3::zeros() {
        bones.iter_mut().flatten().for_each(|p| *p += shift);
        joints.iter_mut().for_each(|p| *p += shift);
    }
    push_segment_quads(out, &bones, m, viewport, style.bone_width_px, colors.bone);
    push_point_squares(out, &joints, m, viewport, style.joint_size_px, colors.joint);
}

/// The output frame shown beside input frame `input_frame`: the one at the
/// same time, so an output retimed by the step-size ratio stays in step.
pub fn output_frame_for(input: &PoseTrack, input_frame: usize, output: &PoseTrack) -> usize {
    output.frame_at_time(input_frame as f64 * input.frame_time_secs)
}

#[cfg(test)]
#[path = "scene_tests.rs"]
mod tests;
