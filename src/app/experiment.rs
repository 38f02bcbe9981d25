//! The paper's experiment on a clip library, and the closure table.
//!
//! Six attribute filters (masculine, feminine, elderish, childish,
//! sad-looking, happy-looking) learned from neutral and styled walks, applied
//! to the neutral version of other contents, judged against the real styled
//! version of each content (`evaluate`). The CLI's `closure` command and the
//! browser's "Reproduce the paper" grid both run this.

use crate::filter::evaluate::{evaluate, EvalOptions, Evaluation};
use crate::filter::roles::{guess_from_file_name, NameGuess, Role};
use crate::filter::{
    ApplyOptions, FilterPredictor, LearnParams, Learner, SpeedMode, StyleFilter, TrainingClip,
};
use crate::motion::Clip;
use crate::Error;
use serde::{Deserialize, Serialize};

/// Dataset style word and the paper's attribute name, in the paper's order.
pub const PAPER_ATTRIBUTES: [(&str, &str); 6] = [
    ("masculinity", "masculine"),
    ("feminine", "feminine"),
    ("old", "elderish"),
    ("childish", "childish"),
    ("sad", "sad-looking"),
    ("happy", "happy-looking"),
];

/// Contents of the Bandai Namco dataset 1 that have the six styles, other
/// than the training walks.
pub const TEST_CONTENTS: [&str; 9] = [
    "run",
    "dash",
    "walk-back",
    "walk-left",
    "walk-right",
    "bow",
    "bye",
    "byebye",
    "guide",
];

/// The neutral style word.
const NEUTRAL: &str = "normal";

/// Clips with what their names say.
#[derive(Clone, Debug, Default)]
pub struct Library {
    pub clips: Vec<(NameGuess, Clip)>,
}

impl Library {
    /// Adds a clip, keyed by its file name; names without the
    /// `content_style[_take]` structure are skipped (returns false).
    pub fn add(&mut self, clip: Clip) -> bool {
        match guess_from_file_name(&clip.name) {
            Some(guess) => {
                self.clips.push((guess, clip));
                true
            }
            None => false,
        }
    }

    /// Clips of one content and style word, in take order.
    pub fn find(&self, content: &str, style: &str) -> Vec<&Clip> {
        let mut found: Vec<(&NameGuess, &Clip)> = self
            .clips
            .iter()
            .filter(|(g, _)| g.content == content && g.style == style)
            .map(|(g, c)| (g, c))
            .collect();
        found.sort_by_key(|(g, _)| g.take);
        found.into_iter().map(|(_, c)| c).collect()
    }

    /// Neutral and `style` clips of each content in `contents`, as training
    /// clips for one filter.
    pub fn training_set(&self, style: &str, contents: &[&str]) -> Vec<TrainingClip> {
        let attribute = crate::filter::roles::attribute_for_style(style);
        let mut set = Vec::new();
        for &content in contents {
            for clip in self.find(content, NEUTRAL) {
                set.push(TrainingClip {
                    clip: clip.clone(),
                    content: content.to_string(),
                    role: Role::Neutral,
                });
            }
            for clip in self.find(content, style) {
                set.push(TrainingClip {
                    clip: clip.clone(),
                    content: content.to_string(),
                    role: Role::Styled {
                        attribute: attribute.clone(),
                    },
                });
            }
        }
        set
    }

    /// Every content with both a neutral and a `style` clip.
    pub fn contents_with(&self, style: &str) -> Vec<String> {
        let mut contents: Vec<String> = self
            .clips
            .iter()
            .filter(|(g, _)| g.style == style)
            .map(|(g, _)| g.content.clone())
            .filter(|c| !self.find(c, NEUTRAL).is_empty())
            .collect();
        contents.sort();
        contents.dedup();
        contents
    }
}

/// Which clips each filter of the table learns from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Training {
    /// The paper: the walks only.
    Walks,
    /// Every content with the style except the one being tested.
    LeaveOneContentOut,
    /// Held-out walk takes: each attribute's filter learns from one take
    /// of the neutral and the styled walk and is judged on the other take
    /// (neutral take in, styled take of the same number as the target),
    /// both ways round. Cells are named `walk-<take>` after the take
    /// judged.
    HeldOutTakes,
    /// Each content's filter learns from that content's own neutral and
    /// styled takes and is judged on them: not a test of carrying a style
    /// but its ceiling, what the preset's model can reach at all once it
    /// has seen the content (the other schemes' numbers read against it).
    InSample,
}

/// One cell of the closure table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub attribute: String,
    pub content: String,
    pub alpha: f64,
    pub evaluation: Evaluation,
}

/// Trains one filter to the end (a convenience for batch use; the Worker
/// drives [`Learner::step`] itself).
pub fn train(clips: &[TrainingClip], params: LearnParams) -> Result<StyleFilter, Error> {
    let mut learner = Learner::new(clips, params)?;
    learner.run()?;
    learner.finish()
}

/// The closure of every (attribute, content, α) cell for one training
/// scheme. `on_filter` sees each filter as it is trained (for reports).
pub fn closure_table(
    library: &Library,
    params: &LearnParams,
    training: Training,
    alphas: &[f64],
    mut on_filter: impl FnMut(&str, &str, &StyleFilter),
) -> Result<Vec<Cell>, Error> {
    let mut cells = Vec::new();
    let eval = EvalOptions {
        up_axis: params.up_axis,
        subsequence: false,
    };
    if training == Training::HeldOutTakes {
        return held_out_takes(library, params, alphas, &eval, on_filter);
    }
    for (style, attribute) in PAPER_ATTRIBUTES {
        let walks_filter = match training {
            Training::Walks => Some(train(
                &library.training_set(style, &["walk"]),
                params.clone(),
            )?),
            Training::LeaveOneContentOut | Training::HeldOutTakes | Training::InSample => None,
        };
        if let Some(f) = &walks_filter {
            on_filter(attribute, "walk", f);
        }
        for content in TEST_CONTENTS {
            let (Some(input), styled) = (
                library.find(content, NEUTRAL).first().copied(),
                library.find(content, style),
            ) else {
                continue;
            };
            if styled.is_empty() {
                continue;
            }
            let filter = match &walks_filter {
                Some(f) => f.clone(),
                None if training == Training::InSample => {
                    let f = train(&library.training_set(style, &[content]), params.clone())?;
                    on_filter(attribute, content, &f);
                    f
                }
                None => {
                    let others: Vec<String> = library
                        .contents_with(style)
                        .into_iter()
                        .filter(|c| c != content)
                        .collect();
                    let others: Vec<&str> = others.iter().map(String::as_str).collect();
                    let f = train(&library.training_set(style, &others), params.clone())?;
                    on_filter(attribute, content, &f);
                    f
                }
            };
            let styled: Vec<Clip> = styled.into_iter().cloned().collect();
            judge(
                &filter,
                input,
                &styled,
                alphas,
                &eval,
                (attribute, content),
                &mut cells,
            )?;
        }
    }
    Ok(cells)
}

/// Applies `filter` to `input` at every α and judges each output against
/// `styled`.
fn judge(
    filter: &StyleFilter,
    input: &Clip,
    styled: &[Clip],
    alphas: &[f64],
    eval: &EvalOptions,
    (attribute, content): (&str, &str),
    cells: &mut Vec<Cell>,
) -> Result<(), Error> {
    let prepared = FilterPredictor::new(filter)?.prepare(input)?;
    for &alpha in alphas {
        let output = prepared.output(&ApplyOptions {
            alpha,
            speed: SpeedMode::Keep,
            ..Default::default()
        })?;
        cells.push(Cell {
            attribute: attribute.to_string(),
            content: content.to_string(),
            alpha,
            evaluation: evaluate(input, &output, styled, eval)?,
        });
    }
    Ok(())
}

/// [`Training::HeldOutTakes`].
fn held_out_takes(
    library: &Library,
    params: &LearnParams,
    alphas: &[f64],
    eval: &EvalOptions,
    mut on_filter: impl FnMut(&str, &str, &StyleFilter),
) -> Result<Vec<Cell>, Error> {
    let mut cells = Vec::new();
    let take_name = |c: &Clip| {
        guess_from_file_name(&c.name)
            .and_then(|g| g.take)
            .map_or_else(|| c.name.clone(), |t| format!("{t:03}"))
    };
    for (style, attribute) in PAPER_ATTRIBUTES {
        let attribute_name = crate::filter::roles::attribute_for_style(style);
        let neutral = library.find("walk", NEUTRAL);
        let styled = library.find("walk", style);
        if neutral.len() < 2 || styled.len() != neutral.len() {
            continue;
        }
        for held in 0..neutral.len() {
            let mut set = Vec::new();
            for (k, (n, s)) in neutral.iter().zip(&styled).enumerate() {
                if k == held {
                    continue;
                }
                set.push(TrainingClip {
                    clip: (*n).clone(),
                    content: "walk".into(),
                    role: Role::Neutral,
                });
                set.push(TrainingClip {
                    clip: (*s).clone(),
                    content: "walk".into(),
                    role: Role::Styled {
                        attribute: attribute_name.clone(),
                    },
                });
            }
            let filter = train(&set, params.clone())?;
            let content = format!("walk-{}", take_name(neutral[held]));
            on_filter(attribute, &content, &filter);
            let target = [styled[held].clone()];
            judge(
                &filter,
                neutral[held],
                &target,
                alphas,
                eval,
                (attribute, &content),
                &mut cells,
            )?;
        }
    }
    Ok(cells)
}

/// A copy of `clip` whose every rotation channel value is moved by a
/// seeded pseudo-random amount in `[-max_deg, max_deg]` degrees (the
/// stability checks of the paper preset: capture-noise-sized changes of
/// the training data must move a filter's outputs by far less). The
/// generator is the crate's seeded SplitMix64, so the copy is the same on
/// every platform.
pub fn perturb_rotations(clip: &Clip, max_deg: f64, seed: u64) -> Clip {
    let mut next = crate::motion::rng::symmetric_draws(seed);
    let width = clip.channel_count();
    let rotation: Vec<bool> = (0..width)
        .map(|c| {
            clip.skeleton.joints.iter().any(|j| {
                (j.first_channel..j.first_channel + j.channels.len()).contains(&c)
                    && j.channels[c - j.first_channel].is_rotation()
            })
        })
        .collect();
    // Clip rotation channels hold radians.
    let max_rad = max_deg.to_radians();
    let mut out = clip.clone();
    for (i, v) in out.values.iter_mut().enumerate() {
        if width > 0 && rotation[i % width] {
            *v += max_rad * next();
        }
    }
    out
}

/// Mean and largest over frames of the mean over joints of the geodesic
/// angle (degrees) between two clips' local joint rotations: how far apart
/// two filters' outputs on one input are. The clips must share a skeleton
/// and frame count.
pub fn joint_rotation_difference_deg(a: &Clip, b: &Clip) -> Result<(f64, f64), Error> {
    if a.frame_count() != b.frame_count() || a.channel_count() != b.channel_count() {
        return Err(Error::Param {
            name: "clips",
            reason: format!("{} and {} differ in frames or channels", a.name, b.name),
        });
    }
    let joints: Vec<&crate::motion::skeleton::Joint> = a
        .skeleton
        .joints
        .iter()
        .filter(|j| j.channels.iter().any(|c| c.is_rotation()))
        .collect();
    let (mut sum, mut largest) = (0.0, 0.0f64);
    for f in 0..a.frame_count() {
        let (ra, rb) = (a.frame(f), b.frame(f));
        let mut frame_sum = 0.0;
        for j in &joints {
            let span = j.first_channel..j.first_channel + j.channels.len();
            let qa = crate::motion::kinematics::local_transform(j, &ra[span.clone()]).rotation;
            let qb = crate::motion::kinematics::local_transform(j, &rb[span]).rotation;
            frame_sum += qa.angle_to(&qb).to_degrees();
        }
        let mean = frame_sum / joints.len().max(1) as f64;
        sum += mean;
        largest = largest.max(mean);
    }
    Ok((sum / a.frame_count().max(1) as f64, largest))
}
