//! wasm-bindgen tests in a browser page (headless Chromium via chromedriver):
//! the exports the shell calls, and a real draw through wgpu on WebGL2.
#![cfg(target_arch = "wasm32")]

use stylefilter::web::{
    create_player, demo_clip, demo_names, paper_file_names, thumbnail_svg_export, PaperSession,
};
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

async fn player_with_demo(name: &str) -> (stylefilter::web::Player, String, Vec<f32>) {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(320);
    canvas.set_height(240);
    document.body().unwrap().append_child(&canvas).unwrap();
    let player = create_player(canvas, "webgl2".to_string()).await.unwrap();
    let clip = demo_clip(name, 1).unwrap();
    let frames: js_sys::Float32Array = get(&clip, "frames").dyn_into().unwrap();
    let skeleton_json = get(&clip, "skeletonJson").as_string().unwrap();
    (player, skeleton_json, frames.to_vec())
}

#[wasm_bindgen_test]
async fn player_shows_an_output_side_by_side_and_keeps_it_until_a_new_input() {
    let (mut player, skeleton_json, frames) = player_with_demo("demo_walk_neutral").await;
    let n = player
        .set_input("walk", &skeleton_json, 1.0 / 30.0, &frames)
        .unwrap();
    assert_eq!(player.frame_count(), n);
    assert!(!player.has_output());
    let styled = demo_clip("demo_walk_old", 1).unwrap();
    let styled_frames = get(&styled, "frameCount").as_f64().unwrap() as u32;
    let styled: js_sys::Float32Array = get(&styled, "frames").dyn_into().unwrap();
    assert!(
        player
            .set_output(&skeleton_json, 1.0 / 30.0, js_sys::Array::new().into())
            .is_err(),
        "frames must be a Float32Array"
    );
    assert!(!player.has_output());
    // Twice: the second call refills the first's buffers (the α slider).
    for _ in 0..2 {
        let n = player
            .set_output(&skeleton_json, 1.0 / 30.0, styled.clone().into())
            .unwrap();
        assert_eq!(n, styled_frames);
    }
    assert!(player.has_output());
    player.set_layout("side").unwrap();
    assert_eq!(player.layout(), "side");
    assert!(player.set_layout("diagonal").is_err());
    player.set_trails(true);
    // One tick advances at most 0.25 s (a stalled tab must not jump), so
    // half a second takes several; 0.51 s keeps the frame off a boundary.
    assert!(player.tick(0.0) && player.tick(0.2) && player.tick(0.4) && player.tick(0.51));
    assert_eq!(player.frame(), 15, "0.51 s at 30 fps");
    player.pause();
    player.step_frames(-1);
    assert_eq!(player.frame(), 14);
    player.seek_frame(3);
    assert_eq!(player.frame(), 3);
    assert_eq!(player.set_speed(9.0), 4.0);
    player
        .set_input("again", &skeleton_json, 1.0 / 30.0, &frames)
        .unwrap();
    assert!(
        !player.has_output(),
        "an output belongs to the input it came from"
    );
    assert_eq!(player.input_name(), "again");
}

#[wasm_bindgen_test]
async fn player_pointer_drag_changes_the_camera_only_while_down() {
    let (mut player, skeleton_json, frames) = player_with_demo("demo_walk_neutral").await;
    player
        .set_input("walk", &skeleton_json, 1.0 / 30.0, &frames)
        .unwrap();
    assert!(!player.pointer_move(1, 10.0, 10.0), "hover");
    player.pointer_down(1, 10.0, 10.0, 0, false);
    assert!(player.pointer_move(1, 60.0, 10.0));
    player.pointer_up(1);
    assert!(!player.pointer_move(1, 90.0, 10.0));
    player.wheel(-120.0);
    assert!(player.tick(1.0));
}

#[wasm_bindgen_test]
fn thumbnail_export_draws_input_and_output_and_checks_its_inputs() {
    let clip = demo_clip("demo_walk_neutral", 1).unwrap();
    let frames: js_sys::Float32Array = get(&clip, "frames").dyn_into().unwrap();
    let skeleton_json = get(&clip, "skeletonJson").as_string().unwrap();
    let frames = frames.to_vec();
    let svg = thumbnail_svg_export(
        &skeleton_json,
        1.0 / 30.0,
        &frames,
        Some(frames.clone()),
        160,
        120,
        3,
        "side",
        "walk <1>",
    )
    .unwrap();
    assert!(svg.contains(r#"class="input""#) && svg.contains(r#"class="output""#));
    assert!(svg.contains("walk &lt;1&gt;"));
    assert!(thumbnail_svg_export(
        &skeleton_json,
        1.0 / 30.0,
        &frames[1..],
        None,
        10,
        10,
        1,
        "side",
        ""
    )
    .is_err());
}

#[wasm_bindgen_test]
fn paper_session_reports_a_broken_file_with_its_line_and_rejects_bad_rows() {
    assert_eq!(paper_file_names(vec![2]).len(), 14);
    assert!(PaperSession::new(vec![6]).is_err());
    let mut session = PaperSession::new(vec![0]).unwrap();
    let err = session
        .add_clip(
            "dataset-1_walk_normal_001.bvh",
            b"HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n",
        )
        .unwrap_err();
    let message = js_sys::Reflect::get(&err, &"message".into())
        .unwrap()
        .as_string()
        .unwrap();
    // `file:line:column: message`, the line of the truncated OFFSET or after.
    let rest = message
        .strip_prefix("dataset-1_walk_normal_001.bvh:")
        .unwrap_or_else(|| panic!("file name first: {message}"));
    assert!(rest.starts_with('4') || rest.starts_with('5'), "{message}");
}
