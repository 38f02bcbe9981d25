//! The browser bench page's door: `BenchSession` holds the suite of
//! `crate::app::bench_suite` (the same workloads `stylefilter bench` times
//! natively) and times one workload per call with `performance.now()` as the
//! injected clock, so the Worker can post each figure as it comes.

use super::{core_error, js_error, json_error};
use crate::app::bench::{BenchConfig, Workload};
use crate::app::bench_suite;
// gloo-utils' serde bridge turns a `BenchResult` into a plain object through
// JSON, so the page's figures have exactly the shape of the CLI's `--json`
// output (null where a value is absent) and the e2e test compares like with
// like.
use gloo_utils::format::JsValueSerdeExt;
use js_sys::{Array, Reflect, Uint8Array};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Milliseconds from the global scope's `performance` (page or Worker).
fn performance() -> Result<web_sys::Performance, JsValue> {
    Reflect::get(&js_sys::global(), &"performance".into())?
        .dyn_into::<web_sys::Performance>()
        .map_err(|_| {
            js_error(
                "web.no_performance",
                "this global scope has no performance.now()",
            )
        })
}

/// The workloads left to time, in suite order.
#[wasm_bindgen]
pub struct BenchSession {
    workloads: Vec<Workload<'static>>,
    next: usize,
    config: BenchConfig,
    cold_calls: Option<u32>,
    performance: web_sys::Performance,
}

#[wasm_bindgen]
impl BenchSession {
    /// Builds the suite: `largestBytes` (a Uint8Array) is the BVH file the
    /// parse and kinematics figures use; `walks` an array of four
    /// Uint8Arrays, the walks of `BENCH_WALKS` in order (`walkNames` names
    /// them for errors). Training the filter the apply workloads use happens
    /// here, untimed, so this call takes one training's time. Each workload
    /// is timed for at least `minSecs` (after one untimed warm-up call), or,
    /// when `coldCalls` is 1 or more, as that many separately timed calls
    /// with no untimed warm-up (the first is cold), the fastest reported
    /// (as `stylefilter bench --cold N`).
    #[wasm_bindgen(constructor)]
    pub fn new(
        largest_name: String,
        largest_bytes: Vec<u8>,
        walk_names: Vec<String>,
        walks: Array,
        min_secs: f64,
        cold_calls: u32,
    ) -> Result<BenchSession, JsValue> {
        if walks.length() as usize != walk_names.len() {
            return Err(js_error(
                "param.invalid",
                "walks and walkNames differ in length",
            ));
        }
        let mut clips = Vec::with_capacity(walk_names.len());
        for (name, bytes) in walk_names.iter().zip(walks.iter()) {
            let bytes = bytes
                .dyn_into::<Uint8Array>()
                .map_err(|_| js_error("param.invalid", &format!("{name}: not a Uint8Array")))?
                .to_vec();
            let parsed = crate::motion::bvh::parse_bytes(name, &bytes).map_err(core_error)?;
            clips.push(parsed.clip);
        }
        let mut workloads =
            bench_suite::motion_suite(largest_name, largest_bytes).map_err(core_error)?;
        workloads.extend(bench_suite::filter_suite(clips).map_err(core_error)?);
        let min_secs = if min_secs.is_finite() {
            min_secs.max(0.0)
        } else {
            1.0
        };
        Ok(BenchSession {
            workloads,
            next: 0,
            config: BenchConfig {
                min_secs,
                ..BenchConfig::default()
            },
            cold_calls: (cold_calls > 0).then_some(cold_calls),
            performance: performance()?,
        })
    }

    /// Every workload's name, in the order `runNext` times them.
    pub fn names(&self) -> Vec<String> {
        self.workloads.iter().map(|w| w.name.clone()).collect()
    }

    /// Times the next workload and returns its result
    /// `{name, iterations, secs_per_iter, throughput_mb_per_s, error}`, or
    /// `undefined` when all are done.
    #[wasm_bindgen(js_name = runNext)]
    pub fn run_next(&mut self) -> Result<JsValue, JsValue> {
        let Some(workload) = self.workloads.get_mut(self.next) else {
            return Ok(JsValue::UNDEFINED);
        };
        self.next += 1;
        let performance = &self.performance;
        let mut now_secs = || performance.now() / 1e3;
        let result =
            bench_suite::time_workload(workload, &self.config, self.cold_calls, &mut now_secs);
        JsValue::from_serde(&result).map_err(json_error)
    }
}
