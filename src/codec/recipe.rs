//! Recipe links (`#r=`): instead of the filter, how to make it again — the
//! training clips' URLs (public data such as the Bandai Namco dataset),
//! their contents and roles, the attribute, the preset and its one
//! overridable knob. A few hundred bytes. Training is deterministic, so
//! the receiver's Worker ends with the sender's filter bit for bit (same
//! clip bytes, same preset, same build: a release that changes a preset's
//! defaults, as the MGPM fit settings did, retrains an older link to that
//! release's filter).
//!
//! URLs are hostile input too: the base must be `http(s)://` and every
//! clip path a plain relative path (no scheme, no `..`, URL-safe
//! characters only), so a recipe can only ever fetch files below its base.

use super::envelope::{open, seal, Kind};
use super::error::{check_text, CodecError};
use super::limits::{MAX_CLIPS, MAX_LABEL_BYTES, MAX_NAME_BYTES};
use super::wire::{Reader, Writer};
use crate::filter::roles::Role;
use crate::filter::{LearnParams, Learner, Preset, TrainingClip};
use crate::motion::Clip;
use crate::Error;

/// The recipe format [`encode`] writes.
pub const RECIPE_VERSION: u8 = 1;
const MAX_RECIPE_BODY: usize = 16 * 1024;
const MAX_URL_BYTES: usize = 512;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecipeRole {
    Neutral,
    Styled,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RecipeClip {
    /// Path below [`Recipe::base_url`].
    pub path: String,
    /// Clips are phase-matched within a content.
    pub content: String,
    pub role: RecipeRole,
}

impl RecipeClip {
    /// The clip's name when retrained: its path's last segment, the file
    /// name the sender trained on (the page, the study Worker and the CLI
    /// all name it so, and the name is in the filter's provenance).
    pub fn file_name(&self) -> &str {
        self.path.rsplit('/').next().unwrap_or(&self.path)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Recipe {
    pub attribute: String,
    pub preset: Preset,
    /// SCG cycles per GP, when not the preset's.
    pub gp_cycles: Option<usize>,
    /// `http(s)://...`, ending in `/`.
    pub base_url: String,
    pub clips: Vec<RecipeClip>,
}

impl Recipe {
    /// The URL of clip `i`.
    pub fn url(&self, i: usize) -> Option<String> {
        self.clips
            .get(i)
            .map(|c| format!("{}{}", self.base_url, c.path))
    }

    /// The training parameters the recipe names.
    pub fn params(&self) -> LearnParams {
        let mut params = LearnParams::preset(self.preset);
        if let Some(cycles) = self.gp_cycles {
            params.gp_cycles = cycles;
        }
        params
    }

    /// A learner for the recipe, given its clips (parsed, in recipe order).
    pub fn learner(&self, clips: Vec<Clip>) -> Result<Learner, Error> {
        if clips.len() != self.clips.len() {
            return Err(Error::Param {
                name: "recipe clips",
                reason: format!("{} clips for a recipe of {}", clips.len(), self.clips.len()),
            });
        }
        let training: Vec<TrainingClip> = clips
            .into_iter()
            .zip(&self.clips)
            .map(|(clip, c)| TrainingClip {
                clip,
                content: c.content.clone(),
                role: match c.role {
                    RecipeRole::Neutral => Role::Neutral,
                    RecipeRole::Styled => Role::Styled {
                        attribute: self.attribute.clone(),
                    },
                },
            })
            .collect();
        Learner::new(&training, self.params())
    }

    fn check(&self) -> Result<(), CodecError> {
        check_text("recipe attribute", &self.attribute, MAX_LABEL_BYTES)?;
        check_base_url(&self.base_url)?;
        if let Some(c) = self.gp_cycles {
            if !(1..=100_000).contains(&c) {
                return Err(CodecError::Invalid {
                    field: "recipe gp cycles",
                    reason: format!("{c} is outside 1..=100000"),
                });
            }
        }
        if self.clips.len() < 2 {
            return Err(CodecError::Invalid {
                field: "recipe clips",
                reason: "training needs at least one neutral and one styled clip".into(),
            });
        }
        for c in &self.clips {
            check_path(&c.path)?;
            check_text("recipe content", &c.content, MAX_NAME_BYTES)?;
        }
        Ok(())
    }
}

fn check_base_url(url: &str) -> Result<(), CodecError> {
    let bad = |reason| {
        Err(CodecError::BadText {
            field: "recipe base URL",
            value: url.chars().take(80).collect(),
            reason,
        })
    };
    if !(url.starts_with("https://") || url.starts_with("http://")) {
        return bad("not an http(s) URL");
    }
    if !url.ends_with('/') {
        return bad("must end with /");
    }
    if url.len() > MAX_URL_BYTES {
        return bad("too long");
    }
    if !url.bytes().all(url_safe) {
        return bad("characters not allowed in a URL");
    }
    Ok(())
}

/// Unreserved and path characters, plus `%` escapes and `:` (ports).
fn url_safe(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b"-._~/%:".contains(&b)
}

fn check_path(path: &str) -> Result<(), CodecError> {
    let bad = |reason| {
        Err(CodecError::BadText {
            field: "recipe clip path",
            value: path.chars().take(80).collect(),
            reason,
        })
    };
    if path.is_empty() || path.len() > 2 * MAX_NAME_BYTES {
        return bad("empty or too long");
    }
    if path.starts_with('/') || path.contains(':') || path.split('/').any(|s| s == "..") {
        return bad("not a plain relative path");
    }
    if !path.bytes().all(url_safe) {
        return bad("characters not allowed in a URL");
    }
    Ok(())
}

/// The `r=` payload of `recipe`.
pub fn encode(recipe: &Recipe) -> Result<String, CodecError> {
    recipe.check()?;
    let mut w = Writer::default();
    w.str(&recipe.attribute);
    w.u8(match recipe.preset {
        Preset::Paper => 0,
        Preset::Unified => 1,
        Preset::Carry => 2,
    });
    w.usize(recipe.gp_cycles.unwrap_or(0));
    w.str(&recipe.base_url);
    w.usize(recipe.clips.len());
    for c in &recipe.clips {
        w.str(&c.path);
        w.str(&c.content);
        w.u8(match c.role {
            RecipeRole::Neutral => 0,
            RecipeRole::Styled => 1,
        });
    }
    Ok(seal(Kind::Recipe, RECIPE_VERSION, &w.bytes))
}

/// Reads an `r=` payload.
pub fn decode(payload: &str) -> Result<Recipe, CodecError> {
    let (version, body) = open(Kind::Recipe, payload, MAX_RECIPE_BODY)?;
    if version != 1 {
        return Err(CodecError::Version {
            found: version,
            supported: RECIPE_VERSION,
        });
    }
    let mut r = Reader::new(&body);
    let attribute = r.str("recipe attribute", MAX_LABEL_BYTES)?;
    let preset = match r.u8("recipe preset")? {
        0 => Preset::Paper,
        1 => Preset::Unified,
        2 => Preset::Carry,
        other => {
            return Err(CodecError::Invalid {
                field: "recipe preset",
                reason: format!("unknown preset {other}"),
            })
        }
    };
    let cycles = r.count("recipe gp cycles", 100_000)?;
    let base_url = r.str("recipe base URL", MAX_URL_BYTES)?;
    let n = r.count("recipe clip count", MAX_CLIPS)?;
    let mut clips = Vec::with_capacity(n);
    for _ in 0..n {
        let path = r.str("recipe clip path", 2 * MAX_NAME_BYTES)?;
        let content = r.str("recipe content", MAX_NAME_BYTES)?;
        let role = match r.u8("recipe role")? {
            0 => RecipeRole::Neutral,
            1 => RecipeRole::Styled,
            other => {
                return Err(CodecError::Invalid {
                    field: "recipe role",
                    reason: format!("unknown role {other}"),
                })
            }
        };
        clips.push(RecipeClip {
            path,
            content,
            role,
        });
    }
    r.finish()?;
    let recipe = Recipe {
        attribute,
        preset,
        gp_cycles: (cycles > 0).then_some(cycles),
        base_url,
        clips,
    };
    recipe.check()?;
    Ok(recipe)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walk recipe of the elderish filter; `gp_cycles` and the base
    /// vary between the tests below.
    fn walk_recipe_at(base_url: &str, gp_cycles: Option<usize>) -> Recipe {
        let clip = |style: &str, take: &str, role| RecipeClip {
            path: format!("dataset-1_walk_{style}_{take}.bvh"),
            content: "walk".into(),
            role,
        };
        Recipe {
            attribute: "elderish".into(),
            preset: Preset::Unified,
            gp_cycles,
            base_url: base_url.into(),
            clips: vec![
                clip("normal", "001", RecipeRole::Neutral),
                clip("normal", "002", RecipeRole::Neutral),
                clip("old", "001", RecipeRole::Styled),
                clip("old", "002", RecipeRole::Styled),
            ],
        }
    }

    fn walk_recipe() -> Recipe {
        walk_recipe_at("https://example.org/stylefilter/dataset/", None)
    }

    #[test]
    fn a_walk_recipe_round_trips_in_a_few_hundred_bytes() {
        let recipe = walk_recipe();
        let payload = encode(&recipe).unwrap();
        assert!(payload.len() < 300, "{} bytes", payload.len());
        assert_eq!(decode(&payload).unwrap(), recipe);
        assert_eq!(
            recipe.url(2).unwrap(),
            "https://example.org/stylefilter/dataset/dataset-1_walk_old_001.bvh"
        );
    }

    #[test]
    fn recipes_reaching_outside_their_base_are_refused() {
        for (base, path) in [
            ("javascript:alert(1)//", "a.bvh"),
            ("https://example.org/", "../secret.bvh"),
            ("https://example.org/", "https://evil.example/x.bvh"),
            ("https://example.org/", "/etc/passwd"),
            ("https://example.org/\"><b>", "a.bvh"),
        ] {
            let mut recipe = walk_recipe();
            recipe.base_url = base.into();
            recipe.clips[0].path = path.into();
            let e = encode(&recipe).unwrap_err();
            assert_eq!(e.code(), "codec.bad_text", "{base} {path}: {e}");
        }
    }

    /// A recipe link retrains to a bit-identical filter: the walk recipe is
    /// encoded, decoded, and its clips (read from the dataset as the page
    /// would download them) trained twice from the same bytes; the two
    /// filter files are byte-identical, and so are their exact share links.
    /// The GP runs 5 SCG cycles (a recipe knob) to keep the test short;
    /// determinism does not depend on the cycle count.
    #[test]
    fn a_recipe_link_retrains_to_a_bit_identical_filter() {
        use crate::codec::{encode_filter, CompactOptions};
        let Some(data) = crate::app::dataset::local_data_dir() else {
            return;
        };
        let sent = walk_recipe_at("http://127.0.0.1:8080/dataset/", Some(5));
        let payload = encode(&sent).expect("encode");
        assert!(
            payload.len() < 400,
            "recipe payload {} bytes",
            payload.len()
        );
        let recipe = decode(&payload).expect("decode");
        let bytes: Vec<(String, Vec<u8>)> = recipe
            .clips
            .iter()
            .map(|c| {
                let path = std::path::Path::new(data).join(&c.path);
                (c.path.clone(), std::fs::read(path).expect("clip"))
            })
            .collect();
        let train = || {
            let clips = bytes
                .iter()
                .map(|(name, b)| {
                    crate::motion::bvh::parse_bytes(name, b)
                        .expect("parse")
                        .clip
                })
                .collect();
            let mut learner = recipe.learner(clips).expect("learner");
            learner.run().expect("train");
            learner.finish().expect("filter")
        };
        let (a, b) = (train(), train());
        let (ja, jb) = (
            serde_json::to_vec(&a).unwrap(),
            serde_json::to_vec(&b).unwrap(),
        );
        assert!(ja == jb, "two trainings from the same bytes differ");
        let exact = CompactOptions::exact();
        assert_eq!(
            encode_filter(&a, &exact).unwrap(),
            encode_filter(&b, &exact).unwrap()
        );
        assert_eq!(a.attribute, "elderish");
        assert_eq!(a.provenance.preset, "unified");
    }
}
