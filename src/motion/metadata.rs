//! What a BVH file does not say: its length unit and which axis is up.
//! Guessed from the figure's size and shape; the user can override both
//! (`stylefilter inspect --unit cm --up Z`, or the UI), so the guess comes
//! with a confidence and notes saying what it rests on.
//!
//! The figure is measured in the first frame's pose when one is given,
//! because some skeletons (the Bandai-Namco set) have offsets along each
//! bone's local X axis and only stand up once rotations apply; otherwise in
//! the rest pose, positions being accumulated `OFFSET`s.
//!
//! Posing follows the BVH convention: `parent_from_joint = T(t) R(c0) R(c1)
//! R(c2)` with rotation channels applied left to right in declared order
//! (intrinsic), and `t` the `OFFSET` with any position channel *replacing*
//! its component. Replacement, not addition: the Bandai files carry position
//! channels on every joint whose values equal the offsets, which addition
//! would double. (The full kinematics lives in the motion module; this is
//! the minimum needed to measure a figure, kept here so `bvh` stands alone.)

use crate::motion::math::Libm;
use crate::motion::skeleton::{Channel, Skeleton};
use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// Length units seen in mocap files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    Millimetres,
    Centimetres,
    Metres,
    Inches,
    Feet,
}

impl LengthUnit {
    pub const ALL: [LengthUnit; 5] = [
        LengthUnit::Millimetres,
        LengthUnit::Centimetres,
        LengthUnit::Metres,
        LengthUnit::Inches,
        LengthUnit::Feet,
    ];

    pub fn metres_per_unit(self) -> f64 {
        match self {
            LengthUnit::Millimetres => 0.001,
            LengthUnit::Centimetres => 0.01,
            LengthUnit::Metres => 1.0,
            LengthUnit::Inches => 0.0254,
            LengthUnit::Feet => 0.3048,
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Millimetres => "mm",
            LengthUnit::Centimetres => "cm",
            LengthUnit::Metres => "m",
            LengthUnit::Inches => "in",
            LengthUnit::Feet => "ft",
        }
    }

    /// `mm`, `cm`, `m`, `in`, `ft` (case-insensitive), as CLI flags spell them.
    pub fn from_symbol(symbol: &str) -> Option<LengthUnit> {
        LengthUnit::ALL
            .into_iter()
            .find(|u| u.symbol().eq_ignore_ascii_case(symbol))
    }
}

/// The world axis pointing up: +Y (most tools) or +Z (Blender, 3ds Max).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpAxis {
    Y,
    Z,
}

impl UpAxis {
    pub fn index(self) -> usize {
        match self {
            UpAxis::Y => 1,
            UpAxis::Z => 2,
        }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            UpAxis::Y => "+Y",
            UpAxis::Z => "+Z",
        }
    }

    /// `Y`, `+Y`, `Z` or `+Z`, case-insensitive.
    pub fn from_symbol(symbol: &str) -> Option<UpAxis> {
        match symbol.trim_start_matches('+').to_ascii_uppercase().as_str() {
            "Y" => Some(UpAxis::Y),
            "Z" => Some(UpAxis::Z),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metadata {
    pub unit: LengthUnit,
    pub up_axis: UpAxis,
    /// Extent of the figure along the up axis, in file units.
    pub height_in_file_units: f64,
}

impl Metadata {
    pub fn height_metres(&self) -> f64 {
        self.height_in_file_units * self.unit.metres_per_unit()
    }

    /// The user's word beats the guess.
    pub fn with_overrides(self, unit: Option<LengthUnit>, up_axis: Option<UpAxis>) -> Metadata {
        Metadata {
            unit: unit.unwrap_or(self.unit),
            up_axis: up_axis.unwrap_or(self.up_axis),
            ..self
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetadataGuess {
    pub metadata: Metadata,
    /// 0 (a coin toss) to 1 (clear-cut).
    pub unit_confidence: f64,
    pub up_confidence: f64,
    /// Whether the first frame's pose was measured (else the rest pose).
    pub posed: bool,
    /// Plain sentences for the user: what the guess rests on, what is odd.
    pub notes: Vec<String>,
}

/// Typical adult height; the unit whose implied height is nearest to it (on
/// a log scale) wins. Children (1.1 m) and giants (2.5 m) still land nearer
/// to the right unit than to its neighbours, which sit at least x2.5 away.
const TYPICAL_HEIGHT_M: f64 = 1.7;

/// Guesses unit and up axis. `first_frame` (radians, as in a `Clip`) poses
/// the figure; rows of the wrong length are ignored with a note.
pub fn guess(skeleton: &Skeleton, first_frame: Option<&[f64]>) -> MetadataGuess {
    let mut notes = Vec::new();
    let frame = match first_frame {
        Some(row) if row.len() == skeleton.channel_count() => Some(row),
        Some(row) => {
            notes.push(format!(
                "the frame has {} values but the skeleton {} channels; measured the rest pose",
                row.len(),
                skeleton.channel_count()
            ));
            None
        }
        None => None,
    };
    let points = body_points(skeleton, frame);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]).max(0.0));
    let (up_axis, up_confidence) = if extent[1] >= extent[2] {
        (UpAxis::Y, 1.0 - ratio(extent[2], extent[1]))
    } else {
        (UpAxis::Z, 1.0 - ratio(extent[1], extent[2]))
    };
    if extent[0] > extent[up_axis.index()] {
        notes.push(format!(
            "the figure is widest along X ({:.3} file units): lying down, arms spread or X-up; up is a guess between Y and Z",
            extent[0]
        ));
    }
    let height = extent[up_axis.index()];
    let (unit, unit_confidence) = guess_unit(height, &mut notes);
    notes.push(format!(
        "height {height:.3} file units along {}; as {} that is {:.2} m",
        up_axis.symbol(),
        unit.symbol(),
        height * unit.metres_per_unit()
    ));
    if !skeleton.joints.iter().any(|j| j.end_site.is_some()) {
        notes.push("no End Sites: the height stops at the last joints".into());
    }
    MetadataGuess {
        metadata: Metadata {
            unit,
            up_axis,
            height_in_file_units: height,
        },
        unit_confidence,
        up_confidence: if height > 0.0 { up_confidence } else { 0.0 },
        posed: frame.is_some(),
        notes,
    }
}

fn ratio(small: f64, large: f64) -> f64 {
    if large > 0.0 {
        (small / large).clamp(0.0, 1.0)
    } else {
        1.0
    }
}

/// Confidence: full when the implied height is within x1.5 of typical and
/// the runner-up unit scores at least ln(2.54)/2 worse (half the gap between
/// the closest pair of units, cm and inches); shrinking outside that.
fn guess_unit(height: f64, notes: &mut Vec<String>) -> (LengthUnit, f64) {
    if !(height > 0.0 && height.is_finite()) {
        notes.push("the figure has no height; unit defaults to centimetres".into());
        return (LengthUnit::Centimetres, 0.0);
    }
    let mut scored: Vec<(f64, LengthUnit)> = LengthUnit::ALL
        .into_iter()
        .map(|u| {
            (
                (height * u.metres_per_unit() / TYPICAL_HEIGHT_M)
                    .ln_libm()
                    .abs(),
                u,
            )
        })
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (best, unit) = scored[0];
    let margin = scored[1].0 - best;
    let closeness = (1.0 - (best - 1.5f64.ln_libm()).max(0.0) / 2.0f64.ln_libm()).clamp(0.0, 1.0);
    let separation = (margin / (0.5 * 2.54f64.ln_libm())).clamp(0.0, 1.0);
    let confidence = closeness * separation;
    if closeness < 1.0 {
        notes.push(format!(
            "no common unit makes this a human-sized figure (nearest: {:.2} m in {}); set the unit by hand",
            height * unit.metres_per_unit(),
            unit.symbol()
        ));
    }
    (unit, confidence)
}

/// World positions of the main figure's joints and End Sites. The main
/// figure is the largest root's subtree, starting below any chain of
/// single-child "carrier" joints (a `joint_Root` at the origin that only
/// holds `Hips`), which would otherwise stretch the box to the origin.
fn body_points(skeleton: &Skeleton, frame: Option<&[f64]>) -> Vec<[f64; 3]> {
    let n = skeleton.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        if let Some(p) = joint.parent.filter(|&p| p < j) {
            children[p].push(j);
        }
    }
    let subtree = |start: usize| -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![start];
        while let Some(j) = stack.pop() {
            out.push(j);
            stack.extend(children[j].iter().copied());
        }
        out
    };
    let Some(largest_root) = skeleton
        .roots()
        .max_by_key(|&r| (subtree(r).len(), std::cmp::Reverse(r)))
    else {
        return Vec::new();
    };
    let mut body = largest_root;
    while children[body].len() == 1 {
        body = children[body][0];
    }
    let world = world_transforms(skeleton, frame);
    let mut points = Vec::new();
    for j in subtree(body) {
        let (rotation, origin) = &world[j];
        points.push([origin.x, origin.y, origin.z]);
        if let Some(end) = skeleton.joints[j].end_site {
            let tip = origin + rotation * Vector3::from(end);
            points.push([tip.x, tip.y, tip.z]);
        }
    }
    points
}

/// `(world_from_joint rotation, joint origin in world)` for every joint.
fn world_transforms(
    skeleton: &Skeleton,
    frame: Option<&[f64]>,
) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    let mut world: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::with_capacity(skeleton.joints.len());
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let mut translation = Vector3::from(joint.offset);
        let mut rotation = Matrix3::identity();
        if let Some(row) = frame {
            for (k, &channel) in joint.channels.iter().enumerate() {
                let Some(&v) = row.get(joint.first_channel + k) else {
                    continue;
                };
                if channel.is_rotation() {
                    let axis = match channel {
                        Channel::Xrotation => Vector3::x_axis(),
                        Channel::Yrotation => Vector3::y_axis(),
                        _ => Vector3::z_axis(),
                    };
                    rotation *= Rotation3::from_axis_angle(&axis, v).into_inner();
                } else {
                    translation[channel.axis()] = v;
                }
            }
        }
        let parent = joint.parent.filter(|&p| p < j).map(|p| world[p]);
        world.push(match parent {
            Some((parent_rotation, parent_origin)) => (
                parent_rotation * rotation,
                parent_origin + parent_rotation * translation,
            ),
            None => (rotation, translation),
        });
    }
    world
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::skeleton::Joint;

    fn joint(name: &str, parent: Option<usize>, offset: [f64; 3]) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset,
            channels: vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation],
            first_channel: 0,
            end_site: None,
        }
    }

    /// A stick figure 1.7 m tall in `scale` units per metre, up along `up`.
    fn figure(scale: f64, up: usize) -> Skeleton {
        let v = |h: f64, side: f64| {
            let mut o = [side * scale, 0.0, 0.0];
            o[up] = h * scale;
            o
        };
        let mut joints = vec![
            joint("Hips", None, v(0.9, 0.0)),
            joint("Spine", Some(0), v(0.5, 0.0)),
            joint("Head", Some(1), v(0.2, 0.0)),
            joint("LeftUpLeg", Some(0), v(-0.45, 0.1)),
            joint("LeftFoot", Some(3), v(-0.45, 0.0)),
        ];
        joints[2].end_site = Some(v(0.1, 0.0));
        for (i, j) in joints.iter_mut().enumerate() {
            j.first_channel = 3 * i;
        }
        Skeleton { joints }
    }

    #[test]
    fn guess_finds_centimetres_y_up_for_a_170_cm_figure() {
        let g = guess(&figure(100.0, 1), None);
        assert_eq!(g.metadata.unit, LengthUnit::Centimetres);
        assert_eq!(g.metadata.up_axis, UpAxis::Y);
        assert!((g.metadata.height_in_file_units - 170.0).abs() < 1e-9);
        assert!(g.unit_confidence > 0.9 && g.up_confidence > 0.9, "{g:?}");
    }

    #[test]
    fn guess_finds_metres_z_up_and_inches() {
        let g = guess(&figure(1.0, 2), None);
        assert_eq!(
            (g.metadata.unit, g.metadata.up_axis),
            (LengthUnit::Metres, UpAxis::Z)
        );
        let g = guess(&figure(1.0 / 0.0254, 1), None);
        assert_eq!(g.metadata.unit, LengthUnit::Inches);
    }

    #[test]
    fn guess_uses_the_first_frame_pose() {
        // Lying along +X at rest; a 90 degree Z rotation of the root stands it up.
        let mut skeleton = figure(100.0, 0);
        skeleton.joints[0].offset = [0.0, 0.0, 0.0];
        let mut row = vec![0.0; skeleton.channel_count()];
        row[0] = std::f64::consts::FRAC_PI_2;
        let g = guess(&skeleton, Some(&row));
        assert!(g.posed);
        assert_eq!(g.metadata.up_axis, UpAxis::Y);
        assert!((g.metadata.height_in_file_units - 170.0).abs() < 1e-9);
    }

    #[test]
    fn overrides_replace_the_guess() {
        let g = guess(&figure(100.0, 1), None);
        let m = g
            .metadata
            .with_overrides(Some(LengthUnit::Inches), Some(UpAxis::Z));
        assert_eq!((m.unit, m.up_axis), (LengthUnit::Inches, UpAxis::Z));
        assert_eq!(UpAxis::from_symbol("+z"), Some(UpAxis::Z));
        assert_eq!(LengthUnit::from_symbol("CM"), Some(LengthUnit::Centimetres));
    }

    #[test]
    fn guess_on_an_empty_skeleton_has_zero_confidence() {
        let g = guess(&Skeleton::default(), None);
        assert_eq!(g.unit_confidence, 0.0);
        assert_eq!(g.up_confidence, 0.0);
    }
}
