//! Share links in the page (issue 6): the door into `crate::codec::page`.
//! Everything is decided there; this converts to and from JS values.
//! Errors are JS `Error`s with the codec's stable code (`codec.*`).

use super::{core_error, js_error, set};
use crate::codec::joint_map::JointMapping;
use crate::codec::page::{
    filter_file_expected_joints, filter_file_share, fit_clip, job_recipe, job_recipe_share,
    map_clip_joints, open_link, JobClip, LinkShare, Opened,
};
use crate::codec::recipe::{Recipe, RecipeRole};
use crate::codec::QR_FORM_MAX_RMS_DEG;
use crate::codec::QR_MAX_BYTES;
use crate::filter::Preset;
use js_sys::{Array, Object, Uint8Array};
use serde::Deserialize;
use wasm_bindgen::prelude::*;

fn strings(items: impl IntoIterator<Item = impl AsRef<str>>) -> Array {
    items
        .into_iter()
        .map(|s| JsValue::from(s.as_ref()))
        .collect()
}

/// `{link, bytes, fitsQr, qrMaxBytes, qrSvg?}`.
fn share_object(share: &LinkShare) -> Object {
    let out = Object::new();
    set(&out, "link", &share.link.link.as_str().into());
    set(&out, "bytes", &(share.link.bytes as u32).into());
    set(&out, "fitsQr", &share.link.fits_qr.into());
    set(&out, "qrMaxBytes", &(QR_MAX_BYTES as u32).into());
    if let Some(svg) = &share.qr_svg {
        set(&out, "qrSvg", &svg.as_str().into());
    }
    out
}

/// The filter file with the page's strengths and parts (`shaping`, JSON
/// text of `filter::Shaping`) stored as its defaults: what Export filter
/// downloads and Share encodes. The same bytes when nothing changes.
#[wasm_bindgen(js_name = filterWithShaping)]
pub fn filter_with_shaping(
    file_name: &str,
    bytes: &[u8],
    shaping: &str,
) -> Result<Uint8Array, JsValue> {
    let shaping: crate::filter::Shaping = super::from_json("shaping", shaping)?;
    let out = crate::app::workspace::files::filter_file_with_shaping(file_name, bytes, &shaping)
        .map_err(core_error)?;
    Ok(Uint8Array::from(out.as_slice()))
}

/// The `#f=` links of a filter file at the app page `page_url` (its query
/// and fragment are dropped): the exact link as `share_object` gives it,
/// plus `compact: {link, bytes, fitsQr, qrMaxBytes, qrSvg, maxRmsDeg}` when
/// the filter has a QR-sized form (within `maxRmsDeg` of the exact one).
#[wasm_bindgen(js_name = shareFilterLink)]
pub fn share_filter_link(file_name: &str, bytes: &[u8], page_url: &str) -> Result<Object, JsValue> {
    let share = filter_file_share(file_name, bytes, page_url).map_err(core_error)?;
    let out = share_object(&share.exact);
    if let Some(compact) = &share.compact {
        let c = share_object(compact);
        set(&c, "maxRmsDeg", &QR_FORM_MAX_RMS_DEG.into());
        set(&out, "compact", &c);
    }
    Ok(out)
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct JobJson {
    attribute: String,
    preset: String,
    #[serde(default)]
    gp_cycles: Option<usize>,
    clips: Vec<JobClipJson>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobClipJson {
    url: String,
    /// `neutral` or `styled`.
    role: String,
    /// The content the user set in the clip's row, if any.
    #[serde(default)]
    content: Option<String>,
}

/// The `#r=` link of a training job given as JSON `{attribute, preset,
/// gpCycles?, clips: [{url, role, content?}]}` (clips in the job's order).
#[wasm_bindgen(js_name = shareRecipeLink)]
pub fn share_recipe_link(job_json: &str, page_url: &str) -> Result<Object, JsValue> {
    let bad = |reason: String| js_error("param.invalid", &format!("recipe job: {reason}"));
    let job: JobJson = super::from_json("recipe job", job_json)?;
    let preset =
        Preset::from_name(&job.preset).ok_or_else(|| bad(format!("preset {:?}", job.preset)))?;
    let clips = job
        .clips
        .into_iter()
        .map(|c| {
            let role = match c.role.as_str() {
                "neutral" => RecipeRole::Neutral,
                "styled" => RecipeRole::Styled,
                other => return Err(bad(format!("role {other:?}"))),
            };
            Ok(JobClip {
                url: c.url,
                role,
                content: c.content,
            })
        })
        .collect::<Result<Vec<_>, JsValue>>()?;
    job_recipe(&job.attribute, preset, job.gp_cycles, &clips)
        .and_then(|r| job_recipe_share(&r, page_url))
        .map(|s| share_object(&s))
        .map_err(core_error)
}

fn recipe_object(recipe: &Recipe) -> Object {
    let out = Object::new();
    set(&out, "kind", &"recipe".into());
    set(&out, "attribute", &recipe.attribute.as_str().into());
    set(&out, "preset", &recipe.preset.name().into());
    if let Some(c) = recipe.gp_cycles {
        set(&out, "gpCycles", &(c as u32).into());
    }
    set(&out, "baseUrl", &recipe.base_url.as_str().into());
    let clips = Array::new();
    for (i, c) in recipe.clips.iter().enumerate() {
        let clip = Object::new();
        set(&clip, "path", &c.path.as_str().into());
        set(&clip, "url", &recipe.url(i).unwrap_or_default().into());
        set(&clip, "content", &c.content.as_str().into());
        let role = match c.role {
            RecipeRole::Neutral => "neutral",
            RecipeRole::Styled => "styled",
        };
        set(&clip, "role", &role.into());
        clips.push(&clip);
    }
    set(&out, "clips", &clips);
    out
}

/// Decodes a link: `{kind: 'filter', attribute, preset, clips: [{name,
/// role}], expectedJoints, fileBytes: Uint8Array}` or `{kind: 'recipe',
/// attribute, preset, gpCycles?, baseUrl, clips: [{path, url, content,
/// role}]}`. Every link is hostile: a bad one is an Error with its code.
#[wasm_bindgen(js_name = shareOpenLink)]
pub fn share_open_link(link: &str) -> Result<Object, JsValue> {
    match open_link(link).map_err(core_error)? {
        Opened::Recipe(recipe) => Ok(recipe_object(&recipe)),
        Opened::Filter(f) => {
            let out = Object::new();
            set(&out, "kind", &"filter".into());
            set(&out, "attribute", &f.attribute.as_str().into());
            set(&out, "preset", &f.preset.as_str().into());
            let clips = Array::new();
            for (name, role) in &f.clips {
                let clip = Object::new();
                set(&clip, "name", &name.as_str().into());
                set(&clip, "role", &role.as_str().into());
                clips.push(&clip);
            }
            set(&out, "clips", &clips);
            set(&out, "expectedJoints", &strings(&f.expected_joints));
            set(
                &out,
                "fileBytes",
                &Uint8Array::from(f.file_bytes.as_slice()).into(),
            );
            Ok(out)
        }
    }
}

fn mapping_object(mapping: &JointMapping) -> Object {
    let out = Object::new();
    set(&out, "identity", &mapping.is_identity().into());
    let pairs = Array::new();
    for (filter_joint, clip_joint) in &mapping.pairs {
        pairs.push(&strings([filter_joint, clip_joint]));
    }
    set(&out, "pairs", &pairs);
    set(&out, "unmapped", &strings(&mapping.unmapped));
    out
}

/// How a clip's joints (`clip_joints`, its names) stand in for a filter's
/// `expected` joints: `{identity, pairs: [[filterJoint, clipJoint]],
/// unmapped}`.
#[wasm_bindgen(js_name = shareMapJoints)]
pub fn share_map_joints(expected: Vec<String>, clip_joints: Vec<String>) -> Object {
    mapping_object(&crate::codec::joint_map::map_joints(
        &expected,
        &clip_joints,
    ))
}

/// The joints a clip needs for the filter file `bytes` (motion root
/// first), as `shareOpenLink` lists a shared filter's: the page maps a
/// mismatched clip onto one of its own filters with them.
#[wasm_bindgen(js_name = filterExpectedJoints)]
pub fn filter_expected_joints(file_name: &str, bytes: &[u8]) -> Result<Array, JsValue> {
    filter_file_expected_joints(file_name, bytes)
        .map(strings)
        .map_err(core_error)
}

/// The user chose "Go on": the clip (BVH bytes) fitted to the filter's
/// joints (mapped joints renamed, unmapped ones added still), as `{name,
/// bvh}` for the page to load like a dropped file.
#[wasm_bindgen(js_name = shareFitClip)]
pub fn share_fit_clip(
    file_name: &str,
    bytes: &[u8],
    expected: Vec<String>,
) -> Result<Object, JsValue> {
    let clip = crate::motion::bvh::parse_bytes(file_name, bytes)
        .map_err(core_error)?
        .clip;
    let mapping = map_clip_joints(&expected, &clip);
    let fitted = fit_clip(&clip, &mapping);
    let out = Object::new();
    set(&out, "name", &fitted.name.as_str().into());
    set(&out, "bvh", &crate::motion::bvh::write(&fitted).into());
    Ok(out)
}
