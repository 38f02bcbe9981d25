//! Turning a stimulus into the clip a participant sees: an input is its BVH
//! parsed; a filtered output is its input's BVH with the filter applied at
//! the stimulus's α (the paper's eq. 9, timing by the step ratio as in the
//! paper). The page fetches the BVH and filter files and calls these in a
//! Worker; errors carry the file names so a broken study link says which
//! file is at fault.

use super::StudyError;
use crate::filter::{ApplyOptions, FilterPredictor, SpeedMode, StyleFilter};
use crate::motion::bvh;
use crate::motion::Clip;
use crate::Error;

/// Parses an input stimulus's BVH text (warnings are dropped: a study shows
/// the motion, it does not audit the file).
pub fn input_clip(file_name: &str, bvh_text: &str) -> Result<Clip, Error> {
    Ok(bvh::parse(file_name, bvh_text)?.clip)
}

/// The URL scheme naming a demo clip (`demo:demo_walk_neutral`): the page
/// generates it instead of fetching, so a study can show the app's demo
/// motions without hosting files.
pub const DEMO_SCHEME: &str = "demo:";

/// The BVH text of demo clip `name` (two cycles, as the app plays it), or
/// `None` for a name the catalog lacks.
pub fn demo_bvh(name: &str) -> Option<String> {
    let name = name.strip_prefix(DEMO_SCHEME).unwrap_or(name);
    let (content, style) = crate::app::demo::find_demo(name)?;
    Some(bvh::write(&crate::app::demo::demo_clip(content, style, 2)))
}

/// Reads a filter file (the JSON `stylefilter train` and the app write).
pub fn read_filter(file_name: &str, json: &str) -> Result<StyleFilter, Error> {
    serde_json::from_str(json).map_err(|e| StudyError::json(file_name, &e).into())
}

/// True when a stimulus's filter reference is a share link (`…#f=…` or a
/// bare `f=…`) rather than a filter file URL.
pub fn is_filter_link(reference: &str) -> bool {
    reference.starts_with("f=") || reference.contains("#f=")
}

/// True when a stimulus's filter reference is a recipe link (`…#r=…` or a
/// bare `r=…`): the filter is trained from the recipe's clips, which the
/// page fetches ([`recipe_clip_urls`]).
pub fn is_recipe_link(reference: &str) -> bool {
    reference.starts_with("r=") || reference.contains("#r=")
}

/// The filter a `#f=` share link carries (the codec's format, issue 6). A
/// `#r=` recipe link names training, not a filter: it goes through
/// [`filter_from_recipe`].
pub fn filter_from_link(link: &str) -> Result<StyleFilter, Error> {
    match crate::codec::decode_link(link)? {
        crate::codec::Shared::Filter(filter) => Ok(*filter),
        crate::codec::Shared::Recipe(_) => Err(StudyError::Design {
            reason: "a recipe link (#r=) is trained from its clips, not read as a filter".into(),
        }
        .into()),
    }
}

fn recipe_of(link: &str) -> Result<crate::codec::recipe::Recipe, Error> {
    match crate::codec::decode_link(link)? {
        crate::codec::Shared::Recipe(recipe) => Ok(recipe),
        crate::codec::Shared::Filter(_) => Err(StudyError::Design {
            reason: "a filter link (#f=) carries its filter; it has no clips to fetch".into(),
        }
        .into()),
    }
}

/// The absolute URLs of a recipe link's clips, in recipe order.
pub fn recipe_clip_urls(link: &str) -> Result<Vec<String>, Error> {
    let recipe = recipe_of(link)?;
    Ok((0..recipe.clips.len())
        .filter_map(|i| recipe.url(i))
        .collect())
}

/// Trains the filter a recipe link names from its clips' BVH texts (in
/// [`recipe_clip_urls`] order): the same training, and so the same filter
/// bytes, as the app's retraining of that link.
pub fn filter_from_recipe(link: &str, bvh_texts: &[String]) -> Result<StyleFilter, Error> {
    let recipe = recipe_of(link)?;
    let clips = recipe
        .clips
        .iter()
        .zip(bvh_texts)
        .map(|(c, text)| Ok(bvh::parse(c.file_name(), text)?.clip))
        .collect::<Result<Vec<Clip>, Error>>()?;
    if clips.len() != recipe.clips.len() {
        return Err(StudyError::Design {
            reason: format!(
                "the recipe names {} clips, {} were given",
                recipe.clips.len(),
                clips.len()
            ),
        }
        .into());
    }
    let mut learner = recipe.learner(clips)?;
    learner.run()?;
    learner.finish()
}

/// The output stimulus: `filter` applied to the input at strength `alpha`,
/// frame time scaled by the filter's step ratio (SpeedMode::FrameTime, the
/// paper's `fps_out = fps_in · δθ_A`).
pub fn filtered_clip(input: &Clip, filter: &StyleFilter, alpha: f64) -> Result<Clip, Error> {
    filtered_clip_with(&FilterPredictor::new(filter)?, input, alpha)
}

/// [`filtered_clip`] with a predictor built once: a study applies each
/// filter to every input, and factoring the model is the fixed cost.
pub fn filtered_clip_with(
    predictor: &FilterPredictor,
    input: &Clip,
    alpha: f64,
) -> Result<Clip, Error> {
    predictor.apply(
        input,
        &ApplyOptions {
            alpha,
            speed: SpeedMode::FrameTime,
            ..Default::default()
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
    use crate::filter::{LearnParams, Preset};

    fn demo_filter() -> StyleFilter {
        demo_walk_filter("old", LearnParams::preset(Preset::Unified))
    }

    #[test]
    fn filtered_clip_keeps_the_layout_and_moves_poses_only_when_alpha_is_nonzero() {
        let filter = demo_filter();
        let json = serde_json::to_string(&filter).unwrap();
        let filter = read_filter("old.json", &json).unwrap();
        let bvh_text = bvh::write(&demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2));
        let input = input_clip("walk.bvh", &bvh_text).unwrap();
        let out = filtered_clip(&input, &filter, 1.5).unwrap();
        assert_eq!(out.frame_count(), input.frame_count());
        assert_eq!(out.channel_count(), input.channel_count());
        assert!(out.values.iter().all(|v| v.is_finite()));
        let moved = out
            .values
            .iter()
            .zip(&input.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            moved > 1e-3,
            "alpha 1.5 changes the motion (max change {moved})"
        );
        // The paper's timing, following the strength: fps_out = fps_in * ratio^α.
        let want = input.frame_time_secs / filter.step_ratio.powf(1.5);
        assert!((out.frame_time_secs - want).abs() < 1e-12);
        let still = filtered_clip(&input, &filter, 0.0).unwrap();
        let drift = still
            .values
            .iter()
            .zip(&input.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // Round trip through exp-map features and back: 1e-6 rad / cm.
        assert!(drift < 1e-6, "alpha 0 reproduces the input (drift {drift})");
        assert_eq!(still.frame_time_secs, input.frame_time_secs);
    }

    #[test]
    fn demo_clips_come_as_bvh_text_the_parser_reads_back() {
        let text = demo_bvh("demo:demo_walk_old").unwrap();
        let clip = input_clip("demo_walk_old", &text).unwrap();
        let direct = demo_clip(DemoContent::Walk, DemoStyle::Old, 2);
        assert_eq!(clip.frame_count(), direct.frame_count());
        assert_eq!(clip.channel_count(), direct.channel_count());
        assert_eq!(
            demo_bvh("demo_walk_old"),
            Some(text),
            "the scheme is optional"
        );
        assert_eq!(demo_bvh("demo:demo_fly_neutral"), None);
    }

    #[test]
    fn a_filter_share_link_gives_the_same_output_as_the_filter_file() {
        let filter = demo_filter();
        let link = crate::codec::filter_link("https://example.org/app/", &filter)
            .unwrap()
            .link;
        assert!(is_filter_link(&link));
        assert!(!is_filter_link("https://example.org/old.json"));
        let decoded = filter_from_link(&link).unwrap();
        let input = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
        let want = filtered_clip(&input, &filter, 1.5).unwrap();
        let got = filtered_clip(&input, &decoded, 1.5).unwrap();
        // The exact link form round-trips the filter bit for bit.
        assert_eq!(got.values, want.values);
        assert_eq!(got.frame_time_secs, want.frame_time_secs);
        let bare = &link[link.find("#f=").unwrap() + 1..];
        assert!(filter_from_link(bare).is_ok(), "a bare f= value reads too");
        let e = filter_from_link("https://example.org/#f=AAAA").unwrap_err();
        assert!(e.code().starts_with("codec."), "{}", e.code());
    }

    #[test]
    fn broken_files_report_their_names_and_codes() {
        let e = read_filter("fem.json", "{\"format_version\": 1,").unwrap_err();
        assert_eq!(e.code(), "study.json");
        assert!(e.to_string().starts_with("fem.json:1:"), "{e}");
        let e = input_clip("walk.bvh", "HIERARCHY\nROOT").unwrap_err();
        assert!(e.code().starts_with("bvh."), "{}", e.code());
        assert!(e.to_string().contains("walk.bvh"), "{e}");
    }
}
