//! One participant's run through a study, as pure state: consent, then
//! instructions, then the trials in this participant's order, then the end.
//! The page stores every row [`ParticipantSession::answer`] returns the moment
//! it returns it (IndexedDB) and rebuilds the session after a reload with
//! [`ParticipantSession::resume`], which continues at the first trial not yet
//! fully rated; a finished session resumes as [`Phase::Complete`], so the
//! same browser cannot take the study twice. The caller measures time (the
//! core reads no clock) and passes watch time and response time in.

use super::design::{Stimulus, StudyDesign};
use super::order::order_for_participant;
use super::responses::Response;
use super::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "phase", rename_all = "camelCase")]
pub enum Phase {
    Consent,
    Instructions,
    /// Showing the trial at `position` in the participant's order.
    Trial {
        position: usize,
    },
    Complete,
}

/// What the page needs to show the current trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TrialView {
    pub position: usize,
    pub total: usize,
    /// Trials done / total, for the progress bar.
    pub progress: f64,
    pub stimulus: Stimulus,
    pub attention_instruction: Option<String>,
    pub min_watch_secs: f64,
    pub loop_playback: bool,
}

/// One answer on one scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Rating {
    pub scale_id: String,
    pub level_index: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ParticipantSession {
    design: StudyDesign,
    participant_id: String,
    participant_index: u32,
    seed: u32,
    url_params: BTreeMap<String, String>,
    order: Vec<usize>,
    phase: Phase,
}

impl ParticipantSession {
    /// A fresh session at the consent page.
    pub fn new(
        design: StudyDesign,
        participant_id: String,
        participant_index: u32,
        seed: u32,
        url_params: BTreeMap<String, String>,
    ) -> Result<ParticipantSession, StudyError> {
        design.validate()?;
        if participant_id.trim().is_empty() {
            return Err(session_error("the participant id is empty".into()));
        }
        let order = order_for_participant(&design, participant_index, seed);
        Ok(ParticipantSession {
            design,
            participant_id,
            participant_index,
            seed,
            url_params,
            order,
            phase: Phase::Consent,
        })
    }

    /// Rebuilds a session from the rows already stored for it. The stored
    /// rows' seed and participant index win over the arguments, so the
    /// order is the one the participant started with.
    pub fn resume(
        design: StudyDesign,
        participant_id: String,
        participant_index: u32,
        seed: u32,
        url_params: BTreeMap<String, String>,
        stored: &[Response],
    ) -> Result<ParticipantSession, StudyError> {
        let mine: Vec<&Response> = stored
            .iter()
            .filter(|r| r.participant_id == participant_id && r.study_id == design.id)
            .collect();
        let (index, seed) = mine
            .first()
            .map_or((participant_index, seed), |r| (r.participant_index, r.seed));
        let mut session = ParticipantSession::new(design, participant_id, index, seed, url_params)?;
        if mine.is_empty() {
            return Ok(session);
        }
        let done = |stimulus: &Stimulus| {
            session.design.scales.iter().all(|sc| {
                mine.iter()
                    .any(|r| r.stimulus_id == stimulus.id && r.scale == sc.id)
            })
        };
        let next = session
            .order
            .iter()
            .position(|&i| !done(&session.design.stimuli[i]));
        session.phase = match next {
            Some(position) => Phase::Trial { position },
            None => Phase::Complete,
        };
        Ok(session)
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn order(&self) -> &[usize] {
        &self.order
    }

    pub fn accept_consent(&mut self) -> Result<(), StudyError> {
        self.expect(Phase::Consent)?;
        self.phase = Phase::Instructions;
        Ok(())
    }

    pub fn start_trials(&mut self) -> Result<(), StudyError> {
        self.expect(Phase::Instructions)?;
        self.phase = Phase::Trial { position: 0 };
        Ok(())
    }

    pub fn current_trial(&self) -> Option<TrialView> {
        let Phase::Trial { position } = self.phase else {
            return None;
        };
        let stimulus = self.design.stimuli[self.order[position]].clone();
        Some(TrialView {
            position,
            total: self.order.len(),
            progress: position as f64 / self.order.len() as f64,
            attention_instruction: stimulus
                .attention_check
                .as_ref()
                .map(|c| c.instruction.clone()),
            stimulus,
            min_watch_secs: self.design.min_watch_secs,
            loop_playback: self.design.loop_playback,
        })
    }

    /// Records the ratings for the current trial (one per scale) and moves
    /// on. Returns the rows to store now. Refused before the minimum watch
    /// time, with a scale missing or repeated, or with a level out of range.
    pub fn answer(
        &mut self,
        ratings: &[Rating],
        watched_secs: f64,
        response_time_ms: f64,
    ) -> Result<Vec<Response>, StudyError> {
        let Phase::Trial { position } = self.phase else {
            return Err(session_error(format!(
                "no trial to answer in phase {:?}",
                self.phase
            )));
        };
        if !(watched_secs.is_finite() && watched_secs >= self.design.min_watch_secs) {
            return Err(session_error(format!(
                "rated after {watched_secs} s; the minimum watch time is {} s",
                self.design.min_watch_secs
            )));
        }
        if !(response_time_ms.is_finite() && response_time_ms >= 0.0) {
            return Err(session_error(
                "response time must be a finite time >= 0".into(),
            ));
        }
        let stimulus = &self.design.stimuli[self.order[position]];
        let mut rows = Vec::with_capacity(self.design.scales.len());
        for scale in &self.design.scales {
            let mut answers = ratings.iter().filter(|r| r.scale_id == scale.id);
            let (Some(rating), None) = (answers.next(), answers.next()) else {
                return Err(session_error(format!(
                    "scale {} needs exactly one rating",
                    scale.id
                )));
            };
            let Some(&score) = scale.scores.get(rating.level_index as usize) else {
                return Err(session_error(format!(
                    "scale {}: level {} out of range",
                    scale.id, rating.level_index
                )));
            };
            rows.push(Response {
                participant_id: self.participant_id.clone(),
                participant_index: self.participant_index,
                study_id: self.design.id.clone(),
                trial_index: position as u32,
                stimulus_id: stimulus.id.clone(),
                practice: stimulus.practice,
                scale: scale.id.clone(),
                score,
                level_index: rating.level_index,
                response_time_ms,
                seed: self.seed,
                attention_check: stimulus.attention_check.is_some(),
                url_params: self.url_params.clone(),
            });
        }
        if let Some(extra) = ratings
            .iter()
            .find(|r| self.design.scale(&r.scale_id).is_none())
        {
            return Err(session_error(format!("unknown scale {}", extra.scale_id)));
        }
        self.phase = if position + 1 < self.order.len() {
            Phase::Trial {
                position: position + 1,
            }
        } else {
            Phase::Complete
        };
        Ok(rows)
    }

    fn expect(&self, phase: Phase) -> Result<(), StudyError> {
        if self.phase == phase {
            Ok(())
        } else {
            Err(session_error(format!(
                "expected phase {phase:?}, in {:?}",
                self.phase
            )))
        }
    }
}

fn session_error(reason: String) -> StudyError {
    StudyError::Session { reason }
}

/// The query string's parameters (`?PROLIFIC_PID=...&STUDY_ID=...`), percent-
/// and plus-decoded, to record in every row. Prolific sends PROLIFIC_PID,
/// STUDY_ID and SESSION_ID; MTurk sends workerId, assignmentId, hitId and
/// turkSubmitTo. All parameters are kept (a platform may add more); invalid
/// UTF-8 after decoding becomes U+FFFD rather than an error, since the
/// participant cannot fix a URL they were given.
pub fn url_params_from_query(query: &str) -> BTreeMap<String, String> {
    let query = query.strip_prefix('?').unwrap_or(query);
    query
        .split('&')
        .filter(|p| !p.is_empty())
        .map(|pair| {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            (percent_decode(k), percent_decode(v))
        })
        .filter(|(k, _)| !k.is_empty())
        .collect()
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < bytes.len() => match (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                (Some(h), Some(l)) => {
                    out.push((h * 16 + l) as u8);
                    i += 2;
                }
                _ => out.push(b'%'),
            },
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design::{paper_design, AttentionCheck, ClipRef, FilterSpec, InputSpec};

    fn design() -> StudyDesign {
        let inputs: Vec<InputSpec> = ["walk", "kick"]
            .iter()
            .map(|c| InputSpec {
                id: c.to_string(),
                label: c.to_string(),
                clip: ClipRef {
                    name: format!("{c}.bvh"),
                    url: None,
                    embedded_bvh: None,
                },
            })
            .collect();
        let filters = [FilterSpec {
            id: "old".into(),
            attribute: "elderish".into(),
            alpha: 1.5,
            link: None,
        }];
        let mut d = paper_design(&inputs, &filters).unwrap();
        let mut check = d.stimuli[1].clone();
        check.id = "check".into();
        check.attention_check = Some(AttentionCheck {
            instruction: "choose Sad-looking".into(),
            scale_id: "emotion".into(),
            expected_level: 0,
        });
        d.stimuli.push(check);
        d
    }

    fn all_scales(level: u32) -> Vec<Rating> {
        ["gender", "age", "emotion"]
            .iter()
            .map(|s| Rating {
                scale_id: s.to_string(),
                level_index: level,
            })
            .collect()
    }

    fn params() -> BTreeMap<String, String> {
        url_params_from_query("?PROLIFIC_PID=abc&STUDY_ID=s1&SESSION_ID=x%20y")
    }

    #[test]
    fn session_walks_consent_instructions_trials_end_and_tags_rows() {
        let mut s = ParticipantSession::new(design(), "abc".into(), 3, 77, params()).unwrap();
        assert!(s.current_trial().is_none());
        assert!(
            s.answer(&all_scales(2), 5.0, 10.0).is_err(),
            "no trial before consent"
        );
        s.accept_consent().unwrap();
        s.start_trials().unwrap();
        let mut stored = Vec::new();
        for k in 0..5 {
            let view = s.current_trial().unwrap();
            assert_eq!((view.position, view.total), (k, 5));
            assert_eq!(view.progress, k as f64 / 5.0);
            let is_check = view.stimulus.id == "check";
            assert_eq!(view.attention_instruction.is_some(), is_check);
            let rows = s.answer(&all_scales(k as u32 % 5), 3.0, 1500.0).unwrap();
            assert_eq!(rows.len(), 3);
            for r in &rows {
                assert_eq!(r.trial_index, k as u32);
                assert_eq!((r.seed, r.participant_index), (77, 3));
                assert_eq!(r.url_params["SESSION_ID"], "x y");
                assert_eq!(r.attention_check, is_check);
            }
            stored.extend(rows);
        }
        assert_eq!(s.phase(), Phase::Complete);
        let again =
            ParticipantSession::resume(design(), "abc".into(), 0, 1, params(), &stored).unwrap();
        assert_eq!(
            again.phase(),
            Phase::Complete,
            "a finished study cannot start again"
        );
    }

    #[test]
    fn resume_continues_at_the_first_unrated_trial_with_the_stored_seed() {
        let mut s = ParticipantSession::new(design(), "abc".into(), 0, 4242, params()).unwrap();
        s.accept_consent().unwrap();
        s.start_trials().unwrap();
        let mut stored = s.answer(&all_scales(1), 9.0, 800.0).unwrap();
        stored.pop(); // the reload hit between two scale rows of trial 1
        stored.extend(s.answer(&all_scales(1), 9.0, 800.0).unwrap());
        let r =
            ParticipantSession::resume(design(), "abc".into(), 0, 1, params(), &stored).unwrap();
        assert_eq!(r.order(), s.order(), "order rebuilt from the stored seed");
        assert_eq!(
            r.phase(),
            Phase::Trial { position: 0 },
            "trial 0 lacks a scale"
        );
        let fresh =
            ParticipantSession::resume(design(), "other".into(), 0, 1, params(), &stored).unwrap();
        assert_eq!(fresh.phase(), Phase::Consent);
    }

    #[test]
    fn answer_refuses_early_incomplete_or_out_of_range_ratings() {
        let mut s = ParticipantSession::new(design(), "abc".into(), 0, 1, BTreeMap::new()).unwrap();
        s.accept_consent().unwrap();
        s.start_trials().unwrap();
        let e = s.answer(&all_scales(2), 2.9, 100.0).unwrap_err();
        assert_eq!(e.code(), "study.session");
        assert!(
            s.answer(&all_scales(2)[..2], 3.0, 100.0).is_err(),
            "a scale is missing"
        );
        assert!(
            s.answer(&all_scales(5), 3.0, 100.0).is_err(),
            "level 5 of 5"
        );
        let mut extra = all_scales(2);
        extra.push(Rating {
            scale_id: "height".into(),
            level_index: 0,
        });
        assert!(s.answer(&extra, 3.0, 100.0).is_err(), "unknown scale");
        assert_eq!(
            s.phase(),
            Phase::Trial { position: 0 },
            "refusals do not advance"
        );
        assert!(s.answer(&all_scales(2), 3.0, 100.0).is_ok());
    }

    #[test]
    fn url_params_decode_percent_and_plus_and_keep_broken_escapes() {
        let p = url_params_from_query("workerId=A1%2BB&hitId=h+1&bad=%zz&tail=%4&flag&=x");
        assert_eq!(p["workerId"], "A1+B");
        assert_eq!(p["hitId"], "h 1");
        assert_eq!(p["bad"], "%zz");
        assert_eq!(p["tail"], "%4");
        assert_eq!(p["flag"], "");
        assert_eq!(p.len(), 5, "an empty key is dropped");
    }
}
