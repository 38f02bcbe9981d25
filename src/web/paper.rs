//! The Worker side of "Reproduce the paper", and SVG thumbnails.
//!
//! `PaperSession` wraps the core stepper (`paper::PaperRun`): the Worker
//! adds the dataset files it fetched, then calls `step` until done, posting
//! progress and each finished cell (frames as Float32Arrays to transfer,
//! thumbnail SVG text, closure numbers). Finished cells stay here at full
//! precision so an export writes exactly what the core computed.

use super::{core_error, from_json, js_error, set, to_json};
use crate::app::experiment::Library;
use crate::app::experiment::PAPER_ATTRIBUTES;
use crate::app::paper::{grid_file_names, GridCell, PaperRun, GRID_CONTENTS};
use crate::filter::{LearnParams, Preset, StyleFilter};
use crate::motion::bvh;
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use crate::render::scene::Layout;
use crate::render::thumbnail::{thumbnail_svg, ThumbnailOptions};
use crate::render::track::PoseTrack;
use js_sys::{Array, Float32Array, Object};
use wasm_bindgen::prelude::*;

fn rows_to_styles(rows: &[u32]) -> Vec<&'static str> {
    rows.iter()
        .filter_map(|&r| PAPER_ATTRIBUTES.get(r as usize).map(|(s, _)| *s))
        .collect()
}

/// The dataset file names rows `rows` (0..6, the paper's attribute order)
/// need, walks first.
#[wasm_bindgen(js_name = paperFileNames)]
pub fn paper_file_names(rows: Vec<u32>) -> Vec<String> {
    grid_file_names(&rows_to_styles(&rows))
}

/// The grid's axes: `{attributes: [{style, attribute}], contents:
/// [{content, paperMotion, hasStyledTakes}]}`.
#[wasm_bindgen(js_name = paperGridAxes)]
pub fn paper_grid_axes() -> Object {
    let attributes = Array::new();
    for (style, attribute) in PAPER_ATTRIBUTES {
        let o = Object::new();
        set(&o, "style", &style.into());
        set(&o, "attribute", &attribute.into());
        attributes.push(&o);
    }
    let contents = Array::new();
    for c in GRID_CONTENTS {
        let o = Object::new();
        set(&o, "content", &c.content.into());
        set(&o, "paperMotion", &c.paper_motion.into());
        set(&o, "hasStyledTakes", &c.has_styled_takes.into());
        contents.push(&o);
    }
    let out = Object::new();
    set(&out, "attributes", &attributes);
    set(&out, "contents", &contents);
    out
}

fn clip_from_f32(
    skeleton_json: &str,
    frame_time_secs: f64,
    frames: &[f32],
) -> Result<Clip, JsValue> {
    let skeleton: Skeleton = from_json("skeleton JSON", skeleton_json)?;
    let width = skeleton.channel_count();
    if width == 0 || frames.len() % width != 0 {
        return Err(js_error(
            "param.invalid",
            &format!(
                "{} values do not fill rows of {width} channels",
                frames.len()
            ),
        ));
    }
    Ok(Clip {
        name: String::new(),
        skeleton,
        frame_time_secs,
        values: frames.iter().map(|&v| f64::from(v)).collect(),
    })
}

fn thumbnail_options(
    width: u32,
    height: u32,
    key_frames: u32,
    layout: &str,
    title: &str,
) -> Result<ThumbnailOptions, JsValue> {
    let layout = Layout::parse(layout).ok_or_else(|| {
        js_error(
            "param.invalid",
            &format!("layout must be overlay or side, not {layout:?}"),
        )
    })?;
    Ok(ThumbnailOptions {
        width_px: width.clamp(8, 2048),
        height_px: height.clamp(8, 2048),
        key_frames: key_frames as usize,
        layout,
        title: title.to_string(),
    })
}

/// A stick-figure SVG of a clip (and, if `outputFrames` is given, its
/// filtered output on the same skeleton): `width` x `height` pixels,
/// `keyFrames` poses each, `layout` `"overlay"` or `"side"`. `title` is
/// escaped.
#[wasm_bindgen(js_name = thumbnailSvg)]
#[allow(clippy::too_many_arguments)] // mirrors the JS call one to one
pub fn thumbnail_svg_export(
    skeleton_json: &str,
    frame_time_secs: f64,
    input_frames: &[f32],
    output_frames: Option<Vec<f32>>,
    width: u32,
    height: u32,
    key_frames: u32,
    layout: &str,
    title: &str,
) -> Result<String, JsValue> {
    let input = clip_from_f32(skeleton_json, frame_time_secs, input_frames)?;
    let output = output_frames
        .map(|f| clip_from_f32(skeleton_json, frame_time_secs, &f))
        .transpose()?;
    let options = thumbnail_options(width, height, key_frames, layout, title)?;
    let input = PoseTrack::from_clip(&input);
    let output = output.as_ref().map(PoseTrack::from_clip);
    Ok(thumbnail_svg(&input, output.as_ref(), &options))
}

/// One grid run in a Worker.
#[wasm_bindgen]
pub struct PaperSession {
    rows: Vec<usize>,
    library: Library,
    run: Option<PaperRun>,
    cells: Vec<GridCell>,
}

fn f32_array(values: &[f64]) -> Float32Array {
    let v = crate::motion::frames_f32(values);
    Float32Array::from(v.as_slice())
}

#[wasm_bindgen]
impl PaperSession {
    /// A session for rows `rows` (indices into the six attributes).
    #[wasm_bindgen(constructor)]
    pub fn new(rows: Vec<u32>) -> Result<PaperSession, JsValue> {
        if let Some(bad) = rows.iter().find(|&&r| r as usize >= PAPER_ATTRIBUTES.len()) {
            return Err(js_error(
                "param.invalid",
                &format!("row {bad} is outside 0..6"),
            ));
        }
        Ok(PaperSession {
            rows: rows.iter().map(|&r| r as usize).collect(),
            library: Library::default(),
            run: None,
            cells: Vec::new(),
        })
    }

    /// Parses one BVH file; a broken file is an error with its line and
    /// column (the code is the parser's), and the session keeps the rest.
    #[wasm_bindgen(js_name = addClip)]
    pub fn add_clip(&mut self, file_name: &str, bytes: &[u8]) -> Result<u32, JsValue> {
        let parsed = bvh::parse_bytes(file_name, bytes).map_err(core_error)?;
        let frames = parsed.clip.frame_count() as u32;
        if !self.library.add(parsed.clip) {
            return Err(js_error(
                "param.invalid",
                &format!("{file_name}: not a content_style_take file name"),
            ));
        }
        Ok(frames)
    }

    /// Does a bounded piece of work (at most `budget` optimiser cycles, or
    /// one cell); returns the progress (`paper::PaperProgress`) as a plain
    /// object with its camelCase fields (`learn` undefined when not training).
    pub fn step(&mut self, budget: u32) -> Result<JsValue, JsValue> {
        if self.run.is_none() {
            let params = LearnParams::preset(Preset::Paper);
            let library = std::mem::take(&mut self.library);
            let run = PaperRun::new(library, params, &self.rows).map_err(core_error)?;
            self.run = Some(run);
        }
        let run = self
            .run
            .as_mut()
            .ok_or_else(|| js_error("paper.state", "no run"))?;
        let progress = run.step(budget as usize);
        serde_wasm_bindgen::to_value(&progress).map_err(|e| js_error("web.value", &e.to_string()))
    }

    /// Cells finished since the last call: objects `{attribute, style,
    /// content, ok, code?, message?, evaluationJson?, closure?, inputName,
    /// skeletonJson, frameTimeSecs, outputFrameTimeSecs, inputFrames,
    /// outputFrames, thumbnailSvg}`; the Float32Arrays are fresh, to transfer.
    #[wasm_bindgen(js_name = takeCells)]
    pub fn take_cells(&mut self) -> Result<Array, JsValue> {
        let out = Array::new();
        let Some(run) = self.run.as_mut() else {
            return Ok(out);
        };
        for outcome in run.take_cells() {
            let o = Object::new();
            match outcome {
                Err(f) => {
                    set(&o, "attribute", &f.attribute.as_str().into());
                    set(&o, "content", &f.content.as_str().into());
                    set(&o, "ok", &false.into());
                    set(&o, "code", &f.code.as_str().into());
                    set(&o, "message", &f.message.as_str().into());
                }
                Ok(cell) => {
                    set(&o, "attribute", &cell.attribute.as_str().into());
                    set(&o, "style", &cell.style.as_str().into());
                    set(&o, "content", &cell.content.as_str().into());
                    set(&o, "ok", &true.into());
                    set(&o, "inputName", &cell.input.name.as_str().into());
                    let skeleton_json = to_json(&cell.input.skeleton)?;
                    set(&o, "skeletonJson", &skeleton_json.into());
                    set(&o, "frameTimeSecs", &cell.input.frame_time_secs.into());
                    set(
                        &o,
                        "outputFrameTimeSecs",
                        &cell.output.frame_time_secs.into(),
                    );
                    set(&o, "inputFrames", &f32_array(&cell.input.values));
                    set(&o, "outputFrames", &f32_array(&cell.output.values));
                    if let Some(e) = &cell.evaluation {
                        set(&o, "closure", &e.rotation_deg.closure.into());
                        let json = to_json(e)?;
                        set(&o, "evaluationJson", &json.into());
                    }
                    let options = ThumbnailOptions {
                        title: format!("{} {} (input, output)", cell.attribute, cell.content),
                        ..ThumbnailOptions::default()
                    };
                    let svg = thumbnail_svg(
                        &PoseTrack::from_clip(&cell.input),
                        Some(&PoseTrack::from_clip(&cell.output)),
                        &options,
                    );
                    set(&o, "thumbnailSvg", &svg.into());
                    self.cells.push(cell);
                }
            }
            out.push(&o);
        }
        Ok(out)
    }

    /// The filtered clip of one cell as BVH text (same skeleton and channel
    /// layout as the input).
    #[wasm_bindgen(js_name = cellBvh)]
    pub fn cell_bvh(&self, attribute: &str, content: &str) -> Result<String, JsValue> {
        self.cells
            .iter()
            .find(|c| c.attribute == attribute && c.content == content)
            .map(|c| bvh::write(&c.output))
            .ok_or_else(|| {
                js_error(
                    "param.invalid",
                    &format!("no finished cell {attribute} x {content}"),
                )
            })
    }

    /// The trained filter of `attribute` as JSON (the filter file format).
    #[wasm_bindgen(js_name = filterJson)]
    pub fn filter_json(&self, attribute: &str) -> Result<String, JsValue> {
        let filter: &StyleFilter = self
            .run
            .as_ref()
            .and_then(|r| r.filter(attribute))
            .ok_or_else(|| js_error("param.invalid", &format!("no trained {attribute} filter")))?;
        to_json(filter)
    }
}
