//! The file-level steps the CLI and the browser share, so that a filter
//! file or a filtered BVH made in the browser is byte for byte what
//! `stylefilter train` / `stylefilter apply` write for the same inputs.

use super::WorkspaceError;
use crate::filter::{Applied, ApplyOptions, SpeedMode, StyleFilter, TrainingClip};
use crate::roles::{training_contents, Role};
use crate::{bvh, Clip, Error};

/// Training clips with their roles, each content decided over the whole set
/// ([`training_contents`]: what the user gave, else the name's where it
/// pairs neutral with styled, else one shared content).
pub fn training_clips(clips: Vec<(Clip, Role, Option<String>)>) -> Vec<TrainingClip> {
    let contents = {
        let keys: Vec<(&str, &Role, Option<&str>)> = clips
            .iter()
            .map(|(clip, role, content)| (clip.name.as_str(), role, content.as_deref()))
            .collect();
        training_contents(&keys)
    };
    clips
        .into_iter()
        .zip(contents)
        .map(|((clip, role, _), content)| TrainingClip {
            clip,
            content,
            role,
        })
        .collect()
}

/// The filter file: compact JSON with exact float round trips (serde_json's
/// `float_roundtrip`), the bytes `stylefilter train` writes.
pub fn filter_file_bytes(filter: &StyleFilter) -> Result<Vec<u8>, Error> {
    serde_json::to_vec(filter).map_err(|e| {
        WorkspaceError::FilterFile {
            file: filter.attribute.clone(),
            reason: e.to_string(),
        }
        .into()
    })
}

/// Reads a filter file; `file_name` names it in the error.
pub fn read_filter_file(file_name: &str, bytes: &[u8]) -> Result<StyleFilter, Error> {
    // Through `from_str`, as every other JSON read here: `from_slice` would
    // monomorphise serde's visitors (Vec<f64>, strings, maps) a second time
    // for its byte reader, code the wasm carries twice.
    let text = std::str::from_utf8(bytes).map_err(|e| -> Error {
        WorkspaceError::FilterFile {
            file: file_name.to_string(),
            reason: format!("not a style filter file: not UTF-8 text ({e})"),
        }
        .into()
    })?;
    serde_json::from_str(text).map_err(|e| {
        WorkspaceError::FilterFile {
            file: file_name.to_string(),
            reason: format!("not a style filter file: {e}"),
        }
        .into()
    })
}

/// Apply options with the filter's default strength when none is given.
pub fn apply_options(filter: &StyleFilter, alpha: Option<f64>, speed: SpeedMode) -> ApplyOptions {
    ApplyOptions {
        alpha: alpha.unwrap_or(filter.default_alpha),
        speed,
        // The filter's stored posture/dynamics defaults; parts and
        // contacts are the caller's (the page's α path keeps them plain).
        shaping: crate::filter::Shaping {
            strengths: filter.default_strengths.unwrap_or_default(),
            ..Default::default()
        },
    }
}

/// The filtered clip as BVH text: the output of `stylefilter apply`.
pub fn filtered_bvh(applied: &Applied, options: &ApplyOptions) -> Result<String, Error> {
    Ok(bvh::write(&applied.output(options)?))
}

/// The file name an export gets: `dataset-1_walk_normal_001.bvh` filtered
/// by `elderish` becomes `dataset-1_walk_normal_001.elderish.bvh`.
pub fn export_file_name(clip_name: &str, attribute: &str) -> String {
    let base = clip_name.rsplit(['/', '\\']).next().unwrap_or(clip_name);
    let stem = base
        .strip_suffix(".bvh")
        .or_else(|| base.strip_suffix(".BVH"))
        .unwrap_or(base);
    let safe: String = attribute
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{stem}.{safe}.bvh")
}
