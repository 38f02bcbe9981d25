//! The door to [`crate::app::clip_list::ClipList`]: the page's clip list
//! model (roles over the list, training sets, the apply menu). Everything
//! crosses as JSON text (the page parses it): roles as the Worker's
//! summaries write them (`{role, attribute?}`). (serde-wasm-bindgen values
//! were measured 22 kB gzip larger: a second set of serde instantiations.)

use super::{js_error, json_error};
use crate::app::clip_list;
use crate::app::protocol::TrainClipSpec;
use crate::filter::roles::Role;
use serde::Serialize;
use wasm_bindgen::prelude::*;

fn to_json(value: &impl Serialize) -> Result<String, JsValue> {
    serde_json::to_string(value).map_err(json_error)
}

fn role_of(text: &str) -> Result<Role, JsValue> {
    serde_json::from_str(text).map_err(|e| {
        js_error(
            "param.invalid",
            &format!("a role is {{role, attribute?}}: {e}"),
        )
    })
}

#[wasm_bindgen]
pub struct ClipList {
    list: clip_list::ClipList,
}

#[wasm_bindgen]
impl ClipList {
    #[wasm_bindgen(constructor)]
    pub fn new() -> ClipList {
        ClipList {
            list: clip_list::ClipList::new(),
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
        Ok(self.list.add(name, demo, given))
    }

    /// The clip loaded with its summary's `role` and guessed `content`;
    /// returns `[{clipId, role}]` (JSON), the roles that changed (its own first).
    pub fn loaded(
        &mut self,
        clip_id: &str,
        role: &str,
        content: Option<String>,
    ) -> Result<String, JsValue> {
        let changes = self.list.loaded(clip_id, role_of(role)?, content);
        to_json(&changes)
    }

    #[wasm_bindgen(js_name = setRole)]
    pub fn set_role(&mut self, clip_id: &str, role: &str) -> Result<(), JsValue> {
        self.list.set_role(clip_id, role_of(role)?);
        Ok(())
    }

    #[wasm_bindgen(js_name = setContent)]
    pub fn set_content(&mut self, clip_id: &str, content: &str) {
        self.list.set_content(clip_id, content);
    }

    /// The clip left the list; returns the roles that changed.
    pub fn remove(&mut self, clip_id: &str, was_picked: bool) -> Result<String, JsValue> {
        to_json(&self.list.remove(clip_id, was_picked))
    }

    pub fn choose(&mut self) {
        self.list.choose();
    }

    /// `{role, attribute?}`, or undefined while a clip without a given
    /// role loads.
    pub fn role(&self, clip_id: &str) -> Result<Option<String>, JsValue> {
        self.list.role(clip_id).map(to_json).transpose()
    }

    /// `[{attribute, clips: [{clipId, role, attribute?, content}], key}]`.
    #[wasm_bindgen(js_name = trainingSets)]
    pub fn training_sets(&self) -> Result<String, JsValue> {
        to_json(&self.list.training_sets())
    }

    /// `{options: [{clipId, label}], selected}` with `current` selected now.
    #[wasm_bindgen(js_name = applyMenu)]
    pub fn apply_menu(&self, current: Option<String>) -> Result<String, JsValue> {
        to_json(&self.list.apply_menu(current.as_deref()))
    }
}

impl Default for ClipList {
    fn default() -> Self {
        ClipList::new()
    }
}

/// The key of a training set given as `clips` (`[{clipId, role,
/// attribute?, content?}]`), as `trainingSets` keys them: a recipe's job
/// is then the same set as Train's.
#[wasm_bindgen(js_name = trainingSetKey)]
pub fn training_set_key(attribute: &str, clips: &str) -> Result<String, JsValue> {
    let clips: Vec<TrainClipSpec> = serde_json::from_str(clips)
        .map_err(|e| js_error("param.invalid", &format!("training set clips: {e}")))?;
    Ok(clip_list::set_key(attribute, &clips))
}
