//! The door to [`crate::app::page_model::PageModel`]: the page's model
//! (the clip list's roles, training sets and apply menu; the training jobs
//! and their runs; the filter menu; the α path's prepared pair).
//! Everything crosses as
//! JSON text (the page parses it) or plain values:
//! roles as the Worker's summaries write them (`{role, attribute?}`).
//! (serde-wasm-bindgen values were measured 22 kB gzip larger: a second
//! set of serde instantiations.)

use super::{from_json, to_json};
use crate::app::alpha_path::Dropped;
use crate::app::filter_menu::ChosenClip;
use crate::app::page_model;
use crate::app::protocol::{TrainClipSpec, TrainParams};
use crate::codec::page::filter_file_expected_joints;
use crate::filter::roles::Role;
use wasm_bindgen::prelude::*;

fn role_of(text: &str) -> Result<Role, JsValue> {
    from_json("a role is {role, attribute?}", text)
}

#[wasm_bindgen]
pub struct PageModel {
    model: page_model::PageModel,
}

#[wasm_bindgen]
impl PageModel {
    #[wasm_bindgen(constructor)]
    pub fn new() -> PageModel {
        PageModel {
            model: page_model::PageModel::new(),
        }
    }

    /// Lists a loading clip; returns its id. `given`: its source's role
    /// (undefined: guessed from its name once loaded).
    pub fn add(
        &mut self,
        name: &str,
        demo: bool,
        given: Option<String>,
    ) -> Result<String, JsValue> {
        let given = given.as_deref().map(role_of).transpose()?;
        Ok(self.model.clips.add(name, demo, given))
    }

    /// The clip loaded with its summary's `role` and guessed `content`;
    /// returns `[{clipId, role}]` (JSON), the roles that changed (its own first).
    pub fn loaded(
        &mut self,
        clip_id: &str,
        role: &str,
        content: Option<String>,
    ) -> Result<String, JsValue> {
        let changes = self.model.clips.loaded(clip_id, role_of(role)?, content);
        to_json(&changes)
    }

    #[wasm_bindgen(js_name = setRole)]
    pub fn set_role(&mut self, clip_id: &str, role: &str) -> Result<(), JsValue> {
        self.model.clips.set_role(clip_id, role_of(role)?);
        Ok(())
    }

    #[wasm_bindgen(js_name = setContent)]
    pub fn set_content(&mut self, clip_id: &str, content: &str) {
        self.model.clips.set_content(clip_id, content);
    }

    /// The clip left the list; returns the roles that changed.
    pub fn remove(&mut self, clip_id: &str, was_picked: bool) -> Result<String, JsValue> {
        to_json(&self.model.clips.remove(clip_id, was_picked))
    }

    pub fn choose(&mut self) {
        self.model.clips.choose();
    }

    /// `{role, attribute?}`, or undefined while a clip without a given
    /// role loads.
    pub fn role(&self, clip_id: &str) -> Result<Option<String>, JsValue> {
        self.model.clips.role(clip_id).map(to_json).transpose()
    }

    /// `{options: [{clipId, label}], selected}` with `current` selected now.
    #[wasm_bindgen(js_name = applyMenu)]
    pub fn apply_menu(&self, current: Option<String>) -> Result<String, JsValue> {
        to_json(&self.model.clips.apply_menu(current.as_deref()))
    }

    /// Train pressed with the settings `params` (`{preset, gpCycles?}`):
    /// `{jobs: [jobId], note: {text, code}?, selectFilter?}`.
    pub fn train(&mut self, params: &str) -> Result<String, JsValue> {
        let params: TrainParams = from_json("training settings", params)?;
        to_json(&self.model.train(&params))
    }

    /// A job for `specs` (`[{clipId, role, attribute?, content?}]`, listed clips)
    /// with its own settings `params` (a recipe's; undefined: the page's
    /// at each run); returns its id.
    #[wasm_bindgen(js_name = addJob)]
    pub fn add_job(
        &mut self,
        attribute: &str,
        specs: &str,
        params: Option<String>,
    ) -> Result<String, JsValue> {
        let specs: Vec<TrainClipSpec> = from_json("job clips", specs)?;
        let fixed = params
            .map(|p| from_json::<TrainParams>("training settings", &p))
            .transpose()?;
        Ok(self.model.add_job(attribute, specs, fixed))
    }

    /// A new run of `jobId` with the page's settings `params`; `loads`:
    /// each Worker slot's running runs, -1 when not started. Returns the
    /// job (as `jobs` lists it), undefined for no such job.
    #[wasm_bindgen(js_name = startRun)]
    pub fn start_run(
        &mut self,
        job_id: &str,
        params: &str,
        loads: &[i32],
    ) -> Result<Option<String>, JsValue> {
        let params: TrainParams = from_json("training settings", params)?;
        self.model
            .start_run(job_id, params, loads)
            .map(to_json)
            .transpose()
    }

    #[wasm_bindgen(js_name = isCurrent)]
    pub fn is_current(&self, run_id: &str) -> bool {
        self.model.is_current(run_id)
    }

    #[wasm_bindgen(js_name = runningRun)]
    pub fn running_run(&self, job_id: &str) -> Option<String> {
        self.model.running_run(job_id)
    }

    /// Run `runId` trained (`notes`: JSON text of strings): the job,
    /// undefined when a later run replaced it.
    pub fn trained(
        &mut self,
        run_id: &str,
        secs: f64,
        step_ratio: f64,
        notes: &str,
    ) -> Result<Option<String>, JsValue> {
        let notes: Vec<String> = from_json("notes", notes)?;
        self.model
            .trained(run_id, secs, step_ratio, &notes)
            .map(to_json)
            .transpose()
    }

    /// Run `runId` ended with an error (or cancelled): the job, undefined
    /// when a later run replaced it.
    pub fn failed(
        &mut self,
        run_id: &str,
        code: &str,
        message: &str,
    ) -> Result<Option<String>, JsValue> {
        self.model
            .failed(run_id, code, message)
            .map(to_json)
            .transpose()
    }

    #[wasm_bindgen(js_name = removeJob)]
    pub fn remove_job(&mut self, job_id: &str) {
        self.model.remove_job(job_id);
    }

    /// Every job: `[{id, attribute, specs: [{clipId, name, role,
    /// attribute?, content}], runs, runId, slot, runParams, state, text,
    /// filterId, label}]`.
    pub fn jobs(&self) -> Result<String, JsValue> {
        to_json(&self.model.jobs())
    }

    // --- the filter menu (app::filter_menu) ---

    /// Lists filter `id` under `label`, with the joints its file
    /// (`fileName`, `bytes`) expects; a file that gives none fits any clip.
    #[wasm_bindgen(js_name = listFilter)]
    pub fn list_filter(&mut self, id: &str, label: &str, file_name: &str, bytes: &[u8]) {
        let expected = filter_file_expected_joints(file_name, bytes).unwrap_or_default();
        self.model.filters.list(id, label, expected);
    }

    #[wasm_bindgen(js_name = removeFilter)]
    pub fn remove_filter(&mut self, id: &str) {
        self.model.filters.remove(id);
    }

    /// `{options: [{filterId, label, fits}], selected}` for the loaded
    /// clip `clipName` with joint names `joints` (JSON text; undefined:
    /// no clip chosen) and `current` selected now.
    #[wasm_bindgen(js_name = filterMenu)]
    pub fn filter_menu(
        &self,
        clip_name: Option<String>,
        joints: Option<String>,
        current: Option<String>,
    ) -> Result<String, JsValue> {
        let joints: Option<Vec<String>> =
            joints.map(|j| from_json("joint names", &j)).transpose()?;
        let clip = clip_name
            .as_deref()
            .zip(joints.as_deref())
            .map(|(name, joints)| ChosenClip { name, joints });
        to_json(&self.model.filters.menu(clip, current.as_deref()))
    }

    // --- the α path (app::alpha_path): ids of the filter and clip ---

    #[wasm_bindgen(js_name = isPrepared)]
    pub fn is_prepared(&self, filter_id: &str, clip_id: &str) -> bool {
        self.model.alpha.is_prepared(filter_id, clip_id)
    }

    #[wasm_bindgen(js_name = preparedFilterIs)]
    pub fn prepared_filter_is(&self, filter_id: &str) -> bool {
        self.model.alpha.prepared_filter_is(filter_id)
    }

    #[wasm_bindgen(js_name = preparedClip)]
    pub fn prepared_clip(&self) -> Option<String> {
        self.model.alpha.prepared_clip().map(String::from)
    }

    #[wasm_bindgen(js_name = outputShown)]
    pub fn output_shown(&self) -> bool {
        self.model.alpha.output_shown()
    }

    #[wasm_bindgen(js_name = applyInFlight)]
    pub fn apply_in_flight(&self) -> bool {
        self.model.alpha.in_flight()
    }

    #[wasm_bindgen(js_name = applyBegin)]
    pub fn apply_begin(&mut self) -> bool {
        self.model.alpha.begin()
    }

    #[wasm_bindgen(js_name = applyEnd)]
    pub fn apply_end(&mut self) -> bool {
        self.model.alpha.end()
    }

    pub fn preparing(&mut self, filter_id: &str, clip_id: &str) {
        self.model.alpha.preparing(filter_id, clip_id);
    }

    pub fn came(&mut self, filter_id: &str, clip_id: &str) -> bool {
        self.model.alpha.came(filter_id, clip_id)
    }

    /// `nowFilter`/`nowClip`: the pair the controls choose now (undefined: none).
    pub fn settle(
        &mut self,
        filter_id: &str,
        clip_id: &str,
        now_filter: Option<String>,
        now_clip: Option<String>,
    ) -> bool {
        let now = now_filter.as_deref().zip(now_clip.as_deref());
        self.model.alpha.settle(filter_id, clip_id, now)
    }

    #[wasm_bindgen(js_name = showOutput)]
    pub fn show_output(&mut self) {
        self.model.alpha.show();
    }

    #[wasm_bindgen(js_name = hideOutput)]
    pub fn hide_output(&mut self) {
        self.model.alpha.hide();
    }

    /// `''` (nothing held of it), `'hidden'` or `'shown'` (free the held
    /// output; off the player too).
    #[wasm_bindgen(js_name = dropFilter)]
    pub fn drop_filter(&mut self, filter_id: &str) -> String {
        dropped(self.model.alpha.drop_filter(filter_id))
    }

    #[wasm_bindgen(js_name = dropClip)]
    pub fn drop_clip(&mut self, clip_id: &str) -> String {
        dropped(self.model.alpha.drop_clip(clip_id))
    }
}

impl Default for PageModel {
    fn default() -> Self {
        PageModel::new()
    }
}

fn dropped(d: Dropped) -> String {
    match d {
        Dropped::Nothing => "",
        Dropped::Hidden => "hidden",
        Dropped::Shown => "shown",
    }
    .into()
}
