//! The browser door: the only code that names wasm-bindgen, web-sys and
//! js-sys. It converts between JS values and core types and does nothing the
//! core could do. The same module serves the page and the Worker: both load
//! one `pkg/stylefilter.js`.

mod alpha;
mod bench;
mod kinematics;
mod page_model;
mod panic;
mod paper;
mod player;
mod share;
mod study;
mod worker_api;

pub use alpha::AlphaOutput;
pub use bench::BenchSession;
pub use kinematics::world_positions;
pub use page_model::PageModel;
pub use paper::{paper_file_names, paper_grid_axes, thumbnail_svg_export, PaperSession};
pub use player::{create_player, open_renderer, player_with_renderer, GpuRenderer, Player};
pub use share::*;
pub use study::*;
pub use worker_api::{next_step_budget, worker_protocol, WorkerSession};

use crate::app::demo::{demo_clip as make_demo_clip, demo_name, find_demo, DEMO_CATALOG};
use js_sys::{Float32Array, Object, Reflect};
use wasm_bindgen::prelude::*;

/// Runs once per wasm instance, on the page and in each Worker.
#[wasm_bindgen(start)]
fn start() {
    panic::install_hook();
}

/// A JS `Error` whose `code` property is the core's stable dotted code:
/// the one shape every error of this door reaches JS in (the page and the
/// Workers key behaviour on `code`, show `message`).
pub(crate) fn js_error(code: &str, message: &str) -> JsValue {
    let error = js_sys::Error::new(message);
    // Setting a property on a fresh Error cannot fail; ignore the Result.
    let _ = Reflect::set(&error, &"code".into(), &code.into());
    error.into()
}

/// Any core error (a layer's own, e.g. `StudyError`, or the crate's) as
/// that JS `Error`: `map_err(core_error)` everywhere in `src/web`.
pub(crate) fn core_error(e: impl Into<crate::Error>) -> JsValue {
    let e = e.into();
    js_error(e.code(), &e.to_string())
}

/// A JSON or JS-value conversion of this door's own that failed (`web.json`).
pub(crate) fn json_error(e: impl std::fmt::Display) -> JsValue {
    js_error("web.json", &e.to_string())
}

/// A reply for the page as JSON text (the page parses it).
pub(crate) fn to_json(value: &impl serde::Serialize) -> Result<String, JsValue> {
    serde_json::to_string(value).map_err(json_error)
}

/// JSON text from the page read as `T`; `what` names it in the error
/// (`param.invalid`). Read through a `Value`, as the Worker reads its
/// requests: the same serde instantiations, not a second set for text
/// (wasm size).
pub(crate) fn from_json<T: serde::de::DeserializeOwned>(
    what: &str,
    text: &str,
) -> Result<T, JsValue> {
    serde_json::from_str::<serde_json::Value>(text)
        .and_then(|v| T::deserialize(&v))
        .map_err(|e| js_error("param.invalid", &format!("{what}: {e}")))
}

fn set(target: &Object, key: &str, value: &JsValue) {
    let _ = Reflect::set(target, &key.into(), value);
}

/// The crate version, for the page footer and the Worker's `ready`.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The demo clips on offer, e.g. `demo_walk_neutral`.
#[wasm_bindgen(js_name = demoNames)]
pub fn demo_names() -> Vec<String> {
    DEMO_CATALOG
        .into_iter()
        .map(|(c, s)| demo_name(c, s))
        .collect()
}

/// Generates a demo clip: `{name, skeletonJson, frameTimeSecs,
/// channelCount, frameCount, frames}` with `frames` a fresh Float32Array
/// (radians for rotations) that the Worker can transfer.
#[wasm_bindgen(js_name = demoClip)]
pub fn demo_clip(name: &str, cycles: u32) -> Result<Object, JsValue> {
    clip_object(&named_demo(name, cycles)?)
}

/// The same demo clip as BVH text, for what takes a clip as a file (the
/// app's "Map joints…" fits a demo clip to a filter's skeleton from it).
#[wasm_bindgen(js_name = demoBvh)]
pub fn demo_bvh(name: &str, cycles: u32) -> Result<String, JsValue> {
    Ok(crate::motion::bvh::write(&named_demo(name, cycles)?))
}

fn named_demo(name: &str, cycles: u32) -> Result<crate::motion::Clip, JsValue> {
    let (content, style) = find_demo(name)
        .ok_or_else(|| js_error("param.invalid", &format!("no demo clip named {name:?}")))?;
    Ok(make_demo_clip(content, style, cycles.clamp(1, 64) as usize))
}

/// A clip as JS sees it: `{name, skeletonJson, frameTimeSecs, channelCount,
/// frameCount, frames}`, `frames` a fresh Float32Array the Worker can
/// transfer; the page's Player loads this shape wherever it comes from.
pub(crate) fn clip_object(clip: &crate::motion::Clip) -> Result<Object, JsValue> {
    let skeleton_json = to_json(&clip.skeleton)?;
    let values = crate::motion::frames_f32(&clip.values);
    let out = Object::new();
    set(&out, "name", &clip.name.as_str().into());
    set(&out, "skeletonJson", &skeleton_json.into());
    set(&out, "frameTimeSecs", &clip.frame_time_secs.into());
    set(&out, "channelCount", &(clip.channel_count() as u32).into());
    set(&out, "frameCount", &(clip.frame_count() as u32).into());
    set(
        &out,
        "frames",
        &Float32Array::from(values.as_slice()).into(),
    );
    Ok(out)
}

/// Panics on purpose, so tests can check that a Rust panic on either thread
/// reaches the page as a visible banner rather than a dead page.
#[wasm_bindgen(js_name = debugPanic)]
pub fn debug_panic(context: &str) {
    panic!("deliberate panic requested by the {context} (debugPanic)");
}
