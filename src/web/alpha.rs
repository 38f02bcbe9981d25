//! The door to [`crate::app::workspace::local::LocalOutput`]: the page's own α
//! slider output, rebuilt from a Worker's `prepared` reply and drawn
//! without leaving wasm memory (`showIn` hands the frames to the
//! [`Player`] directly).
//!
//! JS-facing API: `new AlphaOutput(partsJson, values)` (the reply's
//! `parts` as JSON text and its Float64Array), `compute(alpha, speed,
//! shaping)` (returns the frame time; `speed` is `frameTime`, `resample` or
//! `keep`; `shaping` JSON text or undefined), `defaultShaping`,
//! `showIn(player)`, `checksum()`, `frames()` (a fresh Float32Array copy,
//! for checks),
//! getters `frameTimeSecs`, `frameCount`, `channelCount`, `alpha`,
//! `skeletonJson`.

use super::player::Player;
use super::{core_error, from_json, js_error, to_json};
use crate::app::workspace::local::LocalOutput;
use crate::filter::{Shaping, SpeedMode};
use js_sys::Float32Array;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
pub struct AlphaOutput {
    local: LocalOutput,
    /// The skeleton as the player's `setOutput` compares it (the clip
    /// summary's `skeletonJson` is the same text).
    skeleton_json: String,
}

#[wasm_bindgen]
impl AlphaOutput {
    #[wasm_bindgen(constructor)]
    pub fn new(parts_json: &str, values: &[f64]) -> Result<AlphaOutput, JsValue> {
        let local = LocalOutput::from_json(parts_json, values).map_err(core_error)?;
        let skeleton_json = to_json(local.skeleton())?;
        Ok(AlphaOutput {
            local,
            skeleton_json,
        })
    }

    /// The output at `alpha` (undefined: the filter's default), speed
    /// mode `speed` and `shaping` (JSON text of `filter::Shaping`:
    /// strengths, parts, contacts; undefined: the filter's stored
    /// strengths and parts, contacts off); returns its frame time. On an
    /// error the last output stays.
    pub fn compute(
        &mut self,
        alpha: Option<f64>,
        speed: &str,
        shaping: Option<String>,
    ) -> Result<f64, JsValue> {
        let speed: SpeedMode = serde_json::from_value(speed.into()).map_err(|_| {
            js_error(
                "param.invalid",
                &format!("speed must be frameTime, resample or keep, not {speed:?}"),
            )
        })?;
        let shaping: Option<Shaping> = shaping
            .map(|text| from_json("shaping", &text))
            .transpose()?;
        self.local
            .compute(alpha, speed, shaping)
            .map_err(core_error)
    }

    /// The filter's stored strengths and parts (contacts off) as JSON
    /// text: what the page's controls show for a newly chosen filter.
    #[wasm_bindgen(getter, js_name = defaultShaping)]
    pub fn default_shaping(&self) -> Result<String, JsValue> {
        to_json(self.local.default_shaping())
    }

    /// Puts the last output in `player` (its `setOutput` without the copy
    /// out to JS); returns the frame count.
    #[wasm_bindgen(js_name = showIn)]
    pub fn show_in(&self, player: &mut Player) -> Result<u32, JsValue> {
        player.set_output_frames(
            &self.skeleton_json,
            self.local.frame_time_secs(),
            self.local.frames(),
        )
    }

    /// `Σ frames[i] · (i mod 7 + 1)` over the last output's f32 frames, as
    /// the page's `checksum` of a Float32Array sums them (no copy).
    pub fn checksum(&self) -> f64 {
        self.local.checksum()
    }

    /// The last output's frames, copied into a fresh Float32Array.
    pub fn frames(&self) -> Float32Array {
        Float32Array::from(self.local.frames())
    }

    #[wasm_bindgen(getter, js_name = frameTimeSecs)]
    pub fn frame_time_secs(&self) -> f64 {
        self.local.frame_time_secs()
    }

    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> u32 {
        self.local.frame_count() as u32
    }

    #[wasm_bindgen(getter, js_name = channelCount)]
    pub fn channel_count(&self) -> u32 {
        self.local.channel_count() as u32
    }

    /// The α of the last output (NaN before the first).
    #[wasm_bindgen(getter)]
    pub fn alpha(&self) -> f64 {
        self.local.alpha()
    }

    #[wasm_bindgen(getter, js_name = skeletonJson)]
    pub fn skeleton_json(&self) -> String {
        self.skeleton_json.clone()
    }
}
