//! What the canvas shows, as plain triangles: pure, so it is tested natively.
//!
//! Projection happens here on the CPU: a frame is a few hundred vertices, and
//! keeping the maths out of the shader lets tests check framing and line
//! widths in pixels. Bones are quads of a fixed pixel width (thin GL lines
//! are one pixel on most WebGL implementations, too few for a robust pixel
//! check), joints are squares, and the ground grid is thin quads on the
//! clip's lowest plane.
//!
//! Conventions: world is the clip's frame (Y up, file units); clip space is
//! wgpu's, depth in [0, 1]; NDC x and y in [-1, 1], y up.

use nalgebra::{Matrix4, Perspective3, Point3, Vector2, Vector3, Vector4};

/// One vertex as the shader reads it: NDC position with depth, sRGB colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub position_ndc: [f32; 3],
    pub color_srgb: [f32; 4],
}

/// sRGB colours, 0..1. The e2e pixel check looks for `bone` and `joint`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Palette {
    pub background: [f32; 4],
    pub grid: [f32; 4],
    pub bone: [f32; 4],
    pub joint: [f32; 4],
}

pub const PALETTE: Palette = Palette {
    background: [0.071, 0.078, 0.094, 1.0],
    grid: [0.22, 0.25, 0.29, 1.0],
    bone: [0.95, 0.55, 0.16, 1.0],
    joint: [0.35, 0.78, 0.95, 1.0],
};

/// Sizes in CSS-independent device pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    pub bone_width_px: f64,
    pub joint_size_px: f64,
    pub grid_width_px: f64,
}

pub const LINE_STYLE: LineStyle = LineStyle {
    bone_width_px: 6.0,
    joint_size_px: 9.0,
    grid_width_px: 1.5,
};

/// The drawing surface in device pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    pub width_px: f64,
    pub height_px: f64,
}

impl Viewport {
    pub fn aspect(&self) -> f64 {
        self.width_px / self.height_px.max(1.0)
    }
}

/// An axis-aligned box in world units; starts empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Point3<f64>,
    pub max: Point3<f64>,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb {
            min: Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
            max: Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
        }
    }
}

impl Aabb {
    /// Grows the box to hold `p`; non-finite points are ignored so one bad
    /// frame cannot blow the camera away.
    pub fn include(&mut self, p: &Point3<f64>) {
        if p.iter().all(|c| c.is_finite()) {
            self.min = self.min.inf(p);
            self.max = self.max.sup(p);
        }
    }

    pub fn is_empty(&self) -> bool {
        (0..3).any(|i| self.min[i] > self.max[i])
    }

    pub fn center(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Radius of the bounding sphere around [`Aabb::center`].
    pub fn radius(&self) -> f64 {
        0.5 * (self.max - self.min).norm()
    }
}

/// A perspective camera looking at `target_world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye_world: Point3<f64>,
    pub target_world: Point3<f64>,
    pub fov_y_rad: f64,
    pub near: f64,
    pub far: f64,
}

const FOV_Y_RAD: f64 = 0.7;
/// Room left around the bounding sphere, so bones at the border stay whole.
const FRAMING_MARGIN: f64 = 1.1;

/// A camera that keeps the whole of `bounds` in view at `aspect`, looking
/// mostly from the side (+X, the walker's left) and a little from the front
/// and above, the view in which gait style reads best.
///
/// The bounding sphere of radius `r` fits when the eye is `r / sin(fov/2)`
/// away, `fov` being the narrower of the vertical and horizontal angles.
pub fn frame_camera(bounds: &Aabb, aspect: f64) -> Camera {
    let (center, radius) = if bounds.is_empty() {
        (Point3::origin(), 1.0)
    } else {
        (bounds.center(), bounds.radius().max(1e-3))
    };
    let fov_x_rad = 2.0 * ((FOV_Y_RAD / 2.0).tan() * aspect.max(1e-3)).atan();
    let fov_rad = FOV_Y_RAD.min(fov_x_rad);
    let distance = FRAMING_MARGIN * radius / (fov_rad / 2.0).sin();
    let direction = Vector3::new(1.0, 0.35, 0.55).normalize();
    Camera {
        eye_world: center + direction * distance,
        target_world: center,
        fov_y_rad: FOV_Y_RAD,
        near: (distance - 2.0 * radius).max(distance * 0.01),
        far: distance + 4.0 * radius,
    }
}

/// `clip_from_world = depth_01 * projection * view_from_world`, where
/// `depth_01` remaps nalgebra's OpenGL depth [-1, 1] to wgpu's [0, 1].
pub fn clip_from_world(camera: &Camera, aspect: f64) -> Matrix4<f64> {
    let view_from_world =
        Matrix4::look_at_rh(&camera.eye_world, &camera.target_world, &Vector3::y());
    let projection = Perspective3::new(aspect.max(1e-3), camera.fov_y_rad, camera.near, camera.far);
    #[rustfmt::skip]
    let depth_01 = Matrix4::new(
        1.0, 0.0, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, 0.5, 0.5,
        0.0, 0.0, 0.0, 1.0,
    );
    depth_01 * projection.to_homogeneous() * view_from_world
}

/// NDC of `p`, or `None` when it lies behind the eye.
pub fn project(clip_from_world: &Matrix4<f64>, p: &Point3<f64>) -> Option<Point3<f64>> {
    let clip: Vector4<f64> = clip_from_world * p.to_homogeneous();
    (clip.w > 1e-9 && clip.iter().all(|c| c.is_finite()))
        .then(|| Point3::new(clip.x / clip.w, clip.y / clip.w, clip.z / clip.w))
}

/// Bones as world segments: each joint to its parent, and each end site to
/// its joint. `joints_world[i]` is joint `i`'s origin.
pub fn bone_segments(
    parents: &[Option<usize>],
    joints_world: &[Point3<f64>],
    end_sites_world: &[Option<Point3<f64>>],
) -> Vec<[Point3<f64>; 2]> {
    let to_parent = parents.iter().enumerate().filter_map(|(i, parent)| {
        let parent = (*parent)?;
        Some([*joints_world.get(parent)?, *joints_world.get(i)?])
    });
    let to_end = end_sites_world
        .iter()
        .enumerate()
        .filter_map(|(i, end)| Some([*joints_world.get(i)?, (*end)?]));
    to_parent.chain(to_end).collect()
}

/// A 1-2-5 spacing giving roughly eight cells across `extent`.
pub fn grid_spacing(extent: f64) -> f64 {
    let raw = (extent / 8.0).max(1e-6);
    let decade = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * decade)
}

/// Grid lines on the plane `y = bounds.min.y`, covering the box's footprint
/// plus one cell.
pub fn ground_grid(bounds: &Aabb) -> Vec<[Point3<f64>; 2]> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let extent = (bounds.max.x - bounds.min.x).max(bounds.max.z - bounds.min.z);
    let spacing = grid_spacing(extent.max(bounds.radius()));
    let y = bounds.min.y;
    let lo_x = (bounds.min.x / spacing).floor() - 1.0;
    let hi_x = (bounds.max.x / spacing).ceil() + 1.0;
    let lo_z = (bounds.min.z / spacing).floor() - 1.0;
    let hi_z = (bounds.max.z / spacing).ceil() + 1.0;
    let mut lines = Vec::new();
    for i in (lo_x as i64)..=(hi_x as i64) {
        let x = i as f64 * spacing;
        lines.push([
            Point3::new(x, y, lo_z * spacing),
            Point3::new(x, y, hi_z * spacing),
        ]);
    }
    for k in (lo_z as i64)..=(hi_z as i64) {
        let z = k as f64 * spacing;
        lines.push([
            Point3::new(lo_x * spacing, y, z),
            Point3::new(hi_x * spacing, y, z),
        ]);
    }
    lines
}

fn vertex(ndc: Vector2<f64>, depth: f64, color: [f32; 4]) -> Vertex {
    Vertex {
        position_ndc: [ndc.x as f32, ndc.y as f32, depth as f32],
        color_srgb: color,
    }
}

/// Appends each segment as a quad `width_px` wide with square caps, so two
/// bones meeting at a joint leave no notch.
///
/// In pixels, with direction `t` from `a` to `b` and normal `n`, the corners
/// are `a - h t ± h n` and `b + h t ± h n` for half-width `h`; a pixel offset
/// `d` is `2 d / size` in NDC. A segment seen end-on becomes a square.
pub fn push_segment_quads(
    out: &mut Vec<Vertex>,
    segments: &[[Point3<f64>; 2]],
    clip_from_world: &Matrix4<f64>,
    viewport: &Viewport,
    width_px: f64,
    color: [f32; 4],
) {
    let px_to_ndc = Vector2::new(2.0 / viewport.width_px, 2.0 / viewport.height_px);
    let half_px = 0.5 * width_px;
    for [a, b] in segments {
        let (Some(a), Some(b)) = (project(clip_from_world, a), project(clip_from_world, b)) else {
            continue;
        };
        let ab_px = Vector2::new((b.x - a.x) / px_to_ndc.x, (b.y - a.y) / px_to_ndc.y);
        let t = if ab_px.norm() > 1e-9 {
            ab_px.normalize()
        } else {
            Vector2::x()
        };
        let n = Vector2::new(-t.y, t.x);
        let along = (t * half_px).component_mul(&px_to_ndc);
        let across = (n * half_px).component_mul(&px_to_ndc);
        let a_xy = a.xy().coords - along;
        let b_xy = b.xy().coords + along;
        let corners = [
            (a_xy - across, a.z),
            (a_xy + across, a.z),
            (b_xy + across, b.z),
            (a_xy - across, a.z),
            (b_xy + across, b.z),
            (b_xy - across, b.z),
        ];
        out.extend(corners.map(|(xy, z)| vertex(xy, z, color)));
    }
}

/// Appends a square of side `size_px` at each visible point.
pub fn push_point_squares(
    out: &mut Vec<Vertex>,
    points: &[Point3<f64>],
    clip_from_world: &Matrix4<f64>,
    viewport: &Viewport,
    size_px: f64,
    color: [f32; 4],
) {
    let half = Vector2::new(size_px / viewport.width_px, size_px / viewport.height_px);
    for p in points {
        let Some(p) = project(clip_from_world, p) else {
            continue;
        };
        let c = p.xy().coords;
        let (dx, dy) = (Vector2::new(half.x, 0.0), Vector2::new(0.0, half.y));
        let corners = [
            c - dx - dy,
            c + dx - dy,
            c + dx + dy,
            c - dx - dy,
            c + dx + dy,
            c - dx + dy,
        ];
        out.extend(corners.map(|xy| vertex(xy, p.z, color)));
    }
}

/// One skeleton pose in world coordinates.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PosedSkeleton {
    pub parents: Vec<Option<usize>>,
    pub joints_world: Vec<Point3<f64>>,
    pub end_sites_world: Vec<Option<Point3<f64>>>,
}

/// Everything one frame draws, back to front: grid, bones, joints (no depth
/// buffer: the painter's order is enough for a stick figure).
pub fn frame_vertices(
    pose: &PosedSkeleton,
    bounds: &Aabb,
    camera: &Camera,
    viewport: &Viewport,
    style: &LineStyle,
) -> Vec<Vertex> {
    let m = clip_from_world(camera, viewport.aspect());
    let mut out = Vec::new();
    push_segment_quads(
        &mut out,
        &ground_grid(bounds),
        &m,
        viewport,
        style.grid_width_px,
        PALETTE.grid,
    );
    let bones = bone_segments(&pose.parents, &pose.joints_world, &pose.end_sites_world);
    push_segment_quads(
        &mut out,
        &bones,
        &m,
        viewport,
        style.bone_width_px,
        PALETTE.bone,
    );
    push_point_squares(
        &mut out,
        &pose.joints_world,
        &m,
        viewport,
        style.joint_size_px,
        PALETTE.joint,
    );
    out
}

#[cfg(test)]
#[path = "geometry_tests.rs"]
mod tests;
