//! wasm-bindgen tests in a browser page (headless Chromium via chromedriver):
//! the exports the shell calls, and a real draw through wgpu on WebGL2.
#![cfg(target_arch = "wasm32")]

use stylefilter::web::{create_player, demo_clip, demo_names};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn get(obj: &js_sys::Object, key: &str) -> wasm_bindgen::JsValue {
    js_sys::Reflect::get(obj, &key.into()).unwrap()
}

#[wasm_bindgen_test]
fn demo_clip_export_fills_whole_frames_of_finite_values() {
    let names = demo_names();
    assert!(names.contains(&"demo_walk_neutral".to_string()));
    let clip = demo_clip("demo_walk_neutral", 2).unwrap();
    let frames: js_sys::Float32Array = get(&clip, "frames").dyn_into().unwrap();
    let channels = get(&clip, "channelCount").as_f64().unwrap() as u32;
    let count = get(&clip, "frameCount").as_f64().unwrap() as u32;
    assert_eq!(channels, 66);
    assert_eq!(frames.length(), channels * count);
    assert!(frames.to_vec().iter().all(|v| v.is_finite()));
}

#[wasm_bindgen_test]
fn demo_clip_export_rejects_unknown_names_with_a_code() {
    let err = demo_clip("demo_fly_neutral", 1).unwrap_err();
    let code = js_sys::Reflect::get(&err, &"code".into()).unwrap();
    assert_eq!(code.as_string().as_deref(), Some("param.invalid"));
}

#[wasm_bindgen_test]
async fn player_draws_a_demo_clip_on_webgl2() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(320);
    canvas.set_height(240);
    document.body().unwrap().append_child(&canvas).unwrap();
    let mut player = create_player(canvas, "webgl2".to_string()).await.unwrap();
    assert_eq!(player.backend(), "webgl2");
    let clip = demo_clip("demo_walk_old", 1).unwrap();
    let frames: js_sys::Float32Array = get(&clip, "frames").dyn_into().unwrap();
    let skeleton_json = get(&clip, "skeletonJson").as_string().unwrap();
    let loaded = player
        .load_clip(&skeleton_json, 1.0 / 30.0, &frames.to_vec())
        .unwrap();
    assert_eq!(loaded, get(&clip, "frameCount").as_f64().unwrap() as u32);
    assert!(player.draw(0.5));
    assert_eq!(player.frames_drawn(), 1);
}

#[wasm_bindgen_test]
async fn player_rejects_frames_that_do_not_fill_rows() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    let mut player = create_player(canvas, "webgl2".to_string()).await.unwrap();
    let clip = demo_clip("demo_walk_neutral", 1).unwrap();
    let skeleton_json = get(&clip, "skeletonJson").as_string().unwrap();
    let err = player
        .load_clip(&skeleton_json, 1.0 / 30.0, &[0.0; 65])
        .unwrap_err();
    let code = js_sys::Reflect::get(&err, &"code".into()).unwrap();
    assert_eq!(code.as_string().as_deref(), Some("param.invalid"));
}

#[wasm_bindgen_test]
async fn create_player_rejects_an_unknown_backend() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    assert!(create_player(canvas, "vulkan".to_string()).await.is_err());
}
