//! A study design: what participants see and how they rate it. Defaults are
//! the paper's (§IV-C): three bipolar five-level scales scored -1, -0.5, 0,
//! 0.5, 1 (masculine–feminine, elderish–childish, sad–happy), 6 inputs and
//! their 36 outputs of six filters at α = 1.5. Trial order per participant
//! lives in [`super::order`].

use super::StudyError;
use serde::{Deserialize, Serialize};

/// The design format version written into every design file.
pub const DESIGN_VERSION: u32 = 1;

/// One bipolar rating scale. `levels` and `scores` pair up, left to right;
/// scores must be finite and strictly monotone so "towards the left label"
/// has one meaning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Scale {
    /// Stable id used in response rows (`gender`, `age`, `emotion`).
    pub id: String,
    pub left_label: String,
    pub right_label: String,
    /// Label of each level, shown under its button.
    pub levels: Vec<String>,
    pub scores: Vec<f64>,
    /// Filter attributes that push towards the left end (lower-case names,
    /// matched after trimming and lower-casing: the paper's "elderish" and
    /// the dataset's "old" both name the age scale's left end).
    pub left_attributes: Vec<String>,
    pub right_attributes: Vec<String>,
}

/// Where the analysis expects a filter to move ratings on a scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Towards {
    Left,
    Right,
}

impl Scale {
    /// A five-level bipolar scale scored -1, -0.5, 0, 0.5, 1.
    pub fn bipolar_five(
        id: &str,
        left: &str,
        right: &str,
        left_attrs: &[&str],
        right_attrs: &[&str],
    ) -> Scale {
        let lower = |s: &str| s.to_lowercase();
        Scale {
            id: id.to_string(),
            left_label: left.to_string(),
            right_label: right.to_string(),
            levels: vec![
                left.to_string(),
                format!("Somewhat {}", lower(left)),
                "Neither".to_string(),
                format!("Somewhat {}", lower(right)),
                right.to_string(),
            ],
            scores: vec![-1.0, -0.5, 0.0, 0.5, 1.0],
            left_attributes: left_attrs.iter().map(|s| s.to_string()).collect(),
            right_attributes: right_attrs.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// The paper's three scales.
    pub fn paper_scales() -> Vec<Scale> {
        vec![
            Scale::bipolar_five(
                "gender",
                "Masculine",
                "Feminine",
                &["masculine", "masculinity", "male"],
                &["feminine", "femininity", "female"],
            ),
            Scale::bipolar_five(
                "age",
                "Elderish",
                "Childish",
                &["elderish", "elderly", "old"],
                &["childish", "child"],
            ),
            Scale::bipolar_five(
                "emotion",
                "Sad-looking",
                "Happy-looking",
                &["sad", "sad-looking"],
                &["happy", "happy-looking"],
            ),
        ]
    }

    /// Which end of this scale `attribute` names, if either.
    pub fn end_for(&self, attribute: &str) -> Option<Towards> {
        let key = attribute.trim().to_lowercase();
        let hit = |list: &[String]| list.iter().any(|a| a.trim().to_lowercase() == key);
        if hit(&self.left_attributes) {
            Some(Towards::Left)
        } else if hit(&self.right_attributes) {
            Some(Towards::Right)
        } else {
            None
        }
    }

    /// True when scores rise from left to right (the default).
    pub fn ascending(&self) -> bool {
        self.scores.first() < self.scores.last()
    }

    fn validate(&self) -> Result<(), StudyError> {
        let fail = |reason: String| Err(StudyError::Design { reason });
        if self.id.trim().is_empty() {
            return fail("a scale has an empty id".into());
        }
        if self.levels.len() < 2 || self.levels.len() != self.scores.len() {
            return fail(format!(
                "scale {}: needs at least two levels and one score per level (got {} levels, {} scores)",
                self.id,
                self.levels.len(),
                self.scores.len()
            ));
        }
        if self.scores.iter().any(|s| !s.is_finite()) {
            return fail(format!("scale {}: scores must be finite numbers", self.id));
        }
        let rising = self.scores.windows(2).all(|w| w[0] < w[1]);
        let falling = self.scores.windows(2).all(|w| w[0] > w[1]);
        if !rising && !falling {
            return fail(format!(
                "scale {}: scores must be strictly monotone",
                self.id
            ));
        }
        Ok(())
    }
}

/// A motion clip as the participant page will load it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ClipRef {
    /// Display name, e.g. the BVH file name.
    pub name: String,
    /// Where to fetch the BVH, when not embedded.
    pub url: Option<String>,
    /// The BVH text itself, for studies small enough to share in one link.
    pub embedded_bvh: Option<String>,
}

/// What a stimulus shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "type",
    rename_all = "camelCase",
    rename_all_fields = "camelCase"
)]
pub enum StimulusKind {
    /// An unfiltered motion.
    Input { clip: ClipRef },
    /// The output of `filter_id` applied at strength `alpha` to the input
    /// stimulus `input_id`.
    Filtered {
        input_id: String,
        filter_id: String,
        /// The filter as a share link (codec bytes), so the page can rebuild it.
        filter_link: Option<String>,
        /// The style the filter was trained towards (`elderish`, `old`, ...).
        attribute: String,
        alpha: f64,
    },
}

/// An attention check: the trial's instruction asks for a given answer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct AttentionCheck {
    /// Shown with the trial, e.g. "For this clip, please choose Happy-looking".
    pub instruction: String,
    pub scale_id: String,
    /// Index into the scale's levels of the required answer.
    pub expected_level: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Stimulus {
    pub id: String,
    /// Short label for tables and plots ("walk", "walk + elderish").
    pub label: String,
    pub kind: StimulusKind,
    /// Practice trials come first, are marked in the data and never analysed.
    pub practice: bool,
    pub attention_check: Option<AttentionCheck>,
}

/// How trials after the practice block are ordered per participant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "camelCase")]
pub enum Ordering {
    /// Shuffled from the participant's recorded seed (every row carries it).
    Random,
    /// Row `participant_index` of a balanced Latin square (Williams design).
    LatinSquare,
    /// The listed order for everyone.
    Fixed,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct StudyDesign {
    pub version: u32,
    pub id: String,
    pub title: String,
    pub consent_text: String,
    pub instructions_text: String,
    pub end_text: String,
    pub scales: Vec<Scale>,
    pub stimuli: Vec<Stimulus>,
    /// Playback loops; the rating buttons unlock after this long.
    pub min_watch_secs: f64,
    pub loop_playback: bool,
    pub show_progress: bool,
    pub ordering: Ordering,
    /// Shown on the end page once every answer is saved (and, with an
    /// endpoint, acknowledged): the code a participant pastes into Prolific
    /// or MTurk. Older designs lack it.
    #[serde(default)]
    pub completion_code: Option<String>,
    /// Where the end page sends the participant after saving (Prolific's
    /// completion URL); http(s) only.
    #[serde(default)]
    pub completion_url: Option<String>,
    /// Every answer is also POSTed here as JSON; http(s) only. The
    /// completion code waits for its acknowledgement.
    #[serde(default)]
    pub endpoint_url: Option<String>,
    /// A `stylefilter collect` server (its base URL, ending in `/`): the
    /// page asks it for a participant token when the session starts and
    /// sends each answer to its answers API. Unlike `endpoint_url` it needs
    /// no server of the researcher's own. Left out of the JSON when absent,
    /// so designs (and links) without it stay as they were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collector_url: Option<String>,
}

/// True for an absolute http or https URL: a study link is shared with
/// strangers, so a `javascript:` or `data:` target must never be followed.
pub fn is_http_url(url: &str) -> bool {
    let lower = url.trim().to_ascii_lowercase();
    (lower.starts_with("https://") || lower.starts_with("http://"))
        && lower.len() > "https://".len()
        && !lower.contains(char::is_whitespace)
}

impl StudyDesign {
    /// Checks every cross-reference once, so later code can index freely.
    pub fn validate(&self) -> Result<(), StudyError> {
        let fail = |reason: String| Err(StudyError::Design { reason });
        if self.version != DESIGN_VERSION {
            return fail(format!(
                "unsupported design version {} (this build reads {DESIGN_VERSION})",
                self.version
            ));
        }
        if self.scales.is_empty() {
            return fail("a study needs at least one scale".into());
        }
        for (i, s) in self.scales.iter().enumerate() {
            s.validate()?;
            if self.scales[..i].iter().any(|o| o.id == s.id) {
                return fail(format!("scale id {} appears twice", s.id));
            }
        }
        if !(self.min_watch_secs.is_finite() && self.min_watch_secs >= 0.0) {
            return fail("minimum watch time must be a finite number of seconds >= 0".into());
        }
        for (i, st) in self.stimuli.iter().enumerate() {
            if st.id.trim().is_empty() {
                return fail(format!("stimulus {} has an empty id", i + 1));
            }
            if self.stimuli[..i].iter().any(|o| o.id == st.id) {
                return fail(format!("stimulus id {} appears twice", st.id));
            }
            if let StimulusKind::Filtered {
                input_id, alpha, ..
            } = &st.kind
            {
                if !alpha.is_finite() {
                    return fail(format!("stimulus {}: alpha must be finite", st.id));
                }
                // The output is compared with its input, so the input must be
                // a real, analysed trial: not practice, not an attention check.
                match self.stimulus(input_id) {
                    Some(Stimulus {
                        kind: StimulusKind::Input { .. },
                        practice: false,
                        attention_check: None,
                        ..
                    }) => {}
                    _ => {
                        return fail(format!(
                            "stimulus {}: input {input_id} is not an analysed input stimulus",
                            st.id
                        ))
                    }
                }
            }
            if let Some(check) = &st.attention_check {
                match self.scale(&check.scale_id) {
                    Some(scale) if check.expected_level < scale.levels.len() => {}
                    Some(_) => {
                        return fail(format!(
                            "stimulus {}: attention check level out of range",
                            st.id
                        ))
                    }
                    None => {
                        return fail(format!(
                            "stimulus {}: attention check names unknown scale {}",
                            st.id, check.scale_id
                        ))
                    }
                }
            }
        }
        if !self.stimuli.iter().any(|s| !s.practice) {
            return fail("a study needs at least one non-practice stimulus".into());
        }
        for (what, url) in [
            ("completion URL", &self.completion_url),
            ("endpoint URL", &self.endpoint_url),
            ("collector URL", &self.collector_url),
        ] {
            if let Some(url) = url {
                if !is_http_url(url) {
                    return fail(format!("the {what} must be an http(s) URL, not {url:?}"));
                }
            }
        }
        Ok(())
    }

    pub fn stimulus(&self, id: &str) -> Option<&Stimulus> {
        self.stimuli.iter().find(|s| s.id == id)
    }

    pub fn scale(&self, id: &str) -> Option<&Scale> {
        self.scales.iter().find(|s| s.id == id)
    }

    /// Parses and validates a design file.
    pub fn from_json(file: &str, text: &str) -> Result<StudyDesign, StudyError> {
        let design: StudyDesign =
            serde_json::from_str(text).map_err(|e| StudyError::json(file, &e))?;
        design.validate()?;
        Ok(design)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a design holds only strings, numbers and lists")
    }
}

/// An input motion for [`paper_design`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct InputSpec {
    pub id: String,
    pub label: String,
    pub clip: ClipRef,
}

/// A trained filter for [`paper_design`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct FilterSpec {
    pub id: String,
    pub attribute: String,
    pub alpha: f64,
    pub link: Option<String>,
}

/// The paper's α for every output (§IV-B: "the strength factor α was set to
/// be 1.5").
pub const PAPER_ALPHA: f64 = 1.5;

/// The paper's study: every input, then every input x filter output (ids
/// `{input}+{filter}`), on the paper's three scales, randomised per
/// participant. 6 inputs and 6 filters give the paper's 42 stimuli.
pub fn paper_design(
    inputs: &[InputSpec],
    filters: &[FilterSpec],
) -> Result<StudyDesign, StudyError> {
    let mut stimuli: Vec<Stimulus> = inputs
        .iter()
        .map(|i| Stimulus {
            id: i.id.clone(),
            label: i.label.clone(),
            kind: StimulusKind::Input {
                clip: i.clip.clone(),
            },
            practice: false,
            attention_check: None,
        })
        .collect();
    for input in inputs {
        for f in filters {
            stimuli.push(Stimulus {
                id: format!("{}+{}", input.id, f.id),
                label: format!("{} + {}", input.label, f.attribute),
                kind: StimulusKind::Filtered {
                    input_id: input.id.clone(),
                    filter_id: f.id.clone(),
                    filter_link: f.link.clone(),
                    attribute: f.attribute.clone(),
                    alpha: f.alpha,
                },
                practice: false,
                attention_check: None,
            });
        }
    }
    let design = StudyDesign {
        version: DESIGN_VERSION,
        id: "paper-replication".into(),
        title: "Style translation filter: attribute ratings".into(),
        consent_text: "This study shows short animated figures and asks you to rate them. \
            It takes about 15 minutes. Your answers are stored anonymously under the \
            participant id you were given; you may stop at any time."
            .into(),
        instructions_text: "Watch each motion (it loops), then rate it on each scale: \
            gender (masculine to feminine), age (elderish to childish) and emotion \
            (sad-looking to happy-looking)."
            .into(),
        end_text: "Thank you. Your answers are saved.".into(),
        scales: Scale::paper_scales(),
        stimuli,
        min_watch_secs: 3.0,
        loop_playback: true,
        show_progress: true,
        ordering: Ordering::Random,
        completion_code: None,
        completion_url: None,
        endpoint_url: None,
        collector_url: None,
    };
    design.validate()?;
    Ok(design)
}
