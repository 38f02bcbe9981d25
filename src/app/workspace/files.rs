//! The file-level steps the CLI and the browser share, so that a filter
//! file or a filtered BVH made in the browser is byte for byte what
//! `stylefilter train` / `stylefilter apply` write for the same inputs.

// The filter file is the filter layer's; the Worker and the CLI reach it here too.
pub use crate::filter::file::{filter_file_bytes, read_filter_file};
use crate::filter::roles::{training_contents, Role};
use crate::filter::{Applied, ApplyOptions, Shaping, SpeedMode, StyleFilter, TrainingClip};
use crate::motion::bvh;
use crate::{Clip, Error};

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

/// Apply options with the filter's default strength and shaping (its
/// stored strengths and parts, contacts off) where none is given.
pub fn apply_options(
    filter: &StyleFilter,
    alpha: Option<f64>,
    speed: SpeedMode,
    shaping: Option<Shaping>,
) -> ApplyOptions {
    ApplyOptions {
        alpha: alpha.unwrap_or(filter.default_alpha),
        speed,
        shaping: shaping.unwrap_or_else(|| filter.default_shaping()),
    }
}

/// The filter file `bytes` with `shaping`'s strengths and parts stored as
/// its defaults (what the page's Export filter and Share write, so the
/// file and its links apply as the user set the controls). The same bytes
/// back when they already store exactly these.
pub fn filter_file_with_shaping(
    file_name: &str,
    bytes: &[u8],
    shaping: &Shaping,
) -> Result<Vec<u8>, Error> {
    let mut filter = read_filter_file(file_name, bytes)?;
    let stored = filter.default_shaping();
    if stored.strengths == shaping.strengths && stored.parts == shaping.parts {
        return Ok(bytes.to_vec());
    }
    filter.set_default_shaping(shaping);
    Ok(filter_file_bytes(&filter)?)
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
