//! The Worker's door into [`crate::app::workspace::session::Session`]: headers
//! cross as JSON text, bulk data as fresh typed arrays the Worker transfers
//! (never views of wasm memory, which cannot be transferred).

use crate::app::protocol::{Kind, PROTOCOL_VERSION};
use crate::app::workspace::session::{next_budget, Bulk, Outgoing, Session};
use js_sys::{Float32Array, Float64Array, Object, Uint8Array};
use wasm_bindgen::prelude::*;

/// One Worker's app session.
#[wasm_bindgen]
pub struct WorkerSession {
    session: Session,
}

/// `{header, frames?, bytes?, values?, startJob?}`: `header` is the
/// reply's JSON.
/// The frames are copied into a fresh Float32Array (the Worker transfers
/// it) and their buffer goes back to `session` for the next reply.
fn to_js(out: Outgoing, session: &mut Session) -> Object {
    if out.panic_requested {
        panic!("deliberate panic requested by the worker (debugPanic)");
    }
    let result = Object::new();
    super::set(&result, "header", &out.json.into());
    match out.bulk {
        Bulk::None => {}
        Bulk::Frames(values) => {
            super::set(
                &result,
                "frames",
                &Float32Array::from(values.as_slice()).into(),
            );
            session.recycle_frames(values);
        }
        Bulk::Bytes(bytes) => {
            super::set(&result, "bytes", &Uint8Array::from(bytes.as_slice()).into())
        }
        Bulk::Values(values) => super::set(
            &result,
            "values",
            &Float64Array::from(values.as_slice()).into(),
        ),
    }
    if let Some(job) = out.start_job {
        super::set(&result, "startJob", &job.into());
    }
    result
}

impl Default for WorkerSession {
    fn default() -> Self {
        WorkerSession::new()
    }
}

#[wasm_bindgen]
impl WorkerSession {
    #[wasm_bindgen(constructor)]
    pub fn new() -> WorkerSession {
        WorkerSession {
            session: Session::new(),
        }
    }

    /// Handles a request header (JSON) with its bulk bytes, if any.
    pub fn handle(&mut self, header: &str, bytes: Option<Vec<u8>>) -> Object {
        let out = self.session.handle_json(header, bytes.as_deref());
        to_js(out, &mut self.session)
    }

    /// One step of a training job; `undefined` once the job is gone.
    pub fn step(&mut self, job_id: &str, budget: u32, elapsed_secs: f64) -> Option<Object> {
        let out = self.session.step(job_id, budget as usize, elapsed_secs)?;
        Some(to_js(out, &mut self.session))
    }
}

/// `{version, kinds: {name: name}}`: every Worker message kind of
/// `app::protocol::Kind`. The build writes it into `pkg/protocol.js`
/// (scripts/web-gen.mjs), so JS never spells a kind itself.
#[wasm_bindgen(js_name = workerProtocol)]
pub fn worker_protocol() -> Object {
    let kinds = Object::new();
    for kind in Kind::ALL {
        super::set(&kinds, kind.name(), &kind.name().into());
    }
    let out = Object::new();
    super::set(&out, "version", &PROTOCOL_VERSION.into());
    super::set(&out, "kinds", &kinds);
    out
}

/// The next step's cycle budget for a step time of about `target_ms`.
#[wasm_bindgen(js_name = nextBudget)]
pub fn next_step_budget(budget: u32, last_step_ms: f64, target_ms: f64) -> u32 {
    next_budget(budget as usize, last_step_ms, target_ms) as u32
}
