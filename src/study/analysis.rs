//! The paper's analysis (§IV-C) over any number of result files: per-stimulus
//! means on each scale (the points of Fig. 8 and 9), for every filtered
//! output a one-tailed paired t test against its input in the direction of
//! the filter's attribute (the paper: 34 of 36 significant at p < 0.05), and
//! two-sided tests on the other scales for side effects (the paper: the
//! elderish filter also moved gender towards masculine).
//!
//! Pairing is by participant: a participant enters a test when they rated
//! both the input and the output on that scale. Participants who failed more
//! attention checks than allowed are excluded from every number; practice
//! trials never count, and attention-check trials only decide exclusions
//! (their ratings were instructed, not perceived).

use super::design::{Scale, Stimulus, StimulusKind, StudyDesign, Towards};
use super::responses::Response;
use super::stats::{mean, paired_t_test, sample_variance, Alternative, PairedTest};
use super::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// One dropped result file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ResultSet {
    pub file: String,
    pub responses: Vec<Response>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct AnalysisOptions {
    /// Significance level; p < alpha counts (the paper: 0.05).
    pub alpha: f64,
    /// A participant failing more checks than this is excluded.
    pub max_failed_checks: usize,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        AnalysisOptions {
            alpha: 0.05,
            max_failed_checks: 0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ParticipantSummary {
    pub participant_id: String,
    pub files: Vec<String>,
    pub ratings: usize,
    /// Attention checks answered (a check not reached is not counted).
    pub checks_answered: usize,
    pub checks_failed: usize,
    pub excluded: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ScaleMean {
    pub scale_id: String,
    pub n: usize,
    pub mean: Option<f64>,
    /// Sample sd (n - 1); `None` below two ratings.
    pub sd: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct StimulusMeans {
    pub stimulus_id: String,
    pub label: String,
    /// For a filtered output, its input; `None` for an input.
    pub input_id: Option<String>,
    pub attribute: Option<String>,
    pub scales: Vec<ScaleMean>,
}

impl StimulusMeans {
    pub fn mean_on(&self, scale_id: &str) -> Option<f64> {
        self.scales
            .iter()
            .find(|s| s.scale_id == scale_id)
            .and_then(|s| s.mean)
    }
}

/// A paired test of one output against its input on one scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ScaleTest {
    pub scale_id: String,
    /// The end the filter's attribute names, for the target scale.
    pub expected: Option<Towards>,
    pub alternative: Alternative,
    pub test: PairedTest,
    pub significant: bool,
    /// For a significant shift, the label of the end ratings moved towards.
    pub shifted_towards: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct OutputTest {
    pub stimulus_id: String,
    pub label: String,
    pub input_id: String,
    pub filter_id: String,
    pub attribute: String,
    pub filter_alpha: f64,
    /// One-tailed test on the scale the attribute names; `None` when no
    /// scale lists the attribute.
    pub target: Option<ScaleTest>,
    /// Two-sided tests on every other scale.
    pub side_effects: Vec<ScaleTest>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Analysis {
    pub study_id: String,
    pub options: AnalysisOptions,
    pub participants: Vec<ParticipantSummary>,
    pub included_participants: usize,
    pub stimuli: Vec<StimulusMeans>,
    pub outputs: Vec<OutputTest>,
    /// Outputs whose target test is significant, of those with a target test.
    pub significant_outputs: usize,
    pub tested_outputs: usize,
    /// Rows skipped and conflicts found, for the page to show.
    pub warnings: Vec<String>,
}

/// (participant, stimulus, scale) -> score, after merging and exclusions.
type Ratings = BTreeMap<(String, String, String), f64>;

/// Merges `files`, applies exclusions and runs every test.
pub fn analyse(
    design: &StudyDesign,
    files: &[ResultSet],
    options: &AnalysisOptions,
) -> Result<Analysis, StudyError> {
    design.validate()?;
    if !(options.alpha > 0.0 && options.alpha < 1.0) {
        return Err(StudyError::Analysis {
            reason: format!("alpha must lie in (0, 1), got {}", options.alpha),
        });
    }
    let mut warnings = Vec::new();
    let (all, levels, file_of) = merge(design, files, &mut warnings);
    let participants = summarise_participants(design, &all, &levels, &file_of, options);
    let excluded: BTreeSet<&str> = participants
        .iter()
        .filter(|p| p.excluded)
        .map(|p| p.participant_id.as_str())
        .collect();
    let ratings: Ratings = all
        .into_iter()
        .filter(|((p, _, _), _)| !excluded.contains(p.as_str()))
        .collect();

    let stimuli = design
        .stimuli
        .iter()
        .filter(|s| is_analysed(s))
        .map(|s| {
            let (input_id, attribute) = match &s.kind {
                StimulusKind::Input { .. } => (None, None),
                StimulusKind::Filtered {
                    input_id,
                    attribute,
                    ..
                } => (Some(input_id.clone()), Some(attribute.clone())),
            };
            let scales = design
                .scales
                .iter()
                .map(|scale| {
                    let values: Vec<f64> = ratings
                        .iter()
                        .filter(|((_, st, sc), _)| *st == s.id && *sc == scale.id)
                        .map(|(_, v)| *v)
                        .collect();
                    ScaleMean {
                        scale_id: scale.id.clone(),
                        n: values.len(),
                        mean: mean(&values),
                        sd: sample_variance(&values).map(f64::sqrt),
                    }
                })
                .collect();
            StimulusMeans {
                stimulus_id: s.id.clone(),
                label: s.label.clone(),
                input_id,
                attribute,
                scales,
            }
        })
        .collect();

    let mut outputs = Vec::new();
    for s in design.stimuli.iter().filter(|s| is_analysed(s)) {
        let StimulusKind::Filtered {
            input_id,
            filter_id,
            attribute,
            alpha,
            ..
        } = &s.kind
        else {
            continue;
        };
        let target_scale = design
            .scales
            .iter()
            .find_map(|sc| sc.end_for(attribute).map(|t| (sc, t)));
        let target = target_scale.map(|(scale, towards)| {
            let alternative = match (towards, scale.ascending()) {
                (Towards::Left, true) | (Towards::Right, false) => Alternative::Less,
                (Towards::Right, true) | (Towards::Left, false) => Alternative::Greater,
            };
            scale_test(
                &ratings,
                input_id,
                &s.id,
                scale,
                Some(towards),
                alternative,
                options.alpha,
            )
        });
        let side_effects = design
            .scales
            .iter()
            .filter(|sc| target_scale.is_none_or(|(t, _)| t.id != sc.id))
            .map(|sc| {
                scale_test(
                    &ratings,
                    input_id,
                    &s.id,
                    sc,
                    None,
                    Alternative::TwoSided,
                    options.alpha,
                )
            })
            .collect();
        outputs.push(OutputTest {
            stimulus_id: s.id.clone(),
            label: s.label.clone(),
            input_id: input_id.clone(),
            filter_id: filter_id.clone(),
            attribute: attribute.clone(),
            filter_alpha: *alpha,
            target,
            side_effects,
        });
    }
    let tested_outputs = outputs.iter().filter(|o| o.target.is_some()).count();
    let significant_outputs = outputs
        .iter()
        .filter(|o| o.target.as_ref().is_some_and(|t| t.significant))
        .count();
    Ok(Analysis {
        study_id: design.id.clone(),
        options: *options,
        included_participants: participants.iter().filter(|p| !p.excluded).count(),
        participants,
        stimuli,
        outputs,
        significant_outputs,
        tested_outputs,
        warnings,
    })
}

fn is_analysed(stimulus: &Stimulus) -> bool {
    !stimulus.practice && stimulus.attention_check.is_none()
}

/// Every (participant, stimulus, scale) once. The same rating in two files
/// (a CSV and a JSON of one session) merges silently; a different rating
/// for the same key keeps the first and warns.
#[allow(clippy::type_complexity)]
fn merge(
    design: &StudyDesign,
    files: &[ResultSet],
    warnings: &mut Vec<String>,
) -> (
    Ratings,
    BTreeMap<(String, String, String), u32>,
    BTreeMap<String, BTreeSet<String>>,
) {
    let mut ratings = Ratings::new();
    let mut levels = BTreeMap::new();
    let mut file_of: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for set in files {
        let (mut other_study, mut unknown, mut practice, mut conflicts) =
            (0usize, 0usize, 0usize, 0usize);
        for r in &set.responses {
            if r.study_id != design.id {
                other_study += 1;
                continue;
            }
            let Some(stimulus) = design.stimulus(&r.stimulus_id) else {
                unknown += 1;
                continue;
            };
            if design.scale(&r.scale).is_none() {
                unknown += 1;
                continue;
            }
            if stimulus.practice || r.practice {
                practice += 1;
                continue;
            }
            file_of
                .entry(r.participant_id.clone())
                .or_default()
                .insert(set.file.clone());
            let key = (
                r.participant_id.clone(),
                r.stimulus_id.clone(),
                r.scale.clone(),
            );
            match ratings.get(&key) {
                Some(&old) if old != r.score => conflicts += 1,
                Some(_) => {}
                None => {
                    ratings.insert(key.clone(), r.score);
                    levels.insert(key, r.level_index);
                }
            }
        }
        let mut note = |count: usize, what: &str| {
            if count > 0 {
                warnings.push(format!("{}: {count} rows {what}", set.file));
            }
        };
        note(other_study, "from another study were ignored");
        note(
            unknown,
            "name a stimulus or scale this study lacks and were ignored",
        );
        note(practice, "are practice trials and were not analysed");
        note(
            conflicts,
            "contradict an earlier file's rating; the earlier one was kept",
        );
    }
    (ratings, levels, file_of)
}

fn summarise_participants(
    design: &StudyDesign,
    ratings: &Ratings,
    levels: &BTreeMap<(String, String, String), u32>,
    file_of: &BTreeMap<String, BTreeSet<String>>,
    options: &AnalysisOptions,
) -> Vec<ParticipantSummary> {
    file_of
        .iter()
        .map(|(pid, files)| {
            let mut answered = 0;
            let mut failed = 0;
            for st in &design.stimuli {
                let Some(check) = &st.attention_check else {
                    continue;
                };
                let key = (pid.clone(), st.id.clone(), check.scale_id.clone());
                if let Some(&level) = levels.get(&key) {
                    answered += 1;
                    if level as usize != check.expected_level {
                        failed += 1;
                    }
                }
            }
            ParticipantSummary {
                participant_id: pid.clone(),
                files: files.iter().cloned().collect(),
                ratings: ratings.keys().filter(|(p, _, _)| p == pid).count(),
                checks_answered: answered,
                checks_failed: failed,
                excluded: failed > options.max_failed_checks,
            }
        })
        .collect()
}

fn scale_test(
    ratings: &Ratings,
    input_id: &str,
    output_id: &str,
    scale: &Scale,
    expected: Option<Towards>,
    alternative: Alternative,
    alpha: f64,
) -> ScaleTest {
    let mut before = Vec::new();
    let mut after = Vec::new();
    for ((pid, st, sc), &out) in ratings {
        if st != output_id || *sc != scale.id {
            continue;
        }
        if let Some(&inp) = ratings.get(&(pid.clone(), input_id.to_string(), scale.id.clone())) {
            before.push(inp);
            after.push(out);
        }
    }
    let test = paired_t_test(&before, &after, alternative);
    let significant = test.result.is_significant(alpha);
    let shifted_towards = match test.mean_diff {
        Some(d) if significant && d != 0.0 => {
            let left = (d < 0.0) == scale.ascending();
            Some(if left {
                scale.left_label.clone()
            } else {
                scale.right_label.clone()
            })
        }
        _ => None,
    };
    ScaleTest {
        scale_id: scale.id.clone(),
        expected,
        alternative,
        test,
        significant,
        shifted_towards,
    }
}
