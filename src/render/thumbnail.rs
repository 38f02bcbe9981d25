//! Small SVG stick figures, so a grid of 36 clips needs no GPU context
//! (browsers cap live WebGL contexts at about 16).
//!
//! A thumbnail is an orthographic view from the preview's framing direction
//! (mostly from the side, a little from the front and above): a few key
//! poses per clip, earlier ones fainter, input and output in the preview's
//! two colours, overlaid or in two halves. Both clips share one scale and
//! the ground line, so a stooped or bouncier output reads as such. Text is
//! escaped: clip names come from files.

use super::geometry::PALETTE;
use super::scene::{Layout, SkeletonColors, INPUT_COLORS, OUTPUT_COLORS};
use super::track::PoseTrack;
use nalgebra::{Point2, Point3, Vector3};
use std::fmt::Write as _;

#[derive(Clone, Debug, PartialEq)]
pub struct ThumbnailOptions {
    pub width_px: u32,
    pub height_px: u32,
    /// Poses drawn per clip, evenly spread from first to last frame.
    pub key_frames: usize,
    pub layout: Layout,
    /// The accessible name (`<title>`).
    pub title: String,
}

impl Default for ThumbnailOptions {
    fn default() -> Self {
        ThumbnailOptions {
            width_px: 160,
            height_px: 120,
            key_frames: 3,
            layout: Layout::SideBySide,
            title: String::new(),
        }
    }
}

/// Stroke width of a bone, pixels.
const BONE_WIDTH_PX: f64 = 1.8;
/// Share of each panel the figures may fill.
const FILL: f64 = 0.88;
/// Key poses cap: more would be an unreadable smear at thumbnail size.
const MAX_KEY_FRAMES: usize = 12;

/// `count` frame indices spread evenly over `frames` frames (the middle one
/// when `count` is 1).
pub fn key_frame_indices(frames: usize, count: usize) -> Vec<usize> {
    let count = count.clamp(1, MAX_KEY_FRAMES).min(frames);
    match count {
        0 => Vec::new(),
        1 => vec![frames / 2],
        _ => (0..count).map(|i| i * (frames - 1) / (count - 1)).collect(),
    }
}

/// Screen axes of the thumbnail view: right and up, from the framing
/// direction of `geometry::frame_camera`.
fn view_axes() -> (Vector3<f64>, Vector3<f64>) {
    let back = Vector3::new(1.0, 0.35, 0.55).normalize();
    let right = Vector3::y().cross(&back).normalize();
    (right, back.cross(&right))
}

/// One clip's key poses as 2D segments in view units (y up).
struct Figure {
    colors: &'static SkeletonColors,
    poses: Vec<Vec<[Point2<f64>; 2]>>,
}

fn figure(track: &PoseTrack, key_frames: usize, colors: &'static SkeletonColors) -> Figure {
    let (right, up) = view_axes();
    let to_2d = |p: &Point3<f64>| Point2::new(p.coords.dot(&right), p.coords.dot(&up));
    let poses = key_frame_indices(track.frame_count(), key_frames)
        .into_iter()
        .filter_map(|f| track.pose(f))
        .map(|pose| {
            pose.bones()
                .iter()
                .map(|[a, b]| [to_2d(a), to_2d(b)])
                .filter(|[a, b]| a.iter().chain(b.iter()).all(|c| c.is_finite()))
                .collect()
        })
        .collect();
    Figure { colors, poses }
}

fn hex(c: [f32; 4]) -> String {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", byte(c[0]), byte(c[1]), byte(c[2]))
}

/// Escapes text for XML content and attribute values.
pub fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters other than tab and newlines are not XML.
            c if c.is_control() && !matches!(c, '\t' | '\n' | '\r') => {}
            c => out.push(c),
        }
    }
    out
}

/// A map from view units to one panel's pixels (SVG y down).
#[derive(Clone, Copy, Debug)]
struct Fit {
    scale: f64,
    view_center: Point2<f64>,
    panel_center: Point2<f64>,
}

impl Fit {
    fn apply(&self, p: &Point2<f64>) -> Point2<f64> {
        let d = (p - self.view_center) * self.scale;
        Point2::new(self.panel_center.x + d.x, self.panel_center.y - d.y)
    }
}

/// Renders the thumbnail SVG of `input` and, if given, `output`.
pub fn thumbnail_svg(
    input: &PoseTrack,
    output: Option<&PoseTrack>,
    options: &ThumbnailOptions,
) -> String {
    let (w, h) = (
        f64::from(options.width_px.max(1)),
        f64::from(options.height_px.max(1)),
    );
    let mut figures = vec![figure(input, options.key_frames, &INPUT_COLORS)];
    if let Some(out) = output {
        figures.push(figure(out, options.key_frames, &OUTPUT_COLORS));
    }
    let split = options.layout == Layout::SideBySide && figures.len() == 2;
    let panel_w = if split { w / 2.0 } else { w };

    // One scale for every figure: the bounding box of all their points.
    let (mut lo, mut hi) = (
        Point2::new(f64::INFINITY, f64::INFINITY),
        Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in figures
        .iter()
        .flat_map(|f| f.poses.iter().flatten().flatten())
    {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let extent = hi - lo;
    let scale = if extent.x.is_finite() && extent.y.is_finite() {
        FILL * (panel_w / extent.x.max(1e-9)).min(h / extent.y.max(1e-9))
    } else {
        1.0
    };
    let view_center = nalgebra::center(&lo, &hi);

    let mut svg = String::new();
    let _ = write!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" role="img"><title>{}</title><rect width="{w}" height="{h}" fill="{}"/>"#,
        escape_xml(&options.title),
        hex(PALETTE.background),
    );
    for (index, fig) in figures.iter().enumerate() {
        let panel = if split { index as f64 } else { 0.0 };
        let fit = Fit {
            scale,
            view_center,
            panel_center: Point2::new(panel_w * (panel + 0.5), h / 2.0),
        };
        if lo.y.is_finite() && (index == 0 || split) {
            let ground = fit.apply(&Point2::new(view_center.x, lo.y)).y;
            let _ = write!(
                svg,
                r#"<line class="ground" x1="{:.1}" y1="{ground:.1}" x2="{:.1}" y2="{ground:.1}" stroke="{}" stroke-width="1"/>"#,
                panel_w * panel,
                panel_w * (panel + 1.0),
                hex(PALETTE.grid),
            );
        }
        let role = if index == 0 { "input" } else { "output" };
        let n = fig.poses.len();
        for (k, segments) in fig.poses.iter().enumerate() {
            // Later key poses are more opaque: the eye reads the sequence.
            let opacity = if n > 1 {
                0.35 + 0.65 * k as f64 / (n - 1) as f64
            } else {
                1.0
            };
            let mut d = String::new();
            for [a, b] in segments {
                let (a, b) = (fit.apply(a), fit.apply(b));
                let _ = write!(d, "M{:.1} {:.1}L{:.1} {:.1}", a.x, a.y, b.x, b.y);
            }
            let _ = write!(
                svg,
                r#"<path class="{role}" d="{d}" fill="none" stroke="{}" stroke-width="{BONE_WIDTH_PX}" stroke-linecap="round" opacity="{opacity:.2}"/>"#,
                hex(fig.colors.bone),
            );
        }
    }
    svg.push_str("</svg>");
    svg
}

#[cfg(test)]
#[path = "thumbnail_tests.rs"]
mod tests;
