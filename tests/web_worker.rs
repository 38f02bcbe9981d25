//! wasm-bindgen tests inside a dedicated Worker: the Worker's half of the
//! app (demo generation) runs there with no DOM.
#![cfg(target_arch = "wasm32")]

use stylefilter::web::{demo_clip, demo_names, version, WorkerSession};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn runs_in_a_dedicated_worker_scope() {
    assert!(js_sys::global()
        .dyn_into::<web_sys::DedicatedWorkerGlobalScope>()
        .is_ok());
}

#[wasm_bindgen_test]
fn every_demo_clip_generates_in_a_worker() {
    assert_eq!(version(), env!("CARGO_PKG_VERSION"));
    for name in demo_names() {
        let clip = demo_clip(&name, 1).unwrap();
        let frames: js_sys::Float32Array = js_sys::Reflect::get(&clip, &"frames".into())
            .unwrap()
            .dyn_into()
            .unwrap();
        assert!(frames.length() > 0, "{name}");
        // A transfer needs the array to own its buffer, not view wasm memory.
        assert_eq!(
            frames.byte_length(),
            frames.buffer().byte_length(),
            "{name}"
        );
    }
}

fn get(object: &js_sys::Object, key: &str) -> wasm_bindgen::JsValue {
    js_sys::Reflect::get(object, &key.into()).unwrap()
}

#[wasm_bindgen_test]
fn the_worker_session_answers_headers_with_transferable_bulk() {
    let v = stylefilter::protocol::PROTOCOL_VERSION;
    let mut session = WorkerSession::new();
    let out = session.handle(
        &format!(r#"{{"v":{v},"id":1,"type":"demoClip","clipId":"n","name":"demo_walk_neutral"}}"#),
        None,
    );
    let header: serde_json::Value =
        serde_json::from_str(&get(&out, "header").as_string().unwrap()).unwrap();
    assert_eq!(header["type"], "clipLoaded");
    let frames: js_sys::Float32Array = get(&out, "frames").dyn_into().unwrap();
    assert_eq!(frames.byte_length(), frames.buffer().byte_length());
    // A bad header is an error reply, not a throw.
    let out = session.handle(r#"{"v":0,"id":2,"type":"hello"}"#, None);
    let header: serde_json::Value =
        serde_json::from_str(&get(&out, "header").as_string().unwrap()).unwrap();
    assert_eq!(header["code"], "protocol.version");
    // No such job: stepping ends.
    assert!(session.step("none", 1, 0.0).is_none());
}
