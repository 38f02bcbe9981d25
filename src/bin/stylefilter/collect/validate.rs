//! What the collector accepts as an answer: the page's message
//! (www/study/sink.js: `{format, version, studyId, participantId, rows}`),
//! every row consistent with the study's design and written by the
//! participant whose token came with it. Anything else is refused with a
//! message naming the first field that is wrong, and nothing is stored.

use serde::Deserialize;
use stylefilter::study::{Response, StudyDesign};

/// The page's answer message format (sink.js `ANSWER_FORMAT`).
pub const ANSWER_FORMAT: &str = "stylefilter-study-answer";
pub const ANSWER_VERSION: u32 = 1;

/// One message is one trial: one row per scale. More rows than that is not
/// a page's message.
const MAX_ROWS_PER_MESSAGE: usize = 64;
const MAX_URL_PARAMS: usize = 32;
const MAX_TEXT_CHARS: usize = 500;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct AnswerMessage {
    format: String,
    version: u32,
    study_id: String,
    participant_id: String,
    rows: Vec<Response>,
}

#[derive(Debug, PartialEq)]
pub enum Invalid {
    /// Inconsistent with the design or the format (422).
    Malformed(String),
    /// Names a participant other than the token's (403).
    NotYours(String),
}

/// The message's rows, once every check passes.
pub fn check_message(
    design: &StudyDesign,
    participant: &str,
    message: AnswerMessage,
) -> Result<Vec<Response>, Invalid> {
    let bad = |m: String| Err(Invalid::Malformed(m));
    if message.format != ANSWER_FORMAT || message.version != ANSWER_VERSION {
        return bad(format!(
            "format {:?} version {} is not {ANSWER_FORMAT} version {ANSWER_VERSION}",
            message.format, message.version
        ));
    }
    if message.study_id != design.id {
        return bad(format!(
            "studyId {:?} is not this study ({:?})",
            message.study_id, design.id
        ));
    }
    if message.participant_id != participant {
        return Err(Invalid::NotYours(format!(
            "participantId {:?} is not the participant this token belongs to",
            message.participant_id
        )));
    }
    if message.rows.is_empty() || message.rows.len() > MAX_ROWS_PER_MESSAGE {
        return bad(format!(
            "rows must hold 1 to {MAX_ROWS_PER_MESSAGE} answers, not {}",
            message.rows.len()
        ));
    }
    for (i, r) in message.rows.iter().enumerate() {
        let at = format!("rows[{i}]");
        if r.participant_id != participant {
            return Err(Invalid::NotYours(format!(
                "{at}.participantId {:?} is not the participant this token belongs to",
                r.participant_id
            )));
        }
        if r.study_id != design.id {
            return bad(format!("{at}.studyId {:?} is not this study", r.study_id));
        }
        let Some(stimulus) = design.stimulus(&r.stimulus_id) else {
            return bad(format!(
                "{at}.stimulusId {:?} is not a stimulus of this study",
                r.stimulus_id
            ));
        };
        let Some(scale) = design.scale(&r.scale) else {
            return bad(format!(
                "{at}.scale {:?} is not a scale of this study",
                r.scale
            ));
        };
        if r.trial_index as usize >= design.stimuli.len() {
            return bad(format!(
                "{at}.trialIndex {} is past the study's {} trials",
                r.trial_index,
                design.stimuli.len()
            ));
        }
        let Some(&score) = scale.scores.get(r.level_index as usize) else {
            return bad(format!(
                "{at}.levelIndex {} is out of range for scale {} ({} levels)",
                r.level_index,
                scale.id,
                scale.levels.len()
            ));
        };
        if r.score != score {
            return bad(format!(
                "{at}.score {} is not the score of level {} on scale {} ({score})",
                r.score, r.level_index, scale.id
            ));
        }
        if !(r.response_time_ms.is_finite() && r.response_time_ms >= 0.0) {
            return bad(format!(
                "{at}.responseTimeMs {} is not a time >= 0",
                r.response_time_ms
            ));
        }
        if r.practice != stimulus.practice
            || r.attention_check != stimulus.attention_check.is_some()
        {
            return bad(format!(
                "{at}: practice / attentionCheck do not match stimulus {}",
                stimulus.id
            ));
        }
        if r.url_params.len() > MAX_URL_PARAMS
            || r.url_params.iter().any(|(k, v)| {
                k.chars().count() > MAX_TEXT_CHARS || v.chars().count() > MAX_TEXT_CHARS
            })
        {
            return bad(format!(
                "{at}.urlParams: at most {MAX_URL_PARAMS} parameters of at most {MAX_TEXT_CHARS} characters"
            ));
        }
        if message.rows[..i]
            .iter()
            .any(|o| o.trial_index == r.trial_index && o.scale == r.scale)
        {
            return bad(format!(
                "{at} repeats trial {} scale {} of an earlier row",
                r.trial_index, r.scale
            ));
        }
    }
    Ok(message.rows)
}
