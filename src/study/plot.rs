//! Fig. 8 / Fig. 9 style scatter plots as SVG text: each stimulus's mean
//! rating on two scales, inputs as black dots, outputs coloured by the
//! filter's attribute, an arrow from every input to each of its outputs.
//! Pure string output (the page inserts it, the CLI writes it); every label
//! is escaped as XML text, so a stimulus named `<script>` stays text.

use super::analysis::Analysis;
use super::design::{Scale, StudyDesign};
use super::StudyError;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// The paper's two figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum PaperFigure {
    /// Fig. 8: gender (x) against age (y).
    GenderAge,
    /// Fig. 9: gender (x) against emotion (y).
    GenderEmotion,
}

impl PaperFigure {
    /// (x scale id, y scale id) in the default design.
    pub fn scales(self) -> (&'static str, &'static str) {
        match self {
            PaperFigure::GenderAge => ("gender", "age"),
            PaperFigure::GenderEmotion => ("gender", "emotion"),
        }
    }
}

const SIZE_PX: f64 = 640.0;
const MARGIN_PX: f64 = 80.0;
/// A legend column to the right of the square plot, so it never covers points.
const LEGEND_PX: f64 = 160.0;
/// Colour-blind-safe (Okabe–Ito) colours, one per distinct attribute in
/// order of first appearance; they repeat past eight attributes.
const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#999999",
];

/// Escapes text for XML element content and attribute values; characters
/// XML 1.0 forbids (most C0 controls) become U+FFFD.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// The paper's figure for this analysis.
pub fn paper_figure_svg(
    analysis: &Analysis,
    design: &StudyDesign,
    figure: PaperFigure,
) -> Result<String, StudyError> {
    let (x, y) = figure.scales();
    let title = match figure {
        PaperFigure::GenderAge => "Gender and age of input and filtered motions",
        PaperFigure::GenderEmotion => "Gender and emotion of input and filtered motions",
    };
    scatter_svg(analysis, design, x, y, title)
}

/// Mean ratings of every stimulus on `x_scale` against `y_scale`.
pub fn scatter_svg(
    analysis: &Analysis,
    design: &StudyDesign,
    x_scale: &str,
    y_scale: &str,
    title: &str,
) -> Result<String, StudyError> {
    let find = |id: &str| {
        design.scale(id).ok_or_else(|| StudyError::Plot {
            reason: format!("the study has no scale {id}"),
        })
    };
    let (xs, ys) = (find(x_scale)?, find(y_scale)?);
    let (x_lo, x_hi) = score_range(xs);
    let (y_lo, y_hi) = score_range(ys);
    let inner = SIZE_PX - 2.0 * MARGIN_PX;
    let px = |v: f64| MARGIN_PX + (v - x_lo) / (x_hi - x_lo) * inner;
    let py = |v: f64| SIZE_PX - MARGIN_PX - (v - y_lo) / (y_hi - y_lo) * inner;

    let mut attributes: Vec<&str> = Vec::new();
    for s in &analysis.stimuli {
        if let Some(a) = s.attribute.as_deref() {
            if !attributes.contains(&a) {
                attributes.push(a);
            }
        }
    }
    let colour =
        |a: &str| PALETTE[attributes.iter().position(|x| *x == a).unwrap_or(0) % PALETTE.len()];

    let mut svg = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    let _ = write!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {SIZE_PX}" width="{w}" height="{SIZE_PX}" role="img" font-family="sans-serif" font-size="12"><title>{t}</title><rect width="{w}" height="{SIZE_PX}" fill="white"/><text x="{}" y="32" text-anchor="middle" font-size="15">{t}</text>"#,
        SIZE_PX / 2.0,
        w = SIZE_PX + LEGEND_PX,
        t = xml_escape(title)
    );
    svg.push_str("<defs>");
    for (k, c) in PALETTE.iter().enumerate() {
        let _ = write!(
            svg,
            r#"<marker id="sf-arrow-{k}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M0 0L10 5L0 10z" fill="{c}"/></marker>"#
        );
    }
    svg.push_str("</defs>");
    draw_axes(&mut svg, xs, ys, &px, &py);

    let point = |id: &str| {
        analysis
            .stimuli
            .iter()
            .find(|s| s.stimulus_id == id)
            .and_then(|s| Some((s.mean_on(x_scale)?, s.mean_on(y_scale)?)))
    };
    for s in &analysis.stimuli {
        let (Some(input), Some(attr)) = (s.input_id.as_deref(), s.attribute.as_deref()) else {
            continue;
        };
        let (Some(from), Some(to)) = (point(input), point(&s.stimulus_id)) else {
            continue;
        };
        let k = attributes.iter().position(|x| *x == attr).unwrap_or(0) % PALETTE.len();
        let _ = write!(
            svg,
            r#"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{}" stroke-width="1.5" marker-end="url(#sf-arrow-{k})"><title>{}</title></line>"#,
            px(from.0),
            py(from.1),
            px(to.0),
            py(to.1),
            colour(attr),
            xml_escape(&s.label)
        );
    }
    for s in &analysis.stimuli {
        let Some((x, y)) = point(&s.stimulus_id) else {
            continue;
        };
        match s.attribute.as_deref() {
            None => {
                let _ = write!(
                    svg,
                    r#"<circle cx="{:.2}" cy="{:.2}" r="5" fill="black"><title>{}</title></circle><text x="{:.2}" y="{:.2}">{}</text>"#,
                    px(x),
                    py(y),
                    xml_escape(&s.label),
                    px(x) + 7.0,
                    py(y) - 7.0,
                    xml_escape(&s.label)
                );
            }
            Some(attr) => {
                let _ = write!(
                    svg,
                    r#"<circle cx="{:.2}" cy="{:.2}" r="3.5" fill="{}"><title>{}</title></circle>"#,
                    px(x),
                    py(y),
                    colour(attr),
                    xml_escape(&s.label)
                );
            }
        }
    }
    let legend_x = SIZE_PX - MARGIN_PX / 2.0;
    let _ = write!(
        svg,
        r#"<circle cx="{legend_x}" cy="{MARGIN_PX}" r="5" fill="black"/><text x="{}" y="{}">input</text>"#,
        legend_x + 10.0,
        MARGIN_PX + 4.0
    );
    for (i, a) in attributes.iter().enumerate() {
        let y = MARGIN_PX + 20.0 * (i + 1) as f64;
        let _ = write!(
            svg,
            r#"<circle cx="{legend_x}" cy="{y}" r="4" fill="{}"/><text x="{}" y="{}">{}</text>"#,
            colour(a),
            legend_x + 10.0,
            y + 4.0,
            xml_escape(a)
        );
    }
    svg.push_str("</svg>");
    Ok(svg)
}

/// The scale's score range, padded by a tenth so end points are not clipped.
fn score_range(scale: &Scale) -> (f64, f64) {
    let (lo, hi) = (min(scale), max(scale));
    let pad = 0.1 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_axes(
    svg: &mut String,
    xs: &Scale,
    ys: &Scale,
    px: &dyn Fn(f64) -> f64,
    py: &dyn Fn(f64) -> f64,
) {
    let (x_lo, x_hi) = (px(min(xs)), px(max(xs)));
    let (y_lo, y_hi) = (py(min(ys)), py(max(ys)));
    for &s in &xs.scores {
        let _ = write!(
            svg,
            r##"<line x1="{:.2}" y1="{y_lo:.2}" x2="{:.2}" y2="{y_hi:.2}" stroke="#ddd"/><text x="{:.2}" y="{:.2}" text-anchor="middle">{s}</text>"##,
            px(s),
            px(s),
            px(s),
            y_lo + 16.0
        );
    }
    for &s in &ys.scores {
        let _ = write!(
            svg,
            r##"<line x1="{x_lo:.2}" y1="{:.2}" x2="{x_hi:.2}" y2="{:.2}" stroke="#ddd"/><text x="{:.2}" y="{:.2}" text-anchor="end">{s}</text>"##,
            py(s),
            py(s),
            x_lo - 6.0,
            py(s) + 4.0
        );
    }
    let _ = write!(
        svg,
        r##"<line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#888"/><line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="#888"/>"##,
        x_lo,
        py(0.0f64.clamp(min(ys), max(ys))),
        x_hi,
        py(0.0f64.clamp(min(ys), max(ys))),
        px(0.0f64.clamp(min(xs), max(xs))),
        y_lo,
        px(0.0f64.clamp(min(xs), max(xs))),
        y_hi
    );
    // End labels: the left label where that end's score is.
    let x_left_at = px(xs.scores[0]);
    let x_right_at = px(*xs.scores.last().unwrap_or(&xs.scores[0]));
    let y_left_at = py(ys.scores[0]);
    let y_right_at = py(*ys.scores.last().unwrap_or(&ys.scores[0]));
    let _ = write!(
        svg,
        r#"<text x="{x_left_at:.2}" y="{:.2}" text-anchor="middle" font-weight="bold">{}</text><text x="{x_right_at:.2}" y="{:.2}" text-anchor="middle" font-weight="bold">{}</text>"#,
        y_lo + 36.0,
        xml_escape(&xs.left_label),
        y_lo + 36.0,
        xml_escape(&xs.right_label)
    );
    let _ = write!(
        svg,
        r#"<text x="{:.2}" y="{y_left_at:.2}" text-anchor="middle" font-weight="bold" transform="rotate(-90 {:.2} {y_left_at:.2})">{}</text><text x="{:.2}" y="{y_right_at:.2}" text-anchor="middle" font-weight="bold" transform="rotate(-90 {:.2} {y_right_at:.2})">{}</text>"#,
        x_lo - 40.0,
        x_lo - 40.0,
        xml_escape(&ys.left_label),
        x_lo - 40.0,
        x_lo - 40.0,
        xml_escape(&ys.right_label)
    );
}

fn min(scale: &Scale) -> f64 {
    scale.scores.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(scale: &Scale) -> f64 {
    scale
        .scores
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
}
