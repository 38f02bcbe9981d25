//! Panics become messages, not dead pages.
//!
//! wasm32 aborts on panic, so the hook is the last Rust code that runs; it
//! hands the message to a JS function the shell installs as
//! `globalThis.stylefilterPanic` (the page shows a banner; the Worker posts
//! an `error` with code `panic`). The trap that follows surfaces in JS as a
//! `RuntimeError`, which the shell treats as already reported.

use js_sys::{Function, Reflect};
use wasm_bindgen::{JsCast, JsValue};

const JS_HANDLER: &str = "stylefilterPanic";

pub fn install_hook() {
    std::panic::set_hook(Box::new(|info| {
        let message = info.to_string();
        let handler = Reflect::get(&js_sys::global(), &JS_HANDLER.into())
            .ok()
            .and_then(|h| h.dyn_into::<Function>().ok());
        match handler {
            Some(f) => {
                let _ = f.call1(&JsValue::NULL, &JsValue::from_str(&message));
            }
            // No shell (e.g. wasm-bindgen-test): the console is all there is.
            None => web_sys::console::error_1(&JsValue::from_str(&message)),
        }
    }));
}
