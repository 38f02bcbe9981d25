//! What `stylefilter inspect` (and the UI's "clip added" panel) says about a
//! BVH file: skeleton, channel layout, timing, unit and up-axis guesses,
//! warnings. Pure: the caller supplies the bytes.

use crate::motion::bvh::{self, BvhError};
use crate::motion::metadata::{self, LengthUnit, UpAxis};
use crate::motion::skeleton::{Channel, Skeleton};
use serde::Serialize;
use std::fmt::Write as _;

/// Choices the user made that beat the guesses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    pub unit: Option<LengthUnit>,
    pub up_axis: Option<UpAxis>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InspectReport {
    pub file: String,
    pub joints: Vec<JointReport>,
    pub channel_count: usize,
    pub frames: usize,
    pub frame_time_secs: f64,
    pub fps: f64,
    pub duration_secs: f64,
    pub unit: Setting<LengthUnit>,
    pub up_axis: Setting<UpAxis>,
    pub height_in_file_units: f64,
    pub height_m: f64,
    pub warnings: Vec<WarningReport>,
    /// What the guesses rest on.
    pub notes: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointReport {
    pub name: String,
    pub parent: Option<usize>,
    pub depth: usize,
    pub channels: Vec<Channel>,
    pub offset: [f64; 3],
    pub end_site: Option<[f64; 3]>,
}

/// A value and where it came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Setting<T> {
    pub value: T,
    /// `false` when the user set it.
    pub guessed: bool,
    /// Confidence of the guess, 0 to 1 (kept when overridden, for the record).
    pub confidence: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WarningReport {
    pub line: usize,
    pub code: &'static str,
    pub message: String,
}

pub fn inspect(
    file_name: &str,
    bytes: &[u8],
    overrides: Overrides,
) -> Result<InspectReport, BvhError> {
    let parsed = bvh::parse_bytes(file_name, bytes)?;
    let clip = &parsed.clip;
    let first_frame = (clip.frame_count() > 0).then(|| clip.frame(0));
    let guess = metadata::guess(&clip.skeleton, first_frame);
    let chosen = guess
        .metadata
        .with_overrides(overrides.unit, overrides.up_axis);
    let mut notes = guess.notes.clone();
    if overrides
        .up_axis
        .is_some_and(|up| up != guess.metadata.up_axis)
    {
        notes.push("the up axis was set by hand; height is measured along the guessed axis".into());
    }
    Ok(InspectReport {
        file: file_name.to_string(),
        joints: joint_reports(&clip.skeleton),
        channel_count: clip.channel_count(),
        frames: clip.frame_count(),
        frame_time_secs: clip.frame_time_secs,
        fps: clip.fps(),
        duration_secs: clip.duration_secs(),
        unit: Setting {
            value: chosen.unit,
            guessed: overrides.unit.is_none(),
            confidence: guess.unit_confidence,
        },
        up_axis: Setting {
            value: chosen.up_axis,
            guessed: overrides.up_axis.is_none(),
            confidence: guess.up_confidence,
        },
        height_in_file_units: chosen.height_in_file_units,
        height_m: chosen.height_metres(),
        warnings: parsed
            .warnings
            .iter()
            .map(|w| WarningReport {
                line: w.line,
                code: w.code(),
                message: w.kind.to_string(),
            })
            .collect(),
        notes,
    })
}

fn joint_reports(skeleton: &Skeleton) -> Vec<JointReport> {
    let mut depths: Vec<usize> = Vec::with_capacity(skeleton.joints.len());
    skeleton
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let parent = joint.parent.filter(|&p| p < j);
            let depth = parent.map_or(0, |p| depths[p] + 1);
            depths.push(depth);
            JointReport {
                name: joint.name.clone(),
                parent,
                depth,
                channels: joint.channels.clone(),
                offset: joint.offset,
                end_site: joint.end_site,
            }
        })
        .collect()
}

impl InspectReport {
    /// The human-readable form the CLI prints.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let roots: Vec<&str> = self
            .joints
            .iter()
            .filter(|j| j.parent.is_none())
            .map(|j| j.name.as_str())
            .collect();
        let _ = writeln!(out, "{}", self.file);
        let _ = writeln!(
            out,
            "  joints    {} ({} root{}: {})",
            self.joints.len(),
            roots.len(),
            if roots.len() == 1 { "" } else { "s" },
            roots.join(", ")
        );
        let _ = writeln!(out, "  channels  {} per frame", self.channel_count);
        let _ = writeln!(
            out,
            "  frames    {} at {:.3} fps (frame time {} s), duration {:.3} s",
            self.frames, self.fps, self.frame_time_secs, self.duration_secs
        );
        let _ = writeln!(
            out,
            "  unit      {} ({})",
            self.unit.value.symbol(),
            provenance(self.unit.guessed, self.unit.confidence)
        );
        let _ = writeln!(
            out,
            "  up axis   {} ({})",
            self.up_axis.value.symbol(),
            provenance(self.up_axis.guessed, self.up_axis.confidence)
        );
        let _ = writeln!(
            out,
            "  height    {:.3} file units = {:.3} m",
            self.height_in_file_units, self.height_m
        );
        out.push_str("  layout\n");
        for joint in &self.joints {
            let _ = writeln!(
                out,
                "    {}{}  {}",
                "  ".repeat(joint.depth),
                joint.name,
                layout(&joint.channels)
            );
        }
        for note in &self.notes {
            let _ = writeln!(out, "  note      {note}");
        }
        for w in &self.warnings {
            let _ = writeln!(
                out,
                "  warning   line {}: {} [{}]",
                w.line, w.message, w.code
            );
        }
        out
    }
}

fn provenance(guessed: bool, confidence: f64) -> String {
    if guessed {
        format!("guess, confidence {confidence:.2}")
    } else {
        format!("set by hand; the guess had confidence {confidence:.2}")
    }
}

/// `pos XYZ rot ZXY`: the channel layout in declared order, grouped.
fn layout(channels: &[Channel]) -> String {
    if channels.is_empty() {
        return "no channels".into();
    }
    let mut out = String::new();
    let mut last_kind = None;
    for c in channels {
        let kind = if c.is_rotation() { "rot" } else { "pos" };
        if last_kind != Some(kind) {
            if last_kind.is_some() {
                out.push(' ');
            }
            out.push_str(kind);
            out.push(' ');
            last_kind = Some(kind);
        }
        out.push(['X', 'Y', 'Z'][c.axis()]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLIP: &str = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\n\
        CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\
        JOINT Head\n{\nOFFSET 0 60 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n\
        End Site\n{\nOFFSET 0 20 0\n}\n}\nJOINT Foot\n{\nOFFSET 10 -90 5\nCHANNELS 0\n}\n}\n\
        MOTION\nFrames: 2\nFrame Time: 0.04\n0 90 0 0 0 0 0 0 0\n0 90 0 0 0 0 0 0 0\n";

    #[test]
    fn inspect_reports_layout_timing_and_guesses() {
        let report = inspect("a.bvh", CLIP.as_bytes(), Overrides::default()).unwrap();
        assert_eq!(report.frames, 2);
        assert!((report.fps - 25.0).abs() < 1e-9 && (report.duration_secs - 0.08).abs() < 1e-12);
        assert_eq!(report.unit.value, LengthUnit::Centimetres);
        assert_eq!(report.up_axis.value, UpAxis::Y);
        assert!((report.height_in_file_units - 170.0).abs() < 1e-9);
        assert_eq!(report.joints[1].depth, 1);
        let text = report.to_text();
        assert!(text.contains("Hips  pos XYZ rot ZXY"), "{text}");
        assert!(text.contains("Foot  no channels"), "{text}");
    }

    #[test]
    fn inspect_applies_overrides_and_says_so() {
        let overrides = Overrides {
            unit: Some(LengthUnit::Inches),
            up_axis: None,
        };
        let report = inspect("a.bvh", CLIP.as_bytes(), overrides).unwrap();
        assert_eq!(report.unit.value, LengthUnit::Inches);
        assert!(!report.unit.guessed);
        assert!((report.height_m - 170.0 * 0.0254).abs() < 1e-9);
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["unit"]["value"], "Inches");
        assert_eq!(json["joints"][0]["channels"][3], "Zrotation");
    }
}
