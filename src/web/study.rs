//! The questionnaire's browser door (issue 7): JSON text in, JSON text out,
//! every decision in `crate::study`. The study page (www/study/*.js) calls
//! these on the main thread (cheap: designs, sessions, tables) and the
//! stimulus exports in its Worker (BVH parsing and filter application).

use super::{clip_object, core_error, from_json, js_error, set, to_json};
use crate::filter::FilterPredictor;
use crate::study::design::{paper_design, FilterSpec, InputSpec, StudyDesign};
use crate::study::report::{analyse_texts, ResultText};
use crate::study::share::{design_from_fragment, design_to_fragment};
use crate::study::stimulus::{
    demo_bvh, filter_from_link, filter_from_recipe, filtered_clip_with, input_clip, is_filter_link,
    is_recipe_link, read_filter, recipe_clip_urls,
};
use crate::study::{
    read_result_file, url_params_from_query, write_csv, write_json, AnalysisOptions,
    ParticipantSession, Rating, Response,
};
use js_sys::Object;
use std::collections::BTreeMap;
use wasm_bindgen::prelude::*;

fn design(text: &str) -> Result<StudyDesign, JsValue> {
    StudyDesign::from_json("study design", text).map_err(core_error)
}

/// The paper's design (every input, then every input x filter) as JSON.
#[wasm_bindgen(js_name = studyPaperDesign)]
pub fn study_paper_design(inputs_json: &str, filters_json: &str) -> Result<String, JsValue> {
    let inputs: Vec<InputSpec> = from_json("inputs", inputs_json)?;
    let filters: Vec<FilterSpec> = from_json("filters", filters_json)?;
    paper_design(&inputs, &filters)
        .map_err(core_error)
        .and_then(|d| to_json(&d))
}

/// The paper's 42-stimulus study over the "Reproduce the paper" grid:
/// `filter_links_json` is `[[attribute, link], ...]`, `base_url` the
/// dataset folder the grid read. Returns the design JSON.
#[wasm_bindgen(js_name = studyPaperGridDesign)]
pub fn study_paper_grid_design(base_url: &str, filter_links_json: &str) -> Result<String, JsValue> {
    let links: Vec<(String, String)> = from_json("filter links", filter_links_json)?;
    crate::app::paper::grid_study_design(base_url, &links)
        .map_err(core_error)
        .and_then(|d| to_json(&d))
}

/// Validates a design; returns it normalised (defaults filled in).
#[wasm_bindgen(js_name = studyCheckDesign)]
pub fn study_check_design(design_json: &str) -> Result<String, JsValue> {
    design(design_json).and_then(|d| to_json(&d))
}

/// `{fragment, length, recommendedMax}`: the link fragment (`sfs2.…`).
#[wasm_bindgen(js_name = studyLink)]
pub fn study_link(design_json: &str) -> Result<Object, JsValue> {
    let d = design(design_json)?;
    let out = Object::new();
    // One deflate: the length is the fragment's own.
    let fragment = design_to_fragment(&d);
    set(&out, "length", &(fragment.len() as u32).into());
    set(&out, "fragment", &fragment.into());
    set(
        &out,
        "recommendedMax",
        &(crate::study::share::RECOMMENDED_MAX_FRAGMENT_CHARS as u32).into(),
    );
    Ok(out)
}

/// The design a link fragment carries, as JSON.
#[wasm_bindgen(js_name = studyFromLink)]
pub fn study_from_link(fragment: &str) -> Result<String, JsValue> {
    design_from_fragment(fragment)
        .map_err(core_error)
        .and_then(|d| to_json(&d))
}

/// The query string's parameters (Prolific, MTurk, ...) as a JSON object.
#[wasm_bindgen(js_name = studyUrlParams)]
pub fn study_url_params(query: &str) -> Result<String, JsValue> {
    to_json(&url_params_from_query(query))
}

/// Tidy CSV of response rows given as JSON.
#[wasm_bindgen(js_name = studyResultsCsv)]
pub fn study_results_csv(rows_json: &str) -> Result<String, JsValue> {
    let rows: Vec<Response> = from_json("responses", rows_json)?;
    Ok(write_csv(&rows))
}

/// The JSON result file of response rows given as JSON.
#[wasm_bindgen(js_name = studyResultsJson)]
pub fn study_results_json(rows_json: &str) -> Result<String, JsValue> {
    let rows: Vec<Response> = from_json("responses", rows_json)?;
    Ok(write_json(&rows))
}

/// Reads a result file (CSV or JSON) into response rows (JSON).
#[wasm_bindgen(js_name = studyReadResults)]
pub fn study_read_results(file: &str, text: &str) -> Result<String, JsValue> {
    read_result_file(file, text)
        .map_err(core_error)
        .and_then(|rows| to_json(&rows))
}

/// The analysis view's report (see `study::report::Report`) as JSON.
/// `files_json` is `[{file, text}]`, `options_json` `{alpha, maxFailedChecks}`.
#[wasm_bindgen(js_name = studyAnalyse)]
pub fn study_analyse(
    design_json: &str,
    files_json: &str,
    options_json: &str,
) -> Result<String, JsValue> {
    let d = design(design_json)?;
    let files: Vec<ResultText> = from_json("result files", files_json)?;
    let options: AnalysisOptions = from_json("analysis options", options_json)?;
    analyse_texts(&d, &files, &options)
        .map_err(core_error)
        .and_then(|r| to_json(&r))
}

/// The BVH text of a demo clip named by `demo:<name>` (or `<name>`).
#[wasm_bindgen(js_name = studyDemoBvh)]
pub fn study_demo_bvh(name: &str) -> Result<String, JsValue> {
    demo_bvh(name).ok_or_else(|| js_error("param.invalid", &format!("no demo clip named {name:?}")))
}

/// The `#f=` share link (the codec's exact form) of a filter file, so a
/// study can carry a filter in its stimulus instead of a file URL.
#[wasm_bindgen(js_name = studyFilterShareLink)]
pub fn study_filter_share_link(
    file_name: &str,
    filter_json: &str,
    origin: &str,
) -> Result<String, JsValue> {
    let filter = read_filter(file_name, filter_json).map_err(core_error)?;
    crate::codec::filter_link(origin, &filter)
        .map(|l| l.link)
        .map_err(core_error)
}

/// One participant's session; the page stores every row `answer` returns.
#[wasm_bindgen]
pub struct StudySession {
    inner: ParticipantSession,
}

#[wasm_bindgen]
impl StudySession {
    /// Resumes from `stored_rows_json` (the rows already saved for this
    /// browser; `[]` for a fresh start). Stored rows' seed and index win.
    #[wasm_bindgen(constructor)]
    pub fn new(
        design_json: &str,
        participant_id: String,
        participant_index: u32,
        seed: u32,
        url_params_json: &str,
        stored_rows_json: &str,
    ) -> Result<StudySession, JsValue> {
        let d = design(design_json)?;
        let params: BTreeMap<String, String> = from_json("URL parameters", url_params_json)?;
        let stored: Vec<Response> = from_json("stored responses", stored_rows_json)?;
        ParticipantSession::resume(d, participant_id, participant_index, seed, params, &stored)
            .map(|inner| StudySession { inner })
            .map_err(core_error)
    }

    /// `{"phase": "consent" | "instructions" | "trial" | "complete", ...}`.
    pub fn phase(&self) -> Result<String, JsValue> {
        to_json(&self.inner.phase())
    }

    /// The current trial (`TrialView`) as JSON, or `undefined`.
    pub fn trial(&self) -> Result<Option<String>, JsValue> {
        self.inner.current_trial().map(|t| to_json(&t)).transpose()
    }

    /// Stimulus indices in this participant's order.
    pub fn order(&self) -> Vec<u32> {
        self.inner.order().iter().map(|&i| i as u32).collect()
    }

    #[wasm_bindgen(js_name = acceptConsent)]
    pub fn accept_consent(&mut self) -> Result<(), JsValue> {
        self.inner.accept_consent().map_err(core_error)
    }

    #[wasm_bindgen(js_name = startTrials)]
    pub fn start_trials(&mut self) -> Result<(), JsValue> {
        self.inner.start_trials().map_err(core_error)
    }

    /// Records `[{scaleId, levelIndex}]`; returns the rows to store (JSON).
    pub fn answer(
        &mut self,
        ratings_json: &str,
        watched_secs: f64,
        response_time_ms: f64,
    ) -> Result<String, JsValue> {
        let ratings: Vec<Rating> = from_json("ratings", ratings_json)?;
        self.inner
            .answer(&ratings, watched_secs, response_time_ms)
            .map_err(core_error)
            .and_then(|rows| to_json(&rows))
    }
}

/// An input stimulus: the BVH parsed, as a Player-ready clip object.
#[wasm_bindgen(js_name = stimulusInputClip)]
pub fn stimulus_input_clip(file_name: &str, bvh_text: &str) -> Result<Object, JsValue> {
    clip_object(&input_clip(file_name, bvh_text).map_err(core_error)?)
}

/// The study Worker's filters, each read and factored once, then applied
/// to every input that a study shows through it.
#[wasm_bindgen]
pub struct StimulusFilters {
    predictors: BTreeMap<String, FilterPredictor>,
}

impl Default for StimulusFilters {
    fn default() -> Self {
        Self::new()
    }
}

#[wasm_bindgen]
impl StimulusFilters {
    #[wasm_bindgen(constructor)]
    pub fn new() -> StimulusFilters {
        StimulusFilters {
            predictors: BTreeMap::new(),
        }
    }

    pub fn has(&self, name: &str) -> bool {
        self.predictors.contains_key(name)
    }

    /// Whether `reference` is a `#f=` share link (else a filter file URL).
    #[wasm_bindgen(js_name = isLink)]
    pub fn is_link(reference: &str) -> bool {
        is_filter_link(reference)
    }

    /// Reads a filter file (JSON text) under `name` (its URL).
    pub fn add(&mut self, name: &str, filter_json: &str) -> Result<(), JsValue> {
        let filter = read_filter(name, filter_json).map_err(core_error)?;
        self.insert(name, &filter)
    }

    /// Decodes a `#f=` share link; it is its own name.
    #[wasm_bindgen(js_name = addLink)]
    pub fn add_link(&mut self, link: &str) -> Result<(), JsValue> {
        let filter = filter_from_link(link).map_err(core_error)?;
        self.insert(link, &filter)
    }

    /// Whether `reference` is a `#r=` recipe link (trained from its clips).
    #[wasm_bindgen(js_name = isRecipe)]
    pub fn is_recipe(reference: &str) -> bool {
        is_recipe_link(reference)
    }

    /// The clip URLs a recipe link trains from, for the page to fetch.
    #[wasm_bindgen(js_name = recipeUrls)]
    pub fn recipe_urls(link: &str) -> Result<Vec<String>, JsValue> {
        recipe_clip_urls(link).map_err(core_error)
    }

    /// Trains a recipe link's filter from its clips' BVH texts (in
    /// `recipeUrls` order); the link is its name.
    #[wasm_bindgen(js_name = addRecipe)]
    pub fn add_recipe(&mut self, link: &str, bvh_texts: Vec<String>) -> Result<(), JsValue> {
        let filter = filter_from_recipe(link, &bvh_texts).map_err(core_error)?;
        self.insert(link, &filter)
    }
}

impl StimulusFilters {
    fn insert(&mut self, name: &str, filter: &crate::filter::StyleFilter) -> Result<(), JsValue> {
        let predictor = FilterPredictor::new(filter).map_err(core_error)?;
        self.predictors.insert(name.to_string(), predictor);
        Ok(())
    }
}

#[wasm_bindgen]
impl StimulusFilters {
    /// A filtered stimulus: the input BVH with filter `name` applied at
    /// `alpha`, as a Player-ready clip object.
    pub fn apply(
        &self,
        name: &str,
        file_name: &str,
        bvh_text: &str,
        alpha: f64,
    ) -> Result<Object, JsValue> {
        let predictor = self
            .predictors
            .get(name)
            .ok_or_else(|| js_error("param.invalid", &format!("no filter {name:?} was added")))?;
        let input = input_clip(file_name, bvh_text).map_err(core_error)?;
        clip_object(&filtered_clip_with(predictor, &input, alpha).map_err(core_error)?)
    }
}
